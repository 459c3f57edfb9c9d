# shearband: `make run` and `make test` do all set-up (venv in .venv, install, Cython build).
PY ?= python3.11
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: setup run test derive studies bench lint clean

$(BIN)/python:
	$(PY) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip

$(STAMP): $(BIN)/python pyproject.toml setup.py $(wildcard generated/*.pyx)
	$(BIN)/python -m pip install -q -e '.[test]'
	touch $(STAMP)

setup: $(STAMP)

run: setup
	$(BIN)/shearband linear-survey
	$(BIN)/shearband run scenes/paper-supercritical.toml --out runs/paper-supercritical --overwrite
	$(BIN)/shearband run scenes/paper-subcritical.toml --out runs/paper-subcritical --overwrite
	$(BIN)/shearband run scenes/longbox-supercritical.toml --out runs/longbox-supercritical --overwrite
	@echo "Figures and summaries: runs/*/ (derivation: generated/derivation.md)"

test: setup
	$(BIN)/python -m pytest -q

derive: setup
	$(BIN)/python -m shearband.derive generate
	$(BIN)/python -m shearband.studies.regimes
	$(BIN)/python -m shearband.derive report

studies: setup
	$(BIN)/python -m shearband.studies.direct_check
	$(BIN)/python -m shearband.studies.closure_check
	$(BIN)/python -m shearband.studies.dns2d
	$(BIN)/python -m shearband.studies.dns2d_tdgl
	for f in bifurcation-nu040 bifurcation-nu045 bifurcation-nu050 bifurcation-resolution bifurcation-crosscheck \
	    bifurcation-crosscheck-etdrk4 hysteresis-nu037-threshold hysteresis-nu037-landing; do \
	    $(BIN)/shearband sweep sweeps/$$f.toml || exit 1; done
	$(BIN)/python -m shearband.studies.bifurcation_figures all
	$(BIN)/python -m shearband.studies.timeseries

bench: setup
	$(BIN)/python -c 'import pde' 2>/dev/null || $(BIN)/python -m pip install -q -e '.[test,bench]'
	$(BIN)/shearband bench

lint: setup
	$(BIN)/ruff check derive rundir solver hydro studies bench cli tests

clean:
	rm -rf $(VENV) build *.egg-info
