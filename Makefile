# The two set-up commands of README.md: `make run` (the visualiser) and `make test` (the suite).
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
SCENARIO ?= static_scenarios/u_trap.json

.PHONY: run test venv

$(BIN)/dapf: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e '.[test]'
	touch $(BIN)/dapf

venv: $(BIN)/dapf

run: venv
	$(BIN)/dapf serve $(SCENARIO)

# Browser tests need Debian's chromium; install it when missing and we may (root), else they skip loudly.
test: venv
	@if [ ! -x /usr/bin/chromium ] && [ "$$(id -u)" = "0" ] && command -v apt-get >/dev/null; then \
		echo "installing chromium for the browser tests"; \
		(apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium) >/dev/null 2>&1 || echo "chromium install failed: browser tests will skip"; \
	fi
	$(BIN)/python -m pytest -q
