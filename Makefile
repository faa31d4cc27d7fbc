# README.md's two set-up commands: `make run` (the visualiser) and `make test` (lint + the whole suite).
# `make test-fast` is the quick tier (no browser, no load, no big scenes; quick hypothesis profile).
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
SCENARIO ?=
FAST := not browser and not load and not slow

.PHONY: run test test-fast lint browser

# Serving needs the runtime dependencies only; the test venv adds the extras and the tools.
$(VENV)/.installed-run: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e .
	touch $@

$(VENV)/.installed-dev: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e '.[dev]'
	touch $@ $(VENV)/.installed-run

run: $(VENV)/.installed-run
	$(BIN)/dapf serve $(SCENARIO)

lint: $(VENV)/.installed-dev
	$(BIN)/ruff check dapf_core app
	$(BIN)/mypy

# Browser tests need a Chromium: install Debian's when missing and we may (root); under CI=true a
# missing browser fails those tests instead of skipping them.
browser:
	@if [ -z "$$DAPF_CHROMIUM" ] && [ ! -x /usr/bin/chromium ] && [ "$$(id -u)" = "0" ] && command -v apt-get >/dev/null; then \
		echo "installing chromium for the browser tests"; \
		(apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium) >/dev/null 2>&1 \
			|| echo "chromium install failed: the browser tests will say so"; \
	fi

test: lint browser
	HYPOTHESIS_PROFILE=thorough $(BIN)/python -m pytest -q

test-fast: $(VENV)/.installed-dev
	HYPOTHESIS_PROFILE=quick $(BIN)/python -m pytest -q -m "$(FAST)"
