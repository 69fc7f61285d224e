# tests/fuzz/fuzz.mk - fuzz harnesses for every decoder that takes outside
# bytes (docs/robustness.md). Included by the main Makefile.
#
#   make fuzz [FUZZ_SECONDS=N] [FUZZ_HARNESSES="wire frame"]
#       builds each harness with clang's libFuzzer and the address and
#       undefined-behaviour sanitizers, runs it N seconds (default 60) from
#       the seeds in tests/fuzz/corpus/NAME and the regression inputs in
#       tests/fuzz/crashes/NAME, and prints a table of executions. A crash
#       fails the target and leaves its input in $(BUILD)/fuzz/.
#   make test
#       replays every corpus and crash file through every harness, built
#       with the normal $(CC) and tests/fuzz/replay_main.c instead of
#       libFuzzer (tests/integration/test_fuzz_corpus.sh), so a fixed bug
#       stays fixed on machines without clang.

FUZZ_NAMES := wire pack frame hostlink rle mailbox node_host host_replies nff obj
FUZZ_HARNESSES ?= $(FUZZ_NAMES)
FUZZ_SECONDS ?= 60
FUZZ_CC ?= clang
FUZZ_DIR := $(BUILD)/fuzz
# -O1 -g: fast enough to fuzz, and the sanitizer reports name the lines
FUZZ_SAN := -fsanitize=address,undefined -fno-sanitize-recover=all
FUZZ_CFLAGS := -g -O1 $(FUZZ_SAN)
FUZZ_HDR := tests/fuzz/fuzz_util.h

# ---- replay binaries (make test): $(CC), $(CFLAGS), the normal library ----
FUZZ_REPLAY_BIN := $(patsubst %,$(BUILD)/tests/fuzz/replay_%,$(FUZZ_NAMES))

$(BUILD)/tests/fuzz/replay_%: tests/fuzz/fuzz_%.c tests/fuzz/replay_main.c $(FUZZ_HDR) $(BUILD)/libgt.a
	@mkdir -p $(dir $@)
	$(CC) $(CFLAGS) $(WARN) $(CPPFLAGS_ALL) -Itests/fuzz -DFUZZ_NAME='"$*"' -o $@ $< tests/fuzz/replay_main.c $(BUILD)/libgt.a $(LDLIBS)

all: $(FUZZ_REPLAY_BIN)
test: $(FUZZ_REPLAY_BIN)

# ---- libFuzzer binaries (make fuzz): clang, sanitizers, coverage ----
# The library is compiled again with -fsanitize=fuzzer-no-link so the
# fuzzer sees the coverage of the code under test, not only the harness's.
# firmware/ and protocol/ drop -mgeneral-regs-only here: the normal build
# still proves they use no floating point, and the sanitizer runtime's
# inline checks are not built for that mode.
FUZZ_LIB_SRC := $(PROTO_SRC) $(FW_SRC) $(SIM_SRC) $(HOST_SRC)
FUZZ_LIB_OBJ := $(patsubst %.c,$(FUZZ_DIR)/obj/%.o,$(FUZZ_LIB_SRC))
FUZZ_BIN := $(patsubst %,$(FUZZ_DIR)/fuzz_%,$(FUZZ_HARNESSES))

# (| deps-fuzz: clang is there before the first compile, even under -j)
$(FUZZ_DIR)/obj/%.o: %.c | deps-fuzz
	@mkdir -p $(dir $@)
	$(FUZZ_CC) $(FUZZ_CFLAGS) -fsanitize=fuzzer-no-link $(WARN) $(CPPFLAGS_ALL) -MMD -MP -c $< -o $@

$(FUZZ_DIR)/libgt-fuzz.a: $(FUZZ_LIB_OBJ)
	@rm -f $@
	ar rcs $@ $^

$(FUZZ_DIR)/fuzz_%: tests/fuzz/fuzz_%.c $(FUZZ_HDR) $(FUZZ_DIR)/libgt-fuzz.a | deps-fuzz
	$(FUZZ_CC) $(FUZZ_CFLAGS) -fsanitize=fuzzer $(WARN) $(CPPFLAGS_ALL) -Itests/fuzz -o $@ $< $(FUZZ_DIR)/libgt-fuzz.a $(LDLIBS)

-include $(FUZZ_LIB_OBJ:.o=.d)

.PHONY: fuzz fuzz-build deps-fuzz
fuzz-build: deps-fuzz $(FUZZ_BIN)

fuzz: fuzz-build
	@bash tests/fuzz/run_fuzz.sh $(FUZZ_DIR) $(FUZZ_SECONDS) $(FUZZ_HARNESSES)

# clang and its libFuzzer runtime: quiet when present, as `deps` is
FUZZ_DEB_PKGS := clang libclang-rt-14-dev
deps-fuzz:
	$(call install_debs,deps-fuzz,$(FUZZ_DEB_PKGS))
