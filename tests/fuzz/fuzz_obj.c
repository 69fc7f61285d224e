/*
 * fuzz_obj.c - the OBJ/MTL scene loader (host/obj.h) on arbitrary files.
 * The input is the .obj; if it holds the line "#--mtl--", what follows that
 * line is written to in.mtl beside it (what an "mtllib in.mtl" line reads),
 * and if a second such line follows, the rest goes to b.mtl. The marker is
 * an OBJ comment, so a seed without mtl parts is an OBJ file as it is.
 * The last byte's low bit chooses the loader's own framing of the view or
 * a view given as options (as --view does). See fuzz_scene.h for the
 * checks.
 */
#include "fuzz_scene.h"
#include "obj.h"

static const char marker[] = "\n#--mtl--\n";

/* Offset of the next marker at or after from, or n. */
static size_t find_marker(const uint8_t *d, size_t n, size_t from) {
  size_t m = sizeof marker - 1;
  for (size_t i = from; i + m <= n; i++)
    if (memcmp(d + i, marker, m) == 0)
      return i;
  return n;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  char path[128], mtl[128], err[512];
  size_t m = sizeof marker - 1;
  size_t a = find_marker(data, size, 0);
  size_t b = a < size ? find_marker(data, size, a + m) : size;
  /* the marker's first newline ends the obj's last line */
  fuzz_write("in.obj", data, a < size ? a + 1 : size, path, sizeof path);
  fuzz_write("in.mtl", data + (a < size ? a + m : size), a < size ? b - a - m : 0, mtl, sizeof mtl);
  fuzz_write("b.mtl", data + (b < size ? b + m : size), b < size ? size - b - m : 0, mtl,
             sizeof mtl);

  gt_obj_options opt;
  memset(&opt, 0, sizeof opt);
  if (size && (data[size - 1] & 1)) {
    opt.has_view = 1;
    opt.from[2] = 10;
    opt.up[1] = 1;
    opt.angle = 40;
    opt.width = 64;
    opt.height = 48;
  }
  gt_nff_scene s;
  memset(&s, 0x5A, sizeof s);
  memset(err, 'x', sizeof err);
  int rc = gt_obj_load(path, size && (data[size - 1] & 2) ? &opt : NULL, &s, err, sizeof err);
  FUZZ_CHECK(memchr(err, 0, sizeof err) != NULL);
  fuzz_check_load(rc, &s, err, 1);
  gt_nff_free(&s);
  return 0;
}
