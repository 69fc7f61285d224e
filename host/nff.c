/*
 * nff.c - strict NFF scene loader (see nff.h and the SPD's NFF.TXT).
 *
 * The file is read as a stream of whitespace-separated tokens, not as lines,
 * because NFF lets a primitive span lines ('p 4' then one vertex per line,
 * the spec's 'c' layout over three lines). Each token remembers the line it
 * starts on so every error names the line of the offending token. The token
 * buffer grows on demand, so a line of any length is read correctly; only a
 * single absurdly long token (> GT_NFF_MAX_TOKEN bytes) is rejected, with a
 * message, instead of eating memory.
 */
/* fileno and fstat are POSIX; the Makefile defines this too. */
#ifndef _POSIX_C_SOURCE
#define _POSIX_C_SOURCE 200809L
#endif

#include "nff.h"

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

/* No number or keyword needs more than a few dozen characters; 64 KiB leaves
   room for pathological but legal spellings like 0.000...0001. */
#define GT_NFF_MAX_TOKEN 65536

/* Relative thresholds for "zero" in the geometric checks. Both compare
   quantities that have been scaled to unit size, so they do not depend on
   the scene's units: GT_NFF_AREA_EPS bounds 2*area / extent^2 of a polygon,
   GT_NFF_PARALLEL_EPS the sine of the angle between up and at - from. */
#define GT_NFF_AREA_EPS 1e-12
#define GT_NFF_PARALLEL_EPS 1e-9

/* Vertex storage: a list of blocks that never move once allocated, so the
   verts/normals pointers handed out stay valid while the scene grows. A
   polygon's storage is always contiguous within one block. */
typedef struct gt_nff_block {
  struct gt_nff_block *next;
  size_t used, cap;
  double v[][3];
} gt_nff_block;

#define GT_NFF_BLOCK_MAX 65536

typedef struct {
  FILE *fp;
  const char *path;
  char *err;
  size_t errcap;
  gt_nff_scene *scene;
  int failed;
  int out_of_memory; /* the first error was a failed allocation */

  /* tokenizer */
  int line;      /* line the reader is on */
  int any_bytes; /* file had at least one byte (for the EOF line) */
  int last_c;    /* last byte read (for the EOF line) */
  char *tok;     /* current token, NUL-terminated */
  size_t toklen, tokcap;
  int tok_line; /* line of the current token */
  int peeked;   /* tok holds a token that has not been consumed yet */
  int peek_rc;  /* what the lexer returned for the peeked token */
  int num_line; /* line of the last number read by gt_nff_num/gt_nff_int */

  /* entity being parsed, for messages */
  const char *ent;
  int ent_line;
  const char *prev_ent; /* last complete entity, for "extra value" hints */
  int prev_line;

  int cur_material;                   /* -1 until the first 'f' */
  double cur_gloss, cur_translucency; /* in force for the objects that follow */
  double cur_motion[3];               /* the last 'motion' line's (0 0 0 before any) */
  int view_line, bg_line, fog_line;
  int surf_cap, mat_cap, light_cap;
  size_t next_block_cap;
  char qbuf[64];
} gt_nff_parser;

#if defined(__GNUC__)
#define GT_NFF_PRINTF(a, b) __attribute__((format(printf, a, b)))
#else
#define GT_NFF_PRINTF(a, b)
#endif

static int gt_nff_error(gt_nff_parser *P, int line, const char *fmt, ...) GT_NFF_PRINTF(3, 4);

/* Records the first error only: later failures while unwinding are
   consequences of it and would hide the real cause. */
static int gt_nff_error(gt_nff_parser *P, int line, const char *fmt, ...) {
  va_list ap;
  int n;
  if (P->failed)
    return -1;
  P->failed = 1;
  if (!P->err || P->errcap == 0)
    return -1;
  n = snprintf(P->err, P->errcap, "%s:%d: ", P->path, line);
  if (n >= 0 && (size_t)n < P->errcap) {
    va_start(ap, fmt);
    vsnprintf(P->err + n, P->errcap - (size_t)n, fmt, ap);
    va_end(ap);
  }
  return -1;
}

/* An allocation failed: the first error, unless one came before. */
static int gt_nff_no_memory(gt_nff_parser *P, int line) {
  if (!P->failed)
    P->out_of_memory = 1;
  return gt_nff_error(P, line, "out of memory");
}

static void gt_nff_io_error(char *err, size_t errcap, const char *path, const char *what,
                            int errnum) {
  if (err && errcap)
    snprintf(err, errcap, "%s: %s: %s", path, what, strerror(errnum));
}

/* Tokens only ever hold printable ASCII (the lexer rejects everything
   else), so quoting just needs to bound the length. */
static const char *gt_nff_quote(gt_nff_parser *P, const char *s) {
  size_t n = strlen(s);
  if (n < 41) {
    snprintf(P->qbuf, sizeof P->qbuf, "'%s'", s);
  } else {
    snprintf(P->qbuf, sizeof P->qbuf, "'%.40s...'", s);
  }
  return P->qbuf;
}

/* Line to blame when the file ends: its last line, or 0 if it is empty. */
static int gt_nff_eof_line(const gt_nff_parser *P) {
  if (!P->any_bytes)
    return 0;
  return P->last_c == '\n' ? P->line - 1 : P->line;
}

static int gt_nff_getc(gt_nff_parser *P) {
  int c = getc_unlocked(P->fp); /* the parser's own stream: no lock per byte */
  if (c == EOF) {
    if (ferror(P->fp)) {
      int e = errno;
      P->failed = 1;
      gt_nff_io_error(P->err, P->errcap, P->path, "read error", e ? e : EIO);
      return -2;
    }
    return EOF;
  }
  P->any_bytes = 1;
  P->last_c = c;
  return c;
}

static int gt_nff_is_space(int c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}

static int gt_nff_bad_byte(gt_nff_parser *P, int c) {
  return gt_nff_error(P, P->line, "invalid byte 0x%02X (%s); NFF files are plain ASCII text",
                      (unsigned)c,
                      c == 0                  ? "NUL"
                      : c < 0x20 || c == 0x7f ? "control character"
                                              : "not ASCII");
}

static int gt_nff_newline(gt_nff_parser *P) {
  if (P->line == INT_MAX)
    return gt_nff_error(P, P->line, "too many lines");
  P->line++;
  return 0;
}

/* Reads the next token into P->tok. Returns 1 for a token, 0 at end of
   file, -1 on error (message already written). */
static int gt_nff_lex(gt_nff_parser *P) {
  int c;
  for (;;) {
    c = gt_nff_getc(P);
    if (c == EOF)
      return 0;
    if (c == -2)
      return -1;
    if (c == '\n') {
      if (gt_nff_newline(P))
        return -1;
      continue;
    }
    if (gt_nff_is_space(c))
      continue;
    if (c == '#') {
      /* Comments may hold UTF-8 prose, so bytes >= 0x80 pass here, but
         control bytes mean the file is not text at all. */
      for (;;) {
        c = gt_nff_getc(P);
        if (c == EOF)
          return 0;
        if (c == -2)
          return -1;
        if (c == '\n')
          break;
        if ((c < 0x20 && !gt_nff_is_space(c)) || c == 0x7f)
          return gt_nff_bad_byte(P, c);
      }
      if (gt_nff_newline(P))
        return -1;
      continue;
    }
    if (c < 0x21 || c > 0x7e)
      return gt_nff_bad_byte(P, c);
    break;
  }

  P->tok_line = P->line;
  P->toklen = 0;
  for (;;) {
    if (P->toklen >= GT_NFF_MAX_TOKEN)
      return gt_nff_error(P, P->tok_line, "token longer than %d bytes", GT_NFF_MAX_TOKEN);
    if (P->toklen + 1 >= P->tokcap) {
      size_t ncap = P->tokcap ? P->tokcap * 2 : 64;
      char *nt;
      if (ncap > GT_NFF_MAX_TOKEN + 1)
        ncap = GT_NFF_MAX_TOKEN + 1;
      nt = realloc(P->tok, ncap);
      if (!nt)
        return gt_nff_no_memory(P, P->tok_line);
      P->tok = nt;
      P->tokcap = ncap;
    }
    P->tok[P->toklen++] = (char)c;
    c = gt_nff_getc(P);
    if (c == EOF)
      break;
    if (c == -2)
      return -1;
    if (c == '\n' || c == '#' || gt_nff_is_space(c)) {
      /* Leave the separator for the skip loop above, which counts lines
         and handles comments in one place. */
      ungetc(c, P->fp);
      break;
    }
    if (c < 0x21 || c > 0x7e)
      return gt_nff_bad_byte(P, c);
  }
  P->tok[P->toklen] = '\0';
  return 1;
}

static int gt_nff_next(gt_nff_parser *P) {
  if (P->peeked) {
    P->peeked = 0;
    return P->peek_rc;
  }
  return gt_nff_lex(P);
}

static int gt_nff_peek(gt_nff_parser *P) {
  if (!P->peeked) {
    P->peek_rc = gt_nff_lex(P);
    if (P->peek_rc < 0)
      return -1;
    P->peeked = 1;
  }
  return P->peek_rc;
}

/* A token "tries to be a number" if it starts like one or strtod accepts a
   prefix of it (this catches nan/inf spellings). Used to tell a misplaced
   number from a misspelt keyword, and for the optional light color. */
static int gt_nff_looks_numeric(const char *t) {
  char *end;
  if ((t[0] >= '0' && t[0] <= '9') || t[0] == '+' || t[0] == '-' || t[0] == '.')
    return 1;
  (void)strtod(t, &end);
  return end != t;
}

/* Describes the field being read, e.g. "polygon vertex 3 y" (with_ent) or
   "vertex 3 y" (for the end-of-file message, which names the entity
   separately). */
static void gt_nff_field(const gt_nff_parser *P, int with_ent, int vertex, const char *what,
                         char *buf, size_t cap) {
  if (vertex > 0)
    snprintf(buf, cap, "%s%svertex %d %s", with_ent ? P->ent : "", with_ent ? " " : "", vertex,
             what);
  else
    snprintf(buf, cap, "%s%s%s", with_ent ? P->ent : "", with_ent ? " " : "", what);
}

static int gt_nff_eof_in(gt_nff_parser *P, int vertex, const char *what) {
  char f[96];
  gt_nff_field(P, 0, vertex, what, f, sizeof f);
  return gt_nff_error(P, gt_nff_eof_line(P),
                      "unexpected end of file in %s started at line %d (expected %s)", P->ent,
                      P->ent_line, f);
}

/* The common token, [+-]digits[.digits] with at most 15 digits and no
   exponent, without strtod (a tenth of its time): its digits as an integer
   m < 10^15 < 2^53 and its f <= 15 decimals make two exact doubles, and
   one division m / 10^f rounds correctly, as strtod does (Clinger 1990).
   Returns 0 for any other token, which strtod then reads. */
int gt_nff_plain_decimal(const char *t, double *out) {
  static const double pow10[16] = {1e0, 1e1, 1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                   1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15};
  int neg = *t == '-', digits = 0, decimals = -1;
  uint64_t m = 0;
  if (*t == '-' || *t == '+')
    t++;
  for (; *t; t++) {
    if (*t == '.' && decimals < 0) {
      decimals = 0;
      continue;
    }
    if (*t < '0' || *t > '9' || ++digits > 15)
      return 0;
    m = m * 10 + (uint64_t)(*t - '0');
    if (decimals >= 0)
      decimals++;
  }
  if (digits == 0)
    return 0;
  double v = (double)m / pow10[decimals < 0 ? 0 : decimals];
  *out = neg ? -v : v;
  return 1;
}

/* Reads one number for field 'what' (of vertex 'vertex' if > 0) of the
   current entity. The whole token must be a finite decimal number. */
static int gt_nff_num(gt_nff_parser *P, int vertex, const char *what, double *out) {
  char f[96];
  char *end;
  double v;
  int rc = gt_nff_next(P);
  if (rc < 0)
    return -1;
  if (rc == 0)
    return gt_nff_eof_in(P, vertex, what);
  P->num_line = P->tok_line;
  if (gt_nff_plain_decimal(P->tok, out))
    return 0;
  errno = 0;
  v = strtod(P->tok, &end);
  if (end == P->tok || *end != '\0') {
    gt_nff_field(P, 1, vertex, what, f, sizeof f);
    return gt_nff_error(P, P->tok_line, "%s: expected a number, got %s", f,
                        gt_nff_quote(P, P->tok));
  }
  if (isnan(v)) {
    gt_nff_field(P, 1, vertex, what, f, sizeof f);
    return gt_nff_error(P, P->tok_line, "%s: NaN is not allowed (got %s)", f,
                        gt_nff_quote(P, P->tok));
  }
  if (isinf(v)) {
    gt_nff_field(P, 1, vertex, what, f, sizeof f);
    if (errno == ERANGE)
      return gt_nff_error(P, P->tok_line, "%s: number %s is out of range", f,
                          gt_nff_quote(P, P->tok));
    return gt_nff_error(P, P->tok_line, "%s: infinity is not allowed (got %s)", f,
                        gt_nff_quote(P, P->tok));
  }
  /* C99 strtod also reads hexadecimal floats; NFF is %g output, so a hex
     token is far more likely corruption than intent. Underflow (1e-999)
     is accepted as the nearest representable value. */
  if (strchr(P->tok, 'x') || strchr(P->tok, 'X')) {
    gt_nff_field(P, 1, vertex, what, f, sizeof f);
    return gt_nff_error(P, P->tok_line, "%s: expected a decimal number, got %s", f,
                        gt_nff_quote(P, P->tok));
  }
  *out = v;
  return 0;
}

static int gt_nff_num3(gt_nff_parser *P, int vertex, const char *x, const char *y, const char *z,
                       double out[3]) {
  if (gt_nff_num(P, vertex, x, &out[0]) || gt_nff_num(P, vertex, y, &out[1]) ||
      gt_nff_num(P, vertex, z, &out[2]))
    return -1;
  return 0;
}

/* Reads a decimal integer count in lo..hi. */
static int gt_nff_int(gt_nff_parser *P, const char *what, int lo, int hi, int *out) {
  char f[96];
  const char *s;
  long long v = 0;
  int neg = 0, digits = 0;
  int rc = gt_nff_next(P);
  if (rc < 0)
    return -1;
  if (rc == 0)
    return gt_nff_eof_in(P, 0, what);
  P->num_line = P->tok_line;
  s = P->tok;
  if (*s == '+' || *s == '-')
    neg = *s++ == '-';
  for (; *s >= '0' && *s <= '9'; s++, digits++) {
    if (v < 1000000000000LL) /* saturate: anything this big is out of range */
      v = v * 10 + (*s - '0');
  }
  gt_nff_field(P, 1, 0, what, f, sizeof f);
  if (!digits || *s != '\0')
    return gt_nff_error(P, P->tok_line, "%s: expected an integer, got %s", f,
                        gt_nff_quote(P, P->tok));
  if (neg)
    v = -v;
  if (v < lo || v > hi) {
    const char *q = gt_nff_quote(P, P->tok);
    /* print the token as written, without the quotes */
    return gt_nff_error(P, P->tok_line, "%s %.*s out of range %d..%d", f, (int)strlen(q) - 2, q + 1,
                        lo, hi);
  }
  *out = (int)v;
  return 0;
}

static int gt_nff_nonneg(gt_nff_parser *P, const char *what, double v) {
  if (v < 0)
    return gt_nff_error(P, P->num_line, "%s %s must be >= 0, got %g", P->ent, what, v);
  return 0;
}

/* Expects the view keyword 'word'; the message names the missing field. */
static int gt_nff_word(gt_nff_parser *P, const char *word) {
  char w[32];
  int rc = gt_nff_next(P);
  if (rc < 0)
    return -1;
  snprintf(w, sizeof w, "'%s'", word);
  if (rc == 0)
    return gt_nff_eof_in(P, 0, w);
  if (strcmp(P->tok, word) != 0)
    return gt_nff_error(P, P->tok_line,
                        "view: expected %s, got %s (the view fields must be, in order: from, "
                        "at, up, angle, hither, resolution)",
                        w, gt_nff_quote(P, P->tok));
  return 0;
}

static int gt_nff_parse_view(gt_nff_parser *P) {
  gt_nff_scene *S = P->scene;
  double d[3], ds[3], us[3], c[3];
  int at_line, up_line, angle_line, hither_line;

  if (P->view_line)
    return gt_nff_error(P, P->ent_line, "second view ('v') block (the first is at line %d)",
                        P->view_line);
  P->view_line = P->ent_line;

  if (gt_nff_word(P, "from") || gt_nff_num3(P, 0, "from x", "from y", "from z", S->from))
    return -1;
  if (gt_nff_word(P, "at"))
    return -1;
  at_line = P->tok_line;
  if (gt_nff_num3(P, 0, "at x", "at y", "at z", S->at) || gt_nff_word(P, "up"))
    return -1;
  up_line = P->tok_line;
  if (gt_nff_num3(P, 0, "up x", "up y", "up z", S->up) || gt_nff_word(P, "angle") ||
      gt_nff_num(P, 0, "angle", &S->angle))
    return -1;
  angle_line = P->num_line;
  if (gt_nff_word(P, "hither") || gt_nff_num(P, 0, "hither", &S->hither))
    return -1;
  hither_line = P->num_line;
  if (gt_nff_word(P, "resolution") || gt_nff_int(P, "resolution width", 1, 4096, &S->res[0]) ||
      gt_nff_int(P, "resolution height", 1, 4096, &S->res[1]))
    return -1;

  /* The camera basis is built from at-from and up; either degenerate case
     would give NaNs on every node rather than an error here. */
  gt_vec3_sub(S->at, S->from, d);
  if (!gt_vec3_scaled(d, ds)) {
    if (d[0] == 0 && d[1] == 0 && d[2] == 0)
      return gt_nff_error(P, at_line, "view: 'from' and 'at' are the same point");
    return gt_nff_error(P, at_line, "view: 'at' - 'from' is too large");
  }
  if (!gt_vec3_scaled(S->up, us))
    return gt_nff_error(P, up_line, "view: 'up' is the zero vector");
  gt_vec3_cross(us, ds, c);
  if (gt_vec3_len(c) <= GT_NFF_PARALLEL_EPS * gt_vec3_len(us) * gt_vec3_len(ds))
    return gt_nff_error(P, up_line, "view: 'up' is parallel to the view direction (at - from)");
  if (!(S->angle > 0 && S->angle < 180))
    return gt_nff_error(P, angle_line, "view angle must be > 0 and < 180 degrees, got %g",
                        S->angle);
  if (S->hither < 0)
    return gt_nff_error(P, hither_line, "view hither must be >= 0, got %g", S->hither);
  S->has_view = 1;
  return 0;
}

static int gt_nff_parse_background(gt_nff_parser *P) {
  double *bg = P->scene->background;
  if (P->bg_line)
    return gt_nff_error(P, P->ent_line, "second background ('b') line (the first is at line %d)",
                        P->bg_line);
  P->bg_line = P->ent_line;
  if (gt_nff_num(P, 0, "red", &bg[0]) || gt_nff_nonneg(P, "red", bg[0]) ||
      gt_nff_num(P, 0, "green", &bg[1]) || gt_nff_nonneg(P, "green", bg[1]) ||
      gt_nff_num(P, 0, "blue", &bg[2]) || gt_nff_nonneg(P, "blue", bg[2]))
    return -1;
  return 0;
}

/* 'fog R G B density [base thickness]' (an extension, docs/sampling.md,
 * "Fog"): base and thickness, if given, on the density's line, as a light's
 * optional colour is. */
static int gt_nff_parse_fog(gt_nff_parser *P) {
  gt_nff_scene *S = P->scene;
  double *c = S->fog_color;
  int rc;
  if (P->fog_line)
    return gt_nff_error(P, P->ent_line, "second fog line (the first is at line %d)", P->fog_line);
  P->fog_line = P->ent_line;
  if (gt_nff_num(P, 0, "red", &c[0]) || gt_nff_nonneg(P, "red", c[0]) ||
      gt_nff_num(P, 0, "green", &c[1]) || gt_nff_nonneg(P, "green", c[1]) ||
      gt_nff_num(P, 0, "blue", &c[2]) || gt_nff_nonneg(P, "blue", c[2]) ||
      gt_nff_num(P, 0, "density", &S->fog_density))
    return -1;
  if (!(S->fog_density > 0))
    return gt_nff_error(P, P->num_line, "fog density must be > 0, got %g", S->fog_density);
  int density_line = P->num_line;
  S->fog_base = S->fog_thickness = 0;
  rc = gt_nff_peek(P);
  if (rc < 0)
    return -1;
  if (rc > 0 && P->tok_line == density_line && gt_nff_looks_numeric(P->tok)) {
    if (gt_nff_num(P, 0, "base", &S->fog_base) || gt_nff_num(P, 0, "thickness", &S->fog_thickness))
      return -1;
    if (!(S->fog_thickness > 0))
      return gt_nff_error(P, P->num_line, "fog thickness must be > 0, got %g", S->fog_thickness);
  }
  S->has_fog = 1;
  return 0;
}

/* 'motion DX DY DZ' (an extension, docs/sampling.md, "Motion blur"): the
 * surfaces that follow move by (DX, DY, DZ) scene units over the shutter,
 * until the next 'motion' line ('motion 0 0 0' ends it). */
static int gt_nff_parse_motion(gt_nff_parser *P) {
  return gt_nff_num3(P, 0, "dx", "dy", "dz", P->cur_motion);
}

/* 'l X Y Z [R G B]', 'ls X Y Z RADIUS [R G B]', 'lr X Y Z UX UY UZ VX VY
 * VZ [R G B]' (the last two extensions, docs/sampling.md, "Area lights"). */
static int gt_nff_parse_light(gt_nff_parser *P, int shape) {
  gt_nff_scene *S = P->scene;
  gt_nff_light L;
  int last_line, rc;

  memset(&L, 0, sizeof L);
  L.shape = shape;
  if (S->nlights >= GT_NFF_MAX_LIGHTS)
    return gt_nff_error(P, P->ent_line, "too many lights (more than %d)", GT_NFF_MAX_LIGHTS);
  if (gt_nff_num3(P, 0, "x", "y", "z", L.pos))
    return -1;
  if (shape == GT_NFF_SPHERE_LIGHT) {
    if (gt_nff_num(P, 0, "radius", &L.radius))
      return -1;
    if (!(L.radius > 0))
      return gt_nff_error(P, P->num_line, "light radius must be > 0, got %g", L.radius);
  } else if (shape == GT_NFF_PARALLELOGRAM_LIGHT) {
    if (gt_nff_num3(P, 0, "edge u x", "edge u y", "edge u z", L.edge[0]) ||
        gt_nff_num3(P, 0, "edge v x", "edge v y", "edge v z", L.edge[1]))
      return -1;
    double *u = L.edge[0], *v = L.edge[1];
    double c[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
    double area = sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
    double lu = sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]),
           lv = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (!(area > 1e-9 * lu * lv) || !(lu > 0) || !(lv > 0))
      return gt_nff_error(P, P->num_line,
                          "light edges must span a parallelogram (neither 0, not parallel)");
  }
  last_line = P->num_line;
  L.color[0] = L.color[1] = L.color[2] = 1.0;
  /* The color is optional and NFF has no terminator, so the only way to
     tell "l x y z r g b" from "l x y z" followed by the next entity is
     that the color sits on the same line. */
  rc = gt_nff_peek(P);
  if (rc < 0)
    return -1;
  if (rc > 0 && P->tok_line == last_line && gt_nff_looks_numeric(P->tok)) {
    if (gt_nff_num(P, 0, "color red", &L.color[0]) || gt_nff_nonneg(P, "color red", L.color[0]) ||
        gt_nff_num(P, 0, "color green", &L.color[1]) ||
        gt_nff_nonneg(P, "color green", L.color[1]) ||
        gt_nff_num(P, 0, "color blue", &L.color[2]) || gt_nff_nonneg(P, "color blue", L.color[2]))
      return -1;
  }
  if (S->nlights == P->light_cap) {
    gt_nff_light *nl = realloc(S->lights, GT_NFF_MAX_LIGHTS * sizeof *nl);
    if (!nl)
      return gt_nff_no_memory(P, P->ent_line);
    S->lights = nl;
    P->light_cap = GT_NFF_MAX_LIGHTS;
  }
  S->lights[S->nlights++] = L;
  return 0;
}

/* 'gloss N', 'translucency N' (extensions, docs/sampling.md, "Gloss and
 * translucency"): the lobe exponent for the objects that follow, an
 * integer 0..65535 (0: a mirror, clear glass). */
static int gt_nff_parse_lobe(gt_nff_parser *P, double *cur) {
  double n;
  if (gt_nff_num(P, 0, "exponent", &n))
    return -1;
  if (!(n >= 0 && n <= 65535 && n == floor(n)))
    return gt_nff_error(P, P->num_line, "%s exponent must be an integer 0..65535, got %g", P->ent,
                        n);
  *cur = n;
  return 0;
}

/* The material of the objects that follow: the current 'f' line's, with
 * the lobes in force (an entry of its own, shared by equal ones); -1 with
 * the message written if the table is full. */
static int gt_nff_add_material(gt_nff_parser *P, const gt_nff_material *m);
static int gt_nff_current_material(gt_nff_parser *P) {
  if (P->cur_material < 0 || (P->cur_gloss == 0 && P->cur_translucency == 0))
    return P->cur_material;
  gt_nff_material m = P->scene->materials[P->cur_material];
  m.gloss = P->cur_gloss;
  m.translucency = P->cur_translucency;
  return gt_nff_add_material(P, &m);
}

static int gt_nff_parse_material(gt_nff_parser *P) {
  gt_nff_material m;

  if (gt_nff_num(P, 0, "red", &m.color[0]) || gt_nff_nonneg(P, "red", m.color[0]) ||
      gt_nff_num(P, 0, "green", &m.color[1]) || gt_nff_nonneg(P, "green", m.color[1]) ||
      gt_nff_num(P, 0, "blue", &m.color[2]) || gt_nff_nonneg(P, "blue", m.color[2]) ||
      gt_nff_num(P, 0, "Kd", &m.kd) || gt_nff_nonneg(P, "Kd", m.kd) ||
      gt_nff_num(P, 0, "Ks", &m.ks) || gt_nff_nonneg(P, "Ks", m.ks) ||
      gt_nff_num(P, 0, "Shine", &m.shine) || gt_nff_nonneg(P, "Shine", m.shine) ||
      gt_nff_num(P, 0, "T", &m.t) || gt_nff_nonneg(P, "T", m.t) ||
      gt_nff_num(P, 0, "index of refraction", &m.ior))
    return -1;
  /* The SPD generators write an index of refraction of 0 for opaque
     materials, where it is never used; it only has to be a real index
     when the material transmits. */
  if (m.ior < 0 || (m.ior == 0 && m.t > 0))
    return gt_nff_error(P, P->num_line, "material index of refraction must be > 0%s, got %g",
                        m.t > 0 ? " for a transmitting material (T > 0)" : "", m.ior);

  m.gloss = m.translucency = 0;
  int i = gt_nff_add_material(P, &m);
  if (i < 0)
    return -1;
  P->cur_material = i;
  return 0;
}

/* The entry of material m: an equal one's, or a new one. */
static int gt_nff_add_material(gt_nff_parser *P, const gt_nff_material *mp) {
  gt_nff_scene *S = P->scene;
  const gt_nff_material m = *mp;
  int i;
  /* Compare values, not text, so "1" and "1.0" share an entry. */
  for (i = 0; i < S->nmaterials; i++) {
    const gt_nff_material *o = &S->materials[i];
    if (o->color[0] == m.color[0] && o->color[1] == m.color[1] && o->color[2] == m.color[2] &&
        o->kd == m.kd && o->ks == m.ks && o->shine == m.shine && o->t == m.t && o->ior == m.ior &&
        o->gloss == m.gloss && o->translucency == m.translucency)
      return i;
  }
  if (S->nmaterials >= GT_NFF_MAX_MATERIALS)
    return gt_nff_error(P, P->ent_line, "too many materials (more than %d distinct 'f' lines%s)",
                        GT_NFF_MAX_MATERIALS,
                        m.gloss || m.translucency ? " and gloss or translucency settings" : "");
  if (S->nmaterials == P->mat_cap) {
    int ncap = P->mat_cap ? P->mat_cap * 2 : 8;
    gt_nff_material *nm;
    if (ncap > GT_NFF_MAX_MATERIALS)
      ncap = GT_NFF_MAX_MATERIALS;
    nm = realloc(S->materials, (size_t)ncap * sizeof *nm);
    if (!nm)
      return gt_nff_no_memory(P, P->ent_line);
    S->materials = nm;
    P->mat_cap = ncap;
  }
  S->materials[S->nmaterials] = m;
  return S->nmaterials++;
}

/* Appends a surface for the current entity, with kind, material and line
   filled in; NULL (with the message written) on failure. */
static gt_nff_surface *gt_nff_add_surface(gt_nff_parser *P, int kind) {
  gt_nff_scene *S = P->scene;
  gt_nff_surface *s;
  if (S->nsurfaces == P->surf_cap) {
    int ncap;
    gt_nff_surface *ns;
    if (P->surf_cap > INT_MAX / 2 || (size_t)P->surf_cap * 2 > SIZE_MAX / sizeof *ns) {
      gt_nff_error(P, P->ent_line, "too many primitives");
      return NULL;
    }
    ncap = P->surf_cap ? P->surf_cap * 2 : 64;
    ns = realloc(S->surfaces, (size_t)ncap * sizeof *ns);
    if (!ns) {
      gt_nff_no_memory(P, P->ent_line);
      return NULL;
    }
    S->surfaces = ns;
    P->surf_cap = ncap;
  }
  int material = gt_nff_current_material(P);
  if (material < 0 && P->cur_material >= 0)
    return NULL; /* the material table is full */
  s = &S->surfaces[S->nsurfaces];
  memset(s, 0, sizeof *s);
  s->kind = kind;
  s->material = material;
  s->line = P->ent_line;
  memcpy(s->motion, P->cur_motion, sizeof s->motion);
  if (s->motion[0] != 0 || s->motion[1] != 0 || s->motion[2] != 0)
    S->nmoving++;
  return s;
}

static int gt_nff_need_material(gt_nff_parser *P) {
  if (P->cur_material < 0)
    return gt_nff_error(P, P->ent_line, "%s before any material ('f')", P->ent);
  return 0;
}

static int gt_nff_parse_sphere(gt_nff_parser *P) {
  double c[3], r;
  gt_nff_surface *s;
  if (gt_nff_need_material(P) || gt_nff_num3(P, 0, "center x", "center y", "center z", c) ||
      gt_nff_num(P, 0, "radius", &r))
    return -1;
  /* NFF allows negative radii for inside-only spheres; the renderer has no
     use for them yet, so they are rejected instead of rendered wrongly. */
  if (!(r > 0))
    return gt_nff_error(P, P->num_line, "sphere radius must be > 0, got %g", r);
  if (!(s = gt_nff_add_surface(P, GT_NFF_SPHERE)))
    return -1;
  memcpy(s->center, c, sizeof c);
  s->radius = r;
  P->scene->nsurfaces++;
  return 0;
}

/* 'c': base x y z radius, apex x y z radius, eight numbers over any
   lines. NFF: "A negative value for both radii means that only the inside
   of the object is visible" and "the base and apex cannot be coincident".
   The renderer has no use for inside-only cones yet (as for spheres), so
   they are rejected rather than drawn from the outside; one negative
   radius alone is malformed. A radius of 0 makes a pointed cone; both 0
   would be a line. The apex radius may be the larger one: NFF calls the
   narrower end the apex, but the surface is the same either way. */
static int gt_nff_parse_cone(gt_nff_parser *P) {
  double b[3], a[3], rb, ra, d[3], scale;
  int rb_line;
  gt_nff_surface *s;
  if (gt_nff_need_material(P) || gt_nff_num3(P, 0, "base x", "base y", "base z", b) ||
      gt_nff_num(P, 0, "base radius", &rb))
    return -1;
  rb_line = P->num_line;
  if (gt_nff_num3(P, 0, "apex x", "apex y", "apex z", a) || gt_nff_num(P, 0, "apex radius", &ra))
    return -1;
  if (rb < 0 && ra < 0)
    return gt_nff_error(P, rb_line,
                        "inside-only cones (both radii negative) are not supported, got %g and %g",
                        rb, ra);
  if (rb < 0 || ra < 0)
    return gt_nff_error(P, rb < 0 ? rb_line : P->num_line,
                        "cone radii must both be >= 0 (or both negative, inside-only), got %g "
                        "and %g",
                        rb, ra);
  if (rb == 0 && ra == 0)
    return gt_nff_error(P, P->ent_line, "degenerate cone: both radii are 0");
  gt_vec3_sub(a, b, d);
  scale = gt_vec3_maxabs(a) > gt_vec3_maxabs(b) ? gt_vec3_maxabs(a) : gt_vec3_maxabs(b);
  if (rb > scale)
    scale = rb;
  if (ra > scale)
    scale = ra;
  if (!isfinite(gt_vec3_maxabs(d)))
    return gt_nff_error(P, P->ent_line, "cone coordinates are too large");
  /* relative, as for polygons: an axis of 1e-12 of the cone's size has no
     direction left after rounding */
  if (!(gt_vec3_maxabs(d) > GT_NFF_AREA_EPS * scale))
    return gt_nff_error(P, P->ent_line, "degenerate cone: base and apex coincide");
  if (!(s = gt_nff_add_surface(P, GT_NFF_CONE)))
    return -1;
  memcpy(s->base, b, sizeof b);
  memcpy(s->apex, a, sizeof a);
  s->base_radius = rb;
  s->apex_radius = ra;
  P->scene->nsurfaces++;
  return 0;
}

double (*gt_nff_pool_reserve(gt_nff_scene *scene, size_t *next_cap, size_t n))[3] {
  gt_nff_block *b = scene->pool;
  double(*v)[3];
  if (!b || b->cap - b->used < n) {
    size_t cap = *next_cap;
    if (cap < n)
      cap = n;
    b = malloc(sizeof *b + cap * sizeof b->v[0]);
    if (!b)
      return NULL;
    b->next = scene->pool;
    b->used = 0;
    b->cap = cap;
    scene->pool = b;
    if (*next_cap < GT_NFF_BLOCK_MAX)
      *next_cap *= 2;
  }
  v = &b->v[b->used];
  b->used += n;
  return v;
}

/* Newell's method gives twice the area vector of any planar polygon,
   convex or not. Vertices are taken relative to the first one and scaled
   by the largest extent so the test is independent of units and of how
   far the polygon is from the origin. */
int gt_nff_degenerate(double (*v)[3], int n, int *too_big) {
  double lo[3], hi[3], ext = 0, nrm[3] = {0, 0, 0};
  int i, k;
  *too_big = 0;
  for (k = 0; k < 3; k++)
    lo[k] = hi[k] = v[0][k];
  for (i = 1; i < n; i++)
    for (k = 0; k < 3; k++) {
      if (v[i][k] < lo[k])
        lo[k] = v[i][k];
      if (v[i][k] > hi[k])
        hi[k] = v[i][k];
    }
  for (k = 0; k < 3; k++)
    if (hi[k] - lo[k] > ext)
      ext = hi[k] - lo[k];
  if (!isfinite(ext)) {
    *too_big = 1;
    return 1;
  }
  if (!(ext > 0))
    return 1;
  for (i = 0; i < n; i++) {
    const double *p = v[i], *q = v[(i + 1) % n];
    double a[3], b[3];
    for (k = 0; k < 3; k++) {
      a[k] = (p[k] - v[0][k]) / ext;
      b[k] = (q[k] - v[0][k]) / ext;
    }
    nrm[0] += (a[1] - b[1]) * (a[2] + b[2]);
    nrm[1] += (a[2] - b[2]) * (a[0] + b[0]);
    nrm[2] += (a[0] - b[0]) * (a[1] + b[1]);
  }
  return gt_vec3_len(nrm) <= GT_NFF_AREA_EPS;
}

static int gt_nff_parse_polygon(gt_nff_parser *P, int patch) {
  double(*verts)[3], (*normals)[3] = NULL;
  gt_nff_surface *s;
  int n, i, too_big;

  if (gt_nff_need_material(P) || gt_nff_int(P, "vertex count", 3, GT_NFF_MAX_VERTS, &n))
    return -1;
  verts = gt_nff_pool_reserve(P->scene, &P->next_block_cap, (size_t)n * (patch ? 2 : 1));
  if (!verts)
    return gt_nff_no_memory(P, P->ent_line);
  if (patch)
    normals = verts + n;
  for (i = 0; i < n; i++) {
    if (gt_nff_num3(P, i + 1, "x", "y", "z", verts[i]))
      return -1;
    if (patch) {
      if (gt_nff_num3(P, i + 1, "normal x", "normal y", "normal z", normals[i]))
        return -1;
      /* a zero normal would turn into NaN when the shader normalises it */
      if (gt_vec3_maxabs(normals[i]) == 0)
        return gt_nff_error(P, P->num_line, "%s vertex %d normal is the zero vector", P->ent,
                            i + 1);
    }
  }
  if (gt_nff_degenerate(verts, n, &too_big)) {
    if (too_big)
      return gt_nff_error(P, P->ent_line, "%s coordinates are too large", P->ent);
    if (patch) {
      /* Tessellators (SPD teapot) emit zero-area patches at poles; they
         cover nothing, so dropping one cannot change the picture. A zero-area
         'p' stays an error: it is a mistake in a hand-made scene. */
      P->scene->nskipped++;
      if (P->scene->nskipped <= GT_NFF_MAX_SKIP_WARNINGS)
        fprintf(stderr, "gridtrace: warning: %s:%d: degenerate %s: zero area, skipped\n", P->path,
                P->ent_line, P->ent);
      return 0;
    }
    return gt_nff_error(P, P->ent_line,
                        "degenerate %s: zero area (all %d vertices coincident or collinear)",
                        P->ent, n);
  }
  if (!(s = gt_nff_add_surface(P, GT_NFF_POLYGON)))
    return -1;
  s->nverts = n;
  s->verts = verts;
  s->normals = normals;
  P->scene->nsurfaces++;
  return 0;
}

static int gt_nff_is_view_word(const char *t) {
  static const char *const words[] = {"from", "at", "up", "angle", "hither", "resolution"};
  size_t i;
  for (i = 0; i < sizeof words / sizeof words[0]; i++)
    if (strcmp(t, words[i]) == 0)
      return 1;
  return 0;
}

static int gt_nff_parse(gt_nff_parser *P) {
  int rc;
  while ((rc = gt_nff_next(P)) > 0) {
    const char *t = P->tok;
    P->ent_line = P->tok_line;
    if (strcmp(t, "v") == 0) {
      P->ent = "view";
      rc = gt_nff_parse_view(P);
    } else if (strcmp(t, "b") == 0) {
      P->ent = "background";
      rc = gt_nff_parse_background(P);
    } else if (strcmp(t, "l") == 0) {
      P->ent = "light";
      rc = gt_nff_parse_light(P, GT_NFF_POINT_LIGHT);
    } else if (strcmp(t, "ls") == 0) {
      P->ent = "sphere light";
      rc = gt_nff_parse_light(P, GT_NFF_SPHERE_LIGHT);
    } else if (strcmp(t, "lr") == 0) {
      P->ent = "parallelogram light";
      rc = gt_nff_parse_light(P, GT_NFF_PARALLELOGRAM_LIGHT);
    } else if (strcmp(t, "gloss") == 0) {
      P->ent = "gloss";
      rc = gt_nff_parse_lobe(P, &P->cur_gloss);
    } else if (strcmp(t, "translucency") == 0) {
      P->ent = "translucency";
      rc = gt_nff_parse_lobe(P, &P->cur_translucency);
    } else if (strcmp(t, "fog") == 0) {
      P->ent = "fog";
      rc = gt_nff_parse_fog(P);
    } else if (strcmp(t, "motion") == 0) {
      P->ent = "motion";
      rc = gt_nff_parse_motion(P);
    } else if (strcmp(t, "f") == 0) {
      P->ent = "material";
      rc = gt_nff_parse_material(P);
    } else if (strcmp(t, "s") == 0) {
      P->ent = "sphere";
      rc = gt_nff_parse_sphere(P);
    } else if (strcmp(t, "p") == 0) {
      P->ent = "polygon";
      rc = gt_nff_parse_polygon(P, 0);
    } else if (strcmp(t, "pp") == 0) {
      P->ent = "polygon patch";
      rc = gt_nff_parse_polygon(P, 1);
    } else if (strcmp(t, "c") == 0) {
      P->ent = "cone";
      rc = gt_nff_parse_cone(P);
    } else if (gt_nff_is_view_word(t)) {
      return gt_nff_error(P, P->tok_line, "%s outside a view block (it must follow 'v')",
                          gt_nff_quote(P, t));
    } else if (gt_nff_looks_numeric(t)) {
      if (P->prev_ent && strstr(P->prev_ent, "light"))
        return gt_nff_error(P, P->tok_line,
                            "unexpected number %s where a keyword was expected (a light's "
                            "optional color must be on the same line as its position)",
                            gt_nff_quote(P, t));
      if (P->prev_ent)
        return gt_nff_error(P, P->tok_line,
                            "unexpected number %s where a keyword was expected (too many "
                            "values for the %s at line %d?)",
                            gt_nff_quote(P, t), P->prev_ent, P->prev_line);
      return gt_nff_error(P, P->tok_line, "unexpected number %s where a keyword was expected",
                          gt_nff_quote(P, t));
    } else {
      return gt_nff_error(P, P->tok_line, "unknown keyword %s", gt_nff_quote(P, t));
    }
    if (rc)
      return -1;
    P->prev_ent = P->ent;
    P->prev_line = P->ent_line;
  }
  if (rc < 0)
    return -1;
  if (!P->scene->has_view)
    return gt_nff_error(P, gt_nff_eof_line(P), "no view ('v') block");
  return 0;
}

int gt_nff_load(const char *path, gt_nff_scene *scene, char *err, size_t errcap) {
  gt_nff_parser P;
  struct stat st;
  int rc;

  if (err && errcap)
    err[0] = '\0';
  if (!path || !scene) {
    if (err && errcap)
      snprintf(err, errcap, "%s: invalid argument", path ? path : "(null)");
    if (scene)
      memset(scene, 0, sizeof *scene);
    return GT_EINVAL;
  }
  memset(scene, 0, sizeof *scene);
  memset(&P, 0, sizeof P);
  P.path = path;
  P.err = err;
  P.errcap = errcap;
  P.scene = scene;
  P.line = 1;
  P.cur_material = -1;
  P.next_block_cap = GT_NFF_POOL_FIRST_BLOCK;

  P.fp = fopen(path, "rb");
  if (!P.fp) {
    gt_nff_io_error(err, errcap, path, "cannot open", errno);
    return GT_EINVAL;
  }
  /* fopen succeeds on a directory on Linux; say so now rather than report
     a read error at line 1. */
  if (fstat(fileno(P.fp), &st) == 0 && S_ISDIR(st.st_mode)) {
    fclose(P.fp);
    gt_nff_io_error(err, errcap, path, "cannot open", EISDIR);
    return GT_EINVAL;
  }
  rc = gt_nff_parse(&P);
  free(P.tok);
  fclose(P.fp);
  if (rc) {
    gt_nff_free(scene);
    return P.out_of_memory ? GT_ENOMEM : GT_EINVAL;
  }
  return GT_OK;
}

void gt_nff_free(gt_nff_scene *scene) {
  gt_nff_block *b;
  if (!scene)
    return;
  b = scene->pool;
  while (b) {
    gt_nff_block *next = b->next;
    free(b);
    b = next;
  }
  free(scene->lights);
  free(scene->materials);
  free(scene->surfaces);
  memset(scene, 0, sizeof *scene);
}
