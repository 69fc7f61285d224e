/*
 * gt_frame.h - framing for byte-stream links (a node process's stdin and
 * stdout, a UART, a pipe): each frame is COBS-encoded (so 0x00 never
 * appears inside it), carries a CRC-16/CCITT-FALSE of its payload, and ends
 * with one 0x00 byte. A receiver that loses bytes or sees corrupted ones
 * drops whole frames and resynchronises at the next 0x00. docs/protocol.md
 * ("Byte-stream framing") gives the layout and test vectors.
 *
 * No allocation: the decoder works in a caller-provided buffer.
 */
#ifndef GT_FRAME_H
#define GT_FRAME_H

#include <stddef.h>
#include <stdint.h>

/* Largest payload a frame may carry (a set-up record plus a small header). */
#define GT_FRAME_PAYLOAD_MAX 2048u
/* Worst-case encoded size of a payload of n bytes (COBS adds one byte per
 * 254, the CRC two, the delimiter one). */
#define GT_FRAME_ENCODED_MAX(n) ((n) + 2u + ((n) + 2u) / 254u + 2u)

uint16_t gt_crc16(const uint8_t *p, size_t n);

/* Encode payload into out (cap bytes): returns the frame length including
 * the final 0x00, or GT_ESHORT / GT_EINVAL (payload too long). */
int gt_frame_encode(const uint8_t *payload, size_t n, uint8_t *out, size_t cap);
/* The same for the payload head || body, without the caller copying the
 * two together first (a node has no memory to spare for that copy). */
int gt_frame_encode2(const uint8_t *head, size_t hn, const uint8_t *body, size_t bn, uint8_t *out,
                     size_t cap);

/* The same, handing the encoded frame to emit(ctx, bytes, n) in pieces
 * through buf (cap >= GT_FRAME_THROUGH_MIN bytes) instead of holding it
 * whole: a node sends its longest frames (a set-up record, 1.5 KB) with a
 * buffer of a few hundred bytes. With emit 0 it is gt_frame_encode2 (buf
 * must then hold the frame). Returns the frame's length or GT_EINVAL /
 * GT_ESHORT (cap too small); nothing is emitted on error. */
typedef void (*gt_frame_emit_fn)(void *ctx, const uint8_t *bytes, size_t n);
#define GT_FRAME_THROUGH_MIN 256u
int gt_frame_encode_through(const uint8_t *head, size_t hn, const uint8_t *body, size_t bn,
                            uint8_t *buf, size_t cap, gt_frame_emit_fn emit, void *ctx);

typedef struct {
  uint8_t *buf; /* caller's buffer for the encoded bytes of one frame */
  size_t cap;
  size_t len;
  uint8_t overflow;               /* the current frame is too long: it will be dropped */
  uint32_t frames_ok, frames_bad; /* counters for status reports */
} gt_frame_decoder;

void gt_frame_decoder_init(gt_frame_decoder *d, uint8_t *buf, size_t cap);
/* Feed one byte. Returns the payload length (> 0) when a good frame ends
 * with this byte (the payload is then at d->buf, valid until the next
 * call), 0 when more bytes are needed, GT_EINVAL when a bad frame (CRC,
 * COBS, length) ended with this byte and was dropped. */
int gt_frame_feed(gt_frame_decoder *d, uint8_t byte);

/* A decoder that keeps no frame: it hands each payload byte on as it is
 * decoded, and says at the frame's end whether the bytes it handed on were
 * a good frame (the receiver keeps them) or not (it throws them away).
 * The receiver of a node puts them where they belong (a mailbox entry,
 * the host line's chunk) instead of into a frame buffer first. It accepts
 * exactly the frames gt_frame_feed accepts (tests/unit/test_frame.c). */
typedef struct {
  uint16_t crc;           /* CRC of the bytes handed on */
  uint8_t left;           /* data bytes left in the current COBS block */
  uint8_t zero_next;      /* the block stands for a 0x00 after it, if more follows */
  uint8_t nheld, held[2]; /* the last two decoded bytes: the CRC, if the frame ends */
  uint8_t started, bad;
  uint32_t n; /* payload bytes handed on in this frame */
  uint32_t frames_ok, frames_bad;
} gt_frame_rx;

enum { GT_FRAME_BYTE = 1, GT_FRAME_END = 2 };
void gt_frame_rx_init(gt_frame_rx *d);
/* Feed one encoded byte. Returns GT_FRAME_BYTE with *out the next payload
 * byte (byte d->n - 1 of the frame), GT_FRAME_END when a good frame ends
 * (its d->n bytes were all handed on; d->n is reset by the next byte),
 * GT_EINVAL when a bad frame ends (forget the bytes handed on), 0
 * otherwise (more bytes needed; also for idle 0x00 fill). */
int gt_frame_rx_byte(gt_frame_rx *d, uint8_t in, uint8_t *out);

/* Frames between a node and its backplane: byte 0 of the payload is the
 * channel (0..5 a link, as in gt_port.h; 6 the host link), byte 1 the kind. */
enum { GT_CHAN_HOST = 6 };
enum {
  GT_FK_PACKET = 1,     /* link packet: cls u8, in_res u8, chain u32, then the packet */
  GT_FK_RELEASE = 2,    /* receiver took a packet: cls u8, in_res u8, len u16 */
  GT_FK_HOST_BYTES = 3, /* bytes of the node's host line (channel 6 only) */
};
#define GT_FK_PACKET_HEADER 8u
/* Host-line bytes travel in frames of at most this many bytes after the
 * two-byte header (a node sizes its buffers for packet frames). */
#define GT_HOST_CHUNK_MAX 256u

#endif
