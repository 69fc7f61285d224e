/*
 * gt_bridge.c - host lines over a USB bridge board: libusb bulk endpoints
 * or hidapi reports (see gt_bridge.h, docs/bridge.md).
 *
 * Writes are queued as ready-to-send packets (USB) or reports (HID) and
 * sent by poll(), so a write never waits on the bus. All I/O is
 * synchronous with short timeouts: gt_remote calls poll() every few
 * milliseconds anyway, and one thread keeps the order of records obvious.
 */
#include "gt_bridge.h"
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <wchar.h>
#include <hidapi.h>
#include <libusb.h>
#include "gt_wire.h"

/* ---- framing ---- */

int gt_bridge_pack_usb(uint8_t *xfer, size_t cap, size_t *used, unsigned channel,
                       const uint8_t *bytes, size_t n) {
  if (!xfer || !used || (!bytes && n) || channel >= GT_BRIDGE_CHAN_CONTROL ||
      cap < GT_BRIDGE_USB_RECORD_HEADER + 1 || cap > GT_BRIDGE_USB_XFER_MAX || *used > cap)
    return GT_EINVAL;
  size_t taken = 0;
  /* a record needs its header and at least one byte: with fewer than 3
   * bytes left the transfer is full (length 0 is not a valid record) */
  while (taken < n && cap - *used > GT_BRIDGE_USB_RECORD_HEADER) {
    size_t len = n - taken;
    size_t room = cap - *used - GT_BRIDGE_USB_RECORD_HEADER;
    if (len > room)
      len = room;
    if (len > GT_BRIDGE_USB_RECORD_MAX)
      len = GT_BRIDGE_USB_RECORD_MAX;
    xfer[*used] = (uint8_t)channel;
    xfer[*used + 1] = (uint8_t)len;
    memcpy(xfer + *used + GT_BRIDGE_USB_RECORD_HEADER, bytes + taken, len);
    *used += GT_BRIDGE_USB_RECORD_HEADER + len;
    taken += len;
  }
  return (int)taken; /* at most cap, so it fits */
}

/* Why a transfer is malformed (NULL if it is not), and where. */
static const char *usb_check(const uint8_t *xfer, size_t n, unsigned nlines, size_t *at) {
  size_t off = 0;
  while (off < n) {
    *at = off;
    if (n - off < GT_BRIDGE_USB_RECORD_HEADER)
      return "a record header cut off by the end of the packet";
    unsigned ch = xfer[off], len = xfer[off + 1];
    if (ch == GT_BRIDGE_CHAN_CONTROL)
      return "a record on the control channel 255 (none is defined)";
    if (ch >= nlines)
      return "a record for a channel beyond the lines opened";
    if (len == 0)
      return "a record of length 0";
    if (len > n - off - GT_BRIDGE_USB_RECORD_HEADER)
      return "a record running past the end of the packet";
    off += GT_BRIDGE_USB_RECORD_HEADER + len;
  }
  return NULL;
}

/* The records of a transfer usb_check has passed. */
static int usb_deliver(const uint8_t *xfer, size_t n, gt_line_deliver_fn deliver, void *dctx) {
  int records = 0;
  for (size_t off = 0; off < n; records++) {
    size_t len = xfer[off + 1];
    if (deliver)
      deliver(dctx, xfer[off], xfer + off + GT_BRIDGE_USB_RECORD_HEADER, len);
    off += GT_BRIDGE_USB_RECORD_HEADER + len;
  }
  return records;
}

int gt_bridge_unpack_usb(const uint8_t *xfer, size_t n, unsigned nlines, gt_line_deliver_fn deliver,
                         void *dctx) {
  size_t at;
  if ((!xfer && n) || usb_check(xfer, n, nlines, &at))
    return GT_EINVAL;
  /* checked whole first, so a malformed packet delivers nothing */
  return usb_deliver(xfer, n, deliver, dctx);
}

int gt_bridge_pack_hid(uint8_t report[GT_BRIDGE_HID_REPORT], unsigned channel, const uint8_t *bytes,
                       size_t n) {
  if (!report || (!bytes && n) || channel >= GT_BRIDGE_CHAN_CONTROL)
    return GT_EINVAL;
  size_t len = report[1];
  if (len == 0) {
    /* empty: clear it so the padding is zero whatever the buffer held */
    memset(report, 0, GT_BRIDGE_HID_REPORT);
    if (n == 0)
      return 0; /* the idle report */
    report[0] = (uint8_t)channel;
  } else if (report[0] != channel || len >= GT_BRIDGE_HID_DATA_MAX) {
    return 0;
  }
  size_t take = GT_BRIDGE_HID_DATA_MAX - len;
  if (take > n)
    take = n;
  memcpy(report + 2 + len, bytes, take);
  report[1] = (uint8_t)(len + take);
  return (int)take;
}

static const char *hid_check(const uint8_t *report, size_t n, unsigned nlines) {
  if (n < 2 || n > GT_BRIDGE_HID_REPORT)
    return "a report of the wrong size";
  unsigned ch = report[0], len = report[1];
  if (len > GT_BRIDGE_HID_DATA_MAX || len > n - 2)
    return "a length running past the end of the report";
  if (len == 0 && ch != 0)
    return "an idle report (length 0) with a nonzero channel";
  if (len && ch == GT_BRIDGE_CHAN_CONTROL)
    return "a report on the control channel 255 (none is defined)";
  if (len && ch >= nlines)
    return "a report for a channel beyond the lines opened";
  for (size_t i = 2 + len; i < n; i++)
    if (report[i])
      return "nonzero padding after the data";
  return NULL;
}

/* The data of a report hid_check has passed. */
static int hid_deliver(const uint8_t *report, gt_line_deliver_fn deliver, void *dctx) {
  if (report[1] == 0)
    return 0;
  if (deliver)
    deliver(dctx, report[0], report + 2, report[1]);
  return 1;
}

int gt_bridge_unpack_hid(const uint8_t *report, size_t n, unsigned nlines,
                         gt_line_deliver_fn deliver, void *dctx) {
  if (!report || hid_check(report, n, nlines))
    return GT_EINVAL;
  return hid_deliver(report, deliver, dctx);
}

static int hexval(char c) {
  if (c >= '0' && c <= '9')
    return c - '0';
  if (c >= 'a' && c <= 'f')
    return c - 'a' + 10;
  if (c >= 'A' && c <= 'F')
    return c - 'A' + 10;
  return -1;
}

int gt_parse_vidpid(const char *s, uint16_t *vid, uint16_t *pid) {
  if (!s || !vid || !pid || strlen(s) != 9 || s[4] != ':')
    return GT_EINVAL;
  unsigned v[2] = {0, 0};
  for (int k = 0; k < 2; k++)
    for (int i = 0; i < 4; i++) {
      int d = hexval(s[5 * k + i]);
      if (d < 0)
        return GT_EINVAL;
      v[k] = v[k] << 4 | (unsigned)d;
    }
  *vid = (uint16_t)v[0];
  *pid = (uint16_t)v[1];
  return GT_OK;
}

/* ---- the line set shared by both kinds of bridge ---- */

/* Queued writes: fixed-size slots (a USB packet, or report ID 0 plus a HID
 * report), sent oldest first. Bounded, so a bridge that stops taking data
 * shows up as an error instead of eating memory. */
#define OUTQ_MAX_BYTES (1u << 20)
/* Packets sent or read by one libusb call: a run of full packets plus the
 * short one ending it keeps its packet boundaries on the bus. */
#define USB_BATCH 16u
#define USB_OUT_TIMEOUT_MS 20u
#define HID_DRAIN_MAX 64u

typedef struct {
  uint8_t *buf;
  uint16_t *len; /* bytes used in each slot */
  size_t stride, head, count, cap;
} outq;

typedef struct {
  gt_line_ops ops; /* first, so the one allocation holds both */
  int is_hid;
  char tag[24]; /* "USB 1209:6502" */
  char (*names)[40];
  char err[320];
  gt_bridge_stats st;
  outq q;
  /* USB */
  libusb_context *usb;
  libusb_device_handle *h;
  int ifnum, claimed;
  uint8_t ep_in, ep_out;
  size_t mps;
  uint8_t *rx;
  /* HID */
  hid_device *hid;
} bridge;

/* The open functions' messages go to the caller's err (which may be NULL). */
static void seterr(char *err, size_t errcap, const char *fmt, ...) {
  if (!err || !errcap)
    return;
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(err, errcap, fmt, ap);
  va_end(ap);
}

/* A free slot at the tail (cleared), or NULL when the queue is full. */
static uint8_t *outq_push(outq *q) {
  if (q->head + q->count == q->cap) {
    if (q->head) {
      memmove(q->buf, q->buf + q->head * q->stride, q->count * q->stride);
      memmove(q->len, q->len + q->head, q->count * sizeof *q->len);
      q->head = 0;
    } else {
      size_t ncap = q->cap ? 2 * q->cap : 64;
      if (ncap * q->stride > OUTQ_MAX_BYTES)
        return NULL;
      uint8_t *nb = realloc(q->buf, ncap * q->stride);
      if (!nb)
        return NULL;
      q->buf = nb;
      uint16_t *nl = realloc(q->len, ncap * sizeof *nl);
      if (!nl)
        return NULL;
      q->len = nl;
      q->cap = ncap;
    }
  }
  size_t i = q->head + q->count++;
  q->len[i] = 0;
  memset(q->buf + i * q->stride, 0, q->stride);
  return q->buf + i * q->stride;
}

static void outq_pop(outq *q, size_t k) {
  q->head += k;
  q->count -= k;
  if (!q->count)
    q->head = 0;
}

static const char *b_name(void *ctx, unsigned line) {
  bridge *b = ctx;
  return line < b->ops.nlines ? b->names[line] : b->tag;
}

static const char *b_error(void *ctx) {
  return ((bridge *)ctx)->err;
}

static int check_line(bridge *b, unsigned line, const uint8_t *bytes, size_t n) {
  if (line >= b->ops.nlines || (!bytes && n)) {
    snprintf(b->err, sizeof b->err, "%s: no channel %u (the bridge was opened with %u lines)",
             b->tag, line, b->ops.nlines);
    return GT_EINVAL;
  }
  return GT_OK;
}

static int queue_full(bridge *b) {
  snprintf(b->err, sizeof b->err,
           "%s: %zu packets queued and not sent: the bridge stopped taking data", b->tag,
           b->q.count);
  return GT_EFULL;
}

/* Report a malformed packet or report: what, where, and its first bytes. */
static int bad_input(bridge *b, const char *what, size_t at, const uint8_t *p, size_t n) {
  b->st.bad_in++;
  char hex[3 * 16 + 4] = "";
  size_t k = n < 16 ? n : 16;
  for (size_t i = 0; i < k; i++)
    snprintf(hex + 3 * i, sizeof hex - 3 * i, " %02x", p[i]);
  if (k < n)
    strcat(hex, " ..");
  snprintf(b->err, sizeof b->err, "%s sent a malformed %s: %s (byte %zu of %zu, %u lines open):%s",
           b->tag, b->is_hid ? "report" : "packet", what, at, n, b->ops.nlines, hex);
  return GT_EINVAL;
}

static int bridge_new(int is_hid, uint16_t vid, uint16_t pid, unsigned nlines, bridge **out,
                      char *err, size_t errcap) {
  char id[10];
  snprintf(id, sizeof id, "%04x:%04x", vid, pid);
  const char *kind = is_hid ? "HID" : "USB";
  if (nlines == 0 || nlines > GT_BRIDGE_LINES_MAX) {
    seterr(err, errcap, "%s bridge %s: %u lines asked for, a bridge carries 1 to %u", kind, id,
           nlines, GT_BRIDGE_LINES_MAX);
    return GT_EINVAL;
  }
  bridge *b = calloc(1, sizeof *b);
  if (b)
    b->names = calloc(nlines, sizeof *b->names);
  if (!b || !b->names) {
    free(b);
    seterr(err, errcap, "%s bridge %s: out of memory", kind, id);
    return GT_ENOMEM;
  }
  b->is_hid = is_hid;
  snprintf(b->tag, sizeof b->tag, "%s %s", kind, id);
  for (unsigned i = 0; i < nlines; i++)
    snprintf(b->names[i], sizeof b->names[i], "%s channel %u", b->tag, i);
  b->ops.nlines = nlines;
  b->ops.name = b_name;
  b->ops.error = b_error;
  b->ops.ctx = b;
  b->ops.rto_ms = GT_BRIDGE_RTO_MS;
  *out = b;
  return GT_OK;
}

static void bridge_free(bridge *b) {
  free(b->q.buf);
  free(b->q.len);
  free(b->rx);
  free(b->names);
  free(b);
}

/* Deliver wrapper that counts line bytes. */
typedef struct {
  bridge *b;
  gt_line_deliver_fn deliver;
  void *dctx;
} counting;

static void count_deliver(void *ctx, unsigned line, const uint8_t *bytes, size_t n) {
  counting *c = ctx;
  c->b->st.bytes_in += n;
  if (c->deliver)
    c->deliver(c->dctx, line, bytes, n);
}

/* ---- USB (libusb-1.0) ---- */

static int usb_fail(bridge *b, const char *what, int rc) {
  if (rc == LIBUSB_ERROR_NO_DEVICE)
    snprintf(b->err, sizeof b->err, "%s: the bridge is gone (unplugged?) while %s", b->tag, what);
  else
    snprintf(b->err, sizeof b->err, "%s: %s failed: %s (%s)", b->tag, what, libusb_error_name(rc),
             libusb_strerror(rc));
  return GT_ESTATE;
}

static int usb_write(void *ctx, unsigned line, const uint8_t *bytes, size_t n) {
  bridge *b = ctx;
  if (check_line(b, line, bytes, n) < 0)
    return GT_EINVAL;
  size_t off = 0;
  while (off < n) {
    size_t last = b->q.head + b->q.count - 1;
    if (b->q.count && b->q.len[last] + GT_BRIDGE_USB_RECORD_HEADER < b->mps) {
      size_t used = b->q.len[last];
      int t = gt_bridge_pack_usb(b->q.buf + last * b->q.stride, b->mps, &used, line, bytes + off,
                                 n - off);
      if (t < 0) /* cannot happen: line < nlines <= 255 and mps >= 3 */
        return check_line(b, GT_BRIDGE_CHAN_CONTROL, NULL, 0);
      b->q.len[last] = (uint16_t)used;
      b->st.bytes_out += (size_t)t;
      off += (size_t)t;
    }
    if (off < n && !outq_push(&b->q))
      return queue_full(b);
  }
  return GT_OK;
}

/* Send queued packets until the queue is empty or the bridge stops
 * accepting them for USB_OUT_TIMEOUT_MS (what is left waits for the next
 * poll). */
static int usb_flush(bridge *b) {
  while (b->q.count) {
    size_t i = b->q.head, run = 1, total = b->q.len[i];
    while (run < USB_BATCH && run < b->q.count && b->q.len[i + run - 1] == b->mps) {
      total += b->q.len[i + run];
      run++;
    }
    int sent = 0;
    int rc = libusb_bulk_transfer(b->h, b->ep_out, b->q.buf + i * b->q.stride, (int)total, &sent,
                                  USB_OUT_TIMEOUT_MS);
    if (rc != 0 && rc != LIBUSB_ERROR_TIMEOUT)
      return usb_fail(b, "sending to the bridge", rc);
    size_t done = (size_t)sent == total ? run : (size_t)sent / b->mps;
    if ((size_t)sent != total && (size_t)sent % b->mps) {
      /* packets are atomic on the bus, so this cannot happen; if it did
       * the next packet would start inside a record */
      snprintf(b->err, sizeof b->err, "%s: the bridge took %d of %zu bytes, not whole packets",
               b->tag, sent, total);
      return GT_ESTATE;
    }
    b->st.xfers_out += done;
    outq_pop(&b->q, done);
    if (rc == LIBUSB_ERROR_TIMEOUT)
      break;
  }
  return GT_OK;
}

static int usb_poll(void *ctx, int timeout_ms, gt_line_deliver_fn deliver, void *dctx) {
  bridge *b = ctx;
  int rc = usb_flush(b);
  if (rc < 0)
    return rc;
  counting c = {b, deliver, dctx};
  size_t cap = USB_BATCH * b->mps;
  int chunks = 0;
  /* libusb reads a timeout of 0 as "forever" */
  unsigned wait = timeout_ms > 0 ? (unsigned)timeout_ms : 1u;
  for (int round = 0; round < 4; round++) {
    int got = 0;
    rc = libusb_bulk_transfer(b->h, b->ep_in, b->rx, (int)cap, &got, wait);
    if (rc != 0 && rc != LIBUSB_ERROR_TIMEOUT && rc != LIBUSB_ERROR_INTERRUPTED)
      return usb_fail(b, "reading from the bridge", rc);
    /* a transfer ends at the first short packet, so every packet before
     * the last is exactly wMaxPacketSize: split at those boundaries */
    for (size_t off = 0; off < (size_t)got; off += b->mps) {
      size_t n = (size_t)got - off < b->mps ? (size_t)got - off : b->mps, at = 0;
      const char *why = usb_check(b->rx + off, n, b->ops.nlines, &at);
      if (why)
        return bad_input(b, why, at, b->rx + off, n);
      chunks += usb_deliver(b->rx + off, n, count_deliver, &c);
      b->st.xfers_in++;
    }
    /* a full buffer may mean more is waiting: read on without waiting */
    if ((size_t)got < cap)
      break;
    wait = 1;
  }
  return chunks;
}

static void usb_close(void *ctx) {
  bridge *b = ctx;
  if (b->h) {
    usb_flush(b); /* best effort: the last acknowledgements */
    if (b->claimed)
      libusb_release_interface(b->h, b->ifnum); /* re-attaches a detached driver */
    libusb_close(b->h);
  }
  if (b->usb)
    libusb_exit(b->usb);
  bridge_free(b);
}

/* Find the first vendor-class interface setting with bulk IN and OUT. */
static int usb_pick_interface(bridge *b, const struct libusb_config_descriptor *cfg, int *alt) {
  for (int i = 0; i < cfg->bNumInterfaces; i++) {
    const struct libusb_interface *itf = &cfg->interface[i];
    for (int a = 0; a < itf->num_altsetting; a++) {
      const struct libusb_interface_descriptor *d = &itf->altsetting[a];
      if (d->bInterfaceClass != LIBUSB_CLASS_VENDOR_SPEC)
        continue;
      int in = -1, out = -1;
      size_t mps_in = 0, mps_out = 0;
      for (int e = 0; e < d->bNumEndpoints; e++) {
        const struct libusb_endpoint_descriptor *ep = &d->endpoint[e];
        if ((ep->bmAttributes & LIBUSB_TRANSFER_TYPE_MASK) != LIBUSB_TRANSFER_TYPE_BULK)
          continue;
        size_t mps = ep->wMaxPacketSize & 0x7FFu;
        if ((ep->bEndpointAddress & LIBUSB_ENDPOINT_DIR_MASK) == LIBUSB_ENDPOINT_IN) {
          if (in < 0)
            in = ep->bEndpointAddress, mps_in = mps;
        } else if (out < 0) {
          out = ep->bEndpointAddress, mps_out = mps;
        }
      }
      if (in < 0 || out < 0)
        continue;
      /* one packet size for both directions keeps the layout symmetric; a
       * board with different sizes gets the smaller */
      size_t mps = mps_in < mps_out ? mps_in : mps_out;
      if (mps < GT_BRIDGE_USB_RECORD_HEADER + 1 || mps > GT_BRIDGE_USB_XFER_MAX)
        continue;
      b->ifnum = d->bInterfaceNumber;
      b->ep_in = (uint8_t)in;
      b->ep_out = (uint8_t)out;
      b->mps = mps;
      *alt = d->bAlternateSetting;
      return 1;
    }
  }
  return 0;
}

/* Start libusb and find the first device with b's VID:PID (id), which
 * *dev then holds a reference to. GT_EINVAL when none is plugged in,
 * GT_ESYS when libusb cannot start or list the devices. */
static int usb_find(bridge *b, uint16_t vid, uint16_t pid, const char *id, libusb_device **dev,
                    char *err, size_t errcap) {
  char why[200];
  int rc = libusb_init(&b->usb);
  if (rc != 0) {
    b->usb = NULL;
    snprintf(why, sizeof why, "%s (%s)", libusb_error_name(rc), libusb_strerror(rc));
    seterr(err, errcap, "cannot look for USB device %s: libusb could not start: %s", id, why);
    return GT_ESYS;
  }
  libusb_device **list = NULL;
  ssize_t nd = libusb_get_device_list(b->usb, &list);
  *dev = NULL;
  for (ssize_t i = 0; i < nd; i++) {
    struct libusb_device_descriptor dd;
    if (libusb_get_device_descriptor(list[i], &dd) == 0 && dd.idVendor == vid &&
        dd.idProduct == pid) {
      *dev = libusb_ref_device(list[i]);
      break;
    }
  }
  if (nd >= 0)
    libusb_free_device_list(list, 1);
  if (nd < 0) {
    snprintf(why, sizeof why, "%s", libusb_strerror((int)nd));
    seterr(err, errcap, "cannot look for USB device %s: listing USB devices failed: %s", id, why);
    return GT_ESYS;
  }
  if (!*dev) {
    seterr(err, errcap,
           "no USB device %s found: is the bridge plugged in and its udev permission set?", id);
    return GT_EINVAL;
  }
  return GT_OK;
}

/* Open dev (dropping the reference usb_find took) and pick its bridge
 * interface, whose alternate setting goes to *alt; where is the device's
 * bus and address for messages. GT_ESYS when it cannot be opened,
 * GT_EINVAL when it has no interface a bridge would have (another kind of
 * device, or a HID bridge). */
static int usb_open_device(bridge *b, libusb_device *dev, const char *id, const char *where,
                           int *alt, char *err, size_t errcap) {
  int rc = libusb_open(dev, &b->h);
  if (rc != 0) {
    b->h = NULL;
    libusb_unref_device(dev);
    seterr(err, errcap, "USB device %s (%s) found but cannot be opened: %s%s", id, where,
           libusb_strerror(rc),
           rc == LIBUSB_ERROR_ACCESS ? ": set its udev permission (docs/bridge.md)" : "");
    return GT_ESYS;
  }
  struct libusb_config_descriptor *cfg = NULL;
  rc = libusb_get_active_config_descriptor(dev, &cfg);
  libusb_unref_device(dev);
  if (rc != 0 || !usb_pick_interface(b, cfg, alt)) {
    if (cfg)
      libusb_free_config_descriptor(cfg);
    seterr(err, errcap,
           "USB device %s (%s) has no vendor-class interface with bulk IN and OUT endpoints: "
           "is it a gridtrace bridge (or does it want --transport hid)?",
           id, where);
    return GT_EINVAL;
  }
  libusb_free_config_descriptor(cfg);
  return GT_OK;
}

/* Claim the interface usb_pick_interface chose (setting alternate setting
 * alt) and allocate the receive buffer. GT_ESYS when another driver or
 * program keeps it, GT_ENOMEM. */
static int usb_claim(bridge *b, int alt, const char *id, const char *where, char *err,
                     size_t errcap) {
  /* Linux only; elsewhere there is no kernel driver to move aside */
  libusb_set_auto_detach_kernel_driver(b->h, 1);
  int rc = libusb_claim_interface(b->h, b->ifnum);
  if (rc == 0 && alt)
    rc = libusb_set_interface_alt_setting(b->h, b->ifnum, alt);
  if (rc != 0) {
    seterr(err, errcap, "USB device %s (%s): cannot claim interface %d: %s%s", id, where, b->ifnum,
           libusb_strerror(rc), rc == LIBUSB_ERROR_BUSY ? " (another program has it)" : "");
    return GT_ESYS;
  }
  b->claimed = 1;
  b->q.stride = b->mps;
  b->rx = malloc(USB_BATCH * b->mps);
  if (!b->rx) {
    seterr(err, errcap, "USB device %s (%s): out of memory", id, where);
    return GT_ENOMEM;
  }
  return GT_OK;
}

int gt_bridge_open_usb(uint16_t vid, uint16_t pid, unsigned nlines, gt_line_ops **lines, char *err,
                       size_t errcap) {
  *lines = NULL;
  bridge *b;
  int rc = bridge_new(0, vid, pid, nlines, &b, err, errcap);
  if (rc != GT_OK)
    return rc;
  const char *id = b->tag + 4;
  libusb_device *dev;
  rc = usb_find(b, vid, pid, id, &dev, err, errcap);
  char where[200];
  int alt = 0;
  if (rc == GT_OK) {
    snprintf(where, sizeof where, "bus %u address %u", libusb_get_bus_number(dev),
             libusb_get_device_address(dev));
    rc = usb_open_device(b, dev, id, where, &alt, err, errcap);
  }
  if (rc == GT_OK)
    rc = usb_claim(b, alt, id, where, err, errcap);
  if (rc != GT_OK) {
    usb_close(b);
    return rc;
  }
  b->ops.write = usb_write;
  b->ops.poll = usb_poll;
  b->ops.close = usb_close;
  *lines = &b->ops;
  return GT_OK;
}

/* ---- HID (hidapi) ---- */

/* hidapi's wide-character message in plain ASCII ("" if it has none). */
static void hid_why(hid_device *h, char *out, size_t cap) {
  const wchar_t *w = hid_error(h);
  size_t k = 0;
  /* the libusb backend of older hidapi answers with this placeholder */
  if (w && !wcsstr(w, L"not implemented"))
    for (; w[k] && k + 3 < cap; k++)
      out[k + 2] = w[k] > 0 && w[k] < 127 ? (char)w[k] : '?';
  if (k) {
    out[0] = ':';
    out[1] = ' ';
    out[k + 2] = 0;
  } else if (cap) {
    out[0] = 0;
  }
}

static int hid_fail(bridge *b, const char *what) {
  char why[160];
  hid_why(b->hid, why, sizeof why);
  snprintf(b->err, sizeof b->err, "%s: %s failed (unplugged?)%s", b->tag, what, why);
  return GT_ESTATE;
}

static int hidb_write(void *ctx, unsigned line, const uint8_t *bytes, size_t n) {
  bridge *b = ctx;
  if (check_line(b, line, bytes, n) < 0)
    return GT_EINVAL;
  size_t off = 0;
  while (off < n) {
    /* slot: report ID 0, then the report; it may take more of the same
     * channel's bytes until it is sent */
    if (b->q.count) {
      uint8_t *r = b->q.buf + (b->q.head + b->q.count - 1) * b->q.stride + 1;
      int t = gt_bridge_pack_hid(r, line, bytes + off, n - off);
      if (t < 0) /* cannot happen: line < nlines <= 255 */
        return check_line(b, GT_BRIDGE_CHAN_CONTROL, NULL, 0);
      b->st.bytes_out += (size_t)t;
      off += (size_t)t;
    }
    if (off < n && !outq_push(&b->q))
      return queue_full(b);
  }
  return GT_OK;
}

static int hid_flush(bridge *b) {
  while (b->q.count) {
    /* hid_write wants the report ID first: 0, the device has no others */
    if (hid_write(b->hid, b->q.buf + b->q.head * b->q.stride, b->q.stride) < 0)
      return hid_fail(b, "sending a report to the bridge");
    b->st.xfers_out++;
    outq_pop(&b->q, 1);
  }
  return GT_OK;
}

static int hidb_poll(void *ctx, int timeout_ms, gt_line_deliver_fn deliver, void *dctx) {
  bridge *b = ctx;
  int rc = hid_flush(b);
  if (rc < 0)
    return rc;
  counting c = {b, deliver, dctx};
  int chunks = 0;
  uint8_t r[GT_BRIDGE_HID_REPORT];
  /* wait for the first report, then take what else has arrived */
  int wait = timeout_ms > 0 ? timeout_ms : 0;
  for (unsigned k = 0; k < HID_DRAIN_MAX; k++, wait = 0) {
    int got = hid_read_timeout(b->hid, r, sizeof r, wait);
    if (got < 0)
      return hid_fail(b, "reading a report from the bridge");
    if (got == 0)
      break;
    const char *why = hid_check(r, (size_t)got, b->ops.nlines);
    if (why)
      return bad_input(b, why, 0, r, (size_t)got);
    b->st.xfers_in++;
    int d = hid_deliver(r, count_deliver, &c);
    if (d == 0)
      b->st.idle_in++;
    chunks += d;
  }
  return chunks;
}

static void hidb_close(void *ctx) {
  bridge *b = ctx;
  if (b->hid) {
    hid_flush(b);
    hid_close(b->hid);
  }
  hid_exit();
  bridge_free(b);
}

int gt_bridge_open_hid(uint16_t vid, uint16_t pid, unsigned nlines, gt_line_ops **lines, char *err,
                       size_t errcap) {
  *lines = NULL;
  bridge *b;
  int rc = bridge_new(1, vid, pid, nlines, &b, err, errcap);
  if (rc != GT_OK)
    return rc;
  const char *id = b->tag + 4;
  if (hid_init() != 0) {
    seterr(err, errcap, "cannot look for HID device %s: hidapi could not start", id);
    hidb_close(b);
    return GT_ESYS;
  }
  b->hid = hid_open(vid, pid, NULL);
  if (!b->hid) {
    /* absent, or present but not ours to open: enumerate to tell which */
    struct hid_device_info *list = hid_enumerate(vid, pid);
    if (list)
      seterr(err, errcap,
             "HID device %s found but cannot be opened: set its udev permission "
             "(docs/bridge.md), or another program has it",
             id);
    else
      seterr(err, errcap,
             "no HID device %s found: is the bridge plugged in and its udev permission set?", id);
    rc = list ? GT_ESYS : GT_EINVAL;
    hid_free_enumeration(list);
    hidb_close(b);
    return rc;
  }
  b->q.stride = 1 + GT_BRIDGE_HID_REPORT;
  b->ops.write = hidb_write;
  b->ops.poll = hidb_poll;
  b->ops.close = hidb_close;
  *lines = &b->ops;
  return GT_OK;
}

const gt_bridge_stats *gt_bridge_get_stats(const gt_line_ops *lines) {
  if (!lines || (lines->close != usb_close && lines->close != hidb_close))
    return NULL;
  return &((const bridge *)lines->ctx)->st;
}
