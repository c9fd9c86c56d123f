# Two entry points, each setting up everything it needs first (see README).
.PHONY: setup demo test lint bench

setup:
	bash scripts/setup.sh

demo: setup
	.venv/bin/dermis demo -o out

test: setup
	.venv/bin/python -m pytest -q

# Every check runs even when an earlier one fails, so one run lists every finding.
lint: setup
	@status=0; \
	.venv/bin/ruff check . || status=1; \
	.venv/bin/ruff format --check . || status=1; \
	.venv/bin/mypy || status=1; \
	.venv/bin/lint-imports || status=1; \
	exit $$status

bench: setup
	for script in benchmarks/[!_]*.py; do echo "== $$script"; .venv/bin/python "$$script" || exit 1; done
