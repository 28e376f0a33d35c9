"""Which mesh files a URDF's visuals name, and whether the viewer may read them.

A mesh is read only from the URDF's own package: a file under the URDF's directory, or under
the folder ``PKG`` of a ``package://PKG/...`` path that holds the URDF or a ``package.xml`` (a
ROS package). Any other path (absolute, ``file://``, ``..`` out of the package, or
``package://etc/...`` found at ``/``) is not read: the replay would embed the file whole in a
page meant to be sent.
"""

from __future__ import annotations

import os
from pathlib import Path
from xml.etree import ElementTree

from ..robot import Robot

PACKAGE = "package://"
FILE = "file://"


def mesh_references(urdf: Path) -> list[str]:
    """The ``filename`` of every ``<visual>`` mesh of ``urdf``, in file order, once each."""
    root = ElementTree.parse(urdf).getroot()
    names = (mesh.get("filename", "") for mesh in root.iterfind(".//visual/geometry/mesh"))
    return list(dict.fromkeys(names))


def _inside(path: Path, root: Path) -> bool:
    """Whether ``path`` lies in ``root``'s tree, ``..`` resolved without following links."""
    return Path(os.path.normpath(path)).is_relative_to(os.path.normpath(root))


def _package_file(reference: str, urdf: Path, package_dirs: tuple[Path, ...]) -> Path | str:
    """The file of a ``package://PKG/rest`` path, else why it is not read."""
    package, _, rest = reference.removeprefix(PACKAGE).partition("/")
    for directory in package_dirs:
        folder = directory / package
        candidate = folder / rest
        if not candidate.is_file():
            continue
        if not _inside(candidate, folder):
            return f"mesh '{reference}' leaves its package folder {folder}"
        if _inside(urdf, folder) or (folder / "package.xml").is_file():
            return candidate
        return f"mesh '{reference}': {folder} is neither the URDF's package nor a ROS package"
    searched = ", ".join(str(directory) for directory in package_dirs) or "no directory"
    return f"mesh '{reference}' not found: package:// was looked up in {searched}"


def mesh_problem(robot: Robot) -> str | None:
    """Why a visual mesh of ``robot``'s URDF cannot be read (the first one), or ``None``."""
    urdf = robot.urdf_path
    for reference in mesh_references(urdf):
        if reference.startswith(PACKAGE):
            found = _package_file(reference, urdf, robot.package_dirs)
            if isinstance(found, str):
                return found
            continue
        path = urdf.parent / reference.removeprefix(FILE)  # an absolute path stays absolute
        if not _inside(path, urdf.parent):
            return f"mesh '{reference}' is outside the URDF's directory {urdf.parent}"
        if not path.is_file():
            return f"mesh '{reference}' not found in {urdf.parent}"
    return None
