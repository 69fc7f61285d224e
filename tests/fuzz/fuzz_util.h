/*
 * fuzz_util.h - what every harness in tests/fuzz/ shares: the libFuzzer
 * entry point's prototype (the same function is linked into the libFuzzer
 * binary by `make fuzz` and into the replay binary of `make test`), a
 * check that aborts (so both the fuzzer and the replay report the input),
 * and a reader that hands out the input's bytes one field at a time.
 */
#ifndef GT_FUZZ_UTIL_H
#define GT_FUZZ_UTIL_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* abort(), not assert(): the check must hold in every build, NDEBUG or not,
 * and abort is what libFuzzer and the replay driver both treat as a crash. */
#define FUZZ_CHECK(c)                                                                              \
  do {                                                                                             \
    if (!(c)) {                                                                                    \
      fprintf(stderr, "%s:%d: check failed: %s\n", __FILE__, __LINE__, #c);                        \
      abort();                                                                                     \
    }                                                                                              \
  } while (0)

/* The input as a stream of fields; reading past the end gives zeros, so a
 * harness never has to special-case a short input. */
typedef struct {
  const uint8_t *p;
  size_t n;
} fuzz_in;

static inline uint8_t fuzz_u8(fuzz_in *in) {
  if (!in->n)
    return 0;
  in->n--;
  return *in->p++;
}

static inline uint16_t fuzz_u16(fuzz_in *in) {
  uint16_t hi = fuzz_u8(in);
  return (uint16_t)(hi << 8 | fuzz_u8(in));
}

/* Up to want bytes, in place: *got says how many there were. */
static inline const uint8_t *fuzz_bytes(fuzz_in *in, size_t want, size_t *got) {
  const uint8_t *p = in->p;
  *got = want < in->n ? want : in->n;
  in->p += *got;
  in->n -= *got;
  return p;
}

#endif
