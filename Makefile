# Two commands set everything up on a machine that has only python3:
#   make demo   runs the main job (the paper's case: vdcpin reproduce)
#   make test   runs the linters and the test suite
VENV ?= .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: demo test bench lint

$(STAMP): pyproject.toml
	python3 -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e '.[test]'
	touch $(STAMP)

demo: $(STAMP)
	@echo "vdcpin: a first run compiles the numba kernels (2-3 minutes, once; cached after)"
	$(BIN)/vdcpin reproduce --out out/reproduce

lint: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .

test: lint
	$(BIN)/pytest -q

bench: $(STAMP)
	$(BIN)/vdcpin bench plant
