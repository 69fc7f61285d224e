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
 * checked).
 */
#include <string.h>
#include "fuzz_util.h"
#include "gt_config.h"
#include "gt_hostmsg.h"
#include "gt_port.h"
#include "gt_rle.h"
#include "gt_sim.h"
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

static void drain(gt_sim *sim, unsigned nodes) {
  static uint8_t buf[MSG_MAX];
  for (unsigned id = 0; id < nodes; id++) {
    int len;
    while ((len = gt_sim_host_recv(sim, id, buf, sizeof buf)) != 0) {
      check_reply(buf, len);
      replies[buf[0]]++;
    }
  }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  fuzz_in in = {data, size};
  uint8_t flags = fuzz_u8(&in);
  gt_sim_config sc;
  memset(&sc, 0, sizeof sc);
  sc.transport = GT_TRANSPORT_SIM;
  sc.dims[0] = sc.dims[1] = flags & 1 ? 2 : 1;
  sc.dims[2] = 1;
  sc.node_ram = GT_NODE_RAM_DEFAULT;
  sc.mailbox_bytes = GT_MAILBOX_BYTES_DEFAULT;
  sc.max_depth = GT_MAX_DEPTH_DEFAULT;
  char err[256];
  gt_sim *sim = gt_sim_create(&sc, err, sizeof err);
  FUZZ_CHECK(sim != NULL);
  unsigned nodes = gt_sim_node_count(sim);
  while (in.n >= 2) {
    uint16_t h = fuzz_u16(&in);
    size_t n;
    const uint8_t *m = fuzz_bytes(&in, h & 0x3FFFu, &n);
    if (n == 0)
      continue; /* the host never sends an empty message */
    FUZZ_CHECK(gt_sim_host_send(sim, (h >> 14) % nodes, m, n) == GT_OK);
    gt_sim_run(sim, 4);
    drain(sim, nodes);
  }
  /* let a frame that was started run on, but not for ever: a fuzzed scene
   * may keep the array busy far longer than an input should take */
  for (int k = 0; k < 64 && gt_sim_run(sim, 64) != 0; k++)
    drain(sim, nodes);
  drain(sim, nodes);
  gt_sim_destroy(sim);
  /* FUZZ_DEBUG=1: what the nodes answered, for checking that seeds get far */
  if (getenv("FUZZ_DEBUG")) {
    for (int t = 0x81; t <= 0x87; t++)
      fprintf(stderr, "%s0x%02x: %lu", t == 0x81 ? "replies " : ", ", t, replies[t]);
    fprintf(stderr, "\n");
  }
  memset(replies, 0, sizeof replies);
  return 0;
}
