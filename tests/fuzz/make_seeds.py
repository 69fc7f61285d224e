#!/usr/bin/env python3
"""make_seeds.py - (re)build the seed corpus of every fuzz harness in
tests/fuzz/corpus/NAME/ from the project's own data: the protocol test
vectors (protocol/vectors/), the Python twins of the codecs
(protocol/python/), host-message traces of real renders (gridtrace
--trace-host), and the scene files of the loader tests.

    python3 tests/fuzz/make_seeds.py [NAME...]    (from the top of the tree)

Regression inputs (tests/fuzz/crashes/) are never touched. The seeds are
small on purpose: libFuzzer mutates from them, so tens of short inputs
that reach every branch do more than a few big ones.
"""
import dataclasses
import os
import shutil
import struct
import subprocess
import sys
import tempfile

TOP = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
sys.path.insert(0, os.path.join(TOP, "protocol", "python"))
import gtframe  # noqa: E402
import gthostlink as hl  # noqa: E402

CORPUS = os.path.join(TOP, "tests", "fuzz", "corpus")


def vectors(group):
    """(kind, name, {key: value}) for each line of protocol/vectors/GROUP.hex"""
    with open(os.path.join(TOP, "protocol", "vectors", group + ".hex")) as f:
        for line in f:
            if not line.strip() or line.startswith("#"):
                continue
            words = line.split()
            kv = dict(w.split("=", 1) for w in words[2:] if "=" in w)
            yield words[0], words[1], kv


def unhex(s):
    return bytes.fromhex(s.replace("_", ""))


def fresh(name):
    d = os.path.join(CORPUS, name)
    if os.path.isdir(d):
        shutil.rmtree(d)
    os.makedirs(d)
    return d


def put(d, name, data):
    with open(os.path.join(d, name), "wb") as f:
        f.write(data)


def seeds_wire():
    d = fresh("wire")
    for group, limit in (("ray", 99), ("return", 99), ("setup", 99), ("type", 99),
                         ("invalid", 24)):
        for i, (kind, name, kv) in enumerate(vectors(group)):
            if i < limit and "hex" in kv:
                put(d, "%s_%s" % (group, name), unhex(kv["hex"]))


def seeds_pack():
    # the same packets and records: the node's packing layer reads them too
    d = fresh("pack")
    for group in ("ray", "return", "setup"):
        for kind, name, kv in vectors(group):
            if "hex" in kv:
                put(d, "%s_%s" % (group, name), unhex(kv["hex"]))


def seeds_frame():
    # byte 0 picks the decoder's buffer: < 128 the largest, < 192 the host
    # link's, else a small one; the rest is fed byte by byte
    d = fresh("frame")
    frames = [unhex(kv["hex"]) for k, _, kv in vectors("hostlink") if k in ("data", "ack")]
    put(d, "hostlink_frames", b"\x00" + b"".join(frames))
    put(d, "hostlink_frames_hl_cap", b"\x80" + b"".join(frames))
    put(d, "hostlink_frames_small_cap", b"\xd0" + b"".join(frames))
    for i, f in enumerate(frames[:6]):
        put(d, "frame_%d" % i, b"\x00" + f)
    put(d, "long_payload_2048", b"\x00" + gtframe.encode(bytes(range(256)) * 8))
    put(d, "runs_of_254", b"\x00" + gtframe.encode(b"\x01" * 600 + b"\x00" + b"\x02" * 300))
    put(d, "garbage_then_frame", b"\x00\x00\x07\x07\x07\x00" + frames[0])
    put(d, "bad_crc", b"\x00" + frames[0][:-3] + b"\x55\x55\x00")


def seeds_rle():
    d = fresh("rle")
    for kind, name, kv in vectors("hostlink"):
        if kind == "rle":
            put(d, name, struct.pack(">H", int(kv["count"])) + unhex(kv.get("hex", "")))


# hostlink harness script ops (tests/fuzz/fuzz_hostlink.c)
def hl_feed(b):
    out = b""
    for i in range(0, len(b), 255):
        c = b[i:i + 255]
        out += bytes([0, len(c)]) + c
    return out


HL_TAKE, HL_POLL = b"\x04", b"\x07"


def hl_send(msg):
    msg = msg[: 2 * 255] + (b"\x00" if len(msg) & 1 else b"")
    return bytes([5, len(msg) // 2]) + msg


def seeds_hostlink():
    d = fresh("hostlink")
    # mode 1: one end fed the receive vectors; state=1 first needs the
    # session the vector assumes (a SYN fragment of message 08, taken)
    n = 0
    for kind, name, kv in vectors("hostlink"):
        if kind != "rx" or n >= 30:
            continue
        role = int(kv["role"])
        nonce = int(kv["nonce"])
        script = bytes([role << 1, 1]) + b"\x00\x00"
        if role == 0:
            script += bytes([6]) + struct.pack(">H", nonce)
        if kv.get("state") == "1":
            expect = int(kv.get("expect", "1"))
            # an initiator has a session once the node's SYN reply came; the
            # vectors' session carried STATUS_REQ, the one-byte message 08
            syn = gtframe.encode(hl.data_payload(hl.F_SYN | 1, expect - 1, req(hl.H_STATUS_REQ),
                                                 nonce))
            script += hl_feed(syn) + HL_TAKE
        status = hl.encode_status(hl.Status(*[0] * 12))
        script += hl_feed(unhex(kv["hex"])) + HL_TAKE + hl_send(status) + HL_POLL
        put(d, "rx_" + name, script)
        n += 1
    # mode 2: two ends over a lossy line; deliver ops take one fate byte
    # per frame (0 lost, 1 and 2 pass, 3 twice)
    put(d, "pair_request_reply",
        b"\x01\x00\x00\x12\x34" + b"\x00\x00\x08" + b"\x02\x01" + b"\x05" + b"\x03\x01" +
        b"\x01\x2a" + bytes(range(1, 44)) + b"\x03\x01" + b"\x02\x01" + b"\x05")
    put(d, "pair_lossy",
        b"\x01\x00\x00\xbe\xef" + b"\x00\x90" + bytes(range(145)) + b"\x02\x00\x04" +
        b"\x02\x03\x01\x03" + b"\x03\x01\x00\x01" + b"\x05\x04\x02\x01\x01\x01\x05")
    put(d, "pair_wrap", b"\x01\xff\xff\x00\x01" + (b"\x00\x00\x09\x02\x01\x05\x03\x01") * 20)


def trace_msgs(path):
    """The messages of a --trace-host file: u16 big-endian length + bytes each."""
    with open(path, "rb") as f:
        d = f.read()
    out, i = [], 0
    while i + 2 <= len(d):
        n = struct.unpack(">H", d[i:i + 2])[0]
        out.append(d[i + 2:i + 2 + n])
        i += 2 + n
    return out


def render_trace(scene, array, size, extra=()):
    """Render scene with build/gridtrace and return its host trace directory."""
    tmp = tempfile.mkdtemp(prefix="gtseeds-")
    subprocess.run([os.path.join(TOP, "build", "gridtrace"), "render", scene, "-o",
                    os.path.join(tmp, "out.png"), "--array", array, "--size", size,
                    "--trace-host", tmp, "--quiet"] + list(extra), check=True, cwd=TOP)
    return tmp


def req(t):
    return hl.encode_request(t)


def squeeze(msgs):
    """Drop the third and later of a run of equal one-byte requests (the
    status waves of frame-end detection): the fuzzer gains nothing from them."""
    out = []
    for m in msgs:
        if len(m) == hl.REQUEST_BYTES and len(out) >= 2 and out[-1] == m and out[-2] == m:
            continue
        out.append(m)
    return out


def node_host_input(streams):
    """fuzz_node_host input: flags byte, then u16 header (bits 15-14 node,
    13-0 length) + bytes; the nodes' streams interleaved in turn."""
    out = bytearray([1 if len(streams) > 1 else 0])
    streams = [list(s) for s in streams]
    while any(streams):
        for node, s in enumerate(streams):
            if s:
                m = s.pop(0)
                out += struct.pack(">H", node << 14 | len(m)) + m
    return bytes(out)


def seeds_node_host():
    d = fresh("node_host")
    scenes = [("demo", "scenes/demo.nff"), ("cones", "tests/nff_good/cones.nff"),
              ("features", "tests/nff_good/features.nff")]
    for name, scene in scenes:
        t = render_trace(scene, "1x1", "16x16")
        msgs = squeeze(trace_msgs(os.path.join(t, "node-0.to")))
        shutil.rmtree(t)
        put(d, "render_%s_1x1" % name, node_host_input([msgs]))
        # up to the end of set-up, and then a RESET and the frame again
        end = next(i for i, m in enumerate(msgs) if m == req(hl.H_SETUP_END))
        put(d, "setup_%s_1x1" % name, node_host_input([msgs[:end + 1]]))
        if name == "demo":
            put(d, "reset_mid_setup",
                node_host_input([msgs[:end // 2] + [req(hl.H_RESET)] + msgs]))
            put(d, "no_config", node_host_input([msgs[2:]]))
            put(d, "start_twice", node_host_input([msgs[:end + 2] + [
                req(hl.H_START), req(hl.H_STATUS_REQ), req(hl.H_PIXELS_REQ)]]))
    t = render_trace("scenes/demo.nff", "2x2", "16x16")
    streams = [squeeze(trace_msgs(os.path.join(t, "node-%d.to" % i))) for i in range(4)]
    shutil.rmtree(t)
    put(d, "render_demo_2x2", node_host_input(streams))
    for name, t in (("identify", hl.H_IDENTIFY_REQ), ("link", hl.H_LINK_REQ),
                    ("counters", hl.H_COUNTERS_REQ), ("status", hl.H_STATUS_REQ),
                    ("pixels_unconfigured", hl.H_PIXELS_REQ), ("reset", hl.H_RESET)):
        put(d, "one_" + name, node_host_input([[req(t)]]))


def host_replies_scene():
    """The scene embedded in fuzz_host_replies.c (its C string literals)."""
    with open(os.path.join(TOP, "tests", "fuzz", "fuzz_host_replies.c")) as f:
        src = f.read()
    body = src.split("scene_nff[] =", 1)[1].split(";", 1)[0]
    import ast
    import re
    return "".join(ast.literal_eval(s) for s in re.findall(r'"(?:[^"\\]|\\.)*"', body))


REPLY_ONE = {hl.H_STATUS_REQ, hl.H_COUNTERS_REQ, hl.H_IDENTIFY_REQ, hl.H_RESET,
             hl.H_LINK_REQ}  # one answer each


def host_replies_input(to_msgs, from_msgs):
    """fuzz_host_replies input: for each host message the replies the node
    sent to it (u16 header: bit 15 chained to the one before, 13-0 the
    length), or a zero-length record for silence."""
    out = []
    replies = list(from_msgs)
    for m in to_msgs:
        if hl.message_type(m) in REPLY_ONE and replies:
            r = replies.pop(0)
            out.append(struct.pack(">H", len(r)) + r)
        elif hl.message_type(m) == hl.H_PIXELS_REQ:
            first = True
            while replies:
                r = replies.pop(0)
                out.append(struct.pack(">H", (0 if first else 0x8000) | len(r)) + r)
                first = False
                if hl.message_type(r) == hl.H_PIXELS_END:
                    break
        else:
            out.append(b"\x00\x00")
    return out


def seeds_host_replies():
    d = fresh("host_replies")
    tmp = tempfile.mkdtemp(prefix="gtseeds-")
    scene = os.path.join(tmp, "scene.nff")
    with open(scene, "w") as f:
        f.write(host_replies_scene())
    t = render_trace(scene, "1x1", "8x8")
    to_msgs = trace_msgs(os.path.join(t, "node-0.to"))
    from_msgs = trace_msgs(os.path.join(t, "node-0.from"))
    shutil.rmtree(t)
    shutil.rmtree(tmp)
    records = host_replies_input(to_msgs, from_msgs)
    put(d, "render_8x8", b"".join(records))
    # the same render cut short at several points
    for frac in (4, 2):
        put(d, "render_8x8_cut_%d" % frac, b"".join(records[: len(records) // frac]))
    # an ERROR where an IDENTIFY belongs, an old protocol version
    error = hl.encode_error(hl.ErrorMsg(hl.H_RESET, hl.ESTATE))
    put(d, "error_for_reset", struct.pack(">H", len(error)) + error)
    ident = hl.encode_identify(dataclasses.replace(hl.decode_identify(from_msgs[0]), protocol=0))
    put(d, "identify_old_protocol", struct.pack(">H", len(ident)) + ident)


def small_files(pattern_dir, exts, limit=4096):
    out = []
    for name in sorted(os.listdir(os.path.join(TOP, pattern_dir))):
        p = os.path.join(TOP, pattern_dir, name)
        if name.endswith(exts) and os.path.getsize(p) <= limit:
            out.append(p)
    return out


def seeds_nff():
    d = fresh("nff")
    files = small_files("tests/nff_good", ".nff") + small_files("tests/nff_bad", ".nff")
    files += small_files("scenes", ".nff")
    spd = os.path.join(TOP, "..", "shared", "scenes", "spd")
    if os.path.isdir(spd):
        files += small_files(os.path.relpath(spd, TOP), ".nff", 2048)
    for p in files:
        put(d, "%s_%s" % (os.path.basename(os.path.dirname(p)), os.path.basename(p)),
            open(p, "rb").read())


OBJ_MARKER = b"\n#--mtl--\n"


def seeds_obj():
    """fuzz_obj input: the .obj, then for its first mtllib file the marker
    and that file (named in.mtl), then for a second the marker and b.mtl."""
    d = fresh("obj")
    for sub in ("tests/obj_good", "tests/obj_bad"):
        for p in small_files(sub, ".obj"):
            text = open(p, "rb").read()
            names = []
            for line in text.split(b"\n"):
                w = line.split()
                if w[:1] == [b"mtllib"]:
                    names += [n for n in w[1:] if n not in names]
            parts = []
            for new, old in zip((b"in.mtl", b"b.mtl"), names):
                text = text.replace(old, new)
                mp = os.path.join(os.path.dirname(p), old.decode())
                if os.path.exists(mp):
                    parts.append(open(mp, "rb").read())
            data = text + b"".join(OBJ_MARKER + part for part in parts)
            put(d, "%s_%s" % (os.path.basename(sub), os.path.basename(p)), data)


def seeds_mailbox():
    """fuzz_mailbox input: classes, capacity/4 (u16), reserve bytes, own
    reserved slots flag (then 160 slot counts), then ops: op, class, len u16
    (op 0 admit, 1 admit_as (bit 2: reserved), 2 release a packet that is in,
    3 a release with these fields)"""
    d = fresh("mailbox")
    slot = 22  # GT_RAY_BYTES + GT_MAILBOX_SLOT_HEADER
    head = struct.pack(">BHBB", 56, 1024, slot, 0)

    def op(o, c, n):
        return struct.pack(">BBH", o, c, n)
    put(d, "admit_release", head + op(0, 3, 20) + op(0, 3, 20) + op(2, 0, 0) + op(2, 0, 0))
    put(d, "fill_shared", head + b"".join(op(0, 1, 200) for _ in range(24)) + op(2, 5, 0))
    put(d, "mirror", head + op(5, 7, 20) + op(1, 7, 20) + op(5, 7, 20) + op(2, 1, 0))
    put(d, "release_frame", head + op(0, 2, 20) + op(7, 2, 20))  # as admitted: reserved
    own = struct.pack(">BHBB", 10, 100, slot, 1) + bytes([2, 0, 1, 3] * 40)
    put(d, "own_slots", own + op(0, 0, 20) + op(0, 0, 20) + op(0, 0, 20) + op(2, 1, 0))


def main():
    what = sys.argv[1:] or ["wire", "pack", "frame", "rle", "hostlink", "mailbox", "node_host",
                            "host_replies", "nff", "obj"]
    for name in what:
        globals()["seeds_" + name]()
        print("%s: %d seeds" % (name, len(os.listdir(os.path.join(CORPUS, name)))))


if __name__ == "__main__":
    main()
