# gridtrace - multiprocessor ray tracer after Cleary, Wyvill, Birtwistle & Vatti (1983)
#
# Settings
CC      ?= cc
CFLAGS  ?= -O2 -g
WARN    := -std=c99 -Wall -Wextra -Wshadow -Wstrict-prototypes -Wmissing-prototypes
# The layers (docs/architecture.md, "Layers"): each directory is compiled
# with the include path of what it may see and no more, so a header of a
# layer above it is not found and the build fails: protocol/ sees itself;
# firmware/ sees protocol/; sim/ sees firmware/ and protocol/; host/ (and
# the tests) see everything. make test also runs tests/tools/check_layers.py
# over every quoted #include (tests/integration/test_layers.sh).
PROTO_CPPFLAGS := -Iprotocol
FW_CPPFLAGS    := -Iprotocol -Ifirmware
SIM_CPPFLAGS   := -D_POSIX_C_SOURCE=200809L -Iprotocol -Ifirmware -Isim
CPPFLAGS_ALL := $(SIM_CPPFLAGS) -Ihost $(shell pkg-config --cflags libusb-1.0 hidapi-libusb 2>/dev/null || echo -I/usr/include/libusb-1.0 -I/usr/include/hidapi)
LDLIBS  := -pthread -lpng -ldl -lm $(shell pkg-config --libs libusb-1.0 hidapi-libusb 2>/dev/null || echo -lusb-1.0 -lhidapi-libusb)
# cairo draws the charts (host/gt_plot.c); the fallbacks hold while deps has
# not installed it yet (make expands these before deps runs)
CPPFLAGS_ALL += $(shell pkg-config --cflags cairo 2>/dev/null || echo -I/usr/include/cairo)
LDLIBS  += $(shell pkg-config --libs cairo 2>/dev/null || echo -lcairo)
PYTHON  ?= python3
BUILD   := build

# make test SAN=1: every host-side program (tool, simulator, native node,
# unit tests) built with AddressSanitizer and UndefinedBehaviorSanitizer in
# build/san, and the whole suite run against it (tests/run.sh fails if any
# sanitizer wrote a report, whatever the exit status the test expected).
# The 68000 image is cross-compiled and not instrumented: build/san/m68k
# is a link to build/m68k.
SAN ?= 0
ifeq ($(SAN),1)
BUILD   := build/san
SAN_FLAGS := -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
# GT_SIM_CHECK_NEXT: the in-process array checks, after every host message,
# that its shortcut to the next event gives the full walk's answer
# (docs/timing.md, "Windows"), over the whole suite
CFLAGS  := -O1 -g $(SAN_FLAGS) -DGT_SIM_CHECK_NEXT
endif

# The fixed-point firmware, protocol and simulator as the host runs them
# (the in-process array, the native node): -O3, which inlines the kernels'
# helpers into the ray search and unrolls their per-axis loops (measured
# with callgrind at 257x257: 15% fewer instructions on SPD rings-7, 10% on
# teapot-12). The same C, so the same results; not for the sanitizer build.
FAST_OPT := $(if $(filter 1,$(SAN)),,-O3)

# Profile-guided optimisation of the host's two builds (PGO=1, the default;
# never with SAN=1): the fixed-point and reference objects are compiled
# twice, first with -fprofile-generate into $(BUILD)/pgo-gen, whose two
# programs render the training set (bench/pgo_train.sh, a few seconds),
# then in $(BUILD)/fx and $(BUILD)/ref with -fprofile-use, reading the
# counts the training left. The same C and the same arithmetic: no result
# changes (the tests run on these objects), only the code's layout and
# inlining (docs/architecture.md, "The host's faster forms"). PGO=0
# builds once, which is quicker while editing. The training is one thread
# (--threads 1), so its counts, and with them the build, are the same every
# time.
# GCC's profile format only (clang needs llvm-profdata in between): with
# another compiler (make CC=clang) the build is the plain one.
CC_IS_GCC := $(shell $(CC) -v 2>&1 | grep -q '^gcc version' && echo 1)
PGO ?= $(if $(filter 1,$(SAN)),0,$(if $(CC_IS_GCC),1,0))
PGO_USE := $(if $(filter 1,$(PGO)),-fprofile-use -fprofile-partial-training -fprofile-correction -Wno-missing-profile)

# firmware/ must not use floating point: the fixed-point build is compiled
# with -mgeneral-regs-only on x86-64 so any float/double is a compile error.
FW_NOFLOAT := $(shell $(CC) -mgeneral-regs-only -x c -c /dev/null -o /dev/null 2>/dev/null && echo -mgeneral-regs-only)

PROTO_SRC := $(wildcard protocol/*.c)
FW_SRC    := $(wildcard firmware/*.c)
SIM_SRC   := $(wildcard sim/*.c)
HOST_SRC  := $(filter-out host/main.c,$(wildcard host/*.c))

# Fixed-point (node) build and double-precision reference build of the same
# sources. GT_REFERENCE switches the node's scalar types to double.
FX_OBJ  := $(patsubst %.c,$(BUILD)/fx/%.o,$(PROTO_SRC) $(FW_SRC) $(SIM_SRC) $(HOST_SRC))
REF_OBJ := $(patsubst %.c,$(BUILD)/ref/%.o,$(PROTO_SRC) $(FW_SRC) $(SIM_SRC) $(HOST_SRC))

TEST_SRC := $(wildcard tests/unit/test_*.c)
TEST_BIN := $(patsubst tests/unit/%.c,$(BUILD)/tests/%,$(TEST_SRC))

.PHONY: all deps deps-bench demo test bench clean format check-format format-list install
all: $(BUILD)/gridtrace $(BUILD)/gridtrace-reference $(BUILD)/gridtrace-node $(TEST_BIN) $(BUILD)/pngdiff

# $(call compile_rule,OBJ-PREFIX,SRC-PREFIX,FLAGS): OBJ-PREFIX%.o from
# SRC-PREFIX%.c with FLAGS, one rule per layer and build (fx, ref, node);
# make takes the rule of the longest prefix that matches
define compile_rule
$(1)%.o: $(2)%.c
	@mkdir -p $$(dir $$@)
	$$(CC) $$(CFLAGS) $$(WARN) $(3) -MMD -MP -c $$< -o $$@
endef
# $(call host_rules,PREFIX,PROFILE-FLAGS): the fixed-point and reference
# objects under PREFIX (the build itself, or the instrumented one)
define host_rules
$(call compile_rule,$(1)fx/firmware/,firmware/,$$(FAST_OPT) $$(FW_CPPFLAGS) $$(FW_NOFLOAT) $(2))
$(call compile_rule,$(1)fx/sim/,sim/,$$(FAST_OPT) $$(SIM_CPPFLAGS) $(2))
$(call compile_rule,$(1)fx/protocol/,protocol/,$$(FAST_OPT) $$(PROTO_CPPFLAGS) $$(FW_NOFLOAT) $(2))
$(call compile_rule,$(1)fx/,,$$(CPPFLAGS_ALL) $(2))
$(call compile_rule,$(1)ref/,,$$(CPPFLAGS_ALL) -DGT_REFERENCE=1 $(2))
$(call compile_rule,$(1)ref/protocol/,protocol/,$$(PROTO_CPPFLAGS) -DGT_REFERENCE=1 $(2))
$(call compile_rule,$(1)ref/firmware/,firmware/,$$(FW_CPPFLAGS) -DGT_REFERENCE=1 $(2))
$(call compile_rule,$(1)ref/sim/,sim/,$$(SIM_CPPFLAGS) -DGT_REFERENCE=1 $(2))
endef
$(eval $(call host_rules,$(BUILD)/,$$(PGO_USE)))

ifeq ($(PGO),1)
PGO_GEN := $(BUILD)/pgo-gen
PGO_GEN_FX := $(patsubst $(BUILD)/%,$(PGO_GEN)/%,$(FX_OBJ) $(BUILD)/fx/host/main.o)
PGO_GEN_REF := $(patsubst $(BUILD)/%,$(PGO_GEN)/%,$(REF_OBJ) $(BUILD)/ref/host/main.o)
$(eval $(call host_rules,$(PGO_GEN)/,-fprofile-generate))
$(PGO_GEN)/gridtrace: $(PGO_GEN_FX)
	$(CC) $(CFLAGS) -fprofile-generate -o $@ $^ $(LDLIBS)
$(PGO_GEN)/gridtrace-reference: $(PGO_GEN_REF)
	$(CC) $(CFLAGS) -fprofile-generate -o $@ $^ $(LDLIBS)
# a new training forgets the old counts (gcov would add to them), then
# hands each object's counts to the object of the same name in the build
$(BUILD)/pgo.stamp: $(PGO_GEN)/gridtrace $(PGO_GEN)/gridtrace-reference bench/pgo_train.sh
	@find $(PGO_GEN) -name '*.gcda' -delete
	@echo "pgo: training (bench/pgo_train.sh)"
	@bash bench/pgo_train.sh $(PGO_GEN)/gridtrace $(PGO_GEN)/gridtrace-reference
	@cd $(PGO_GEN) && find . -name '*.gcda' | while read -r f; do \
	  mkdir -p "../$${f%/*}" && cp "$$f" "../$$f"; done
	@touch $@
$(FX_OBJ) $(REF_OBJ) $(BUILD)/fx/host/main.o $(BUILD)/ref/host/main.o: $(BUILD)/pgo.stamp
-include $(PGO_GEN_FX:.o=.d) $(PGO_GEN_REF:.o=.d)
endif

$(BUILD)/libgt.a: $(FX_OBJ)
	@rm -f $@
	ar rcs $@ $^

$(BUILD)/libgt-ref.a: $(REF_OBJ)
	@rm -f $@
	ar rcs $@ $^

$(BUILD)/gridtrace: $(BUILD)/fx/host/main.o $(BUILD)/libgt.a
	$(CC) $(CFLAGS) -o $@ $^ $(LDLIBS)

$(BUILD)/gridtrace-reference: $(BUILD)/ref/host/main.o $(BUILD)/libgt-ref.a
	$(CC) $(CFLAGS) -o $@ $^ $(LDLIBS)

$(BUILD)/tests/%: tests/unit/%.c $(BUILD)/libgt.a tests/unit/gt_test.h tests/unit/gt_vectors.h
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) $(WARN) -Wno-missing-prototypes $(CPPFLAGS_ALL) -Itests/unit -o $@ $< $(BUILD)/libgt.a $(LDLIBS)

# The node program as its own process (native twin of the 68000 image):
# firmware + byte-stream port + POSIX platform.
NODE_SRC := $(FW_SRC) $(PROTO_SRC) $(wildcard firmware/port/stream/*.c)
NODE_OBJ := $(patsubst %.c,$(BUILD)/node/%.o,$(NODE_SRC)) $(BUILD)/node/firmware/port/posix/gt_plat_posix.o
$(eval $(call compile_rule,$(BUILD)/node/firmware/port/posix/,firmware/port/posix/,-D_POSIX_C_SOURCE=200809L $$(FW_CPPFLAGS) -Ifirmware/port))
$(eval $(call compile_rule,$(BUILD)/node/,,$$(FAST_OPT) $$(FW_CPPFLAGS) -Ifirmware/port -Ifirmware/port/posix $$(FW_NOFLOAT)))
$(eval $(call compile_rule,$(BUILD)/node/protocol/,protocol/,$$(FAST_OPT) $$(PROTO_CPPFLAGS) $$(FW_NOFLOAT)))
$(BUILD)/gridtrace-node: $(NODE_OBJ)
	$(CC) $(CFLAGS) -o $@ $^

$(BUILD)/pngdiff: tests/tools/pngdiff.c
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) $(WARN) -o $@ $< $(LDLIBS)

# the convergence plot of docs/sampling.md (bench/sampling/convergence.sh)
$(BUILD)/plot-convergence: bench/sampling/plot_convergence.c $(BUILD)/libgt.a
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) $(WARN) $(CPPFLAGS_ALL) -o $@ $< $(BUILD)/libgt.a $(LDLIBS)

# main.o is not in FX_OBJ/REF_OBJ (main.c is not in the library): list its
# dependency files too, or a changed header would leave a stale main.o
-include $(FX_OBJ:.o=.d) $(REF_OBJ:.o=.d) $(NODE_OBJ:.o=.d) $(BUILD)/fx/host/main.d $(BUILD)/ref/host/main.d

# the node firmware for a plain 68000: firmware, size, check-68000
include firmware/port/m68k/build.mk
# From the main Makefile those targets install what they need first (the
# cross compiler, qemu): every 68000 object waits for deps (order-only, so
# a satisfied deps rebuilds nothing). build.mk alone (make -f) has no deps.
$(M68K_NODE_OBJ) $(M68K_MIN_C_OBJ) $(M68K_BUILD)/tests/test_helpers.o: | deps
size check-68000: deps
# the board port's node images, for the cycle-exact array on Musashi
include firmware/port/board/build.mk
$(BOARD_OBJ): | deps
# 68000 cycle benchmarks: bench-68k, with the clock's cost table (the board
# images and the tool are there: below)
BENCH68K_CLOCK := 1
include bench/m68k/bench.mk
# the cross compiler (deps) before any bench object, machine68k (deps-bench)
# before the bench runs
$(foreach o,$(BENCH68K_OPTS),$(BENCH68K_OBJ_$(o))) $(BENCH68K_SFTEST): | deps
bench-68k: | deps-bench
# ... and the clock's cost table, fitted to the cycle-exact array of board images
bench-68k: board-images all
include tests/fuzz/fuzz.mk

# ---- the two commands ----
# deps: Debian packages and PyPI only; quiet when everything is present.
DEB_PKGS := gcc make libpng-dev zlib1g-dev libosmesa6-dev libusb-1.0-0-dev libhidapi-dev \
            gcc-m68k-linux-gnu binutils-m68k-linux-gnu qemu-user-static groff-base \
            libcairo2-dev fonts-dejavu-core clang-format valgrind
# $(call install_debs,TARGET,PACKAGES): apt-get the packages not installed
# yet (sudo when not root), saying which; nothing at all when all are there
define install_debs
	@missing=""; for p in $(2); do \
	  dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "install ok installed" || missing="$$missing $$p"; \
	done; \
	if [ -n "$$missing" ]; then \
	  echo "$(1): installing$$missing"; \
	  SUDO=; [ "$$(id -u)" -ne 0 ] && SUDO=sudo; \
	  $$SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -qq $$missing >/dev/null; \
	fi
endef
deps:
	$(call install_debs,deps,$(DEB_PKGS))
	@$(PYTHON) -c "import pytest" 2>/dev/null || { echo "deps: installing pytest"; $(PYTHON) -m pip install -q pytest; }
	@$(PYTHON) -c "import serial" 2>/dev/null || { echo "deps: installing pyserial"; $(PYTHON) -m pip install -q pyserial; }

demo: deps all
	$(BUILD)/gridtrace render scenes/demo.nff -o demo.png --array 10x10 --size 256x256 --stats $(BUILD)/demo-stats.json

test: deps deps-bench all firmware board-images $(if $(filter 1,$(SAN)),$(BUILD)/m68k)
	@GT_BUILD=$(BUILD) SAN=$(SAN) bash tests/run.sh

ifeq ($(SAN),1)
# the sanitized build runs the same 68000 image (see SAN above)
$(BUILD)/m68k:
	@mkdir -p $(BUILD)
	ln -sfn ../m68k $@
endif

bench: deps deps-bench all firmware
	@bash bench/run.sh

# machine68k (Musashi, from PyPI) for the cycle counts; builds from source.
# Tachyon (Debian's tachyon-bin-nox, one thread) is the yardstick make bench
# times the nodes against; perf (linux-perf) profiles the 10x10 array for
# bench/wall_bound.sh.
BENCH_DEB_PKGS := tachyon-bin-nox linux-perf
deps-bench:
	$(call install_debs,deps-bench,$(BENCH_DEB_PKGS))
	@$(PYTHON) -c "import machine68k" 2>/dev/null || { echo "deps: installing machine68k"; $(PYTHON) -m pip install -q machine68k; }

# every C file of the project: the layers, the ports, the tests' and the
# benchmarks' own programs (make test checks them: test_format.sh)
FORMAT_SRC = $(wildcard */*.c */*.h firmware/port/*/*.c firmware/port/*/*.h tests/*/*.c tests/*/*.h \
  bench/*/*.c bench/*/*.h)
format:
	clang-format -i $(FORMAT_SRC)

check-format: deps
	clang-format --dry-run --Werror $(FORMAT_SRC)

format-list:
	@echo $(FORMAT_SRC)

# ---- the installable library: make install PREFIX=DIR ----
# libgridtrace.a holds what a program of its own can use: the protocol
# codecs (packets, set-up records, host messages, frames, the host link,
# run-length pixels) and the fixed-point kernels and node of firmware/ (the
# node needs a port: gt_port.h says what to provide). Its public headers
# are protocol/*.h and firmware/*.h, installed flat in include/gridtrace/ so
# their own #include "gt_x.h" lines resolve; programs write
# #include <gridtrace/gt_wire.h> and build with
# `pkg-config --cflags --libs gridtrace`. The tool looks for its node
# programs next to itself (a build tree) or in PREFIX/lib/gridtrace.
# Like demo and test, it installs what the build needs first (deps).
PREFIX  ?= /usr/local
# the version the tool's --version prints (one definition, beside the
# firmware version in gt_node.h)
GT_VERSION_HEADER := firmware/gt_node.h
GT_VERSION := $(shell sed -n 's/^\#define GT_VERSION "\(.*\)"/\1/p' $(GT_VERSION_HEADER))
LIBGT_OBJ := $(patsubst %.c,$(BUILD)/fx/%.o,$(PROTO_SRC) $(FW_SRC))
# gt_kernel*.h are the kernels' private scalar helpers (one set per build,
# included by the kernel sources only): not part of the library's interface
PUBLIC_HEADERS := $(filter-out firmware/gt_kernel%,$(wildcard protocol/*.h firmware/*.h))

$(BUILD)/libgridtrace.a: $(LIBGT_OBJ)
	@rm -f $@
	ar rcs $@ $^

# written again on every install: it names PREFIX, which the last install
# may have given otherwise (a file older than its prerequisites only would
# keep the old prefix)
.PHONY: FORCE
$(BUILD)/gridtrace.pc: FORCE
	@mkdir -p $(dir $@)
	@printf '%s\n' 'prefix=$(PREFIX)' 'exec_prefix=$${prefix}' 'libdir=$${prefix}/lib' \
	  'includedir=$${prefix}/include' '' 'Name: gridtrace' \
	  'Description: fixed-point ray tracing kernels and the wire protocol of a ray-tracing processor array' \
	  'Version: $(GT_VERSION)' 'Cflags: -I$${includedir}' 'Libs: -L$${libdir} -lgridtrace' > $@

install: deps all firmware $(BUILD)/libgridtrace.a $(BUILD)/gridtrace.pc
	install -d $(DESTDIR)$(PREFIX)/bin $(DESTDIR)$(PREFIX)/lib/gridtrace/m68k \
	  $(DESTDIR)$(PREFIX)/lib/pkgconfig $(DESTDIR)$(PREFIX)/include/gridtrace \
	  $(DESTDIR)$(PREFIX)/share/man/man1
	install -m 755 $(BUILD)/gridtrace $(BUILD)/gridtrace-reference $(DESTDIR)$(PREFIX)/bin/
	install -m 755 $(BUILD)/gridtrace-node $(DESTDIR)$(PREFIX)/lib/gridtrace/
	install -m 644 $(M68K_ELF) $(M68K_MIN_ELF) $(DESTDIR)$(PREFIX)/lib/gridtrace/m68k/
	install -m 644 $(BUILD)/libgridtrace.a $(DESTDIR)$(PREFIX)/lib/
	install -m 644 $(BUILD)/gridtrace.pc $(DESTDIR)$(PREFIX)/lib/pkgconfig/
	install -m 644 $(PUBLIC_HEADERS) $(DESTDIR)$(PREFIX)/include/gridtrace/
	install -m 644 docs/gridtrace.1 $(DESTDIR)$(PREFIX)/share/man/man1/

clean:
	rm -rf $(BUILD)
