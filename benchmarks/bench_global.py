"""global_lsq against multistart Levenberg-Marquardt with the same success guarantee, and
global_lsq at 4 to 7 parameters (issue 14): the slider-crank calibration and NIST StRD.

For each problem: the time of ``global_lsq`` (a proof: an enclosure of the global minimum and
of every minimiser; min of ``--repeat`` runs, fewer when one run takes over ``--long``
seconds), then multistart LM (``scipy.optimize.least_squares``, method "lm", exact
Jacobian): the success probability p of one start drawn uniformly over the box is estimated
from ``--starts`` random starts (success: S at the end point within 1e-6 relative of the
proven minimum's upper bound), the number of starts needed to succeed with 99% probability
is ceil(log(0.01) / log(1 - p)), and that many fresh starts are timed. Multistart gives a
probability, never a proof, and needs p, which one only knows after solving the problem.

Tables (``--tables``, default ``lm``):

* ``lm``: the five small problems of docs/global_lsq.md (time, boxes, multistart);
* ``slider4``: the 4-parameter slider-crank calibration (L1, L2, e, theta0), N = 30 and 300
  (issue 14's targets: complete, minimiser hull width <= 1e-6 relative, under 5 s);
* ``nist``: NIST StRD problems with certified values (benchmarks/nist.py): MGH09, BoxBOD,
  Misra1a, Kirby2 and MGH17 (5 parameters), Lanczos3 (6), Thurber (7); Lanczos2 on request
  (``--nist-problems``); targets: the certified residual sum of
  squares inside ``minimum``, (hi - lo) / hi <= 1e-8, complete within max_boxes = 10**6;
  ``nist-exact``: the same with NIST's decimals passed as Decimal (enclosed exactly);
* ``old``: the 2-parameter slider crank N = 30 on the sources of another checkout
  (``--old-src /tmp/old/src``, run in a subprocess with that PYTHONPATH) against the
  current ones, in alternating subprocesses on the same machine.

Every problem runs in its own subprocess (``--worker``) with a wall-clock limit
(``--time-limit`` per global_lsq run, through the callback: status "stopped"; the
subprocess is killed at ``--kill-after``, reported as a timeout).

    .venv/bin/python benchmarks/bench_global.py [--tables lm,slider4,nist,old]
        [--starts 200] [--repeat 3] [--markdown] [--old-src /tmp/old/src]
"""

from __future__ import annotations

import argparse
import inspect
import json
import math
import os
import subprocess
import sys
import time

import numpy as np
from scipy.optimize import least_squares

HERE = os.path.dirname(os.path.abspath(__file__))
if HERE not in sys.path:
    sys.path.insert(0, HERE)

from boundfit import Data, exp, model, sin  # noqa: E402
from boundfit.estimate.global_lsq import global_lsq  # noqa: E402
from boundfit.models.slider_crank import slider_position_offset, x_c  # noqa: E402


@model(inputs=["t"], params=["p"])
def wave(t, p):
    return sin(p * t)


@model(inputs=["t"], params=["p"])
def quartic(t, p):
    return ((p**2 - 4)**2 + 0.5 * p) * t


@model(inputs=["t"], params=["a", "b"])
def decay(t, a, b):
    return a * exp(-b * t)


def problems():
    """The five small problems of the ``lm`` table (and the ``old`` comparison's first)."""
    rng = np.random.default_rng(0)
    theta = np.linspace(0, 2 * np.pi, 30, endpoint=False)
    yield ("slider crank N=30", x_c,
           Data(inputs={"theta": theta}, y=x_c(theta=theta, L1=2.0, L2=6.0)
                + rng.normal(0, 0.01, 30), error=0.1), {"L1": (0, 10), "L2": (0, 20)})
    t = np.linspace(0, 2, 15)
    yield ("sin(p t), 2 minima", wave,
           Data(inputs={"t": t}, y=np.sin(2.5 * t) + rng.normal(0, 0.02, 15), error=0.1),
           {"p": (0, 8)})
    t = np.linspace(0, 10, 40)
    yield ("sin(p t), many minima", wave,
           Data(inputs={"t": t}, y=np.sin(2.5 * t) + rng.normal(0, 0.02, 40), error=0.1),
           {"p": (0, 8)})
    t = np.linspace(0.1, 1, 12)
    yield ("((p^2-4)^2+p/2) t, 3 minima", quartic,
           Data(inputs={"t": t}, y=-0.9 * t + rng.normal(0, 0.01, 12), error=0.1),
           {"p": (-3, 3)})
    t = np.linspace(0, 3, 20)
    yield ("a exp(-b t)", decay,
           Data(inputs={"t": t}, y=2 * np.exp(-1.3 * t) + rng.normal(0, 0.01, 20), error=0.1),
           {"a": (0, 5), "b": (0, 4)})


SLIDER4_TRUTH = (50.0, 150.0, 1.5, math.radians(0.5))
SLIDER4_BOX = {"L1": (0, 100), "L2": (0, 300), "e": (-10, 10), "theta0": (-math.pi, math.pi)}


def slider4(N: int):
    """The 4-parameter calibration of issue 14: truth (50, 150, 1.5, 0.5 deg), the paper's
    0.5 rand noise (uniform in [0, 0.5]), rng = default_rng(0)."""
    theta = np.linspace(0, 2 * np.pi, N, endpoint=False)
    L1, L2, e, t0 = SLIDER4_TRUTH
    rng = np.random.default_rng(0)
    y = slider_position_offset(theta=theta, L1=L1, L2=L2, e=e, theta0=t0) \
        + rng.uniform(0, 0.5, N)
    return (f"slider crank 4 params N={N}", slider_position_offset,
            Data({"theta": theta}, y=y, error=(0.0, 0.5)), dict(SLIDER4_BOX))


def case(key: str):
    """(name, model, data, box, float data for LM, NIST problem or None) of a case key."""
    if key.startswith("lm:"):
        i = int(key[3:])
        name, m, data, box = list(problems())[i]
        return name, m, data, box, data, None
    if key.startswith("slider4:"):
        name, m, data, box = slider4(int(key[8:]))
        return name, m, data, box, data, None
    if key.startswith(("nist:", "nist-exact:")):
        import nist
        exact = key.startswith("nist-exact:")
        p = nist.problem(key.split(":", 1)[1])
        name = p.name + (" (decimal data)" if exact else "")
        return name, p.model, p.data(exact), p.box, p.data(False), p
    raise KeyError(key)


def solve(m, data, box, max_boxes, callback=None, threads=None):
    """global_lsq at a relative tolerance of 1e-8 on the minimum and 1e-8 (of the search
    box) on the boxes, whatever the signature (``tol`` was both before 039b8d6; now
    ``rtol``/``xtol``, with ``tol`` absolute); ``threads`` where it has them (None: its
    default, the cores)."""
    sig = inspect.signature(global_lsq).parameters
    kw = {"max_boxes": max_boxes, "callback": callback}
    if "threads" in sig and threads is not None:
        kw["threads"] = threads
    if "rtol" in sig:
        kw.update(tol=0.0, rtol=1e-8, xtol=1e-8)
    else:
        kw.update(tol=1e-8)
    return global_lsq(m, data, box, **kw)


def lm_start(m, data, x0):
    """One LM start as a user would write it; returns S at the end (inf on failure)."""
    names = m.params

    def r(p):
        return data.y - m(**data.inputs, **dict(zip(names, p)))

    def J(p):
        _, jac = m.gradient(**data.inputs, **dict(zip(names, p)))
        return -np.broadcast_to(jac, (data.n, len(names)))
    try:
        with np.errstate(all="ignore"):
            sol = least_squares(r, x0, jac=J, method="lm")
    except (ValueError, np.linalg.LinAlgError):
        return math.inf
    s = 2 * sol.cost
    return s if np.isfinite(s) else math.inf


def multistart(m, data, box, target, n_starts, rng):
    """(p, starts for 99%, seconds of that many fresh starts)."""
    lo = np.array([box[k][0] for k in m.params], dtype=float)
    hi = np.array([box[k][1] for k in m.params], dtype=float)
    starts = lo + (hi - lo) * rng.random((n_starts, len(lo)))
    ok = np.array([lm_start(m, data, x0) <= target * (1 + 1e-6) + 1e-12 for x0 in starts])
    p = float(ok.mean())
    if p >= 1:
        need = 1
    elif p <= 0:
        return p, None, math.inf
    else:
        need = math.ceil(math.log(0.01) / math.log(1 - p))
    fresh = lo + (hi - lo) * rng.random((need, len(lo)))
    t0 = time.perf_counter()
    for x0 in fresh:
        lm_start(m, data, x0)
    return p, need, time.perf_counter() - t0


def worker(args) -> dict:
    """One case in this process: global_lsq up to ``repeat`` times, then multistart LM."""
    name, m, data, box, fdata, nist_p = case(args.worker)
    times, cpu, res = [], [], None
    for _ in range(args.repeat):
        t_stop = time.perf_counter() + args.time_limit

        def cb(state, t_stop=t_stop):
            return time.perf_counter() > t_stop
        c0 = time.process_time()
        res = solve(m, data, box, args.max_boxes, cb, args.threads)
        cpu.append(time.process_time() - c0)
        times.append(res.time)
        if res.time > args.long or res.status == "stopped":
            break
    lo, hi = float(res.minimum.lo), float(res.minimum.hi)
    # hull(): parameter -> (lo, hi); older sources (the old table) had an (n, 2) array property
    hull = res.hull() if callable(res.hull) else dict(zip(m.params, np.asarray(res.hull)))
    out = {"key": args.worker, "name": name, "params": list(m.params), "N": fdata.n,
           "times": times, "cpu": cpu,
           "status": res.status, "n_boxes": res.n_boxes, "n_iter": res.n_iter,
           "n_local": res.n_local, "min_lo": lo, "min_hi": hi,
           "n_minimizers": len(res.minimizers),
           "x": None if getattr(res, "x", None) is None else [float(v) for v in res.x],
           "hull": None if not len(res.minimizers) else [[float(v) for v in hull[p]]
                                                         for p in m.params],
           "box": [[float(box[k][0]), float(box[k][1])] for k in m.params],
           "source": os.path.dirname(os.path.dirname(inspect.getfile(global_lsq)))}
    if nist_p is not None:
        import nist
        out["certified_rss"] = nist_p.rss
        out["certified_rss_interval"] = list(nist.certified_rss_interval(nist_p.rss))
        out["certified"] = [nist_p.certified[k] for k in m.params]
    if args.starts > 0 and math.isfinite(hi):
        rng = np.random.default_rng(12345)
        p, need, t_multi = multistart(m, fdata, box, hi, args.starts, rng)
        out.update(p=p, need=need, t_multi=t_multi)
    return out


def run_case(key, args, pythonpath=None, starts=None) -> dict:
    cmd = [sys.executable, os.path.abspath(__file__), "--worker", key,
           "--repeat", str(args.repeat), "--time-limit", str(args.time_limit),
           "--long", str(args.long), "--max-boxes", str(args.max_boxes),
           "--starts", str(args.starts if starts is None else starts)] \
        + ([] if args.threads is None else ["--threads", str(args.threads)])
    env = dict(os.environ)
    if pythonpath:
        env["PYTHONPATH"] = pythonpath
    t0 = time.perf_counter()
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True, env=env,
                              timeout=args.kill_after)
    except subprocess.TimeoutExpired:
        return {"key": key, "error": f"killed after {args.kill_after} s (timeout)"}
    if proc.returncode != 0:
        tail = (proc.stderr or proc.stdout).strip().splitlines()[-3:]
        return {"key": key, "error": f"exit {proc.returncode}: " + " | ".join(tail)}
    out = json.loads(proc.stdout.strip().splitlines()[-1])
    out["wall"] = time.perf_counter() - t0
    print(f"  [{key}: {out['status']}, {out['n_boxes']} boxes, "
          f"{min(out['times']):.3f} s]", file=sys.stderr, flush=True)
    return out


# --- cells ------------------------------------------------------------------------------------
def g(v, d=3):
    return "n/a" if v is None else f"{v:.{d}g}"


def rel_width(r) -> float:
    lo, hi = r["min_lo"], r["min_hi"]
    return (hi - lo) / abs(hi) if hi else (math.inf if hi > lo else 0.0)


def hull_widths(r):
    """(max over parameters of width / |value|, and of width / search-box width)."""
    if r["hull"] is None:
        return None, None
    h, b = np.array(r["hull"]), np.array(r["box"])
    w = h[:, 1] - h[:, 0]
    mag = np.maximum(np.abs(h[:, 0]), np.abs(h[:, 1]))
    rel = np.where(mag > 0, w / np.where(mag > 0, mag, 1), np.where(w > 0, np.inf, 0.0))
    return float(rel.max()), float((w / (b[:, 1] - b[:, 0])).max())


def multi_cells(r):
    if "p" not in r:
        return ["n/a", "n/a", "n/a"]
    return [f"{r['p']:.3f}", "never" if r["need"] is None else str(r["need"]),
            "n/a" if not math.isfinite(r["t_multi"]) else f"{r['t_multi']:.3f}"]


def t_cell(r):
    """min wall / min CPU seconds (the machine is shared: CPU time is the steadier)."""
    return (f"{min(r['times']):.3f} / {min(r['cpu']):.3f}"
            + ("" if len(r["times"]) > 1 else " (1 run)"))


def table(head, rows, markdown):
    if markdown:
        print("| " + " | ".join(head) + " |")
        print("|" + "---|" * len(head))
        for row in rows:
            print("| " + " | ".join(row) + " |")
    else:
        w = [max(len(h), *(len(row[i]) for row in rows)) for i, h in enumerate(head)]
        print("  ".join(h.ljust(w[i]) for i, h in enumerate(head)))
        for row in rows:
            print("  ".join(c.ljust(w[i]) for i, c in enumerate(row)))
    print()


def error_row(r, width):
    return [r["key"], r["error"]] + [""] * (width - 2)


def lm_table(args):
    rows = []
    for i, _ in enumerate(problems()):
        r = run_case(f"lm:{i}", args)
        if "error" in r:
            rows.append(error_row(r, 7))
            continue
        rows.append([r["name"], r["status"], str(r["n_boxes"]), t_cell(r)] + multi_cells(r))
    print("### lm: global_lsq vs multistart LM\n")
    table(("problem", "global_lsq status", "boxes", "global_lsq wall / CPU s (min)",
           "p (1 LM start)",
           "starts for 99%", "multistart s"), rows, args.markdown)


def slider4_table(args):
    rows = []
    for N in (30, 300):
        r = run_case(f"slider4:{N}", args)
        if "error" in r:
            rows.append(error_row(r, 12))
            continue
        t = min(r["times"])
        hv, hb = hull_widths(r)
        ok = (r["status"] == "complete", hv is not None and hv <= 1e-6,
              t < 5 or min(r["cpu"]) < 5)
        rows.append([r["name"], r["status"], str(r["n_boxes"]), t_cell(r),
                     f"[{r['min_lo']:.14g}, {r['min_hi']:.14g}]", g(rel_width(r)),
                     f"{r['n_minimizers']}", f"{g(hv)} / {g(hb)}",
                     ", ".join(f"{lo:.10g}..{hi:.10g}" for lo, hi in r["hull"] or []),
                     " ".join(f"{k}:{'met' if v else 'MISSED'}"
                              for k, v in zip(("complete", "hull<=1e-6", "<5s (wall or CPU)"),
                                              ok))]
                    + multi_cells(r)[:2])
    print("### slider4: the 4-parameter slider-crank calibration\n")
    table(("problem", "status", "boxes", "wall / CPU s (min)", "min S enclosure", "rel width",
           "minimiser boxes", "hull width rel value / rel box", "hull (L1, L2, e, theta0)",
           "targets", "p (1 LM start)", "starts for 99%"),
          rows, args.markdown)


NIST_ORDER = ("MGH09", "BoxBOD", "Misra1a", "Kirby2", "MGH17", "Lanczos3", "Thurber")


def nist_table(args, exact=False):
    rows = []
    prefix = "nist-exact" if exact else "nist"
    for name in (args.exact_problems if exact else args.nist_problems).split(","):
        r = run_case(f"{prefix}:{name}", args)
        if "error" in r:
            rows.append(error_row(r, 12))
            continue
        c = float(r["certified_rss"])
        c_lo, c_hi = r["certified_rss_interval"]
        point_in = r["min_lo"] <= c <= r["min_hi"]
        meets = c_lo <= r["min_hi"] and r["min_lo"] <= c_hi
        rw = rel_width(r)
        hv, hb = hull_widths(r)
        ok = (meets, rw <= 1e-8, r["status"] == "complete")
        rows.append([r["name"], f"{len(r['params'])}, N={r['N']}",
                     r["status"], str(r["n_boxes"]), t_cell(r),
                     f"[{r['min_lo']:.14g}, {r['min_hi']:.14g}]", r["certified_rss"],
                     ("yes" if point_in else "no") + " / " + ("yes" if meets else "NO"),
                     g(rw), f"{r['n_minimizers']}: {g(hv)} / {g(hb)}",
                     " ".join(f"{k}:{'met' if v else 'MISSED'}"
                              for k, v in zip(("certified in", "width<=1e-8", "complete"),
                                              ok))]
                    + multi_cells(r))
    print(f"### {prefix}: NIST StRD, certified residual sums of squares\n")
    table(("problem", "params, data", "status", "boxes", "wall / CPU s (min)", "min S enclosure",
           "certified RSS", "certified in: printed value / +-half digit", "rel width",
           "minimiser boxes: hull width rel value / rel box", "targets", "p (1 LM start)",
           "starts for 99%", "multistart s"), rows, args.markdown)


def old_table(args):
    if not args.old_src:
        print("old: give --old-src (the src/ of a checkout of the old commit)\n")
        return
    rows = []
    keys = ["lm:0"] + [k for k in args.old_keys.split(",") if k]
    for key in keys:
        res = {"old": [], "new": []}
        for _ in range(args.old_rounds):
            for which, pp in (("old", args.old_src), ("new", None)):
                r = run_case(key, args, pythonpath=pp, starts=0)
                res[which].append(r)
        for which in ("old", "new"):
            rs = [r for r in res[which] if "error" not in r]
            if not rs:
                rows.append([key, which, res[which][0]["error"], "", "", "", "", ""])
                continue
            r = rs[0]
            ts = sorted(t for x in rs for t in x["times"])
            cs = sorted(t for x in rs for t in x["cpu"])
            rows.append([r["name"], f"{which} ({r['source']})", r["status"], str(r["n_boxes"]),
                         f"{ts[0]:.4f} / {cs[0]:.4f}", f"{ts[len(ts) // 2]:.4f} / "
                         f"{cs[len(cs) // 2]:.4f}", str(len(ts)),
                         f"[{r['min_lo']:.14g}, {r['min_hi']:.14g}] ({g(rel_width(r))})"])
        def best(which, what, res=res):
            ts = [t for r in res[which] if "error" not in r for t in r[what]]
            return min(ts) if ts else None
        if best("old", "times") and best("new", "times"):
            rows.append(["", "speed-up, min old / min new (wall / CPU)",
                         f"{best('old', 'times') / best('new', 'times'):.1f}x / "
                         f"{best('old', 'cpu') / best('new', 'cpu'):.1f}x", "", "", "", "", ""])
    print("### old: the same problem on the old sources and the current ones\n")
    table(("problem", "sources", "status", "boxes", "min wall / CPU s",
           "median wall / CPU s", "runs",
           "min S enclosure (rel width)"), rows, args.markdown)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tables", default="lm",
                    help="comma-separated: lm, slider4, nist, nist-exact, old")
    ap.add_argument("--starts", type=int, default=200)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--long", type=float, default=60.0,
                    help="a run longer than this (s) is not repeated")
    ap.add_argument("--time-limit", type=float, default=540.0,
                    help="stop one global_lsq run after this many seconds (callback)")
    ap.add_argument("--kill-after", type=float, default=900.0,
                    help="kill a worker subprocess after this many seconds")
    ap.add_argument("--max-boxes", type=int, default=10**6)
    ap.add_argument("--threads", type=int, default=None,
                    help="global_lsq's threads (default: its own, the cores)")
    ap.add_argument("--markdown", action="store_true")
    ap.add_argument("--old-src", default=None)
    ap.add_argument("--old-keys", default="", help="more cases for the old table, e.g. "
                    "slider4:30")
    ap.add_argument("--old-rounds", type=int, default=3)
    ap.add_argument("--nist-problems", default=",".join(NIST_ORDER))
    ap.add_argument("--exact-problems", default="BoxBOD,Misra1a,MGH09",
                    help="the nist-exact table's problems")
    ap.add_argument("--worker", default=None, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.worker:
        print(json.dumps(worker(args)))
        return
    import benchlib
    print(f"# boundfit imported from {os.path.dirname(inspect.getfile(global_lsq))}\n"
          f"# {benchlib.machine()}\n"
          f"# {benchlib.source_fingerprint(('estimate', 'expr', 'contract', 'interval'))}\n"
          f"# {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}; {args.starts} starts to "
          f"estimate p; global_lsq min of {args.repeat} runs (1 if over {args.long:g} s), "
          f"rtol = xtol = 1e-8, max_boxes = {args.max_boxes}, threads = "
          f"{'default (the cores)' if args.threads is None else args.threads}, time limit "
          f"{args.time_limit:g} s per run\n")
    for t in args.tables.split(","):
        {"lm": lm_table, "slider4": slider4_table, "nist": nist_table,
         "nist-exact": lambda a: nist_table(a, True), "old": old_table}[t](args)


if __name__ == "__main__":
    main()
