/* gt_pack.c - see gt_pack.h */
#include "gt_pack.h"

void gt_polygon_axes(gt_surface *s) {
  int drop = 0;
  for (int a = 1; a < 3; a++) {
    gt_dirc na = s->normal[a] < 0 ? -s->normal[a] : s->normal[a];
    gt_dirc nd = s->normal[drop] < 0 ? -s->normal[drop] : s->normal[drop];
    if (na > nd)
      drop = a;
  }
  s->axis_u = (uint8_t)(drop == 0 ? 1 : 0);
  s->axis_v = (uint8_t)(drop == 2 ? 1 : 2);
}

#if !GT_REFERENCE
int gt_pack_ray(const gt_ray *r, uint8_t *out) {
  gt_ray_packet p;
  p.kind = r->kind;
  p.depth = r->depth;
  p.light = r->light;
  p.route = r->route;
  p.px = r->px;
  p.py = r->py;
  for (int a = 0; a < 3; a++) {
    p.origin[a] = r->origin[a];
    p.dir[a] = r->dir[a];
    p.intensity[a] = r->weight[a];
  }
  return gt_ray_encode(&p, out);
}

int gt_unpack_ray(const uint8_t *buf, size_t len, gt_ray *r) {
  gt_ray_packet p;
  int rc = gt_ray_decode(buf, len, &p);
  if (rc < 0)
    return rc;
  r->kind = p.kind;
  r->depth = p.depth;
  r->light = p.light;
  r->route = p.route;
  r->spread = 0;
  r->px = p.px;
  r->py = p.py;
  for (int a = 0; a < 3; a++) {
    r->origin[a] = p.origin[a];
    r->dir[a] = p.dir[a];
    r->weight[a] = p.intensity[a];
  }
  return GT_OK;
}

int gt_pack_ret(const gt_ret *t, uint8_t *out) {
  gt_return_packet p;
  p.px = t->px;
  p.py = t->py;
  for (int c = 0; c < 3; c++)
    p.intensity[c] = t->value[c];
  return gt_return_encode(&p, out);
}

int gt_unpack_ret(const uint8_t *buf, size_t len, gt_ret *t) {
  gt_return_packet p;
  int rc = gt_return_decode(buf, len, &p);
  if (rc < 0)
    return rc;
  t->px = p.px;
  t->py = p.py;
  for (int c = 0; c < 3; c++)
    t->value[c] = p.intensity[c];
  return GT_OK;
}

#if GT_OPT_MOTION
/* A moving surface (GT_SURF_MOVING) in a MOTION record: the end point in
 * its vertex slot, around the record of the surface at rest. */
static int pack_moving(const gt_surface *s, uint8_t *out, size_t cap) {
  gt_surface still = *s;
  gt_motion_rec m;
  still.flags &= (uint8_t)~GT_SURF_MOVING;
  if (cap < GT_MOTION_HEAD_BYTES)
    return GT_ESHORT;
  int n = gt_pack_surface(&still, out + GT_MOTION_HEAD_BYTES, cap - GT_MOTION_HEAD_BYTES);
  if (n < 0)
    return n;
  for (int a = 0; a < 3; a++)
    m.end[a] = s->verts[gt_surface_motion_slot(s)][a];
  m.rec = out + GT_MOTION_HEAD_BYTES; /* in place: the encoder copies it onto itself */
  m.rec_len = (size_t)n;
  return gt_motion_encode(&m, out, cap);
}
#endif

int gt_pack_surface(const gt_surface *s, uint8_t *out, size_t cap) {
#if GT_OPT_MOTION
  if (s->flags & GT_SURF_MOVING)
    return pack_moving(s, out, cap);
#endif
  if (s->kind == GT_SURF_SPHERE) {
    gt_sphere_rec r;
    r.id = s->id;
    r.material = s->material;
    for (int a = 0; a < 3; a++)
      r.center[a] = s->center[a];
    r.radius = s->radius;
    return gt_sphere_encode(&r, out, cap);
  }
  if (s->kind == GT_SURF_CONE) {
    gt_cone_rec r;
    r.id = s->id;
    r.material = s->material;
    for (int a = 0; a < 3; a++) {
      r.end[GT_CONE_BASE][a] = s->center[a];
      r.end[GT_CONE_APEX][a] = gt_cone_apex(s, a);
    }
    r.end[GT_CONE_BASE][GT_CONE_RADIUS] = s->radius;
    r.end[GT_CONE_APEX][GT_CONE_RADIUS] = gt_cone_apex_radius(s);
    return gt_cone_encode(&r, out, cap);
  }
  if (s->flags & GT_SURF_SMOOTH) {
    gt_patch_rec r;
    if (s->nverts != GT_SMOOTH_VERTS)
      return GT_EINVAL;
    r.id = s->id;
    r.material = s->material;
    r.offset = s->offset;
    for (int a = 0; a < 3; a++) {
      r.normal[a] = s->normal[a];
      for (int k = 0; k < GT_SMOOTH_VERTS; k++) {
        r.verts[k][a] = s->verts[k][a];
        r.vnormal[k][a] = gt_surface_vnormals(s)[k][a];
      }
    }
    return gt_patch_encode(&r, out, cap);
  }
  gt_polygon_rec r;
  r.id = s->id;
  r.material = s->material;
  r.nverts = s->nverts;
  for (int a = 0; a < 3; a++)
    r.normal[a] = s->normal[a];
  r.offset = s->offset;
  r.verts = s->verts;
  return gt_polygon_encode(&r, out, cap);
}

/* A surface record at rest (the body of gt_unpack_surface before motion). */
static int unpack_still(const uint8_t *buf, size_t len, gt_surface *s, gt_coord (*verts)[3],
                        unsigned maxverts) {
  if (len < 1)
    return GT_ESHORT;
  if ((buf[0] & 0x3F) == GT_SETUP_SPHERE) {
    gt_sphere_rec r;
    int rc = gt_sphere_decode(buf, len, &r);
    if (rc < 0)
      return rc;
    s->kind = GT_SURF_SPHERE;
    s->id = r.id;
    s->material = r.material;
    for (int a = 0; a < 3; a++)
      s->center[a] = r.center[a];
    s->radius = r.radius;
    s->nverts = 0;
    s->flags = 0;
    s->verts = 0;
    return GT_OK;
  }
  if ((buf[0] & 0x3F) == GT_SETUP_PATCH) {
#if !GT_OPT_SMOOTH
    return GT_ENOTSUP; /* built without smooth patches (gt_opt.h) */
#else
    gt_patch_rec r;
    if (maxverts < 2 * GT_SMOOTH_VERTS)
      return GT_EINVAL;
    int rc = gt_patch_decode(buf, len, &r);
    if (rc < 0)
      return rc;
    s->kind = GT_SURF_POLYGON;
    s->flags = GT_SURF_SMOOTH;
    s->id = r.id;
    s->material = r.material;
    s->nverts = GT_SMOOTH_VERTS;
    s->offset = r.offset;
    gt_dirc(*vn)[3] = gt_vnormal_slots(verts);
    for (int a = 0; a < 3; a++) {
      s->normal[a] = r.normal[a];
      for (int k = 0; k < GT_SMOOTH_VERTS; k++) {
        verts[k][a] = r.verts[k][a];
        vn[k][a] = r.vnormal[k][a];
      }
    }
    s->verts = verts;
    gt_polygon_axes(s);
    return GT_OK;
#endif
  }
  if ((buf[0] & 0x3F) == GT_SETUP_CONE) {
#if !GT_OPT_CONES
    return GT_ENOTSUP; /* built without cones (gt_opt.h) */
#else
    gt_cone_rec r;
    int rc = gt_cone_decode(buf, len, &r);
    if (rc < 0)
      return rc;
    s->kind = GT_SURF_CONE;
    s->id = r.id;
    s->material = r.material;
    for (int a = 0; a < 3; a++)
      s->center[a] = r.end[GT_CONE_BASE][a];
    s->radius = r.end[GT_CONE_BASE][GT_CONE_RADIUS];
    gt_cone_set_apex(s, r.end[GT_CONE_APEX], r.end[GT_CONE_APEX][GT_CONE_RADIUS]);
    return GT_OK;
#endif
  }
  gt_polygon_rec r;
  r.verts = verts;
  int rc = gt_polygon_decode(buf, len, &r, maxverts);
  if (rc < 0)
    return rc;
  s->kind = GT_SURF_POLYGON;
  s->flags = 0;
  s->id = r.id;
  s->material = r.material;
  s->nverts = r.nverts;
  for (int a = 0; a < 3; a++)
    s->normal[a] = r.normal[a];
  s->offset = r.offset;
  s->verts = verts;
  gt_polygon_axes(s);
  return GT_OK;
}

/* A moving surface (GT_SETUP_MOTION): its record at rest, then its end
 * point into the vertex slot after its vertices (a sphere's or a cone's
 * first). The record inside is judged by its own decoder (a MOTION inside
 * one is refused); the wrapper's own checks are gt_motion_decode's. */
int gt_unpack_surface(const uint8_t *buf, size_t len, gt_surface *s, gt_coord (*verts)[3],
                      unsigned maxverts) {
#if GT_OPT_MOTION
  const uint8_t *end = 0;
#endif
  if (len && buf[0] == ((GT_PKT_SETUP << 6) | GT_SETUP_MOTION)) {
#if !GT_OPT_MOTION
    return GT_ENOTSUP; /* built without motion blur (gt_opt.h) */
#else
    if (len <= GT_MOTION_HEAD_BYTES)
      return GT_ESHORT;
    if (!maxverts-- || buf[GT_MOTION_HEAD_BYTES] == buf[0])
      return GT_EINVAL;
    end = buf + 1;
    buf += GT_MOTION_HEAD_BYTES;
    len -= GT_MOTION_HEAD_BYTES;
#endif
  }
  int rc = unpack_still(buf, len, s, verts, maxverts);
#if GT_OPT_MOTION
  if (rc == GT_OK && end) { /* a polygon's verts are verts already; a sphere's or cone's slot 0 */
    s->verts = verts;
    for (int a = 0; a < 3; a++)
      verts[gt_surface_vert_slots(s)][a] = gt_get_u16(end + 2 * a);
    s->flags |= GT_SURF_MOVING;
  }
#endif
  return rc;
}

int gt_pack_material(unsigned index, const gt_material *m, uint8_t *out, size_t cap) {
  gt_material_rec r;
  r.index = (uint8_t)index;
  for (int c = 0; c < 3; c++)
    r.color[c] = m->color[c];
  r.kd = m->kd;
  r.ks = m->ks;
  r.t = m->t;
  r.shine = m->shine;
  r.ior = m->ior;
#if GT_OPT_DISTRIBUTED
  r.gloss = m->gloss;
  r.translucency = m->translucency;
#else
  r.gloss = r.translucency = 0;
#endif
  return gt_material_encode(&r, out, cap);
}

int gt_unpack_material(const uint8_t *buf, size_t len, unsigned *index, gt_material *m) {
  gt_material_rec r;
  int rc = gt_material_decode(buf, len, &r);
  if (rc < 0)
    return rc;
  *index = r.index;
  for (int c = 0; c < 3; c++)
    m->color[c] = r.color[c];
  m->kd = r.kd;
  m->ks = r.ks;
  m->t = r.t;
  m->shine = r.shine;
  m->ior = r.ior;
#if GT_OPT_DISTRIBUTED && !GT_REFERENCE
  m->gloss = r.gloss;
  m->translucency = r.translucency;
#else
  if (r.gloss || r.translucency)
    return GT_ENOTSUP; /* built without the lobes (the reference build has none) */
#if GT_OPT_DISTRIBUTED
  m->gloss = m->translucency = 0;
#endif
#endif
  return GT_OK;
}

int gt_pack_light(unsigned index, const gt_light *l, uint8_t *out, size_t cap) {
  gt_light_rec r;
  r.index = (uint8_t)index;
  for (int a = 0; a < 3; a++) {
    r.pos[a] = l->pos[a];
    r.color[a] = l->color[a];
#if GT_OPT_DISTRIBUTED
    r.edge[0][a] = l->edge[0][a];
    r.edge[1][a] = l->edge[1][a];
#else
    r.edge[0][a] = r.edge[1][a] = 0;
#endif
  }
#if GT_OPT_DISTRIBUTED
  r.shape = l->shape;
#else
  r.shape = GT_LIGHT_POINT;
#endif
  return gt_light_encode(&r, out, cap);
}

int gt_unpack_light(const uint8_t *buf, size_t len, unsigned *index, gt_light *l) {
  gt_light_rec r;
  int rc = gt_light_decode(buf, len, &r);
  if (rc < 0)
    return rc;
  *index = r.index;
#if !(GT_OPT_DISTRIBUTED && !GT_REFERENCE)
  if (r.shape != GT_LIGHT_POINT)
    return GT_ENOTSUP; /* built without area lights (the reference build has none) */
#endif
  for (int a = 0; a < 3; a++) {
    l->pos[a] = r.pos[a];
    l->color[a] = r.color[a];
#if GT_OPT_DISTRIBUTED
    l->edge[0][a] = r.edge[0][a];
    l->edge[1][a] = r.edge[1][a];
#endif
  }
#if GT_OPT_DISTRIBUTED
  l->shape = r.shape;
#endif
  return GT_OK;
}

int gt_pack_camera(const gt_camera *c, uint8_t *out, size_t cap) {
  gt_camera_rec r;
  r.width = c->width;
  r.height = c->height;
  for (int a = 0; a < 3; a++) {
    r.eye[a] = c->eye[a];
    r.forward[a] = c->forward[a];
    r.right[a] = c->right[a];
    r.down[a] = c->down[a];
  }
  r.lens_radius = c->lens_radius;
  r.lens_slope = c->lens_slope;
  return gt_camera_encode(&r, out, cap);
}

int gt_unpack_camera(const uint8_t *buf, size_t len, gt_camera *c) {
  gt_camera_rec r;
  if (len && (buf[0] & 0x3Fu) == GT_SETUP_FOG) /* fog, on a node without it (gt_node.c) */
    return GT_ENOTSUP;
  int rc = gt_camera_decode(buf, len, &r);
  if (rc < 0)
    return rc;
#if !GT_OPT_DOF
  if (r.lens_radius) /* a lens needs depth of field; the host checks IDENTIFY first */
    return GT_ENOTSUP;
#endif
  c->width = r.width;
  c->height = r.height;
  for (int a = 0; a < 3; a++) {
    c->eye[a] = r.eye[a];
    c->forward[a] = r.forward[a];
    c->right[a] = r.right[a];
    c->down[a] = r.down[a];
  }
  c->lens_radius = r.lens_radius;
  c->lens_slope = r.lens_slope;
  return GT_OK;
}

#else /* reference: host-native structures, first byte keeps the packet type */
#include <string.h>

/* a MOTION record's head: the kind, the end point's three doubles */
#define REF_MOTION_HEAD (1u + 3u * sizeof(gt_coord))

int gt_pack_ray(const gt_ray *r, uint8_t *out) {
  memcpy(out, r, sizeof *r);
  out[0] = (uint8_t)((GT_PKT_RAY << 6) | (r->kind & 3)); /* kind is byte 0 of gt_ray */
  return (int)sizeof *r;
}
int gt_unpack_ray(const uint8_t *buf, size_t len, gt_ray *r) {
  if (len != sizeof *r || (buf[0] >> 6) != GT_PKT_RAY)
    return GT_EINVAL;
  memcpy(r, buf, sizeof *r);
  r->kind = buf[0] & 3;
  return GT_OK;
}
/* gt_ret starts with px (uint16): a leading type byte is prepended. */
int gt_pack_ret(const gt_ret *t, uint8_t *out) {
  out[0] = GT_PKT_RETURN << 6;
  memcpy(out + 1, t, sizeof *t);
  return (int)sizeof *t + 1;
}
int gt_unpack_ret(const uint8_t *buf, size_t len, gt_ret *t) {
  if (len != sizeof *t + 1 || (buf[0] >> 6) != GT_PKT_RETURN)
    return GT_EINVAL;
  memcpy(t, buf + 1, sizeof *t);
  return GT_OK;
}
int gt_pack_surface(const gt_surface *s, uint8_t *out, size_t cap) {
#if GT_OPT_MOTION
  if (s->flags & GT_SURF_MOVING) { /* a MOTION record: the end point, the surface at rest */
    gt_surface still = *s;
    still.flags &= (uint8_t)~GT_SURF_MOVING;
    if (cap < REF_MOTION_HEAD)
      return GT_ESHORT;
    int n = gt_pack_surface(&still, out + REF_MOTION_HEAD, cap - REF_MOTION_HEAD);
    if (n < 0)
      return n;
    out[0] = (uint8_t)((GT_PKT_SETUP << 6) | GT_SETUP_MOTION);
    memcpy(out + 1, s->verts[gt_surface_motion_slot(s)], sizeof s->verts[0]);
    return n + (int)REF_MOTION_HEAD;
  }
#endif
  size_t n = 1 + sizeof *s +
             (s->kind == GT_SURF_POLYGON ? gt_surface_vert_slots(s) * sizeof s->verts[0] : 0);
  if (n > cap)
    return GT_ESHORT;
  out[0] = (uint8_t)((GT_PKT_SETUP << 6) | (s->kind == GT_SURF_SPHERE ? GT_SETUP_SPHERE
                                            : s->kind == GT_SURF_CONE ? GT_SETUP_CONE
                                                                      : GT_SETUP_POLYGON));
  memcpy(out + 1, s, sizeof *s);
  if (s->kind == GT_SURF_POLYGON)
    memcpy(out + 1 + sizeof *s, s->verts, gt_surface_vert_slots(s) * sizeof s->verts[0]);
  return (int)n;
}
int gt_unpack_surface(const uint8_t *buf, size_t len, gt_surface *s, gt_coord (*verts)[3],
                      unsigned maxverts) {
  if (len && buf[0] == ((GT_PKT_SETUP << 6) | GT_SETUP_MOTION)) {
#if !GT_OPT_MOTION
    return GT_ENOTSUP;
#else
    gt_coord end[3];
    if (len < REF_MOTION_HEAD + 1)
      return GT_ESHORT;
    int rc = maxverts && buf[REF_MOTION_HEAD] != buf[0]
                 ? gt_unpack_surface(buf + REF_MOTION_HEAD, len - REF_MOTION_HEAD, s, verts,
                                     maxverts - 1u)
                 : GT_EINVAL;
    if (rc < 0)
      return rc;
    memcpy(end, buf + 1, sizeof end);
    if (s->kind != GT_SURF_POLYGON)
      s->verts = verts;
    memcpy(s->verts[gt_surface_motion_slot(s)], end, sizeof end);
    s->flags |= GT_SURF_MOVING;
    return GT_OK;
#endif
  }
  if (len < 1 + sizeof *s)
    return GT_ESHORT;
  memcpy(s, buf + 1, sizeof *s);
  if ((!GT_OPT_CONES && s->kind == GT_SURF_CONE) ||
      (!GT_OPT_SMOOTH && s->kind == GT_SURF_POLYGON && (s->flags & GT_SURF_SMOOTH)))
    return GT_ENOTSUP; /* built without them (gt_opt.h) */
  if (s->kind == GT_SURF_POLYGON) {
    unsigned slots = gt_surface_vert_slots(s);
    if (slots > maxverts || len != 1 + sizeof *s + slots * sizeof verts[0] ||
        ((s->flags & GT_SURF_SMOOTH) && s->nverts != GT_SMOOTH_VERTS))
      return GT_EINVAL;
    memcpy(verts, buf + 1 + sizeof *s, slots * sizeof verts[0]);
    s->verts = verts;
    gt_polygon_axes(s);
  } else {
    s->verts = 0;
  }
  return GT_OK;
}
#define GT_REF_RECORD(name, type, kindcode)                                                        \
  int gt_pack_##name(unsigned index, const type *v, uint8_t *out, size_t cap) {                    \
    if (cap < 2 + sizeof *v)                                                                       \
      return GT_ESHORT;                                                                            \
    out[0] = (uint8_t)((GT_PKT_SETUP << 6) | kindcode);                                            \
    out[1] = (uint8_t)index;                                                                       \
    memcpy(out + 2, v, sizeof *v);                                                                 \
    return (int)(2 + sizeof *v);                                                                   \
  }                                                                                                \
  int gt_unpack_##name(const uint8_t *buf, size_t len, unsigned *index, type *v) {                 \
    if (len != 2 + sizeof *v)                                                                      \
      return GT_EINVAL;                                                                            \
    *index = buf[1];                                                                               \
    memcpy(v, buf + 2, sizeof *v);                                                                 \
    return GT_OK;                                                                                  \
  }
GT_REF_RECORD(material, gt_material, GT_SETUP_MATERIAL)
GT_REF_RECORD(light, gt_light, GT_SETUP_LIGHT)
int gt_pack_camera(const gt_camera *c, uint8_t *out, size_t cap) {
  if (cap < 1 + sizeof *c)
    return GT_ESHORT;
  out[0] = (uint8_t)((GT_PKT_SETUP << 6) | GT_SETUP_CAMERA);
  memcpy(out + 1, c, sizeof *c);
  return (int)(1 + sizeof *c);
}
int gt_unpack_camera(const uint8_t *buf, size_t len, gt_camera *c) {
  if (len != 1 + sizeof *c)
    return GT_EINVAL;
  memcpy(c, buf + 1, sizeof *c);
  return GT_OK;
}
#endif
