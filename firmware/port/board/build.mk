# firmware/port/board/build.mk - node images of the board port
# (firmware/port/board/gt_board.h) for the cycle-exact array on Musashi
# (bench/m68k/musashi_array.py). Included from the main Makefile after
# firmware/port/m68k/build.mk, whose flags and objects it uses.
#   make board-images   build/board/node-K.{elf,bin,sym} for K < BOARD_NODES
#
# The firmware and protocol objects are the 68000 image's own
# (build/m68k/firmware/*.o, protocol/*.o: the same compiler, flags and
# options as `make firmware`), so the cycles counted are those of the code
# the boards run; only the port differs (gt_board.c instead of the
# byte-stream port and its Linux system calls), and the node counts its
# work (GT_OPT_WORK_COUNTERS, below) for the fit: some 20 cycles a count,
# which the byte-stream image does not spend (docs/architecture.md). Image K is linked at
# BOARD_BASE(K) = 0x40000 (K + 1): every node in its own 256 KB window of
# one 68000 address space (24 bits: up to 63 nodes).

BOARD_SAVED_DEFAULT_GOAL := $(.DEFAULT_GOAL)

BOARD_BUILD ?= build/board
BOARD_NODES ?= 9
BOARD_MK := firmware/port/board/build.mk
BOARD_LDSCRIPT := firmware/port/board/board.ld
BOARD_OBJ := $(BOARD_BUILD)/gt_board.o
# The node itself (gt_node.c) is compiled again with its work counters,
# which the fit reads (gt_board_work; the byte-stream image leaves them
# out: firmware/port/m68k/build.mk, M68K_WORK_COUNTERS); every other object
# is the byte-stream image's.
BOARD_NODE_OBJ := $(BOARD_BUILD)/firmware/gt_node.o
BOARD_FW_OBJ := $(filter-out $(M68K_BUILD)/firmware/gt_node.o,$(patsubst %.c,$(M68K_BUILD)/%.o,$(M68K_FW_SRC))) \
  $(BOARD_NODE_OBJ) $(M68K_RT_OBJ)
# no gt_plat_m68k.o: the board has no system calls (crt0's exit trap is
# never reached, main does not return)
BOARD_FW_OBJ := $(filter-out $(M68K_BUILD)/firmware/port/m68k/gt_plat_m68k.o,$(BOARD_FW_OBJ))
BOARD_IMAGES := $(foreach k,$(shell seq 0 $$(($(BOARD_NODES) - 1))),$(BOARD_BUILD)/node-$(k).bin \
  $(BOARD_BUILD)/node-$(k).sym)

.PHONY: board-images board-size
# the ELF files stay: their map and symbols are what a fault is read with
.PRECIOUS: $(BOARD_BUILD)/node-%.elf

board-images: $(BOARD_IMAGES)

$(BOARD_OBJ): firmware/port/board/gt_board.c firmware/port/board/gt_board.h $(BOARD_MK) $(M68K_MK)
	@mkdir -p $(dir $@)
	$(M68K_CC) $(M68K_CFLAGS) -Iprotocol -Ifirmware -Ifirmware/port/board -MMD -MP -c $< -o $@

$(BOARD_NODE_OBJ): M68K_WORK_COUNTERS = 1
$(BOARD_NODE_OBJ): $(BOARD_BUILD)/%.o: %.c $(BOARD_MK) $(M68K_MK)
	@mkdir -p $(dir $@)
	$(call M68K_COMPILE,$(M68K_OPT_FLAGS))

# base 0x40000 (K + 1); the map file beside each image
$(BOARD_BUILD)/node-%.elf: $(BOARD_OBJ) $(BOARD_FW_OBJ) $(BOARD_LDSCRIPT)
	$(M68K_CC) $(M68K_CFLAGS) -Wl,--defsym=__image_base=$$(( 0x40000 * ($* + 1) )) \
	  -Wl,--defsym=__stack_size=$(M68K_STACK_SIZE) -Wl,-T,$(BOARD_LDSCRIPT) -Wl,--gc-sections \
	  -Wl,--no-warn-rwx-segments -Wl,--build-id=none -Wl,-Map,$@.map -o $@ $(BOARD_OBJ) $(BOARD_FW_OBJ)

$(BOARD_BUILD)/node-%.bin: $(BOARD_BUILD)/node-%.elf
	$(M68K_CROSS)objcopy -O binary $< $@

$(BOARD_BUILD)/node-%.sym: $(BOARD_BUILD)/node-%.elf
	$(M68K_NM) -S $< > $@

# the board image against the 128 KB, as `make size` checks the others
board-size: $(BOARD_BUILD)/node-0.elf
	$(call M68K_SIZE_REPORT,$(BOARD_BUILD)/node-0.elf)

-include $(BOARD_OBJ:.o=.d) $(BOARD_NODE_OBJ:.o=.d)

.DEFAULT_GOAL := $(BOARD_SAVED_DEFAULT_GOAL)
