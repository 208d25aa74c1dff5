# Quick start: `make run` and `make test`. Both create .venv when it is missing.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: run test bench install clean

# numba's on-disk cache does not notice when a kernel's callee in another module changes:
# key the cache directory by the package sources so a stale kernel is never loaded
export NUMBA_CACHE_DIR := $(CURDIR)/.numba_cache/$(shell cat $$(find beachsim -name '*.py' | sort) | sha1sum | cut -c1-12)

$(STAMP): pyproject.toml
	test -d $(VENV) || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e ".[test]"
	touch $(STAMP)

install: $(STAMP)

run: $(STAMP)
	$(BIN)/python -m beachsim.cli.main_job

test: $(STAMP)
	$(BIN)/python -m pytest -q

bench: $(STAMP)
	$(BIN)/python -m benchmarks.run_all

clean:
	rm -rf $(VENV) build *.egg-info .numba_cache
