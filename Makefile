# Two commands do all the set-up on a fresh machine: `make demo` and `make test` (README).
VENV    := .venv
PY      := $(VENV)/bin/python
NP      ?= 2

.PHONY: setup demo test test-serial test-mpi validate validate-quick lint clean

$(VENV)/.stamp: pyproject.toml scripts/setup_env.sh
	bash scripts/setup_env.sh
	touch $@

setup: $(VENV)/.stamp

demo: setup
	bash scripts/demo.sh

test: setup
	bash scripts/run_tests.sh

# Exit status is the validation's (0 iff every case passed); the JSON lines are kept in docs/:
# `make validate` (the default model) -> docs/data/validation.jsonl, `make validate MODEL=paper` (or morris)
# -> docs/data/validation-paper.jsonl.
MODEL   ?= sphve
VJSON   := docs/data/validation$(if $(filter sphve,$(MODEL)),,-$(MODEL)).jsonl
validate: setup
	. scripts/mpi-env.sh && NUMBA_NUM_THREADS=1 mpiexec.openmpi -n $(NP) $(VENV)/bin/sphve validate --json \
		--set model=$(MODEL) > $(VJSON); rc=$$?; grep '^{' $(VJSON) > docs/data/.v.tmp; \
		mv docs/data/.v.tmp $(VJSON); $(VENV)/bin/sphve validate --table $(VJSON); exit $$rc

# The long checks the default suite leaves out (`pytest -m slow`, the full forms excepted): the quick form of
# every validation case run to its end, and the slow quick checks (one rank, two threads).
validate-quick: setup
	NUMBA_NUM_THREADS=2 $(PY) -m pytest -m "slow and not full" -q --color=no -p no:cacheprovider \
		--durations=0 tests/validation tests/unit

lint: setup
	$(VENV)/bin/ruff check sphve decomposition tests scripts

clean:
	rm -rf demo-out build *.egg-info
