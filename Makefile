# The two commands of the README: `make demo` and `make test`.  Both set everything up first.
VENV := .venv
BIN := $(VENV)/bin

.PHONY: setup demo test test-slow bench mutation docs clean

setup:
	@bash scripts/setup.sh

demo: setup
	@$(BIN)/wmr-sense run scenarios/default.yaml --out out/default

test: setup
	@$(BIN)/python -m pytest -q

test-slow: setup  # pytest's exit 5 (no test marked slow) is not a failure
	@$(BIN)/python -m pytest -q -m slow; rc=$$?; if [ $$rc -eq 5 ]; then exit 0; else exit $$rc; fi

bench: setup
	@for b in benchmarks/*.py; do [ "$$b" = benchmarks/machine.py ] && continue; echo "== $$b"; $(BIN)/python $$b || exit 1; done

mutation: setup  # mutmut on a scratch copy of the last commit, one process per core at nice 15; GROUPS="kalman rng" picks groups
	@$(BIN)/python scripts/mutation.py $(GROUPS)

docs: setup  # the documentation site with its API reference (site/), warnings as errors
	@$(BIN)/mkdocs build --strict

clean:
	rm -rf out .pytest_cache site
