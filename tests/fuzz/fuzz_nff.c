/*
 * fuzz_nff.c - the NFF scene loader (host/nff.h) on arbitrary files: the
 * input is the whole file. See fuzz_scene.h for what is checked.
 */
#include "fuzz_scene.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  char path[128], err[512];
  fuzz_write("in.nff", data, size, path, sizeof path);
  gt_nff_scene s;
  memset(&s, 0x5A, sizeof s); /* the loader must not rely on a zeroed scene */
  memset(err, 'x', sizeof err);
  int rc = gt_nff_load(path, &s, err, sizeof err);
  FUZZ_CHECK(memchr(err, 0, sizeof err) != NULL);
  fuzz_check_load(rc, &s, err, 0);
  gt_nff_free(&s);
  gt_nff_free(&s); /* documented as safe twice */
  return 0;
}
