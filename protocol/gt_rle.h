/*
 * gt_rle.h - run-length coding of 8-bit RGB pixels for the PIXELS host
 * message (protocol/gt_hostmsg.h): the slow host line carries the final
 * 8-bit pixels, and a run of up to 129 equal pixels costs 4 bytes.
 *
 * A control byte c < 128 is followed by c + 1 literal pixels (3 bytes
 * each); c >= 128 by one pixel that repeats c - 126 times (2..129).
 */
#ifndef GT_RLE_H
#define GT_RLE_H

#include <stddef.h>
#include <stdint.h>

/* Bytes gt_rle_encode may need for count pixels. */
#define GT_RLE_MAX_BYTES(count) (3u * (count) + ((count) + 127u) / 128u)

/* Encode count pixels (rgb: 3 * count bytes) into out (cap bytes). Returns
 * the encoded length, or GT_ESHORT if cap is too small. Runs of two or
 * more equal pixels are repeats; the encoding is canonical (the Python
 * twin, protocol/python/gthostlink.py, produces the same bytes). */
int gt_rle_encode(const uint8_t *rgb, unsigned count, uint8_t *out, size_t cap);
/* Decode exactly count pixels from in (n bytes) into rgb: GT_OK, or
 * GT_EINVAL if the bytes hold more or fewer pixels or end inside a run. */
int gt_rle_decode(const uint8_t *in, size_t n, uint8_t *rgb, unsigned count);

#endif
