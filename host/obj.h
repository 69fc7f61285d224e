/*
 * obj.h - host-side loader for Wavefront OBJ with MTL materials.
 *
 * The loader produces the same gt_nff_scene the NFF loader does (so the
 * whole renderer works unchanged, and gt_nff_free frees it) and is just as
 * strict: anything it cannot turn into a well-formed scene is rejected with
 * a one-line "PATH:LINE: what" message, PATH being the .obj or the .mtl
 * where the problem is.
 *
 * OBJ statements
 *   v x y z [w]      vertex (w is validated and ignored: polygons only)
 *   vn x y z         vertex normal
 *   vt u [v [w]]     texture vertex: validated, and indices to it are
 *                    checked, but textures are not used
 *   f a b c ...      face of 3..255 vertices (GT_NFF_MAX_VERTS); each
 *                    vertex is v, v/vt, v//vn or v/vt/vn; negative indices
 *                    count back from the last element defined so far.
 *                    Either every vertex of a face names a normal or none
 *                    does; normals go to surface->normals as for NFF 'pp'
 *                    (as written, never zero). Mixing v and v/vt in one
 *                    face is allowed (texture indices are ignored).
 *                    Convex or concave; zero-area faces (Newell) are errors.
 *   usemtl NAME      material for the following faces; NAME must be
 *                    defined by an mtllib read before this line
 *   mtllib A [B ..]  MTL files, whitespace-separated, relative to the OBJ's
 *                    directory (absolute names as they are); several lines
 *                    and files are allowed, a file named twice is read once
 *   o, g, s          accepted and ignored ('s' takes "off" or an integer)
 *   # comment        to the end of the physical line (anywhere on a line)
 *   trailing '\'     continues the statement on the next line, as a space;
 *                    errors name the first line of the statement
 * 'l' and 'p' (lines, points) are rejected as not supported; free-form
 * geometry and the other spec statements (vp, curv, surf, lod, usemap ...)
 * as not supported; anything else as an unknown statement.
 *
 * MTL statements, in a block started by 'newmtl NAME' (names are the rest
 * of the line, trimmed; each defined once over all files)
 *   Kd r [g b]   diffuse colour (one value means grey); default 0.8 0.8 0.8
 *   Ks r [g b]   specular colour; default 0
 *   Ns e         Phong exponent >= 0 (0..1000 typical); default 0
 *   d a          dissolve 0..1 (1 = opaque); T = 1 - d; default 1
 *   Tr t         transparency 0..1, = 1 - d (d and Tr may both appear only
 *                if they agree)
 *   Ni n         index of refraction, > 0 (0 tolerated while opaque, as in
 *                NFF); default 1
 *   Ka, Ke, Tf (colours), illum (0..10), sharpness: validated, ignored
 *   map_*, bump, disp, decal, refl: texture maps, ignored (need an argument)
 * Colours are 1 or 3 numbers >= 0 ('spectral' and 'xyz' forms are refused).
 * Each of Kd, Ks, Ns, d, Tr, Ni may appear once per material.
 *
 * Mapping to gt_nff_material (the decisions):
 *   color = Kd, kd = 1   so 'Kd 0.8 0.2 0.2' stores exactly what the NFF
 *                        line 'f 0.8 0.2 0.2 1 ...' stores (bit-identical
 *                        fixed-point image)
 *   ks    = max(Ks r, g, b)  the renderer has one scalar ks, used for both
 *                        the white Phong highlight and the mirror ray; the
 *                        max is exact for the usual grey Ks and never turns
 *                        a saturated specular colour (e.g. 0 0 1) dull.
 *                        'illum' is ignored, so Ks also gives mirror rays.
 *   shine = Ns, t = 1 - d (or Tr), ior = Ni
 * Faces before any usemtl use a default grey: Kd 0.8 0.8 0.8, Ks 0, Ns 0,
 * d 1, Ni 1 (added to the scene only if such a face exists). Identical
 * materials share one scene entry, at most 256 (GT_NFF_MAX_MATERIALS); a
 * material counts when a usemtl names it.
 *
 * View and lights (OBJ has neither). Without opt->has_view the loader
 * frames the scene: at = centre of the bounding box of the face vertices,
 * up = +y, the eye on the +z side (from = at + (0, 0, dist)) where dist =
 * R / sin(22.5 deg) and R is the largest distance from 'at' to a face
 * vertex, so the bounding sphere fits a 45 degree field of view in the
 * narrower image dimension (angle = 45 for a square or tall image, wider
 * for a wide one; the NFF angle spans the width). With opt->has_view,
 * from/at/up/angle are taken from opt (checked as the NFF 'v' block is).
 * Hither is 0. One white light (1 1 1) at from + 0.5 * |at - from| *
 * (right + up'), right and up' being the camera's unit right and true-up
 * vectors: up and to the right of the eye. Background black. Resolution
 * opt->width x opt->height, or 256 x 256 when both are 0.
 *
 * Limits: at most GT_OBJ_MAX_SURFACES faces (24-bit surface ids), lines of
 * any length, INT_MAX lines. Only NUL and control bytes are refused as
 * binary (bytes >= 0x80 may appear in names and comments). Numbers must be
 * finite decimals (no NaN, inf, hex). Numbers are read with strtod, so the
 * C numeric locale must be in effect.
 */
#ifndef GT_OBJ_H
#define GT_OBJ_H

#include <stddef.h>

#include "nff.h"

typedef struct {
  int has_view; /* set by the caller's --view options, else 0: the loader frames the scene */
  double from[3], at[3], up[3], angle;
  int width, height; /* image size; 0 = default 256 x 256 */
} gt_obj_options;

/* Largest number of faces: surface ids are 24-bit (GT_SURFACE_ID_MAX). */
#define GT_OBJ_MAX_SURFACES 0xFFFFFF
#define GT_OBJ_DEFAULT_RES 256

/* Load an OBJ file (and the .mtl files its mtllib lines name, relative to
   the OBJ's directory) into *scene. opt may be NULL (frame the scene,
   256 x 256). GT_OK on success; GT_EINVAL (-1), or GT_ENOMEM if memory ran
   out (gt_wire.h), with "PATH:LINE: message" in err (PATH is
   the .obj or the .mtl where the error is), everything freed and *scene
   zeroed. I/O errors read "PATH: cannot open: <strerror>" (for an mtllib,
   "OBJPATH:LINE: mtllib: cannot open 'MTLPATH': <strerror>"); bad options
   "PATH: view: ..." / "PATH: image size ...". Errors found at end of file
   carry its last line (0 for an empty file). err may be NULL or errcap 0.
   The scene is freed with gt_nff_free. */
int gt_obj_load(const char *path, const gt_obj_options *opt, gt_nff_scene *scene, char *err,
                size_t errcap);

/* 1 if path ends in ".obj" (any case), else 0: for callers that choose the
   loader by the file extension. */
int gt_obj_is_obj_path(const char *path);

#endif
