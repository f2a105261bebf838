# route2step: every command sets itself up (creates .venv and installs what it needs) and is idempotent.
#   make test        notebooks clean + package in sync, results/ and layering checks, nbdev_test, pytest
#   make reproduce   the profile's world, then every paper notebook through papermill (PROFILE=embedded | smoke | paper)
#   make world       only the embedded world of PROFILE (procedural houses + R2R-CE-format splits)
#   make bench       benchmarks -> results/bench/<name>.json
#   make data        check local copies of external data against data_manifests/ (never downloads)
#   make export      regenerate route2step/ from the notebooks and clean them (run before committing)
SHELL := /bin/bash
.SHELLFLAGS := -eu -o pipefail -c
.DEFAULT_GOAL := help

PYTHON  ?= $(shell command -v python3.11 2>/dev/null || echo python3)
VENV    ?= .venv
PROFILE ?= embedded
DATA    ?= $(or $(ROUTE2STEP_DATA),data)
EXTRAS  ?= dev,world,espa,models,probe,deploy,video
comma   := ,
BIN     := $(VENV)/bin
STAMP   := $(VENV)/.route2step-$(subst $(comma),-,$(EXTRAS))
PIP     := $(BIN)/python -m pip --disable-pip-version-check --quiet
# pip's build-backend chatter is not ours to show
PIPLOG  := $(VENV)/pip-install.log

.PHONY: help venv system-packages test test-notebooks test-pytest check-sync check-results check-layers world reproduce sweep bench mutation data export clean-runs

help:  ## list the targets
	@grep -E '^[a-z-]+:.*## ' $(MAKEFILE_LIST) | sed -E 's/:.*## /\t/' | column -t -s $$'\t'

$(BIN)/python:
	@$(PYTHON) -c 'import sys; sys.exit(0 if sys.version_info[:2] == (3, 11) else 1)' 2>/dev/null || { \
	  echo "make: route2step's pins (requirements/known-good.txt) are for Python 3.11, and $(PYTHON) is $$($(PYTHON) --version 2>&1 || echo missing);" \
	       "install Python 3.11 or run: make PYTHON=/path/to/python3.11 ..." >&2; exit 1; }
	@date +%s > $(VENV).install-started 2>/dev/null || true
	$(PYTHON) -m venv $(VENV)
	$(PIP) install --upgrade 'pip>=24'

$(STAMP): setup.py settings.ini requirements/known-good.txt | $(BIN)/python
	@echo "installing route2step[$(EXTRAS)] into $(VENV) (pinned by requirements/known-good.txt; log: $(PIPLOG))"
	@t0=$$(cat $(VENV).install-started 2>/dev/null || date +%s); \
	$(PIP) install -c requirements/known-good.txt -e ".[$(EXTRAS)]" > $(PIPLOG) 2>&1 || { tail -30 $(PIPLOG); exit 1; }; \
	t1=$$(date +%s); rm -f $(VENV).install-started; \
	echo "{\"seconds\": $$((t1 - t0)), \"finished_epoch\": $$t1, \"finished_utc\": \"$$(date -u -d @$$t1 +%Y-%m-%dT%H:%M:%SZ)\", \"extras\": \"$(EXTRAS)\"}" > $(VENV)/install-time.json
	@touch $@

venv: $(STAMP)  ## create .venv and install the package with the dev tools and the embedded world

check-sync: venv  ## notebooks clean and route2step/ exactly what they export
	$(BIN)/python tools/check_notebooks.py

test-notebooks: venv  ## run every library notebook's tests (nbdev_test)
	$(BIN)/nbdev_test --n_workers 2

test-pytest: venv system-packages  ## integration and conformance tests in tests/
	$(BIN)/python -m pytest -q -rs --durations=10 tests

system-packages:  ## Debian's chromium, chromium-driver and openssl for the tests (apt-get, with sudo when not root), when missing
	@bash tools/install_system_packages.sh

check-results: venv  ## results/ holds no machine paths, and every provenance is a clean commit in this history
	$(BIN)/python tools/check_results.py

check-layers: venv  ## no function below pipeline/ newly takes the profile, no file over 700 lines (tools/check_layers.py; its baseline only shrinks)
	$(BIN)/python tools/check_layers.py

test: system-packages check-sync check-results check-layers test-notebooks test-pytest  ## everything CI runs (the system packages first, so a missing one stops it before any test)

world: venv  ## build the embedded world of PROFILE into runs/PROFILE/world (fast when already built)
	$(BIN)/route2step world --profile $(PROFILE)

reproduce: venv  ## regenerate every table and figure for PROFILE (default embedded; builds its world first)
	$(BIN)/route2step reproduce --profile $(PROFILE)

sweep: venv  ## E-SPA weight sweep on val_seen of PROFILE (route2step sweep; tidy CSV + plot in <results_dir>/sweeps/)
	$(BIN)/route2step sweep --profile $(PROFILE) --notebook espa_weights --grid lambda_sem=0,0.2,0.4,0.6 --grid tau=0.05,0.2,0.8

bench: venv  ## run every benchmark in bench/ (each writes results/bench/<name>.json)
	@for b in bench/*.py; do echo "== $$b"; $(BIN)/python $$b; done

mutation: venv  ## mutation check: break each scoring/labelling rule of tools/mutants.yaml, see a test fail (results/bench/mutation.json)
	$(BIN)/python tools/mutation_check.py

data: venv  ## report external data under DATA (default: ROUTE2STEP_DATA or ./data) as ok / missing / corrupt
	$(BIN)/route2step data check --data-root $(DATA)

export: venv  ## route2step/ from the notebooks, notebooks cleaned
	$(BIN)/nbdev_export
	$(BIN)/nbdev_clean

clean-runs:  ## delete runs/ (executed notebooks, smoke outputs, generated worlds)
	rm -rf runs
