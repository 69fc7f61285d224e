/*
 * gt_port.h - the only way the node firmware reaches the world: its
 * neighbour links (one-way mailboxes in and out), its host link and a
 * clock. A port (sim/gt_port_sim.c: the in-process simulator; later the
 * QEMU and board ports) implements these functions.
 */
#ifndef GT_PORT_H
#define GT_PORT_H

#include <stddef.h>
#include <stdint.h>

typedef struct gt_port gt_port;

/* Links: 0 = -x, 1 = +x, 2 = -y, 3 = +y, 4 = -z, 5 = +z. */
enum { GT_LINK_XM, GT_LINK_XP, GT_LINK_YM, GT_LINK_YP, GT_LINK_ZM, GT_LINK_ZP, GT_LINKS };

/* Incoming mailbox of a link: number of packets waiting. */
unsigned gt_port_rx_count(gt_port *p, int link);
/* Bit l set for every link whose incoming mailbox holds a packet (rx_count
 * > 0): the node looks at those only, and one call is cheaper than one per
 * link (on the 68000 a call costs about as much as the count itself). */
unsigned gt_port_rx_ready(gt_port *p);
/* Packet i (0 = oldest) of the incoming mailbox. chain is instrumentation
 * (how many processors the packet's ray chain has passed through) carried
 * beside the bytes by the simulator; a board port may return 0. */
int gt_port_rx_peek(gt_port *p, int link, unsigned i, const uint8_t **bytes, size_t *len,
                    uint32_t *chain);
void gt_port_rx_remove(gt_port *p, int link, unsigned i);

/* Outgoing mailbox of a link: 1 if a packet of class cls and len bytes
 * fits now; send it (GT_EFULL if it does not fit). */
int gt_port_tx_room(gt_port *p, int link, unsigned cls, size_t len);
int gt_port_tx(gt_port *p, int link, unsigned cls, const uint8_t *bytes, size_t len,
               uint32_t chain);

/* What happened since the last call (then clears it): GT_PORT_ROOM(l) if
 * room was released in the mailbox of outgoing link l, GT_PORT_ARRIVED if
 * anything arrived (a packet, host bytes); 0 if nothing. A node that found
 * every packet blocked need not look again until this says so, and only
 * room can unblock a packet. A port that cannot tell which returns
 * GT_PORT_CHANGED_ALL for any change. */
#define GT_PORT_ROOM(link) (1u << (link))
#define GT_PORT_ARRIVED (1u << GT_LINKS)
#define GT_PORT_CHANGED_ALL ((1u << (GT_LINKS + 1)) - 1u)
unsigned gt_port_changed(gt_port *p);

/* Host link. gt_port_host_peek: the message that has arrived (its length,
 * with *msg pointing at it in the port's own buffer, 0 if none, or
 * GT_ESHORT once for a message too long for the port, which is dropped).
 * It stays there, and the next one stays out, until gt_port_host_done: so
 * the node needs no copy, and a message it cannot finish yet (a surface
 * with no room on a link) simply waits. gt_port_host_room is 1 when a
 * message of up to GT_PORT_HOST_TX_MAX bytes can be sent now: a byte line
 * sends one message at a time, so the node replies only when it is. */
#define GT_PORT_HOST_TX_MAX 256u
int gt_port_host_peek(gt_port *p, const uint8_t **msg);
void gt_port_host_done(gt_port *p);
/* 1 once after the host opened a new session on the line (a host that was
 * restarted): the request being worked on is gone, and its answer with it. */
int gt_port_host_restarted(gt_port *p);
int gt_port_host_room(gt_port *p);
int gt_port_host_tx(gt_port *p, const uint8_t *msg, size_t len);

/* What the node reports in IDENTIFY about the board it runs on. */
typedef struct {
  uint32_t node_ram;      /* the board's memory budget, bytes */
  uint32_t mailbox_bytes; /* one-way link mailbox */
  uint8_t link_mask;      /* bit l set: link l has a neighbour */
  uint8_t cpu;            /* GT_CPU_* (gt_hostmsg.h) */
  uint8_t max_depth;      /* the recursion limit the link mailboxes are set up for */
} gt_port_info;
void gt_port_get_info(gt_port *p, gt_port_info *info);
/* Host-line counters (GT_HL_STATS_FIELDS of them, gt_hostlink.h); returns
 * how many were written: 0 where messages arrive whole (the simulator). */
unsigned gt_port_host_stats(gt_port *p, uint32_t *out, unsigned cap);

#endif
