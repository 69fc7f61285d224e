#!/usr/bin/env python3
"""fit_costs.py - the 68000 cost table of the simulator's clock
(sim/gt_cost_68000.c), fitted to cycle-exact runs (make bench-68k).

Runs the TRAINING cases below on the cycle-exact array
(bench/m68k/musashi_array.py: every node's real 68000 image on Musashi),
takes every node step it recorded (its cycles and how the node's
gt_node_work counters moved during it) and fits cycles per unit of each
counter by non-negative least squares:

    cycles(step) ~ sum over counters f of  c_f * (increase of f in the step)

Non-negative because a unit of work cannot save time; a counter that never
moves in the training runs keeps the cost 0 and is named in the report.
Then it writes sim/gt_cost_68000.c (integers, as gt_cost_table holds them,
with a header saying how they were made and how well they fit) and a
report (bench/results/cost-68000.md): the table, R^2, and per kind of
event the measured and predicted cycles and the worst relative error of a
single step.

The training cases are other scenes and sizes than the comparison cases
of tests/m68k/clock_vs_musashi.py (scenes/demo.nff and SPD balls-1 at 2x2
and 3x3, 32x32).
"""

import argparse
import concurrent.futures
import datetime
import functools
import json
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, HERE)
import musashi_array as ma  # noqa: E402

SPD = "tests/scenes/spd"
# scene, array, size: six other SPD scenes (spheres, polygons, smooth
# polygons, cones; mirrors and glass; 1 to 7 lights) on 2x2 and 3x3, and
# the comparison scenes at other sizes. Sizes are kept where the 3x3 runs
# take seconds: gears-1 and tree-1 on 3x3 at 40x40 run 750 s and 120 s
# (their centre nodes recompute blocked plans for most of the frame).
TRAINING = [
    (SPD + "/gears-1.nff", "2x2", "24x24"),
    (SPD + "/gears-1.nff", "3x3", "12x12"),
    (SPD + "/jacks-1.nff", "2x2", "24x24"),
    (SPD + "/jacks-1.nff", "3x3", "40x40"),
    (SPD + "/mount-1.nff", "2x2", "24x24"),
    (SPD + "/mount-1.nff", "3x3", "40x40"),
    (SPD + "/tetra-3.nff", "2x2", "24x24"),
    (SPD + "/tetra-3.nff", "3x3", "40x40"),
    (SPD + "/tree-1.nff", "2x2", "24x24"),
    (SPD + "/tree-1.nff", "3x3", "20x20"),
    (SPD + "/teapot-1.nff", "2x2", "24x24"),
    (SPD + "/teapot-1.nff", "3x3", "40x40"),
    ("scenes/demo.nff", "2x2", "24x24"),
    ("scenes/demo.nff", "3x3", "24x24"),
    (SPD + "/balls-1.nff", "2x2", "24x24"),
    (SPD + "/balls-1.nff", "3x3", "20x20"),
    # distributed shading (docs/sampling.md): the points of area lights
    # (area_points) and the rays spread over lobes (lobe_draws)
    ("scenes/penumbra.nff", "2x2", "24x24"),
    ("scenes/gloss.nff", "2x2", "24x24"),
    # motion blur: the rays' instants (motion_times) and the moved copies
    # of the surfaces tested (moving_tests, moving_verts)
    ("scenes/motion.nff", "2x2", "24x24"),
]
# Each step's squared error is weighted by 1 / its cycles (as if a step's
# variance grew with its length): unweighted, the few steps of millions
# of cycles (an octree build, a node retrying blocked plans) decide the
# fit and the common ones of 10k to 300k cycles are off by 10 to 45% per
# node; so weighted, every node's busy time in the frame is within 6%
# (the report gives the numbers).
POWER = 1.0


def run_one(case, reuse=False):
    """The run of one case (its JSON is kept beside its trace, in
    build/musashi/CASE/run.json; reuse takes that instead of running)."""
    scene, array, size = case
    keep = os.path.join(ROOT, "build", "musashi", "%s-%s-%s" % (
        os.path.splitext(os.path.basename(scene))[0], array, size), "run.json")
    if reuse and os.path.exists(keep):
        with open(keep) as f:
            return json.load(f)
    res = ma.run_case(os.path.join(ROOT, scene), array, size)
    if not (res["image"]["same_pixels_messages"] and res["image"]["same_as_sim_png"]):
        raise RuntimeError("%s %s %s: the cycle-exact picture differs from the simulator's" % case)
    with open(keep, "w") as f:
        json.dump(res, f, separators=(",", ":"))
    return res


def steps_of(res):
    """(cycles, {field index: increase}, kind) of every step of a run."""
    for node in res["nodes"]:
        for t, cycles, status, kind, delta in node["steps"]:
            yield cycles, dict(delta), kind


# ---------------------------------------------------------------- least squares


def solve(a, b):
    """a x = b by Gaussian elimination with partial pivoting (a small,
    well-scaled system)."""
    n = len(b)
    m = [row[:] + [b[i]] for i, row in enumerate(a)]
    for c in range(n):
        p = max(range(c, n), key=lambda r: abs(m[r][c]))
        if abs(m[p][c]) < 1e-300:
            raise ZeroDivisionError
        m[c], m[p] = m[p], m[c]
        for r in range(c + 1, n):
            f = m[r][c] / m[c][c]
            if f:
                for k in range(c, n + 1):
                    m[r][k] -= f * m[c][k]
    x = [0.0] * n
    for r in range(n - 1, -1, -1):
        x[r] = (m[r][n] - sum(m[r][k] * x[k] for k in range(r + 1, n))) / m[r][r]
    return x


def nnls(ata, atb, tol=1e-10):
    """Lawson and Hanson's active-set NNLS on the normal equations:
    minimise |A x - y|^2 with x >= 0, given A^T A and A^T y."""
    n = len(atb)
    x, passive = [0.0] * n, []

    def grad(x):
        return [atb[i] - sum(ata[i][j] * x[j] for j in range(n)) for i in range(n)]

    def sub_solve(p):
        # a whisper of ridge: two counters that always move together in the
        # training runs (e.g. records and box_tests) share their cost
        # instead of making the system singular
        a = [[ata[i][j] + (1e-9 * ata[i][i] if i == j else 0.0) for j in p] for i in p]
        return solve(a, [atb[i] for i in p])

    w = grad(x)
    for _ in range(10 * n):
        cand = [i for i in range(n) if i not in passive and w[i] > tol]
        if not cand:
            break
        passive.append(max(cand, key=lambda i: w[i]))
        while True:
            s_p = sub_solve(passive)
            if min(s_p) > 0:
                for i, v in zip(passive, s_p):
                    x[i] = v
                break
            alpha = min(x[i] / (x[i] - v) for i, v in zip(passive, s_p) if v <= 0)
            s = dict(zip(passive, s_p))
            for i in passive:
                x[i] += alpha * (s[i] - x[i])
            passive = [i for i in passive if x[i] > tol]
            for i in range(n):
                if i not in passive:
                    x[i] = 0.0
            if not passive:
                break
        w = grad(x)
    return x


def fit(rows, nfields, power=0.0, exclude=()):
    """NNLS of cycles on the counter increases, each step weighted by
    cycles^-power, the columns scaled to unit RMS first (counts of bytes
    and of steps differ by orders of magnitude)."""
    scale = [0.0] * nfields
    for _, d, _ in rows:
        for i, v in d.items():
            scale[i] += v * v
    used = [i for i in range(nfields) if scale[i] > 0 and i not in exclude]
    scale = {i: (scale[i] / len(rows)) ** 0.5 for i in used}
    ix = {f: k for k, f in enumerate(used)}
    n = len(used)
    ata = [[0.0] * n for _ in range(n)]
    atb = [0.0] * n
    for y, d, _ in rows:
        w = float(y) ** -power if y > 0 else 0.0
        items = [(ix[i], v / scale[i]) for i, v in d.items() if i in ix]
        for a, va in items:
            atb[a] += w * va * y
            row = ata[a]
            for b, vb in items:
                row[b] += w * va * vb
    xs = nnls(ata, atb)
    coef = [0.0] * nfields
    for f, k in ix.items():
        coef[f] = xs[k] / scale[f]
    return coef, used


def predict(coef, d):
    return sum(coef[i] * v for i, v in d.items())


def quality(rows, coef):
    """R^2 and the table per kind of event."""
    ys = [y for y, _, _ in rows]
    mean = sum(ys) / len(ys)
    ss_tot = sum((y - mean) ** 2 for y in ys)
    ss_res = sum((y - predict(coef, d)) ** 2 for y, d, _ in rows)
    kinds = {}
    for y, d, kind in rows:
        p = predict(coef, d)
        k = kinds.setdefault(kind, {"steps": 0, "measured": 0, "predicted": 0.0, "worst": 0.0})
        k["steps"] += 1
        k["measured"] += y
        k["predicted"] += p
        k["worst"] = max(k["worst"], abs(p - y) / y if y else 0.0)
    return {"r2": 1 - ss_res / ss_tot if ss_tot else 1.0, "rms": (ss_res / len(rows)) ** 0.5,
            "measured": sum(ys), "predicted": sum(predict(coef, d) for _, d, _ in rows), "kinds": kinds}


def node_errors(res, coef):
    """Per node and phase of one run: (measured busy cycles, predicted)."""
    out = []
    for node in res["nodes"]:
        acc = {p: [0, 0.0] for p in ma.PHASES}
        for t, cycles, _, _, delta in node["steps"]:
            ph = next((b["name"] for b in res["phases"] if b["start"] <= t < b["end"]), "readback")
            acc[ph][0] += cycles
            acc[ph][1] += predict(coef, dict(delta))
        out.append(acc)
    return out


def phase_table(results, coef):
    """Over all runs' nodes, per phase and for the whole render: the
    largest and the mean |relative error| of a node's busy cycles."""
    errs = {p: [] for p in ma.PHASES + ("render",)}
    for res in results:
        for acc in node_errors(res, coef):
            for p in ma.PHASES:
                if acc[p][0]:
                    errs[p].append(acc[p][1] / acc[p][0] - 1)
            tot = sum(a[0] for a in acc.values())
            errs["render"].append(sum(a[1] for a in acc.values()) / tot - 1)
    return {p: (max(map(abs, e)), sum(map(abs, e)) / len(e), len(e)) for p, e in errs.items() if e}


# ---------------------------------------------------------------- output


def describe():
    try:
        return subprocess.run(["git", "describe", "--always", "--dirty"], cwd=ROOT, capture_output=True,
                              text=True).stdout.strip() or "unknown"
    except OSError:
        return "unknown"


def kind_table(q):
    lines = []
    for kind, k in sorted(q["kinds"].items(), key=lambda kv: -kv[1]["measured"]):
        err = (k["predicted"] - k["measured"]) / k["measured"] if k["measured"] else 0.0
        lines.append((kind, k["steps"], k["measured"] / k["steps"], err, k["worst"]))
    return lines


PHASE_WORDS = {"setup": "set-up", "trace": "frame (START to the end)", "readback": "read-back",
               "render": "whole render"}


def write_c(path, per, used, q, phases, cases, nrows):
    fields = ma.FIELDS
    head = [
        "/*",
        " * gt_cost_68000.c - 68000 cycles per unit of the node's work counters",
        " * (gt_timing.h). GENERATED by bench/m68k/fit_costs.py (make bench-68k): do",
        " * not edit, run `make bench-68k` again (after any change to the firmware).",
        " *",
        " * Fitted by non-negative least squares (each step weighted by 1 / its",
        " * cycles) to the %d node steps of %d cycle-exact runs of the real 68000" % (nrows, len(cases)),
        " * node image (firmware/port/board) on Musashi, bench/m68k/musashi_array.py;",
        " * firmware %s:" % describe(),
    ]
    line = " *  "
    for scene, array, size in cases:
        item = " %s %s %s;" % (os.path.splitext(os.path.basename(scene))[0], array, size)
        if len(line) + len(item) > 78:
            head.append(line)
            line = " *  "
        line += item
    head.append(line)
    head += [
        " * How well this table (integers) predicts the measured cycles: R^2 = %.4f" % q["r2"],
        " * over the steps, all steps together %+.2f%%; a node's busy cycles, largest" % (
            100 * (q["predicted"] - q["measured"]) / q["measured"]),
        " * and mean |error| over the %d nodes of the runs:" % phases["render"][2],
    ]
    for p in ("trace", "setup", "readback", "render"):
        if p in phases:
            head.append(" *   %-26s %5.1f%%  %5.1f%%" % (PHASE_WORDS[p], 100 * phases[p][0], 100 * phases[p][1]))
    head += [" * Per kind of step: steps, mean measured cycles, error of the kind's",
             " * total, worst single step:"]
    for kind, n, mean, err, worst in kind_table(q):
        head.append(" *   %-20s %7d %10.0f  %+6.1f%%  %6.1f%%" % (kind, n, mean, 100 * err, 100 * worst))
    unused = [fields[i] for i in range(len(fields)) if i not in used]
    if unused:
        head.append(" * Never moved in these runs (cost 0): %s." % ", ".join(unused))
    head += [" * bench/results/cost-68000.md has the unrounded fit; docs/timing.md the model.",
             " */", '#include "gt_timing.h"', "", "const gt_cost_table gt_cost_68000 = {",
             '    .source = "fitted to cycle-exact Musashi runs (bench/m68k/fit_costs.py, %s)",' % describe(),
             "    .hz = %du," % ma.HZ, "    .per =", "        {"]
    for f, v in zip(fields, per):
        head.append("            %d, /* %s */" % (v, f))
    head += ["        },", "};", ""]
    with open(path, "w") as f:
        f.write("\n".join(head))
    try:  # the layout `make check-format` wants (aligned comments)
        subprocess.run(["clang-format", "-i", path], check=False)
    except OSError:
        pass


def write_report(path, coef, per, used, q, phases, results, cases, nrows, wall):
    fields = ma.FIELDS
    out = ["# 68000 cost table of the simulator's clock", "",
           "Generated by `bench/m68k/fit_costs.py` (`make bench-68k`) on %s, firmware %s; "
           "the table is sim/gt_cost_68000.c, docs/timing.md explains the model." % (
               datetime.date.today().isoformat(), describe()), "",
           "Training runs: every node's 68000 image on Musashi (bench/m68k/musashi_array.py), "
           "%d node steps, %.0f s of wall time:" % (nrows, wall), "",
           "| scene | array | size | frame cycles | steps | emulated cycles/s |", "|---|---|---|---:|---:|---:|"]
    for (scene, array, size), res in zip(cases, results):
        out.append("| %s | %s | %s | %d | %d | %.0f M |" % (
            scene, array, size, res["timing"]["trace_cycles"], res["emulation"]["steps"],
            res["emulation"]["cycles_per_second"] / 1e6))
    out += ["", "## Cycles per unit of each counter", "",
            "Non-negative least squares, each step's squared error weighted by 1 / its cycles.", "",
            "| counter | cycles per unit | in the table |", "|---|---:|---:|"]
    for i, f in enumerate(fields):
        out.append("| %s | %s | %d |" % (f, "%.1f" % coef[i] if i in used else "(never moved)", per[i]))
    out += ["", "## How well the table predicts", "",
            "R^2 = %.4f over all steps (unweighted); all steps together %+.2f%%." % (
                q["r2"], 100 * (q["predicted"] - q["measured"]) / q["measured"]), "",
            "A node's busy cycles, predicted from its steps' counters against measured, over the %d "
            "nodes of the training runs:" % phases["render"][2], "",
            "| phase | largest error | mean error |", "|---|---:|---:|"]
    for p in ("trace", "setup", "readback", "render"):
        if p in phases:
            out.append("| %s | %.1f%% | %.1f%% |" % (PHASE_WORDS[p], 100 * phases[p][0], 100 * phases[p][1]))
    out += ["", "Per kind of step (the kind is what the step did, by the counters that moved):", "",
            "| kind of step | steps | mean cycles | error of the total | worst step |",
            "|---|---:|---:|---:|---:|"]
    for kind, n, mean, err, worst in kind_table(q):
        out.append("| %s | %d | %.0f | %+.1f%% | %.1f%% |" % (kind, n, mean, 100 * err, 100 * worst))
    out.append("")
    with open(path, "w") as f:
        f.write("\n".join(out))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default=os.path.join(ROOT, "sim", "gt_cost_68000.c"))
    ap.add_argument("--report", default=os.path.join(ROOT, "bench", "results", "cost-68000.md"))
    ap.add_argument("--jobs", type=int, default=2, help="runs at once (one process each)")
    ap.add_argument("--reuse", action="store_true",
                    help="take the runs of an earlier fit (build/musashi/CASE/run.json) where there are some")
    a = ap.parse_args()
    t0 = ma.time.time()
    with concurrent.futures.ProcessPoolExecutor(a.jobs) as ex:
        results = list(ex.map(functools.partial(run_one, reuse=a.reuse), TRAINING))
    wall = ma.time.time() - t0
    rows = [r for res in results for r in steps_of(res)]
    coef, used = fit(rows, len(ma.FIELDS), POWER)
    per = [int(round(c)) for c in coef]
    q = quality(rows, per)
    phases = phase_table(results, per)
    write_c(a.out, per, used, q, phases, TRAINING, len(rows))
    write_report(a.report, coef, per, used, q, phases, results, TRAINING, len(rows), wall)
    print("fit_costs: %d steps of %d runs in %.0f s; R^2 %.4f; a node's frame busy time within %.1f%% "
          "(mean %.1f%%); wrote %s and %s" % (
              len(rows), len(TRAINING), wall, q["r2"], 100 * phases["trace"][0], 100 * phases["trace"][1],
              os.path.relpath(a.out, ROOT), os.path.relpath(a.report, ROOT)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
