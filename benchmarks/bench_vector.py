#!/usr/bin/env python3
"""Vector measurements (issue 13, "Speed"): calibration of planar 2R and 3R arms from
(x, y) end-effector data, boundfit's feasible_set against codac 2's pave, side by side in
the same run; and the cost of the 2-output path against a 1-output model per row.

The arms (boundfit.models.planar_arm; a_i = (q_1 + .. + q_i) + (d_1 + .. + d_i),
x = x0 + sum L_i cos a_i, y = y0 + sum L_i sin a_i):

* 2R:      planar_arm(2, offsets=True): L1, L2, d1, d2 (4 parameters), eps 2e-3 and 1e-3;
* 3R:      planar_arm(3, offsets=True): L1, L2, L3, d1, d2, d3 (6 parameters), eps 1e-2
  and 5e-3;
* 3R-base: planar_arm(3, base=True):    L1, L2, L3, x0, y0 (5 parameters), eps 2e-3 and
  1e-3; not in the default run (--only 3R-base), to keep it near 10 minutes.

each at N = 20, 200 and 2000 poses.

Data (synthetic, fixed): N poses, every joint reading q_i uniform in [-pi, pi], drawn by
numpy.random.default_rng((SEED, arm index, N)) with SEED = 13 (arm index 0, 1, 2 in the
order above), then the noise e_x, e_y uniform in [-E, E], E = 0.01, from the same
generator; the measurements are x(q, truth) + e_x, y(q, truth) + e_y (float evaluation of
the model), and Data(..., error=E) makes |e| <= E on both coordinates. Nominal lengths
1.0, 0.6, 0.3, nominal offsets and base 0; the truth is L = nominal * (1.02, 0.985, 1.03),
d = (0.01, -0.02, 0.015), (x0, y0) = (0.03, -0.02). Search box around the nominal values:
lengths +-10 %, offsets +-0.1 rad, base +-0.1.

Both libraries pave the same set from the same doubles: codac gets boundfit's outer
targets (Data.output_targets) and the same readings; its model (codac_vector.py) is
boundfit's, term for term (readings' sums as outward interval constants). codac runs in a
worker subprocess (codac_vector.py) because ``import codac`` switches the whole process to
upward rounding for good; one SepInverse of a 2-output AnalyticFunction per pose, all
combined by one SepInter, pave(box, sep, eps). Before timing, codac's enclosures of x and y
at a few points of the box must meet boundfit's. Volumes, hulls and widths are computed
here, in round-to-nearest.

Equal final width (as bench_suite.py): eps_c = boundfit's widest boundary box (max over its
boundary boxes and dimensions of hi - lo, from the warm-up call); codac is run at eps
(equal eps) and at eps_c (equal final width). Timing: CPU time (time.process_time) of the
paving call only (codac's separator build reported apart); R interleaved rounds per point
(boundfit, codac at eps, codac at eps_c, boundfit, ...), min and median; boundfit with its
default threads, its CPU time summed over them (its wall time beside). Each setting
(boundfit, codac at eps, codac at eps_c) starts no new round on a point once its calls there
have taken --budget CPU seconds (default 8; at least one round), so slow codac settings get
fewer than R rounds: the rounds column says how many each got. A codac pave over
--codac-timeout seconds (wall) is killed, and the CPU time its worker had spent on it (from
/proc, build included) is reported; the ratio is then bounded below by that CPU time, less
the separator build measured at the point, over boundfit's median. A codac setting of the
same arm and N at an eps no larger than one that timed out is not run (finer is slower
still on the same data), and carries the same bound.

Targets (issue 13): codac / boundfit CPU (median) >= 10x at every point, boundary volume
<= codac's, boundfit's outer hull inside codac's.

Rows: the 2R arm at each N, feasible_set of the (x, y) model against a 1-output model of x
alone (the same kinematics, @model with outputs=["x"]) on the same poses and x data, same
box and eps, R interleaved rounds, threads=1 (the per-row kernel cost, free of the threads'
scheduling); cost = CPU time / (boxes processed x N rows), boxes processed from
res.meta["boxes_processed"]. The x-only set is larger (half the constraints), so the two
calls do not process the same boxes: the comparison is per box x row, not per call.
Target: the 2-output path costs no more than twice the 1-output path per row.

Usage:
  python benchmarks/bench_vector.py [--quick] [--rounds R] [--budget B] [--markdown]
                                    [--no-codac] [--codac-timeout T] [--only ARM[,ARM]]
                                    [--n N[,N]] [--parts arms,rows]

--quick: a smoke run of a few seconds (2R at N = 20 with eps 4e-3 against codac, the rows
at N = 20 and 200, 2 rounds).
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time
from dataclasses import dataclass, field

import numpy as np

from boundfit import Data, cos, feasible_set, model
from boundfit import interval as iv
from boundfit.models import planar_arm
import benchlib
from benchlib import fmt_mm, fmt_ratio, fmt_v, machine
from bench_suite import (box_points, boxes_cell, codac_version, comparison_cells,
                         formulas_meet, ratio, same_boxes, summary)

HERE = os.path.dirname(os.path.abspath(__file__))
CODAC_SCRIPT = os.path.join(HERE, "codac_vector.py")
SOURCE = benchlib.source_fingerprint()   # taken at import: the code that is timed
TARGET = 10.0                            # issue 13: codac / boundfit, CPU median
ROW_TARGET = 2.0                         # issue 13: 2-output / 1-output cost per row

SEED = 13
E = 0.01
NOMINAL_L = (1.0, 0.6, 0.3)
TRUE_L_FACTOR = (1.02, 0.985, 1.03)
TRUE_D = (0.01, -0.02, 0.015)
TRUE_BASE = (0.03, -0.02)
N_GRID = (20, 200, 2000)
QUICK_N = (20,)                          # --quick: the arms (the rows: 20 and 200)
QUICK_ROWS_N = (20, 200)


@dataclass(frozen=True)
class Arm:
    name: str
    index: int                   # in the seed
    n: int
    offsets: bool
    base: bool
    eps: tuple                   # the two eps of the grid
    quick_eps: float

    def model(self):
        return planar_arm(self.n, offsets=self.offsets, base=self.base)

    def truth(self) -> dict:
        t = {f"L{i + 1}": NOMINAL_L[i] * TRUE_L_FACTOR[i] for i in range(self.n)}
        if self.offsets:
            t.update({f"d{i + 1}": TRUE_D[i] for i in range(self.n)})
        if self.base:
            t.update({"x0": TRUE_BASE[0], "y0": TRUE_BASE[1]})
        return t

    def box(self) -> dict:
        b = {f"L{i + 1}": (0.9 * NOMINAL_L[i], 1.1 * NOMINAL_L[i]) for i in range(self.n)}
        if self.offsets:
            b.update({f"d{i + 1}": (-0.1, 0.1) for i in range(self.n)})
        if self.base:
            b.update({"x0": (-0.1, 0.1), "y0": (-0.1, 0.1)})
        return b


ARMS = [Arm("2R", 0, 2, True, False, (2e-3, 1e-3), 4e-3),
        Arm("3R", 1, 3, True, False, (1e-2, 5e-3), 1e-2),
        Arm("3R-base", 2, 3, False, True, (2e-3, 1e-3), 4e-3)]
BY_NAME = {a.name: a for a in ARMS}
DEFAULT_ARMS = ["2R", "3R"]              # 3R-base on request (--only 3R-base)


@dataclass
class Case:
    """An arm, N poses and eps, with its data."""
    arm: Arm
    N: int
    eps: float
    model: object = None
    q: dict = None
    xy: dict = None                      # the measurements
    data: object = None

    @classmethod
    def of(cls, arm: Arm, N: int, eps: float) -> "Case":
        case = cls(arm, N, eps, arm.model())
        rng = np.random.default_rng((SEED, arm.index, N))
        case.q = {f"q{i}": rng.uniform(-np.pi, np.pi, N) for i in range(1, arm.n + 1)}
        x, y = case.model(**case.q, **arm.truth())
        case.xy = {"x": x + rng.uniform(-E, E, N), "y": y + rng.uniform(-E, E, N)}
        case.data = Data(case.q, y=case.xy, error=E)
        return case

    @property
    def label(self) -> str:
        return f"{self.arm.name}, N={self.N}, eps={self.eps:g}"

    def job(self, eps_list: list[float], points: np.ndarray) -> dict:
        y_lo, y_hi, _, _ = self.data.output_targets(self.model.outputs)
        return {"n": self.arm.n, "offsets": self.arm.offsets, "base": self.arm.base,
                "params": list(self.model.params),
                "q": [self.q[f"q{i}"].tolist() for i in range(1, self.arm.n + 1)],
                "y_lo": np.asarray(y_lo).tolist(), "y_hi": np.asarray(y_hi).tolist(),
                "box": [list(self.arm.box()[p]) for p in self.model.params],
                "eps": eps_list, "check_points": points.tolist()}


def run_boundfit(mdl, data, box, eps, threads=None):
    """(CPU seconds, wall seconds, FeasibleSet) of one feasible_set call; the CPU time is
    the process's, summed over the threads."""
    t0, w0 = time.process_time(), time.perf_counter()
    res = feasible_set(mdl, data, box, eps=eps, max_boxes=10**7, threads=threads)
    return time.process_time() - t0, time.perf_counter() - w0, res


def check_points(case: Case, n: int = 3) -> np.ndarray:
    """n points of the arm's box (bench_suite.box_points)."""
    return box_points(np.array([case.arm.box()[p] for p in case.model.params]), n)


def boundfit_values(case: Case, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """boundfit's enclosures (lo, hi) of x and y at the points, shape (P, 2, N)."""
    lo, hi = [], []
    for x in points:
        leaves = dict(case.q)
        leaves.update({p: iv.IntervalArray(np.full(case.N, v), np.full(case.N, v))
                       for p, v in zip(case.model.params, x)})
        out = case.model(**leaves)
        lo.append([np.broadcast_to(r.lo, (case.N,)) for r in out])
        hi.append([np.broadcast_to(r.hi, (case.N,)) for r in out])
    return np.array(lo), np.array(hi)


# --- codac (worker subprocess) ------------------------------------------------------------

def process_cpu(pid: int) -> float | None:
    """CPU seconds (user + system) used so far by process pid (Linux /proc), or None."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            fields = f.read().rsplit(")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
    except (OSError, ValueError, IndexError):
        return None


class CodacWorker(benchlib.CodacProcess):
    """codac_vector.py running one case; pave(i, r) -> (build s, pave s) or None. A pave
    past the timeout is killed at once, and the CPU time the worker had spent on that
    request (build and pave) is kept in ``killed_cpu``."""

    def __init__(self, job: dict, tmp: str, timeout: float):
        self.tmp, self.busy, self.cpu_start, self.killed_cpu = tmp, False, None, None
        super().__init__(CODAC_SCRIPT, job, os.path.join(tmp, "job.json"), tmp, timeout)

    def request(self, words: str) -> tuple[float, float] | None:
        self.busy, self.cpu_start = True, process_cpu(self.proc.pid)
        try:
            return super().request(words)
        finally:
            self.busy = False

    def close(self) -> None:
        if self.busy and self.proc.poll() is None:          # a pave past the timeout
            cpu = process_cpu(self.proc.pid)
            self.killed_cpu = (cpu - self.cpu_start if None not in (cpu, self.cpu_start)
                               else None)
            self.proc.kill()
            self.proc.wait()
        super().close()

    def check_values(self) -> tuple[np.ndarray, np.ndarray]:
        with np.load(os.path.join(self.tmp, "check.npz")) as z:
            return z["lo"], z["hi"]

    def pave(self, i: int, r: int) -> tuple[float, float] | None:
        return self.request(f"pave {i} {r}")

    def paving(self, i: int) -> tuple[dict, str]:
        with np.load(os.path.join(self.tmp, f"pave_{i}.npz")) as z:
            return summary(z["inner"], z["bound"]), str(z["version"])


# --- one grid point ---------------------------------------------------------------------

EQUAL_EPS, EQUAL_WIDTH = 0, 1


@dataclass
class Result:
    case: Case
    eps_c: float = 0.0
    bf_times: list = field(default_factory=list)
    bf_wall: list = field(default_factory=list)
    bf: dict | None = None
    status: str = ""
    processed: int = 0
    same_paving: bool = True
    cd_times: list = field(default_factory=lambda: [[], []])
    cd_build: list = field(default_factory=lambda: [[], []])
    cd: list = field(default_factory=lambda: [None, None])
    cd_skipped: list = field(default_factory=lambda: [None, None])   # why, or None
    cd_killed_cpu: list = field(default_factory=lambda: [None, None])  # CPU s at the kill
    check: str = "n/a"
    version: str = ""

    @property
    def eps_list(self) -> list[float]:
        return [self.case.eps, self.eps_c]


def check_formulas(res: Result, worker: CodacWorker, points: np.ndarray) -> None:
    """codac's and boundfit's enclosures of x and y at the check points must meet."""
    formulas_meet(res, worker.check_values(), boundfit_values(res.case, points),
                  res.case.label)


TIMED_OUT: dict = {}      # (arm, N) -> (eps, CPU s at the kill) of codac runs killed


def run_point(case: Case, args, have_codac: bool) -> Result:
    res = Result(case)
    box = case.arm.box()
    _, _, fs = run_boundfit(case.model, case.data, box, case.eps)          # warm-up
    res.bf, res.status = summary(fs.inner, fs.boundary), fs.status
    res.processed = int(fs.meta.get("boxes_processed", 0))
    res.eps_c = res.bf["max_width"] if res.bf["max_width"] > 0 else case.eps
    with tempfile.TemporaryDirectory(prefix="bench_vector_") as tmp:
        worker = None
        if have_codac:
            points = check_points(case)
            worker = CodacWorker(case.job(res.eps_list, points), tmp, args.codac_timeout)
            check_formulas(res, worker, points)
        for r in range(args.rounds):
            if r == 0 or sum(res.bf_times) < args.budget:
                dt, wall, fs = run_boundfit(case.model, case.data, box, case.eps)
                res.bf_times.append(dt)
                res.bf_wall.append(wall)
                if r == 0:
                    res.same_paving &= same_boxes(res.bf, summary(fs.inner, fs.boundary))
            for i in (EQUAL_EPS, EQUAL_WIDTH):
                worker = codac_round(res, worker, i, r, tmp, args)
        if worker is not None:
            worker.close()
    return res


def codac_round(res: Result, worker, i, r, tmp, args):
    """One codac pave of setting i (restarting the worker after a timeout)."""
    if worker is None or res.cd_skipped[i] is not None:
        return worker
    if res.cd_times[i] and sum(res.cd_times[i]) + sum(res.cd_build[i]) >= args.budget:
        return worker                                    # its budget is spent
    case = res.case
    key, eps = (case.arm.name, case.N), res.eps_list[i]
    if key in TIMED_OUT and eps <= TIMED_OUT[key][0]:    # the same data, finer: slower still
        res.cd_skipped[i] = (f"> {args.codac_timeout:g} s: not run, eps "
                             f"{TIMED_OUT[key][0]:.3g} timed out")
        res.cd_killed_cpu[i] = TIMED_OUT[key][1]
        return worker
    if worker.proc.poll() is not None:                   # killed by an earlier timeout
        worker = CodacWorker(case.job(res.eps_list, check_points(case)), tmp,
                             args.codac_timeout)
    out = worker.pave(i, 0 if res.cd[i] is None else r)
    if out is None:
        res.cd_killed_cpu[i] = worker.killed_cpu
        res.cd_skipped[i] = f"> {args.codac_timeout:g} s" + (
            f", killed at {worker.killed_cpu:.1f} s CPU" if worker.killed_cpu else "")
        TIMED_OUT[key] = (max(eps, TIMED_OUT.get(key, (0.0,))[0]), worker.killed_cpu)
        if i == EQUAL_EPS and res.eps_c <= case.eps and res.cd_skipped[EQUAL_WIDTH] is None:
            res.cd_skipped[EQUAL_WIDTH] = (f"> {args.codac_timeout:g} s: not run, eps "
                                           f"{eps:.3g} timed out")
            res.cd_killed_cpu[EQUAL_WIDTH] = worker.killed_cpu
        return worker
    res.cd_build[i].append(out[0])
    res.cd_times[i].append(out[1])
    if res.cd[i] is None:
        res.cd[i], res.version = worker.paving(i)
    return worker


# --- 2-output against 1-output, per row ---------------------------------------------------

@model(inputs=["q1", "q2"], params=["L1", "L2", "d1", "d2"], outputs=["x"])
def arm2_x(q1, q2, L1, L2, d1, d2):
    """x alone of planar_arm(2, offsets=True), written as planar_arm writes it."""
    readings, offset = q1, d1
    x = L1 * cos(readings + offset)
    readings, offset = readings + q2, offset + d2
    return x + L2 * cos(readings + offset)


@dataclass
class RowResult:
    case: Case
    times: dict = field(default_factory=lambda: {"xy": [], "x": []})
    processed: dict = field(default_factory=dict)
    boxes: dict = field(default_factory=dict)
    status: dict = field(default_factory=dict)

    def cost(self, which: str, how) -> float:
        """CPU seconds per (box processed x row)."""
        return how(self.times[which]) / (self.processed[which] * self.case.N)


def run_rows(case: Case, args) -> RowResult:
    out = RowResult(case)
    box = case.arm.box()
    data_x = Data(case.q, y=case.xy["x"], error=E)
    runs = {"xy": (case.model, case.data), "x": (arm2_x, data_x)}
    for which, (mdl, data) in runs.items():                 # warm-up, and the counts
        _, _, fs = run_boundfit(mdl, data, box, case.eps, threads=1)
        out.processed[which] = int(fs.meta["boxes_processed"])
        out.boxes[which] = (fs.inner.shape[0], fs.boundary.shape[0])
        out.status[which] = fs.status
    for _ in range(args.rounds):
        for which, (mdl, data) in runs.items():
            dt, _, fs = run_boundfit(mdl, data, box, case.eps, threads=1)
            if int(fs.meta["boxes_processed"]) != out.processed[which]:
                raise RuntimeError(f"{case.label} ({which}): boxes processed changed")
            out.times[which].append(dt)
    return out


# --- tables -------------------------------------------------------------------------------

def ratio_bound(res: Result, i: int) -> float | None:
    """A lower bound on codac / boundfit (median) for a codac setting that timed out:
    the CPU codac had spent when killed, less its separator build (the largest measured at
    this point, 0 if none), over boundfit's median."""
    cpu = res.cd_killed_cpu[i]
    if cpu is None or not res.bf_times:
        return None
    builds = res.cd_build[EQUAL_EPS] + res.cd_build[EQUAL_WIDTH]
    return max(cpu - (max(builds) if builds else 0.0), 0.0) / statistics.median(res.bf_times)


def point_cells(res: Result) -> list[str]:
    c = res.case
    return [c.arm.name, str(len(c.model.params)), str(c.N), f"{c.eps:g}"]


TIMING_HEADERS = ["arm", "n", "N", "eps", "eps_c", "rounds bf, codac eps, eps_c",
                  "bf CPU min / med", "bf wall min / med",
                  "codac eps: CPU min / med", "codac/bf med / min (eps)",
                  "codac eps_c: CPU min / med", "codac/bf med / min (eps_c)",
                  "codac build min / med"]


def timing_row(res: Result) -> list[str]:
    med = statistics.median
    rounds = ", ".join(str(len(t)) for t in (res.bf_times, *res.cd_times))
    cells = point_cells(res) + [f"{res.eps_c:.3g}", rounds, fmt_mm(res.bf_times),
                                fmt_mm(res.bf_wall)]
    for i in (EQUAL_EPS, EQUAL_WIDTH):
        if res.cd_skipped[i]:
            lb = ratio_bound(res, i)
            cells += [f"skipped ({res.cd_skipped[i]})",
                      "" if lb is None else f"> {fmt_ratio(lb)} (bound)"]
            continue
        cells.append(fmt_mm(res.cd_times[i]))
        cells.append(fmt_ratio(ratio(res.cd_times[i], res.bf_times, med)) + " / "
                     + fmt_ratio(ratio(res.cd_times[i], res.bf_times, min)))
    builds = res.cd_build[EQUAL_WIDTH] or res.cd_build[EQUAL_EPS]
    cells.append(fmt_mm(builds) if builds else "")
    return cells


SET_HEADERS = ["arm", "n", "N", "eps", "bf status", "boxes in / bd: bf",
               "boxes: codac eps", "boxes: codac eps_c", "bf boxes processed",
               "widest / eps: bf, codac eps, codac eps_c", "bd vol bf", "bd vol codac eps",
               "bd vol codac eps_c", "formula check", "bf paving same every call"]


def set_row(res: Result) -> list[str]:
    bf, eps = res.bf, res.case.eps
    widths = ", ".join("n/a" if s is None else f"{s['max_width'] / eps:.3f}"
                       for s in (bf, *res.cd))
    vols = ["n/a" if s is None else fmt_v(s["boundary_volume"]) for s in res.cd]
    return point_cells(res) + [res.status, boxes_cell(bf), *(boxes_cell(s) for s in res.cd),
                               str(res.processed), widths, fmt_v(bf["boundary_volume"]),
                               *vols, res.check, "yes" if res.same_paving else "NO"]


TARGET_HEADERS = ["arm", "n", "N", "eps", "eps_c: codac/bf med", "bd vol bf / codac (eps_c)",
                  "hull ⊆ codac (eps_c)", f"equal width: ≥ {TARGET:g}x, vol ≤, hull ⊆",
                  "eps: codac/bf med", "bd vol bf / codac (eps)", "hull ⊆ codac (eps)",
                  f"equal eps: ≥ {TARGET:g}x, vol ≤, hull ⊆"]


def verdict(res: Result, i: int) -> list[str]:
    if res.cd_skipped[i]:
        lb = ratio_bound(res, i)
        speed = ("" if lb is None else
                 f"speed {'met' if lb >= TARGET else 'unknown'} (> {fmt_ratio(lb)}); ")
        return ["" if lb is None else f"> {fmt_ratio(lb)}", "", "",
                f"n/a: {speed}codac {res.cd_skipped[i]}"]
    return comparison_cells(res, i, TARGET, "{:.2f}")


def target_row(res: Result) -> list[str]:
    return point_cells(res) + verdict(res, EQUAL_WIDTH) + verdict(res, EQUAL_EPS)


ROW_HEADERS = ["N", "eps", "boxes in / bd: (x, y)", "boxes in / bd: x only",
               "processed: (x, y)", "processed: x only", "CPU min / med: (x, y)",
               "CPU min / med: x only", "ns per box·row: (x, y) med", "ns per box·row: x med",
               "(x, y) / x per box·row med / min", f"≤ {ROW_TARGET:g}x"]


def row_row(rr: RowResult) -> list[str]:
    med = statistics.median
    r_med = rr.cost("xy", med) / rr.cost("x", med)
    r_min = rr.cost("xy", min) / rr.cost("x", min)
    status = "" if set(rr.status.values()) == {"complete"} else f" ({rr.status})"
    return [str(rr.case.N), f"{rr.case.eps:g}" + status,
            "{} / {}".format(*rr.boxes["xy"]), "{} / {}".format(*rr.boxes["x"]),
            str(rr.processed["xy"]), str(rr.processed["x"]),
            fmt_mm(rr.times["xy"]), fmt_mm(rr.times["x"]),
            f"{rr.cost('xy', med) * 1e9:.1f}", f"{rr.cost('x', med) * 1e9:.1f}",
            f"{r_med:.2f}x / {r_min:.2f}x", "yes" if r_med <= ROW_TARGET else "no"]


def print_report(results, rows, args, version: str, wall: float) -> None:
    md = args.markdown
    pre = "    " if md else ""
    h = "### " if md else "== "
    print(f"{pre}machine: {machine()}")
    print(f"{pre}code: {SOURCE}")
    print(f"{pre}codac: {version}; rounds {args.rounds} (fewer once a setting has spent "
          f"{args.budget:g} s CPU on a point); codac timeout {args.codac_timeout:g} s; "
          f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}")
    print(f"{pre}command: python benchmarks/bench_vector.py {' '.join(sys.argv[1:])}\n")
    if results:
        print(h + f"Time of the paving call (min / median of up to {args.rounds} "
              "interleaved rounds): CPU, and boundfit's wall; ratios codac / boundfit CPU; "
              "eps_c = boundfit's widest boundary box\n")
        benchlib.print_table(TIMING_HEADERS, [timing_row(r) for r in results], md)
        print()
        print(h + "Pavings: boxes (inner / boundary), widest boundary box / eps, boundary "
              "volumes\n")
        benchlib.print_table(SET_HEADERS, [set_row(r) for r in results], md)
        print()
        print(h + f"Targets: ≥ {TARGET:g}x codac's CPU time (median), boundary volume ≤ "
              "codac's, hull inside codac's (strict), at equal final width (codac at eps_c) "
              "and at equal eps\n")
        benchlib.print_table(TARGET_HEADERS, [target_row(r) for r in results], md)
        print()
    if rows:
        print(h + f"2R arm, the (x, y) model against x alone: CPU per box processed per row "
              f"(threads=1, min / median of {args.rounds} interleaved rounds); the x-only "
              "set is larger and its boxes are not the same, so compare per box·row\n")
        benchlib.print_table(ROW_HEADERS, [row_row(r) for r in rows], md)
        print()
    print(f"{pre}total wall time {wall:.0f} s; {machine().split('; ')[-1]} at the end")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true",
                    help="a smoke run (seconds): 2R only, N = 20 (rows: 20 and 200), one "
                    "coarse eps, 2 rounds")
    ap.add_argument("--rounds", type=int, default=None, help="interleaved rounds (5)")
    ap.add_argument("--markdown", action="store_true", help="tables in Markdown")
    ap.add_argument("--no-codac", action="store_true", help="boundfit only")
    ap.add_argument("--codac-timeout", type=float, default=60.0,
                    help="skip a codac setting whose pave exceeds this (CPU ~ wall, s)")
    ap.add_argument("--budget", type=float, default=8.0,
                    help="a setting starts no new round on a point once its calls there "
                    "have taken this many CPU seconds (at least one round)")
    ap.add_argument("--only", default="", help="ARM[,ARM]: only these arms "
                    f"({', '.join(BY_NAME)})")
    ap.add_argument("--n", default="", help="N[,N]: only these numbers of poses")
    ap.add_argument("--parts", default="arms,rows", help="arms (vs codac), rows (2 vs 1 "
                    "output), or both")
    args = ap.parse_args()
    if args.rounds is None:
        args.rounds = 2 if args.quick else 5
    t_start = time.perf_counter()
    names = [n for n in args.only.split(",") if n] or (["2R"] if args.quick else DEFAULT_ARMS)
    unknown = [n for n in names if n not in BY_NAME]
    if unknown:
        sys.exit(f"unknown arms {unknown}; known: {', '.join(BY_NAME)}")
    n_given = [int(v) for v in args.n.split(",") if v]
    n_grid = n_given or (QUICK_N if args.quick else N_GRID)
    n_rows = n_given or (QUICK_ROWS_N if args.quick else N_GRID)
    parts = set(args.parts.split(","))
    version = codac_version(args.no_codac)
    results, rows = [], []
    if "arms" in parts:
        for name in names:
            arm = BY_NAME[name]
            for N in n_grid:
                for eps in ((arm.quick_eps,) if args.quick else arm.eps):
                    case = Case.of(arm, N, eps)
                    results.append(run_point(case, args, version is not None))
                    print(f"  {case.label}: done ({time.perf_counter() - t_start:.0f} s)",
                          file=sys.stderr, flush=True)
    if "rows" in parts:
        arm = BY_NAME["2R"]
        for N in n_rows:
            case = Case.of(arm, N, arm.quick_eps if args.quick else arm.eps[0])
            rows.append(run_rows(case, args))
            print(f"  rows {case.label}: done ({time.perf_counter() - t_start:.0f} s)",
                  file=sys.stderr, flush=True)
    print_report(results, rows, args, version or "not available",
                 time.perf_counter() - t_start)


if __name__ == "__main__":
    main()
