/*
 * fuzz_wire.c - the link packet and set-up record codecs (protocol/gt_wire.h)
 * on arbitrary bytes. The input is one packet as it would sit in a
 * mailbox; every decoder is tried on it (each checks its own type and kind
 * bits, so at most one accepts). gt_wire.c promises that every accepted
 * byte string re-encodes to the same bytes, that a failed decode leaves
 * its output untouched, and that a failed encode writes nothing: a
 * difference is a finding.
 */
#include <string.h>
#include "fuzz_util.h"
#include "gt_wire.h"

#define POISON 0xA5

/* The decoded struct must be untouched by a failed decode. */
static void check_untouched(const void *p, size_t n) {
  const uint8_t *b = p;
  for (size_t i = 0; i < n; i++)
    FUZZ_CHECK(b[i] == POISON);
}

/* out holds the enc bytes an encoder wrote: they must be the input again. */
static void check_same(const uint8_t *data, size_t size, const uint8_t *out, int enc) {
  FUZZ_CHECK(enc > 0);
  FUZZ_CHECK((size_t)enc == size);
  FUZZ_CHECK(memcmp(out, data, size) == 0);
}

typedef int (*enc_fn)(const void *rec, uint8_t *out, size_t cap);

/* Set-up encoders take a cap: also check the short-cap contract. */
static void check_setup(const uint8_t *data, size_t size, const void *rec, enc_fn enc) {
  uint8_t out[2048];
  FUZZ_CHECK(size <= sizeof out);
  check_same(data, size, out, enc(rec, out, size));
  memset(out, POISON, sizeof out);
  FUZZ_CHECK(enc(rec, out, size - 1) == GT_ESHORT);
  check_untouched(out, size);
}

static int enc_sphere(const void *r, uint8_t *o, size_t c) {
  return gt_sphere_encode(r, o, c);
}
static int enc_polygon(const void *r, uint8_t *o, size_t c) {
  return gt_polygon_encode(r, o, c);
}
static int enc_material(const void *r, uint8_t *o, size_t c) {
  return gt_material_encode(r, o, c);
}
static int enc_light(const void *r, uint8_t *o, size_t c) {
  return gt_light_encode(r, o, c);
}
static int enc_camera(const void *r, uint8_t *o, size_t c) {
  return gt_camera_encode(r, o, c);
}
static int enc_cone(const void *r, uint8_t *o, size_t c) {
  return gt_cone_encode(r, o, c);
}
static int enc_patch(const void *r, uint8_t *o, size_t c) {
  return gt_patch_encode(r, o, c);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  int type = gt_wire_packet_type(data, size);
  FUZZ_CHECK(type == GT_ESHORT || type == GT_EINVAL || type == GT_PKT_RAY ||
             type == GT_PKT_RETURN || type == GT_PKT_SETUP);
  FUZZ_CHECK((type == GT_ESHORT) == (size == 0));
  int accepted = 0;

  gt_ray_packet ray;
  memset(&ray, POISON, sizeof ray);
  if (gt_ray_decode(data, size, &ray) == GT_OK) {
    uint8_t out[GT_RAY_PACKET_BYTES];
    FUZZ_CHECK(type == GT_PKT_RAY);
    check_same(data, size, out, gt_ray_encode(&ray, out));
    accepted++;
  } else {
    check_untouched(&ray, sizeof ray);
  }

  gt_return_packet ret;
  memset(&ret, POISON, sizeof ret);
  if (gt_return_decode(data, size, &ret) == GT_OK) {
    uint8_t out[GT_RETURN_PACKET_BYTES];
    FUZZ_CHECK(type == GT_PKT_RETURN);
    check_same(data, size, out, gt_return_encode(&ret, out));
    accepted++;
  } else {
    check_untouched(&ret, sizeof ret);
  }

  gt_sphere_rec sph;
  memset(&sph, POISON, sizeof sph);
  if (gt_sphere_decode(data, size, &sph) == GT_OK) {
    check_setup(data, size, &sph, enc_sphere);
    accepted++;
  } else {
    check_untouched(&sph, sizeof sph);
  }

  /* verts sized exactly for maxverts, so a sanitizer build catches a
   * decoder that writes one vertex too many; maxverts from the input's
   * length makes the nverts > maxverts path reachable too */
  unsigned maxverts = size >= 16 ? (unsigned)((size - 16) / 6) : 0;
  if (maxverts > GT_POLY_MAX_VERTS)
    maxverts = GT_POLY_MAX_VERTS;
  if (maxverts > 0 && (data[size - 1] & 1))
    maxverts--;
  uint16_t(*verts)[3] = malloc((maxverts ? maxverts : 1) * sizeof *verts);
  FUZZ_CHECK(verts != NULL);
  gt_polygon_rec poly;
  memset(&poly, POISON, sizeof poly);
  poly.verts = verts;
  if (gt_polygon_decode(data, size, &poly, maxverts) == GT_OK) {
    FUZZ_CHECK(poly.verts == verts);
    FUZZ_CHECK(poly.nverts >= 3 && poly.nverts <= maxverts);
    FUZZ_CHECK(gt_polygon_rec_bytes(poly.nverts) == size);
    check_setup(data, size, &poly, enc_polygon);
    accepted++;
  } else {
    FUZZ_CHECK(poly.verts == verts);
    poly.verts = NULL;
    memset(&poly.verts, POISON, sizeof poly.verts);
    check_untouched(&poly, sizeof poly);
  }
  free(verts);

  gt_material_rec mat;
  memset(&mat, POISON, sizeof mat);
  if (gt_material_decode(data, size, &mat) == GT_OK) {
    check_setup(data, size, &mat, enc_material);
    accepted++;
  } else {
    check_untouched(&mat, sizeof mat);
  }

  gt_light_rec light;
  memset(&light, POISON, sizeof light);
  if (gt_light_decode(data, size, &light) == GT_OK) {
    FUZZ_CHECK(light.index < GT_MAX_LIGHTS);
    check_setup(data, size, &light, enc_light);
    accepted++;
  } else {
    check_untouched(&light, sizeof light);
  }

  gt_camera_rec cam;
  memset(&cam, POISON, sizeof cam);
  if (gt_camera_decode(data, size, &cam) == GT_OK) {
    FUZZ_CHECK(cam.width >= 1 && cam.width <= GT_PIXEL_MAX);
    FUZZ_CHECK(cam.height >= 1 && cam.height <= GT_PIXEL_MAX);
    check_setup(data, size, &cam, enc_camera);
    accepted++;
  } else {
    check_untouched(&cam, sizeof cam);
  }

  gt_cone_rec cone;
  memset(&cone, POISON, sizeof cone);
  if (gt_cone_decode(data, size, &cone) == GT_OK) {
    check_setup(data, size, &cone, enc_cone);
    accepted++;
  } else {
    check_untouched(&cone, sizeof cone);
  }

  gt_patch_rec patch;
  memset(&patch, POISON, sizeof patch);
  if (gt_patch_decode(data, size, &patch) == GT_OK) {
    check_setup(data, size, &patch, enc_patch);
    accepted++;
  } else {
    check_untouched(&patch, sizeof patch);
  }

  /* the type and kind bits leave room for one reading of a byte string */
  FUZZ_CHECK(accepted <= 1);
  return 0;
}
