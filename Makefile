# The two commands a newcomer types: `make demo` and `make test`. Each sets up .venv by itself.
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: demo test bench lint clean

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PY) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip
	$(BIN)/python -m pip install -q -e '.[dev,cluster,robots]'
	touch $(STAMP)

demo: $(STAMP)
	$(BIN)/pregrasp demo --out demo_out

# the browser test needs Debian's Chromium: installed here when missing and apt can (else it skips, saying why)
test: $(STAMP)
	@command -v chromium >/dev/null || (apt-get install -y -q chromium >/dev/null 2>&1 || \
	  (apt-get update -q >/dev/null 2>&1 && apt-get install -y -q chromium >/dev/null 2>&1) || \
	  echo "chromium could not be installed: the browser test will be skipped")
	$(BIN)/python -m pytest -n auto --dist loadgroup  # one test process per core (pytest-xdist); a module marked xdist_group runs in one

bench: $(STAMP)
	@for b in benchmarks/[!_]*.py; do echo "# $$b"; $(BIN)/python $$b || exit 1; done

lint: $(STAMP)
	$(BIN)/ruff check src tests benchmarks tools
	$(BIN)/ruff format --check src tests benchmarks tools

clean:
	rm -rf $(VENV) demo_out build src/*.egg-info
