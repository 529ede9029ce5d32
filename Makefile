# trajscale: `make demo` reproduces the paper, `make test` runs every test (Rust, Python, C).
# Both set up what they need first: a .venv/ at the repository root with the package installed.

VENV    := .venv
PY      := $(VENV)/bin/python
STAMP   := $(VENV)/.installed
CARGO   ?= cargo
OUT     ?= out/paper
export PROPTEST_CASES ?= 256
export HYPOTHESIS_PROFILE ?= ci

.PHONY: setup build test test-rust test-python test-c install demo bench clean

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

test-c: $(STAMP)
	$(MAKE) -C crates/trajscale-c/tests CARGO=$(CARGO) CMAKE=$(abspath $(VENV))/bin/cmake

# The C/C++ package (libtrajscale.a/.so, trajscale.h, trajscale.hpp, the CMake package trajscale::trajscale)
# into PREFIX, through cmake (from the venv unless CMAKE is given).
PREFIX  ?= /usr/local
CMAKE   ?= $(VENV)/bin/cmake
install: $(if $(filter $(VENV)/bin/cmake,$(CMAKE)),$(STAMP))
	$(CMAKE) -S crates/trajscale-c -B target/cmake
	$(CMAKE) --build target/cmake
	$(CMAKE) --install target/cmake --prefix $(PREFIX)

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
