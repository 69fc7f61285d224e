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
 * The host line is a byte stream of its own inside that one (channel 6):
 * the node runs the responder side of the host-line protocol
 * (protocol/gt_hostlink.h) on it, exactly as it would on a UART, so the
 * backplane can hand those bytes to a pseudo-terminal or a serial port.
 *
 * Arguments: node RAM bytes, mailbox bytes, max depth, link mask (bit l set
 * when link l has a neighbour).
 */
#include "gt_arch.h"
#include "gt_config.h"
#include "gt_frame.h"
#include "gt_hostlink.h"
#include "gt_hostmsg.h"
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
/* The longest frame on the backplane: a packet frame carrying the largest
 * set-up record (host-line frames are far shorter: the backplane cuts
 * host-line bytes into chunks of GT_HOST_CHUNK_MAX). No buffer holds such
 * a frame whole: it is decoded into its inbox and encoded out in pieces. */
#define STREAM_FRAME_MAX (GT_FK_PACKET_HEADER + GT_RECORD_MAX)
/* The longest host message the node takes: the largest set-up record and its type byte, with room
 * to spare. */
#define HOST_MAX (GT_RECORD_MAX + 8u)
/* Retransmission timeout of the node's host-line fragments: a 70-byte
 * frame takes 6 ms at 115200 baud, so 50 ms is several round trips. */
#define HOST_RTO_MS 50u

typedef struct {
  uint8_t bytes[INBOX_BYTES];
  uint32_t used, count;
  /* where entry at_i starts (valid while at_i < count): the node peeks at
   * an entry and then removes the same one, so the second walk is saved */
  uint32_t at_i, at_off;
} inbox;

struct gt_port {
  uint32_t link_mask;
  gt_mailbox_acct out[GT_LINKS];
  inbox *in;
  uint8_t host_msg[HOST_MAX];            /* host message being received */
  uint8_t host_out[GT_PORT_HOST_TX_MAX]; /* node message being sent */
  gt_hl hl;
  uint32_t sessions_seen;
  uint32_t node_ram, mailbox_bytes;
  uint8_t max_depth;
  uint8_t changed;
  /* The frame being received is decoded byte by byte into where it
   * belongs: its header here, a packet's bytes straight into the free end
   * of its link's inbox (kept only if the frame turns out good), host-line
   * bytes into host_chunk. No frame buffer: 1.3 KB of the 128 KB saved. */
  gt_frame_rx rx;
  uint8_t rx_head[GT_FK_PACKET_HEADER];
  uint8_t *rx_body;         /* where the body goes (0: nowhere, the frame is bad) */
  inbox *rx_inbox;          /* the inbox rx_body points into, if it does */
  uint32_t rx_room, rx_len; /* room at rx_body; body bytes received */
  uint8_t host_chunk[GT_HOST_CHUNK_MAX];
  /* Frames go out through this buffer in pieces (gt_frame_encode_through):
   * a set-up record's 1.5 KB frame needs no buffer of its size. */
  uint8_t txbuf[GT_FRAME_THROUGH_MIN + 64u];
  uint32_t bad_frames;
};

static uint8_t node_arena[GT_STREAM_ARENA];
/* the dual-ported mailbox memory: separate from the board's 128 KB where
 * the platform has it apart (gt_arch.h) */
static inbox dpram[GT_LINKS] GT_ARCH_DPRAM;
static struct gt_port port;

static void copy(uint8_t *d, const uint8_t *s, uint32_t n) {
  while (n--)
    *d++ = *s++;
}

static void write_piece(void *ctx, const uint8_t *bytes, size_t n) {
  int *ok = ctx;
  if (gt_plat_write(bytes, (unsigned long)n) != (long)n)
    *ok = 0;
}

/* A frame of head || body (either may be empty). */
static int send_frame2(const uint8_t *head, uint32_t hn, const uint8_t *body, uint32_t bn) {
  int ok = 1;
  int len =
      gt_frame_encode_through(head, hn, body, bn, port.txbuf, sizeof port.txbuf, write_piece, &ok);
  if (len < 0)
    return len;
  return ok ? GT_OK : GT_EINVAL;
}

/* Entry i of an inbox: returns its offset. */
static uint32_t entry_at(inbox *b, unsigned i) {
  if (i == b->at_i && i < b->count)
    return b->at_off;
  uint32_t off = 0;
  for (unsigned k = 0; k < i; k++)
    off += ENTRY_HEADER + gt_get_u16(b->bytes + off);
  b->at_i = i;
  b->at_off = off;
  return off;
}

unsigned gt_port_rx_count(gt_port *p, int link) {
  return (p->link_mask >> link) & 1u ? p->in[link].count : 0;
}

unsigned gt_port_rx_ready(gt_port *p) {
  unsigned m = 0;
  for (int l = 0; l < GT_LINKS; l++)
    if (p->in[l].count)
      m |= 1u << l;
  return m & p->link_mask;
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
  uint8_t f[6];
  f[0] = (uint8_t)link;
  f[1] = GT_FK_RELEASE;
  f[2] = b->bytes[off + 2];
  f[3] = b->bytes[off + 3];
  gt_put_u16(f + 4, gt_get_u16(b->bytes + off));
  /* a packet arriving into this inbox sits above the entries: it moves down with them */
  uint32_t arriving =
      p->rx_inbox == b ? ENTRY_HEADER + (p->rx_len < p->rx_room ? p->rx_len : p->rx_room) : 0;
  copy(b->bytes + off, b->bytes + off + size, b->used + arriving - off - size);
  if (arriving)
    p->rx_body -= size;
  b->used -= size;
  b->count--;
  b->at_i = (uint32_t)-1; /* the entries after it moved */
  send_frame2(f, 6, 0, 0);
}

int gt_port_tx_room(gt_port *p, int link, unsigned cls, size_t len) {
  return (p->link_mask >> link) & 1u && gt_mb_can_admit(&p->out[link], cls, (unsigned)len);
}

int gt_port_tx(gt_port *p, int link, unsigned cls, const uint8_t *bytes, size_t len,
               uint32_t chain) {
  uint8_t in_res;
  if (!((p->link_mask >> link) & 1u) || len + GT_FK_PACKET_HEADER > STREAM_FRAME_MAX)
    return GT_EINVAL;
  if (gt_mb_admit(&p->out[link], cls, (unsigned)len, &in_res) != GT_OK)
    return GT_EFULL;
  uint8_t f[GT_FK_PACKET_HEADER];
  f[0] = (uint8_t)link;
  f[1] = GT_FK_PACKET;
  f[2] = (uint8_t)cls;
  f[3] = in_res;
  gt_put_u32(f + 4, chain);
  return send_frame2(f, GT_FK_PACKET_HEADER, bytes, (uint32_t)len);
}

unsigned gt_port_changed(gt_port *p) {
  unsigned c = p->changed;
  p->changed = 0;
  return c;
}

int gt_port_host_peek(gt_port *p, const uint8_t **msg) {
  int len = gt_hl_peek(&p->hl);
  if (len < 0)
    gt_hl_take(&p->hl); /* too long for the link layer: dropped */
  *msg = p->hl.rx;
  return len;
}

int gt_port_host_restarted(gt_port *p) {
  if (p->hl.sessions == p->sessions_seen)
    return 0;
  p->sessions_seen = p->hl.sessions;
  return 1;
}

void gt_port_host_done(gt_port *p) {
  gt_hl_take(&p->hl); /* acknowledges it: the host may send the next */
}

int gt_port_host_room(gt_port *p) {
  return gt_hl_can_send(&p->hl);
}

int gt_port_host_tx(gt_port *p, const uint8_t *msg, size_t len) {
  return gt_hl_send(&p->hl, msg, len, gt_plat_now_ms());
}

void gt_port_get_info(gt_port *p, gt_port_info *info) {
  info->node_ram = p->node_ram;
  info->mailbox_bytes = p->mailbox_bytes;
  info->link_mask = (uint8_t)p->link_mask;
  info->max_depth = p->max_depth;
  info->cpu = GT_ARCH_CPU;
}

unsigned gt_port_host_stats(gt_port *p, uint32_t *out, unsigned cap) {
  const gt_hl_stats *st = &p->hl.st;
  uint32_t v[GT_HL_STATS_FIELDS] = {st->frames_in,  st->bad_frames, st->bad_header, st->out_of_seq,
                                    st->duplicates, st->too_long,   st->frames_out, st->retransmits,
                                    st->bytes_in,   st->bytes_out};
  unsigned n = cap < GT_HL_STATS_FIELDS ? cap : GT_HL_STATS_FIELDS;
  for (unsigned i = 0; i < n; i++)
    out[i] = v[i];
  return n;
}

/* The link layer's output: host-line bytes, carried in a channel-6 frame. */
static void host_line_write(void *ctx, const uint8_t *bytes, size_t n) {
  (void)ctx;
  uint8_t f[2] = {GT_CHAN_HOST, GT_FK_HOST_BYTES};
  send_frame2(f, 2, bytes, (uint32_t)n);
}

/* Byte i of the frame being received (i = port.rx.n - 1). Bytes 0 and 1
 * (channel and kind) say where the body goes; anything that cannot be
 * right leaves rx_body 0, and the frame is counted bad at its end. */
static void frame_byte(uint32_t i, uint8_t byte) {
  if (i < GT_FK_PACKET_HEADER)
    port.rx_head[i] = byte;
  if (i == 1) {
    unsigned chan = port.rx_head[0], kind = byte;
    port.rx_body = 0;
    port.rx_inbox = 0;
    port.rx_len = 0;
    if (chan == GT_CHAN_HOST && kind == GT_FK_HOST_BYTES) {
      port.rx_body = port.host_chunk;
      port.rx_room = sizeof port.host_chunk;
    } else if (chan < GT_LINKS && ((port.link_mask >> chan) & 1u) && kind == GT_FK_PACKET) {
      inbox *b = &port.in[chan];
      if (b->used + ENTRY_HEADER < INBOX_BYTES) {
        port.rx_inbox = b;
        port.rx_body = b->bytes + b->used + ENTRY_HEADER;
        port.rx_room = INBOX_BYTES - b->used - ENTRY_HEADER;
      }
    }
  }
  uint32_t body_at = port.rx_inbox ? GT_FK_PACKET_HEADER : 2u;
  if (i >= body_at && port.rx_body) {
    if (port.rx_len < port.rx_room)
      port.rx_body[port.rx_len] = byte;
    port.rx_len++; /* past the room: refused at the end */
  }
}

/* A whole good frame from the backplane, its header in rx_head and its
 * body in place. Anything malformed is counted and dropped: the backplane
 * checks the same rules, so this means corruption. */
static void frame_end(uint32_t n) {
  const uint8_t *h = port.rx_head;
  inbox *b = port.rx_inbox;
  uint8_t *body = port.rx_body;
  uint32_t len = port.rx_len;
  port.rx_inbox = 0;
  port.rx_body = 0;
  port.rx_len = 0;
  unsigned chan = h[0], kind = h[1];
  if (n >= 2 && body == port.host_chunk && len <= sizeof port.host_chunk) {
    gt_hl_feed(&port.hl, body, len, gt_plat_now_ms());
    port.changed |= GT_PORT_ARRIVED;
  } else if (b && n > GT_FK_PACKET_HEADER && len <= port.rx_room) {
    uint8_t *e = body - ENTRY_HEADER;
    gt_put_u16(e, (uint16_t)len);
    e[2] = h[2];
    e[3] = h[3];
    copy(e + 4, h + 4, 4);
    b->used += ENTRY_HEADER + len;
    b->count++;
    port.changed |= GT_PORT_ARRIVED;
  } else if (n == 6 && chan < GT_LINKS && ((port.link_mask >> chan) & 1u) &&
             kind == GT_FK_RELEASE) {
    /* a release of room that is not in use is corruption too */
    if (gt_mb_release(&port.out[chan], h[2], gt_get_u16(h + 4), h[3]) != GT_OK) {
      port.bad_frames++;
      return;
    }
    port.changed |= (uint8_t)GT_PORT_ROOM(chan);
  } else {
    port.bad_frames++;
  }
}

/* Take in what has arrived, waiting up to timeout_ms (-1: until something
 * does). Returns < 0 when the input has closed (the backplane is gone). */
static int pump(long timeout_ms) {
  uint8_t buf[256];
  int r = gt_plat_poll_input(timeout_ms);
  while (r > 0) {
    long got = gt_plat_read(buf, sizeof buf);
    if (got <= 0)
      return -1;
    for (long i = 0; i < got; i++) {
      uint8_t byte;
      int ev = gt_frame_rx_byte(&port.rx, buf[i], &byte);
      if (ev == GT_FRAME_BYTE) {
        frame_byte(port.rx.n - 1u, byte);
      } else if (ev == GT_FRAME_END) {
        frame_end(port.rx.n);
      } else if (ev < 0) {
        port.rx_inbox = 0; /* what arrived of it is left where it lies, unused */
        port.rx_body = 0;
        port.rx_len = 0;
        port.bad_frames++;
      }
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
  /* more memory than the image has would be a budget the node cannot
   * keep: refused, not quietly cut to what there is */
  if (node_ram <= GT_IMAGE_RESERVE || node_ram > GT_NODE_RAM_DEFAULT ||
      mailbox > GT_MAILBOX_BYTES_DEFAULT || depth < 1 || depth > GT_MAX_DEPTH)
    return 2;
  uint32_t arena = node_ram - GT_IMAGE_RESERVE;
  port.node_ram = node_ram;
  port.mailbox_bytes = mailbox;
  port.max_depth = (uint8_t)depth;
  port.in = dpram;
  for (int l = 0; l < GT_LINKS; l++)
    dpram[l].at_i = (uint32_t)-1; /* nothing remembered yet */
  gt_hl_init(&port.hl, GT_HL_RESPONDER, port.host_msg, sizeof port.host_msg, port.host_out,
             sizeof port.host_out, HOST_RTO_MS, host_line_write, 0);
  gt_frame_rx_init(&port.rx);
  for (int l = 0; l < GT_LINKS; l++)
    if (gt_mb_init(&port.out[l], mailbox, gt_node_class_count(depth), 0,
                   GT_RAY_BYTES + GT_MAILBOX_SLOT_HEADER) != GT_OK)
      return 2;
  gt_node *node = gt_node_init(node_arena, arena, &port);
  if (!node)
    return 3;
  long timeout = 0;
  for (;;) {
    if (pump(timeout) < 0)
      return 0; /* the backplane closed our input: power off */
    gt_hl_poll(&port.hl, gt_plat_now_ms());
    int st = gt_node_step(node);
    /* idle, or every packet blocked on a neighbour: sleep until input,
     * or until a host-line fragment is due again */
    timeout =
        st == GT_STEP_IDLE || st == GT_STEP_BLOCKED ? gt_hl_timeout(&port.hl, gt_plat_now_ms()) : 0;
  }
}
