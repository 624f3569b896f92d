#!/usr/bin/env python3
"""The literature suite (suite.py): boundfit's feasible_set against codac 2's pave, side by
side in the same run.

For every problem, S = {p in box : f(x_k, p) in [y_lo_k, y_hi_k] for all k (all but q with
outliers = q)} is paved by both libraries from the same doubles:

* boundfit: ``feasible_set(model, Data(inputs, y_lo=..., y_hi=...), box, eps, outliers=q)``,
  the model traced from the problem's formula; in this process;
* codac: one ``SepInverse`` per measurement combined by one ``SepInter`` (``SepQInter(q, .)``
  for q > 0), ``pave(box, sep, eps)``; in a worker subprocess (codac_suite.py), because
  ``import codac`` switches the whole process to upward rounding for good. Volumes, hulls and
  widths of both pavings are computed here, in round-to-nearest.

Equal final width: boundfit bisects until boxes are no wider than eps and then halves most
eps-boxes once more (along one side), so its widest boundary box ends up anywhere between
about eps/2 and eps, while codac's pave stops at boxes no wider than its eps. So the
widest boundary box boundfit actually reaches is measured first, in this process, from the
warm-up call's paving: eps_c = the max over the boundary boxes and the dimensions of
hi - lo (round-to-nearest; eps_c = eps when there is no boundary box). codac is then run
at eps (equal eps) and at eps_c (equal final width: codac's boxes end no wider than
boundfit's widest). The widest boundary box of each of the three pavings is measured and
reported; the target column uses the equal-width run, and the equal-eps run is judged the
same way beside it. Every suite problem has one eps for all its parameters; codac's pave
takes a single width, so a per-parameter eps would need the same rule per dimension (the
max over the boxes of each dimension's width) and a rescaled box for codac: not
implemented (the script refuses a per-parameter eps).

Timing: CPU time (time.process_time) of the paving call only: boundfit's feasible_set here
(after one warm-up call of the same problem), codac's pave inside the worker (and its
separator build, separately). R interleaved rounds per problem (boundfit, boundfit with
threads=1, codac at eps, codac at eps_c, boundfit, ...), min and median of each; the ratios
are codac / boundfit (boundfit with its default threads). boundfit's CPU time is the
process's, summed over its threads when the C contractor runs several (codac's pave is
single-threaded, CPU ~ wall). Wall times (time.perf_counter) of boundfit with the default
threads and with threads=1 are reported too, with the wall-clock speed-up of the default
over threads=1 (a speed-up shows in wall time, not in CPU time). A codac pave over
--codac-timeout seconds is killed and that setting skipped for the problem (reported).

Before timing, the formulas are checked once: codac's enclosure of every f_k at a few points
of the box (computed in the worker) must intersect boundfit's (computed here).

Usage:
  python benchmarks/bench_suite.py [--quick] [--rounds R] [--only NAME[,NAME]] [--markdown]
                                   [--no-codac] [--codac-timeout T]
"""

from __future__ import annotations

import argparse
import inspect
import os
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field

import numpy as np

from boundfit import Data, cos, exp, feasible_set, log, model, sin, sqrt, sqr
from boundfit import interval as iv
import benchlib
from benchlib import fmt_mm, fmt_v, machine
import suite

HERE = os.path.dirname(os.path.abspath(__file__))
CODAC_SCRIPT = os.path.join(HERE, "codac_suite.py")
SOURCE = benchlib.source_fingerprint()   # taken at import: the code that is timed
HAS_THREADS = "threads" in inspect.signature(feasible_set).parameters
try:
    from boundfit.paving.sivia import default_threads
    DEFAULT_THREADS = default_threads()
except ImportError:
    DEFAULT_THREADS = "n/a"
TARGET = 30.0                            # issue 12: codac / boundfit, CPU median
THREADS_TARGET = 1.6                     # issue 12: wall speed-up of threads on 2 cores


class BoundfitMath:
    """The math namespace of suite.py's formulas, on boundfit's traced expressions."""
    exp, log, sin, cos, sqrt, sqr = exp, log, sin, cos, sqrt, sqr


def make_model(prob: suite.Problem):
    """The problem's formula as a boundfit @model (inputs then params, by name)."""
    names = list(prob.inputs) + list(prob.params)

    def func(**values):
        return prob.formula(BoundfitMath, **values)
    func.__name__ = prob.name
    func.__signature__ = inspect.Signature(
        [inspect.Parameter(n, inspect.Parameter.POSITIONAL_OR_KEYWORD) for n in names])
    return model(inputs=prob.inputs, params=prob.params)(func)


@dataclass
class Case:
    """A problem with its data, model and boundfit Data."""
    prob: suite.Problem
    eps: float
    inputs: dict
    y_lo: np.ndarray
    y_hi: np.ndarray
    model: object = None
    data: object = None

    @classmethod
    def of(cls, prob: suite.Problem, eps: float) -> "Case":
        if not isinstance(eps, (int, float)):
            raise TypeError(f"{prob.name}: one eps for all parameters only (codac's pave "
                            f"takes a single width), got {eps!r}")
        inputs, y_lo, y_hi = prob.make_data()
        case = cls(prob, eps, inputs, np.asarray(y_lo, float), np.asarray(y_hi, float))
        case.model = make_model(prob)
        bf_inputs = {k: iv.IntervalArray(v[0], v[1]) if isinstance(v, tuple) else v
                     for k, v in inputs.items()}
        case.data = Data(inputs=bf_inputs, y_lo=case.y_lo, y_hi=case.y_hi)
        return case

    @property
    def box(self) -> dict:
        return dict(zip(self.prob.params, self.prob.box))

    def job(self, eps_list: list[float], points: np.ndarray) -> dict:
        inputs = {k: ({"lo": v[0].tolist(), "hi": v[1].tolist()} if isinstance(v, tuple)
                      else np.asarray(v).tolist()) for k, v in self.inputs.items()}
        return {"problem": self.prob.name, "params": list(self.prob.params), "inputs": inputs,
                "y_lo": self.y_lo.tolist(), "y_hi": self.y_hi.tolist(),
                "box": [list(b) for b in self.prob.box], "outliers": self.prob.outliers,
                "eps": eps_list, "check_points": points.tolist()}


# --- summaries of a paving (round-to-nearest, here) -------------------------------------

def summary(inner: np.ndarray, boundary: np.ndarray) -> dict:
    """Box counts, volumes, outer hull and the widest boundary box."""
    def volume(b):
        return float(np.prod(b[:, :, 1] - b[:, :, 0], axis=1).sum()) if b.size else 0.0
    outer = np.concatenate([inner, boundary])
    hull = (None if outer.shape[0] == 0 else
            np.stack([outer[:, :, 0].min(axis=0), outer[:, :, 1].max(axis=0)], axis=1))
    width = float((boundary[:, :, 1] - boundary[:, :, 0]).max()) if boundary.size else 0.0
    return {"n_inner": int(inner.shape[0]), "n_boundary": int(boundary.shape[0]),
            "inner_volume": volume(inner), "boundary_volume": volume(boundary),
            "hull": hull, "max_width": width}


def hull_excess(h, ref) -> tuple[float, float]:
    """(how far hull h sticks out of hull ref at most, the same in ulps of the bound of ref
    it passes); (0, 0) when h is inside ref (no tolerance)."""
    if h is None:
        return 0.0, 0.0
    if ref is None:
        return float("inf"), float("inf")
    out = np.concatenate([ref[:, 0] - h[:, 0], h[:, 1] - ref[:, 1]])
    ulps = out / np.spacing(np.abs(np.concatenate([ref[:, 0], ref[:, 1]])))
    return float(max(0.0, out.max())), float(max(0.0, ulps.max()))


# --- boundfit -----------------------------------------------------------------------------

def run_boundfit(case: Case, threads: int | None = None):
    """(CPU seconds, wall seconds, FeasibleSet) of one feasible_set call. The CPU time is
    the whole process's: with threads, the sum over the threads."""
    kw = {} if threads is None else {"threads": threads}
    t0, w0 = time.process_time(), time.perf_counter()
    res = feasible_set(case.model, case.data, box=case.box, eps=case.eps,
                       outliers=case.prob.outliers, max_boxes=10**7, **kw)
    return time.process_time() - t0, time.perf_counter() - w0, res


def check_points(case: Case, n: int = 3) -> np.ndarray:
    """n points of the problem's box (box_points)."""
    return box_points(np.array(case.prob.box), n)


def box_points(box: np.ndarray, n: int = 3) -> np.ndarray:
    """n points of the (d, 2) box (fixed: at 1/4, 1/2, 3/4 of each side, shifted per
    parameter), where codac's and boundfit's formulas are compared."""
    fr = np.array([[(0.25 + 0.5 * ((i + j) % n) / max(n - 1, 1)) for j in range(len(box))]
                   for i in range(n)])
    return box[:, 0] + fr * (box[:, 1] - box[:, 0])


def boundfit_values(case: Case, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """boundfit's enclosures (lo, hi) of every f_k at the points, shape (P, N)."""
    lo, hi = [], []
    for x in points:
        leaves = {k: iv.IntervalArray(v[0], v[1]) if isinstance(v, tuple) else v
                  for k, v in case.inputs.items()}
        leaves.update({p: iv.IntervalArray(np.full(case.data.n, v), np.full(case.data.n, v))
                       for p, v in zip(case.prob.params, x)})
        r = case.model(**leaves)
        lo.append(np.broadcast_to(r.lo, (case.data.n,)))
        hi.append(np.broadcast_to(r.hi, (case.data.n,)))
    return np.array(lo), np.array(hi)


# --- codac (worker subprocess) ------------------------------------------------------------

class CodacWorker(benchlib.CodacProcess):
    """codac_suite.py running one problem; pave(i, r) -> (build s, pave s) or None."""

    def __init__(self, job: dict, tmp: str, timeout: float):
        self.tmp = tmp
        super().__init__(CODAC_SCRIPT, job, os.path.join(tmp, "job.json"), tmp, timeout)

    def check_values(self) -> tuple[np.ndarray, np.ndarray]:
        with np.load(os.path.join(self.tmp, "check.npz")) as z:
            return z["lo"], z["hi"]

    def pave(self, i: int, r: int) -> tuple[float, float] | None:
        return self.request(f"pave {i} {r}")

    def paving(self, i: int) -> tuple[dict, str]:
        with np.load(os.path.join(self.tmp, f"pave_{i}.npz")) as z:
            return summary(z["inner"], z["bound"]), str(z["version"])


# --- one problem ----------------------------------------------------------------------------

EQUAL_EPS, EQUAL_WIDTH = 0, 1        # the two codac settings: eps, and eps_c


@dataclass
class Result:
    case: Case
    eps_c: float = 0.0                                   # boundfit's widest boundary box
    bf_times: list = field(default_factory=list)
    bf_wall: list = field(default_factory=list)
    bf1_times: list = field(default_factory=list)        # threads=1, when available
    bf1_wall: list = field(default_factory=list)
    bf: dict | None = None
    status: str = ""
    same_paving: bool = True                             # every timed call = the warm-up's
    cd_times: list = field(default_factory=lambda: [[], []])      # pave, per setting
    cd_build: list = field(default_factory=lambda: [[], []])
    cd: list = field(default_factory=lambda: [None, None])       # summaries
    cd_skipped: list = field(default_factory=lambda: [None, None])
    check: str = "n/a"
    version: str = ""

    @property
    def eps_list(self) -> list[float]:
        return [self.case.eps, self.eps_c]


def check_formulas(res: Result, worker: CodacWorker, points: np.ndarray) -> None:
    """codac's and boundfit's enclosures of every f_k at the check points must meet."""
    formulas_meet(res, worker.check_values(), boundfit_values(res.case, points),
                  res.case.prob.name)


def formulas_meet(res, codac: tuple, boundfit: tuple, label: str) -> None:
    """codac's and boundfit's enclosures ((lo, hi) arrays of the same shape) must meet
    everywhere; res.check = "yes" where they do."""
    (c_lo, c_hi), (b_lo, b_hi) = codac, boundfit
    meet = np.maximum(c_lo, b_lo) <= np.minimum(c_hi, b_hi)
    if not meet.all():
        raise RuntimeError(f"{label}: codac and boundfit evaluate the formula "
                           f"differently at {int((~meet).sum())} of {meet.size} values")
    res.check = "yes"


def same_boxes(a: dict, b: dict) -> bool:
    return (a["n_inner"], a["n_boundary"], a["max_width"], a["boundary_volume"]) == \
        (b["n_inner"], b["n_boundary"], b["max_width"], b["boundary_volume"])


def run_problem(case: Case, args, have_codac: bool) -> Result:
    """Warm-up (which measures eps_c), then R interleaved rounds of boundfit (default
    threads, threads=1) and codac (eps, eps_c)."""
    res = Result(case)
    _, _, fs = run_boundfit(case)                        # warm-up, same problem
    res.bf, res.status = summary(fs.inner, fs.boundary), fs.status
    res.eps_c = res.bf["max_width"] if res.bf["max_width"] > 0 else case.eps
    with tempfile.TemporaryDirectory(prefix="bench_suite_") as tmp:
        worker = None
        if have_codac:
            points = check_points(case)
            worker = CodacWorker(case.job(res.eps_list, points), tmp, args.codac_timeout)
            check_formulas(res, worker, points)
        for r in range(args.rounds):
            dt, wall, fs = run_boundfit(case)
            res.bf_times.append(dt)
            res.bf_wall.append(wall)
            if HAS_THREADS:
                dt1, wall1, fs1 = run_boundfit(case, threads=1)
                res.bf1_times.append(dt1)
                res.bf1_wall.append(wall1)
                if r == 0:
                    res.same_paving &= same_boxes(res.bf, summary(fs1.inner, fs1.boundary))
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
    case = res.case
    if worker.proc.poll() is not None:                   # killed by an earlier timeout
        worker = CodacWorker(case.job(res.eps_list, check_points(case)), tmp,
                             args.codac_timeout)
    out = worker.pave(i, 0 if res.cd[i] is None else r)
    if out is None:
        res.cd_skipped[i] = f"> {args.codac_timeout:g} s"
        if i == EQUAL_EPS and res.eps_c <= case.eps:     # eps_c is finer: slower still
            res.cd_skipped[EQUAL_WIDTH] = f"> {args.codac_timeout:g} s at eps"
        return worker
    res.cd_build[i].append(out[0])
    res.cd_times[i].append(out[1])
    if res.cd[i] is None:
        res.cd[i], res.version = worker.paving(i)
    return worker


# --- tables -------------------------------------------------------------------------------

def ratio(cd: list, bf: list, how) -> float | None:
    return how(cd) / how(bf) if cd and bf else None


def eps_cell(c: Case) -> str:
    return f"{c.eps:g}" + (f", q={c.prob.outliers}" if c.prob.outliers else "")


def timing_row(res: Result) -> list[str]:
    p, c = res.case.prob, res.case
    med = statistics.median
    if HAS_THREADS:
        threads = [fmt_mm(res.bf1_times), fmt_mm(res.bf_wall), fmt_mm(res.bf1_wall),
                   benchlib.fmt_ratio(ratio(res.bf1_wall, res.bf_wall, med))]
    else:
        threads = ["n/a", fmt_mm(res.bf_wall), "n/a", "n/a"]
    cells = [p.name, str(c.data.n), str(len(p.params)), eps_cell(c), f"{res.eps_c:.6g}",
             fmt_mm(res.bf_times)] + threads
    for i in (EQUAL_EPS, EQUAL_WIDTH):
        if res.cd_skipped[i]:
            cells += [f"skipped ({res.cd_skipped[i]})", ""]
            continue
        cells.append(fmt_mm(res.cd_times[i]))
        cells.append(benchlib.fmt_ratio(ratio(res.cd_times[i], res.bf_times, med))
                     + " / " + benchlib.fmt_ratio(ratio(res.cd_times[i], res.bf_times, min)))
    builds = res.cd_build[EQUAL_WIDTH] or res.cd_build[EQUAL_EPS]
    cells.append(fmt_mm(builds) if builds else "")
    return cells


TIMING_HEADERS = ["problem", "N", "n", "eps", "eps_c", "bf CPU min / med",
                  "bf CPU min / med, threads=1", "bf wall min / med",
                  "bf wall min / med, threads=1", "threads speed-up (wall med)",
                  "codac eps: CPU min / med", "codac/bf med / min (eps)",
                  "codac eps_c: CPU min / med", "codac/bf med / min (eps_c)",
                  "codac build min / med"]

SET_HEADERS = ["problem", "boxes in / bd: bf", "boxes: codac eps", "boxes: codac eps_c",
               "widest bd box: bf (= eps_c)", "widest: codac eps", "widest: codac eps_c",
               "widest / eps: bf, codac eps, codac eps_c",
               "bd vol bf", "bd vol codac eps", "bd vol codac eps_c", "formula check",
               "bf paving same every call"]

TARGET_HEADERS = ["problem", "eps_c: codac/bf med", "bd vol bf / codac (eps_c)",
                  "hull ⊆ codac (eps_c)", f"equal width: ≥ {TARGET:g}x, vol ≤, hull ⊆",
                  "eps: codac/bf med", "bd vol bf / codac (eps)", "hull ⊆ codac (eps)",
                  f"equal eps: ≥ {TARGET:g}x, vol ≤, hull ⊆",
                  f"threads ≥ {THREADS_TARGET:g}x (wall, if threads=1 > 0.5 s)"]


def boxes_cell(s: dict | None) -> str:
    return "n/a" if s is None else f"{s['n_inner']} / {s['n_boundary']}"


def width_cell(s: dict | None) -> str:
    return "n/a" if s is None else f"{s['max_width']:.6g}"


def set_row(res: Result) -> list[str]:
    bf, eps = res.bf, res.case.eps
    widths = ", ".join("n/a" if s is None else f"{s['max_width'] / eps:.3f}"
                       for s in (bf, *res.cd))
    vols = ["n/a" if s is None else fmt_v(s["boundary_volume"]) for s in res.cd]
    return [res.case.prob.name, boxes_cell(bf), *(boxes_cell(s) for s in res.cd),
            width_cell(bf), *(width_cell(s) for s in res.cd), widths,
            fmt_v(bf["boundary_volume"]), *vols, res.check,
            "yes" if res.same_paving else "NO"]


def verdict(res: Result, i: int) -> list[str]:
    """[codac/bf med, volume ratio, hull cell, verdict with the misses] against codac
    setting i."""
    if res.cd_skipped[i]:
        return ["", "", "", f"n/a (codac skipped, {res.cd_skipped[i]})"]
    return comparison_cells(res, i, TARGET, "{:.1f}")


def comparison_cells(res, i: int, target: float, ratio_format: str) -> list[str]:
    """[codac/bf med, volume ratio, hull cell, verdict with the misses] of a result that
    codac setting i ran for (``res``: a suite or a vector-benchmark Result; ``target``:
    the speed-up asked; ``ratio_format``: the ratio in the verdict's miss)."""
    cd, bf = res.cd[i], res.bf
    if cd is None:
        return ["", "", "", "n/a (no codac)"]
    vol_ratio = (bf["boundary_volume"] / cd["boundary_volume"] if cd["boundary_volume"] > 0
                 else float("inf") if bf["boundary_volume"] > 0 else 1.0)
    excess, ulps = hull_excess(bf["hull"], cd["hull"])
    r_med = ratio(res.cd_times[i], res.bf_times, statistics.median)
    miss = []
    if r_med < target:
        miss.append(f"{ratio_format.format(r_med)}x, {target / r_med:.2f}x short")
    if bf["boundary_volume"] > cd["boundary_volume"]:
        miss.append(f"vol +{(vol_ratio - 1) * 100:.1f} %")
    if excess > 0.0:
        miss.append(f"hull out by {excess:.1e}")
    hull = "yes" if excess == 0.0 else f"no ({excess:.1e}, {ulps:.0f} ulp)"
    return [benchlib.fmt_ratio(r_med), f"{vol_ratio:.3f}", hull,
            "yes" if not miss else "no: " + "; ".join(miss)]


def threads_verdict(res: Result) -> str:
    if not HAS_THREADS or not res.bf1_wall:
        return "n/a"
    med = statistics.median
    s = ratio(res.bf1_wall, res.bf_wall, med)
    if med(res.bf1_wall) <= 0.5:
        return f"n/a (≤ 0.5 s; {benchlib.fmt_ratio(s)})"
    return ("yes" if s >= THREADS_TARGET else "no") + f" ({benchlib.fmt_ratio(s)})"


def target_row(res: Result) -> list[str]:
    return ([res.case.prob.name] + verdict(res, EQUAL_WIDTH) + verdict(res, EQUAL_EPS)
            + [threads_verdict(res)])


def print_report(results: list[Result], args, codac_version: str, wall: float) -> None:
    md = args.markdown
    pre = "    " if md else ""
    print(f"{pre}machine: {machine()}")
    print(f"{pre}code: {SOURCE}")
    print(f"{pre}codac: {codac_version}; rounds {args.rounds}; codac timeout "
          f"{args.codac_timeout:g} s; feasible_set threads=: "
          f"{'yes (default ' + str(DEFAULT_THREADS) + ')' if HAS_THREADS else 'no'}; "
          f"{time.strftime('%Y-%m-%d %H:%M %Z')}")
    print(f"{pre}command: python benchmarks/bench_suite.py {' '.join(sys.argv[1:])}\n")
    print(("### " if md else "== ") + "Time of the paving call (min / median of "
          f"{args.rounds} interleaved rounds): CPU, and boundfit's wall; ratios codac / "
          "boundfit CPU; eps_c = boundfit's widest boundary box\n")
    benchlib.print_table(TIMING_HEADERS, [timing_row(r) for r in results], md)
    print()
    print(("### " if md else "== ") + "Pavings: boxes (inner / boundary), widest boundary "
          "box (max over boxes and dimensions of hi - lo), boundary volumes\n")
    benchlib.print_table(SET_HEADERS, [set_row(r) for r in results], md)
    print()
    print(("### " if md else "== ") + f"Targets: ≥ {TARGET:g}x codac's CPU time (median), "
          "boundary volume ≤ codac's, hull inside codac's (strict), at equal final width "
          "(codac at eps_c) and at equal eps\n")
    benchlib.print_table(TARGET_HEADERS, [target_row(r) for r in results], md)
    print()
    print(f"{pre}total wall time {wall:.0f} s; {machine().split('; ')[-1]} at the end")


def codac_version(no_codac: bool) -> str | None:
    if no_codac:
        return None
    r = subprocess.run([sys.executable, "-c", "import codac; print(codac.__version__)"],
                       capture_output=True, text=True)
    return r.stdout.strip() if r.returncode == 0 else None


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true",
                    help="a subset of the problems at a coarser eps (under a minute)")
    ap.add_argument("--rounds", type=int, default=5, help="interleaved rounds per problem")
    ap.add_argument("--only", default="", help="NAME[,NAME]: only these problems")
    ap.add_argument("--markdown", action="store_true", help="tables in Markdown")
    ap.add_argument("--no-codac", action="store_true", help="boundfit only")
    ap.add_argument("--codac-timeout", type=float, default=60.0,
                    help="skip a codac setting whose pave exceeds this (CPU ~ wall, s)")
    args = ap.parse_args()
    t_start = time.perf_counter()
    names = [n for n in args.only.split(",") if n] or (
        list(suite.QUICK) if args.quick else [p.name for p in suite.PROBLEMS])
    unknown = [n for n in names if n not in suite.BY_NAME]
    if unknown:
        sys.exit(f"unknown problems {unknown}; known: {', '.join(suite.BY_NAME)}")
    version = codac_version(args.no_codac)
    results = []
    for name in names:
        prob = suite.BY_NAME[name]
        case = Case.of(prob, prob.quick_eps if args.quick else prob.eps)
        results.append(run_problem(case, args, version is not None))
        print(f"  {name}: done ({time.perf_counter() - t_start:.0f} s)", file=sys.stderr,
              flush=True)
    print_report(results, args, version or "not available", time.perf_counter() - t_start)


if __name__ == "__main__":
    main()
