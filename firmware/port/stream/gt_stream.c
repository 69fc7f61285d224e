/*
 * gt_stream.c - the node's port when it runs as its own process (natively,
 * or as a 68000 program under qemu-m68k): all its links and its host line
 * travel multiplexed over one input and one output byte stream, in frames
 * with a CRC (protocol/gt_frame.h). The backplane (sim/gt_procs.c) on the
 * other end carries packets between neighbours.
 *
 * Mailbox semantics stay those of the Calgary board: the 4 KB one-way
 * mailbox into a neighbour is accounted here, at the sender (a
 * gt_mailbox_acct mirror per outgoing link); the receiver reports each
 * packet it takes with a RELEASE frame, and the backplane passes that back
 * to the sender. Packets that have arrived wait in this process's copy of
 * the incoming mailboxes (the board's dual-ported memory, which is not part
 * of the node's 128 KB).
 *
 * Arguments: node RAM bytes, mailbox bytes, max depth, link mask (bit l set
 * when link l has a neighbour).
 */
#include "gt_config.h"
#include "gt_frame.h"
#include "gt_mailbox.h"
#include "gt_node.h"
#include "gt_pack.h"
#include "gt_plat.h"
#include "gt_port.h"
#include "gt_wire.h"

/* The node's memory: the budget less what the image itself takes. */
#define GT_STREAM_ARENA (GT_NODE_RAM_DEFAULT - GT_IMAGE_RESERVE)
/* Incoming mailboxes: room for a full mailbox with every entry's header. */
#define INBOX_BYTES (GT_MAILBOX_BYTES_DEFAULT + GT_MAILBOX_BYTES_DEFAULT / 2u)
#define ENTRY_HEADER 8u /* len u16, cls u8, in_res u8, chain u32 */
#define HOST_MAX (GT_FRAME_PAYLOAD_MAX - 2u)

typedef struct {
  uint8_t bytes[INBOX_BYTES];
  uint32_t used, count;
} inbox;

struct gt_port {
  uint32_t link_mask;
  gt_mailbox_acct out[GT_LINKS];
  inbox *in;
  uint8_t host_msg[HOST_MAX];
  uint32_t host_len;
  uint8_t host_full;
  uint8_t changed;
  uint8_t rxbuf[GT_FRAME_ENCODED_MAX(GT_FRAME_PAYLOAD_MAX)];
  uint8_t txbuf[GT_FRAME_ENCODED_MAX(GT_FRAME_PAYLOAD_MAX)];
  uint8_t payload[GT_FRAME_PAYLOAD_MAX];
  gt_frame_decoder dec;
  uint32_t bad_frames;
};

static uint8_t node_arena[GT_STREAM_ARENA];
/* the dual-ported mailbox memory: separate from the board's 128 KB, so the
 * 68000 link script places it apart and `make size` counts it apart */
#if defined(__m68k__)
static inbox dpram[GT_LINKS] __attribute__((section(".dpram")));
#else
static inbox dpram[GT_LINKS];
#endif
static struct gt_port port;

static void copy(uint8_t *d, const uint8_t *s, uint32_t n) {
  while (n--)
    *d++ = *s++;
}

static int send_frame(const uint8_t *payload, uint32_t n) {
  int len = gt_frame_encode(payload, n, port.txbuf, sizeof port.txbuf);
  if (len < 0)
    return len;
  return gt_plat_write(port.txbuf, (unsigned long)len) == len ? GT_OK : GT_EINVAL;
}

/* Entry i of an inbox: returns its offset. */
static uint32_t entry_at(const inbox *b, unsigned i) {
  uint32_t off = 0;
  while (i--)
    off += ENTRY_HEADER + gt_get_u16(b->bytes + off);
  return off;
}

unsigned gt_port_rx_count(gt_port *p, int link) {
  return (p->link_mask >> link) & 1u ? p->in[link].count : 0;
}

int gt_port_rx_peek(gt_port *p, int link, unsigned i, const uint8_t **bytes, size_t *len,
                    uint32_t *chain) {
  inbox *b = &p->in[link];
  if (i >= b->count)
    return GT_EINVAL;
  uint32_t off = entry_at(b, i);
  *len = gt_get_u16(b->bytes + off);
  *chain = gt_get_u32(b->bytes + off + 4);
  *bytes = b->bytes + off + ENTRY_HEADER;
  return GT_OK;
}

void gt_port_rx_remove(gt_port *p, int link, unsigned i) {
  inbox *b = &p->in[link];
  if (i >= b->count)
    return;
  uint32_t off = entry_at(b, i);
  uint32_t size = ENTRY_HEADER + gt_get_u16(b->bytes + off);
  uint8_t *f = p->payload;
  f[0] = (uint8_t)link;
  f[1] = GT_FK_RELEASE;
  f[2] = b->bytes[off + 2];
  f[3] = b->bytes[off + 3];
  gt_put_u16(f + 4, gt_get_u16(b->bytes + off));
  copy(b->bytes + off, b->bytes + off + size, b->used - off - size);
  b->used -= size;
  b->count--;
  send_frame(f, 6);
}

int gt_port_tx_room(gt_port *p, int link, unsigned cls, size_t len) {
  return (p->link_mask >> link) & 1u && gt_mb_can_admit(&p->out[link], cls, (unsigned)len);
}

int gt_port_tx(gt_port *p, int link, unsigned cls, const uint8_t *bytes, size_t len,
               uint32_t chain) {
  uint8_t in_res;
  if (!((p->link_mask >> link) & 1u) || len + GT_FK_PACKET_HEADER > GT_FRAME_PAYLOAD_MAX)
    return GT_EINVAL;
  if (gt_mb_admit(&p->out[link], cls, (unsigned)len, &in_res) != GT_OK)
    return GT_EFULL;
  uint8_t *f = p->payload;
  f[0] = (uint8_t)link;
  f[1] = GT_FK_PACKET;
  f[2] = (uint8_t)cls;
  f[3] = in_res;
  gt_put_u32(f + 4, chain);
  copy(f + GT_FK_PACKET_HEADER, bytes, (uint32_t)len);
  return send_frame(f, (uint32_t)len + GT_FK_PACKET_HEADER);
}

int gt_port_changed(gt_port *p) {
  int c = p->changed;
  p->changed = 0;
  return c;
}

int gt_port_host_rx(gt_port *p, uint8_t *buf, size_t cap) {
  if (!p->host_full)
    return 0;
  if (p->host_len > cap)
    return GT_ESHORT;
  copy(buf, p->host_msg, p->host_len);
  p->host_full = 0;
  uint8_t f[2] = {GT_CHAN_HOST, GT_FK_HOST_TAKEN};
  send_frame(f, 2);
  return (int)p->host_len;
}

int gt_port_host_tx(gt_port *p, const uint8_t *msg, size_t len) {
  if (len + 2 > GT_FRAME_PAYLOAD_MAX)
    return GT_EINVAL;
  p->payload[0] = GT_CHAN_HOST;
  p->payload[1] = GT_FK_HOST;
  copy(p->payload + 2, msg, (uint32_t)len);
  return send_frame(p->payload, (uint32_t)len + 2);
}

/* A whole frame from the backplane. Anything malformed is counted and
 * dropped: the backplane checks the same rules, so this means corruption. */
static void handle_frame(const uint8_t *f, int n) {
  if (n < 2) {
    port.bad_frames++;
    return;
  }
  unsigned chan = f[0], kind = f[1];
  if (chan == GT_CHAN_HOST && kind == GT_FK_HOST && !port.host_full && n - 2 <= (int)HOST_MAX) {
    copy(port.host_msg, f + 2, (uint32_t)(n - 2));
    port.host_len = (uint32_t)(n - 2);
    port.host_full = 1;
    return;
  }
  if (chan >= GT_LINKS || !((port.link_mask >> chan) & 1u)) {
    port.bad_frames++;
    return;
  }
  if (kind == GT_FK_PACKET && n > (int)GT_FK_PACKET_HEADER) {
    inbox *b = &port.in[chan];
    uint32_t len = (uint32_t)n - GT_FK_PACKET_HEADER;
    if (b->used + ENTRY_HEADER + len > INBOX_BYTES) {
      port.bad_frames++;
      return;
    }
    uint8_t *e = b->bytes + b->used;
    gt_put_u16(e, (uint16_t)len);
    e[2] = f[2];
    e[3] = f[3];
    copy(e + 4, f + 4, 4);
    copy(e + ENTRY_HEADER, f + GT_FK_PACKET_HEADER, len);
    b->used += ENTRY_HEADER + len;
    b->count++;
    port.changed = 1;
  } else if (kind == GT_FK_RELEASE && n == 6) {
    gt_mb_release(&port.out[chan], f[2], gt_get_u16(f + 4), f[3]);
    port.changed = 1;
  } else {
    port.bad_frames++;
  }
}

/* Take in what has arrived; with wait set, block until something has.
 * Returns < 0 when the input has closed (the backplane is gone). */
static int pump(int wait) {
  uint8_t buf[256];
  int r = gt_plat_poll_input(wait);
  while (r > 0) {
    long got = gt_plat_read(buf, sizeof buf);
    if (got <= 0)
      return -1;
    for (long i = 0; i < got; i++) {
      int n = gt_frame_feed(&port.dec, buf[i]);
      if (n > 0)
        handle_frame(port.dec.buf, n);
      else if (n < 0)
        port.bad_frames++;
    }
    r = gt_plat_poll_input(0);
  }
  return r;
}

static uint32_t parse_uint(const char *s) {
  uint32_t v = 0;
  while (s && *s >= '0' && *s <= '9')
    v = v * 10u + (uint32_t)(*s++ - '0');
  return v;
}

int main(int argc, char **argv) {
  if (argc != 5)
    return 2;
  uint32_t node_ram = parse_uint(argv[1]), mailbox = parse_uint(argv[2]);
  uint32_t depth = parse_uint(argv[3]);
  port.link_mask = parse_uint(argv[4]);
  if (node_ram <= GT_IMAGE_RESERVE || mailbox > GT_MAILBOX_BYTES_DEFAULT || depth < 1 ||
      depth > GT_MAX_DEPTH)
    return 2;
  uint32_t arena = node_ram - GT_IMAGE_RESERVE;
  if (arena > GT_STREAM_ARENA)
    arena = GT_STREAM_ARENA;
  port.in = dpram;
  gt_frame_decoder_init(&port.dec, port.rxbuf, sizeof port.rxbuf);
  for (int l = 0; l < GT_LINKS; l++)
    if (gt_mb_init(&port.out[l], mailbox, gt_node_class_count(depth), 0,
                   GT_RAY_BYTES + GT_MAILBOX_SLOT_HEADER) != GT_OK)
      return 2;
  gt_node *node = gt_node_init(node_arena, arena, &port);
  if (!node)
    return 3;
  int wait = 0;
  for (;;) {
    if (pump(wait) < 0)
      return 0; /* the backplane closed our input: power off */
    int st = gt_node_step(node);
    /* idle, or every packet blocked on a neighbour: sleep until input */
    wait = st == GT_STEP_IDLE || st == GT_STEP_BLOCKED;
  }
}
