# The two commands a new user types: `make demo` and `make test`.
PYTHON ?= python3.11
# the project's folder, so that `make -f PATH/Makefile runs/NAME.done` works from any folder
ROOT   := $(patsubst %/,%,$(dir $(abspath $(lastword $(MAKEFILE_LIST)))))
VENV   := $(ROOT)/.venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
DECK   ?= decks/dam_break_2d.k
OUT    ?= out

export NUMBA_CACHE_DIR := $(ROOT)/.numba_cache

.PHONY: install demo test test-fast bench paraview clean studies validate chart batch mindeps mutants

# then every kind of scene's kernels compiled into the cache, so that a first run starts
# stepping at once (a no-op once done for these sources)
install: $(STAMP)
	$(BIN)/sphdyna warm

$(STAMP): $(ROOT)/pyproject.toml
	@command -v $(PYTHON) >/dev/null 2>&1 || { echo "error: $(PYTHON) not found (set PYTHON=...)"; exit 1; }
	test -d $(VENV) || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '$(ROOT)[test,d3plot,sweep]'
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

# two test processes: most of a cold suite's time is compiling, which holds one core
TEST_JOBS ?= 2

test: install paraview
	$(BIN)/python -m pytest -q -n $(TEST_JOBS) --dist loadfile --durations=25 tests

test-fast: install
	$(BIN)/python -m pytest -q -n $(TEST_JOBS) --dist loadfile -m "not slow" tests

# The oldest dependency versions pyproject.toml allows (.ci/min-versions.txt), in a venv and
# a kernel cache of their own, through the fast tier (the test tools take their newest).
# Without the d3plot extra: the lasso-python it needs asks for numpy > 2.2 itself, and its
# tests skip.
MIN := $(ROOT)/.venv-min
mindeps:
	test -d $(MIN) || $(PYTHON) -m venv $(MIN)
	$(MIN)/bin/python -m pip install --quiet --upgrade pip
	$(MIN)/bin/python -m pip install --quiet -c $(ROOT)/.ci/min-versions.txt -e '$(ROOT)[test,sweep]'
	cd $(ROOT) && NUMBA_CACHE_DIR=$(ROOT)/.numba_cache_min $(MIN)/bin/python -m pytest -q \
	  -n $(TEST_JOBS) --dist loadfile -m "not slow" tests

bench: install
	$(BIN)/python -m bench

# Reproducible reports (docs/validation.md, docs/studies.md and their pictures)
validate: install
	$(BIN)/python -m sphdyna.validation.run

# Wrong physics against the suite: each mutant of tests/mutants.py (a physical constant off
# by 10-20 %, the d3plot order frozen) must fail a test; writes docs/mutants.md (~1 h)
mutants: install
	$(BIN)/python tests/mutants.py

chart: install
	$(BIN)/python -m sphdyna.validation.run --chart

studies: install
	$(BIN)/python -m sphdyna.studies.run

# Batch runs. `make runs/NAME.done` runs decks/NAME.k (or NAME.k, any folder: `make
# runs/work/tank.done` runs work/tank.k) into runs/NAME/ on one thread; `make -j4 batch
# RUNS="dam_break_2d sod_2d"` runs several side by side. The marker is written only when the
# run ends normally, so make never takes a failed run for done; a run is made again when
# its deck or a file it includes changes (runs/NAME.d, written by `sphdyna check --deps`).
# RUN_FLAGS goes to every run (e.g. RUN_FLAGS="--end-time 0.1 -p NX=20").
RUNS ?=
RUN_FLAGS ?=
batch: $(RUNS:%=runs/%.done)

define run_deck
	@mkdir -p $(dir $@)
	@rm -f $@
	NUMBA_NUM_THREADS=1 $(BIN)/sphdyna run $< --out runs/$* -q $(RUN_FLAGS)
	@$(BIN)/sphdyna check $< --deps $@ > runs/$*.d
	@touch $@
endef

runs/%.done: decks/%.k | $(STAMP)
	$(run_deck)

runs/%.done: %.k | $(STAMP)
	$(run_deck)

-include $(wildcard runs/*.d runs/*/*.d runs/*/*/*.d)

clean:
	rm -rf $(VENV) .numba_cache out build *.egg-info
