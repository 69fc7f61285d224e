/*
 * gt_vectors.h - the reader of the shared test-vector files
 * (the .hex files in protocol/vectors) for the unit tests, the C side of
 * protocol/python/gtvectors.py:
 *
 *     RECORD NAME key=value key=value ...     # '#' starts a comment line
 *
 * Values are decimal integers or comma lists of them, hex byte strings
 * (pairs, optionally with '_' between bytes) for the keys the reading test
 * names, or err=EINVAL / err=ESHORT. The reader is as strict as the Python
 * one (no "+5", no key twice, no stray '_'); what each key means is the
 * reading test's business. Include after gt_test.h and gt_wire.h (for the
 * GT_E* codes).
 */
#ifndef GT_VECTORS_H
#define GT_VECTORS_H

#include <errno.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Room for a 255-vertex polygon written out in decimal and hex. */
#define GT_VEC_MAX_LINE 16384
#define GT_VEC_MAX_KEYS 24
#define GT_VEC_MAX_VALUES (3 * 255 + 64)
#define GT_VEC_MAX_BLOBS 8
#define GT_VEC_STORE (6 * 4096)

typedef struct {
  char key[16];
  long long *v; /* into gt_vec.vals */
  unsigned n;
  int used; /* set by the reading test as it takes the key */
} gt_vec_ints;

typedef struct {
  char key[16];
  const uint8_t *b; /* into gt_vec.store */
  size_t n;
} gt_vec_bytes;

/* What a file's lines may hold: both lists end in NULL. */
typedef struct {
  const char *const *records;
  const char *const *hex_keys;
  size_t max_bytes; /* of one hex value: the reading test's buffers */
} gt_vec_format;

typedef struct {
  int kind; /* index of the record in gt_vec_format.records */
  char name[64];
  int err; /* expected GT_E* code, GT_OK for a valid vector */
  gt_vec_ints iv[GT_VEC_MAX_KEYS];
  int ni;
  gt_vec_bytes bl[GT_VEC_MAX_BLOBS];
  int nb;
  long long vals[GT_VEC_MAX_VALUES];
  unsigned nvals;
  uint8_t store[GT_VEC_STORE];
  size_t nstore;
} gt_vec;

/* A vector file read line by line: path and line for the messages. */
typedef struct {
  FILE *fp;
  const char *path;
  int line;
  char buf[GT_VEC_MAX_LINE];
} gt_vec_file;

static inline int gt_vec_hex_digit(int c) {
  return c >= '0' && c <= '9'   ? c - '0'
         : c >= 'a' && c <= 'f' ? c - 'a' + 10
         : c >= 'A' && c <= 'F' ? c - 'A' + 10
                                : -1;
}

/* Hex pairs with '_' only between bytes; NULL or the reason. */
static inline const char *gt_vec_parse_hex(gt_vec *v, gt_vec_bytes *b, const char *s,
                                           size_t max_bytes) {
  uint8_t *out = v->store + v->nstore;
  b->b = out;
  b->n = 0;
  for (const char *p = s; *p;) {
    if (*p == '_' && p != s && p[1] && p[1] != '_') {
      p++;
      continue;
    }
    int hi = gt_vec_hex_digit((unsigned char)p[0]);
    int lo = hi < 0 ? -1 : gt_vec_hex_digit((unsigned char)p[1]);
    if (lo < 0)
      return gt_test_fmt("bad hex for %s near \"%s\"", b->key, p);
    if (b->n >= max_bytes || v->nstore + b->n >= sizeof v->store)
      return gt_test_fmt("too many bytes for %s", b->key);
    out[b->n++] = (uint8_t)(hi << 4 | lo);
    p += 2;
  }
  v->nstore += b->n;
  return NULL;
}

/* A comma list of decimal integers; NULL or the reason. */
static inline const char *gt_vec_parse_ints(gt_vec *v, gt_vec_ints *f, const char *s) {
  f->v = v->vals + v->nvals;
  f->n = 0;
  for (;;) {
    char *end;
    /* strtoll would also take "+5" or " 5"; the format is stricter. */
    if (*s != '-' && (*s < '0' || *s > '9'))
      return gt_test_fmt("bad value for %s: \"%s\"", f->key, s);
    errno = 0;
    long long x = strtoll(s, &end, 10);
    if (end == s || errno == ERANGE || (*end != ',' && *end != '\0'))
      return gt_test_fmt("bad value for %s: \"%s\"", f->key, s);
    if (v->nvals >= GT_VEC_MAX_VALUES)
      return gt_test_fmt("too many values for %s", f->key);
    v->vals[v->nvals++] = x;
    f->n++;
    if (*end == '\0')
      return NULL;
    s = end + 1;
  }
}

static inline int gt_vec_listed(const char *const *list, const char *s) {
  for (int i = 0; list[i]; i++)
    if (strcmp(list[i], s) == 0)
      return i;
  return -1;
}

static inline int gt_vec_has_key(const gt_vec *v, const char *key) {
  for (int i = 0; i < v->ni; i++)
    if (strcmp(v->iv[i].key, key) == 0)
      return 1;
  for (int i = 0; i < v->nb; i++)
    if (strcmp(v->bl[i].key, key) == 0)
      return 1;
  return 0;
}

/* One key=value token into v; NULL or the reason. */
static inline const char *gt_vec_parse_token(gt_vec *v, char *tok, const gt_vec_format *fmt) {
  char *eq = strchr(tok, '=');
  if (!eq || eq == tok || (size_t)(eq - tok) >= sizeof v->iv[0].key)
    return gt_test_fmt("bad token \"%s\"", tok);
  *eq = '\0';
  const char *val = eq + 1;
  if (strcmp(tok, "err") == 0) {
    if (v->err != 0)
      return gt_test_fmt("err given twice");
    v->err = strcmp(val, "EINVAL") == 0 ? GT_EINVAL : strcmp(val, "ESHORT") == 0 ? GT_ESHORT : 0;
    return v->err ? NULL : gt_test_fmt("unknown error \"%s\"", val);
  }
  if (gt_vec_has_key(v, tok))
    return gt_test_fmt("%s given twice", tok);
  if (gt_vec_listed(fmt->hex_keys, tok) >= 0) {
    if (v->nb >= GT_VEC_MAX_BLOBS)
      return gt_test_fmt("too many hex keys");
    gt_vec_bytes *b = &v->bl[v->nb++];
    strcpy(b->key, tok);
    return gt_vec_parse_hex(v, b, val, fmt->max_bytes);
  }
  if (v->ni >= GT_VEC_MAX_KEYS)
    return gt_test_fmt("too many fields");
  gt_vec_ints *f = &v->iv[v->ni++];
  strcpy(f->key, tok);
  f->used = 0;
  return gt_vec_parse_ints(v, f, val);
}

/* 1: a vector, 0: comment or blank, -1: error (in gt_test_why). */
static inline int gt_vec_parse_line(char *line, gt_vec *v, const gt_vec_format *fmt) {
  char *save = NULL, *tok = strtok_r(line, " \t\r\n", &save);
  if (!tok || tok[0] == '#')
    return 0;
  v->ni = v->nb = 0;
  v->nvals = 0;
  v->nstore = 0;
  v->err = GT_OK;
  v->name[0] = '\0';
  v->kind = gt_vec_listed(fmt->records, tok);
  if (v->kind < 0) {
    gt_test_fmt("unknown record \"%s\"", tok);
    return -1;
  }
  tok = strtok_r(NULL, " \t\r\n", &save);
  if (!tok || strchr(tok, '=') || strlen(tok) >= sizeof v->name) {
    gt_test_fmt("missing or bad vector name");
    return -1;
  }
  strcpy(v->name, tok);
  while ((tok = strtok_r(NULL, " \t\r\n", &save)) != NULL)
    if (gt_vec_parse_token(v, tok, fmt))
      return -1;
  return 1;
}

static inline int gt_vec_open(gt_vec_file *f, const char *path) {
  f->path = path;
  f->line = 0;
  f->fp = fopen(path, "r");
  return f->fp != NULL;
}

/* The next vector of the file: 1, 0 at its end, -1 on an error (in
 * gt_test_why, f->line its line). */
static inline int gt_vec_next(gt_vec_file *f, gt_vec *v, const gt_vec_format *fmt) {
  while (fgets(f->buf, sizeof f->buf, f->fp)) {
    f->line++;
    if (!strchr(f->buf, '\n') && !feof(f->fp)) {
      gt_test_fmt("line longer than %d bytes", GT_VEC_MAX_LINE - 2);
      return -1;
    }
    int rc = gt_vec_parse_line(f->buf, v, fmt);
    if (rc != 0)
      return rc;
  }
  return 0;
}

static inline void gt_vec_close(gt_vec_file *f) {
  if (f->fp)
    fclose(f->fp);
  f->fp = NULL;
}

typedef const char *(*gt_vec_check_fn)(gt_vec *v);

/* Check every vector of the file at path with check: NULL, or why the
 * first bad line failed ("path:line name: why"); *count gets the number
 * of vectors read. */
static inline const char *gt_vec_check_file(const char *path, const gt_vec_format *fmt, gt_vec *v,
                                            gt_vec_check_fn check, int *count) {
  static gt_vec_file f;
  static char msg[256 + sizeof v->name + sizeof gt_test_why + 32];
  int rc;
  *count = 0;
  if (!gt_vec_open(&f, path)) {
    snprintf(msg, sizeof msg, "cannot open %s (run from the repo root)", path);
    return msg;
  }
  while ((rc = gt_vec_next(&f, v, fmt)) != 0) {
    const char *why = rc > 0 ? check(v) : gt_test_why;
    *count += rc > 0;
    if (why) {
      snprintf(msg, sizeof msg, "%s:%d %s: %s", path, f.line, rc > 0 ? v->name : "", why);
      gt_vec_close(&f);
      return msg;
    }
  }
  gt_vec_close(&f);
  return NULL;
}

/* Like strchr, a const vector gives a field the test may mark used. */
static inline gt_vec_ints *gt_vec_find_i(const gt_vec *v, const char *key) {
  for (int i = 0; i < v->ni; i++)
    if (strcmp(v->iv[i].key, key) == 0)
      return (gt_vec_ints *)&v->iv[i];
  return NULL;
}

static inline const gt_vec_bytes *gt_vec_find_b(const gt_vec *v, const char *key) {
  for (int i = 0; i < v->nb; i++)
    if (strcmp(v->bl[i].key, key) == 0)
      return &v->bl[i];
  return NULL;
}

/* A key the test never took, NULL if there is none. */
static inline const char *gt_vec_unused(const gt_vec *v) {
  for (int i = 0; i < v->ni; i++)
    if (!v->iv[i].used)
      return v->iv[i].key;
  return NULL;
}

/* Lowercase hex of b for messages (one buffer: one use per message). */
static inline const char *gt_vec_hex(const uint8_t *b, size_t n) {
  static char s[2 * 4096 + 1];
  size_t i;
  for (i = 0; i < n && 2 * i + 2 < sizeof s; i++)
    snprintf(s + 2 * i, 3, "%02x", b[i]);
  s[2 * i] = '\0';
  return s;
}

/* Codecs under test get a heap buffer of exactly n bytes (a copy of b), so
 * a read or write past n is caught by AddressSanitizer or valgrind rather
 * than landing in whatever the caller's buffer holds next. */
static inline uint8_t *gt_heap_exact(const uint8_t *b, size_t n) {
  uint8_t *copy = malloc(n ? n : 1);
  if (copy && n)
    memcpy(copy, b, n);
  return copy;
}

/* Copy what the codec wrote back to out, and free the heap buffer. */
static inline void gt_heap_return(uint8_t *heap, uint8_t *out, size_t n) {
  if (n)
    memcpy(out, heap, n);
  free(heap);
}

#endif
