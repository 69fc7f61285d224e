"""The minimal 68000 image (every optional feature of firmware/gt_opt.h
out: build/m68k-min/gridtrace-node-min.elf) on the bench, under qemu-m68k
behind a pseudo-terminal, driven over its host line by the Python twin as
a host that does not look at IDENTIFY would drive it:

1. IDENTIFY says which features it lacks (the octree, cones, smooth
   patches), and a full image lacks none;
2. set-up from the host messages `gridtrace render` sent the simulator:
   the cone and the smooth patch are refused with ERROR GT_ENOTSUP naming
   the SURFACE message (never dropped in silence), the sphere and the flat
   polygon are stored, and the node goes on answering.

`make test` builds the image (make firmware) and has QEMU, so nothing here
is skipped there; elsewhere it is skipped, saying why.
"""

from __future__ import annotations

import pytest

import gtbench
import gtwire
from gtbench import hl

MISSING = gtbench.array_command_missing() or gtbench.qemu_missing()
if MISSING is None and not gtbench.M68K_MIN_ELF.exists():
    MISSING = f"{gtbench.M68K_MIN_ELF} is not built (make firmware)"
pytestmark = pytest.mark.skipif(MISSING is not None, reason=str(MISSING))

LACKS = hl.IDENTIFY_FLAGS_LACKS

# a sphere, a cone, a smooth patch (and the bench scene's flat floor polygon)
SCENE_NFF = gtbench.bench_scene("""\
s 0 0 0.5 0.5
c 1.2 0 0 0.3 1.2 0 1 0.1
pp 3
-1 -1 0.1 0 0 1
1 -1 0.1 0 0.1 1
0 1 0.1 0.1 0 1
""")

ANSWER = gtbench.ANSWER


@pytest.fixture(scope="module")
def array():
    srv = gtbench.ArrayServer(qemu=True, node_program=gtbench.M68K_MIN_ELF)
    yield srv
    srv.stop_checked()


@pytest.fixture
def line(array):
    ln = gtbench.NodeLine(array.ptys[0])
    yield ln
    ln.close()


def test_identify_says_what_it_lacks(array, line):
    i = line.identify()
    assert i.cpu == hl.CPU_M68000
    assert i.flags & LACKS == LACKS, f"flags 0x{i.flags:02x}"
    line.settle()


def test_full_image_lacks_nothing():
    srv = gtbench.ArrayServer(qemu=True)
    try:
        ln = gtbench.NodeLine(srv.ptys[0])
        try:
            assert ln.identify().flags & LACKS == 0
            ln.settle()
        finally:
            ln.close()
    finally:
        srv.stop()


def surface_kind(m: bytes) -> int:
    return m[1] & 0x3F  # the set-up record's kind (gtwire.SETUP_*)


def test_refuses_cone_and_patch(array, line, tmp_path):
    to_node, _ = gtbench.render_trace(tmp_path, SCENE_NFF)
    setup_end = next(k for k, m in enumerate(to_node) if m[0] == hl.H_SETUP_END)
    kinds = [surface_kind(m) for m in to_node[:setup_end] if m[0] == hl.H_SURFACE]
    assert sorted(kinds) == sorted([gtwire.SETUP_SPHERE, gtwire.SETUP_CONE, gtwire.SETUP_PATCH,
                                    gtwire.SETUP_POLYGON]), kinds

    refused = []
    for m in to_node[:setup_end]:
        if m[0] == hl.H_SURFACE and surface_kind(m) in (gtwire.SETUP_CONE, gtwire.SETUP_PATCH):
            e = hl.decode_error(line.request(m, hl.H_ERROR))
            assert (e.rejected, e.code) == (hl.H_SURFACE, hl.ENOTSUP), e
            refused.append(surface_kind(m))
        else:
            line.request(m, ANSWER.get(m[0]))
    assert sorted(refused) == [gtwire.SETUP_CONE, gtwire.SETUP_PATCH]
    line.settle()
    s = line.status()  # still answering, and the rest of the scene is there
    assert s.flags & hl.STATUS_FLAG_CONFIGURED and s.surfaces == 2, s
    assert s.last_error == hl.ENOTSUP, s
    assert not s.flags & (hl.STATUS_FLAG_BADLINK | hl.STATUS_FLAG_OVERFLOW), s
    assert line.link().host_rejects == 2
