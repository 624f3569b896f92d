#!/usr/bin/env python3
"""The codac side of bench_vs_codac.py: a worker process that paves a slider-crank feasible
set with codac 2, round after round, on command.

Run as a separate process, never imported: ``import codac`` switches the process to upward
rounding and never restores it, which would change every float computation made after it
(boundfit's included). Everything this script needs is read from a JSON job file *before*
codac is imported, and it writes only the boxes codac returns (no arithmetic on them) and
raw time.process_time() stamps, so the volumes and the times are computed by the caller in
round-to-nearest.

Usage:  python benchmarks/codac_pave.py JOB.json OUT.npz

JOB.json: {"model": "slider2" | "slider3" | "slider4", "theta": [...], "y_lo": [...],
"y_hi": [...], "box": [[lo, hi], ...], "eps": float}. The constraint of measurement k is
f(theta_k, p) in [y_lo_k, y_hi_k] (the caller passes boundfit's Data.y_lo/y_hi, so both
libraries solve the same problem). Models (p = L):

* slider2: L1 cos(t) + sqrt(L2^2 - (L1 sin(t))^2)
* slider3: L1 cos(t) + sqrt(L2^2 - (L1 sin(t) - e)^2)                    (L = L1, L2, e)
* slider4: L1 cos(t + t0) + sqrt(L2^2 - (L1 sin(t + t0) - e)^2)   (L = L1, L2, e, t0)

One codac.SepInverse per measurement, all combined by one codac.SepInter, paved by
codac.pave(box, sep, eps).

Protocol (stdin / stdout, one line each): the worker prints "ready" once codac is imported.
For each line "pave R" it builds the separators and paves the box; on round R = 0 (the
paving is the same every round) it writes OUT.npz: inner (M, n, 2), bound (K, n, 2) float
arrays of the non-empty boxes of PavingInOut.inner / .bound and meta (a JSON string: codac
version, box counts, empties dropped); then it prints "done t0 t1 t2" (process_time before
the build, after it, after the pave; codac's pave is single-threaded, so CPU ~ wall).
"quit" (or end of input) ends it.
"""

from __future__ import annotations

import json
import sys
import time

import numpy as np


def read_job(path: str) -> dict:
    """The job, every number converted to float before codac is imported."""
    with open(path) as f:
        job = json.load(f)
    return {"model": str(job["model"]), "theta": [float(t) for t in job["theta"]],
            "y_lo": [float(v) for v in job["y_lo"]], "y_hi": [float(v) for v in job["y_hi"]],
            "box": [[float(a), float(b)] for a, b in job["box"]], "eps": float(job["eps"])}


def main(argv: list[str]) -> int:
    if len(argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    job = read_job(argv[1])
    out_path = argv[2]
    theta, y_lo, y_hi, box, eps, kind = (job["theta"], job["y_lo"], job["y_hi"], job["box"],
                                         job["eps"], job["model"])

    import codac  # only now: from here on the process rounds upward

    def expr(L, t):
        if kind == "slider2":
            return L[0] * codac.cos(t) + codac.sqrt(
                codac.sqr(L[1]) - codac.sqr(L[0] * codac.sin(t)))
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

    def save(paving):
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
                "n_measurements": len(theta), "eps": eps,
                "n_inner": int(inner.shape[0]), "n_bound": int(bound.shape[0]),
                "empty_inner_dropped": inner_empty, "empty_bound_dropped": bound_empty}
        np.savez(out_path, inner=inner, bound=bound, meta=np.array(json.dumps(meta)))

    print("ready", flush=True)
    for line in sys.stdin:
        words = line.split()
        if not words or words[0] == "quit":
            break
        if words[0] != "pave" or len(words) != 2:
            print(f"error: unknown command {line.strip()!r}", flush=True)
            return 2
        t0 = time.process_time()
        sep, keep, _var = build()
        t1 = time.process_time()
        paving = codac.pave(codac.IntervalVector(box), sep, eps)
        t2 = time.process_time()
        if int(words[1]) == 0:
            save(paving)
        del keep, sep, paving
        print(f"done {t0!r} {t1!r} {t2!r}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
