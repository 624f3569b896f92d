#!/usr/bin/env python3
"""The codac side of bench_vector.py: a worker process that paves the feasible set of a
planar nR arm's calibration from (x, y) end-effector data with codac 2 (codac.pave), round
after round, on command.

Run as a separate process, never imported: ``import codac`` switches the process to upward
rounding and never restores it. Everything this script needs is read from a JSON job file
*before* codac is imported; it writes only what codac returns: the boxes (no arithmetic on
them), its evaluations at check points, and raw time.process_time() stamps (the caller
subtracts them, in round-to-nearest).

Usage:  python benchmarks/codac_vector.py JOB.json OUTDIR

JOB.json: {"n": joints, "offsets": bool, "base": bool, "params": [...] (boundfit's order:
L1 .. Ln, d1 .. dn if offsets, x0, y0 if base), "q": [[q_1 of every pose], ..., [q_n ...]],
"y_lo": [[x_lo ...], [y_lo ...]], "y_hi": [[x_hi ...], [y_hi ...]] (boundfit's outer
targets, Data.output_targets), "box": [[lo, hi], ...], "eps": [eps_0, eps_1, ...],
"check_points": [[p_1, ..., p_n], ...]}.

The model is boundfit's planar_arm, written the same way: per pose k, the readings' sums
S_i = q_1 + ... + q_i are codac.Interval constants (codac's outward sum of the doubles, the
set boundfit encloses too), the offsets' sums D_i = d_1 + ... + d_i are expressions, and

    a_i = S_i + D_i,   x = x0 + sum_i L_i cos a_i,   y = y0 + sum_i L_i sin a_i

(without offsets a_i = S_i, and cos S_i, sin S_i are interval constants). One
AnalyticFunction f_k(p) = vec(x, y) per pose, one S_k = SepInverse(f_k, [x_lo, x_hi] x
[y_lo, y_hi]) per pose, combined by ONE codac.SepInter([S_1, ..., S_N]) (chaining & would
nest N levels), paved by codac.pave(box, sep, eps).

Protocol (stdin / stdout, one line each): at start the worker evaluates every f_k at the
check points (f_k.eval of the point box), writes OUTDIR/check.npz (lo, hi: (P, 2, N)) and
prints "ready". Then, for each line "pave I R" it builds the separators and paves the box
with eps_I, writes OUTDIR/pave_I.npz (inner (M, n, 2), bound (K, n, 2): the non-empty boxes
of PavingInOut.inner / .bound, and codac's version; only on round R = 0, the paving being
the same every round) and prints "done t0 t1 t2" (process_time before the build, after it,
after the pave). "quit" (or end of input) ends it.
"""

from __future__ import annotations

import json
import os
import sys

import numpy as np

from codac_suite import PaveWorker, worker_main   # numpy only: codac is imported by Worker


def read_job(path: str) -> dict:
    """The job, with every number converted to float before codac is imported."""
    with open(path) as f:
        job = json.load(f)
    return {"n": int(job["n"]), "offsets": bool(job["offsets"]), "base": bool(job["base"]),
            "params": [str(p) for p in job["params"]],
            "q": [[float(v) for v in row] for row in job["q"]],
            "y_lo": [[float(v) for v in row] for row in job["y_lo"]],
            "y_hi": [[float(v) for v in row] for row in job["y_hi"]],
            "box": [[float(a), float(b)] for a, b in job["box"]],
            "eps": [float(e) for e in job["eps"]],
            "check_points": [[float(v) for v in p] for p in job.get("check_points", [])]}


class Worker(PaveWorker):
    def __init__(self, job: dict, outdir: str):
        import codac                      # only now: from here on the process rounds upward
        self.codac, self.job, self.outdir = codac, job, outdir
        self.n_poses = len(job["q"][0])
        expected = [f"L{i}" for i in range(1, job["n"] + 1)]
        expected += [f"d{i}" for i in range(1, job["n"] + 1)] if job["offsets"] else []
        expected += ["x0", "y0"] if job["base"] else []
        if job["params"] != expected:
            raise ValueError(f"parameters {job['params']} are not planar_arm's {expected}")

    def expressions(self, p, k: int):
        """(x, y) of pose k as codac expressions of the parameter vector p."""
        c, job, n = self.codac, self.job, self.job["n"]
        index = {name: i for i, name in enumerate(job["params"])}
        x = p[index["x0"]] if job["base"] else None
        y = p[index["y0"]] if job["base"] else None
        readings = offset = None
        for i in range(1, n + 1):
            q = c.Interval(job["q"][i - 1][k])
            readings = q if readings is None else readings + q      # outward, in codac
            L = p[index[f"L{i}"]]
            if job["offsets"]:
                d = p[index[f"d{i}"]]
                offset = d if offset is None else offset + d
                angle = readings + offset
                tx, ty = L * c.cos(angle), L * c.sin(angle)
            else:
                tx, ty = L * c.cos(readings), L * c.sin(readings)    # interval constants
            x = tx if x is None else x + tx
            y = ty if y is None else y + ty
        return x, y

    def functions(self):
        """One AnalyticFunction of the parameter vector per pose, with values (x, y)."""
        c = self.codac
        p = c.VectorVar(len(self.job["params"]))
        return [c.AnalyticFunction([p], c.vec(*self.expressions(p, k)))
                for k in range(self.n_poses)], p

    def build(self):
        c, job = self.codac, self.job
        fs, p = self.functions()
        seps = [c.SepInverse(f, c.IntervalVector([[job["y_lo"][0][k], job["y_hi"][0][k]],
                                                  [job["y_lo"][1][k], job["y_hi"][1][k]]]))
                for k, f in enumerate(fs)]
        return c.SepInter(seps), (seps, fs, p)   # keep the parts alive as long as sep

    def check(self) -> None:
        fs, _p = self.functions()
        pts = self.job["check_points"]
        lo = np.zeros((len(pts), 2, self.n_poses))
        hi = np.zeros((len(pts), 2, self.n_poses))
        for i, x in enumerate(pts):
            box = self.codac.IntervalVector([[v, v] for v in x])
            for k, f in enumerate(fs):
                r = f.eval(box)
                for j in range(2):
                    lo[i, j, k], hi[i, j, k] = r[j].lb(), r[j].ub()
        np.savez(os.path.join(self.outdir, "check.npz"), lo=lo, hi=hi)


def main(argv: list[str]) -> int:
    return worker_main(argv, Worker, read_job, __doc__)


if __name__ == "__main__":
    sys.exit(main(sys.argv))
