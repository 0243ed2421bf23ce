# The two commands a new user types: `make demo` and `make test`.
PYTHON ?= python3.11
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
DECK   ?= decks/dam_break_2d.k
OUT    ?= out

export NUMBA_CACHE_DIR := $(CURDIR)/.numba_cache

.PHONY: install demo test test-fast bench paraview clean studies validate chart

install: $(STAMP)

$(STAMP): pyproject.toml
	@command -v $(PYTHON) >/dev/null 2>&1 || { echo "error: $(PYTHON) not found (set PYTHON=...)"; exit 1; }
	test -d $(VENV) || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test]'
	touch $(STAMP)

# Debian's ParaView gives the tests a real `pvpython` to open our output with, and Xvfb a
# display to draw sphdyna/paraview/spheres.py's picture on.
paraview:
	@{ command -v pvpython >/dev/null 2>&1 && command -v xvfb-run >/dev/null 2>&1; } || { \
	  echo "installing Debian's paraview and xvfb (for pvpython)"; \
	  (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq paraview \
	   xvfb xauth >/dev/null) \
	  || echo "warning: could not install paraview; the ParaView tests will fail"; }

demo: install
	$(BIN)/sphdyna run $(DECK) --out $(OUT)

test: install paraview
	$(BIN)/python -m pytest -q tests

test-fast: install
	$(BIN)/python -m pytest -q -m "not slow" tests

bench: install
	$(BIN)/python -m bench

# Reproducible reports (docs/validation.md, docs/studies.md and their pictures)
validate: install
	$(BIN)/python -m sphdyna.validation.run

chart: install
	$(BIN)/python -m sphdyna.validation.run --chart

studies: install
	$(BIN)/python -m sphdyna.studies.run

clean:
	rm -rf $(VENV) .numba_cache out build *.egg-info
