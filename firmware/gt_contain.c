/*
 * gt_contain.c - triangle-fan point containment. See gt_contain.h and
 * docs/fixed-point.md.
 *
 * Coordinates are halved to 0..32767, so every coordinate difference fits
 * int16, every product is int16 x int16 -> int32 (muls.w on the 68000), and
 * an edge function d x r = du*rv - dv*ru is at most 2 * 32767^2 =
 * 2147352578 < 2^31 in magnitude.
 */
#include "gt_contain.h"

/* a coordinate in 0..65535, halved: 0..32767 fits int16 */
static int16_t gt_half(uint16_t c) {
  return (int16_t)(c >> 1);
}

/* 16x16 -> 32 signed multiply (one muls.w) */
static int32_t gt_mul16(int16_t a, int16_t b) {
  return (int32_t)a * b;
}

/*
 * Is the point on the inner side of an edge of a counter-clockwise triangle?
 * e is the edge function (d x (P - A), positive inside), (du, dv) = B - A
 * the edge direction. A point on the edge (e == 0) is in only on a left edge
 * (going down, dv < 0) or a top edge (horizontal, going left); of the two
 * directions of any edge exactly one qualifies.
 */
static int gt_edge_in(int32_t e, int du, int dv) {
  if (e != 0)
    return e > 0;
  return dv < 0 || (dv == 0 && du < 0);
}

int gt_fan_contains(const uint16_t (*verts)[3], unsigned n, int axis_u, int axis_v, uint16_t pu,
                    uint16_t pv) {
  int16_t au, av; /* P0 */
  int16_t ru, rv; /* P - P0 */
  int16_t bu, bv; /* Pi - P0 */
  int16_t cu, cv; /* Pi+1 - P0 */
  int16_t du, dv; /* Pi+1 - Pi */
  int32_t eb, ec, f;
  uint32_t area;
  unsigned i;
  int odd = 0, in;

  if (verts == NULL || n < 3 || axis_u < 0 || axis_u > 2 || axis_v < 0 || axis_v > 2 ||
      axis_u == axis_v)
    return 0;

  au = gt_half(verts[0][axis_u]);
  av = gt_half(verts[0][axis_v]);
  ru = (int16_t)(gt_half(pu) - au);
  rv = (int16_t)(gt_half(pv) - av);
  bu = (int16_t)(gt_half(verts[1][axis_u]) - au);
  bv = (int16_t)(gt_half(verts[1][axis_v]) - av);
  eb = gt_mul16(bu, rv) - gt_mul16(bv, ru); /* edge P0 -> P1 */

  for (i = 2; i < n; i++) {
    /* triangle (P0, B = P[i-1], C = P[i]) */
    cu = (int16_t)(gt_half(verts[i][axis_u]) - au);
    cv = (int16_t)(gt_half(verts[i][axis_v]) - av);
    ec = gt_mul16(cu, rv) - gt_mul16(cv, ru); /* edge P0 -> C */
    du = (int16_t)(cu - bu);
    dv = (int16_t)(cv - bv);
    /* edge B -> C at P: (C - B) x (P - B), P - B == (ru - bu, rv - bv) */
    f = gt_mul16(du, (int16_t)(rv - bv)) - gt_mul16(dv, (int16_t)(ru - bu));
    /*
     * The three edge functions of a triangle sum to twice its signed area,
     * whatever P is: 2A = eb + f - ec. That true value fits int32, so the sum
     * taken mod 2^32 (unsigned, no overflow trap) has the right sign bit.
     */
    area = (uint32_t)eb + (uint32_t)f - (uint32_t)ec;
    if (area != 0) {                 /* zero-area triangles contain nothing */
      if ((area & 0x80000000u) == 0) /* counter-clockwise: P0, B, C */
        in = gt_edge_in(eb, bu, bv) && gt_edge_in(f, du, dv) && gt_edge_in(-ec, -cu, -cv);
      else /* clockwise: test it as P0, C, B */
        in = gt_edge_in(ec, cu, cv) && gt_edge_in(-f, -du, -dv) && gt_edge_in(-eb, -bu, -bv);
      odd ^= in;
    }
    eb = ec;
    bu = cu;
    bv = cv;
  }
  return odd;
}
