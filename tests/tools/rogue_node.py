#!/usr/bin/env python3
"""A node process that breaks the backplane's rules, for
tests/integration/test_backplane_rules.sh: installed as `gridtrace-node`
beside a copy of the gridtrace tool, it is started once per node with the
real node's arguments (node RAM, mailbox bytes, max depth, link mask) and,
instead of running the firmware, does what $GT_ROGUE says on its first
wired link:

  release   a RELEASE of room that no packet holds
  overfill  ray-sized packets, never released, until the mailbox overflows
  nolink    a packet on a link that has no neighbour

then waits (reading stdin) to be killed. The backplane must name the node
and the broken rule; the render must fail without an image."""
import os
import struct
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.realpath(__file__)), "..", "..",
                                "protocol", "python"))
import gtframe  # noqa: E402

# the render kills every node once one has failed: a write into a closed
# pipe then is expected, not a finding
sys.excepthook = lambda t, v, tb: sys.exit(0 if t is BrokenPipeError else 1)
mask = int(sys.argv[4])
wired = [link for link in range(6) if mask >> link & 1]
out = sys.stdout.buffer
what = os.environ.get("GT_ROGUE", "release")
if what == "release" and wired:
    out.write(gtframe.encode(bytes([wired[0], gtframe.FK_RELEASE, 0, 0]) + struct.pack(">H", 20)))
elif what == "overfill" and wired:
    packet = bytes(20)
    header = bytes([wired[0], gtframe.FK_PACKET, 0, 0]) + struct.pack(">I", 0)
    for _ in range(4096 // 20 + 2):
        out.write(gtframe.encode(header + packet))
elif what == "nolink":
    free = [link for link in range(6) if not mask >> link & 1]
    header = bytes([free[0], gtframe.FK_PACKET, 0, 0]) + struct.pack(">I", 0)
    out.write(gtframe.encode(header + bytes(20)))
out.flush()
while sys.stdin.buffer.read(4096):
    pass
