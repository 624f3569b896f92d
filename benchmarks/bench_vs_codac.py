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

Timings: boundfit, in this process, best of --repeat calls of feasible_set after one warm-up
call of the same model on a small problem (fewer calls once --budget seconds are spent on a
point); codac, in the subprocess, best of --repeat builds of the separators and, separately,
best of --repeat paves (same budget rule). codac points whose first build + pave would exceed
--codac-timeout seconds (default 60) are killed and reported as skipped, and so are the finer
eps of the same problem. The ratio columns are codac / boundfit: "pave" uses codac's pave time
only (the comparison least favourable to boundfit, whose time includes its own set-up), "total"
uses codac's build + pave.

Variants for the number of parameters:

* 3 parameters: slider offset e, x_c = L1 cos t + sqrt(L2^2 - (L1 sin t - e)^2), true e = 0.5,
  e in [-2, 2];
* 4 parameters: also an encoder offset theta0 (t -> t + theta0), true theta0 = 0.05,
  theta0 in [-0.2, 0.2].

Usage:
  python benchmarks/bench_vs_codac.py [--quick] [--markdown] [--repeat R] [--seed S]
                                      [--codac-timeout T] [--budget B]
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
import platform
import subprocess
import sys
import tempfile
import time

import numpy as np

import boundfit
from boundfit import Data, cos, feasible_set, model, sin, sqrt
import benchlib

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
CODAC_SCRIPT = os.path.join(HERE, "codac_pave.py")
REFERENCE = os.path.join(ROOT, "tests", "data", "codac_reference.json")

SEED = 12345
ERROR = 0.1
TRUE = {"L1": 2.0, "L2": 6.0, "e": 0.5, "theta0": 0.05}
BOXES = {"L1": (0.0, 10.0), "L2": (0.0, 20.0), "e": (-2.0, 2.0), "theta0": (-0.2, 0.2)}


SOURCE = benchlib.source_fingerprint()   # taken at import: the code that is timed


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

_warmed: set[str] = set()


def run_boundfit(prob: Problem, eps: float, repeat: int, budget: float) -> dict:
    if prob.kind not in _warmed:                       # warm-up: same model, small problem
        small = Problem(prob.kind, 50, prob.seed)
        feasible_set(small.model, small.data, box=small.box, eps=1e-2)
        _warmed.add(prob.kind)
    times, spent, res = [], 0.0, None
    for _ in range(max(1, repeat)):
        if times and spent > budget:
            break
        t0 = time.perf_counter()
        res = feasible_set(prob.model, prob.data, box=prob.box, eps=eps, max_boxes=10**7)
        dt = time.perf_counter() - t0
        times.append(dt)
        spent += dt
    out = summary(res.inner, res.boundary)
    out.update(time=min(times), runs=len(times), status=res.status,
               boxes_processed=res.meta["boxes_processed"])
    return out


# --- codac (subprocess) -----------------------------------------------------------------

def codac_available() -> bool:
    try:
        r = subprocess.run([sys.executable, "-c", "import codac"], capture_output=True,
                           timeout=120)
    except (OSError, subprocess.TimeoutExpired):
        return False
    return r.returncode == 0


def run_codac(prob: Problem, eps: float, repeat: int = 1, timeout: float = 60.0,
              budget: float = 30.0) -> dict:
    """codac's paving of the same problem, in a subprocess. {"skipped": reason} if it runs
    past ``timeout`` seconds (first build + pave, plus ~10 s for start-up and the output)."""
    job = {"model": prob.kind, "theta": prob.theta.tolist(), "y_lo": prob.data.y_lo.tolist(),
           "y_hi": prob.data.y_hi.tolist(), "box": [list(prob.box[p]) for p in prob.params],
           "eps": eps, "repeat": repeat, "budget_s": budget}
    with tempfile.TemporaryDirectory(prefix="bench_codac_") as tmp:
        job_path, out_path = os.path.join(tmp, "job.json"), os.path.join(tmp, "out.npz")
        with open(job_path, "w") as f:
            json.dump(job, f)
        # the subprocess repeats only while it has spent <= `budget` seconds: a first run
        # over `budget` is the only one, otherwise the runs add up to < 2 * budget
        limit = max(timeout, 2 * budget if repeat > 1 else 0.0) + 10.0
        t0 = time.perf_counter()
        try:
            r = subprocess.run([sys.executable, CODAC_SCRIPT, job_path, out_path],
                               capture_output=True, text=True, timeout=limit)
        except subprocess.TimeoutExpired:
            return {"skipped": f"> {timeout:g} s"}
        wall = time.perf_counter() - t0
        if r.returncode != 0:
            raise RuntimeError(f"codac_pave.py failed ({r.returncode}):\n{r.stderr}")
        with np.load(out_path, allow_pickle=False) as z:
            inner, bound = z["inner"], z["bound"]
            build_s, pave_s = z["build_s"], z["pave_s"]
            meta = json.loads(str(z["meta"]))
    if build_s[0] + pave_s[0] > timeout:
        return {"skipped": f"> {timeout:g} s (first run took {build_s[0] + pave_s[0]:.0f} s)"}
    out = summary(inner, bound)
    out.update(build=float(build_s.min()), pave=float(pave_s.min()), runs=int(pave_s.size),
               wall=wall, version=meta["codac_version"],
               empty_inner_dropped=meta["empty_inner_dropped"],
               empty_bound_dropped=meta["empty_bound_dropped"])
    return out


# --- tables -----------------------------------------------------------------------------

def fmt_t(s: float) -> str:
    return f"{s * 1e3:.0f} ms" if s < 1 else f"{s:.2f} s"


def fmt_v(v: float) -> str:
    return "0" if v == 0 else f"{v:.3e}"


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
        if cd is None or "skipped" in cd:
            why = "n/a" if cd is None else f"skipped ({cd['skipped']})"
            timing.append(cells + [fmt_t(bf["time"]), why, "", "", "", "", ""])
            sets.append(cells + [fmt_v(bf["inner_volume"]), "", fmt_v(bf["boundary_volume"]),
                                 "", "", ""])
            hulls.append(cells + [fmt_hull(bf["hull"]), "", "", "", ""])
            continue
        r_pave = cd["pave"] / bf["time"]
        r_tot = (cd["build"] + cd["pave"]) / bf["time"]
        b_ratio = (bf["boundary_volume"] / cd["boundary_volume"]
                   if cd["boundary_volume"] > 0 else float("inf"))
        timing.append(cells + [fmt_t(bf["time"]), fmt_t(cd["build"]), fmt_t(cd["pave"]),
                               f"{r_pave:.2f}x", f"{r_tot:.2f}x",
                               "yes" if r_pave >= 10 else "no",
                               f"{bf['n_inner'] + bf['n_boundary']} / "
                               f"{cd['n_inner'] + cd['n_boundary']}"])
        ok_b = bf["boundary_volume"] <= cd["boundary_volume"] * (1 + 1e-9)
        sets.append(cells + [fmt_v(bf["inner_volume"]), fmt_v(cd["inner_volume"]),
                             fmt_v(bf["boundary_volume"]), fmt_v(cd["boundary_volume"]),
                             f"{b_ratio:.3f}", "yes" if ok_b else "no"])
        out, back = hull_excess(bf["hull"], cd["hull"])
        hulls.append(cells + [fmt_hull(bf["hull"]), fmt_hull(cd["hull"]),
                              "yes" if hull_inside(bf["hull"], cd["hull"]) else "no",
                              f"{out:.1e}", f"{back:.1e}"])
    return timing, sets, hulls


def print_comparison(label_headers, points, markdown, title):
    timing, sets, hulls = compare_rows(points, markdown)
    print(("### " if markdown else "== ") + title + "\n")
    print_table(label_headers + ["boundfit", "codac build", "codac pave", "codac/bf (pave)",
                                 "codac/bf (total)", "≥ 10x", "boxes bf / codac"],
                timing, markdown)
    print_table(label_headers + ["inner vol bf", "inner vol codac", "boundary vol bf",
                                 "boundary vol codac", "bf/codac boundary", "≤ codac"],
                sets, markdown)
    print_table(label_headers + ["hull of outer, boundfit", "hull of outer, codac",
                                 "bf ⊆ codac", "bf beyond codac", "codac beyond bf"],
                hulls, markdown)


# --- runs -------------------------------------------------------------------------------

def machine() -> str:
    cpu = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    try:
        load = os.getloadavg()
        load_s = f"load average {load[0]:.2f}, {load[1]:.2f}, {load[2]:.2f}"
    except OSError:
        load_s = "load n/a"
    return (f"{cpu}, {os.cpu_count()} CPUs; {platform.system()} {platform.release()}; "
            f"Python {platform.python_version()}, numpy {np.__version__}, "
            f"boundfit {boundfit.__version__}; {load_s}")


class Runner:
    def __init__(self, args, have_codac: bool):
        self.args, self.have_codac = args, have_codac
        self.problems: dict[tuple, Problem] = {}
        self.bf_cache: dict[tuple, dict] = {}
        self.cd_cache: dict[tuple, dict | None] = {}
        self.too_slow: dict[tuple, float] = {}     # (kind, n) -> coarsest eps that timed out

    def problem(self, kind, n):
        key = (kind, n)
        if key not in self.problems:
            self.problems[key] = Problem(kind, n, self.args.seed)
        return self.problems[key]

    def boundfit(self, kind, n, eps):
        key = (kind, n, eps)
        if key not in self.bf_cache:
            self.bf_cache[key] = run_boundfit(self.problem(kind, n), eps, self.args.repeat,
                                              self.args.budget)
            self._progress("boundfit", key, fmt_t(self.bf_cache[key]["time"]))
        return self.bf_cache[key]

    def codac(self, kind, n, eps):
        if not self.have_codac:
            return None
        key = (kind, n, eps)
        if key not in self.cd_cache:
            slow = self.too_slow.get((kind, n))
            if slow is not None and eps <= slow:
                res = {"skipped": f"eps = {slow:g} already > {self.args.codac_timeout:g} s"}
            else:
                res = run_codac(self.problem(kind, n), eps, self.args.repeat,
                                self.args.codac_timeout, self.args.budget)
                if "skipped" in res:
                    self.too_slow[(kind, n)] = max(eps, self.too_slow.get((kind, n), 0.0))
            self.cd_cache[key] = res
            self._progress("codac", key, res.get("skipped") or
                           f"build {fmt_t(res['build'])}, pave {fmt_t(res['pave'])}")
        return self.cd_cache[key]

    @staticmethod
    def _progress(who, key, what):
        print(f"  [{time.strftime('%H:%M:%S')}] {who} {key[0]} N={key[1]} eps={key[2]:g}: {what}",
              file=sys.stderr, flush=True)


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
                      "empty_boxes_dropped": cd["empty_inner_dropped"] + cd["empty_bound_dropped"]})
    ref = {
        "description": "codac's paving of the slider-crank feasible set (outer hull, inner and "
                       "boundary volumes), for tests/test_vs_codac.py",
        "command": f"{os.path.relpath(sys.executable, ROOT) if sys.executable.startswith(ROOT) else 'python'} "
                   f"benchmarks/bench_vs_codac.py --write-reference"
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
                                "(data_sha256: sha256 of theta, y_lo, y_hi as little-endian float64)",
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
    ap.add_argument("--repeat", type=int, default=3, help="timed runs per point (best kept)")
    ap.add_argument("--budget", type=float, default=20.0,
                    help="stop repeating a point once this many seconds are spent on it")
    ap.add_argument("--codac-timeout", type=float, default=60.0,
                    help="skip codac points whose first build + pave exceeds this (s)")
    ap.add_argument("--seed", type=int, default=SEED)
    ap.add_argument("--no-codac", action="store_true", help="boundfit only")
    ap.add_argument("--write-reference", nargs="?", const=REFERENCE, default=None,
                    metavar="PATH", help="write codac's reference results and exit")
    args = ap.parse_args()
    if args.write_reference:
        write_reference(args.write_reference, args.seed)
        return

    t_start = time.perf_counter()
    have_codac = not args.no_codac and codac_available()
    codac_version = None
    if have_codac:
        codac_version = subprocess.run(
            [sys.executable, "-c", "import codac; print(getattr(codac, '__version__', '?'))"],
            capture_output=True, text=True).stdout.strip()
    run = Runner(args, have_codac)
    md = args.markdown
    print(("    " if md else "") + f"machine: {machine()}")
    print(("    " if md else "") + f"code: {SOURCE}")
    print(("    " if md else "") + f"codac: {codac_version or 'not available'}; seed {args.seed}; "
          f"repeat {args.repeat}; budget {args.budget:g} s; codac timeout "
          f"{args.codac_timeout:g} s; {time.strftime('%Y-%m-%d %H:%M %Z')}\n")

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
    points = []
    for n in main_n:
        for eps in main_eps:
            points.append(([str(n), f"{eps:g}"], run.boundfit("slider2", n, eps),
                           run.codac("slider2", n, eps)))
    print_comparison(["N", "eps"], points, md,
                     "Slider crank (L1, L2), box [0, 10] × [0, 20], |e| ≤ 0.1")

    # 2. growth with N (eps = 1e-3) and with eps (N = 500)
    points = [([str(n), "1e-03"], run.boundfit("slider2", n, 1e-3), run.codac("slider2", n, 1e-3))
              for n in scale_n]
    points += [(["500", f"{eps:g}"], run.boundfit("slider2", 500, eps),
                run.codac("slider2", 500, eps)) for eps in scale_eps]
    print(("### " if md else "== ") + "Growth with N (eps = 1e-3) and with eps (N = 500)\n")
    rows = []
    for cells, bf, cd in points:
        cd_t = ("n/a" if cd is None else f"skipped ({cd['skipped']})" if "skipped" in cd
                else fmt_t(cd["build"] + cd["pave"]))
        ratio = ("" if cd is None or "skipped" in cd else f"{cd['pave'] / bf['time']:.2f}x")
        rows.append(cells + [fmt_t(bf["time"]), str(bf["boxes_processed"]),
                             f"{bf['time'] / bf['boxes_processed'] * 1e3:.2f} ms",
                             fmt_v(bf["boundary_volume"]), cd_t, ratio])
    print_table(["N", "eps", "boundfit", "boxes processed", "per box", "boundary vol bf",
                 "codac build + pave", "codac/bf (pave)"], rows, md)

    # 3. number of parameters
    points = []
    for kind, n, eps in param_points:
        points.append(([str(len(MODELS[kind].params)), str(n), f"{eps:g}"],
                       run.boundfit(kind, n, eps), run.codac(kind, n, eps)))
    print_comparison(["params", "N", "eps"], points, md,
                     "Number of parameters: (L1, L2), (L1, L2, e), (L1, L2, e, theta0)")
    rows = [cells + [fmt_t(bf["time"]), str(bf["boxes_processed"]),
                     f"{bf['time'] / bf['boxes_processed'] * 1e3:.2f} ms", bf["status"]]
            for cells, bf, _ in points]
    print_table(["params", "N", "eps", "boundfit", "boxes processed", "per box", "status"],
                rows, md)
    print(("    " if md else "") + f"total run time {time.perf_counter() - t_start:.0f} s; "
          f"{machine().split('; ')[-1]} at the end")


if __name__ == "__main__":
    main()
