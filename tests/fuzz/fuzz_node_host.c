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

static void check_reply(const uint8_t *m, int len) {
  FUZZ_CHECK(len > 0 && (size_t)len <= GT_PORT_HOST_TX_MAX);
  switch (m[0]) {
  case GT_H_STATUS:
    FUZZ_CHECK(len == 43);
    FUZZ_CHECK((m[29] & GT_STATUS_FLAG_INTERNAL) == 0);
    break;
  case GT_H_COUNTERS:
    FUZZ_CHECK(len >= 2 && m[1] == GT_CTR_COUNT && len == 2 + 4 * m[1]);
    break;
  case GT_H_LINK:
    FUZZ_CHECK(len >= 2 && m[1] == GT_LINK_FIELDS && len == 2 + 4 * m[1]);
    break;
  case GT_H_IDENTIFY:
    FUZZ_CHECK(len == GT_IDENTIFY_MSG_BYTES);
    FUZZ_CHECK(m[1] == 'G' && m[2] == 'T');
    break;
  case GT_H_ERROR:
    FUZZ_CHECK(len == 6);
    FUZZ_CHECK((int32_t)gt_get_u32(m + 2) < 0);
    break;
  case GT_H_PIXELS_END:
    FUZZ_CHECK(len == 1);
    break;
  case GT_H_PIXELS: {
    FUZZ_CHECK(len > (int)GT_PIXELS_HEADER);
    unsigned count = gt_get_u16(m + 5);
    FUZZ_CHECK(count >= 1 && count <= GT_PIXELS_PER_MSG);
    uint8_t rgb[3 * GT_PIXELS_PER_MSG];
    FUZZ_CHECK(gt_rle_decode(m + GT_PIXELS_HEADER, (size_t)len - GT_PIXELS_HEADER, rgb, count) ==
               GT_OK);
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
  uint8_t ident[GT_IDENTIFY_MSG_BYTES];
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
      replies[buf[0]]++;
      if (buf[0] == GT_H_IDENTIFY) {
        if (view[id].pending)
          view[id].pending--;
        memcpy(view[id].ident, buf, GT_IDENTIFY_MSG_BYTES);
      } else if (buf[0] == GT_H_ERROR && buf[1] == GT_H_CONFIG) {
        view[id].config_refused = 1;
      }
    }
  }
}

static void host_send(gt_array *arr, unsigned id, const uint8_t *m, size_t n) {
  FUZZ_CHECK(gt_array_host_send(arr, id, m, n) == GT_OK);
  if (n == 1 && (m[0] == GT_H_RESET || m[0] == GT_H_IDENTIFY_REQ))
    view[id].pending++;
}

/* Ask node id who it is and wait for the answer (and every one before
 * it): 1 when view[id].ident is the node as it is now. */
static int identify_now(gt_array *arr, unsigned id, unsigned nodes) {
  static const uint8_t req = GT_H_IDENTIFY_REQ;
  host_send(arr, id, &req, 1);
  for (int k = 0; k < 256 && view[id].pending; k++) {
    gt_array_run(arr, 4);
    drain(arr, nodes);
  }
  return view[id].pending == 0;
}

/* A CONFIG, with the node's identity looked at before and after: an
 * accepted one must show in IDENTIFY, a refused one must change nothing
 * (the node's memory is laid out for the configuration it has). */
static void send_config(gt_array *arr, unsigned id, unsigned nodes, const uint8_t *m, size_t n) {
  uint8_t before[GT_IDENTIFY_MSG_BYTES];
  int known = identify_now(arr, id, nodes);
  memcpy(before, view[id].ident, sizeof before);
  view[id].config_refused = 0;
  host_send(arr, id, m, n);
  if (!known || !identify_now(arr, id, nodes))
    return; /* the node is still busy with earlier messages */
  const uint8_t *after = view[id].ident;
  if (view[id].config_refused) /* configured flag, id, cell, dims */
    FUZZ_CHECK(memcmp(before + 18, after + 18, 9) == 0);
  else
    FUZZ_CHECK(n == GT_CONFIG_MSG_BYTES && after[18] == 1 && memcmp(after + 19, m + 1, 8) == 0);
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
    if (m[0] == GT_H_CONFIG)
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
    for (int t = 0x81; t <= 0x87; t++)
      fprintf(stderr, "%s0x%02x: %lu", t == 0x81 ? "replies " : ", ", t, replies[t]);
    fprintf(stderr, "\n");
  }
  memset(replies, 0, sizeof replies);
  return 0;
}
