# bench/m68k/bench.mk - `make bench-68k`: 68000 cycle counts of the node's
# kernels, fixed point against soft float, measured on a Musashi core
# (machine68k from PyPI) and written to bench/results/cycles-68000.md.
#
# Include it from the main Makefile (`include bench/m68k/bench.mk`), or use
# it alone: `make -f bench/m68k/bench.mk bench-68k`.
#
# Needs: gcc-m68k-linux-gnu binutils-m68k-linux-gnu (Debian) and
# `python3 -m pip install machine68k` (PyPI). Nothing here runs at parse
# time and only BENCH68K_* variables and the bench-68k* targets are
# defined, so including this file changes nothing else in the build.
#
# What it does:
#  1. builds and runs the host test of the 68000 soft-float routines
#     (bench/m68k/test_softfloat.c: bit-exact against the host's float);
#  2. builds one freestanding 68000 image per optimisation level in
#     BENCH68K_OPTS: the firmware's kernels and node (firmware/*.c,
#     protocol/gt_wire.c, gt_mailbox.c, gt_rle.c, gt_hostmsg.c), the firmware's 68000
#     start-up, helpers and kernels (firmware/port/m68k: crt0.S, mulsi3.S,
#     gt_fx68k.S, libgcc68k.c, m68k.ld), the float kernels
#     and our soft float;
#  3. rejects any instruction a 68000 cannot execute in those images;
#  4. runs bench/m68k/run_bench.py, which loads the images into machine68k,
#     times every kernel, prints `... cycles` lines and writes the table;
#  5. with BENCH68K_CLOCK set: fits the clock's cost table to cycle-exact
#     array runs and compares the clock with them (below).

BENCH68K_SAVED_DEFAULT_GOAL := $(.DEFAULT_GOAL)

BENCH68K_CROSS ?= m68k-linux-gnu-
BENCH68K_CC ?= $(BENCH68K_CROSS)gcc
BENCH68K_OBJCOPY ?= $(BENCH68K_CROSS)objcopy
BENCH68K_OBJDUMP ?= $(BENCH68K_CROSS)objdump
BENCH68K_NM ?= $(BENCH68K_CROSS)nm
BENCH68K_HOSTCC ?= cc
BENCH68K_PYTHON ?= python3
BENCH68K_BUILD ?= build/bench68k
BENCH68K_OUT ?= bench/results/cycles-68000.md
# Optimisation levels, one image each. -O2 is what the issue asks for;
# -Os is what firmware/port/m68k/build.mk ships (M68K_OPT), so the node
# projection is also given for the code that would really run. The first
# level is the main table's.
BENCH68K_OPTS ?= O2 Os
# Stack inside the image (m68k.ld's __stack_size); run_bench.py checks
# that the deepest run left the bottom of it untouched.
BENCH68K_STACK ?= 8192
# Optional: a `gridtrace render ... --stats FILE` JSON (`make demo` writes
# build/demo-stats.json); if set, the results also project that frame
# onto 10 MHz 68000 nodes.
BENCH68K_STATS ?=
# Set (the main Makefile does, having the board images and the tool):
# also run the node images as an array cycle by cycle, fit the simulator's
# cost table to those runs (sim/gt_cost_68000.c, bench/results/
# cost-68000.md: bench/m68k/fit_costs.py), rebuild the tool with it and
# compare its clock with the cycle-exact runs (bench/results/
# clock-vs-musashi.md: tests/m68k/clock_vs_musashi.py).
BENCH68K_CLOCK ?=
# What the numbers were measured on, for the results file.
BENCH68K_SOURCE ?= $$(git describe --always --dirty 2>/dev/null || echo unknown)

# The firmware's own 68000 flags (firmware/port/m68k/build.mk, M68K_CFLAGS)
# apart from the optimisation level, so the timed code is the node's code.
BENCH68K_WARN = -std=c99 -Wall -Wextra -Wshadow -Wstrict-prototypes -Wmissing-prototypes
# Plus BENCH68K_ALIGN_CFLAGS and BENCH68K_WIRE_CFLAGS, why: Debian's
# m68k-linux-gnu-gcc follows the Linux m68k ABI, which lets the compiler
# assume that unaligned word and long accesses work (true from the 68020
# on; -mstrict-align is accepted and has no effect). gcc 12 then merges
# byte-wise big-endian field accesses into single move.w/move.l at odd
# addresses, an address error on a 68000:
#  - the store-merging pass merges byte stores (gt_put_u16, put_u24 in
#    protocol/gt_wire.c; byte copies anywhere): -fno-store-merging;
#  - the bswap pass turns (p[0] << 8) | p[1] into one load (gt_get_u16,
#    gt_get_u32 and the decoders in protocol/gt_wire.c). It has no flag of
#    its own; it runs under -fexpensive-optimizations, which also runs the
#    pass that turns 16x16 products into muls.w/mulu.w, so it is turned
#    off for protocol/gt_wire.c only (which has no such products).
# run_bench.py traces every data access of one pass of each kernel and of
# the node's events and fails on an odd word or long access, so a new case
# of this shows up there.
BENCH68K_ALIGN_CFLAGS ?= -fno-store-merging
BENCH68K_WIRE_CFLAGS ?= -fno-expensive-optimizations
BENCH68K_CFLAGS = -m68000 -msoft-float -ffreestanding -nostdlib -static -g \
  -fno-jump-tables -ffunction-sections -fdata-sections $(BENCH68K_ALIGN_CFLAGS) $(BENCH68K_WARN)
# -DGT_OPT_WORK_COUNTERS=0: the node's step as the byte-stream image has
# it (firmware/port/m68k/build.mk): the kernels and passes timed here do
# not count their work.
BENCH68K_CPPFLAGS = -Iprotocol -Ifirmware -Ifirmware/port -Ifirmware/port/m68k -Ibench/m68k \
  -include firmware/port/m68k/gt_fx_m68k.h -DGT_OPT_WORK_COUNTERS=0
BENCH68K_ASFLAGS = -m68000 -Wa,--fatal-warnings
BENCH68K_LDSCRIPT = firmware/port/m68k/m68k.ld
# --require-defined: the driver calls these by address; nothing in the
# image calls them, and --gc-sections would drop them otherwise.
BENCH68K_LDFLAGS = -Wl,-T,$(BENCH68K_LDSCRIPT) -Wl,--gc-sections -Wl,--no-warn-rwx-segments -Wl,--build-id=none \
  -Wl,--defsym=__stack_size=$(BENCH68K_STACK) -Wl,--require-defined=bench_setup \
  -Wl,--require-defined=bench_node_setup -Wl,--require-defined=bench_run

# All of protocol/, as the node image has (firmware/port/m68k/build.mk,
# M68K_FW_SRC): a list by name missed protocol/gt_sample.c once.
BENCH68K_FW_SRC = $(wildcard firmware/*.c) $(wildcard protocol/*.c)
# The port's helpers and kernels (not gt_plat_m68k.c: the image makes no
# system calls).
BENCH68K_RT_C = firmware/port/m68k/libgcc68k.c
BENCH68K_RT_S = $(wildcard firmware/port/m68k/*.S)
BENCH68K_OWN_SRC = bench/m68k/bench_main.c bench/m68k/float_kernels.c bench/m68k/softfloat68k.c
# Objects also depend on this file, so a change of flags rebuilds them.
BENCH68K_HDR = bench/m68k/bench68k.h bench/m68k/softfloat68k.h bench/m68k/bench.mk

BENCH68K_IMAGES = $(foreach o,$(BENCH68K_OPTS),$(BENCH68K_BUILD)/bench-$(o).bin \
  $(BENCH68K_BUILD)/bench-$(o).sym $(BENCH68K_BUILD)/bench-$(o).check)
BENCH68K_SFTEST = $(BENCH68K_BUILD)/test_softfloat

# 68020+ mnemonics as objdump prints them (MIT syntax, no dots), and the
# 68020 addressing modes (scaled index, memory indirect). Used only when
# the shared checker tests/m68k/check_68000.sh is not there; Musashi, run
# as a 68000, also stops on most of these as illegal instructions.
BENCH68K_BAD_OPS = bsrl|bral|b(hi|ls|cc|cs|ne|eq|vc|vs|pl|mi|ge|lt|gt|le)l|mul[su]l|div[su]l|div[su]ll|extbl|bf(chg|clr|exts|extu|ffo|ins|set|tst)|cas2?[bwl]?|chk2[bwl]|cmp2[bwl]|pack|unpk|rtd|linkl|trap(t|f|hi|ls|cc|cs|ne|eq|vc|vs|pl|mi|ge|lt|gt|le)|callm|rtm|bkpt|movec|moves[bwl]?|f[a-z]+

.PHONY: bench-68k bench-68k-images

bench-68k: $(BENCH68K_IMAGES) $(BENCH68K_SFTEST)
	$(BENCH68K_SFTEST)
	@mkdir -p $(dir $(BENCH68K_OUT))
	$(BENCH68K_PYTHON) bench/m68k/run_bench.py --build $(BENCH68K_BUILD) \
	  --opts "$(BENCH68K_OPTS)" --out $(BENCH68K_OUT) \
	  --cc-version "$$($(BENCH68K_CC) --version | head -n 1)" \
	  --cflags="$(BENCH68K_CFLAGS)" --align-cflags="$(BENCH68K_ALIGN_CFLAGS)" \
	  --wire-cflags="$(BENCH68K_WIRE_CFLAGS)" --stack $(BENCH68K_STACK) \
	  --softfloat-test "$$($(BENCH68K_SFTEST) | tail -n 1)" --source "$(BENCH68K_SOURCE)" \
	  $(if $(BENCH68K_STATS),--stats $(BENCH68K_STATS))
ifneq ($(BENCH68K_CLOCK),)
	$(BENCH68K_PYTHON) bench/m68k/fit_costs.py
	$(MAKE) --no-print-directory all
	$(BENCH68K_PYTHON) tests/m68k/clock_vs_musashi.py --bench bench/results/clock-vs-musashi.md
endif

bench-68k-images: $(BENCH68K_IMAGES)

$(BENCH68K_SFTEST): bench/m68k/test_softfloat.c bench/m68k/softfloat68k.c bench/m68k/softfloat68k.h
	@mkdir -p $(dir $@)
	$(BENCH68K_HOSTCC) -std=c99 -O2 -Wall -Wextra -fno-math-errno -DSF68K_HOST -Ibench/m68k \
	  -o $@ bench/m68k/test_softfloat.c bench/m68k/softfloat68k.c -lm

# One image per optimisation level $(1).
define BENCH68K_IMAGE_RULES
BENCH68K_OBJ_$(1) = $$(patsubst %.c,$$(BENCH68K_BUILD)/$(1)/%.o,$$(BENCH68K_FW_SRC) $$(BENCH68K_RT_C) $$(BENCH68K_OWN_SRC)) \
  $$(patsubst %.S,$$(BENCH68K_BUILD)/$(1)/%.o,$$(BENCH68K_RT_S))

$$(BENCH68K_BUILD)/$(1)/%.o: %.c $$(BENCH68K_HDR)
	@mkdir -p $$(dir $$@)
	$$(BENCH68K_CC) $$(BENCH68K_CFLAGS) -$(1) $$(BENCH68K_FILE_CFLAGS) $$(BENCH68K_CPPFLAGS) -MMD -MP -c $$< -o $$@

$$(BENCH68K_BUILD)/$(1)/protocol/gt_wire.o: BENCH68K_FILE_CFLAGS = $$(BENCH68K_WIRE_CFLAGS)

$$(BENCH68K_BUILD)/$(1)/%.o: %.S
	@mkdir -p $$(dir $$@)
	$$(BENCH68K_CC) $$(BENCH68K_ASFLAGS) -c $$< -o $$@

# The soft-float routines must call nothing: an undefined symbol would be
# a routine calling itself (an operator on a float) or a helper.
$$(BENCH68K_BUILD)/$(1)/bench/m68k/softfloat68k.o: bench/m68k/softfloat68k.c $$(BENCH68K_HDR)
	@mkdir -p $$(dir $$@)
	$$(BENCH68K_CC) $$(BENCH68K_CFLAGS) -$(1) $$(BENCH68K_CPPFLAGS) -MMD -MP -c $$< -o $$@
	@u=$$$$($$(BENCH68K_NM) -u $$@); if [ -n "$$$$u" ]; then \
	  echo "$$@: the soft-float routines must be self-contained, but call:"; echo "$$$$u"; \
	  rm -f $$@; exit 1; fi

$$(BENCH68K_BUILD)/bench-$(1).elf: $$(BENCH68K_OBJ_$(1)) $$(BENCH68K_LDSCRIPT)
	$$(BENCH68K_CC) $$(BENCH68K_CFLAGS) -$(1) $$(BENCH68K_LDFLAGS) -Wl,-Map,$$@.map -o $$@ \
	  $$(BENCH68K_OBJ_$(1))

# The driver loads the raw image at __image_start (from the .sym file).
$$(BENCH68K_BUILD)/bench-$(1).bin: $$(BENCH68K_BUILD)/bench-$(1).elf
	$$(BENCH68K_OBJCOPY) -O binary $$< $$@

$$(BENCH68K_BUILD)/bench-$(1).sym: $$(BENCH68K_BUILD)/bench-$(1).elf
	$$(BENCH68K_NM) -S $$< > $$@

$$(BENCH68K_BUILD)/bench-$(1).check: $$(BENCH68K_BUILD)/bench-$(1).elf
	@if [ -f tests/m68k/check_68000.sh ]; then \
	  bash tests/m68k/check_68000.sh $$< || exit 1; \
	else \
	  bad=$$$$($$(BENCH68K_OBJDUMP) -d $$< | grep -E '^ +[0-9a-f]+:' | \
	    awk -F'\t' '{ print $$$$3 }' | \
	    grep -E '^($$(BENCH68K_BAD_OPS))( |$$$$)|:[248]\)|\)@' || true); \
	  if [ -n "$$$$bad" ]; then echo "$$<: not 68000 code:"; echo "$$$$bad" | head -20; exit 1; fi; \
	fi
	@echo "$$<: 68000 instructions only" > $$@

-include $$(BENCH68K_OBJ_$(1):.o=.d)
endef

$(foreach o,$(BENCH68K_OPTS),$(eval $(call BENCH68K_IMAGE_RULES,$(o))))

.DEFAULT_GOAL := $(BENCH68K_SAVED_DEFAULT_GOAL)
