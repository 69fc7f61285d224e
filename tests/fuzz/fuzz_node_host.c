/*
 * fuzz_node_host.c - the node firmware's handling of host messages
 * (firmware/gt_node.c: handle_host and all it leads to: CONFIG, the
 * set-up records, SETUP_END, START and the frame it starts, STATUS,
 * COUNTERS, PIXELS_REQ, RESET, IDENTIFY_REQ, LINK_REQ), driven through the
 * in-process simulator as the host drives it.
 *
 * Input: one flags byte (bit 0: a 2x2 array, else 1x1), then messages,
 * each a u16 big-endian header and that many bytes: bits 15-14 pick the
 * node (of a 2x2 array), bits 13-0 the length. A trace of a real render
 * (gridtrace --trace-host: u16 length + bytes) is such an input once the
 * flags byte is put in front; tests/fuzz/make_seeds.py does that. After
 * each message the array runs a few rounds; at the end it runs until idle
 * or a bounded number of rounds. Every reply a node sends must be a
 * message the host knows, of its exact length, and no STATUS may report
 * an internal error (a packet that could not be sent after its room was
 * checked). Around each CONFIG the harness asks IDENTIFY: an accepted
 * CONFIG must show there, a refused one must leave the node as it was.
 */
#include <string.h>
#include "fuzz_util.h"
#include "gt_config.h"
#include "gt_hostmsg.h"
#include "gt_port.h"
#include "gt_rle.h"
#include "gt_array_open.h"
#include "gt_wire.h"

#define MSG_MAX 4096

/* Every reply must decode as the message its type says (the codec checks
 * its exact length and fields). */
static void check_reply(const uint8_t *m, int len) {
  FUZZ_CHECK(len > 0 && (size_t)len <= GT_PORT_HOST_TX_MAX);
  size_t n = (size_t)len;
  switch (gt_hm_type(m, n)) {
  case GT_H_STATUS: {
    gt_hm_status s;
    FUZZ_CHECK(gt_hm_status_decode(m, n, &s) == GT_OK);
    FUZZ_CHECK((s.flags & GT_STATUS_FLAG_INTERNAL) == 0);
    break;
  }
  case GT_H_COUNTERS: {
    gt_hm_counters c;
    FUZZ_CHECK(gt_hm_counters_decode(m, n, &c) == GT_OK);
    break;
  }
  case GT_H_LINK: {
    gt_hm_link l;
    FUZZ_CHECK(gt_hm_link_decode(m, n, &l) == GT_OK);
    break;
  }
  case GT_H_IDENTIFY: {
    gt_hm_identify i;
    FUZZ_CHECK(gt_hm_identify_decode(m, n, &i) == GT_OK);
    break;
  }
  case GT_H_ERROR: {
    gt_hm_error e;
    FUZZ_CHECK(gt_hm_error_decode(m, n, &e) == GT_OK); /* the code is negative */
    break;
  }
  case GT_H_PIXELS_END:
    FUZZ_CHECK(gt_hm_pixels_end_decode(m, n) == GT_OK);
    break;
  case GT_H_PIXELS: {
    gt_hm_pixels p; /* count 1..64 and exactly count coded pixels */
    FUZZ_CHECK(gt_hm_pixels_decode(m, n, &p) == GT_OK);
    break;
  }
  default:
    FUZZ_CHECK(!"a reply of an unknown type");
  }
}

static unsigned long replies[256]; /* by type, for FUZZ_DEBUG */

/* What the harness knows of each node: IDENTIFY answers still to come
 * (RESET and IDENTIFY_REQ each bring one), the newest IDENTIFY, and
 * whether a CONFIG was refused. */
typedef struct {
  unsigned pending;
  gt_hm_identify ident;
  int config_refused;
} node_view;
#define MAX_NODES 4
static node_view view[MAX_NODES];

static void drain(gt_array *arr, unsigned nodes) {
  static uint8_t buf[MSG_MAX];
  for (unsigned id = 0; id < nodes; id++) {
    int len;
    while ((len = gt_array_host_recv(arr, id, buf, sizeof buf)) != 0) {
      check_reply(buf, len);
      int type = gt_hm_type(buf, (size_t)len);
      gt_hm_error e;
      replies[type]++;
      if (type == GT_H_IDENTIFY) {
        if (view[id].pending)
          view[id].pending--;
        FUZZ_CHECK(gt_hm_identify_decode(buf, (size_t)len, &view[id].ident) == GT_OK);
      } else if (type == GT_H_ERROR && gt_hm_error_decode(buf, (size_t)len, &e) == GT_OK &&
                 e.rejected == GT_H_CONFIG) {
        view[id].config_refused = 1;
      }
    }
  }
}

static void host_send(gt_array *arr, unsigned id, const uint8_t *m, size_t n) {
  uint8_t req;
  FUZZ_CHECK(gt_array_host_send(arr, id, m, n) == GT_OK);
  if (gt_hm_request_decode(m, n, &req) == GT_OK && (req == GT_H_RESET || req == GT_H_IDENTIFY_REQ))
    view[id].pending++;
}

/* Ask node id who it is and wait for the answer (and every one before
 * it): 1 when view[id].ident is the node as it is now. */
static int identify_now(gt_array *arr, unsigned id, unsigned nodes) {
  uint8_t req[GT_HM_REQUEST_BYTES];
  FUZZ_CHECK(gt_hm_request_encode(GT_H_IDENTIFY_REQ, req, sizeof req) == GT_HM_REQUEST_BYTES);
  host_send(arr, id, req, sizeof req);
  for (int k = 0; k < 256 && view[id].pending; k++) {
    gt_array_run(arr, 4);
    drain(arr, nodes);
  }
  return view[id].pending == 0;
}

/* A CONFIG, with the node's identity looked at before and after: an
 * accepted one must show in IDENTIFY, a refused one must change nothing
 * (the node's memory is laid out for the configuration it has). */
/* The identity a configuration gives a node: configured flag, id, cell
 * and dims (what IDENTIFY reports of it). */
static int same_place(const gt_hm_identify *a, unsigned flags, unsigned node_id,
                      const uint8_t cell[3], const uint8_t dims[3]) {
  return a->flags == flags && a->id == node_id && memcmp(a->cell, cell, 3) == 0 &&
         memcmp(a->dims, dims, 3) == 0;
}

static void send_config(gt_array *arr, unsigned id, unsigned nodes, const uint8_t *m, size_t n) {
  int known = identify_now(arr, id, nodes);
  gt_hm_identify before = view[id].ident;
  gt_hm_config cfg;
  view[id].config_refused = 0;
  host_send(arr, id, m, n);
  if (!known || !identify_now(arr, id, nodes))
    return; /* the node is still busy with earlier messages */
  const gt_hm_identify *after = &view[id].ident;
  if (view[id].config_refused)
    FUZZ_CHECK(same_place(after, before.flags, before.id, before.cell, before.dims));
  else
    FUZZ_CHECK(gt_hm_config_decode(m, n, &cfg) == GT_OK &&
               same_place(after, GT_IDENTIFY_FLAG_CONFIGURED, cfg.id, cfg.cell, cfg.dims));
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  fuzz_in in = {data, size};
  uint8_t flags = fuzz_u8(&in);
  gt_array_config ac;
  memset(&ac, 0, sizeof ac);
  ac.transport = GT_TRANSPORT_SIM;
  ac.dims[0] = ac.dims[1] = flags & 1 ? 2 : 1;
  ac.dims[2] = 1;
  ac.node_ram = GT_NODE_RAM_DEFAULT;
  ac.mailbox_bytes = GT_MAILBOX_BYTES_DEFAULT;
  ac.max_depth = GT_MAX_DEPTH_DEFAULT;
  char err[256];
  gt_array *arr;
  FUZZ_CHECK(gt_array_open(&ac, &arr, err, sizeof err) == GT_OK);
  unsigned nodes = gt_array_node_count(arr);
  FUZZ_CHECK(nodes <= MAX_NODES);
  memset(view, 0, sizeof view);
  while (in.n >= 2) {
    uint16_t h = fuzz_u16(&in);
    size_t n;
    const uint8_t *m = fuzz_bytes(&in, h & 0x3FFFu, &n);
    if (n == 0)
      continue; /* the host never sends an empty message */
    unsigned id = (h >> 14) % nodes;
    if (gt_hm_type(m, n) == GT_H_CONFIG)
      send_config(arr, id, nodes, m, n);
    else
      host_send(arr, id, m, n);
    gt_array_run(arr, 4);
    drain(arr, nodes);
  }
  /* let a frame that was started run on, but not for ever: a fuzzed scene
   * may keep the array busy far longer than an input should take */
  for (int k = 0; k < 64 && gt_array_run(arr, 64) != 0; k++)
    drain(arr, nodes);
  drain(arr, nodes);
  gt_array_destroy(arr);
  /* FUZZ_DEBUG=1: what the nodes answered, for checking that seeds get far */
  if (getenv("FUZZ_DEBUG")) {
    for (int t = GT_H_STATUS; t <= GT_H_LINK; t++)
      fprintf(stderr, "%s0x%02x: %lu", t == GT_H_STATUS ? "replies " : ", ", t, replies[t]);
    fprintf(stderr, "\n");
  }
  memset(replies, 0, sizeof replies);
  return 0;
}
