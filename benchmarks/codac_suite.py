#!/usr/bin/env python3
"""The codac side of bench_suite.py: a worker process that paves one problem of suite.py
with codac 2 (codac.pave), round after round, on command.

Run as a separate process, never imported: ``import codac`` switches the process to upward
rounding and never restores it. Everything this script needs is read from a JSON job file
*before* codac is imported; it then builds the separators from the problem's formula
(suite.py, one AnalyticFunction of the parameters per measurement with that measurement's
inputs as constants: floats, or codac.Interval for an interval input) and writes only what
codac returns: the boxes (no arithmetic on them), its evaluations at check points, and raw
time.process_time() stamps (the caller subtracts them, in round-to-nearest).

Usage:  python benchmarks/codac_suite.py JOB.json OUTDIR

JOB.json: {"problem": name in suite.PROBLEMS, "params": [...], "inputs": {name: [...]
floats, or {"lo": [...], "hi": [...]}}, "y_lo": [...], "y_hi": [...], "box": [[lo, hi], ...],
"outliers": q, "eps": [eps_0, eps_1, ...], "check_points": [[p_1, ..., p_n], ...]}.

Separator: S_k = codac.SepInverse(f_k, Interval(y_lo_k, y_hi_k)) for every measurement k,
combined by ONE codac.SepInter([S_1, ..., S_N]) (chaining & would nest N levels), or by
codac.SepQInter(q, [S_1, ..., S_N]) when q = outliers > 0 (the q-relaxed intersection).

Protocol (stdin / stdout, one line each): at start the worker evaluates every f_k at the
check points (f_k.eval of the point box), writes OUTDIR/check.npz (lo, hi: (P, N)) and
prints "ready". Then, for each line "pave I R" it builds the separators and paves the box
with eps_I, writes OUTDIR/pave_I.npz (inner (M, n, 2), bound (K, n, 2): the non-empty boxes
of PavingInOut.inner / .bound; only on round R = 0, the paving being the same every round)
and prints "done t0 t1 t2" (process_time before the build, after it, after the pave).
"quit" (or end of input) ends it.
"""

from __future__ import annotations

import json
import os
import sys
import time

import numpy as np


def read_job(path: str) -> dict:
    """The job, with every number converted to float before codac is imported."""
    with open(path) as f:
        job = json.load(f)
    inputs = {}
    for name, v in job["inputs"].items():
        inputs[name] = ((tuple(float(a) for a in v["lo"]), tuple(float(b) for b in v["hi"]))
                        if isinstance(v, dict) else tuple(float(a) for a in v))
    return {"problem": str(job["problem"]), "params": list(job["params"]), "inputs": inputs,
            "y_lo": [float(v) for v in job["y_lo"]], "y_hi": [float(v) for v in job["y_hi"]],
            "box": [[float(a), float(b)] for a, b in job["box"]],
            "outliers": int(job.get("outliers", 0)), "eps": [float(e) for e in job["eps"]],
            "check_points": [[float(v) for v in p] for p in job.get("check_points", [])]}


class CodacMath:
    """The math namespace of suite.py's formulas, on codac expressions."""

    def __init__(self, codac):
        self.exp, self.log, self.sin, self.cos = codac.exp, codac.log, codac.sin, codac.cos
        self.sqrt, self.sqr = codac.sqrt, codac.sqr


class PaveWorker:
    """What every codac worker of the benchmarks does with its separator (build() of the
    subclass): pave the job's box at eps_I and save the boxes (codac_vector.py too)."""

    def pave(self, i: int, first: bool) -> tuple[float, float, float]:
        t0 = time.process_time()
        sep, keep = self.build()
        t1 = time.process_time()
        paving = self.codac.pave(self.codac.IntervalVector(self.job["box"]), sep,
                                 self.job["eps"][i])
        t2 = time.process_time()
        if first:
            self.save(paving, os.path.join(self.outdir, f"pave_{i}.npz"))
        del keep
        return t0, t1, t2

    def save(self, paving, path: str) -> None:
        c, n = self.codac, len(self.job["params"])

        def boxes(which):
            out = [[[x[j].lb(), x[j].ub()] for j in range(x.size())]
                   for x in paving.boxes(which) if not x.is_empty()]
            return np.array(out, dtype=float).reshape(-1, n, 2)
        np.savez(path, inner=boxes(c.PavingInOut.inner), bound=boxes(c.PavingInOut.bound),
                 version=np.array(getattr(c, "__version__", "unknown")))


def serve(worker: PaveWorker) -> int:
    """The protocol of the module's docstring on stdin / stdout, after the check."""
    worker.check()
    print("ready", flush=True)
    for line in sys.stdin:
        words = line.split()
        if not words or words[0] == "quit":
            break
        if words[0] != "pave" or len(words) != 3:
            print(f"error: unknown command {line.strip()!r}", flush=True)
            return 2
        t0, t1, t2 = worker.pave(int(words[1]), int(words[2]) == 0)
        print(f"done {t0!r} {t1!r} {t2!r}", flush=True)
    return 0


class Worker(PaveWorker):
    def __init__(self, job: dict, outdir: str):
        import suite                      # numpy only; its data functions are not called
        import codac                      # only now: from here on the process rounds upward
        self.codac, self.job, self.outdir = codac, job, outdir
        self.formula = suite.formula_of(job["problem"])
        self.math = CodacMath(codac)
        self.n_meas = len(job["y_lo"])

    def input_constants(self, k: int) -> dict:
        """Measurement k's inputs: floats, or codac.Interval for interval inputs."""
        out = {}
        for name, v in self.job["inputs"].items():
            out[name] = (self.codac.Interval(v[0][k], v[1][k]) if isinstance(v[0], tuple)
                         else v[k])
        return out

    def functions(self):
        """One AnalyticFunction of the parameter vector per measurement."""
        c = self.codac
        p = c.VectorVar(len(self.job["params"]))
        params = {name: p[i] for i, name in enumerate(self.job["params"])}
        return [c.AnalyticFunction([p], self.formula(self.math, **self.input_constants(k),
                                                     **params))
                for k in range(self.n_meas)], p

    def build(self):
        c = self.codac
        fs, p = self.functions()
        seps = [c.SepInverse(f, c.Interval(lo, hi))
                for f, lo, hi in zip(fs, self.job["y_lo"], self.job["y_hi"])]
        q = self.job["outliers"]
        sep = c.SepQInter(q, seps) if q > 0 else c.SepInter(seps)
        return sep, (seps, fs, p)          # keep the parts alive as long as sep

    def check(self) -> None:
        fs, _p = self.functions()
        pts = self.job["check_points"]
        lo = np.zeros((len(pts), self.n_meas))
        hi = np.zeros((len(pts), self.n_meas))
        for i, x in enumerate(pts):
            box = self.codac.IntervalVector([[v, v] for v in x])
            for k, f in enumerate(fs):
                r = f.eval(box)
                lo[i, k], hi[i, k] = r.lb(), r.ub()
        np.savez(os.path.join(self.outdir, "check.npz"), lo=lo, hi=hi)

def worker_main(argv: list[str], worker_class, read, usage: str) -> int:
    """A codac worker's command line: JOB.json OUTDIR, then the protocol (serve)."""
    if len(argv) != 3:
        print(usage, file=sys.stderr)
        return 2
    return serve(worker_class(read(argv[1]), argv[2]))


def main(argv: list[str]) -> int:
    return worker_main(argv, Worker, read_job, __doc__)


if __name__ == "__main__":
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    sys.exit(main(sys.argv))
