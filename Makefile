# LunarBeam developer entry points. `make run` and `make test` work on a fresh machine.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
PYTEST_WORKERS ?= 2
export LUNARBEAM_TEST_POSTGRES_URL ?= postgresql+psycopg://postgres@127.0.0.1:5432/test

.PHONY: run test test-slow lint bench openapi clean

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e '.[dev]'
	touch $(STAMP)

run: $(STAMP)
	$(BIN)/lunarbeam serve --host 127.0.0.1 --port 8000

lint: $(STAMP)
	$(BIN)/ruff check service workers migrations tests benchmarks

test: $(STAMP) lint
	$(BIN)/python -m pytest -n $(PYTEST_WORKERS) --dist loadgroup

test-slow: $(STAMP)
	$(BIN)/python -m pytest -m slow -v

bench: $(STAMP)
	$(BIN)/python benchmarks/propagation.py
	$(BIN)/python benchmarks/pipeline.py
	$(BIN)/python benchmarks/service.py

openapi: $(STAMP)
	$(BIN)/python -m service.openapi_export > openapi.yaml

clean:
	rm -rf $(VENV) .pytest_cache .ruff_cache
