# Quick start: `make run` and `make test` (`make test-fast` while working). All create .venv when it is missing.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: run test test-fast bench corpus install clean dist docs docs-site test-oldest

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

# the whole suite, the tests marked slow included (README and CI: .ci/run); two pytest processes (xdist,
# one per core; a test file stays in one process) because most tests are single-threaded and one process
# took 9-10 minutes here
test: $(STAMP)
	$(BIN)/python -m pytest -q -n 2 --dist loadfile

# everything not marked slow: on this 2-core machine about 1.7 minutes with a warm numba cache and 2.5 to 5
# from an empty one (the host's speed varies; measured 2026-12-21). Much of it is numba compiling, so two
# pytest processes run side by side, one on FAST_A and one on
# the rest of tests/ (a new folder joins the second); the first one's report is printed after the second
FAST_A := tests/beach tests/config tests/multibody tests/scenes
test-fast: $(STAMP)
	@log=$$(mktemp); \
	$(BIN)/python -m pytest -q -m "not slow" -p no:cacheprovider $(FAST_A) > $$log 2>&1 & a=$$!; \
	$(BIN)/python -m pytest -q -m "not slow" $(addprefix --ignore=,$(FAST_A)); b=$$?; \
	wait $$a; ra=$$?; echo "---- $(FAST_A):"; cat $$log; rm -f $$log; \
	test $$ra -eq 0 && test $$b -eq 0

# the whole hostile-input corpus of issue 26 (tests/corpus; make test runs a fixed sample of it):
# about 17 minutes here; python tools/hostile_corpus.py prints tried/handled per area
corpus: $(STAMP)
	BEACHSIM_CORPUS=all $(BIN)/python -m pytest -q -p no:cacheprovider tests/cli/test_corpus.py

bench: $(STAMP)
	$(BIN)/python -m benchmarks.run_all

# wheel and sdist into dist/ (the wheel carries the scenes of scenarios/, see setup.py); offline: the
# build backend comes from the venv (the test extras hold setuptools and build)
dist: $(STAMP)
	rm -rf dist build
	$(BIN)/python -m build --no-isolation --outdir dist .

# the API reference docs/api/*.md from the numpydoc docstrings of the public modules
docs: $(STAMP)
	$(BIN)/python tools/api_docs.py --out docs/api

# the documentation site into site/ (offline; open site/index.html, or `python -m http.server -d site` for the
# search): docs/*.md, the tutorials docs/notebooks/*.py executed at full size (BEACHSIM_DOCS_SMALL=1: small
# settings, as the suite builds it) and the API reference from the docstrings; then every internal link checked
docs-site: $(STAMP)
	NO_MKDOCS_2_WARNING=1 $(BIN)/python -m mkdocs build --strict
	$(BIN)/python tools/check_links.py site

# the suite against the oldest dependency versions pyproject.toml allows (ci/oldest.txt), in .venv-oldest
OLDEST := .venv-oldest
test-oldest:
	test -d $(OLDEST) || $(PYTHON) -m venv $(OLDEST)
	$(OLDEST)/bin/python -m pip install --quiet --upgrade pip
	$(OLDEST)/bin/python -m pip install --quiet -c ci/oldest.txt -e ".[test]"
	$(OLDEST)/bin/python -m pip check
	$(OLDEST)/bin/python ci/check_oldest.py
	NUMBA_CACHE_DIR=$(CURDIR)/.numba_cache/oldest $(OLDEST)/bin/python -m pytest -q

clean:
	rm -rf $(VENV) $(OLDEST) build dist site *.egg-info .numba_cache
