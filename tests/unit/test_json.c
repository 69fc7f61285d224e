/*
 * test_json.c - the JSON writer (host/gt_json.h), text for text: every
 * control character as \u00XX, quotes and backslashes, UTF-8 copied,
 * ill-formed UTF-8 replaced by U+FFFD per maximal subpart, the two
 * layouts and nesting, integers at the ends of their ranges, doubles in
 * the stated format, and every misuse refused with the document failing.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gt_json.h"
#include "gt_test.h"
#include "gt_wire.h"

/* A writer on a memory buffer. */
typedef struct {
  gt_json j;
  FILE *f;
  char *buf;
  size_t len;
} mem_json;

static int mem_open(mem_json *m) {
  m->buf = NULL;
  m->len = 0;
  m->f = open_memstream(&m->buf, &m->len);
  if (!m->f)
    return -1;
  gt_json_init(&m->j, m->f);
  return 0;
}

/* Finishes the document: its code, and the text in *text (freed by the caller). */
static int mem_close(mem_json *m, char **text) {
  int rc = gt_json_finish(&m->j);
  fclose(m->f);
  *text = m->buf;
  return rc;
}

/* The text of one top-level string value, without its final newline. */
static const char *string_json(const char *s, char *out, size_t cap) {
  mem_json m;
  char *text;
  if (mem_open(&m) != 0)
    return "open_memstream";
  gt_json_string(&m.j, s);
  int rc = mem_close(&m, &text);
  size_t n = strlen(text);
  if (rc != GT_OK || n == 0 || text[n - 1] != '\n') {
    free(text);
    return "not finished";
  }
  text[n - 1] = 0;
  snprintf(out, cap, "%s", text);
  free(text);
  return out;
}

static void test_control_characters(void) {
  char in[2], want[16], got[64];
  for (int ch = 1; ch < 0x20; ch++) {
    in[0] = (char)ch;
    in[1] = 0;
    snprintf(want, sizeof want, "\"\\u%04x\"", ch);
    GT_CHECK(!strcmp(string_json(in, got, sizeof got), want), "byte 0x%02x: %s, want %s", ch, got,
             want);
  }
  /* DEL and the printable ASCII range are not escaped, '/' included */
  GT_CHECK(!strcmp(string_json("a/b\x7f~ ", got, sizeof got), "\"a/b\x7f~ \""), "%s", got);
  GT_CHECK(!strcmp(string_json("", got, sizeof got), "\"\""), "empty string: %s", got);
  GT_CHECK(
      !strcmp(string_json("tab\tnl\ncr\r", got, sizeof got), "\"tab\\u0009nl\\u000acr\\u000d\""),
      "%s", got);
}

static void test_quotes_and_backslash(void) {
  char got[128];
  GT_CHECK(!strcmp(string_json("say \"hi\"", got, sizeof got), "\"say \\\"hi\\\"\""), "%s", got);
  GT_CHECK(!strcmp(string_json("C:\\dir\\", got, sizeof got), "\"C:\\\\dir\\\\\""), "%s", got);
  GT_CHECK(!strcmp(string_json("\\\"", got, sizeof got), "\"\\\\\\\"\""), "%s", got);
}

static void test_utf8(void) {
  char got[128];
  /* well-formed sequences of 2, 3 and 4 bytes, and the edges of the ranges */
  const char *ok[] = {
      "caf\xc3\xa9",     "\xe2\x82\xac 5", "\xf0\x9d\x84\x9e",         "\xc2\x80\xdf\xbf",
      "\xe0\xa0\x80",    "\xed\x9f\xbf",   "\xee\x80\x80\xef\xbf\xbf", "\xf0\x90\x80\x80",
      "\xf4\x8f\xbf\xbf"};
  for (size_t i = 0; i < sizeof ok / sizeof ok[0]; i++) {
    char want[64];
    snprintf(want, sizeof want, "\"%s\"", ok[i]);
    GT_CHECK(!strcmp(string_json(ok[i], got, sizeof got), want), "UTF-8 %zu changed: %s", i, got);
  }
  /* ill-formed: one U+FFFD per maximal subpart (as Python's "replace") */
  static const struct {
    const char *in, *want;
  } bad[] = {
      {"\x80", "\"\\ufffd\""}, /* lone continuation */
      {"a\xff"
       "b",
       "\"a\\ufffdb\""},                                        /* never in UTF-8 */
      {"\xc0\xaf", "\"\\ufffd\\ufffd\""},                       /* overlong '/' */
      {"\xe0\x80\xaf", "\"\\ufffd\\ufffd\\ufffd\""},            /* overlong, 3 bytes */
      {"\xed\xa0\x80", "\"\\ufffd\\ufffd\\ufffd\""},            /* surrogate U+D800 */
      {"\xf4\x90\x80\x80", "\"\\ufffd\\ufffd\\ufffd\\ufffd\""}, /* above U+10FFFF */
      {"\xe2\x82x", "\"\\ufffdx\""},                            /* truncated, then ASCII */
      {"\xf0\x9d\x84", "\"\\ufffd\""},                          /* truncated at the end */
      {"\xc3\"", "\"\\ufffd\\\"\""},                            /* truncated by a quote */
      {"\xf5\x80", "\"\\ufffd\\ufffd\""},                       /* lead above F4 */
  };
  for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++)
    GT_CHECK(!strcmp(string_json(bad[i].in, got, sizeof got), bad[i].want),
             "ill-formed %zu: %s, want %s", i, got, bad[i].want);
}

static void test_layout_and_nesting(void) {
  mem_json m;
  char *text;
  GT_CHECK(mem_open(&m) == 0, "open");
  gt_json *j = &m.j;
  gt_json_object(j, GT_JSON_LINES);
  gt_json_kstring(j, "k\"ey\n", "v");
  gt_json_kobject(j, "inline", GT_JSON_INLINE);
  gt_json_ku64(j, "a", 1);
  gt_json_karray(j, "b", GT_JSON_INLINE);
  gt_json_u64(j, 2);
  gt_json_object(j, GT_JSON_INLINE);
  gt_json_end(j);
  gt_json_array(j, GT_JSON_LINES);
  gt_json_end(j);
  gt_json_null(j);
  gt_json_end(j);
  gt_json_end(j);
  gt_json_karray(j, "rows", GT_JSON_LINES);
  for (int i = 0; i < 2; i++) {
    gt_json_object(j, GT_JSON_INLINE);
    gt_json_ki64(j, "i", -i);
    gt_json_kbool(j, "odd", i & 1);
    gt_json_end(j);
  }
  gt_json_array(j, GT_JSON_LINES);
  gt_json_string(j, "deep");
  gt_json_end(j);
  gt_json_end(j);
  gt_json_kobject(j, "empty", GT_JSON_LINES);
  gt_json_end(j);
  gt_json_end(j);
  GT_CHECK(mem_close(&m, &text) == GT_OK, "finish");
  const char *want = "{\n"
                     "  \"k\\\"ey\\u000a\": \"v\",\n"
                     "  \"inline\": {\"a\": 1, \"b\": [2, {}, [], null]},\n"
                     "  \"rows\": [\n"
                     "    {\"i\": 0, \"odd\": false},\n"
                     "    {\"i\": -1, \"odd\": true},\n"
                     "    [\n"
                     "      \"deep\"\n"
                     "    ]\n"
                     "  ],\n"
                     "  \"empty\": {}\n"
                     "}\n";
  int same = !strcmp(text, want);
  GT_CHECK(same, "got:\n%s\nwant:\n%s", text, want);
  free(text);
}

static void test_numbers(void) {
  mem_json m;
  char *text;
  GT_CHECK(mem_open(&m) == 0, "open");
  gt_json_array(&m.j, GT_JSON_INLINE);
  gt_json_u64(&m.j, 0);
  gt_json_u64(&m.j, UINT64_MAX);
  gt_json_i64(&m.j, INT64_MIN);
  gt_json_i64(&m.j, INT64_MAX);
  gt_json_double(&m.j, 0.5, 3);
  gt_json_double(&m.j, -2.25, 1); /* printf rounds half to even: -2.2 */
  gt_json_double(&m.j, 1e20, 0);
  gt_json_double(&m.j, 0.1, 17);
  gt_json_double(&m.j, -0.0001, 2);
  gt_json_end(&m.j);
  GT_CHECK(mem_close(&m, &text) == GT_OK, "finish");
  const char *want = "[0, 18446744073709551615, -9223372036854775808, 9223372036854775807, "
                     "0.500, -2.2, 100000000000000000000, 0.10000000000000001, -0.00]\n";
  int same = !strcmp(text, want);
  GT_CHECK(same, "got %s want %s", text, want);
  free(text);
  /* not finite, or decimals out of 0..17: the document fails, nothing more is written */
  const double badv[] = {NAN, INFINITY, -INFINITY, 1.0, 1.0};
  const int badd[] = {3, 3, 3, -1, 18};
  for (int i = 0; i < 5; i++) {
    GT_CHECK(mem_open(&m) == 0, "open");
    gt_json_object(&m.j, GT_JSON_INLINE);
    gt_json_kdouble(&m.j, "x", badv[i], badd[i]);
    gt_json_ku64(&m.j, "after", 7);
    gt_json_end(&m.j);
    int rc = mem_close(&m, &text);
    int clean = !strcmp(text, "{\"x\": ");
    free(text);
    GT_CHECK(rc == GT_EINVAL && clean, "bad double %d: rc %d", i, rc);
  }
}

/* Each misuse: the code from finish, and what was written before it. */
static void test_misuse(void) {
  char deep[GT_JSON_MAX_DEPTH + 1];
  memset(deep, '[', GT_JSON_MAX_DEPTH);
  deep[GT_JSON_MAX_DEPTH] = 0;
  for (int c = 0; c < 9; c++) {
    mem_json m;
    char *text;
    GT_CHECK(mem_open(&m) == 0, "open");
    gt_json *j = &m.j;
    const char *before = "";
    switch (c) {
    case 0: /* value without a key in an object */
      gt_json_object(j, GT_JSON_INLINE);
      gt_json_u64(j, 1);
      before = "{";
      break;
    case 1: /* key in an array */
      gt_json_array(j, GT_JSON_INLINE);
      gt_json_key(j, "k");
      before = "[";
      break;
    case 2: /* end with nothing open */
      gt_json_end(j);
      break;
    case 3: /* left open */
      gt_json_object(j, GT_JSON_INLINE);
      gt_json_ku64(j, "a", 1);
      before = "{\"a\": 1";
      break;
    case 4: /* a second top-level value */
      gt_json_u64(j, 1);
      gt_json_u64(j, 2);
      before = "1";
      break;
    case 5: /* an empty document */
      break;
    case 6: /* a key and no value */
      gt_json_object(j, GT_JSON_INLINE);
      gt_json_key(j, "a");
      gt_json_end(j);
      before = "{\"a\": ";
      break;
    case 7: /* two keys in a row */
      gt_json_object(j, GT_JSON_INLINE);
      gt_json_key(j, "a");
      gt_json_key(j, "b");
      before = "{\"a\": ";
      break;
    case 8: /* deeper than GT_JSON_MAX_DEPTH */
      for (int d = 0; d <= GT_JSON_MAX_DEPTH; d++)
        gt_json_array(j, GT_JSON_INLINE);
      for (int d = 0; d <= GT_JSON_MAX_DEPTH; d++)
        gt_json_end(j);
      before = deep;
      break;
    }
    if (c != 5)
      gt_json_string(j, "more"); /* after a misuse, ignored */
    int rc = mem_close(&m, &text);
    int clean = !strcmp(text, before);
    char shown[80];
    snprintf(shown, sizeof shown, "%s", text);
    free(text);
    GT_CHECK(rc == GT_ESTATE && clean, "misuse %d: rc %d, text '%s'", c, rc, shown);
  }
}

int main(void) {
  GT_RUN(test_control_characters);
  GT_RUN(test_quotes_and_backslash);
  GT_RUN(test_utf8);
  GT_RUN(test_layout_and_nesting);
  GT_RUN(test_numbers);
  GT_RUN(test_misuse);
  GT_TEST_EXIT();
}
