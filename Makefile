# Two commands set everything up on a machine that has only python3:
#   make demo   runs the main job (the paper's case: vdcpin reproduce)
#   make test   runs the linters and the test suite
VENV ?= .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: demo test bench lint install-check

$(STAMP): pyproject.toml
	python3 -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e '.[test]'
	touch $(STAMP)

# Table 4's controllers (and our stabilised CT+PD) in both readings: `vdcpin reproduce` alone
# also runs the flexible-joint baselines from rest (1.4 s more; docs/paper.md)
DEMO_OPTIONS ?= --beside-controllers vdc-ekf,ct-pd,ct-pd-stable

demo: $(STAMP)
	@echo "vdcpin: a first run compiles the numba kernels (about a minute, once; cached after)"
	$(BIN)/vdcpin reproduce --out out/reproduce $(DEMO_OPTIONS)

lint: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .

test: lint
	$(BIN)/pytest -q

bench: $(STAMP)
	$(BIN)/vdcpin bench plant

# The wheel as a user gets it: built, installed into a new venv, run from an empty directory
# (so nothing is imported from this tree); setuptools' own build/ is removed first, as it keeps
# the files of earlier builds.
INSTALL_CHECK := out/install-check
install-check:
	rm -rf $(INSTALL_CHECK) build vdcpin.egg-info && mkdir -p $(INSTALL_CHECK)/empty
	python3 -m pip wheel --quiet --no-deps --wheel-dir $(INSTALL_CHECK)/dist .
	python3 -m venv $(INSTALL_CHECK)/venv
	$(INSTALL_CHECK)/venv/bin/pip install --quiet --upgrade pip
	$(INSTALL_CHECK)/venv/bin/pip install --quiet $(INSTALL_CHECK)/dist/vdcpin-*.whl
	cd $(INSTALL_CHECK)/empty && ../venv/bin/python -I -c "$$INSTALLED_CHECK"
	cd $(INSTALL_CHECK)/empty && ../venv/bin/vdcpin --version
	cd $(INSTALL_CHECK)/empty && ../venv/bin/vdcpin compare --robot paper_2dof --duration 0.1 \
		--controllers vdc-ekf,ct --no-replay --no-interactive --out out
	test -s $(INSTALL_CHECK)/empty/out/report.html

define INSTALLED_CHECK
import importlib.resources, pathlib, vdcpin, vdcpin.apps.cli
where = pathlib.Path(vdcpin.__file__).resolve()
assert "site-packages" in where.parts, f"vdcpin imported from {where}, not the installed wheel"
specs = importlib.resources.files("vdcpin.studies.specs")
assert (specs / "robustness.yaml").is_file(), "the studies' specs are not installed"
print("vdcpin installed at", where.parent)
endef
export INSTALLED_CHECK
