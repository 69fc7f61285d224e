/*
 * gt_bridge.h - the host lines of many nodes carried by one bridge board
 * on USB: either vendor-class bulk endpoints (libusb-1.0) or 64-byte HID
 * reports (hidapi). Each node's host line is a byte stream (COBS frames
 * ending in 0x00, protocol/gt_frame.h); line i travels as channel i.
 * docs/bridge.md gives the byte layouts and a worked example.
 *
 * The packing and unpacking functions do no I/O, so the framing is
 * unit-tested without a device (tests/unit/test_bridge.c); the open
 * functions talk to the real libraries and return a gt_line_ops
 * (sim/gt_lineops.h) for the host-lines array (host/gt_remote.h).
 *
 * Errors follow the tree's convention (protocol/gt_wire.h): int results,
 * >= 0 on success, a negative GT_E* code on failure. Through gt_line_ops:
 * GT_EINVAL for a bad argument or malformed bytes from the bridge,
 * GT_EFULL when the out queue is full (the bridge stopped taking data),
 * GT_ESTATE when the device failed (I/O error, unplugged); error() then
 * names the device and the problem.
 *
 * A malformed packet or report from the bridge fails poll() with GT_EINVAL
 * (error() says what is wrong and shows its first bytes) and is counted in
 * gt_bridge_stats.bad_in. It is not dropped and retried like a corrupted
 * frame on a serial line: USB already checks and resends packets in
 * hardware, so a malformed one means a bridge speaking another layout or a
 * firmware bug, which retransmission would only hide.
 */
#ifndef GT_BRIDGE_H
#define GT_BRIDGE_H

#include <stddef.h>
#include <stdint.h>
#include "gt_lineops.h"

/* Channels 0..254 are node lines; 255 is kept for bridge control messages
 * (none defined yet, so it is rejected in both directions). */
#define GT_BRIDGE_CHAN_CONTROL 255u
#define GT_BRIDGE_LINES_MAX 255u

/* A USB record: channel u8, length u8 (1..255), that many bytes. */
#define GT_BRIDGE_USB_RECORD_HEADER 2u
#define GT_BRIDGE_USB_RECORD_MAX 255u
/* Largest bulk packet handled (SuperSpeed); full speed is 64. */
#define GT_BRIDGE_USB_XFER_MAX 1024u

/* A HID report (after report ID 0): channel u8, length u8 (0..62), the
 * bytes, zero padding to 64. */
#define GT_BRIDGE_HID_REPORT 64u
#define GT_BRIDGE_HID_DATA_MAX (GT_BRIDGE_HID_REPORT - 2u)

/* Host retransmission timeout for bridged lines (gt_line_ops.rto_ms). */
#define GT_BRIDGE_RTO_MS 50u

/* "1209:6502": exactly four hex digits, a colon, four hex digits (either
 * case, nothing else). GT_OK, or GT_EINVAL leaving *vid and *pid alone. */
int gt_parse_vidpid(const char *s, uint16_t *vid, uint16_t *pid);

/* ---- framing, no I/O ---- */

/* Append bytes[0..n) of channel to the bulk transfer xfer (cap bytes, of
 * which *used are filled) as one or more records; *used grows. Returns how
 * many of the n bytes were taken: fewer than n when the transfer is full
 * (fewer than 3 bytes left: start the next one), or GT_EINVAL for channel
 * 255 or more, cap outside 3..GT_BRIDGE_USB_XFER_MAX, *used > cap. */
int gt_bridge_pack_usb(uint8_t *xfer, size_t cap, size_t *used, unsigned channel,
                       const uint8_t *bytes, size_t n);

/* Check a received transfer (n bytes, at most one USB packet) and call
 * deliver(dctx, channel, bytes, len) once per record, in order. Returns
 * the number of records, or GT_EINVAL (nothing delivered) when a record
 * has length 0, runs past the end, or names channel 255 or one >= nlines.
 * An empty transfer is valid and holds no records. deliver may be NULL
 * (check only). */
int gt_bridge_unpack_usb(const uint8_t *xfer, size_t n, unsigned nlines, gt_line_deliver_fn deliver,
                         void *dctx);

/* Append bytes[0..n) of channel to report (64 bytes, report ID not
 * included). A report whose length byte is 0 is empty and is first cleared
 * and given to channel; one already carrying another channel, or full,
 * takes nothing. Returns the bytes taken (0..62), or GT_EINVAL for channel
 * 255 or more. Packing 0 bytes into an empty report leaves the idle report
 * (all zeros). */
int gt_bridge_pack_hid(uint8_t report[GT_BRIDGE_HID_REPORT], unsigned channel, const uint8_t *bytes,
                       size_t n);

/* Check a received report (n bytes as hid_read returns them, without the
 * report ID) and deliver its bytes. Returns 1 (delivered), 0 (the idle
 * report: all zeros), or GT_EINVAL when n is outside 2..64, the length is
 * over 62 or past n, the channel is 255 or >= nlines, or a padding byte
 * (or the channel of an idle report) is not 0. */
int gt_bridge_unpack_hid(const uint8_t *report, size_t n, unsigned nlines,
                         gt_line_deliver_fn deliver, void *dctx);

/* ---- the devices ---- */

/* Open the bridge with its nlines (1..255) lines: GT_OK with the lines
 * in *lines, or a GT_E* code with *lines NULL and a message naming the
 * VID:PID in err: GT_EINVAL for a bad argument (nlines out of range, no
 * device with that VID:PID plugged in, a USB device without a bridge's
 * interface), GT_ESYS when libusb or hidapi cannot start or list the
 * devices, or the device is there but cannot be opened or claimed (no
 * permission, another program has it), GT_ENOMEM. USB: the first
 * vendor-class (0xFF) interface with a bulk IN and a bulk OUT endpoint is
 * claimed, detaching a kernel driver if one holds it. HID: hid_open on
 * the first device with that VID:PID. close() frees everything, the
 * returned gt_line_ops included. */
int gt_bridge_open_usb(uint16_t vid, uint16_t pid, unsigned nlines, gt_line_ops **lines, char *err,
                       size_t errcap);
int gt_bridge_open_hid(uint16_t vid, uint16_t pid, unsigned nlines, gt_line_ops **lines, char *err,
                       size_t errcap);

typedef struct {
  uint64_t xfers_out, xfers_in; /* USB packets or HID reports */
  uint64_t bytes_out, bytes_in; /* line bytes written (queued) and delivered */
  uint64_t idle_in;             /* HID idle reports received */
  uint64_t bad_in;              /* malformed packets or reports received */
} gt_bridge_stats;

/* Counters of lines opened by gt_bridge_open_*; NULL for other lines. */
const gt_bridge_stats *gt_bridge_get_stats(const gt_line_ops *lines);

#endif
