# The C and C++ side of trajscale's tests: builds the crate (release); compiles the C tests, the C++
# test (as C++17 and C++20) and the numbered examples (examples/*.c, *.cpp) against the committed headers with
# strict warnings and runs them; runs the C and C++ tests again under AddressSanitizer (with leak
# detection) and UndefinedBehaviorSanitizer; installs the CMake package into a temporary prefix and
# builds and runs the out-of-tree consumer in cmake_consumer/. From the repository root:
# `make -C crates/trajscale-c/tests CARGO=cargo CMAKE=.venv/bin/cmake` (= `make test-c`).

CARGO      ?= cargo
CMAKE      ?= cmake
CC         := gcc
CXX        := g++
CRATE      := ..
ROOT       := ../../..
EXAMPLES   := $(ROOT)/examples
# Where cargo puts its output (honours CARGO_TARGET_DIR like cargo does).
TARGET_DIR ?= $(if $(CARGO_TARGET_DIR),$(CARGO_TARGET_DIR),$(ROOT)/target)
LIB        := $(TARGET_DIR)/release/libtrajscale.a
BUILD      := $(CRATE)/build
WARN       := -Wall -Wextra -Werror -pedantic
CFLAGS     := -std=c11 $(WARN) -O2 -g -I$(CRATE)/include
CXXFLAGS   := $(WARN) -O2 -g -I$(CRATE)/include
SANITIZE   := -O1 -g -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all
LDLIBS     := -lm -lpthread -ldl
# Leak detection stays on; any sanitizer report fails the run.
SAN_ENV    := ASAN_OPTIONS=detect_leaks=1:abort_on_error=0 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1

HEADERS    := $(CRATE)/include/trajscale.h $(CRATE)/include/trajscale.hpp check.h
C_EXAMPLES := $(patsubst $(EXAMPLES)/%.c,$(BUILD)/c/%,$(wildcard $(EXAMPLES)/[0-9]*.c))
CPP_EXAMPLES := $(patsubst $(EXAMPLES)/%.cpp,$(BUILD)/cpp/%,$(wildcard $(EXAMPLES)/[0-9]*.cpp))
TESTS      := $(BUILD)/test_c $(BUILD)/test_governor $(BUILD)/test_poses $(BUILD)/test_cpp17 $(BUILD)/test_cpp20
SAN_TESTS  := $(BUILD)/test_c_sanitized $(BUILD)/test_governor_sanitized $(BUILD)/test_poses_sanitized \
              $(BUILD)/test_cpp_sanitized

.PHONY: all lib run sanitize cmake-consumer clean

all: run sanitize cmake-consumer

# Always ask cargo: it knows whether the library is up to date.
lib:
	$(CARGO) build --release -p trajscale-c

$(LIB): lib

$(BUILD)/c $(BUILD)/cpp:
	mkdir -p $@

$(BUILD)/test_c: test_trajscale.c $(HEADERS) $(LIB) | $(BUILD)/c
	$(CC) $(CFLAGS) $< $(LIB) $(LDLIBS) -o $@

$(BUILD)/test_governor: test_governor.c $(HEADERS) $(LIB) | $(BUILD)/c
	$(CC) $(CFLAGS) $< $(LIB) $(LDLIBS) -o $@

$(BUILD)/test_poses: test_poses.c $(HEADERS) $(LIB) | $(BUILD)/c
	$(CC) $(CFLAGS) $< $(LIB) $(LDLIBS) -o $@

$(BUILD)/test_cpp%: test_trajscale.cpp $(HEADERS) $(LIB) | $(BUILD)/cpp
	$(CXX) -std=c++$* $(CXXFLAGS) $< $(LIB) $(LDLIBS) -o $@

$(BUILD)/test_c_sanitized: test_trajscale.c $(HEADERS) $(LIB) | $(BUILD)/c
	$(CC) -std=c11 $(WARN) -I$(CRATE)/include $(SANITIZE) $< $(LIB) $(LDLIBS) -o $@

$(BUILD)/test_governor_sanitized: test_governor.c $(HEADERS) $(LIB) | $(BUILD)/c
	$(CC) -std=c11 $(WARN) -I$(CRATE)/include $(SANITIZE) $< $(LIB) $(LDLIBS) -o $@

$(BUILD)/test_poses_sanitized: test_poses.c $(HEADERS) $(LIB) | $(BUILD)/c
	$(CC) -std=c11 $(WARN) -I$(CRATE)/include $(SANITIZE) $< $(LIB) $(LDLIBS) -o $@

$(BUILD)/test_cpp_sanitized: test_trajscale.cpp $(HEADERS) $(LIB) | $(BUILD)/cpp
	$(CXX) -std=c++17 $(WARN) -I$(CRATE)/include $(SANITIZE) $< $(LIB) $(LDLIBS) -o $@

$(BUILD)/c/%: $(EXAMPLES)/%.c $(HEADERS) $(LIB) | $(BUILD)/c
	$(CC) $(CFLAGS) $< $(LIB) $(LDLIBS) -o $@

$(BUILD)/cpp/%: $(EXAMPLES)/%.cpp $(HEADERS) $(LIB) | $(BUILD)/cpp
	$(CXX) -std=c++17 $(CXXFLAGS) $< $(LIB) $(LDLIBS) -o $@

run: $(TESTS) $(C_EXAMPLES) $(CPP_EXAMPLES)
	@set -e; for example in $(C_EXAMPLES) $(CPP_EXAMPLES); do echo "== $$example"; $$example; done
	@set -e; for test in $(TESTS); do echo "== $$test"; $$test; done

sanitize: $(SAN_TESTS)
	@set -e; for test in $(SAN_TESTS); do echo "== $$test (ASan + UBSan)"; $(SAN_ENV) $$test; done

# The package as a user gets it: configured, built (cargo, incremental) and installed into a fresh
# prefix; then an out-of-tree project finds it with find_package(trajscale CONFIG REQUIRED).
CMAKE_DIR := $(abspath $(BUILD))/cmake
cmake-consumer: lib
	rm -rf $(CMAKE_DIR)
	$(CMAKE) -S $(CRATE) -B $(CMAKE_DIR)/package -DTRAJSCALE_CARGO_TARGET_DIR=$(abspath $(TARGET_DIR)) > /dev/null
	$(CMAKE) --build $(CMAKE_DIR)/package > /dev/null
	$(CMAKE) --install $(CMAKE_DIR)/package --prefix $(CMAKE_DIR)/prefix
	$(CMAKE) -S cmake_consumer -B $(CMAKE_DIR)/consumer -DCMAKE_PREFIX_PATH=$(CMAKE_DIR)/prefix > /dev/null
	$(CMAKE) --build $(CMAKE_DIR)/consumer > /dev/null
	$(CMAKE_DIR)/consumer/consumer_plugin
	$(CMAKE_DIR)/consumer/consumer_shared
	$(CMAKE_DIR)/consumer/consumer_c

clean:
	rm -rf $(BUILD)
