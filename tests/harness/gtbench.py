"""gtbench - what a bench engineer needs to talk to one gridtrace node over
its host line: the array server (`gridtrace array --transport pty`), a
serial line opened with pyserial, and the Python twin of the host line's
link layer (protocol/python/gthostlink.py) as the initiator on it.

The test file next to this one, test_node_bench.py, uses it; so can a
person at a terminal:

    >>> import gtbench
    >>> arr = gtbench.ArrayServer(qemu=True)       # or point NodeLine at a real board
    >>> line = gtbench.NodeLine(arr.ptys[0])
    >>> line.identify()
    Identify(protocol=1, fw_major=0, fw_minor=4, cpu=1, node_ram=131072, ...)
"""

from __future__ import annotations

import os
import random
import select
import signal
import struct
import subprocess
import sys
import time
from pathlib import Path

import serial

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "protocol" / "python"))

import gtframe  # noqa: E402
import gthostlink as hl  # noqa: E402

# GT_BUILD: the build tree under test (build/san for make test SAN=1)
GRIDTRACE = ROOT / os.environ.get("GT_BUILD", "build") / "gridtrace"
M68K_ELF = ROOT / "build" / "m68k" / "gridtrace-node.elf"
# every optional feature out (firmware/gt_opts_min.h)
M68K_MIN_ELF = ROOT / "build" / "m68k-min" / "gridtrace-node-min.elf"
BAUD = 115200


def bench_scene(objects: str) -> str:
    """The bench tests' NFF scene around `objects` (NFF lines): a 16x16
    view with one light, the objects in a red material, over a grey
    floor. One view for all of them, so their images compare."""
    return ("v\nfrom 0 -6 2.5\nat 0 0 0.5\nup 0 0 1\nangle 40\nhither 1\nresolution 16 16\n"
            "b 0.2 0.3 0.5\nl 4 -4 6\nf 0.9 0.2 0.2 0.7 0.3 20 0 1\n"
            + objects
            + "f 0.8 0.8 0.8 0.9 0 0 0 1\np 4\n-3 -3 0\n3 -3 0\n3 3 0\n-3 3 0\n")


def now_ms() -> int:
    """The link layer's clock: milliseconds, wrapping at 2**32."""
    return int(time.monotonic() * 1000) & 0xFFFFFFFF


def array_command_missing() -> str | None:
    """Why `gridtrace array` cannot be used (None if it can)."""
    if not GRIDTRACE.exists():
        return f"{GRIDTRACE} is not built (make all)"
    r = subprocess.run([str(GRIDTRACE), "array", "--no-such-option"], capture_output=True,
                       text=True, timeout=10)
    if "unknown command" in r.stderr + r.stdout:
        return f"{GRIDTRACE} has no `array` command yet"
    return None


def qemu_missing() -> str | None:
    """Why the 68000 variant cannot run (None if it can)."""
    if not M68K_ELF.exists():
        return f"{M68K_ELF} is not built (make firmware)"
    if not any((Path(d) / "qemu-m68k-static").exists()
               for d in os.environ.get("PATH", "").split(os.pathsep)):
        return "qemu-m68k-static is not installed"
    return None


class ArrayServer:
    """`gridtrace array --array WxH --transport pty [--qemu] [--fault-rate P
    --seed S]`: node processes whose host lines are pseudo-terminals, one
    path per line on stdout in node-id order. Stopped with SIGTERM."""

    def __init__(self, dims: str = "1x1", qemu: bool = False, fault_rate: float | None = None,
                 seed: int | None = None, start_timeout: float = 20.0,
                 node_program: Path | None = None):
        self.argv = [str(GRIDTRACE), "array", "--array", dims, "--transport", "pty"]
        if qemu:
            self.argv.append("--qemu")
        if fault_rate is not None:
            self.argv += ["--fault-rate", str(fault_rate), "--seed", str(seed or 1)]
        nodes = 1
        for d in dims.split("x"):
            nodes *= int(d)
        env = None
        if node_program is not None:  # another node image (gt_nodeprog.c)
            env = dict(os.environ, GRIDTRACE_NODE_PROGRAM=str(node_program))
        self.proc = subprocess.Popen(self.argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                     cwd=ROOT, env=env)
        self.ptys: list[str] = []
        buf = b""
        deadline = time.monotonic() + start_timeout
        while len(self.ptys) < nodes:
            left = deadline - time.monotonic()
            if left <= 0 or self.proc.poll() is not None:
                self.stop()
                raise RuntimeError(f"{' '.join(self.argv)}: no pty paths "
                                   f"(got {self.ptys}; stderr: {self.stderr()!r})")
            r, _, _ = select.select([self.proc.stdout], [], [], left)
            if r:
                chunk = os.read(self.proc.stdout.fileno(), 4096)
                if not chunk:
                    continue
                buf += chunk
                *lines, buf = buf.split(b"\n")
                self.ptys += [ln.decode().strip() for ln in lines if ln.strip()]
        self._stderr = b""

    def alive(self) -> bool:
        return self.proc.poll() is None

    def node_pids(self) -> set[int]:
        """Live processes the server started (the nodes: gridtrace-node or
        qemu-m68k-static), found in /proc by parent, so a crashed and
        restarted node shows as a changed set."""
        pids = set()
        for d in Path("/proc").iterdir():
            if d.name.isdigit():
                state, ppid = _proc_state(int(d.name))
                if ppid == self.proc.pid and state != "Z":
                    pids.add(int(d.name))
        return pids

    def stderr(self) -> str:
        """What the server said on stderr so far (read once it has stopped)."""
        if self.proc.poll() is not None and self.proc.stderr:
            try:
                self._stderr = getattr(self, "_stderr", b"") + self.proc.stderr.read()
            except ValueError:
                pass
        return getattr(self, "_stderr", b"").decode(errors="replace")

    def stop_checked(self) -> None:
        """Stop the server, failing if it had died on its own before (the
        bench fixtures' teardown)."""
        alive = self.alive()
        rc = self.stop()
        assert alive, f"the array server died (status {rc}): {self.stderr()}"

    def stop(self) -> int:
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        self.stderr()
        for f in (self.proc.stdout, self.proc.stderr):
            if f:
                f.close()
        return self.proc.returncode


def _proc_state(pid: int) -> tuple[str, int]:
    """(state letter, parent pid) of a process; ("Z", 0) if it is gone."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
        fields = stat[stat.rindex(")") + 2:].split()
        return fields[0], int(fields[1])
    except (OSError, ValueError, IndexError):
        return "Z", 0


class NodeError(AssertionError):
    """The node did not answer as a node must."""


class NodeLine:
    """One node's host line: pyserial underneath, an initiator HostEnd on
    top, a fresh session (new nonce) per instance.

    rto_ms: the host's retransmission timeout. A pseudo-terminal loses
    nothing unless the array server injects faults, and an emulated 68000
    can take a while to answer, so the default is long enough that a clean
    line sees no repeats (which keeps the node's duplicate counter still)."""

    _nonce = random.Random(os.getpid() ^ int(time.time())).randrange(1, 0xFFFF)

    def __init__(self, path: str, rto_ms: int = 1000, timeout: float = 10.0,
                 ser: serial.Serial | None = None):
        self.path = path
        self.timeout = timeout
        self.own = ser is None
        if ser is None:
            # opening flushes what the line holds (pyserial resets the input
            # buffer); reading until it is quiet also drops what was still
            # on its way (the ACK of a SYN carries the nonce, so a stale
            # ACK could not open this session anyway; this keeps the
            # node's counters quiet)
            ser = serial.Serial(path, BAUD, timeout=0, write_timeout=5)
            self.ser = ser
            self.drain()
        self.ser = ser
        NodeLine._nonce = NodeLine._nonce % 0xFFFF + 1
        self.nonce = NodeLine._nonce
        self.he = hl.HostEnd(rto_ms, self._write, self.nonce)
        self.raw_bytes_out = 0

    def _write(self, b: bytes) -> None:
        self.ser.write(b)

    def close(self) -> None:
        if self.own:
            self.ser.close()

    # ---- moving bytes ----

    def pump(self, wait: float = 0.005) -> None:
        """Read what has arrived (waiting up to `wait` s for it), feed it to
        the link layer, retransmit if due."""
        r, _, _ = select.select([self.ser.fileno()], [], [], wait)
        if r:
            b = self.ser.read(max(1, self.ser.in_waiting))
            if b:
                self.he.feed(b, now_ms())
        self.he.poll(now_ms())

    def drain(self, quiet: float = 0.15, limit: float = 2.0) -> int:
        """Read and throw away until the line has been quiet for `quiet` s."""
        n = 0
        t0 = last = time.monotonic()
        while time.monotonic() - last < quiet and time.monotonic() - t0 < limit:
            r, _, _ = select.select([self.ser.fileno()], [], [], quiet)
            if r:
                b = self.ser.read(max(1, self.ser.in_waiting))
                n += len(b)
                last = time.monotonic()
        return n

    def send(self, msg: bytes) -> None:
        assert self.he.send(msg, now_ms()) == hl.OK

    def recv(self, timeout: float | None = None) -> bytes:
        """The next message from the node; NodeError if none in time."""
        deadline = time.monotonic() + (self.timeout if timeout is None else timeout)
        while True:
            m = self.he.recv()
            if m is not None:
                return m
            if time.monotonic() > deadline:
                raise NodeError(f"{self.path}: no message within "
                                f"{self.timeout if timeout is None else timeout} s "
                                f"(host end: {self.he.stats})")
            self.pump()

    def settle(self, timeout: float | None = None) -> None:
        """Until everything sent is acknowledged."""
        deadline = time.monotonic() + (self.timeout if timeout is None else timeout)
        while not self.he.idle():
            if time.monotonic() > deadline:
                raise NodeError(f"{self.path}: not acknowledged (host end: {self.he.stats})")
            self.pump()

    def request(self, msg: bytes, answer: int | None) -> bytes | None:
        """Send msg, and return the node's answer of type `answer` (an
        ERROR instead raises NodeError). None: wait only for the ACK."""
        self.send(msg)
        if answer is None:
            self.settle()
            return None
        m = self.recv()
        sent, got = hl.message_type(msg), hl.message_type(m)
        if got == hl.H_ERROR and answer != hl.H_ERROR:
            e = hl.decode_error(m)
            raise NodeError(f"{self.path}: message 0x{sent:02x} refused: ERROR {e}")
        if got != answer:
            raise NodeError(f"{self.path}: answered 0x{sent:02x} with 0x{got:02x}, "
                            f"expected 0x{answer:02x}: {m.hex()}")
        return m

    def write_raw(self, b: bytes) -> None:
        """Bytes straight onto the line, past the link layer."""
        self.ser.write(b)
        self.ser.flush()
        self.raw_bytes_out += len(b)

    # ---- the usual questions ----

    def identify(self) -> hl.Identify:
        return hl.decode_identify(self.request(hl.encode_request(hl.H_IDENTIFY_REQ),
                                               hl.H_IDENTIFY))

    def status(self) -> hl.Status:
        return hl.decode_status(self.request(hl.encode_request(hl.H_STATUS_REQ), hl.H_STATUS))

    def link(self) -> hl.LinkCounters:
        return hl.decode_link(self.request(hl.encode_request(hl.H_LINK_REQ), hl.H_LINK))

    # ---- hand-made frames for fault injection ----

    def next_seq(self) -> int:
        """The number of the host's next fragment, which the node expects."""
        return self.he.hl.tx_seq

    def data_frame(self, msg: bytes, seq: int | None = None, flags: int | None = None) -> bytes:
        """A one-fragment DATA frame as the link layer would send it next
        (or with another seq or flags byte)."""
        seq = self.next_seq() if seq is None else seq
        f = hl.DATA if flags is None else flags
        return gtframe.encode(bytes([f & 0xFF, seq & 0xFF]) + bytes(msg))


def read_trace(path: Path) -> list[bytes]:
    """A --trace-host file: each message as u16 big-endian length + bytes."""
    b = path.read_bytes()
    out, o = [], 0
    while o < len(b):
        if o + 2 > len(b):
            raise ValueError(f"{path}: ends inside a length")
        (n,) = struct.unpack(">H", b[o:o + 2])
        if n == 0 or o + 2 + n > len(b):
            raise ValueError(f"{path}: bad message length {n} at byte {o}")
        out.append(b[o + 2:o + 2 + n])
        o += 2 + n
    return out


# what each host request is answered with
ANSWER = {
    hl.H_RESET: hl.H_IDENTIFY,
    hl.H_IDENTIFY_REQ: hl.H_IDENTIFY,
    hl.H_STATUS_REQ: hl.H_STATUS,
    hl.H_COUNTERS_REQ: hl.H_COUNTERS,
    hl.H_LINK_REQ: hl.H_LINK,
}


def render_trace(tmp_path: Path, nff_text: str) -> tuple[list[bytes], list[bytes]]:
    """Render the NFF scene nff_text 16x16 on a simulated 1x1 array,
    keeping its host messages: (to the node, from the node)."""
    nff = tmp_path / "scene.nff"
    nff.write_text(nff_text)
    trace = tmp_path / "trace"
    trace.mkdir()
    r = subprocess.run([str(GRIDTRACE), "render", str(nff), "-o", str(tmp_path / "o.png"),
                        "--array", "1x1", "--size", "16x16", "--quiet", "--trace-host",
                        str(trace)], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    return read_trace(trace / "node-0.to"), read_trace(trace / "node-0.from")
