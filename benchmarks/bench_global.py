"""global_lsq against multistart Levenberg-Marquardt with the same success guarantee.

For each problem: the time of ``global_lsq`` (a proof: an enclosure of the global minimum and
of every minimiser), then multistart LM (``scipy.optimize.least_squares``, method "lm", exact
Jacobian): the success probability p of one start drawn uniformly over the box is estimated
from ``--starts`` random starts (success: S at the end point within 1e-6 relative of the
proven minimum), the number of starts needed to succeed with 99% probability is
ceil(log(0.01) / log(1 - p)), and that many fresh starts are timed. Multistart gives a
probability, never a proof, and needs p, which one only knows after solving the problem.

    .venv/bin/python benchmarks/bench_global.py [--starts 200] [--repeat 3] [--markdown]
"""

from __future__ import annotations

import argparse
import math
import platform
import time

import numpy as np
from scipy.optimize import least_squares

from boundfit import Data, exp, model, sin
from boundfit.estimate.global_lsq import global_lsq
from boundfit.models.slider_crank import x_c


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


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--starts", type=int, default=200)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--markdown", action="store_true")
    args = ap.parse_args()
    rng = np.random.default_rng(12345)
    rows = []
    for name, m, data, box in problems():
        best = math.inf
        for _ in range(args.repeat):
            res = global_lsq(m, data, box, tol=1e-8)
            best = min(best, res.time)
        target = float(res.minimum.hi)
        lo = np.array([box[k][0] for k in m.params])
        hi = np.array([box[k][1] for k in m.params])
        starts = lo + (hi - lo) * rng.random((args.starts, len(lo)))
        ok = np.array([lm_start(m, data, x0) <= target * (1 + 1e-6) + 1e-12 for x0 in starts])
        p = ok.mean()
        if p >= 1:
            need = 1
        elif p <= 0:
            need = None
        else:
            need = math.ceil(math.log(0.01) / math.log(1 - p))
        if need is None:
            t_multi = math.inf
        else:
            fresh = lo + (hi - lo) * rng.random((need, len(lo)))
            t0 = time.perf_counter()
            for x0 in fresh:
                lm_start(m, data, x0)
            t_multi = time.perf_counter() - t0
        rows.append((name, res.status, res.n_boxes, best, p, need, t_multi))
    head = ("problem", "global_lsq status", "boxes", "global_lsq s", "p (1 LM start)",
            "starts for 99%", "multistart s")
    fmt = [str, str, str, lambda v: f"{v:.3f}", lambda v: f"{v:.3f}",
           lambda v: "never" if v is None else str(v), lambda v: f"{v:.3f}"]
    table = [[f(v) for f, v in zip(fmt, row)] for row in rows]
    print(f"# {platform.processor() or platform.machine()}, python {platform.python_version()}, "
          f"{args.starts} starts to estimate p, best of {args.repeat} global_lsq runs, tol=1e-8")
    if args.markdown:
        print("| " + " | ".join(head) + " |")
        print("|" + "---|" * len(head))
        for r in table:
            print("| " + " | ".join(r) + " |")
    else:
        w = [max(len(h), *(len(r[i]) for r in table)) for i, h in enumerate(head)]
        print("  ".join(h.ljust(w[i]) for i, h in enumerate(head)))
        for r in table:
            print("  ".join(c.ljust(w[i]) for i, c in enumerate(r)))


if __name__ == "__main__":
    main()
