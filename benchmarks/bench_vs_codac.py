#!/usr/bin/env python3
"""boundfit's feasible_set against codac 2's pave on the same bounded-error problems.

Problem (slider crank): measurements of the slider position
x_c(theta_k) = L1 cos(theta_k) + sqrt(L2^2 - (L1 sin(theta_k))^2) at N angles over one turn,
theta = np.linspace(0, 2 pi, N, endpoint=False), with the true L1 = 2, L2 = 6, plus noise
uniform in [-0.1, 0.1] (np.random.default_rng(seed), seeded afresh for every data set, so
one N gives the same data for every eps); the error is known to satisfy |e| <= 0.1. The
feasible set of (L1, L2) in the box [0, 10] x [0, 20] is paved to eps.

Both libraries get exactly the same constraints: boundfit's Data(y=y, error=0.1) reduces the
data to intervals f(theta_k, p) in [y_lo_k, y_hi_k] (rounded outward), and those y_lo, y_hi are
handed to codac (one codac.SepInverse per measurement, all combined by one codac.SepInter, paved
by codac.pave(box, sep, eps)). codac runs in a subprocess (benchmarks/codac_pave.py): importing
codac switches the process to upward rounding for good, so it is never imported here. Volumes
and hulls of both are computed here from the returned boxes (round-to-nearest).

Timings: CPU time (time.process_time) of the paving call only, R = --repeat interleaved
rounds per point (default 5): one warm-up call of feasible_set on the same point, then
boundfit, codac, boundfit, codac, ...; min and median of each are reported, and the ratios
are codac / boundfit, of the medians (and of the mins). boundfit runs in this process with
its default threads; its CPU time is the process's, summed over the C contractor's threads
(its wall time is reported too). codac runs in a worker subprocess (codac_pave.py, started
once per point), which times its separator build and its pave separately (single-threaded:
CPU ~ wall); the "pave" ratio uses codac's pave time only (the comparison least favourable
to boundfit, whose time includes its own set-up), "build + pave" adds the build. A codac
pave over --codac-timeout seconds is killed and the point reported as skipped, and so are
the finer eps of the same problem. No new round starts on a point once --budget seconds are
spent on it. The target column is issue 12's: at least 50x (CPU, median).

Variants for the number of parameters:

* 3 parameters: slider offset e, x_c = L1 cos t + sqrt(L2^2 - (L1 sin t - e)^2), true e = 0.5,
  e in [-2, 2];
* 4 parameters: also an encoder offset theta0 (t -> t + theta0), true theta0 = 0.05,
  theta0 in [-0.2, 0.2].

Usage:
  python benchmarks/bench_vs_codac.py [--quick] [--markdown] [--repeat R] [--seed S]
                                      [--codac-timeout T] [--budget B] [--no-codac]
                                      [--parts main,growth,params]
  python benchmarks/bench_vs_codac.py --write-reference [PATH]
      (codac on the slider crank, N = 50 and 500, eps = 1e-3: its outer hull, inner and boundary
      volumes, written to tests/data/codac_reference.json by default, for tests/test_vs_codac.py)
"""

from __future__ import annotations

import argparse
import datetime
import hashlib
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

from boundfit import Data, cos, feasible_set, model, sin, sqrt
import benchlib
from benchlib import fmt_mm, fmt_t, fmt_v, machine

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
CODAC_SCRIPT = os.path.join(HERE, "codac_pave.py")
REFERENCE = os.path.join(ROOT, "tests", "data", "codac_reference.json")

SEED = 12345
ERROR = 0.1
TRUE = {"L1": 2.0, "L2": 6.0, "e": 0.5, "theta0": 0.05}
BOXES = {"L1": (0.0, 10.0), "L2": (0.0, 20.0), "e": (-2.0, 2.0), "theta0": (-0.2, 0.2)}


SOURCE = benchlib.source_fingerprint()   # taken at import: the code that is timed
TARGET = 50.0      # issue 12: codac / boundfit, CPU time, median of the interleaved rounds
try:
    from boundfit.paving.sivia import default_threads
    DEFAULT_THREADS = default_threads()
except ImportError:
    DEFAULT_THREADS = "n/a"


# --- models ----------------------------------------------------------------------------

@model(inputs=["theta"], params=["L1", "L2"])
def slider2(theta, L1, L2):
    return L1 * cos(theta) + sqrt(L2**2 - (L1 * sin(theta))**2)


@model(inputs=["theta"], params=["L1", "L2", "e"])
def slider3(theta, L1, L2, e):
    return L1 * cos(theta) + sqrt(L2**2 - (L1 * sin(theta) - e)**2)


@model(inputs=["theta"], params=["L1", "L2", "e", "theta0"])
def slider4(theta, L1, L2, e, theta0):
    return L1 * cos(theta + theta0) + sqrt(L2**2 - (L1 * sin(theta + theta0) - e)**2)


MODELS = {"slider2": slider2, "slider3": slider3, "slider4": slider4}


def truth(kind: str, theta: np.ndarray) -> np.ndarray:
    """The noise-free positions (float numpy) for the true parameters."""
    L1, L2, e, t0 = TRUE["L1"], TRUE["L2"], TRUE["e"], TRUE["theta0"]
    if kind == "slider2":
        return L1 * np.cos(theta) + np.sqrt(L2**2 - (L1 * np.sin(theta))**2)
    if kind == "slider3":
        return L1 * np.cos(theta) + np.sqrt(L2**2 - (L1 * np.sin(theta) - e)**2)
    if kind == "slider4":
        a = theta + t0
        return L1 * np.cos(a) + np.sqrt(L2**2 - (L1 * np.sin(a) - e)**2)
    raise ValueError(kind)


class Problem:
    """One data set: the model, its Data, the initial box."""

    def __init__(self, kind: str, n: int, seed: int = SEED):
        self.kind, self.n, self.seed = kind, n, seed
        self.model = MODELS[kind]
        self.theta = np.linspace(0, 2 * np.pi, n, endpoint=False)
        rng = np.random.default_rng(seed)
        self.y = truth(kind, self.theta) + rng.uniform(-ERROR, ERROR, n)
        self.data = Data(inputs={"theta": self.theta}, y=self.y, error=ERROR)
        self.params = list(self.model.params)
        self.box = {p: BOXES[p] for p in self.params}

    def data_sha256(self) -> str:
        """A hash of theta, y_lo, y_hi (little-endian float64), to check regenerated data."""
        h = hashlib.sha256()
        for a in (self.theta, self.data.y_lo, self.data.y_hi):
            h.update(np.ascontiguousarray(a, dtype="<f8").tobytes())
        return h.hexdigest()


# --- summaries of a paving -------------------------------------------------------------

def volume(boxes: np.ndarray) -> float:
    return float(np.prod(boxes[:, :, 1] - boxes[:, :, 0], axis=1).sum()) if boxes.size else 0.0


def hull(boxes: np.ndarray) -> list[list[float]] | None:
    if boxes.shape[0] == 0:
        return None
    return [[float(a), float(b)] for a, b in zip(boxes[:, :, 0].min(axis=0),
                                                 boxes[:, :, 1].max(axis=0))]


def summary(inner: np.ndarray, boundary: np.ndarray) -> dict:
    return {"inner_volume": volume(inner), "boundary_volume": volume(boundary),
            "hull": hull(np.concatenate([inner, boundary])),
            "n_inner": int(inner.shape[0]), "n_boundary": int(boundary.shape[0])}


def hull_inside(h: list | None, ref: list | None, rel: float = 1e-12) -> bool:
    """h is inside ref, each bound up to rel relative to ref's magnitude."""
    if h is None:
        return True
    if ref is None:
        return False
    for (a, b), (c, d) in zip(h, ref):
        tol = rel * max(abs(c), abs(d))
        if a < c - tol or b > d + tol:
            return False
    return True


def hull_excess(h: list | None, ref: list | None) -> tuple[float, float]:
    """(how far h sticks out of ref at most, how far ref sticks out of h at most), absolute,
    over all the bounds (0 when inside)."""
    if h is None or ref is None:
        return (0.0, 0.0)
    out = max(max(c - a, b - d, 0.0) for (a, b), (c, d) in zip(h, ref))
    back = max(max(a - c, d - b, 0.0) for (a, b), (c, d) in zip(h, ref))
    return out, back


# --- boundfit ---------------------------------------------------------------------------

def boundfit_call(prob: Problem, eps: float):
    """(CPU seconds, wall seconds, FeasibleSet) of one feasible_set call; the CPU time is
    the whole process's (summed over the C contractor's threads)."""
    t0, w0 = time.process_time(), time.perf_counter()
    res = feasible_set(prob.model, prob.data, box=prob.box, eps=eps, max_boxes=10**7)
    return time.process_time() - t0, time.perf_counter() - w0, res


def boundfit_summary(res) -> dict:
    out = summary(res.inner, res.boundary)
    out.update(status=res.status, boxes_processed=res.meta["boxes_processed"])
    return out


# --- codac (worker subprocess) ----------------------------------------------------------

def codac_available() -> bool:
    try:
        r = subprocess.run([sys.executable, "-c", "import codac"], capture_output=True,
                           timeout=120)
    except (OSError, subprocess.TimeoutExpired):
        return False
    return r.returncode == 0


class CodacWorker(benchlib.CodacProcess):
    """codac_pave.py paving one problem at one eps; pave(r) -> (build s, pave s) in CPU
    time, or None past ``timeout`` seconds (the worker is then killed)."""

    def __init__(self, prob: Problem, eps: float, tmp: str, timeout: float):
        job = {"model": prob.kind, "theta": prob.theta.tolist(),
               "y_lo": prob.data.y_lo.tolist(), "y_hi": prob.data.y_hi.tolist(),
               "box": [list(prob.box[p]) for p in prob.params], "eps": eps}
        self.out_path = os.path.join(tmp, "out.npz")
        super().__init__(CODAC_SCRIPT, job, os.path.join(tmp, "job.json"), self.out_path,
                         timeout)

    def pave(self, r: int) -> tuple[float, float] | None:
        return self.request(f"pave {r}")

    def paving(self) -> dict:
        with np.load(self.out_path, allow_pickle=False) as z:
            out = summary(z["inner"], z["bound"])
            meta = json.loads(str(z["meta"]))
        out.update(version=meta["codac_version"],
                   empty_inner_dropped=meta["empty_inner_dropped"],
                   empty_bound_dropped=meta["empty_bound_dropped"])
        return out


def run_codac(prob: Problem, eps: float, repeat: int = 1, timeout: float = 60.0) -> dict:
    """codac's paving of the same problem, in a worker subprocess, ``repeat`` paves: its
    summary with build and pave (CPU seconds, min of the runs), or {"skipped": reason} if a
    pave runs past ``timeout`` seconds."""
    with tempfile.TemporaryDirectory(prefix="bench_codac_") as tmp:
        worker = CodacWorker(prob, eps, tmp, timeout)
        try:
            times = []
            for r in range(max(1, repeat)):
                t = worker.pave(r)
                if t is None:
                    return {"skipped": f"> {timeout:g} s"}
                times.append(t)
            out = worker.paving()
        finally:
            worker.close()
    out.update(build=min(t[0] for t in times), pave=min(t[1] for t in times),
               runs=len(times))
    return out


# --- one point: interleaved rounds --------------------------------------------------------

def measure(prob: Problem, eps: float, rounds: int, have_codac: bool, timeout: float,
            budget: float) -> tuple[dict, dict | None]:
    """One warm-up call of feasible_set, then up to ``rounds`` interleaved rounds (boundfit,
    codac pave, boundfit, ...) (fewer once ``budget`` seconds are spent on the point, at
    least one). Returns boundfit's summary with its CPU and wall times (lists), and codac's
    with its build and pave CPU times (lists), None without codac, or {"skipped": ...}."""
    _, _, res = boundfit_call(prob, eps)                  # warm-up, same problem
    bf = boundfit_summary(res)
    bf.update(times=[], wall=[], same=True)
    cd = None
    with tempfile.TemporaryDirectory(prefix="bench_codac_") as tmp:
        worker = CodacWorker(prob, eps, tmp, timeout) if have_codac else None
        if worker is not None:
            cd = {"build_times": [], "times": []}
        t_start = time.perf_counter()
        for r in range(max(1, rounds)):
            if r > 0 and time.perf_counter() - t_start > budget:
                break
            dt, wall, res = boundfit_call(prob, eps)
            bf["times"].append(dt)
            bf["wall"].append(wall)
            if r == 0:
                again = boundfit_summary(res)
                bf["same"] = all(again[k] == bf[k] for k in
                                 ("n_inner", "n_boundary", "boundary_volume", "hull"))
            if worker is None or "skipped" in cd:
                continue
            t = worker.pave(r)
            if t is None:
                cd = {"skipped": f"> {timeout:g} s"}
                continue
            cd["build_times"].append(t[0])
            cd["times"].append(t[1])
            if r == 0:
                cd.update(worker.paving())
        if worker is not None:
            worker.close()
    for d in (bf, cd):
        if d is not None and "times" in d:
            d["time"] = statistics.median(d["times"])        # the median, for the ratios
            d["time_min"] = min(d["times"])
    if cd is not None and "times" in cd:
        cd["build"] = statistics.median(cd["build_times"])
    return bf, cd


# --- tables -----------------------------------------------------------------------------

def fmt_hull(h: list | None, digits: int = 5) -> str:
    if h is None:
        return "empty"
    return " × ".join(f"[{a:.{digits}f}, {b:.{digits}f}]" for a, b in h)


def print_table(headers: list[str], rows: list[list[str]], markdown: bool) -> None:
    benchlib.print_table(headers, rows, markdown)
    print()


def compare_rows(points, markdown):
    """points: list of (label cells, boundfit dict, codac dict or None)."""
    timing, sets, hulls = [], [], []
    for cells, bf, cd in points:
        bf_cells = [fmt_mm(bf["times"]), fmt_t(statistics.median(bf["wall"]))]
        if cd is None or "skipped" in cd:
            why = "n/a" if cd is None else f"skipped ({cd['skipped']})"
            timing.append(cells + bf_cells + [why, "", "", "", "", ""])
            sets.append(cells + [fmt_v(bf["inner_volume"]), "", fmt_v(bf["boundary_volume"]),
                                 "", "", ""])
            hulls.append(cells + [fmt_hull(bf["hull"]), "", "", "", ""])
            continue
        r_med = cd["time"] / bf["time"]
        r_min = cd["time_min"] / bf["time_min"]
        r_tot = (cd["build"] + cd["time"]) / bf["time"]
        b_ratio = (bf["boundary_volume"] / cd["boundary_volume"]
                   if cd["boundary_volume"] > 0 else float("inf"))
        verdict = ("yes" if r_med >= TARGET else
                   f"no ({TARGET / r_med:.2f}x short)")
        timing.append(cells + bf_cells + [
            fmt_t(cd["build"]), fmt_mm(cd["times"]),
            f"{benchlib.fmt_ratio(r_med)} / {benchlib.fmt_ratio(r_min)}",
            benchlib.fmt_ratio(r_tot), verdict,
            f"{bf['n_inner'] + bf['n_boundary']} / {cd['n_inner'] + cd['n_boundary']}"])
        ok_b = bf["boundary_volume"] <= cd["boundary_volume"] * (1 + 1e-9)
        sets.append(cells + [fmt_v(bf["inner_volume"]), fmt_v(cd["inner_volume"]),
                             fmt_v(bf["boundary_volume"]), fmt_v(cd["boundary_volume"]),
                             f"{b_ratio:.3f}", "yes" if ok_b else "no"])
        out, back = hull_excess(bf["hull"], cd["hull"])
        hulls.append(cells + [fmt_hull(bf["hull"]), fmt_hull(cd["hull"]),
                              "yes" if hull_inside(bf["hull"], cd["hull"]) else "no",
                              f"{out:.1e}", f"{back:.1e}"])
    return timing, sets, hulls


def print_comparison(label_headers, points, markdown, title, rounds):
    timing, sets, hulls = compare_rows(points, markdown)
    print(("### " if markdown else "== ") + title + "\n")
    print_table(label_headers + [f"boundfit CPU min / med ({rounds} rounds)", "bf wall med",
                                 "codac build med", "codac pave CPU min / med",
                                 "codac/bf pave: med / min", "codac/bf (build + pave, med)",
                                 f"≥ {TARGET:g}x (med)", "boxes bf / codac"],
                timing, markdown)
    print_table(label_headers + ["inner vol bf", "inner vol codac", "boundary vol bf",
                                 "boundary vol codac", "bf/codac boundary", "≤ codac"],
                sets, markdown)
    print_table(label_headers + ["hull of outer, boundfit", "hull of outer, codac",
                                 "bf ⊆ codac", "bf beyond codac", "codac beyond bf"],
                hulls, markdown)


# --- runs -------------------------------------------------------------------------------

class Runner:
    """The measured points, each once (interleaved rounds of both), cached by point."""

    def __init__(self, args, have_codac: bool):
        self.args, self.have_codac = args, have_codac
        self.problems: dict[tuple, Problem] = {}
        self.cache: dict[tuple, tuple[dict, dict | None]] = {}
        self.too_slow: dict[tuple, float] = {}     # (kind, n) -> coarsest eps that timed out

    def problem(self, kind, n):
        key = (kind, n)
        if key not in self.problems:
            self.problems[key] = Problem(kind, n, self.args.seed)
        return self.problems[key]

    def point(self, kind, n, eps) -> tuple[dict, dict | None]:
        key = (kind, n, eps)
        if key not in self.cache:
            slow = self.too_slow.get((kind, n))
            skip = slow is not None and eps <= slow
            bf, cd = measure(self.problem(kind, n), eps, self.args.repeat,
                             self.have_codac and not skip, self.args.codac_timeout,
                             self.args.budget)
            if skip:
                cd = {"skipped": f"eps = {slow:g} already > {self.args.codac_timeout:g} s"}
            elif cd is not None and "skipped" in cd:
                self.too_slow[(kind, n)] = max(eps, self.too_slow.get((kind, n), 0.0))
            self.cache[key] = bf, cd
            what = f"boundfit CPU {fmt_mm(bf['times'])}"
            if cd is not None:
                what += "; codac " + (cd.get("skipped") or f"pave CPU {fmt_mm(cd['times'])}")
            print(f"  [{time.strftime('%H:%M:%S')}] {kind} N={n} eps={eps:g}: {what}",
                  file=sys.stderr, flush=True)
        return self.cache[key]


def write_reference(path: str, seed: int) -> None:
    if not codac_available():
        sys.exit("codac is not importable in a subprocess (pip install codac==2.1.2)")
    cases = []
    version = None
    for n in (50, 500):
        prob = Problem("slider2", n, seed)
        cd = run_codac(prob, 1e-3, repeat=1, timeout=600)
        if "skipped" in cd:
            sys.exit(f"codac timed out on N={n}")
        version = cd["version"]
        cases.append({"model": "slider2", "N": n, "eps": 1e-3,
                      "data_sha256": prob.data_sha256(),
                      "hull": dict(zip(prob.params, cd["hull"])),
                      "inner_volume": cd["inner_volume"],
                      "boundary_volume": cd["boundary_volume"],
                      "n_inner": cd["n_inner"], "n_bound": cd["n_boundary"],
                      "empty_boxes_dropped": (cd["empty_inner_dropped"]
                                              + cd["empty_bound_dropped"])})
    python = (os.path.relpath(sys.executable, ROOT) if sys.executable.startswith(ROOT)
              else "python")
    ref = {
        "description": "codac's paving of the slider-crank feasible set (outer hull, inner and "
                       "boundary volumes), for tests/test_vs_codac.py",
        "command": f"{python} benchmarks/bench_vs_codac.py --write-reference"
                   + (f" --seed {seed}" if seed != SEED else ""),
        "created": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
        "codac_version": version,
        "codac_method": "one SepInverse(AnalyticFunction, Interval(y_lo_k, y_hi_k)) per "
                        "measurement, SepInter of all, pave(IntervalVector(box), sep, eps); "
                        "inner = PavingInOut.inner, boundary = PavingInOut.bound (empty boxes "
                        "dropped); volumes are sums of products of widths, in round-to-nearest",
        "data": {"model": "x_c = L1 cos(theta) + sqrt(L2^2 - (L1 sin(theta))^2)",
                 "theta": "np.linspace(0, 2*pi, N, endpoint=False)",
                 "y": "x_c(theta; L1=2, L2=6) + np.random.default_rng(seed).uniform(-0.1, 0.1, N)",
                 "error": ERROR, "seed": seed,
                 "constraints": "boundfit.Data(inputs={'theta': theta}, y=y, error=0.1).y_lo/y_hi "
                                "(data_sha256: sha256 of theta, y_lo, y_hi as little-endian "
                                "float64)",
                 "box": {"L1": list(BOXES["L1"]), "L2": list(BOXES["L2"])}},
        "cases": cases,
    }
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as f:
        json.dump(ref, f, indent=2)
        f.write("\n")
    print(f"wrote {path}")
    for c in cases:
        print(f"  N={c['N']} eps={c['eps']:g}: hull {c['hull']}, inner {c['inner_volume']:.6e}, "
              f"boundary {c['boundary_volume']:.6e}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="a small subset of the points")
    ap.add_argument("--markdown", action="store_true", help="print the tables in Markdown")
    ap.add_argument("--repeat", type=int, default=5,
                    help="interleaved rounds per point (boundfit, codac, ...; min and median)")
    ap.add_argument("--budget", type=float, default=300.0,
                    help="start no new round on a point once this many seconds are spent on it")
    ap.add_argument("--codac-timeout", type=float, default=60.0,
                    help="skip codac points whose pave exceeds this (CPU ~ wall, s)")
    ap.add_argument("--parts", default="main,growth,params",
                    help="which tables: main (N x eps grid), growth, params (comma-separated)")
    ap.add_argument("--seed", type=int, default=SEED)
    ap.add_argument("--no-codac", action="store_true", help="boundfit only")
    ap.add_argument("--write-reference", nargs="?", const=REFERENCE, default=None,
                    metavar="PATH", help="write codac's reference results and exit")
    args = ap.parse_args()
    if args.write_reference:
        write_reference(args.write_reference, args.seed)
        return
    parts = {p for p in args.parts.split(",") if p}
    if parts - {"main", "growth", "params"}:
        sys.exit(f"unknown parts {sorted(parts - {'main', 'growth', 'params'})}")

    t_start = time.perf_counter()
    have_codac = not args.no_codac and codac_available()
    codac_version = None
    if have_codac:
        codac_version = subprocess.run(
            [sys.executable, "-c", "import codac; print(getattr(codac, '__version__', '?'))"],
            capture_output=True, text=True).stdout.strip()
    run = Runner(args, have_codac)
    md = args.markdown
    pre = "    " if md else ""
    print(pre + f"machine: {machine()}")
    print(pre + f"code: {SOURCE}")
    print(pre + f"codac: {codac_version or 'not available'}; seed {args.seed}; "
          f"rounds {args.repeat} (interleaved); budget {args.budget:g} s; codac timeout "
          f"{args.codac_timeout:g} s; feasible_set threads: "
          f"{DEFAULT_THREADS} (default); {time.strftime('%Y-%m-%d %H:%M %Z')}")
    print(pre + f"command: python benchmarks/bench_vs_codac.py {' '.join(sys.argv[1:])}")
    print(pre + "times: CPU (time.process_time) of feasible_set (boundfit's summed over its "
          "threads) and of codac's pave; ratios codac / boundfit\n")

    if args.quick:
        main_n, main_eps = (50, 500), (1e-3,)
        scale_n, scale_eps = (50, 500), (1e-2, 1e-3)
        param_points = [("slider3", 500, 1e-2), ("slider4", 500, 1e-2)]
    else:
        main_n, main_eps = (50, 500, 5000), (1e-3, 1e-4)
        scale_n, scale_eps = (50, 150, 500, 1500, 5000), (1e-2, 1e-3, 1e-4, 1e-5)
        param_points = [("slider2", 500, 1e-2), ("slider3", 500, 1e-2), ("slider4", 500, 1e-2),
                        ("slider2", 500, 3e-3), ("slider3", 500, 3e-3), ("slider4", 500, 3e-3),
                        ("slider3", 500, 1e-3)]

    # 1. the main comparison
    if "main" in parts:
        points = [([str(n), f"{eps:g}"], *run.point("slider2", n, eps))
                  for n in main_n for eps in main_eps]
        print_comparison(["N", "eps"], points, md,
                         "Slider crank (L1, L2), box [0, 10] × [0, 20], |e| ≤ 0.1", args.repeat)

    # 2. growth with N (eps = 1e-3) and with eps (N = 500)
    if "growth" in parts:
        points = [([str(n), "1e-03"], *run.point("slider2", n, 1e-3)) for n in scale_n]
        points += [(["500", f"{eps:g}"], *run.point("slider2", 500, eps)) for eps in scale_eps]
        print(("### " if md else "== ") + "Growth with N (eps = 1e-3) and with eps (N = 500)\n")
        rows = []
        for cells, bf, cd in points:
            cd_t = ("n/a" if cd is None else f"skipped ({cd['skipped']})" if "skipped" in cd
                    else fmt_t(cd["build"] + cd["time"]))
            ratio = ("" if cd is None or "skipped" in cd else
                     benchlib.fmt_ratio(cd["time"] / bf["time"]))
            rows.append(cells + [fmt_t(bf["time"]), str(bf["boxes_processed"]),
                                 f"{bf['time'] / bf['boxes_processed'] * 1e3:.3f} ms",
                                 fmt_v(bf["boundary_volume"]), cd_t, ratio])
        print_table(["N", "eps", "boundfit CPU med", "boxes processed", "per box",
                     "boundary vol bf", "codac build + pave med", "codac/bf (pave, med)"],
                    rows, md)

    # 3. number of parameters
    if "params" in parts:
        points = [([str(len(MODELS[kind].params)), str(n), f"{eps:g}"], *run.point(kind, n, eps))
                  for kind, n, eps in param_points]
        print_comparison(["params", "N", "eps"], points, md,
                         "Number of parameters: (L1, L2), (L1, L2, e), (L1, L2, e, theta0)",
                         args.repeat)
        rows = [cells + [fmt_t(bf["time"]), str(bf["boxes_processed"]),
                         f"{bf['time'] / bf['boxes_processed'] * 1e3:.3f} ms", bf["status"]]
                for cells, bf, _ in points]
        print_table(["params", "N", "eps", "boundfit CPU med", "boxes processed", "per box",
                     "status"], rows, md)
    odd = [k for k, (bf, _) in run.cache.items() if not bf["same"]]
    if odd:
        print(pre + f"NOTE: boundfit's paving differed between calls at {odd}")
    print(pre + f"total run time {time.perf_counter() - t_start:.0f} s; "
          f"{machine().split('; ')[-1]} at the end")


if __name__ == "__main__":
    main()
