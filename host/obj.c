/*
 * obj.c - strict Wavefront OBJ + MTL loader producing a gt_nff_scene (see
 * obj.h for the accepted statements and the material, view and light
 * decisions).
 *
 * Unlike NFF, OBJ is line-oriented: every statement is one logical line
 * (physical lines joined by a trailing backslash). The reader builds one
 * logical line at a time in a buffer that grows on demand, so lines of any
 * length are read; comments are dropped while reading, and NUL or control
 * bytes stop the load with a message naming the physical line.
 *
 * Memory layout: the scene is allocated exactly as nff.c allocates it, so
 * gt_nff_free frees it: surfaces, materials and lights are single malloc'd
 * arrays, and the polygon vertices and normals live in the scene's vertex
 * pool (gt_nff_pool_reserve). A face's vertices (followed by its normals,
 * as for NFF 'pp') are contiguous within one block.
 */
/* fileno and fstat are POSIX; the Makefile defines this too. */
#ifndef _POSIX_C_SOURCE
#define _POSIX_C_SOURCE 200809L
#endif

#include "obj.h"

#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include "gt_vec3.h"
#include "gt_wire.h"

#define GT_OBJ_PI 3.14159265358979323846

/* Same thresholds as nff.c: 2*area / extent^2 of a face, and the sine of
   the angle between up and the view direction. */
#define GT_OBJ_PARALLEL_EPS 1e-9

/* Field of view the default camera fits the bounding sphere into, in the
   narrower image dimension. */
#define GT_OBJ_FRAME_FOV 45.0

/* Default material for faces before any usemtl, and the MTL defaults. */
#define GT_OBJ_DEFAULT_KD 0.8

#define GT_OBJ_READ_BUF 65536

/* A material defined by newmtl. */
typedef struct {
  char *name;
  gt_nff_material m;
  size_t lib; /* index into ctx libs: the file it was defined in */
  int line;
  int scene_index; /* index into scene->materials once a usemtl names it, else -1 */
} gt_obj_mtl;

typedef struct gt_obj_ctx gt_obj_ctx;

typedef struct {
  gt_obj_ctx *C;
  FILE *fp;
  const char *path;
  unsigned char buf[GT_OBJ_READ_BUF];
  size_t bpos, blen;
  int eof;
  char *line; /* current logical line, comments removed, NUL-terminated */
  size_t len, cap;
  int next_line;  /* number of the next physical line */
  int start_line; /* first physical line of the statement in 'line' */
  int any_bytes, last_c;
} gt_obj_reader;

struct gt_obj_ctx {
  char *err;
  size_t errcap;
  int failed;
  int out_of_memory; /* the first error was a failed allocation */
  gt_nff_scene *scene;
  const char *obj_path;
  size_t dir_len; /* length of obj_path's directory prefix, including the '/' */

  double (*v)[3];
  size_t nv, vcap;
  double (*vn)[3];
  size_t nvn, vncap;
  size_t nvt;

  gt_obj_mtl *mtls;
  size_t nmtl, mtlcap;
  size_t *hash; /* open addressing, holds mtl index + 1, 0 = empty */
  size_t hashcap;
  char **libs; /* resolved paths of the MTL files read */
  size_t nlibs, libcap;

  /* the MTL block being parsed */
  long cur_mtl;
  int kd_line, ks_line, ns_line, d_line, tr_line, ni_line;
  double d_val, tr_val;

  int cur_material;     /* scene material for the next face, -1 = none yet */
  int default_material; /* scene index of the default grey, -1 until used */
  int surf_cap, mat_cap;
  size_t next_block_cap;

  char **toks; /* tokens of the current statement */
  size_t ntok, tokcap;
  size_t fv[GT_NFF_MAX_VERTS], fn[GT_NFF_MAX_VERTS]; /* a face's resolved indices */

  double lo[3], hi[3]; /* bounding box of the face vertices */
};

#if defined(__GNUC__)
#define GT_OBJ_PRINTF(a, b) __attribute__((format(printf, a, b)))
#else
#define GT_OBJ_PRINTF(a, b)
#endif

static int gt_obj_error(gt_obj_ctx *C, const char *path, int line, const char *fmt, ...)
    GT_OBJ_PRINTF(4, 5);
static int gt_obj_error_at(gt_obj_ctx *C, const char *path, const char *fmt, ...)
    GT_OBJ_PRINTF(3, 4);

static int gt_obj_verror(gt_obj_ctx *C, const char *path, int line, const char *fmt, va_list ap) {
  int n;
  if (C->failed)
    return -1;
  C->failed = 1;
  if (!C->err || C->errcap == 0)
    return -1;
  if (line >= 0)
    n = snprintf(C->err, C->errcap, "%s:%d: ", path, line);
  else
    n = snprintf(C->err, C->errcap, "%s: ", path);
  if (n >= 0 && (size_t)n < C->errcap)
    vsnprintf(C->err + n, C->errcap - (size_t)n, fmt, ap);
  return -1;
}

/* "PATH:LINE: message"; only the first error is kept. */
static int gt_obj_error(gt_obj_ctx *C, const char *path, int line, const char *fmt, ...) {
  va_list ap;
  int rc;
  va_start(ap, fmt);
  rc = gt_obj_verror(C, path, line, fmt, ap);
  va_end(ap);
  return rc;
}

/* "PATH: message", for errors that belong to no line. */
static int gt_obj_error_at(gt_obj_ctx *C, const char *path, const char *fmt, ...) {
  va_list ap;
  int rc;
  va_start(ap, fmt);
  rc = gt_obj_verror(C, path, -1, fmt, ap);
  va_end(ap);
  return rc;
}

/* An allocation failed (line -1: no line): the first error, unless one
 * came before. */
static int gt_obj_no_memory(gt_obj_ctx *C, const char *path, int line, const char *what) {
  if (!C->failed)
    C->out_of_memory = 1;
  return gt_obj_error(C, path, line, "%s", what);
}

/* Quotes s for a message: at most 40 bytes, non-printable bytes as \xNN. */
#define GT_OBJ_QUOTE_CAP 200
static const char *gt_obj_quote(char *buf, const char *s) {
  size_t o = 0, i;
  buf[o++] = '\'';
  for (i = 0; s[i] && i < 40; i++) {
    unsigned char ch = (unsigned char)s[i];
    if (ch >= 0x20 && ch < 0x7f) {
      buf[o++] = (char)ch;
    } else {
      snprintf(buf + o, 5, "\\x%02X", ch);
      o += 4;
    }
  }
  if (s[i]) {
    memcpy(buf + o, "...", 3);
    o += 3;
  }
  buf[o++] = '\'';
  buf[o] = '\0';
  return buf;
}

/* ---- reading logical lines ---- */

static int gt_obj_is_space(int c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}

/* Next byte, EOF at the end, -2 on a read error (message written). */
static int gt_obj_byte(gt_obj_reader *R) {
  if (R->bpos == R->blen) {
    if (R->eof)
      return EOF;
    R->blen = fread(R->buf, 1, sizeof R->buf, R->fp);
    R->bpos = 0;
    if (R->blen == 0) {
      R->eof = 1;
      if (ferror(R->fp)) {
        int e = errno ? errno : EIO;
        gt_obj_error_at(R->C, R->path, "read error: %s", strerror(e));
        return -2;
      }
      return EOF;
    }
  }
  R->any_bytes = 1;
  R->last_c = R->buf[R->bpos];
  return R->buf[R->bpos++];
}

/* Line to blame when the file ends: its last line, or 0 if it is empty. */
static int gt_obj_eof_line(const gt_obj_reader *R) {
  if (!R->any_bytes)
    return 0;
  return R->last_c == '\n' ? R->next_line - 1 : R->next_line;
}

static int gt_obj_append(gt_obj_reader *R, char c) {
  if (R->len + 1 >= R->cap) {
    size_t ncap = R->cap ? R->cap * 2 : 256;
    char *nl;
    if (ncap < R->cap)
      return gt_obj_error(R->C, R->path, R->start_line, "line too long");
    nl = realloc(R->line, ncap);
    if (!nl)
      return gt_obj_no_memory(R->C, R->path, R->start_line, "out of memory (line too long)");
    R->line = nl;
    R->cap = ncap;
  }
  R->line[R->len++] = c;
  return 0;
}

/* Reads the next statement into R->line. 1: a statement (possibly empty),
   0: end of file, -1: error. */
static int gt_obj_read_line(gt_obj_reader *R) {
  int c, first = 1;
  R->len = 0;
  R->start_line = R->next_line;
  for (;;) {
    int in_comment = 0;
    size_t seg = R->len;
    for (;;) {
      c = gt_obj_byte(R);
      if (c == -2)
        return -1;
      if (c == EOF) {
        if (first && R->len == 0 && seg == 0 && !in_comment)
          return 0;
        break;
      }
      first = 0;
      if (c == '\n')
        break;
      if ((c < 0x20 && !gt_obj_is_space(c)) || c == 0x7f)
        return gt_obj_error(R->C, R->path, R->next_line,
                            "invalid byte 0x%02X (%s); OBJ and MTL files are text", (unsigned)c,
                            c == 0 ? "NUL" : "control character");
      if (in_comment)
        continue;
      if (c == '#') {
        in_comment = 1;
        continue;
      }
      if (gt_obj_append(R, (char)c))
        return -1;
    }
    if (c == '\n') {
      if (R->next_line == INT_MAX)
        return gt_obj_error(R->C, R->path, R->next_line, "too many lines");
      R->next_line++;
    }
    /* CRLF: drop the CR so a backslash before it still continues */
    while (R->len > seg && R->line[R->len - 1] == '\r')
      R->len--;
    if (!in_comment && R->len > seg && R->line[R->len - 1] == '\\') {
      R->line[R->len - 1] = ' ';
      if (c == '\n')
        continue;
    }
    break;
  }
  if (gt_obj_append(R, '\0'))
    return -1;
  R->len--;
  return 1;
}

/* Next whitespace-separated token of *p, NUL-terminated in place; NULL at
   the end. */
static char *gt_obj_tok(char **p) {
  char *s = *p, *t;
  while (gt_obj_is_space((unsigned char)*s))
    s++;
  if (!*s) {
    *p = s;
    return NULL;
  }
  t = s;
  while (*s && !gt_obj_is_space((unsigned char)*s))
    s++;
  if (*s)
    *s++ = '\0';
  *p = s;
  return t;
}

/* The rest of the line, trimmed (a name that may hold spaces). */
static char *gt_obj_rest(char *p) {
  size_t n;
  while (gt_obj_is_space((unsigned char)*p))
    p++;
  n = strlen(p);
  while (n > 0 && gt_obj_is_space((unsigned char)p[n - 1]))
    p[--n] = '\0';
  return p;
}

/* Splits the rest of the line into C->toks / C->ntok. */
static int gt_obj_split(gt_obj_ctx *C, const gt_obj_reader *R, char *p) {
  char *t;
  C->ntok = 0;
  while ((t = gt_obj_tok(&p)) != NULL) {
    if (C->ntok == C->tokcap) {
      size_t ncap = C->tokcap ? C->tokcap * 2 : 16;
      char **nt = realloc(C->toks, ncap * sizeof *nt);
      if (!nt)
        return gt_obj_no_memory(C, R->path, R->start_line, "out of memory");
      C->toks = nt;
      C->tokcap = ncap;
    }
    C->toks[C->ntok++] = t;
  }
  return 0;
}

/* ---- numbers ---- */

/* The whole token must be a finite decimal number. 'what' names the field
   ("v y", "Kd green"). */
static int gt_obj_number(gt_obj_ctx *C, const gt_obj_reader *R, const char *what, const char *t,
                         double *out) {
  char q[GT_OBJ_QUOTE_CAP];
  char *end;
  double v;
  errno = 0;
  v = strtod(t, &end);
  if (end == t || *end != '\0')
    return gt_obj_error(C, R->path, R->start_line, "%s: expected a number, got %s", what,
                        gt_obj_quote(q, t));
  if (isnan(v))
    return gt_obj_error(C, R->path, R->start_line, "%s: NaN is not allowed (got %s)", what,
                        gt_obj_quote(q, t));
  if (isinf(v)) {
    if (errno == ERANGE)
      return gt_obj_error(C, R->path, R->start_line, "%s: number %s is out of range", what,
                          gt_obj_quote(q, t));
    return gt_obj_error(C, R->path, R->start_line, "%s: infinity is not allowed (got %s)", what,
                        gt_obj_quote(q, t));
  }
  /* strtod reads hex floats too; OBJ is %f/%g output, so hex is corruption */
  if (strchr(t, 'x') || strchr(t, 'X'))
    return gt_obj_error(C, R->path, R->start_line, "%s: expected a decimal number, got %s", what,
                        gt_obj_quote(q, t));
  *out = v;
  return 0;
}

/* Reads C->toks[0 .. n-1] as numbers named kw + " " + names[i]. */
static int gt_obj_numbers(gt_obj_ctx *C, const gt_obj_reader *R, const char *kw,
                          const char *const *names, size_t n, double *out) {
  size_t i;
  for (i = 0; i < n; i++) {
    char what[64];
    snprintf(what, sizeof what, "%s %s", kw, names[i]);
    if (gt_obj_number(C, R, what, C->toks[i], &out[i]))
      return -1;
  }
  return 0;
}

/* "[+-]digits" over s[0..len), saturating far beyond any real count. */
static int gt_obj_parse_index(const char *s, size_t len, long long *out) {
  size_t i = 0;
  int neg = 0;
  long long v = 0;
  if (i < len && (s[i] == '+' || s[i] == '-'))
    neg = s[i++] == '-';
  if (i == len)
    return -1;
  for (; i < len; i++) {
    if (s[i] < '0' || s[i] > '9')
      return -1;
    if (v < 1000000000000000LL)
      v = v * 10 + (s[i] - '0');
  }
  *out = neg ? -v : v;
  return 0;
}

/* ---- growing arrays ---- */

static int gt_obj_grow(void **p, size_t *cap, size_t need, size_t elem) {
  size_t ncap;
  void *np;
  if (need <= *cap)
    return 0;
  ncap = *cap ? *cap : 1024;
  while (ncap < need) {
    if (ncap > SIZE_MAX / 2 / elem)
      return -1;
    ncap *= 2;
  }
  np = realloc(*p, ncap * elem);
  if (!np)
    return -1;
  *p = np;
  *cap = ncap;
  return 0;
}

/* ---- geometry ---- */

static int gt_obj_unit(double a[3]) {
  double s[3], l;
  if (!gt_vec3_scaled(a, s))
    return 0;
  l = gt_vec3_len(s);
  a[0] = s[0] / l;
  a[1] = s[1] / l;
  a[2] = s[2] / l;
  return 1;
}

/* ---- materials ---- */

static size_t gt_obj_hash_str(const char *s) {
  uint64_t h = 14695981039346656037ull;
  for (; *s; s++) {
    h ^= (unsigned char)*s;
    h *= 1099511628211ull;
  }
  return (size_t)h;
}

/* Index of the material called name, or -1. */
static long gt_obj_find_mtl(const gt_obj_ctx *C, const char *name) {
  size_t mask, i;
  if (!C->hashcap)
    return -1;
  mask = C->hashcap - 1;
  for (i = gt_obj_hash_str(name) & mask; C->hash[i]; i = (i + 1) & mask)
    if (strcmp(C->mtls[C->hash[i] - 1].name, name) == 0)
      return (long)(C->hash[i] - 1);
  return -1;
}

static int gt_obj_hash_insert(gt_obj_ctx *C, size_t idx) {
  size_t mask, i;
  if ((C->nmtl + 1) * 2 > C->hashcap) {
    size_t ncap = C->hashcap ? C->hashcap * 2 : 64, k;
    size_t *nh;
    if (ncap > SIZE_MAX / sizeof *nh)
      return -1;
    nh = calloc(ncap, sizeof *nh);
    if (!nh)
      return -1;
    for (k = 0; k < C->hashcap; k++) {
      if (C->hash[k]) {
        size_t j = gt_obj_hash_str(C->mtls[C->hash[k] - 1].name) & (ncap - 1);
        while (nh[j])
          j = (j + 1) & (ncap - 1);
        nh[j] = C->hash[k];
      }
    }
    free(C->hash);
    C->hash = nh;
    C->hashcap = ncap;
  }
  mask = C->hashcap - 1;
  for (i = gt_obj_hash_str(C->mtls[idx].name) & mask; C->hash[i]; i = (i + 1) & mask)
    ;
  C->hash[i] = idx + 1;
  return 0;
}

static void gt_obj_default_mat(gt_nff_material *m) {
  m->color[0] = m->color[1] = m->color[2] = GT_OBJ_DEFAULT_KD;
  m->kd = 1;
  m->ks = 0;
  m->shine = 0;
  m->t = 0;
  m->ior = 1;
  m->gloss = m->translucency = 0; /* OBJ has no lobes: mirrors and clear glass */
}

/* Scene index of material m, adding it if no identical one exists; -1 with
   the message written (at path:line) when there would be more than 256. */
static int gt_obj_intern(gt_obj_ctx *C, const gt_nff_material *m, const char *path, int line,
                         const char *what) {
  gt_nff_scene *S = C->scene;
  int i;
  for (i = 0; i < S->nmaterials; i++) {
    const gt_nff_material *o = &S->materials[i];
    if (o->color[0] == m->color[0] && o->color[1] == m->color[1] && o->color[2] == m->color[2] &&
        o->kd == m->kd && o->ks == m->ks && o->shine == m->shine && o->t == m->t &&
        o->ior == m->ior)
      return i;
  }
  if (S->nmaterials >= GT_NFF_MAX_MATERIALS)
    return gt_obj_error(C, path, line, "%s: too many materials (more than %d distinct ones)", what,
                        GT_NFF_MAX_MATERIALS);
  if (S->nmaterials == C->mat_cap) {
    int ncap = C->mat_cap ? C->mat_cap * 2 : 8;
    gt_nff_material *nm;
    if (ncap > GT_NFF_MAX_MATERIALS)
      ncap = GT_NFF_MAX_MATERIALS;
    nm = realloc(S->materials, (size_t)ncap * sizeof *nm);
    if (!nm)
      return gt_obj_no_memory(C, path, line, "out of memory");
    S->materials = nm;
    C->mat_cap = ncap;
  }
  S->materials[S->nmaterials] = *m;
  return S->nmaterials++;
}

/* ---- MTL ---- */

/* 'Kd r [g b]' and the other colours: one value means grey. */
static int gt_obj_mtl_color(gt_obj_ctx *C, const gt_obj_reader *R, const char *kw, double out[3]) {
  static const char *const names[3] = {"red", "green", "blue"};
  char q[GT_OBJ_QUOTE_CAP];
  size_t i;
  if (C->ntok > 0 && (strcmp(C->toks[0], "spectral") == 0 || strcmp(C->toks[0], "xyz") == 0))
    return gt_obj_error(C, R->path, R->start_line, "%s %s: only RGB colours are supported", kw,
                        C->toks[0]);
  if (C->ntok != 1 && C->ntok != 3)
    return gt_obj_error(C, R->path, R->start_line, "%s: expected 1 or 3 numbers (r [g b]), got %lu",
                        kw, (unsigned long)C->ntok);
  if (gt_obj_numbers(C, R, kw, names, C->ntok, out))
    return -1;
  if (C->ntok == 1)
    out[1] = out[2] = out[0];
  for (i = 0; i < 3; i++)
    if (out[i] < 0)
      return gt_obj_error(C, R->path, R->start_line, "%s %s must be >= 0, got %s", kw,
                          C->ntok == 1 ? "value" : names[i],
                          gt_obj_quote(q, C->toks[C->ntok == 1 ? 0 : i]));
  return 0;
}

static int gt_obj_mtl_scalar(gt_obj_ctx *C, const gt_obj_reader *R, const char *kw, double *out) {
  static const char *const names[1] = {"value"};
  if (C->ntok != 1)
    return gt_obj_error(C, R->path, R->start_line, "%s: expected 1 number, got %lu", kw,
                        (unsigned long)C->ntok);
  return gt_obj_numbers(C, R, kw, names, 1, out);
}

/* Each mapped field once per material. */
static int gt_obj_mtl_once(gt_obj_ctx *C, const gt_obj_reader *R, const char *kw, int *seen) {
  if (*seen)
    return gt_obj_error(C, R->path, R->start_line,
                        "second %s in material '%s' (the first is at "
                        "line %d)",
                        kw, C->mtls[C->cur_mtl].name, *seen);
  *seen = R->start_line;
  return 0;
}

/* Checks that need the whole block (run at the next newmtl and at EOF). */
static int gt_obj_mtl_finish(gt_obj_ctx *C, const gt_obj_reader *R) {
  gt_nff_material *m;
  if (C->cur_mtl < 0)
    return 0;
  m = &C->mtls[C->cur_mtl].m;
  if (C->d_line)
    m->t = 1.0 - C->d_val;
  else if (C->tr_line)
    m->t = C->tr_val;
  else
    m->t = 0;
  if (m->ior == 0 && m->t > 0)
    return gt_obj_error(C, R->path, C->ni_line,
                        "Ni: index of refraction must be > 0 for a transparent material "
                        "(d < 1 or Tr > 0), got 0");
  C->cur_mtl = -1;
  return 0;
}

static int gt_obj_newmtl(gt_obj_ctx *C, const gt_obj_reader *R, char *p) {
  char q[GT_OBJ_QUOTE_CAP];
  char *name = gt_obj_rest(p);
  size_t n = strlen(name);
  long old;
  gt_obj_mtl *M;
  if (gt_obj_mtl_finish(C, R))
    return -1;
  if (!*name)
    return gt_obj_error(C, R->path, R->start_line, "newmtl: missing material name");
  old = gt_obj_find_mtl(C, name);
  if (old >= 0)
    return gt_obj_error(C, R->path, R->start_line, "newmtl %s: material already defined at %s:%d",
                        gt_obj_quote(q, name), C->libs[C->mtls[old].lib], C->mtls[old].line);
  if (gt_obj_grow((void **)&C->mtls, &C->mtlcap, C->nmtl + 1, sizeof *C->mtls))
    return gt_obj_no_memory(C, R->path, R->start_line, "out of memory");
  M = &C->mtls[C->nmtl];
  M->name = malloc(n + 1);
  if (!M->name)
    return gt_obj_no_memory(C, R->path, R->start_line, "out of memory");
  memcpy(M->name, name, n + 1);
  gt_obj_default_mat(&M->m);
  M->lib = C->nlibs - 1;
  M->line = R->start_line;
  M->scene_index = -1;
  C->nmtl++;
  if (gt_obj_hash_insert(C, C->nmtl - 1))
    return gt_obj_no_memory(C, R->path, R->start_line, "out of memory");
  C->cur_mtl = (long)(C->nmtl - 1);
  C->kd_line = C->ks_line = C->ns_line = C->d_line = C->tr_line = C->ni_line = 0;
  return 0;
}

static int gt_obj_is_texture_kw(const char *kw) {
  return strncmp(kw, "map_", 4) == 0 || strcmp(kw, "bump") == 0 || strcmp(kw, "disp") == 0 ||
         strcmp(kw, "decal") == 0 || strcmp(kw, "refl") == 0;
}

static int gt_obj_ieq(const char *a, const char *b) {
  for (; *a && *b; a++, b++) {
    int x = (unsigned char)*a, y = (unsigned char)*b;
    if (x >= 'A' && x <= 'Z')
      x += 'a' - 'A';
    if (y >= 'A' && y <= 'Z')
      y += 'a' - 'A';
    if (x != y)
      return 0;
  }
  return *a == *b;
}

/* The MTL statements the loader reads (texture maps aside: any map_*). */
static const char *const gt_obj_mtl_keywords[] = {
    "newmtl", "Kd", "Ks",    "Ka",        "Ke",   "Tf",   "Ns",    "d",
    "Tr",     "Ni", "illum", "sharpness", "bump", "disp", "decal", "refl"};
#define GT_OBJ_MTL_NKEYWORDS (sizeof gt_obj_mtl_keywords / sizeof gt_obj_mtl_keywords[0])

/* kw is a statement the loader reads; otherwise an error, naming the
 * keyword meant when only the case differs. */
static int gt_obj_mtl_known(gt_obj_ctx *C, const gt_obj_reader *R, const char *kw) {
  char q[GT_OBJ_QUOTE_CAP];
  size_t i;
  for (i = 0; i < GT_OBJ_MTL_NKEYWORDS; i++)
    if (strcmp(kw, gt_obj_mtl_keywords[i]) == 0)
      return 0;
  if (gt_obj_is_texture_kw(kw))
    return 0;
  for (i = 0; i < GT_OBJ_MTL_NKEYWORDS; i++)
    if (gt_obj_ieq(kw, gt_obj_mtl_keywords[i]))
      return gt_obj_error(C, R->path, R->start_line,
                          "unknown MTL statement %s (keywords are case-sensitive: '%s'?)",
                          gt_obj_quote(q, kw), gt_obj_mtl_keywords[i]);
  return gt_obj_error(C, R->path, R->start_line, "unknown MTL statement %s", gt_obj_quote(q, kw));
}

/* d (dissolve) or Tr (transparency): between 0 and 1, and when both are
 * given, Tr = 1 - d. Neither is rendered. */
static int gt_obj_mtl_opacity(gt_obj_ctx *C, const gt_obj_reader *R, const char *kw) {
  char q[GT_OBJ_QUOTE_CAP];
  double x;
  int is_d = kw[0] == 'd';
  if (is_d && C->ntok > 0 && strcmp(C->toks[0], "-halo") == 0)
    return gt_obj_error(C, R->path, R->start_line, "d -halo is not supported");
  if (gt_obj_mtl_once(C, R, kw, is_d ? &C->d_line : &C->tr_line) || gt_obj_mtl_scalar(C, R, kw, &x))
    return -1;
  if (!(x >= 0 && x <= 1))
    return gt_obj_error(C, R->path, R->start_line, "%s must be between 0 and 1, got %s", kw,
                        gt_obj_quote(q, C->toks[0]));
  if (is_d)
    C->d_val = x;
  else
    C->tr_val = x;
  if (C->d_line && C->tr_line && fabs(C->d_val - (1.0 - C->tr_val)) > 1e-6)
    return gt_obj_error(C, R->path, R->start_line,
                        "%s %g contradicts %s %g at line %d (Tr = 1 - d)", kw, x, is_d ? "Tr" : "d",
                        is_d ? C->tr_val : C->d_val, is_d ? C->tr_line : C->d_line);
  return 0;
}

/* The value of statement kw (known, not newmtl, not a texture map) into
 * material m, checked. One branch per keyword. */
static int gt_obj_mtl_value(gt_obj_ctx *C, const gt_obj_reader *R, const char *kw,
                            gt_nff_material *m) {
  char q[GT_OBJ_QUOTE_CAP];
  double c[3], x;
  if (strcmp(kw, "Kd") == 0) {
    if (gt_obj_mtl_once(C, R, kw, &C->kd_line) || gt_obj_mtl_color(C, R, kw, c))
      return -1;
    memcpy(m->color, c, sizeof c);
    m->kd = 1;
    return 0;
  }
  if (strcmp(kw, "Ks") == 0) {
    if (gt_obj_mtl_once(C, R, kw, &C->ks_line) || gt_obj_mtl_color(C, R, kw, c))
      return -1;
    m->ks = c[0] > c[1] ? c[0] : c[1];
    if (c[2] > m->ks)
      m->ks = c[2];
    return 0;
  }
  if (strcmp(kw, "Ka") == 0 || strcmp(kw, "Ke") == 0 || strcmp(kw, "Tf") == 0)
    return gt_obj_mtl_color(C, R, kw, c); /* validated, not used */
  if (strcmp(kw, "Ns") == 0) {
    if (gt_obj_mtl_once(C, R, kw, &C->ns_line) || gt_obj_mtl_scalar(C, R, kw, &x))
      return -1;
    if (x < 0)
      return gt_obj_error(C, R->path, R->start_line, "Ns (Phong exponent) must be >= 0, got %s",
                          gt_obj_quote(q, C->toks[0]));
    m->shine = x;
    return 0;
  }
  if (strcmp(kw, "d") == 0 || strcmp(kw, "Tr") == 0)
    return gt_obj_mtl_opacity(C, R, kw);
  if (strcmp(kw, "Ni") == 0) {
    if (gt_obj_mtl_once(C, R, kw, &C->ni_line) || gt_obj_mtl_scalar(C, R, kw, &x))
      return -1;
    if (x < 0)
      return gt_obj_error(C, R->path, R->start_line, "Ni: index of refraction must be > 0, got %s",
                          gt_obj_quote(q, C->toks[0]));
    m->ior = x;
    return 0;
  }
  if (strcmp(kw, "illum") == 0) {
    long long v;
    if (C->ntok != 1 || gt_obj_parse_index(C->toks[0], strlen(C->toks[0]), &v) || v < 0 || v > 10)
      return gt_obj_error(C, R->path, R->start_line,
                          "illum: expected one illumination model 0..10, got %s",
                          C->ntok ? gt_obj_quote(q, C->toks[0]) : "nothing");
    return 0;
  }
  /* sharpness */
  if (gt_obj_mtl_scalar(C, R, kw, &x))
    return -1;
  if (x < 0)
    return gt_obj_error(C, R->path, R->start_line, "sharpness must be >= 0, got %s",
                        gt_obj_quote(q, C->toks[0]));
  return 0;
}

static int gt_obj_mtl_statement(gt_obj_ctx *C, const gt_obj_reader *R, const char *kw, char *p) {
  char q[GT_OBJ_QUOTE_CAP];
  if (strcmp(kw, "newmtl") == 0)
    return gt_obj_newmtl(C, R, p);
  if (gt_obj_split(C, R, p) || gt_obj_mtl_known(C, R, kw))
    return -1;
  if (C->cur_mtl < 0)
    return gt_obj_error(C, R->path, R->start_line, "%s before any newmtl", gt_obj_quote(q, kw));
  if (gt_obj_is_texture_kw(kw)) {
    if (C->ntok == 0)
      return gt_obj_error(C, R->path, R->start_line, "%s: missing file name", kw);
    return 0; /* textures are not used */
  }
  return gt_obj_mtl_value(C, R, kw, &C->mtls[C->cur_mtl].m);
}

static int gt_obj_open(const char *path, FILE **fp) {
  struct stat st;
  *fp = fopen(path, "rb");
  if (!*fp)
    return errno ? errno : ENOENT;
  /* fopen succeeds on a directory on Linux */
  if (fstat(fileno(*fp), &st) == 0 && S_ISDIR(st.st_mode)) {
    fclose(*fp);
    *fp = NULL;
    return EISDIR;
  }
  return 0;
}

static void gt_obj_reader_init(gt_obj_reader *R, gt_obj_ctx *C, FILE *fp, const char *path) {
  R->C = C;
  R->fp = fp;
  R->path = path;
  R->bpos = R->blen = 0;
  R->eof = 0;
  R->line = NULL;
  R->len = R->cap = 0;
  R->next_line = 1;
  R->start_line = 1;
  R->any_bytes = 0;
  R->last_c = 0;
}

/* Reads the MTL file at libs[nlibs - 1]. */
static int gt_obj_read_mtl(gt_obj_ctx *C, FILE *fp) {
  gt_obj_reader *R = malloc(sizeof *R);
  const char *path = C->libs[C->nlibs - 1];
  int rc;
  if (!R) {
    fclose(fp);
    return gt_obj_no_memory(C, path, -1, "out of memory");
  }
  gt_obj_reader_init(R, C, fp, path);
  C->cur_mtl = -1;
  while ((rc = gt_obj_read_line(R)) > 0) {
    char *p = R->line, *kw = gt_obj_tok(&p);
    if (!kw)
      continue;
    if (gt_obj_mtl_statement(C, R, kw, p)) {
      rc = -1;
      break;
    }
  }
  if (rc == 0 && C->cur_mtl >= 0 && gt_obj_mtl_finish(C, R))
    rc = -1;
  free(R->line);
  free(R);
  fclose(fp);
  return rc < 0 ? -1 : 0;
}

/* Reads the MTL file 'name' (relative to the OBJ's directory) unless it
   has been read already. */
static int gt_obj_mtllib_one(gt_obj_ctx *C, const gt_obj_reader *R, const char *name) {
  char q[GT_OBJ_QUOTE_CAP];
  size_t dl = name[0] == '/' ? 0 : C->dir_len, nl = strlen(name), k;
  char *full;
  FILE *fp;
  int e;
  if (dl + nl + 1 < nl)
    return gt_obj_no_memory(C, R->path, R->start_line, "out of memory");
  full = malloc(dl + nl + 1);
  if (!full)
    return gt_obj_no_memory(C, R->path, R->start_line, "out of memory");
  memcpy(full, C->obj_path, dl);
  memcpy(full + dl, name, nl + 1);
  for (k = 0; k < C->nlibs; k++) {
    if (strcmp(C->libs[k], full) == 0) {
      free(full);
      return 0;
    }
  }
  if (gt_obj_grow((void **)&C->libs, &C->libcap, C->nlibs + 1, sizeof *C->libs)) {
    free(full);
    return gt_obj_no_memory(C, R->path, R->start_line, "out of memory");
  }
  C->libs[C->nlibs++] = full;
  e = gt_obj_open(full, &fp);
  if (e)
    return gt_obj_error(C, R->path, R->start_line, "mtllib: cannot open %s: %s",
                        gt_obj_quote(q, full), strerror(e));
  return gt_obj_read_mtl(C, fp);
}

/* Reads every file named on an mtllib line. */
static int gt_obj_mtllib(gt_obj_ctx *C, const gt_obj_reader *R) {
  size_t i, nnames = C->ntok;
  char **names;
  int rc = 0;
  if (nnames == 0)
    return gt_obj_error(C, R->path, R->start_line, "mtllib: missing file name");
  /* reading an MTL reuses C->toks; the names themselves live in R->line */
  names = malloc(nnames * sizeof *names);
  if (!names)
    return gt_obj_no_memory(C, R->path, R->start_line, "out of memory");
  memcpy(names, C->toks, nnames * sizeof *names);
  for (i = 0; i < nnames && rc == 0; i++)
    rc = gt_obj_mtllib_one(C, R, names[i]);
  free(names);
  return rc;
}

/* ---- OBJ statements ---- */

static int gt_obj_vertex(gt_obj_ctx *C, const gt_obj_reader *R) {
  static const char *const names[4] = {"x", "y", "z", "w"};
  double xyzw[4];
  if (C->ntok == 6 || C->ntok == 7)
    return gt_obj_error(C, R->path, R->start_line,
                        "v: vertex colours (x y z r g b) are not supported; expected 3 or 4 "
                        "numbers (x y z [w]), got %lu",
                        (unsigned long)C->ntok);
  if (C->ntok != 3 && C->ntok != 4)
    return gt_obj_error(C, R->path, R->start_line,
                        "v: expected 3 or 4 numbers (x y z [w]), got %lu", (unsigned long)C->ntok);
  if (gt_obj_numbers(C, R, "v", names, C->ntok, xyzw))
    return -1;
  if (gt_obj_grow((void **)&C->v, &C->vcap, C->nv + 1, sizeof *C->v))
    return gt_obj_no_memory(C, R->path, R->start_line, "out of memory");
  memcpy(C->v[C->nv++], xyzw, sizeof C->v[0]); /* w only matters for rational curves */
  return 0;
}

static int gt_obj_normal(gt_obj_ctx *C, const gt_obj_reader *R) {
  static const char *const names[3] = {"x", "y", "z"};
  double xyz[3];
  if (C->ntok != 3)
    return gt_obj_error(C, R->path, R->start_line, "vn: expected 3 numbers (x y z), got %lu",
                        (unsigned long)C->ntok);
  if (gt_obj_numbers(C, R, "vn", names, 3, xyz))
    return -1;
  if (gt_obj_grow((void **)&C->vn, &C->vncap, C->nvn + 1, sizeof *C->vn))
    return gt_obj_no_memory(C, R->path, R->start_line, "out of memory");
  memcpy(C->vn[C->nvn++], xyz, sizeof xyz);
  return 0;
}

static int gt_obj_texvertex(gt_obj_ctx *C, const gt_obj_reader *R) {
  static const char *const names[3] = {"u", "v", "w"};
  double uvw[3];
  if (C->ntok < 1 || C->ntok > 3)
    return gt_obj_error(C, R->path, R->start_line,
                        "vt: expected 1 to 3 numbers (u [v [w]]), "
                        "got %lu",
                        (unsigned long)C->ntok);
  if (gt_obj_numbers(C, R, "vt", names, C->ntok, uvw))
    return -1;
  if (C->nvt == SIZE_MAX)
    return gt_obj_error(C, R->path, R->start_line, "too many texture vertices");
  C->nvt++;
  return 0;
}

/* Resolves index text s[0..len) against count elements of kind 'what'. */
static int gt_obj_resolve(gt_obj_ctx *C, const gt_obj_reader *R, int vertex, const char *what,
                          const char *plural, const char *s, size_t len, size_t count,
                          size_t *out) {
  long long idx;
  if (gt_obj_parse_index(s, len, &idx))
    return gt_obj_error(C, R->path, R->start_line, "f vertex %d: %s index '%.*s' is not an integer",
                        vertex, what, (int)(len > 40 ? 40 : len), s);
  if (idx == 0)
    return gt_obj_error(C, R->path, R->start_line,
                        "f vertex %d: %s index 0 is invalid (indices start at 1; negative ones "
                        "count back from the last)",
                        vertex, what);
  if (idx > 0 && (unsigned long long)idx <= count) {
    *out = (size_t)(idx - 1);
    return 0;
  }
  if (idx < 0 && (unsigned long long)(-idx) <= count) {
    *out = count - (size_t)(-idx);
    return 0;
  }
  return gt_obj_error(C, R->path, R->start_line,
                      "f vertex %d: %s index %.*s out of range (%lu %s defined so far)", vertex,
                      what, (int)(len > 40 ? 40 : len), s, (unsigned long)count, plural);
}

static void gt_obj_grow_box(gt_obj_ctx *C, const double p[3]) {
  int k;
  for (k = 0; k < 3; k++) {
    if (p[k] < C->lo[k])
      C->lo[k] = p[k];
    if (p[k] > C->hi[k])
      C->hi[k] = p[k];
  }
}

/* The face's size and the scene's room for it: a vertex defined, 3 to
 * GT_NFF_MAX_VERTS vertices (n, capped for the message), a surface id left. */
static int gt_obj_face_fits(gt_obj_ctx *C, const gt_obj_reader *R, int n) {
  if (C->nv == 0)
    return gt_obj_error(C, R->path, R->start_line, "f: face before any vertex ('v')");
  if (C->ntok < 3)
    return gt_obj_error(C, R->path, R->start_line,
                        "f: face has %d vertices; a face needs at least 3", n);
  if (C->ntok > GT_NFF_MAX_VERTS)
    return gt_obj_error(C, R->path, R->start_line,
                        "f: face has %lu vertices; at most %d (the renderer's limit)",
                        (unsigned long)C->ntok, GT_NFF_MAX_VERTS);
  if (C->scene->nsurfaces >= GT_OBJ_MAX_SURFACES)
    return gt_obj_error(C, R->path, R->start_line,
                        "too many faces (more than %d: surface ids are 24-bit)",
                        GT_OBJ_MAX_SURFACES);
  return 0;
}

/* Vertex reference i of the face (v, v/vt, v//vn or v/vt/vn) into
 * C->fv[i] and C->fn[i]. Vertex 0 decides whether the face has normals
 * (*with_n); every other vertex must agree. */
static int gt_obj_face_vertex(gt_obj_ctx *C, const gt_obj_reader *R, int i, int *with_n) {
  char q[GT_OBJ_QUOTE_CAP];
  const char *t = C->toks[i], *s1 = strchr(t, '/'), *s2 = s1 ? strchr(s1 + 1, '/') : NULL;
  size_t len = strlen(t), vlen = s1 ? (size_t)(s1 - t) : len;
  int has_n = s2 != NULL;
  if ((s2 && strchr(s2 + 1, '/')) || vlen == 0 || (s1 && !s2 && s1[1] == '\0') ||
      (s2 && s2[1] == '\0'))
    return gt_obj_error(C, R->path, R->start_line,
                        "f vertex %d: bad vertex reference %s (expected v, v/vt, v//vn or "
                        "v/vt/vn)",
                        i + 1, gt_obj_quote(q, t));
  if (gt_obj_resolve(C, R, i + 1, "vertex", "vertices", t, vlen, C->nv, &C->fv[i]))
    return -1;
  if (s1 && (s2 ? s2 > s1 + 1 : 1)) {
    size_t tlen = s2 ? (size_t)(s2 - s1 - 1) : strlen(s1 + 1), ti;
    if (gt_obj_resolve(C, R, i + 1, "texture vertex", "texture vertices", s1 + 1, tlen, C->nvt,
                       &ti))
      return -1;
  }
  if (i == 0)
    *with_n = has_n;
  else if (has_n != *with_n)
    return gt_obj_error(
        C, R->path, R->start_line,
        "f: vertex %d %s; either every vertex of a face names a normal "
        "(v//vn, v/vt/vn) or none does",
        i + 1, has_n ? "has a normal but vertex 1 has none" : "has no normal but vertex 1 has one");
  if (has_n) {
    if (gt_obj_resolve(C, R, i + 1, "normal", "normals", s2 + 1, strlen(s2 + 1), C->nvn, &C->fn[i]))
      return -1;
    /* a zero normal would turn into NaN when the shader normalises it */
    if (gt_vec3_maxabs(C->vn[C->fn[i]]) == 0)
      return gt_obj_error(C, R->path, R->start_line, "f vertex %d: normal %lu is the zero vector",
                          i + 1, (unsigned long)(C->fn[i] + 1));
  }
  return 0;
}

/* The face's n points (and normals, with_n) copied into the scene's pool,
 * refused when they span no area. */
static int gt_obj_face_points(gt_obj_ctx *C, const gt_obj_reader *R, int n, int with_n,
                              double (**verts_out)[3], double (**normals_out)[3]) {
  double(*verts)[3], (*normals)[3] = NULL;
  int i, too_big;
  verts = gt_nff_pool_reserve(C->scene, &C->next_block_cap, (size_t)n * (with_n ? 2 : 1));
  if (!verts)
    return gt_obj_no_memory(C, R->path, R->start_line, "out of memory");
  if (with_n)
    normals = verts + n;
  for (i = 0; i < n; i++) {
    memcpy(verts[i], C->v[C->fv[i]], sizeof verts[i]);
    if (with_n)
      memcpy(normals[i], C->vn[C->fn[i]], sizeof normals[i]);
  }
  if (gt_nff_degenerate(verts, n, &too_big)) {
    if (too_big)
      return gt_obj_error(C, R->path, R->start_line, "f: face coordinates are too large");
    return gt_obj_error(C, R->path, R->start_line,
                        "f: degenerate face: zero area (all %d vertices coincident or collinear)",
                        n);
  }
  *verts_out = verts;
  *normals_out = normals;
  return 0;
}

/* The material of the next face: the usemtl in force, or the default
 * material, made the first time a face needs it. */
static int gt_obj_face_material(gt_obj_ctx *C, const gt_obj_reader *R) {
  if (C->cur_material < 0) {
    if (C->default_material < 0) {
      gt_nff_material m;
      gt_obj_default_mat(&m);
      C->default_material = gt_obj_intern(C, &m, R->path, R->start_line, "f (default material)");
      if (C->default_material < 0)
        return -1;
    }
    C->cur_material = C->default_material;
  }
  return 0;
}

/* A polygon of n vertices appended to the scene's surfaces, and the
 * bounding box grown to hold it. */
static int gt_obj_add_polygon(gt_obj_ctx *C, const gt_obj_reader *R, int n, double (*verts)[3],
                              double (*normals)[3]) {
  gt_nff_scene *S = C->scene;
  gt_nff_surface *s;
  int i;
  if (S->nsurfaces == C->surf_cap) {
    int ncap = C->surf_cap ? C->surf_cap * 2 : 64;
    gt_nff_surface *ns;
    if (ncap > GT_OBJ_MAX_SURFACES || ncap < C->surf_cap)
      ncap = GT_OBJ_MAX_SURFACES;
    ns = realloc(S->surfaces, (size_t)ncap * sizeof *ns);
    if (!ns)
      return gt_obj_no_memory(C, R->path, R->start_line, "out of memory");
    S->surfaces = ns;
    C->surf_cap = ncap;
  }
  s = &S->surfaces[S->nsurfaces++];
  memset(s, 0, sizeof *s);
  s->kind = GT_NFF_POLYGON;
  s->material = C->cur_material;
  s->line = R->start_line;
  s->nverts = n;
  s->verts = verts;
  s->normals = normals;
  for (i = 0; i < n; i++)
    gt_obj_grow_box(C, verts[i]);
  return 0;
}

static int gt_obj_face(gt_obj_ctx *C, const gt_obj_reader *R) {
  double(*verts)[3] = NULL, (*normals)[3] = NULL;
  int n = (int)(C->ntok > 100000 ? 100000 : C->ntok), i, with_n = 0;
  if (gt_obj_face_fits(C, R, n))
    return -1;
  for (i = 0; i < n; i++)
    if (gt_obj_face_vertex(C, R, i, &with_n))
      return -1;
  if (gt_obj_face_points(C, R, n, with_n, &verts, &normals) || gt_obj_face_material(C, R))
    return -1;
  return gt_obj_add_polygon(C, R, n, verts, normals);
}

static int gt_obj_usemtl(gt_obj_ctx *C, const gt_obj_reader *R, char *p) {
  char q[GT_OBJ_QUOTE_CAP];
  char *name = gt_obj_rest(p);
  long i;
  gt_obj_mtl *M;
  if (!*name)
    return gt_obj_error(C, R->path, R->start_line, "usemtl: missing material name");
  i = gt_obj_find_mtl(C, name);
  if (i < 0)
    return gt_obj_error(
        C, R->path, R->start_line, "usemtl %s: no such material%s", gt_obj_quote(q, name),
        C->nlibs ? " in the mtllib files read so far" : " (no mtllib line before this one)");
  M = &C->mtls[i];
  if (M->scene_index < 0) {
    char what[GT_OBJ_QUOTE_CAP + 16];
    snprintf(what, sizeof what, "usemtl %s", gt_obj_quote(q, name));
    M->scene_index = gt_obj_intern(C, &M->m, R->path, R->start_line, what);
    if (M->scene_index < 0)
      return -1;
  }
  C->cur_material = M->scene_index;
  return 0;
}

static int gt_obj_smooth(gt_obj_ctx *C, const gt_obj_reader *R) {
  char q[GT_OBJ_QUOTE_CAP];
  long long v;
  if (C->ntok != 1)
    return gt_obj_error(C, R->path, R->start_line,
                        "s: expected one value ('off' or a smoothing group number), got %lu",
                        (unsigned long)C->ntok);
  if (strcmp(C->toks[0], "off") == 0 ||
      (gt_obj_parse_index(C->toks[0], strlen(C->toks[0]), &v) == 0 && v >= 0))
    return 0;
  return gt_obj_error(C, R->path, R->start_line,
                      "s: expected 'off' or a smoothing group number, got %s",
                      gt_obj_quote(q, C->toks[0]));
}

static int gt_obj_is_unsupported(const char *kw) {
  static const char *const words[] = {
      "vp",    "cstype",   "deg",      "bmat", "step",   "curv",   "curv2",      "surf",
      "parm",  "trim",     "hole",     "scrv", "sp",     "end",    "con",        "mg",
      "bevel", "c_interp", "d_interp", "lod",  "usemap", "maplib", "shadow_obj", "trace_obj",
      "ctech", "stech",    "call",     "csh",  "fo"};
  size_t i;
  for (i = 0; i < sizeof words / sizeof words[0]; i++)
    if (strcmp(kw, words[i]) == 0)
      return 1;
  return 0;
}

static int gt_obj_statement(gt_obj_ctx *C, const gt_obj_reader *R, const char *kw, char *p) {
  char q[GT_OBJ_QUOTE_CAP];
  if (strcmp(kw, "usemtl") == 0)
    return gt_obj_usemtl(C, R, p);
  if (strcmp(kw, "o") == 0 || strcmp(kw, "g") == 0)
    return 0; /* names are not used */
  if (gt_obj_split(C, R, p))
    return -1;
  if (strcmp(kw, "v") == 0)
    return gt_obj_vertex(C, R);
  if (strcmp(kw, "f") == 0)
    return gt_obj_face(C, R);
  if (strcmp(kw, "vn") == 0)
    return gt_obj_normal(C, R);
  if (strcmp(kw, "vt") == 0)
    return gt_obj_texvertex(C, R);
  if (strcmp(kw, "mtllib") == 0)
    return gt_obj_mtllib(C, R);
  if (strcmp(kw, "s") == 0)
    return gt_obj_smooth(C, R);
  if (strcmp(kw, "l") == 0 || strcmp(kw, "p") == 0)
    return gt_obj_error(C, R->path, R->start_line,
                        "'%s': lines/points are not supported (only faces, 'f', are rendered)", kw);
  if (gt_obj_is_unsupported(kw))
    return gt_obj_error(C, R->path, R->start_line, "OBJ statement %s is not supported",
                        gt_obj_quote(q, kw));
  return gt_obj_error(C, R->path, R->start_line, "unknown statement %s", gt_obj_quote(q, kw));
}

/* ---- view ---- */

static int gt_obj_check_res(gt_obj_ctx *C, const gt_obj_options *opt) {
  gt_nff_scene *S = C->scene;
  if (!opt || (opt->width == 0 && opt->height == 0)) {
    S->res[0] = S->res[1] = GT_OBJ_DEFAULT_RES;
    return 0;
  }
  if (opt->width < 1 || opt->width > 4096 || opt->height < 1 || opt->height > 4096)
    return gt_obj_error_at(C, C->obj_path, "image size %dx%d: each side must be 1..4096",
                           opt->width, opt->height);
  S->res[0] = opt->width;
  S->res[1] = opt->height;
  return 0;
}

/* The caller's view, checked as nff.c checks a 'v' block. */
static int gt_obj_check_view(gt_obj_ctx *C, const gt_obj_options *opt) {
  double d[3], ds[3], us[3], c[3];
  int k;
  for (k = 0; k < 3; k++)
    if (!isfinite(opt->from[k]) || !isfinite(opt->at[k]) || !isfinite(opt->up[k]))
      return gt_obj_error_at(C, C->obj_path, "view: coordinates must be finite numbers");
  gt_vec3_sub(opt->at, opt->from, d);
  if (!gt_vec3_scaled(d, ds)) {
    if (d[0] == 0 && d[1] == 0 && d[2] == 0)
      return gt_obj_error_at(C, C->obj_path, "view: 'from' and 'at' are the same point");
    return gt_obj_error_at(C, C->obj_path, "view: 'at' - 'from' is too large");
  }
  if (!gt_vec3_scaled(opt->up, us))
    return gt_obj_error_at(C, C->obj_path, "view: 'up' is the zero vector");
  gt_vec3_cross(us, ds, c);
  if (gt_vec3_len(c) <= GT_OBJ_PARALLEL_EPS * gt_vec3_len(us) * gt_vec3_len(ds))
    return gt_obj_error_at(C, C->obj_path,
                           "view: 'up' is parallel to the view direction (at - from)");
  if (!(opt->angle > 0 && opt->angle < 180))
    return gt_obj_error_at(C, C->obj_path, "view: angle must be > 0 and < 180 degrees, got %g",
                           opt->angle);
  return 0;
}

/* Camera (unless given) and the light, once every face is known. */
static int gt_obj_frame(gt_obj_ctx *C, const gt_obj_options *opt, int eof_line) {
  gt_nff_scene *S = C->scene;
  double f[3], r[3], u[3], dist;
  int k, i, j;

  if (opt && opt->has_view) {
    memcpy(S->from, opt->from, sizeof S->from);
    memcpy(S->at, opt->at, sizeof S->at);
    memcpy(S->up, opt->up, sizeof S->up);
    S->angle = opt->angle;
  } else {
    double c[3], R2 = 0, half = GT_OBJ_FRAME_FOV * 0.5 * GT_OBJ_PI / 180.0, t;
    for (k = 0; k < 3; k++)
      c[k] = C->lo[k] * 0.5 + C->hi[k] * 0.5;
    for (i = 0; i < S->nsurfaces; i++) {
      const gt_nff_surface *s = &S->surfaces[i];
      for (j = 0; j < s->nverts; j++) {
        double e[3], l2;
        for (k = 0; k < 3; k++)
          e[k] = s->verts[j][k] - c[k];
        l2 = e[0] * e[0] + e[1] * e[1] + e[2] * e[2];
        if (l2 > R2)
          R2 = l2;
      }
    }
    dist = sqrt(R2) / sin(half);
    if (!isfinite(dist) || !(dist > 0))
      return gt_obj_error(C, C->obj_path, eof_line,
                          "the model is too large (or too small) to frame: bounding radius %g",
                          sqrt(R2));
    memcpy(S->at, c, sizeof c);
    S->from[0] = c[0];
    S->from[1] = c[1];
    S->from[2] = c[2] + dist;
    if (!isfinite(S->from[2]))
      return gt_obj_error(C, C->obj_path, eof_line, "the model is too large to frame");
    S->up[0] = 0;
    S->up[1] = 1;
    S->up[2] = 0;
    /* the angle spans the width: 45 degrees in the narrower dimension */
    t = tan(half);
    if (S->res[0] > S->res[1])
      t *= (double)S->res[0] / S->res[1];
    S->angle = 2 * atan(t) * 180.0 / GT_OBJ_PI;
  }
  S->hither = 0;

  /* one light up and to the right of the eye */
  gt_vec3_sub(S->at, S->from, f);
  dist = gt_vec3_len(f);
  gt_vec3_cross(f, S->up, r);
  gt_vec3_cross(r, f, u);
  if (!isfinite(dist) || !gt_obj_unit(r) || !gt_obj_unit(u))
    return gt_obj_error_at(C, C->obj_path, "view: cannot place the light");
  /* calloc: every field, the area-light ones too (a point light has no
   * radius or edges, and gt_map reads its shape) */
  S->lights = calloc(1, sizeof *S->lights);
  if (!S->lights)
    return gt_obj_no_memory(C, C->obj_path, -1, "out of memory");
  S->nlights = 1;
  S->lights[0].shape = GT_NFF_POINT_LIGHT;
  for (k = 0; k < 3; k++) {
    S->lights[0].pos[k] = S->from[k] + 0.5 * dist * (r[k] + u[k]);
    S->lights[0].color[k] = 1.0;
    if (!isfinite(S->lights[0].pos[k]))
      return gt_obj_error_at(C, C->obj_path, "view: cannot place the light");
  }
  S->background[0] = S->background[1] = S->background[2] = 0;
  S->has_view = 1;
  return 0;
}

/* ---- entry points ---- */

static void gt_obj_ctx_free(gt_obj_ctx *C) {
  size_t i;
  free(C->v);
  free(C->vn);
  for (i = 0; i < C->nmtl; i++)
    free(C->mtls[i].name);
  free(C->mtls);
  free(C->hash);
  for (i = 0; i < C->nlibs; i++)
    free(C->libs[i]);
  free(C->libs);
  free(C->toks);
}

static int gt_obj_parse(gt_obj_ctx *C, FILE *fp, const gt_obj_options *opt) {
  gt_obj_reader *R = malloc(sizeof *R);
  int rc, eof_line;
  if (!R) {
    fclose(fp);
    return gt_obj_no_memory(C, C->obj_path, -1, "out of memory");
  }
  gt_obj_reader_init(R, C, fp, C->obj_path);
  while ((rc = gt_obj_read_line(R)) > 0) {
    char *p = R->line, *kw = gt_obj_tok(&p);
    if (!kw)
      continue;
    if (gt_obj_statement(C, R, kw, p)) {
      rc = -1;
      break;
    }
  }
  eof_line = gt_obj_eof_line(R);
  free(R->line);
  free(R);
  fclose(fp);
  if (rc < 0)
    return -1;
  if (C->scene->nsurfaces == 0)
    return gt_obj_error(C, C->obj_path, eof_line, "no faces ('f') in the file");
  return gt_obj_frame(C, opt, eof_line);
}

int gt_obj_load(const char *path, const gt_obj_options *opt, gt_nff_scene *scene, char *err,
                size_t errcap) {
  gt_obj_ctx *C;
  const char *slash;
  FILE *fp;
  int rc, e;

  if (err && errcap)
    err[0] = '\0';
  if (scene)
    memset(scene, 0, sizeof *scene);
  if (!path || !scene) {
    if (err && errcap)
      snprintf(err, errcap, "%s: invalid argument", path ? path : "(null)");
    return GT_EINVAL;
  }
  C = calloc(1, sizeof *C);
  if (!C) {
    if (err && errcap)
      snprintf(err, errcap, "%s: out of memory", path);
    return GT_ENOMEM;
  }
  C->err = err;
  C->errcap = errcap;
  C->scene = scene;
  C->obj_path = path;
  slash = strrchr(path, '/');
  C->dir_len = slash ? (size_t)(slash - path) + 1 : 0;
  C->cur_mtl = -1;
  C->cur_material = -1;
  C->default_material = -1;
  C->next_block_cap = GT_NFF_POOL_FIRST_BLOCK;
  C->lo[0] = C->lo[1] = C->lo[2] = HUGE_VAL;
  C->hi[0] = C->hi[1] = C->hi[2] = -HUGE_VAL;

  rc = gt_obj_check_res(C, opt);
  if (rc == 0 && opt && opt->has_view)
    rc = gt_obj_check_view(C, opt);
  if (rc == 0) {
    e = gt_obj_open(path, &fp);
    if (e)
      rc = gt_obj_error_at(C, path, "cannot open: %s", strerror(e));
    else
      rc = gt_obj_parse(C, fp, opt);
  }
  int out_of_memory = C->out_of_memory;
  gt_obj_ctx_free(C);
  free(C);
  if (rc) {
    gt_nff_free(scene);
    return out_of_memory ? GT_ENOMEM : GT_EINVAL;
  }
  return GT_OK;
}

int gt_obj_is_obj_path(const char *path) {
  size_t n = path ? strlen(path) : 0;
  return n >= 4 && gt_obj_ieq(path + n - 4, ".obj");
}
