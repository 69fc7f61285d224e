/*
 * bench68k.h - what the 68000 benchmark image and its driver
 * (bench/m68k/run_bench.py) agree on.
 *
 * run_bench.py reads every "#define BENCH_<NAME> <integer>" line of this
 * file, so the case numbers, tape layout and limits below have one
 * source. Keep each such define on one line with a plain decimal value.
 *
 * How the image is driven (no operating system under machine68k): the
 * driver loads the image, runs crt0 once (it clears .bss and calls an
 * empty main), then calls the functions below directly, with a return
 * address that points at an A-line trap, and reads the cycles Musashi
 * counted between the call and the trap.
 */
#ifndef BENCH68K_H
#define BENCH68K_H

#include <stdint.h>

/* ---- limits ---- */
#define BENCH_M 32             /* inputs per kernel group */
#define BENCH_MAXV 12          /* most polygon vertices in a kernel group */
#define BENCH_TAPE_WORDS 24576 /* int32 words the driver can write */
#define BENCH_NODE_MAXSURF 64
#define BENCH_NODE_MAXV 8
#define BENCH_NODE_MAXMAT 8
#define BENCH_NODE_MAXPKT 128

/* ---- kernel input groups (tape order; each: count, then records) ---- */
#define BENCH_G_SPH_HIT 0    /* sphere records: o[3] d[3] c[3] r */
#define BENCH_G_SPH_MISS 1   /* misses with a negative discriminant */
#define BENCH_G_SPH_BEHIND 2 /* misses by the "outside and moving away" early-out */
#define BENCH_G_TRI_HIT 3    /* polygon records: o[3] d[3] n[3] offset nverts v[nverts][3] */
#define BENCH_G_TRI_MISS 4   /* the plane is hit, the point is outside */
#define BENCH_G_PLANE_BEHIND 5
#define BENCH_G_NGON 6 /* groups 6..15: n-gons with n = 3..12, point inside */
#define BENCH_G_NGON_FIRST_N 3
#define BENCH_G_NGON_LAST_N 12
#define BENCH_G_EXIT 16  /* cell exit records: o[3] d[3] */
#define BENCH_G_WIRE 17  /* ray packets: kind depth light route px py o[3] d[3] w[3] */
#define BENCH_G_ISQRT 18 /* uint64 operands: hi lo */
#define BENCH_G_EYE 19   /* eye rays: pixel i j (camera in the tape header) */
#define BENCH_G_SF 20    /* soft-float operands: a b (float bit patterns) */
#define BENCH_G_DI 21    /* 64-bit helper operands: mul a b (32-bit, sign-extended), div hi lo d */
#define BENCH_NGROUPS 22

/* tape header, before the groups: magic, exit dims[3], exit cell[3],
 * camera width height eye[3] forward[3] right[3] down[3] */
#define BENCH_TAPE_MAGIC 1745289216

/* ---- per-record results of bench_setup (int32 words per record) ----
 * fixed hit, fixed t, float hit, float t (bit pattern); for other
 * groups: a checksum of the output in word 0 */
#define BENCH_RES_WORDS 4

/* ---- timing cases: bench_run(case, group, first, count, k) ----
 * Each timed case runs its kernel k times over the inputs first ..
 * first + count - 1 of its group, cycling; each BENCH_C_NOP_* runs the
 * same loop around an empty function of the same signature, so
 * (cycles(case) - cycles(nop)) / k is the kernel's cost per call. */
#define BENCH_C_NOP_HIT 0 /* empty kernel with gt_hit_sphere's signature */
#define BENCH_C_FIX_SPHERE 1
#define BENCH_C_FIX_POLYGON 2
#define BENCH_C_NOP_FHIT 3 /* empty kernel with the float kernels' signature */
#define BENCH_C_FLT_SPHERE 4
#define BENCH_C_FLT_POLYGON 5
#define BENCH_C_NOP_EXIT 6
#define BENCH_C_EXIT 7
#define BENCH_C_NOP_ENCODE 8
#define BENCH_C_ENCODE 9
#define BENCH_C_NOP_DECODE 10
#define BENCH_C_DECODE 11
#define BENCH_C_NOP_ISQRT 12
#define BENCH_C_ISQRT64 13
#define BENCH_C_NOP_EYE 14
#define BENCH_C_EYE 15
#define BENCH_C_NOP_SF2 16 /* empty float(float, float) */
#define BENCH_C_SF_ADD 17
#define BENCH_C_SF_MUL 18
#define BENCH_C_SF_DIV 19
#define BENCH_C_NOP_SF1 20 /* empty float(float) */
#define BENCH_C_SF_SQRT 21
#define BENCH_C_NOP_SFCMP 22 /* empty int(float, float) */
#define BENCH_C_SF_LT 23
#define BENCH_C_NOP_DI 24 /* empty int64(int64, int64) */
#define BENCH_C_MULDI3 25
#define BENCH_C_DIVDI3 26
#define BENCH_C_NOP_STEP 27 /* empty node step; group = the link the packets arrive on */
#define BENCH_C_NODE_STEP 28
#define BENCH_C_NODE_DRAIN 29 /* untimed: step until idle; returns the steps */
#define BENCH_C_NODE_HOST 30  /* untimed: send the host request `group`, step once */
#define BENCH_C_SF_CHECK 31   /* untimed: op `group` on `count` tape pairs, results into the tape */
/* gt_hit_polygon_within with the search's bound at GT_T_EPS + 1: every
 * plane of the group lies beyond it, refused by the bound's product */
#define BENCH_C_FIX_POLYGON_NEAR 32
#define BENCH_NCASES 33

/* soft-float check ops (BENCH_C_SF_CHECK) */
#define BENCH_SF_ADD 0
#define BENCH_SF_SUB 1
#define BENCH_SF_MUL 2
#define BENCH_SF_DIV 3
#define BENCH_SF_SQRT 4
#define BENCH_SF_CMP 5 /* result: bit 0 a<b, 1 a<=b, 2 a>b, 3 a>=b, 4 a==b, 5 a!=b */
#define BENCH_SF_I2F 6 /* a: int32 */
#define BENCH_SF_F2I 7

/* ---- node benchmark ----
 * Node tape (bench_node_setup): cell[3] dims[3] width height max_depth
 * ambient bg[3]; nmat, then per material color[3] kd ks t shine ior;
 * nlights, then per light pos[3] color[3]; nsurf, then per surface:
 * kind material id, then sphere c[3] r or polygon n[3] offset nverts
 * v[nverts][3]; npkt, then per packet: type (1 ray, 2 return) and
 * ray: kind depth light route px py o[3] d[3] w[3], return: px py v[3].
 * Packets arrive on link BENCH_RX_LINK... given per run by `group`. */
#define BENCH_NODE_TAPE_MAGIC 1313817669

/* bench_stats[] indices (uint32) */
#define BENCH_S_TX_RAY 0       /* 7 words: ray packets sent per link (6 = none) */
#define BENCH_S_TX_RET 7       /* 7 words: return packets per link */
#define BENCH_S_TX_SETUP 14    /* set-up records handed on */
#define BENCH_S_HOST_ERRORS 15 /* GT_H_ERROR messages the node sent */
#define BENCH_S_RX_ODD 16      /* rx_remove of an index other than 0 */
#define BENCH_S_LAST_STEP 17   /* last gt_node_step result */
#define BENCH_S_SETUP_STEPS 18
#define BENCH_S_HOST_LEN 19 /* length of the last host message in bench_hostmsg */
#define BENCH_S_WORDS 24

/* ---- float kernels (float_kernels.c): the same algorithms as
 * gt_hit_sphere and gt_hit_polygon, on C float ---- */
typedef struct {
  float o[3]; /* origin, array units */
  float d[3]; /* direction: the Q1.14 components / 16384 */
} bf_ray;

typedef struct {
  float c[3], r;      /* sphere */
  float n[3], offset; /* polygon plane: n . p == offset (array units) */
  uint8_t nverts, axis_u, axis_v;
  const float (*verts)[3]; /* polygon vertices, array units */
} bf_surf;

int bf_hit_sphere(const bf_ray *r, const bf_surf *s, float tmin, float *t);
int bf_hit_polygon(const bf_ray *r, const bf_surf *s, float tmin, float *t);

#endif
