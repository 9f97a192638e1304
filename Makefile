# The README's commands. `make test` and `make demo` set everything up on a fresh machine first.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
UV     := $(PYTHON) -m uv
SCENE  ?= apartment

.PHONY: setup test lint format demo bench table accuracy clean

setup: $(VENV)/.installed

$(VENV)/.installed: pyproject.toml backend/vlmppi/vehicle/betaflight/firmware.py
	@$(PYTHON) -m uv --version >/dev/null 2>&1 || $(PYTHON) -m pip install -q uv
	@[ -x $(BIN)/python ] || $(UV) venv -q $(VENV) -p $(PYTHON)
	@# the Betaflight SITL (--vehicle betaflight-sitl), built once into the venv while the packages install: its
	@# script needs only the standard library, pip and a C compiler; it says so when no compiler exists
	$(UV) pip install -q -p $(BIN)/python pip
	$(BIN)/python backend/vlmppi/vehicle/betaflight/firmware.py & fw=$$!; \
	  $(UV) pip install -q -p $(BIN)/python -e '.[test,ray]'; st=$$?; wait $$fw || st=1; exit $$st
	@touch $@

test: setup
	$(BIN)/python -m pytest

lint: setup
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .

format: setup
	$(BIN)/ruff check --fix .
	$(BIN)/ruff format .

demo: setup
	$(BIN)/vlmppi serve --scene $(SCENE) --selector offline

bench: setup
	$(BIN)/vlmppi bench
	$(BIN)/python benchmarks/console_bench.py

accuracy: setup
	$(BIN)/python benchmarks/offline_selector_accuracy.py

table: setup
	$(BIN)/vlmppi table --scene apartment --trials 5
	$(BIN)/vlmppi table --scene office --trials 5

clean:
	rm -rf $(VENV) build *.egg-info backend/*.egg-info .pytest_cache
