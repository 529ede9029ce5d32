# trajscale: `make demo` reproduces the paper, `make test` runs every test (Rust, Python, C, the
# examples, the wheel, the crates' packages, the documentation site).
# Both set up what they need first: a .venv/ at the repository root with the package installed; `demo`
# installs only the package's own (lean) dependencies, `test` adds the extras the tests need.

VENV    := .venv
PY      := $(VENV)/bin/python
LEAN    := $(VENV)/.installed
DEV     := $(VENV)/.installed-dev
# The extras of pyproject.toml the tests need on top of the lean install (not `bench`: MuJoCo).
TEST_EXTRAS := dev,docs,toppra,sweep,tune,ray
CARGO   ?= cargo
OUT     ?= out/paper
WHEELS  := target/wheels
SITE    := target/site
# Where cargo puts its output (honours CARGO_TARGET_DIR like cargo does).
CARGO_TARGET := $(or $(CARGO_TARGET_DIR),target)
export PROPTEST_CASES ?= 256
export HYPOTHESIS_PROFILE ?= ci
# Workers of the Python suite (pytest-xdist): CI has 2 cores.
PYTEST_WORKERS ?= 2

.PHONY: setup setup-dev build test test-rust test-python test-c test-examples install demo bench \
	wheel test-wheel package docs test-docs clean

setup: $(LEAN)

# A fresh venv with maturin and the package installed in place (with the `trajscale` script) and its
# lean dependencies; redone when pyproject changes.
$(LEAN): pyproject.toml
	python3 -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip 'maturin>=1.5,<2'
	$(VENV)/bin/maturin develop --release -q
	rm -f $(DEV)
	touch $(LEAN)

# The extras the tests need, on top.
setup-dev: $(DEV)
$(DEV): $(LEAN)
	$(VENV)/bin/maturin develop --release -E $(TEST_EXTRAS) -q
	touch $(DEV)

# Rebuild the native module in place (incremental) so Python always sees the current Rust code.
build: $(LEAN)
	$(VENV)/bin/maturin develop --release --skip-install -q

test: build test-rust test-python test-c test-examples test-wheel package test-docs

# The Python adapters have no Rust tests; the Python suite tests them through the built module.
test-rust:
	$(CARGO) test --workspace --exclude trajscale-py --release

test-python: build $(DEV)
	$(PY) -m pytest -q -n $(PYTEST_WORKERS) --durations=15 tests/python

# The C and C++ tests and the C and C++ examples in examples/.
test-c: $(DEV)
	$(MAKE) -C crates/trajscale-c/tests CARGO=$(CARGO) CMAKE=$(abspath $(VENV))/bin/cmake

# Every example in examples/ (Python, Rust via cargo, C and C++ as test-c built them); the mirrored
# ones must print the same output in every language.
test-examples: build $(DEV) test-c
	$(PY) tests/examples/run_examples.py

# The C/C++ package (libtrajscale.a/.so, trajscale.h, trajscale.hpp, the CMake package trajscale::trajscale)
# into PREFIX, through cmake (from the venv unless CMAKE is given).
PREFIX  ?= /usr/local
CMAKE   ?= $(VENV)/bin/cmake
install: $(if $(filter $(VENV)/bin/cmake,$(CMAKE)),$(DEV))
	$(CMAKE) -S crates/trajscale-c -B target/cmake
	$(CMAKE) --build target/cmake
	$(CMAKE) --install target/cmake --prefix $(PREFIX)

demo: build
	$(VENV)/bin/trajscale reproduce --out $(OUT)

# A stripped abi3 wheel (one for every CPython >= 3.10) in target/wheels/.
wheel: $(LEAN)
	rm -rf $(WHEELS)
	$(VENV)/bin/maturin build --release --strip -q -o $(WHEELS)

# The wheel as a user gets it: installed alone (lean) into a fresh venv, then checked from outside the
# repository: every data file present, every module imports, the CLI's main commands run.
WHEEL_VENV := target/wheel-venv
test-wheel: wheel
	rm -rf $(WHEEL_VENV)
	python3 -m venv $(WHEEL_VENV)
	$(WHEEL_VENV)/bin/python -m pip install -q $(WHEELS)/*.whl
	cd /tmp && $(abspath $(WHEEL_VENV))/bin/python $(abspath tests/wheel/check_wheel.py) $(abspath $(WHEELS))/*.whl

# The core and scenario crates as crates.io would get them (no build: the scenario crate's dependency on
# the core is resolved from the packaged core).
package:
	$(CARGO) package -p trajscale -p trajscale-scenario --no-verify --allow-dirty -q

# The documentation site in target/site/: docs/*.md, the Python API reference (docstrings and stubs, by
# mkdocstrings) and rustdoc of the crates under rust/; warnings are errors.
docs: $(DEV)
	RUSTDOCFLAGS="-D warnings" $(CARGO) doc --no-deps -q -p trajscale -p trajscale-scenario
	NO_MKDOCS_2_WARNING=1 $(VENV)/bin/mkdocs build --strict -q
	rm -rf $(SITE)/rust && cp -r $(CARGO_TARGET)/doc $(SITE)/rust

# The built site in a headless browser (Debian's chromium, installed when missing): every page renders
# and every internal link resolves.
test-docs: docs
	@command -v chromium > /dev/null || (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium > /dev/null)
	$(PY) tests/docs/check_site.py $(SITE)

bench: build $(DEV)
	$(CARGO) bench -p trajscale
	$(VENV)/bin/maturin develop --release -E bench -q
	$(PY) benchmarks/dynamics_speed.py
	$(PY) benchmarks/python_update.py
	$(PY) benchmarks/simulation_speed.py
	$(PY) benchmarks/sweep_speed.py
	$(PY) benchmarks/tune_speed.py

clean:
	rm -rf target $(VENV) out
