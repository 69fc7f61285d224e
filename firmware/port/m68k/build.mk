# firmware/port/m68k/build.mk - the node firmware for a plain 68000 (MC68000,
# 10 MHz, 128 KB RAM), run under `qemu-m68k-static -cpu m68000`.
#
# Included from the main Makefile (`include firmware/port/m68k/build.mk`),
# or used alone: `make -f firmware/port/m68k/build.mk firmware`.
#   make firmware     build/m68k/gridtrace-node.elf (every feature of
#                     firmware/gt_opt.h) and build/m68k-min/
#                     gridtrace-node-min.elf (none: firmware/gt_opts_min.h)
#   make size         section sizes of both and the 128 KB budget (fails if over)
#   make check-68000  reject any instruction a 68000 cannot execute
#
# Only M68K_* variables and the three targets above are defined here, and
# nothing runs at parse time, so the main build is unaffected when the
# cross compiler is not installed.
#
# Why freestanding: Debian's m68k libc, crt1 and libgcc are built for the
# 68020 and fault on a 68000. The image is our start-up code (crt0.S), raw
# system calls (gt_plat_m68k.c) and our own arithmetic helpers
# (libgcc68k.c, mulsi3.S), linked with -nostdlib: a helper we lack is a
# link error, never a silent pull from the 68020 libgcc.

# Do not let the first rule below become the including Makefile's default
# goal; restored at the end of this file.
M68K_SAVED_DEFAULT_GOAL := $(.DEFAULT_GOAL)

M68K_CROSS ?= m68k-linux-gnu-
M68K_CC ?= $(M68K_CROSS)gcc
M68K_NM ?= $(M68K_CROSS)nm
M68K_SIZE ?= $(M68K_CROSS)size
M68K_BUILD ?= build/m68k
M68K_ELF := $(M68K_BUILD)/gridtrace-node.elf
# Options of the default image (empty: gt_opt.h's defaults). For one image
# with a feature out, e.g. tests/m68k/feature_sizes.sh:
#   make M68K_BUILD=build/m68k-x M68K_OPT_FLAGS=-DGT_OPT_CONES=0 build/m68k-x/gridtrace-node.elf
M68K_OPT_FLAGS ?=
# The minimal image: every optional feature out. The same arena
# (GT_IMAGE_RESERVE is the host's and the simulator's too); `make size`
# says how much more it could afford.
M68K_MIN_BUILD ?= build/m68k-min
M68K_MIN_ELF := $(M68K_MIN_BUILD)/gridtrace-node-min.elf
M68K_MIN_OPT_FLAGS := -DGT_OPT_FILE='"gt_opts_min.h"'
# Objects depend on this file: changed flags rebuild them.
M68K_MK := firmware/port/m68k/build.mk

# -Os, why: RAM is the node's scarcest resource. Measured on the node image
# (gcc 12.2): .text 22888 bytes at -Os against 27484 at -O2 (-17%), while a
# 2x2 96x96 render under qemu took only ~7% longer. (-Os does turn a few
# 16x16 products into __mulsi3 calls; use -O2 per file if a kernel needs it.)
M68K_OPT ?= -Os
# Link-time optimisation, why: the node is one program of many small files
# (kernels, codecs, routing, the node) whose calls cross files; with
# -flto gcc inlines and drops across them: .text 36,492 -> 33,146 bytes
# (-9%) for the same source. The helpers (libgcc68k.c) stay out of it:
# gcc calls them for arithmetic it emits after LTO has run, so they must
# be ordinary objects the linker can still find. The codec
# (protocol/gt_wire.c) stays out too: its byte-wise big-endian accessors,
# inlined by LTO into a file compiled with -fexpensive-optimizations,
# would be merged into word and long accesses at odd addresses again (see
# M68K_CFLAGS_CODEC); as an ordinary object its functions are only called.
M68K_LTO ?= -flto
# Stack reserved inside the image (m68k.ld); part of the 128 KB budget.
# 2,688 bytes, why: the deepest use measured on the node images (every
# node of the cycle-exact array, its stack filled with a pattern, whole
# renders of the SPD test scenes, the demo, and issue 17's effects: fog
# through the lens, area lights, gloss, motion) is 1,918 bytes, on SPD
# tree-1; 2,688 is 1.40 times that, and keeps the quarter that
# test_stack68k.sh wants untouched. The 1 KB it gave up of 4 KB paid for
# fog, the next 256 bytes for motion blur, the next 128 for the node's
# volume faces (issue 14; docs/architecture.md, "The 68000 image's room").
M68K_STACK_SIZE ?= 2688
# Writable sections start on a 4 KB page so qemu-user does not treat stores
# as self-modifying code (60x slower, see m68k.ld). A board build: 4. The
# padding is qemu's, not the board's: `make size` reports it apart and
# checks the image without it against the 128 KB (m68k.ld says why).
M68K_DATA_ALIGN ?= 4096
M68K_RAM_BYTES ?= 131072
# The scene arena (a static array the stream port sizes with
# GT_STREAM_ARENA). Empty: `make size` takes the largest .bss object.
M68K_ARENA_SYM ?=

# -m68000: no 68020 instructions or addressing modes (gas rejects them
#   too, so inline asm cannot slip any in).
# -msoft-float: no FPU code at all; a stray float becomes an undefined
#   __addsf3-style symbol at link time instead of an F-line instruction.
# -ffreestanding: no hosted library assumed; it implies -fno-builtin, so an
#   explicit -fno-builtin would add nothing. gcc still emits memcpy/memset
#   for struct copies and clears; libgcc68k.c provides them.
# -nostdlib -static: link nothing we did not write (used at link time;
#   gcc ignores them with -c).
# -fno-jump-tables: a switch's jump table is data inside .text; objdump
#   decodes it as instructions and the disassembly after it can lose sync,
#   which makes check-68000 unreliable. Measured cost: +16 bytes.
# -ffunction-sections -fdata-sections + --gc-sections: unused functions,
#   including unused helpers, take no RAM.
M68K_WARN = -std=c99 -Wall -Wextra -Wshadow -Wstrict-prototypes -Wmissing-prototypes
# -fno-store-merging: Debian's m68k gcc follows the Linux ABI, which allows
#   unaligned accesses (-mstrict-align has no effect), and merges byte-wise
#   big-endian stores into move.w/move.l at odd addresses: an address error
#   on a real 68000, invisible under QEMU and Musashi (found by the cycle
#   bench's traced pass). The codec also needs -fno-expensive-optimizations,
#   which stops it merging byte loads; applied to gt_wire.c only because
#   elsewhere it also stops gcc using muls.w.
M68K_CFLAGS_NOLTO = -m68000 -msoft-float -ffreestanding -nostdlib -static $(M68K_OPT) -g \
  -fno-jump-tables -ffunction-sections -fdata-sections -fno-store-merging $(M68K_WARN)
M68K_CFLAGS = $(M68K_CFLAGS_NOLTO) $(M68K_LTO)
M68K_CFLAGS_CODEC = -fno-expensive-optimizations
# -include gt_fx_m68k.h: the port's 16 x 16 products for the kernels
# (firmware/gt_kernel_fx.h, GT_PORT_MUL16), without firmware/ naming a
# port header.
M68K_CPPFLAGS = -Iprotocol -Ifirmware -Ifirmware/port -Ifirmware/port/stream -Ifirmware/port/m68k \
  -include firmware/port/m68k/gt_fx_m68k.h
M68K_ASFLAGS = -m68000 -Wa,--fatal-warnings
M68K_LDSCRIPT = firmware/port/m68k/m68k.ld
# The --defsym options come before -T: the script's defaults
# (`x = DEFINED(x) ? x : default`) are evaluated where the script is read,
# so a later --defsym would change the symbol but not the layout.
# --no-warn-rwx-segments: the image is deliberately one RWX segment (m68k.ld).
M68K_LDFLAGS = -Wl,--defsym=__stack_size=$(M68K_STACK_SIZE) \
  -Wl,--defsym=__data_align=$(M68K_DATA_ALIGN) -Wl,-T,$(M68K_LDSCRIPT) -Wl,--gc-sections \
  -Wl,--no-warn-rwx-segments -Wl,--build-id=none -Wl,-Map,$@.map

# The same sources as the native twin (build/gridtrace-node in the main
# Makefile), so the two node programs differ only in their platform file.
M68K_FW_SRC := $(wildcard firmware/*.c) $(wildcard protocol/*.c)
M68K_STREAM_SRC := $(wildcard firmware/port/stream/*.c)
M68K_RT_C_SRC := $(filter-out firmware/port/m68k/libgcc68k.c,$(wildcard firmware/port/m68k/*.c))
M68K_RT_S_SRC := $(wildcard firmware/port/m68k/*.S)

M68K_HELPERS_OBJ := $(M68K_BUILD)/firmware/port/m68k/libgcc68k.o
M68K_C_OBJ := $(patsubst %.c,$(M68K_BUILD)/%.o,$(M68K_FW_SRC) $(M68K_STREAM_SRC) $(M68K_RT_C_SRC))
M68K_S_OBJ := $(patsubst %.S,$(M68K_BUILD)/%.o,$(M68K_RT_S_SRC))
# Start-up, system calls and helpers: everything a 68000 program needs.
M68K_RT_OBJ := $(patsubst %.c,$(M68K_BUILD)/%.o,$(M68K_RT_C_SRC)) $(M68K_S_OBJ) $(M68K_HELPERS_OBJ)
M68K_NODE_OBJ := $(patsubst %.c,$(M68K_BUILD)/%.o,$(M68K_FW_SRC) $(M68K_STREAM_SRC)) $(M68K_RT_OBJ)

# The minimal image: the firmware and the stream port again with its
# options; start-up, system calls and helpers are the same objects.
M68K_MIN_C_OBJ := $(patsubst %.c,$(M68K_MIN_BUILD)/%.o,$(M68K_FW_SRC) $(M68K_STREAM_SRC))

M68K_TEST_HELPERS_ELF := $(M68K_BUILD)/tests/test_helpers.elf

.PHONY: firmware size check-68000

firmware: $(M68K_ELF) $(M68K_MIN_ELF)

# The node's work counters (firmware/gt_opt.h, GT_OPT_WORK_COUNTERS) are
# the simulator's and the cycle-exact fit's: nothing in a byte-stream
# image reads them, so these images leave them out (340 bytes of code).
# The board images (firmware/port/board/build.mk) compile the node with
# them, for the fit.
M68K_WORK_COUNTERS ?= 0
# $(call M68K_COMPILE,OPTIONS): the recipe of a firmware object of one image
M68K_COMPILE = $(M68K_CC) $(if $(filter protocol/gt_wire.c,$<),$(M68K_CFLAGS_NOLTO) $(M68K_CFLAGS_CODEC),$(M68K_CFLAGS)) \
  $(M68K_CPPFLAGS) -DGT_OPT_WORK_COUNTERS=$(M68K_WORK_COUNTERS) $(1) -MMD -MP -c $< -o $@

$(M68K_C_OBJ): $(M68K_BUILD)/%.o: %.c $(M68K_MK)
	@mkdir -p $(dir $@)
	$(call M68K_COMPILE,$(M68K_OPT_FLAGS))

$(M68K_MIN_C_OBJ): $(M68K_MIN_BUILD)/%.o: %.c $(M68K_MK)
	@mkdir -p $(dir $@)
	$(call M68K_COMPILE,$(M68K_MIN_OPT_FLAGS))

# The helpers must not call anything: an undefined symbol here would be a
# helper calling itself or one that is not 68000-safe.
$(M68K_HELPERS_OBJ): $(M68K_BUILD)/%.o: %.c $(M68K_MK)
	@mkdir -p $(dir $@)
	$(M68K_CC) $(M68K_CFLAGS_NOLTO) $(M68K_CPPFLAGS) -MMD -MP -c $< -o $@
	@u=$$($(M68K_NM) -u $@); if [ -n "$$u" ]; then \
	  echo "$@: the helpers must be self-contained, but call:"; echo "$$u"; rm -f $@; exit 1; fi

$(M68K_S_OBJ): $(M68K_BUILD)/%.o: %.S $(M68K_MK)
	@mkdir -p $(dir $@)
	$(M68K_CC) $(M68K_ASFLAGS) -c $< -o $@

$(M68K_ELF): $(M68K_NODE_OBJ) $(M68K_LDSCRIPT)
	@if [ -z "$(M68K_STREAM_SRC)" ]; then \
	  echo "$@: no firmware/port/stream/*.c: the stream port provides main()"; exit 1; fi
	$(M68K_CC) $(M68K_CFLAGS) $(M68K_LDFLAGS) -o $@ $(M68K_NODE_OBJ)

$(M68K_MIN_ELF): $(M68K_MIN_C_OBJ) $(M68K_RT_OBJ) $(M68K_LDSCRIPT)
	$(M68K_CC) $(M68K_CFLAGS) $(M68K_LDFLAGS) -o $@ $(M68K_MIN_C_OBJ) $(M68K_RT_OBJ)

# Helper self-test (tests/integration/test_m68k_helpers.sh runs it).
$(M68K_BUILD)/tests/test_helpers.o: tests/m68k/test_helpers.c $(M68K_MK)
	@mkdir -p $(dir $@)
	$(M68K_CC) $(M68K_CFLAGS) $(M68K_CPPFLAGS) -MMD -MP -c $< -o $@

# gt_kernel_fx.o: its gt_fx_udiv_sat is C, checked as the 68000 compiles it
$(M68K_TEST_HELPERS_ELF): $(M68K_BUILD)/tests/test_helpers.o $(M68K_BUILD)/firmware/gt_kernel_fx.o $(M68K_RT_OBJ) $(M68K_LDSCRIPT)
	$(M68K_CC) $(M68K_CFLAGS) $(M68K_LDFLAGS) -o $@ $(M68K_BUILD)/tests/test_helpers.o \
	  $(M68K_BUILD)/firmware/gt_kernel_fx.o $(M68K_RT_OBJ)

# The budget is measured from the linker's symbols rather than by adding
# section sizes: __image_start .. __image_end is the memory the image
# occupies (m68k.ld), and what is not a section in it is qemu's page
# padding, which a board does not have (board.ld): reported apart and not
# counted in the 128 KB. The mailbox memory (.dpram) lies outside the
# image too and is reported apart.
define M68K_SIZE_REPORT
	@$(M68K_SIZE) -A -d $(1) | grep -v -e '^\.debug' -e '^\.comment' -e '^$$'
	@elf=$(1); limit=$(M68K_RAM_BYTES); \
	sym() { v=$$($(M68K_NM) "$$elf" | awk -v s="$$1" '$$3 == s { print $$1 }'); echo $$((0x$${v:-0})); }; \
	sec() { v=$$($(M68K_SIZE) -A -d "$$elf" | awk -v s="$$1" '$$1 == s { print $$2 }'); echo $${v:-0}; }; \
	start=$$(sym __image_start); end=$$(sym __image_end); stack=$$(sym __stack_size); \
	bss_lo=$$(sym __bss_start); bss_hi=$$(sym __bss_end); \
	if [ $$end -le $$start ] || [ $$stack -eq 0 ]; then \
	  echo "FAIL size: $$elf lacks the m68k.ld image symbols"; exit 1; fi; \
	total=$$((end - start)); dpram=$$(( $$(sym __dpram_end) - $$(sym __dpram_start) )); \
	text=$$(( $$(sec .text) + $$(sec .rodata) )); data=$$(sec .data); bss=$$(sec .bss); \
	arena=$$($(M68K_NM) -S --size-sort "$$elf" | awk -v want="$(M68K_ARENA_SYM)" \
	  -v lo=$$bss_lo -v hi=$$bss_hi 'function h(x,  i, n) { n = 0; x = tolower(x); \
	    for (i = 1; i <= length(x); i++) n = n * 16 + index("0123456789abcdef", substr(x, i, 1)) - 1; \
	    return n } \
	  NF == 4 && (want != "" ? $$4 == want : (h($$1) >= lo && h($$1) < hi)) { a = h($$2) " " $$4 } \
	  END { print a }'); \
	arena_bytes=$${arena%% *}; arena_name=$${arena#* }; \
	[ -n "$$arena" ] || { arena_bytes=0; arena_name="(none)"; }; \
	pad=$$((total - text - data - bss - stack)); total=$$((total - pad)); \
	rest=$$((total - arena_bytes)); \
	echo "m68k image $$elf, node RAM $$limit bytes:"; \
	printf '  %-12s %7d\n' text+rodata $$text data $$data; \
	printf '  %-12s %7d  (arena %s %d, other statics %d)\n' bss $$bss "$$arena_name" $$arena_bytes $$((bss - arena_bytes)); \
	printf '  %-12s %7d  (M68K_STACK_SIZE)\n' stack $$stack; \
	printf '  %-12s %7d  (of qemu: outside the %d bytes, see m68k.ld; M68K_DATA_ALIGN=%s)\n' padding $$pad $$limit $(M68K_DATA_ALIGN); \
	printf '  %-12s %7d  of %d (without the padding)\n' total $$total $$limit; \
	echo "  image without the arena: $$rest bytes; an arena of up to $$((limit - rest)) bytes fits"; \
	reserve=$$(( (rest + 1023) / 1024 * 1024 )); \
	have=$$(sed -n 's/^#define GT_IMAGE_RESERVE \([0-9]*\)u.*/\1/p' firmware/gt_config.h); \
	echo "  a reserve of $$reserve bytes (next 1 KB) would do, leaving an arena of $$((limit - reserve)); GT_IMAGE_RESERVE is $$have"; \
	echo "  mailbox memory (.dpram, outside the $$limit bytes): $$dpram bytes"; \
	if [ $$dpram -eq 0 ]; then \
	  echo "FAIL size: $$elf has no .dpram: the incoming mailboxes would count in the $$limit bytes"; exit 1; \
	elif [ $$total -gt $$limit ]; then \
	  echo "FAIL size: $$total > $$limit bytes, over by $$((total - limit))"; exit 1; \
	else \
	  echo "PASS size: $$total <= $$limit bytes, $$((limit - total)) bytes spare"; fi
endef

size: $(M68K_ELF) $(M68K_MIN_ELF)
	$(call M68K_SIZE_REPORT,$(M68K_ELF))
	$(call M68K_SIZE_REPORT,$(M68K_MIN_ELF))

check-68000: $(M68K_ELF) $(M68K_MIN_ELF)
	bash tests/m68k/check_68000.sh $(M68K_ELF) $(M68K_MIN_ELF)

-include $(M68K_NODE_OBJ:.o=.d) $(M68K_MIN_C_OBJ:.o=.d) $(M68K_BUILD)/tests/test_helpers.d

.DEFAULT_GOAL := $(M68K_SAVED_DEFAULT_GOAL)
