/*
 * gt_sample.h - stochastic sampling (Cook 1986) on the array: what the
 * host, the nodes and the Python twin (protocol/python/gtsample.py) must
 * agree on bit for bit.
 *
 *  - The counter-based random numbers: gt_rng is a pure function of
 *    (pixel, sample, ray depth, purpose), so a sample's jitter, its time
 *    (gt_motion_time), lens point or light point comes out the same on
 *    whichever node asks, in any order, on any array shape.
 *  - The subpixel coordinates that the ray and return packets carry in
 *    their pixel fields when a frame is sampled: (k*px + i, k*py + j) for
 *    sample s = j*k + i of pixel (px, py), k samples a side. The packets
 *    keep their 20 and 10 bytes (docs/protocol.md, "Sampled frames").
 *  - SAMPLING (host to node, after CONFIG): k, the sampler, the filter and
 *    its prenormalised weight table; SUMS (node to host): the exact pixel
 *    sums of a node's tile and apron, which the host adds up.
 *
 * Plain C99, freestanding, no allocation. docs/sampling.md has the design.
 */
#ifndef GT_SAMPLE_H
#define GT_SAMPLE_H

#include <stddef.h>
#include <stdint.h>
#include "gt_wire.h"

#define GT_SAMPLE_K_MAX 32u /* samples a side: --samples up to 32 x 32 = 1024 */
enum { GT_SAMPLER_REGULAR = 0, GT_SAMPLER_JITTERED = 1, GT_SAMPLER_RANDOM = 2, GT_SAMPLERS };
enum {
  GT_FILTER_BOX = 0,
  GT_FILTER_TENT = 1,
  GT_FILTER_GAUSSIAN = 2,
  GT_FILTER_MITCHELL = 3,
  GT_FILTERS
};
/* Footprint radius in pixels: a sample adds into the pixels up to this
 * many columns and rows away from its own (box 0, tent and the Gaussian
 * 1, Mitchell-Netravali 2). */
unsigned gt_filter_radius(unsigned filter);
#define GT_FILTER_RADIUS_MAX 2u
#define GT_FILTER_TAPS_MAX (2u * GT_FILTER_RADIUS_MAX + 1u)
/* The filter is separable: the weight of subpixel (i, j) for the pixel
 * (dx, dy) away is wx * wy, each from the one-dimensional table
 * weight[i * (2R + 1) + dx + R], whose k * (2R + 1) entries sum to
 * exactly GT_FILTER_ONE: so the weights that reach any pixel sum to
 * exactly GT_FILTER_ONE^2 (= 1.0), borders included (docs/sampling.md). */
#define GT_FILTER_ONE 2048
#define GT_FILTER_TABLE_MAX (GT_SAMPLE_K_MAX * GT_FILTER_TAPS_MAX)

/* The pixel sums of a sampled frame are int32 in units of 2^-20 (one
 * return of light 1.0 weighted 1.0 adds 2^20): gt_sample_term is what one
 * return value (Q4.12) adds with the 2-D weight w (units 2^-22), exactly
 * floor(w * value / 2^14), in integers that fit 32 bits. */
#define GT_SUM_ONE_SHIFT 20
int32_t gt_sample_term(int32_t w, uint16_t value);
/* The mirror of coordinate x into 0..n-1 (x may lie up to n + 2 outside):
 * a filter's weight that would fall off the image comes back in, so border
 * pixels also receive exactly 1.0 in weights. */
unsigned gt_sample_reflect(int x, unsigned n);
/* A final sum (2^-20 units, the int32 total over all nodes) as the Q4.12
 * pixel value the unsampled frame would hold: rounded, negatives 0. */
uint32_t gt_sum_to_q12(uint32_t sum);

/* ---- random numbers ----
 * purpose: what the number is for, so that no two uses of one sample
 * share a number; a 2-D purpose takes u from the low 16 bits and v from
 * the high 16. The jitter, the time (keyed on the subpixel, sample 0:
 * gt_motion_time) and the lens point are in use; the light and the lobe
 * are reserved for the distributed effects still to come (docs/sampling.md). */
enum {
  GT_RNG_JITTER = 0, /* the sample's point in its subpixel: x low, y high */
  GT_RNG_TIME = 1,   /* motion blur (the jitter of the magic square's time) */
  GT_RNG_LENS = 2,   /* depth of field: the point on the lens */
  GT_RNG_LIGHT = 3,  /* area lights: the point on the light */
  GT_RNG_LOBE = 4,   /* gloss, translucency: the direction in the lobe */
  GT_RNG_PURPOSES = 16
};
/* 32 random bits for (px, py) < 4096, any 32-bit sample field (the sample
 * in its low 16 bits; gt_sample_point puts an index and a draw above it),
 * depth < 16, purpose < 16 (each within its bits: the caller's to keep): two rounds
 * of a 32-bit integer hash (docs/sampling.md has the definition). */
uint32_t gt_rng(unsigned px, unsigned py, unsigned sample, unsigned depth, unsigned purpose);

/* The position of sample i (0..k-1) along one axis of its pixel, in
 * 1/65536 of a pixel from the pixel's left (top) edge, 0..65535: the
 * subpixel centre (regular), a uniform point of the subpixel (jittered),
 * a uniform point of the pixel (random), from the 16 random bits r. */
unsigned gt_sample_offset(unsigned sampler, unsigned i, unsigned k, uint32_t r);

/* Depth of field (docs/sampling.md, "Depth of field"): the point of the
 * lens of sample s of pixel (px, py), k samples a side (k = 1 for an
 * unsampled frame, s = 0), as xy[0], xy[1] in units of 2^-16 of the lens
 * radius, inside the unit disc. A function of its arguments only. */
void gt_lens_point(unsigned px, unsigned py, unsigned s, unsigned k, int32_t xy[2]);

/* Motion blur (docs/sampling.md, "Motion blur"): the instant of the
 * shutter, Q16 in [0, 65536) (t = value / 65536 in [0, 1)), of the ray
 * whose packets carry the pixel fields (sx, sy), k samples a side: the
 * subpixel (k px + i, k py + j) of a sampled frame, which names its pixel
 * and sample together, or with k = 1 an unsampled frame's pixel. Cook's
 * jittered magic square: M from Franklin's 8 x 8 square at column
 * gt_square_index(sx, k) and row gt_square_index(sy, k), t = (M - 1/2 +
 * u)/64 with u uniform in [-1/2, 1/2) in 1/1024 steps (the low 10 bits of
 * gt_rng(sx, sy, 0, 1, GT_RNG_TIME)): the value is (M - 1) * 1024 + those
 * bits. A function of its arguments only: any node finds the same instant
 * for every ray of a sample's tree. */
unsigned gt_motion_time(unsigned sx, unsigned sy, unsigned k);
/* The column (row) of the square for subpixel coordinate s = k p + i:
 * (p + floor(8 i / k)) mod 8. One sample per pixel: the pixel's own
 * (s mod 8), so 8 x 8 neighbouring pixels take all 64 instants; k x k
 * samples spread over the square at a stride of 8 / k (for k = 4 each
 * pixel's 16 instants fall 4 in each quarter of the shutter, for k = 8 a
 * pixel takes all 64), where (s mod 8) would give a pixel one quarter of
 * the square, whose instants Franklin's square puts at both ends of the
 * shutter or in its middle. */
unsigned gt_square_index(unsigned s, unsigned k);
/* Franklin's square as Cook prints it (figure 7), row y, column x: 1..64. */
unsigned gt_magic_square(unsigned x, unsigned y);
/* The point that sample s (of k x k; k 1 for an unsampled frame) of pixel
 * (px, py) draws at ray depth `depth` for `purpose`, `index` telling apart
 * the points one sample needs there (a light's number, < 256): a point of
 * the unit square, each coordinate in [0, 65536) (disc 0), or of the unit
 * disc, each in [-65536, 65536) (disc 1: the square's point, drawn again
 * over the whole square while it lies outside, up to 15 draws, then the
 * centre). Stratified over the pixel's samples as the lens is, but with
 * the strata shifted by a number of the pixel's own (t = s + shift mod
 * k^2, then the lens's (a, b) of t), so that which sample gets which
 * stratum has nothing to do with where the sample lies in the pixel or on
 * the lens, and yet each of the k^2 strata holds one sample. The numbers:
 * gt_rng(px, py, s | index << 16 | draw << 24, depth, purpose), and the
 * shift from sample field 0xFFFF | index << 16. Unbiased: with the shift
 * uniform, each sample's point is uniform over the square; a rejected
 * disc point is replaced by a uniform one (as for the lens). */
void gt_sample_point(unsigned px, unsigned py, unsigned s, unsigned k, unsigned depth,
                     unsigned purpose, unsigned index, int disc, int32_t xy[2]);

/* ---- SAMPLING (host to node, right after CONFIG) ----
 * type 0x0E, k, sampler, filter, then k * (2R + 1) weights as s16: 4 + 2 *
 * k * (2R + 1) bytes. */
#define GT_H_SAMPLING 0x0E
#define GT_HM_SAMPLING_HEADER_BYTES 4u
typedef struct {
  uint8_t k;       /* samples a side, 1..GT_SAMPLE_K_MAX */
  uint8_t sampler; /* GT_SAMPLER_* */
  uint8_t filter;  /* GT_FILTER_* */
  int16_t *weight; /* k * (2R + 1) entries: the caller's array (decode fills it) */
} gt_hm_sampling;
/* Bytes of a SAMPLING message for k and filter (0 if either is out of range). */
size_t gt_hm_sampling_bytes(unsigned k, unsigned filter);
/* Both refuse (GT_EINVAL) k outside 1..32, an unknown sampler or filter,
 * the random sampler with another filter than the box (Cook's table
 * assumes a sample stays in its subpixel), a table whose sum is not
 * GT_FILTER_ONE or that is not its own mirror (weight of (i, d) equal to
 * that of (k-1-i, -d)), and a NULL weight; the decoder also a wrong type
 * byte or length (shorter: GT_ESHORT), the encoder a cap too small
 * (GT_ESHORT). */
int gt_hm_sampling_encode(const gt_hm_sampling *s, uint8_t *out, size_t cap);
int gt_hm_sampling_decode(const uint8_t *msg, size_t len, gt_hm_sampling *s);

/* ---- SUMS (node to host: the read-back of a sampled frame) ----
 * type 0x88, y u16, x0 u16, count u16 (1..16), then per pixel the three
 * sums as u32 (two's complement int32). A sampled node answers PIXELS_REQ
 * with SUMS segments over its tile and apron, then PIXELS_END. Their
 * coordinates are the image's plus GT_SUMS_MARGIN, since an apron reaches
 * past the image's edges: the host reflects those pixels back in
 * (gt_sample_reflect), which is where the filter's weight belongs. */
#define GT_H_SUMS 0x88
#define GT_SUMS_MARGIN GT_FILTER_RADIUS_MAX
#define GT_SUMS_COORD_MAX (GT_PIXEL_MAX + 2u * GT_SUMS_MARGIN)
#define GT_HM_SUMS_PER_MSG 16u
#define GT_HM_SUMS_HEADER_BYTES 7u
#define GT_HM_SUMS_MAX_BYTES (GT_HM_SUMS_HEADER_BYTES + 12u * GT_HM_SUMS_PER_MSG)
typedef struct {
  uint16_t y, x0, count;
  uint32_t *sum; /* 3 * count sums, pixel after pixel: the caller's array
                    (decode fills it, room for 3 * GT_HM_SUMS_PER_MSG) */
} gt_hm_sums;
/* Both refuse (GT_EINVAL) count outside 1..16, x0 + count or y beyond
 * GT_SUMS_COORD_MAX (4100) and a NULL sum; the decoder a wrong type byte or length (short:
 * GT_ESHORT), leaving the sums alone then. */
int gt_hm_sums_encode(const gt_hm_sums *s, uint8_t *out, size_t cap);
int gt_hm_sums_decode(const uint8_t *msg, size_t len, gt_hm_sums *s);

#endif
