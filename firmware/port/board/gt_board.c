/*
 * gt_board.c - the node's port on a board with dual-ported mailboxes
 * (gt_board.h), and the board's main loop: apply the releases the
 * neighbours reported, one gt_node_step, tell the backplane it ended.
 *
 * Why a port of its own rather than the byte-stream port: the stream port
 * (firmware/port/stream) decodes frames, runs the host-line protocol and
 * copies every packet in and out of its frame buffers; a board whose
 * mailboxes are memory does none of that, and its cycle counts would
 * charge the clock for work the array does not do.
 */
#include <stddef.h>
#include "gt_board.h"
#include "gt_config.h"
#include "gt_hostmsg.h"
#include "gt_mailbox.h"
#include "gt_node.h"
#include "gt_pack.h"
#include "gt_port.h"
#include "gt_wire.h"

/* The arena of a 128 KB board, as the stream port and the simulator give it. */
#define BOARD_ARENA (GT_NODE_RAM_DEFAULT - GT_IMAGE_RESERVE)

struct gt_port {
  gt_board_dpram *mem;
  /* the incoming mailbox of each wired link, NULL where there is no
   * neighbour: one test per call, as a board's port would have it */
  gt_board_inbox *in[GT_LINKS];
  gt_mailbox_acct out[GT_LINKS]; /* the room of each mailbox this node fills */
};

static uint8_t node_arena[BOARD_ARENA] __attribute__((aligned(4)));
/* the board's dual-ported memory (section .dpram, board.ld): not part of
 * the 128 KB */
static gt_board_dpram dpram __attribute__((section(".dpram")));
static struct gt_port port;
/* The node's work counters, where the backplane reads them (it is told the
 * address at GT_BOARD_SVC_READY; kept here too for a debugger, and checked
 * by the backplane: 'used', or link-time optimisation drops a variable
 * nothing in the image reads). */
__attribute__((used)) const gt_node_work *gt_board_work;

const uint32_t gt_board_layout[GT_BOARD_L_COUNT] = {
    [GT_BOARD_L_SIZE] = sizeof(gt_board_dpram),
    [GT_BOARD_L_MAGIC] = offsetof(gt_board_dpram, magic),
    [GT_BOARD_L_NODE_RAM] = offsetof(gt_board_dpram, node_ram),
    [GT_BOARD_L_MAILBOX_BYTES] = offsetof(gt_board_dpram, mailbox_bytes),
    [GT_BOARD_L_MAX_DEPTH] = offsetof(gt_board_dpram, max_depth),
    [GT_BOARD_L_LINK_MASK] = offsetof(gt_board_dpram, link_mask),
    [GT_BOARD_L_CHANGED] = offsetof(gt_board_dpram, changed),
    [GT_BOARD_L_HOST_IN_LEN] = offsetof(gt_board_dpram, host_in_len),
    [GT_BOARD_L_HOST_OUT_LEN] = offsetof(gt_board_dpram, host_out_len),
    [GT_BOARD_L_HOST_BUSY] = offsetof(gt_board_dpram, host_busy),
    [GT_BOARD_L_REL_COUNT] = offsetof(gt_board_dpram, rel_count),
    [GT_BOARD_L_TX_COUNT] = offsetof(gt_board_dpram, tx_count),
    [GT_BOARD_L_TX_USED] = offsetof(gt_board_dpram, tx_used),
    [GT_BOARD_L_HOST_IN] = offsetof(gt_board_dpram, host_in),
    [GT_BOARD_L_HOST_OUT] = offsetof(gt_board_dpram, host_out),
    [GT_BOARD_L_REL] = offsetof(gt_board_dpram, rel),
    [GT_BOARD_L_TX] = offsetof(gt_board_dpram, tx),
    [GT_BOARD_L_IN] = offsetof(gt_board_dpram, in),
    [GT_BOARD_L_INBOX_SIZE] = sizeof(gt_board_inbox),
    [GT_BOARD_L_INBOX_E] = offsetof(gt_board_inbox, e),
    [GT_BOARD_L_INBOX_BYTES] = offsetof(gt_board_inbox, bytes),
    [GT_BOARD_L_ENTRY_SIZE] = sizeof(gt_board_entry),
    [GT_BOARD_L_RELEASE_SIZE] = sizeof(gt_board_release),
};

typedef char host_in_holds_a_record[GT_BOARD_HOST_IN_MAX >= GT_RECORD_MAX + 8u ? 1 : -1];
typedef char host_out_holds_an_answer[sizeof dpram.host_out >= GT_PORT_HOST_TX_MAX ? 1 : -1];
typedef char inbox_holds_a_mailbox[GT_BOARD_INBOX_BYTES >= GT_MAILBOX_BYTES_DEFAULT &&
                                           GT_BOARD_INBOX_ENTRIES * (GT_RET_BYTES + 2u) >=
                                               GT_MAILBOX_BYTES_DEFAULT
                                       ? 1
                                       : -1];

/* The backplane call. The backplane may write any DPRAM field while it
 * runs, hence "memory". */
static uint32_t board_call(uint32_t svc, uint32_t a, uint32_t b) {
  register uint32_t d0 __asm__("d0") = svc;
  register uint32_t d1 __asm__("d1") = a;
  register uint32_t d2 __asm__("d2") = b;
  __asm__ volatile(".short %c3" : "+d"(d0) : "d"(d1), "d"(d2), "i"(GT_BOARD_TRAP) : "memory", "cc");
  return d0;
}

static void fault(uint32_t why) {
  for (;;) /* the backplane stops the board here */
    board_call(GT_BOARD_SVC_FAULT, why, 0);
}

static gt_board_inbox *inbox(gt_port *p, int link) {
  return (unsigned)link < GT_LINKS ? p->in[link] : 0;
}

static int wired(const gt_port *p, int link) {
  return (unsigned)link < GT_LINKS && p->in[link];
}

unsigned gt_port_rx_count(gt_port *p, int link) {
  const gt_board_inbox *b = inbox(p, link);
  return b ? b->count : 0;
}

unsigned gt_port_rx_ready(gt_port *p) {
  unsigned m = 0;
  for (int l = 0; l < GT_LINKS; l++)
    if (p->in[l] && p->in[l]->count)
      m |= 1u << l;
  return m;
}

int gt_port_rx_peek(gt_port *p, int link, unsigned i, const uint8_t **bytes, size_t *len,
                    uint32_t *chain) {
  const gt_board_inbox *b = inbox(p, link);
  if (!b || i >= b->count)
    return GT_EINVAL;
  *bytes = b->bytes + b->e[i].off;
  *len = b->e[i].len;
  *chain = b->e[i].chain;
  return GT_OK;
}

/* The slot is the mailbox hardware's to free: the backplane closes the
 * gap in the order and reports the room to the sender when this step
 * ends. */
void gt_port_rx_remove(gt_port *p, int link, unsigned i) {
  const gt_board_inbox *b = inbox(p, link);
  if (b && i < b->count)
    board_call(GT_BOARD_SVC_REMOVE, (uint32_t)link, i);
}

int gt_port_tx_room(gt_port *p, int link, unsigned cls, size_t len) {
  return wired(p, link) && gt_mb_can_admit(&p->out[link], cls, (unsigned)len);
}

/* The packet is copied into the outgoing area by the CPU (on the board,
 * into the neighbour's mailbox): this copy is the packet's cost to the
 * sender. */
int gt_port_tx(gt_port *p, int link, unsigned cls, const uint8_t *bytes, size_t len,
               uint32_t chain) {
  gt_board_dpram *m = p->mem;
  uint8_t in_res;
  if (!wired(p, link) || len > 0xFFFFu)
    return GT_EINVAL;
  uint32_t need = GT_BOARD_TX_HEADER + (((uint32_t)len + 1u) & ~1u);
  if (m->tx_used + need > GT_BOARD_TX_BYTES)
    fault(GT_BOARD_FAULT_TX_FULL);
  if (gt_mb_admit(&p->out[link], cls, (unsigned)len, &in_res) != GT_OK)
    return GT_EFULL;
  uint8_t *e = m->tx + m->tx_used;
  e[0] = (uint8_t)link;
  e[1] = (uint8_t)cls;
  e[2] = in_res;
  e[3] = 0;
  gt_put_u16(e + 4, (uint16_t)len);
  gt_put_u16(e + 6, 0);
  gt_put_u32(e + 8, chain);
  uint8_t *d = e + GT_BOARD_TX_HEADER;
  for (size_t k = 0; k < len; k++)
    d[k] = bytes[k];
  m->tx_used += need;
  m->tx_count++;
  return GT_OK;
}

unsigned gt_port_changed(gt_port *p) {
  /* the backplane sets GT_PORT_ARRIVED and GT_PORT_ROOM(link) bits */
  unsigned c = (unsigned)p->mem->changed & GT_PORT_CHANGED_ALL;
  p->mem->changed = 0;
  return c;
}

int gt_port_host_peek(gt_port *p, const uint8_t **msg) {
  *msg = p->mem->host_in;
  return (int)p->mem->host_in_len;
}

void gt_port_host_done(gt_port *p) {
  p->mem->host_in_len = 0;
}

int gt_port_host_restarted(gt_port *p) {
  (void)p;
  return 0; /* the backplane's host line has one session */
}

int gt_port_host_room(gt_port *p) {
  return !p->mem->host_busy && p->mem->host_out_len == 0;
}

int gt_port_host_tx(gt_port *p, const uint8_t *msg, size_t len) {
  gt_board_dpram *m = p->mem;
  if (len > sizeof m->host_out)
    return GT_EINVAL;
  if (!gt_port_host_room(p))
    return GT_EFULL;
  for (size_t k = 0; k < len; k++)
    m->host_out[k] = msg[k];
  m->host_out_len = (uint32_t)len;
  return GT_OK;
}

void gt_port_get_info(gt_port *p, gt_port_info *info) {
  info->node_ram = p->mem->node_ram;
  info->mailbox_bytes = p->mem->mailbox_bytes;
  info->link_mask = (uint8_t)p->mem->link_mask;
  info->max_depth = (uint8_t)p->mem->max_depth;
  info->cpu = GT_CPU_M68000;
}

unsigned gt_port_host_stats(gt_port *p, uint32_t *out, unsigned cap) {
  (void)p;
  (void)out;
  (void)cap;
  return 0; /* messages arrive whole: no line protocol to count */
}

/* Room the neighbours released since the last step. */
static void apply_releases(gt_port *p) {
  gt_board_dpram *m = p->mem;
  for (uint32_t k = 0; k < m->rel_count; k++) {
    const gt_board_release *r = &m->rel[k];
    if (r->link >= GT_LINKS || gt_mb_release(&p->out[r->link], r->cls, r->len, r->in_res) != GT_OK)
      fault(GT_BOARD_FAULT_RELEASE);
  }
  m->rel_count = 0;
}

int main(void) {
  gt_board_dpram *m = &dpram;
  port.mem = m;
  board_call(GT_BOARD_SVC_BOOT, (uint32_t)m, 0);
  if (m->magic != GT_BOARD_MAGIC || m->node_ram <= GT_IMAGE_RESERVE ||
      m->node_ram > GT_NODE_RAM_DEFAULT || m->mailbox_bytes > GT_MAILBOX_BYTES_DEFAULT ||
      m->max_depth < 1 || m->max_depth > GT_MAX_DEPTH)
    fault(GT_BOARD_FAULT_CONFIG);
  for (int l = 0; l < GT_LINKS; l++)
    port.in[l] = m->link_mask >> l & 1u ? &m->in[l] : 0;
  for (int l = 0; l < GT_LINKS; l++)
    if (gt_mb_init(&port.out[l], m->mailbox_bytes, gt_node_class_count(m->max_depth), 0,
                   GT_RAY_BYTES + GT_MAILBOX_SLOT_HEADER) != GT_OK)
      fault(GT_BOARD_FAULT_CONFIG);
  gt_node *node = gt_node_init(node_arena, m->node_ram - GT_IMAGE_RESERVE, &port);
  if (!node)
    fault(GT_BOARD_FAULT_INIT);
  gt_board_work = gt_node_work_of(node);
  board_call(GT_BOARD_SVC_READY, (uint32_t)gt_board_work, (uint32_t)gt_board_layout);
  for (;;) {
    apply_releases(&port);
    board_call(GT_BOARD_SVC_STEP, (uint32_t)gt_node_step(node), 0);
  }
}
