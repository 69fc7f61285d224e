/*
 * gt_utf8.h - well-formed UTF-8, for the two places that hand text on to
 * stricter readers: the JSON writer (RFC 8259 text is UTF-8) and the
 * charts (cairo refuses a whole string for one bad byte). Scene paths
 * are arbitrary bytes.
 */
#ifndef GT_UTF8_H
#define GT_UTF8_H

/* Length of the well-formed UTF-8 sequence at s (1..4, Unicode table 3-7:
 * no overlong forms, no surrogates, nothing above U+10FFFF), or 0 when it
 * is ill-formed; then *bad is the length of its maximal subpart (1..3),
 * which stands for one U+FFFD (as Unicode recommends and Python's
 * "replace" does). s[0] must not be NUL; a NUL is never a continuation
 * byte, so this never reads past the end of a string. */
int gt_utf8_sequence(const unsigned char *s, int *bad);

#endif
