#!/usr/bin/env python3
"""clock_vs_musashi.py - the simulator's 68000 clock against the
cycle-exact array (docs/timing.md, "How close the clock is").

For each case it runs
 1. the cycle-exact array (bench/m68k/musashi_array.py): every node's
    68000 image on Musashi, fed the host messages of a simulator render,
    its picture checked bit for bit against the simulator's;
 2. the cost table (sim/gt_cost_68000.c, as checked in) applied to the
    steps the cycle-exact run recorded: how far the table alone is from
    the measured busy cycles of each node, with the schedule held equal;
 3. `gridtrace render ... --timing 68000 --stats FILE` (the simulator's own
    clock, its own schedule) and compares its frame time and each node's
    busy cycles with the measured ones, and its picture with the
    cycle-exact one. Where the tool has no --timing yet this part is
    reported as not run.

    clock_vs_musashi.py --test         one small case, PASS/FAIL lines (make test)
    clock_vs_musashi.py --bench OUT.md demo and SPD balls-1, 2x2 and 3x3, 32x32

The simulator's --stats file is read as
  "timing": {"hz", "frame_cycles", "setup_cycles", "trace_cycles",
             "readback_cycles", "baud"} and
  "nodes": [{"id", "busy_cycles", "blocked_cycles", "idle_cycles"}, ...]
(and, if a node has it, "trace_busy_cycles": its busy cycles from START to
the end of the frame, compared with the harness's instead of the whole
render's).
"""

import argparse
import json
import os
import re
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(ROOT, "bench", "m68k"))
import musashi_array as ma  # noqa: E402

# The test case of `make test`: small enough for seconds (the harness runs
# it in about 3 s on this machine, the simulator in a fraction of one).
TEST_CASE = ("scenes/demo.nff", "2x2", "32x32")
BENCH_CASES = [("scenes/demo.nff", "2x2", "32x32"), ("scenes/demo.nff", "3x3", "32x32"),
               ("tests/scenes/spd/balls-1.nff", "2x2", "32x32"), ("tests/scenes/spd/balls-1.nff", "3x3", "32x32")]
# Tolerances of the test, why (docs/timing.md has the numbers they come from):
#  - the table applied to the measured steps (the schedule held equal) is
#    within 4% of every node's busy cycles in the frame on the test case
#    and within 6% on every node of the 16 training runs: TABLE_TOL;
#  - the simulator's clock adds its own schedule (which node goes first
#    when two are ready, how a blocked node waits); the frame time and the
#    busiest node's busy time follow the busiest node, whose steps are
#    the same packets in the same order: CLOCK_TOL, the 5% the issue aims
#    at, for the frame and every node's busy cycles in it;
#  - a node's busy cycles over the whole render also hold the octree
#    build at SETUP_END, which the counters predict only to within 40%
#    (no counter sees how many triangle tests the build really makes), 5%
#    of a node's busy cycles here: RENDER_TOL.
TABLE_TOL = 0.05
CLOCK_TOL = 0.05
RENDER_TOL = 0.10


def cost_table(path=os.path.join(ROOT, "sim", "gt_cost_68000.c")):
    """The checked-in cost table: {counter name: cycles per unit}."""
    text = open(path).read()
    body = text[text.index(".per"):]
    per = {name: int(v) for v, name in re.findall(r"(\d+)\s*,\s*/\*\s*(\w+)\s*\*/", body)}
    hz = int(re.search(r"\.hz\s*=\s*(\d+)", text).group(1))
    missing = [f for f in ma.FIELDS if f not in per]
    if missing:
        raise RuntimeError("%s: no cost for %s (make bench-68k writes it)" % (path, ", ".join(missing)))
    return [per[f] for f in ma.FIELDS], hz


def table_prediction(res, per):
    """Per node, the busy cycles the table gives its recorded steps, per
    phase and in all: {"trace": (measured, predicted), ...}."""
    out = []
    for node in res["nodes"]:
        acc = {p: [0, 0] for p in ma.PHASES}
        for t, cycles, _, _, delta in node["steps"]:
            ph = next((b["name"] for b in res["phases"] if b["start"] <= t < b["end"]), "readback")
            acc[ph][0] += cycles
            acc[ph][1] += sum(per[i] * v for i, v in delta)
        acc["render"] = [sum(a[0] for a in acc.values()), sum(a[1] for a in acc.values())]
        out.append(acc)
    return out


def sim_clock(case, work, baud, gridtrace):
    """The simulator's render with its clock; None if the tool has no
    --timing (its usage error), else (stats, png path)."""
    scene, array, size = case
    png, stats = os.path.join(work, "clock.png"), os.path.join(work, "clock.json")
    r = subprocess.run([gridtrace, "render", os.path.join(ROOT, scene), "-o", png, "--array", array,
                        "--size", size, "--timing", "68000", "--baud", str(baud), "--stats", stats, "--quiet"],
                       capture_output=True, text=True)
    if r.returncode == 2 and "--timing" in r.stderr:
        return None
    if r.returncode != 0:
        raise RuntimeError("gridtrace render --timing 68000: exit %d: %s" % (r.returncode, r.stderr.strip()))
    with open(stats) as f:
        return json.load(f), png


def rel(a, b):
    return (a - b) / b if b else 0.0


def compare(case, baud=ma.BAUD, gridtrace=None, work=None):
    """Everything about one case, as a dict."""
    gridtrace = gridtrace or os.path.join(ROOT, os.environ.get("GT_BUILD", "build"), "gridtrace")
    if work:
        work = os.path.join(work, "%s-%s-%s" % (os.path.splitext(os.path.basename(case[0]))[0], case[1], case[2]))
    res = ma.run_case(os.path.join(ROOT, case[0]), case[1], case[2], work=work, baud=baud, gridtrace=gridtrace)
    work = os.path.dirname(res["case"]["trace"])
    per, hz = cost_table()
    # the model: the same images and host messages, each step charged what
    # the table says (the clock the simulator keeps, on the harness's schedule)
    model = ma.run_case(None, case[1], case[2], trace=res["case"]["trace"], sim_png=os.path.join(work, "sim.png"),
                        baud=baud, steps=False, cost=per)
    out = {"case": case, "harness": res, "table": table_prediction(res, per), "model": model, "hz": hz,
           "clock": None}
    got = sim_clock(case, work, baud, gridtrace)
    if got:
        stats, png = got
        rgb, w, h = ma.png_rgb(png)
        out["clock"] = stats
        out["clock_same_picture"] = ma.hashlib.md5(rgb).hexdigest() == res["image"]["md5"]
    return out


def checks(c):
    """(name, ok, detail) of one compared case."""
    res, tab, name = c["harness"], c["table"], "%s_%s_%s" % (
        os.path.splitext(os.path.basename(c["case"][0]))[0], c["case"][1], c["case"][2])
    out = []
    im = res["image"]
    out.append(("musashi_picture_" + name, im["same_pixels_messages"] and im["same_as_sim_png"],
                "the cycle-exact array's picture against the simulator's (PIXELS messages and PNG)"))
    ok = True
    for node in res["nodes"]:
        total = node["busy_cycles"] + node["idle_cycles"] + node["blocked_cycles"]
        steps = sum(s[1] for s in node["steps"])
        ok &= total == res["timing"]["frame_cycles"] and steps == node["busy_cycles"]
    out.append(("musashi_accounting_" + name, ok and c["hz"] == ma.HZ,
                "every node's busy + idle + blocked cycles = the render's, busy = its steps' cycles"))
    worst = max(abs(rel(t["trace"][1], t["trace"][0])) for t in tab if t["trace"][0])
    out.append(("cost_table_" + name, worst <= TABLE_TOL,
                "the checked-in table on the measured steps: every node's frame busy cycles within "
                "%.1f%% (largest %.1f%%)" % (100 * TABLE_TOL, 100 * worst)))
    md = c["model"]
    fe = rel(md["timing"]["trace_cycles"], res["timing"]["trace_cycles"])
    out.append(("model_frame_" + name, abs(fe) <= CLOCK_TOL and md["image"]["md5"] == im["md5"],
                "the images run on the table's clock: frame time %+.1f%% against the measured one "
                "(tolerance %.0f%%), the same picture" % (100 * fe, 100 * CLOCK_TOL)))
    worst = max(abs(rel(m["phases"]["trace"]["busy_cycles"], h["phases"]["trace"]["busy_cycles"]))
                for m, h in zip(md["nodes"], res["nodes"]))
    out.append(("model_busy_" + name, worst <= CLOCK_TOL,
                "... and every node's busy cycles in the frame, largest error %.1f%%" % (100 * worst)))
    st = c["clock"]
    if st is not None:
        t = st["timing"]
        fe = rel(t["trace_cycles"], res["timing"]["trace_cycles"])
        out.append(("clock_frame_" + name, abs(fe) <= CLOCK_TOL and t.get("hz") == ma.HZ,
                    "frame time (START to the end) %d cycles against %d measured: %+.1f%% (tolerance %.0f%%)" % (
                        t["trace_cycles"], res["timing"]["trace_cycles"], 100 * fe, 100 * CLOCK_TOL)))
        worst, bad = 0.0, []
        for sn, hn in zip(sorted(st["nodes"], key=lambda n: n["id"]), res["nodes"]):
            if "trace_busy_cycles" in sn:
                e, tol = rel(sn["trace_busy_cycles"], hn["phases"]["trace"]["busy_cycles"]), CLOCK_TOL
            else:
                e, tol = rel(sn["busy_cycles"], hn["busy_cycles"]), RENDER_TOL
            worst = max(worst, abs(e))
            if abs(e) > tol:
                bad.append("node %d %+.1f%%" % (hn["id"], 100 * e))
        out.append(("clock_busy_" + name, not bad, "every node's busy cycles, largest error %.1f%%%s" % (
            100 * worst, ": " + ", ".join(bad) if bad else "")))
        out.append(("clock_picture_" + name, c["clock_same_picture"],
                    "the --timing render's picture against the cycle-exact one"))
    return out


def table_md(cases):
    """The bench results: per case the measured numbers, the model's and
    (if there) the simulator clock's."""
    out = ["# The simulator's clock against the cycle-exact array", "",
           "Generated by `tests/m68k/clock_vs_musashi.py --bench` (`make bench-68k`), firmware %s. "
           "Cycles of the 10 MHz 68000; the host line at %d baud. docs/timing.md explains the model." % (
               ma_describe(), cases[0]["harness"]["timing"]["baud"]), "",
           "- **measured**: every node's image run cycle by cycle on Musashi (bench/m68k/musashi_array.py);",
           "- **table**: the cost table (sim/gt_cost_68000.c) applied to the measured steps, the "
           "schedule held equal (the table's own error);",
           "- **model**: the same images and host messages with every step charged what the table says "
           "(the simulator's clock on the harness's schedule, its steps in time order);",
           "- **clock**: `gridtrace render --timing 68000`, the simulator with its own schedule.", ""]
    for c in cases:
        res, tab, md, st = c["harness"], c["table"], c["model"], c["clock"]
        t, em = res["timing"], res["emulation"]
        out += ["## %s, %s, %s" % c["case"], "",
                "Picture: %s. Emulated %d cycles in %.1f s (%.0f M cycles/s), %d steps." % (
                    "bit-identical to the simulator's" if res["image"]["same_pixels_messages"] and
                    res["image"]["same_as_sim_png"] else "DIFFERS from the simulator's",
                    em["cycles"], em["wall_seconds"], em["cycles_per_second"] / 1e6, em["steps"]), "",
                "| | measured | model | error | clock | error |", "|---|---:|---:|---:|---:|---:|"]
        for k, label in (("trace_cycles", "frame time (START to the end)"), ("setup_cycles", "set-up"),
                         ("readback_cycles", "read-back"), ("frame_cycles", "the whole render")):
            mv = md["timing"][k]
            sv = st["timing"].get(k) if st else None
            out.append("| %s | %d (%.2f s) | %d | %+.1f%% | %s | %s |" % (
                label, t[k], t[k] / ma.HZ, mv, 100 * rel(mv, t[k]),
                "%d" % sv if sv is not None else "not run", "%+.1f%%" % (100 * rel(sv, t[k])) if sv else ""))
        out += ["", "Each node in the frame (START to the end), and its busy cycles over the whole render:", "",
                "| node | busy | idle | blocked | table | error | model busy | error | model blocked "
                "| busy (render) | clock (render) | error |",
                "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
        snodes = {n["id"]: n for n in st["nodes"]} if st else {}
        for node, tp, mn in zip(res["nodes"], tab, md["nodes"]):
            ph, mph = node["phases"]["trace"], mn["phases"]["trace"]
            sn = snodes.get(node["id"])
            out.append("| %d | %d | %d | %d | %d | %+.1f%% | %d | %+.1f%% | %d | %d | %s | %s |" % (
                node["id"], ph["busy_cycles"], ph["idle_cycles"], ph["blocked_cycles"], tp["trace"][1],
                100 * rel(tp["trace"][1], tp["trace"][0]), mph["busy_cycles"],
                100 * rel(mph["busy_cycles"], ph["busy_cycles"]), mph["blocked_cycles"], node["busy_cycles"],
                "%d" % sn["busy_cycles"] if sn else "not run",
                "%+.1f%%" % (100 * rel(sn["busy_cycles"], node["busy_cycles"])) if sn else ""))
        lines = [n["host_line"] for n in res["nodes"]]
        out += ["", "Host line: set-up %d bytes to the nodes (%.2f s on the busiest line), read-back %d bytes "
                "from them (%.2f s on the busiest)." % (
                    sum(ln["setup"]["to_node_bytes"] for ln in lines),
                    max(ln["setup"]["to_node_cycles"] for ln in lines) / ma.HZ,
                    sum(ln["readback"]["to_host_bytes"] for ln in lines),
                    max(ln["readback"]["to_host_cycles"] for ln in lines) / ma.HZ), ""]
    return "\n".join(out)


def ma_describe():
    try:
        return subprocess.run(["git", "describe", "--always", "--dirty"], cwd=ROOT, capture_output=True,
                              text=True).stdout.strip() or "unknown"
    except OSError:
        return "unknown"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--test", action="store_true", help="the make-test case, PASS/FAIL lines")
    ap.add_argument("--bench", metavar="OUT.md", help="the bench cases, written as a table")
    ap.add_argument("--case", nargs=3, metavar=("SCENE", "ARRAY", "SIZE"), help="one case of your own")
    ap.add_argument("--baud", type=int, default=ma.BAUD)
    ap.add_argument("--json", help="also write everything but the steps as JSON")
    ap.add_argument("--work", help="where the renders go (default build/musashi/CASE)")
    a = ap.parse_args()
    cases = [tuple(a.case)] if a.case else [TEST_CASE] if a.test else BENCH_CASES
    results = [compare(c, a.baud, work=a.work) for c in cases]
    failed = 0
    for c in results:
        for name, ok, detail in checks(c):
            # the bench reports how close; only the test holds it to the
            # tolerances (a picture that differs fails both)
            verdict = "PASS" if ok else "FAIL" if a.test or "picture" in name else "OVER"
            print("%s %s%s" % (verdict, name, (": " if not ok else " (") + detail + ("" if not ok else ")")))
            failed += verdict == "FAIL"
        if c["clock"] is None:
            print("clock_vs_musashi: %s: `gridtrace render --timing 68000` is not there yet; "
                  "the clock was not compared" % " ".join(c["case"]))
    if a.bench:
        with open(a.bench, "w") as f:
            f.write(table_md(results) + "\n")
    if a.json:
        for c in results:
            for n in c["harness"]["nodes"]:
                n.pop("steps", None)
        with open(a.json, "w") as f:
            json.dump(results, f, indent=1)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
