/* gt_frame.c - see gt_frame.h */
#include "gt_frame.h"
#include "gt_wire.h"

static uint16_t crc16_update(uint16_t crc, const uint8_t *p, size_t n) {
  while (n--) {
    crc = (uint16_t)(crc ^ ((uint16_t)*p++ << 8));
    for (int b = 0; b < 8; b++)
      crc = (uint16_t)(crc & 0x8000 ? (crc << 1) ^ 0x1021 : crc << 1);
  }
  return crc;
}

uint16_t gt_crc16(const uint8_t *p, size_t n) {
  /* CRC-16/CCITT-FALSE: poly 0x1021, init 0xFFFF, no reflection; bitwise,
   * so no table eats node memory */
  return crc16_update(0xFFFF, p, n);
}

int gt_frame_encode(const uint8_t *payload, size_t n, uint8_t *out, size_t cap) {
  return gt_frame_encode2(payload, n, 0, 0, out, cap);
}

int gt_frame_encode2(const uint8_t *head, size_t hn, const uint8_t *body, size_t bn, uint8_t *out,
                     size_t cap) {
  if (hn + bn != 0 && hn + bn <= GT_FRAME_PAYLOAD_MAX && cap < GT_FRAME_ENCODED_MAX(hn + bn))
    return GT_ESHORT;
  return gt_frame_encode_through(head, hn, body, bn, out, cap, 0, 0);
}

int gt_frame_encode_through(const uint8_t *head, size_t hn, const uint8_t *body, size_t bn,
                            uint8_t *buf, size_t cap, gt_frame_emit_fn emit, void *ctx) {
  size_t n = hn + bn;
  if (n == 0 || n > GT_FRAME_PAYLOAD_MAX)
    return GT_EINVAL;
  if (emit && cap < GT_FRAME_THROUGH_MIN)
    return GT_ESHORT;
  uint16_t crc = crc16_update(crc16_update(0xFFFF, head, hn), body, bn);
  size_t o = 1, code_at = 0, total = 0;
  uint8_t code = 1;
  /* COBS over head || body || crc_hi || crc_lo. A block (its code byte,
   * up to 254 data bytes) and the final 0x00 always fit in the 256 bytes
   * after a block's start: with emit, what came before is handed on
   * there, so the buffer need not hold the frame. */
  for (size_t i = 0; i < n + 2; i++) {
    uint8_t b = i < hn ? head[i] : i < n ? body[i - hn] : (uint8_t)(i == n ? crc >> 8 : crc);
    if (b == 0 || ++code == 0xFF) {
      if (b == 0)
        buf[code_at] = code;
      else
        buf[o++] = b, buf[code_at] = code;
      if (emit && o + GT_FRAME_THROUGH_MIN > cap) {
        emit(ctx, buf, o);
        total += o;
        o = 0;
      }
      code_at = o++;
      code = 1;
    } else {
      buf[o++] = b;
    }
  }
  buf[code_at] = code;
  buf[o++] = 0;
  if (emit)
    emit(ctx, buf, o);
  return (int)(total + o);
}

void gt_frame_decoder_init(gt_frame_decoder *d, uint8_t *buf, size_t cap) {
  d->buf = buf;
  d->cap = cap;
  d->len = 0;
  d->overflow = 0;
  d->frames_ok = d->frames_bad = 0;
}

/* Undo COBS in place; returns the decoded length or -1. */
static long cobs_decode(uint8_t *b, size_t n) {
  size_t i = 0, o = 0;
  while (i < n) {
    uint8_t code = b[i++];
    if (code == 0 || i + code - 1u > n)
      return -1;
    for (uint8_t k = 1; k < code; k++)
      b[o++] = b[i++];
    if (code != 0xFF && i < n)
      b[o++] = 0;
  }
  return (long)o;
}

int gt_frame_feed(gt_frame_decoder *d, uint8_t byte) {
  if (byte != 0) {
    if (d->len < d->cap)
      d->buf[d->len++] = byte;
    else
      d->overflow = 1;
    return 0;
  }
  size_t n = d->len;
  int bad = d->overflow;
  d->len = 0;
  d->overflow = 0;
  if (n == 0 && !bad)
    return 0; /* empty frame: idle fill between frames */
  long m = bad ? -1 : cobs_decode(d->buf, n);
  if (m < 3 || (size_t)m - 2 > GT_FRAME_PAYLOAD_MAX ||
      gt_crc16(d->buf, (size_t)m - 2) != gt_get_u16(d->buf + m - 2)) {
    d->frames_bad++;
    return GT_EINVAL;
  }
  d->frames_ok++;
  return (int)(m - 2);
}

void gt_frame_rx_init(gt_frame_rx *d) {
  d->crc = 0xFFFF;
  d->left = 0;
  d->zero_next = 0;
  d->nheld = 0;
  d->started = 0;
  d->bad = 0;
  d->n = 0;
  d->frames_ok = d->frames_bad = 0;
}

int gt_frame_rx_byte(gt_frame_rx *d, uint8_t in, uint8_t *out) {
  if (in == 0) { /* the frame ends: its last two decoded bytes are its CRC */
    int started = d->started, bad = d->bad || d->left || d->nheld < 2 || d->n == 0 ||
                                    d->crc != (uint16_t)(d->held[0] << 8 | d->held[1]);
    uint32_t frames_ok = d->frames_ok, frames_bad = d->frames_bad, n = d->n;
    gt_frame_rx_init(d);
    d->frames_ok = frames_ok;
    d->frames_bad = frames_bad;
    d->n = n; /* the frame's length, until its successor starts */
    if (!started)
      return 0; /* empty frame: idle fill between frames */
    if (bad) {
      d->frames_bad++;
      return GT_EINVAL;
    }
    d->frames_ok++;
    return GT_FRAME_END;
  }
  if (!d->started)
    d->n = 0;
  d->started = 1;
  if (d->bad)
    return 0;
  uint8_t decoded;
  if (d->left == 0) { /* a code byte: the zero the last block stood for, then in - 1 data bytes */
    d->left = (uint8_t)(in - 1u);
    int zero = d->zero_next;
    d->zero_next = in != 0xFF;
    if (!zero)
      return 0;
    decoded = 0;
  } else {
    d->left--;
    decoded = in;
  }
  /* held back two bytes: only the frame's end tells the CRC from the payload */
  if (d->nheld < 2) {
    d->held[d->nheld++] = decoded;
    return 0;
  }
  *out = d->held[0];
  d->held[0] = d->held[1];
  d->held[1] = decoded;
  if (d->n >= GT_FRAME_PAYLOAD_MAX) {
    d->bad = 1;
    return 0;
  }
  d->n++;
  d->crc = crc16_update(d->crc, out, 1);
  return GT_FRAME_BYTE;
}
