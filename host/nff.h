/*
 * nff.h - host-side loader for Eric Haines' Neutral File Format (NFF).
 *
 * The loader is deliberately strict: any input it cannot turn into a
 * well-formed scene is rejected with a one-line "PATH:LINE: what" message
 * rather than being guessed at, because a bad scene that reaches the node
 * array is much harder to diagnose than a bad line in a text file.
 *
 * Accepted entities: v (exactly one), b (at most one), l, f, s, p, pp, c
 * (open cones and cylinders; inside-only ones, with negative radii, are
 * rejected as not supported, like negative spheres); and the extensions
 * of docs/sampling.md: fog, ls and lr (area lights), gloss and
 * translucency, motion.
 * Entities may appear in any order (the NFF rule "view and lights before
 * objects" exists for hidden-surface machines; a ray tracer reads the whole
 * scene first, so it is not enforced).
 *
 * Numbers are read with strtod, so the C numeric locale must be in effect
 * (the decimal separator is '.').
 */
#ifndef GT_NFF_H
#define GT_NFF_H

#include <stddef.h>

typedef struct {
  double color[3];
  double kd, ks, shine, t, ior;
  /* 'gloss N', 'translucency N' (extensions, docs/sampling.md, "Gloss and
   * translucency"): the Phong exponents of the lobes reflected and refracted
   * rays spread over, 0 for a mirror and clear glass (and for every 'f'
   * line: a material with lobes is the 'f' line's with the lobes in force
   * for the objects that use it) */
  double gloss, translucency;
} gt_nff_material;

/* Light shapes: 'l' (a point), 'ls' (a sphere), 'lr' (a parallelogram):
 * the last two are extensions (docs/sampling.md, "Area lights"). */
enum { GT_NFF_POINT_LIGHT = 0, GT_NFF_SPHERE_LIGHT = 1, GT_NFF_PARALLELOGRAM_LIGHT = 2 };

typedef struct {
  double pos[3];     /* a point's position, a sphere's centre, a parallelogram's corner */
  double color[3];   /* color defaults to 1,1,1 when absent */
  int shape;         /* GT_NFF_*_LIGHT */
  double radius;     /* a sphere's, > 0 */
  double edge[2][3]; /* a parallelogram's: pos + u edge[0] + v edge[1], u, v in [0, 1] */
} gt_nff_light;

enum { GT_NFF_SPHERE = 1, GT_NFF_POLYGON = 2, GT_NFF_CONE = 3 };

typedef struct {
  int kind;         /* GT_NFF_SPHERE, GT_NFF_POLYGON or GT_NFF_CONE */
  int material;     /* index into scene->materials */
  int line;         /* line of the file where the primitive starts */
  double center[3]; /* sphere */
  double radius;    /* sphere, > 0 */
  int nverts;       /* polygon, 3..255 */
  /* polygon vertices (points into a pool owned by the scene) */
  double (*verts)[3];
  double (*normals)[3];            /* 'pp' vertex normals (as written, not normalised,
                                      never zero), NULL for 'p' */
  double base[3], apex[3];         /* cone: the centres of its two ends */
  double base_radius, apex_radius; /* cone: >= 0, not both 0; apex != base */
  /* 'motion DX DY DZ' in force when the surface was read (an extension,
   * docs/sampling.md, "Motion blur"): its displacement over the shutter,
   * scene units; 0 0 0 for a still one */
  double motion[3];
} gt_nff_surface;

typedef struct {
  double from[3], at[3], up[3];
  double angle;         /* full horizontal field of view in degrees, 0 < angle < 180 */
  double hither;        /* >= 0 */
  int res[2];           /* width, height from 'resolution', each 1..4096 */
  double background[3]; /* default 0,0,0 if no 'b' line */
  /* 'fog R G B density [base thickness]' (docs/sampling.md, "Fog"), an
   * extension: Perlin's fog of colour fog_color and density fog_density
   * (> 0, per scene unit) everywhere, or with fog_thickness > 0 a layered
   * mist: that density up to height fog_base along the view's 'up', thinning
   * linearly to none at fog_base + fog_thickness. has_fog 0: no fog line. */
  int has_fog;
  double fog_color[3], fog_density, fog_base, fog_thickness;
  int nmoving;  /* surfaces read under a 'motion' other than 0 0 0 */
  int has_view; /* always 1 after a successful load */
  gt_nff_light *lights;
  int nlights; /* at most 16 (GT_NFF_MAX_LIGHTS); lights is NULL when 0 */
  gt_nff_material *materials;
  int nmaterials; /* identical 'f' lines share one entry; at most 256 unique */
  gt_nff_surface *surfaces;
  int nsurfaces; /* surfaces is NULL when 0 */
  int nskipped;  /* zero-area 'pp' patches dropped (each warned about on stderr,
                    the first GT_NFF_MAX_SKIP_WARNINGS by line) */
  /* private: blocks of vertex/normal storage that verts/normals point into */
  void *pool;
} gt_nff_scene;

/* 1 if the polygon v[0..n-1] has (numerically) no area, by Newell's method
   relative to its own extent; sets *too_big when its extent overflows.
   Shared by every scene loader. */
int gt_nff_degenerate(double (*v)[3], int n, int *too_big);

#define GT_NFF_MAX_SKIP_WARNINGS 10
#define GT_NFF_MAX_LIGHTS 16
#define GT_NFF_MAX_MATERIALS 256
#define GT_NFF_MAX_VERTS 255

/* Load path. On success returns GT_OK (0). On any error returns GT_EINVAL
   (-1), or GT_ENOMEM if memory ran out (gt_wire.h), frees everything,
   and writes into err (always NUL-terminated) a one-line message of the form
   "PATH:LINE: what is wrong" (e.g. "scenes/x.nff:12: sphere radius: expected a
   number, got 'abc'"), or "PATH: cannot open: <strerror>" for I/O errors.
   Errors found at end of file (truncated primitive, missing 'v') carry the
   number of the last line of the file, or line 0 for an empty file.
   err may be NULL or errcap 0, in which case no message is written. */
/* A number token [+-]digits[.digits] of at most 15 digits read without
   strtod, to the same double; 0 (and *out untouched) for any other token.
   The loader's fast path (exported for the tests). */
int gt_nff_plain_decimal(const char *t, double *out);

int gt_nff_load(const char *path, gt_nff_scene *scene, char *err, size_t errcap);

/* n contiguous vec3 slots from the scene's vertex pool, which gt_nff_free
   frees: blocks that never move once allocated, so the pointers handed out
   stay valid while the scene grows. *next_cap is the size of the next
   block (start it at GT_NFF_POOL_FIRST_BLOCK; it doubles up to 65536).
   The OBJ loader fills its scenes through this too. NULL when out of
   memory. */
#define GT_NFF_POOL_FIRST_BLOCK 1024
double (*gt_nff_pool_reserve(gt_nff_scene *scene, size_t *next_cap, size_t n))[3];

/* Frees everything a successful gt_nff_load allocated and zeroes *scene.
   Safe on a zeroed scene, on a scene whose load failed, and twice. */
void gt_nff_free(gt_nff_scene *scene);

#endif
