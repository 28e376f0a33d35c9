"""Where vdcpin's packages are: every package below ``vdcpin/``, and beside it ``apps/`` (the
command line) and ``robots/`` (the bundled robots) installed as ``vdcpin.apps`` and
``vdcpin.robots``, and ``docs/studies/`` (the robustness study's specs) as
``vdcpin.studies.specs`` (a package, with an ``__init__.py``, so that an editable install finds
it too); all found, none listed by hand. The rest is in pyproject.toml."""

from setuptools import find_namespace_packages, find_packages, setup

MOUNTS = {"apps": "vdcpin.apps", "robots": "vdcpin.robots", "docs/studies": "vdcpin.studies.specs"}

package_dir = {"vdcpin": "vdcpin"}
packages = find_packages(include=["vdcpin", "vdcpin.*"])
for folder, name in MOUNTS.items():
    package_dir[name] = folder
    found = find_namespace_packages(where=folder, exclude=["__pycache__", "*.__pycache__"])
    packages += [name, *(f"{name}.{sub}" for sub in found)]
    package_dir.update({f"{name}.{sub}": f"{folder}/{sub.replace('.', '/')}" for sub in found})

setup(packages=packages, package_dir=package_dir)
