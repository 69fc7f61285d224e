/*
 * gt_json.h - the one JSON writer of the host tool (render --stats,
 * crosscheck --json). It streams to a FILE, so a 10,000-node stats file
 * needs no tree in memory, and it writes only valid RFC 8259 text:
 *
 *  - Strings: '"' and '\' escaped with a backslash, every control character
 *    (U+0000..U+001F) as \u00XX; well-formed UTF-8 is copied as it is, and
 *    each byte that is not part of a well-formed sequence (a file name in
 *    Latin-1, say) becomes \ufffd, so the output is always valid UTF-8.
 *  - Integers: exactly, the full range of uint64_t and int64_t.
 *  - Doubles: finite only, printf "%.*f" with the caller's number of
 *    decimals (0..17) and '.' as the decimal point (the tool never sets a
 *    locale). A NaN or infinity has no JSON form: it fails the document
 *    (GT_EINVAL from gt_json_finish) rather than be written as null.
 *
 * Layout: each object or array is either GT_JSON_LINES (one member a line,
 * indented by two spaces a level) or GT_JSON_INLINE (on one line, members
 * separated by ", "); a key is followed by ": ". The stats file is a LINES
 * object whose small sub-objects are INLINE.
 *
 * Errors are sticky, like ferror(): after the first misuse (a value
 * without its key inside an object, a key inside an array, an end with
 * nothing open, more than GT_JSON_MAX_DEPTH levels, a second top-level
 * value) or non-finite double, the calls write nothing more, and
 * gt_json_finish() returns the code: GT_ESTATE for misuse, GT_EINVAL for a
 * non-finite double. Write errors of the FILE are the caller's to check
 * (ferror, fclose).
 */
#ifndef GT_JSON_H
#define GT_JSON_H

#include <stdint.h>
#include <stdio.h>

#define GT_JSON_MAX_DEPTH 32

enum { GT_JSON_INLINE = 0, GT_JSON_LINES = 1 };

typedef struct {
  FILE *f;
  int err;        /* GT_OK, or the first GT_E* code */
  unsigned depth; /* open containers */
  int done;       /* the top-level value is complete */
  int want_value; /* a key was written: its value comes next */
  struct {
    unsigned char is_object, lines;
    unsigned long members;
  } level[GT_JSON_MAX_DEPTH];
} gt_json;

void gt_json_init(gt_json *j, FILE *f);
/* GT_OK, or the first error; ends the document with a newline. An
 * unclosed container is GT_ESTATE. */
int gt_json_finish(gt_json *j);

/* Values: at the top level, after a key in an object, or in an array. */
void gt_json_object(gt_json *j, int layout); /* opens {, closed by gt_json_end */
void gt_json_array(gt_json *j, int layout);  /* opens [, closed by gt_json_end */
void gt_json_end(gt_json *j);
void gt_json_string(gt_json *j, const char *s); /* NULL writes null */
void gt_json_u64(gt_json *j, uint64_t v);
void gt_json_i64(gt_json *j, int64_t v);
void gt_json_double(gt_json *j, double v, int decimals);
void gt_json_bool(gt_json *j, int v);
void gt_json_null(gt_json *j);

/* A member's name, inside an object; escaped like a string. */
void gt_json_key(gt_json *j, const char *key);

/* key + value in one call, the usual case inside an object */
void gt_json_kobject(gt_json *j, const char *key, int layout);
void gt_json_karray(gt_json *j, const char *key, int layout);
void gt_json_kstring(gt_json *j, const char *key, const char *s);
void gt_json_ku64(gt_json *j, const char *key, uint64_t v);
void gt_json_ki64(gt_json *j, const char *key, int64_t v);
void gt_json_kdouble(gt_json *j, const char *key, double v, int decimals);
void gt_json_kbool(gt_json *j, const char *key, int v);

#endif
