# TOP's front door. `make demo` and `make test` each set everything up first, so either works
# alone on a fresh clone. The venv is reused: setup is a no-op while pyproject.toml is unchanged.
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.top-installed
PIP    := $(PY) -m pip --disable-pip-version-check -q

.PHONY: setup test demo lint bench clean

setup: $(STAMP)

$(STAMP): pyproject.toml
	@test -x $(PY) || $(PYTHON) -m venv $(VENV)
	@echo "setup: installing pinned dependencies into $(VENV) (torch==2.13.0, CPU)"
	@$(PIP) install "torch==2.13.0" 2>&1 | grep -v "is ignored: it is neither" || true
	@$(PIP) install -e ".[dev]" 2>&1 | grep -v "is ignored: it is neither" || true
	@$(PY) -c "import top_app, states, actions, torch; assert torch.__version__.startswith('2.13.0')"
	@touch $(STAMP)

# lint first: it takes a second, and CI (which runs `make test`) checks it too
test: lint
	$(PY) -m pytest

demo: setup
	$(VENV)/bin/top demo

lint: setup
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .

bench: setup
	$(VENV)/bin/top bench

clean:
	rm -rf $(VENV) runs .pytest_cache .ruff_cache
