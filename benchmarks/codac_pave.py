#!/usr/bin/env python3
"""The codac side of bench_vs_codac.py: pave a slider-crank feasible set with codac 2.

Run as a separate process, never imported: ``import codac`` switches the process to upward
rounding and never restores it, which would change every float computation made after it
(boundfit's included). Everything this script needs is read from a JSON job file *before*
codac is imported, and it writes only the boxes codac returns (no arithmetic on them), so
the volumes are computed by the caller in round-to-nearest.

Usage:  python benchmarks/codac_pave.py JOB.json OUT.npz

JOB.json: {"model": "slider2" | "slider3" | "slider4", "theta": [...], "y_lo": [...],
"y_hi": [...], "box": [[lo, hi], ...], "eps": float, "repeat": int, "budget_s": float}.
The constraint of measurement k is f(theta_k, p) in [y_lo_k, y_hi_k] (the caller passes
boundfit's Data.y_lo/y_hi, so both libraries solve the same problem). Models (p = L):

* slider2: L1 cos(t) + sqrt(L2^2 - (L1 sin(t))^2)
* slider3: L1 cos(t) + sqrt(L2^2 - (L1 sin(t) - e)^2)                    (L = L1, L2, e)
* slider4: L1 cos(t + t0) + sqrt(L2^2 - (L1 sin(t + t0) - e)^2)   (L = L1, L2, e, t0)

One codac.SepInverse per measurement, all combined by one codac.SepInter, paved by
codac.pave(box, sep, eps). Building the separators and paving are timed separately
(time.perf_counter), each ``repeat`` times (fewer once ``budget_s`` seconds have been spent
in total; at least once). OUT.npz: inner (M, n, 2), bound (K, n, 2) float arrays of the
non-empty boxes of PavingInOut.inner / .bound of the last run, build_s and pave_s (the
timings of every run), and meta (a JSON string: codac version, box counts, empties dropped).
"""

from __future__ import annotations

import json
import sys
import time

import numpy as np


def main(argv: list[str]) -> int:
    if len(argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    with open(argv[1]) as f:
        job = json.load(f)
    theta = [float(t) for t in job["theta"]]
    y_lo = [float(v) for v in job["y_lo"]]
    y_hi = [float(v) for v in job["y_hi"]]
    box = [[float(a), float(b)] for a, b in job["box"]]
    eps = float(job["eps"])
    repeat = max(1, int(job.get("repeat", 1)))
    budget = float(job.get("budget_s", 60.0))
    kind = job["model"]

    import codac  # only now: from here on the process rounds upward

    def expr(L, t):
        if kind == "slider2":
            return L[0] * codac.cos(t) + codac.sqrt(codac.sqr(L[1]) - codac.sqr(L[0] * codac.sin(t)))
        if kind == "slider3":
            return L[0] * codac.cos(t) + codac.sqrt(
                codac.sqr(L[1]) - codac.sqr(L[0] * codac.sin(t) - L[2]))
        if kind == "slider4":
            a = L[3] + t
            return L[0] * codac.cos(a) + codac.sqrt(
                codac.sqr(L[1]) - codac.sqr(L[0] * codac.sin(a) - L[2]))
        raise ValueError(f"unknown model {kind!r}")

    def build():
        L = codac.VectorVar(len(box))
        seps = [codac.SepInverse(codac.AnalyticFunction([L], expr(L, t)), codac.Interval(lo, hi))
                for t, lo, hi in zip(theta, y_lo, y_hi)]
        return codac.SepInter(seps), seps, L

    build_s, pave_s = [], []
    spent = 0.0
    paving = None
    for _ in range(repeat):
        if build_s and spent > budget:
            break
        t0 = time.perf_counter()
        sep, keep, _var = build()
        t1 = time.perf_counter()
        paving = codac.pave(codac.IntervalVector(box), sep, eps)
        t2 = time.perf_counter()
        build_s.append(t1 - t0)
        pave_s.append(t2 - t1)
        spent += t2 - t0

    def boxes(which):
        out, empty = [], 0
        for x in paving.boxes(which):
            if x.is_empty():
                empty += 1
                continue
            out.append([[x[i].lb(), x[i].ub()] for i in range(x.size())])
        return np.array(out, dtype=float).reshape(-1, len(box), 2), empty

    inner, inner_empty = boxes(codac.PavingInOut.inner)
    bound, bound_empty = boxes(codac.PavingInOut.bound)
    meta = {"codac_version": getattr(codac, "__version__", "unknown"), "model": kind,
            "n_measurements": len(theta), "eps": eps, "runs": len(pave_s),
            "n_inner": int(inner.shape[0]), "n_bound": int(bound.shape[0]),
            "empty_inner_dropped": inner_empty, "empty_bound_dropped": bound_empty}
    np.savez(argv[2], inner=inner, bound=bound, build_s=np.array(build_s),
             pave_s=np.array(pave_s), meta=np.array(json.dumps(meta)))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
