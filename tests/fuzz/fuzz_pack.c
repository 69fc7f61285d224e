/*
 * fuzz_pack.c - the node's own packing layer (firmware/gt_pack.h) on
 * arbitrary bytes: gt_unpack_ray and gt_unpack_ret are what a node applies
 * to every packet from a neighbour, gt_unpack_surface to every set-up
 * record from the host or a neighbour, and the material, light and camera
 * unpackers to host messages. Each is tried on the input; what one accepts
 * must pack back to the same bytes (the fixed-point build's structures are
 * the wire formats of protocol/gt_wire.h, byte for byte).
 */
#include <string.h>
#include "fuzz_util.h"
#include "gt_pack.h"
#include "gt_types.h"
#include "gt_wire.h"

static void same(const uint8_t *data, size_t size, const uint8_t *out, int n) {
  FUZZ_CHECK(n > 0 && (size_t)n == size && memcmp(out, data, size) == 0);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  static uint8_t out[GT_RECORD_MAX + 64];
  gt_ray r;
  if (gt_unpack_ray(data, size, &r) == GT_OK)
    same(data, size, out, gt_pack_ray(&r, out));
  gt_ret t;
  if (gt_unpack_ret(data, size, &t) == GT_OK)
    same(data, size, out, gt_pack_ret(&t, out));

  /* room for exactly maxverts vertices (a patch keeps its vertex normals
   * after its vertices), chosen from the input so both sides of the limit
   * are reached */
  unsigned maxverts = size ? data[size - 1] % (GT_POLY_MAX_VERTS + 1u) : 0;
  gt_coord(*verts)[3] = malloc((maxverts ? maxverts : 1) * sizeof *verts);
  FUZZ_CHECK(verts != NULL);
  gt_surface s;
  if (gt_unpack_surface(data, size, &s, verts, maxverts) == GT_OK) {
    FUZZ_CHECK(s.kind == GT_SURF_SPHERE || s.kind == GT_SURF_POLYGON || s.kind == GT_SURF_CONE);
    same(data, size, out, gt_pack_surface(&s, out, sizeof out));
  }
  free(verts);

  unsigned idx;
  gt_material m;
  if (gt_unpack_material(data, size, &idx, &m) == GT_OK)
    same(data, size, out, gt_pack_material(idx, &m, out, sizeof out));
  gt_light l;
  if (gt_unpack_light(data, size, &idx, &l) == GT_OK) {
    FUZZ_CHECK(idx < GT_MAX_LIGHTS);
    same(data, size, out, gt_pack_light(idx, &l, out, sizeof out));
  }
  gt_camera c;
  if (gt_unpack_camera(data, size, &c) == GT_OK)
    same(data, size, out, gt_pack_camera(&c, out, sizeof out));
  return 0;
}
