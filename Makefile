# Two entry points on a fresh machine (see README):
#   make reproduce   set up .venv and rebuild every thesis table and figure into report/
#                    (and, once, the layout study into out/layouts/)
#   make test        set up .venv and run the test suite
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: help reproduce test bench clean
.DEFAULT_GOAL := help

help:
	@echo "ridecomfort: make targets"
	@echo "  make reproduce   create .venv, install, rebuild every thesis table and figure into report/"
	@echo "  make test        create .venv, install with test extras, run the test suite"
	@echo "  make bench       run the frequency-engine benchmark (benchmarks/bench_frequency.py)"
	@echo "  make clean       remove .venv, report/ and out/"
	@echo "The CLI is then .venv/bin/ridecomfort (or '. .venv/bin/activate' and 'ridecomfort')."

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test,bench]'
	touch $(STAMP)

# The layout study (90 optimisations, minutes) is made once and reused; delete out/layouts to
# recompute it (it is remade when the install or the study's code changes).
LAYOUTS := out/layouts/layouts.json
$(LAYOUTS): $(STAMP) src/ridecomfort/thesis/layout_study.py
	$(BIN)/ridecomfort study layouts --workers $$(nproc 2>/dev/null || echo 2) --out out/layouts

reproduce: $(STAMP) $(LAYOUTS)
	$(BIN)/ridecomfort reproduce --out report --layouts $(LAYOUTS)
	@echo "report: open report/index.html; the CLI is .venv/bin/ridecomfort"

test: $(STAMP)
	$(BIN)/python -m pytest

bench: $(STAMP)
	$(BIN)/python benchmarks/bench_frequency.py

clean:
	rm -rf $(VENV) report out
