# The C side of trajscale's tests: builds the crate (release), compiles the C test and the numbered
# examples against the committed header with strict warnings, links the static library and runs
# them. From the repository root: `make -C crates/trajscale-c/tests CARGO=cargo` (= `make test-c`).

CARGO      ?= cargo
CC         := gcc
CRATE      := ..
ROOT       := ../../..
# Where cargo puts its output (honours CARGO_TARGET_DIR like cargo does).
TARGET_DIR ?= $(if $(CARGO_TARGET_DIR),$(CARGO_TARGET_DIR),$(ROOT)/target)
LIB        := $(TARGET_DIR)/release/libtrajscale.a
BUILD      := $(CRATE)/build
CFLAGS     := -std=c11 -Wall -Wextra -Werror -pedantic -O2 -g -I$(CRATE)/include
LDLIBS     := -lm -lpthread -ldl

EXAMPLES   := $(patsubst $(CRATE)/examples/%.c,$(BUILD)/%,$(wildcard $(CRATE)/examples/[0-9]*.c))
HEADER     := $(CRATE)/include/trajscale.h

.PHONY: all lib run clean

all: run

# Always ask cargo: it knows whether the library is up to date.
lib:
	$(CARGO) build --release -p trajscale-c

$(LIB): lib

$(BUILD):
	mkdir -p $@

$(BUILD)/test_trajscale: test_trajscale.c $(HEADER) $(LIB) | $(BUILD)
	$(CC) $(CFLAGS) $< $(LIB) $(LDLIBS) -o $@

$(BUILD)/test_governor: test_governor.c $(HEADER) $(LIB) | $(BUILD)
	$(CC) $(CFLAGS) $< $(LIB) $(LDLIBS) -o $@

$(BUILD)/%: $(CRATE)/examples/%.c $(HEADER) $(LIB) | $(BUILD)
	$(CC) $(CFLAGS) $< $(LIB) $(LDLIBS) -o $@

run: $(BUILD)/test_trajscale $(BUILD)/test_governor $(EXAMPLES)
	@set -e; for example in $(EXAMPLES); do echo "== $$example"; $$example; done
	$(BUILD)/test_trajscale
	$(BUILD)/test_governor

clean:
	rm -rf $(BUILD)
