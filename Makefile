# The two commands: `make check` runs the main job, `make test` runs the tests.
# Each sets up what it needs first (scripts/bootstrap.sh).
VENV := .venv
BIN := $(VENV)/bin

.PHONY: check update test test-fast lint bench

check:
	@bash scripts/bootstrap.sh runtime
	$(BIN)/harness check

update:
	@bash scripts/bootstrap.sh runtime
	$(BIN)/harness update

test:
	@bash scripts/bootstrap.sh dev
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .
	$(BIN)/mypy
	$(BIN)/lint-imports
	$(BIN)/actionlint .github/workflows/render-regression.yml
	$(BIN)/python -m pytest -n auto

# The tests that take seconds, not the slow ones (pytest -m slow): for the edit-test loop.
test-fast:
	@bash scripts/bootstrap.sh dev
	$(BIN)/python -m pytest -n auto -m "not slow"

bench:
	@bash scripts/bootstrap.sh dev
	$(BIN)/python benchmarks/bench_quaternion.py
	$(BIN)/python benchmarks/bench_check.py
	$(BIN)/python benchmarks/bench_report.py
	$(BIN)/python benchmarks/bench_parallel.py
