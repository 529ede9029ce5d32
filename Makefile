# trajscale: `make demo` reproduces the paper, `make test` runs every test (Rust, Python, C).
# Both set up what they need first: a .venv/ at the repository root with the package installed.

VENV    := .venv
PY      := $(VENV)/bin/python
STAMP   := $(VENV)/.installed
CARGO   ?= cargo
OUT     ?= out/paper
export PROPTEST_CASES ?= 256
export HYPOTHESIS_PROFILE ?= ci

.PHONY: setup build test test-rust test-python test-c demo bench clean

setup: $(STAMP)

# A fresh venv with maturin, the package's dependencies, its dev, bench and ray extras, and the package
# itself installed in place (with the `trajscale` script); redone when pyproject changes.
$(STAMP): pyproject.toml
	python3 -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip 'maturin>=1.5,<2'
	$(VENV)/bin/maturin develop --release -E dev,bench,ray -q
	touch $(STAMP)

# Rebuild the native module in place (incremental) so Python always sees the current Rust code.
build: $(STAMP)
	$(VENV)/bin/maturin develop --release --skip-install -q

test: build test-rust test-python test-c

# The Python adapters have no Rust tests; the Python suite tests them through the built module.
test-rust:
	$(CARGO) test --workspace --exclude trajscale-py --release

test-python: build
	$(PY) -m pytest -q tests/python

test-c:
	$(MAKE) -C crates/trajscale-c/tests CARGO=$(CARGO)

demo: build
	$(VENV)/bin/trajscale reproduce --out $(OUT)

bench: build
	$(CARGO) bench -p trajscale
	$(PY) benchmarks/dynamics_speed.py
	$(PY) benchmarks/python_update.py
	$(PY) benchmarks/simulation_speed.py
	$(PY) benchmarks/sweep_speed.py
	$(PY) benchmarks/tune_speed.py

clean:
	rm -rf target $(VENV) out
