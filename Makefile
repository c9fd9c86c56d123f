# Two entry points, each setting up everything it needs first (see README).
.PHONY: setup demo test bench

setup:
	bash scripts/setup.sh

demo: setup
	.venv/bin/dermis demo -o out

test: setup
	.venv/bin/python -m pytest -q

bench: setup
	for script in benchmarks/[!_]*.py; do echo "== $$script"; .venv/bin/python "$$script" || exit 1; done
