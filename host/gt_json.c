/* gt_json.c - see gt_json.h */
#include "gt_json.h"
#include <inttypes.h>
#include <math.h>
#include <string.h>
#include "gt_utf8.h"
#include "gt_wire.h"

void gt_json_init(gt_json *j, FILE *f) {
  memset(j, 0, sizeof *j);
  j->f = f;
}

static void fail(gt_json *j, int code) {
  if (j->err == GT_OK)
    j->err = code;
}

static void indent(gt_json *j, unsigned levels) {
  putc('\n', j->f);
  for (unsigned i = 0; i < 2 * levels; i++)
    putc(' ', j->f);
}

/* The separator before a member of the innermost container. */
static void separate(gt_json *j) {
  unsigned long n = j->level[j->depth - 1].members++;
  if (n > 0)
    putc(',', j->f);
  if (j->level[j->depth - 1].lines)
    indent(j, j->depth);
  else if (n > 0)
    putc(' ', j->f);
}

/* Before any value: 1 if it may be written here (and its separator is). */
static int begin_value(gt_json *j) {
  if (j->err != GT_OK)
    return 0;
  if (j->depth == 0) {
    if (j->done) {
      fail(j, GT_ESTATE);
      return 0;
    }
    return 1;
  }
  if (j->level[j->depth - 1].is_object) {
    if (!j->want_value) {
      fail(j, GT_ESTATE);
      return 0;
    }
    j->want_value = 0;
    return 1;
  }
  separate(j);
  return 1;
}

static void end_value(gt_json *j) {
  if (j->depth == 0)
    j->done = 1;
}

static void write_string(gt_json *j, const char *str) {
  const unsigned char *s = (const unsigned char *)str;
  putc('"', j->f);
  while (*s) {
    int bad = 0, n = gt_utf8_sequence(s, &bad);
    if (n == 0) {
      fputs("\\ufffd", j->f);
      s += bad;
    } else if (*s == '"' || *s == '\\') {
      putc('\\', j->f);
      putc(*s++, j->f);
    } else if (*s < 0x20) {
      fprintf(j->f, "\\u%04x", *s++);
    } else {
      fwrite(s, 1, (size_t)n, j->f);
      s += n;
    }
  }
  putc('"', j->f);
}

static void open_container(gt_json *j, int is_object, int layout) {
  if (!begin_value(j))
    return;
  if (j->depth == GT_JSON_MAX_DEPTH) {
    fail(j, GT_ESTATE);
    return;
  }
  j->level[j->depth].is_object = (unsigned char)is_object;
  j->level[j->depth].lines = layout == GT_JSON_LINES;
  j->level[j->depth].members = 0;
  j->depth++;
  putc(is_object ? '{' : '[', j->f);
}

void gt_json_object(gt_json *j, int layout) {
  open_container(j, 1, layout);
}

void gt_json_array(gt_json *j, int layout) {
  open_container(j, 0, layout);
}

void gt_json_end(gt_json *j) {
  if (j->err != GT_OK)
    return;
  if (j->depth == 0 || j->want_value) {
    fail(j, GT_ESTATE);
    return;
  }
  j->depth--;
  if (j->level[j->depth].lines && j->level[j->depth].members > 0)
    indent(j, j->depth);
  putc(j->level[j->depth].is_object ? '}' : ']', j->f);
  end_value(j);
}

void gt_json_key(gt_json *j, const char *key) {
  if (j->err != GT_OK)
    return;
  if (j->depth == 0 || !j->level[j->depth - 1].is_object || j->want_value || !key) {
    fail(j, GT_ESTATE);
    return;
  }
  separate(j);
  write_string(j, key);
  fputs(": ", j->f);
  j->want_value = 1;
}

void gt_json_string(gt_json *j, const char *s) {
  if (!s) {
    gt_json_null(j);
    return;
  }
  if (!begin_value(j))
    return;
  write_string(j, s);
  end_value(j);
}

void gt_json_u64(gt_json *j, uint64_t v) {
  if (!begin_value(j))
    return;
  fprintf(j->f, "%" PRIu64, v);
  end_value(j);
}

void gt_json_i64(gt_json *j, int64_t v) {
  if (!begin_value(j))
    return;
  fprintf(j->f, "%" PRId64, v);
  end_value(j);
}

void gt_json_double(gt_json *j, double v, int decimals) {
  if (!begin_value(j))
    return;
  if (!isfinite(v) || decimals < 0 || decimals > 17) {
    fail(j, GT_EINVAL);
    return;
  }
  fprintf(j->f, "%.*f", decimals, v);
  end_value(j);
}

void gt_json_bool(gt_json *j, int v) {
  if (!begin_value(j))
    return;
  fputs(v ? "true" : "false", j->f);
  end_value(j);
}

void gt_json_null(gt_json *j) {
  if (!begin_value(j))
    return;
  fputs("null", j->f);
  end_value(j);
}

int gt_json_finish(gt_json *j) {
  if (j->err == GT_OK && (j->depth != 0 || !j->done))
    fail(j, GT_ESTATE);
  if (j->err == GT_OK)
    putc('\n', j->f);
  return j->err;
}

void gt_json_kobject(gt_json *j, const char *key, int layout) {
  gt_json_key(j, key);
  gt_json_object(j, layout);
}

void gt_json_karray(gt_json *j, const char *key, int layout) {
  gt_json_key(j, key);
  gt_json_array(j, layout);
}

void gt_json_kstring(gt_json *j, const char *key, const char *s) {
  gt_json_key(j, key);
  gt_json_string(j, s);
}

void gt_json_ku64(gt_json *j, const char *key, uint64_t v) {
  gt_json_key(j, key);
  gt_json_u64(j, v);
}

void gt_json_ki64(gt_json *j, const char *key, int64_t v) {
  gt_json_key(j, key);
  gt_json_i64(j, v);
}

void gt_json_kdouble(gt_json *j, const char *key, double v, int decimals) {
  gt_json_key(j, key);
  gt_json_double(j, v, decimals);
}

void gt_json_kbool(gt_json *j, const char *key, int v) {
  gt_json_key(j, key);
  gt_json_bool(j, v);
}
