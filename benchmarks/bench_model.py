#!/usr/bin/env python3
"""Cost of evaluating and contracting a traced model over B boxes x N measurements.

The model is the slider-crank position x_c(theta; L1, L2) = L1 cos(theta) +
sqrt(L2**2 - (L1 sin(theta))**2). For B parameter boxes [L1] x [L2] and N measurements
theta_k (one turn) with bounded-error data y_k in [x_c(theta_k, 2, 6) - 0.1, ... + 0.1], it
times, in total milliseconds and in nanoseconds per (box, measurement) pair (best of
--repeat timings after one warm-up call):

* ``eval_boxes`` in natural, centred (mean value) and combined form, each giving a (B, N)
  IntervalArray (the time includes ``box_leaves``, i.e. reshaping the boxes to (B, 1));
* one HC4 forward-backward sweep, ``hc4_revise(graph, leaves, targets)`` with the leaves
  prepared outside the timed region;
* ``contract(..., max_iter=1)``: one sweep plus intersecting the N per-measurement
  results into new boxes;
* for reference, the float point-mode evaluation ``x_c(theta, L1, L2)`` with L1, L2 of
  shape (B, 1) (box midpoints) and theta of shape (N,), and the same expression written
  directly in numpy.

The same timings are repeated for smaller box counts --B-small (default 10**3 and 10**2)
to show how fixed per-call overhead and cache effects weigh as the arrays shrink.
--profile runs cProfile on one natural evaluation and one HC4 sweep and prints the top 8
functions by cumulative and by internal time.

Boxes: centres L1 = 2 + U(-0.05, 0.05), L2 = 6 + U(-0.05, 0.05), widths log-uniform in
[1e-3, 1e-1] per parameter; a fraction --wide (default 5 %) of the boxes are wide instead
(widths uniform in [0.5, 2]). theta = 2 pi k / N, k = 0..N-1.

Usage:  python benchmarks/bench_model.py [--B B] [--N N] [--repeat R] [--markdown] [--profile]
"""

from __future__ import annotations

import argparse
import cProfile
import io
import os
import platform
import pstats
import sys

import numpy as np

from boundfit import cos, interval as iv, model, sin, sqrt
from boundfit.contract import contract, hc4_revise
from boundfit.interval import rounding as _rounding
from benchlib import best_time, fmt_ratio, print_table, source_fingerprint


SOURCE = source_fingerprint(("interval", "expr", "contract"))   # the code that is timed


@model(inputs=["theta"], params=["L1", "L2"])
def x_c(theta, L1, L2):
    return L1 * cos(theta) + sqrt(L2**2 - (L1 * sin(theta))**2)


def x_c_numpy(theta, L1, L2):
    return L1 * np.cos(theta) + np.sqrt(L2**2 - (L1 * np.sin(theta))**2)


# --- data ------------------------------------------------------------------------------

def make_boxes(b: int, wide: float, rng: np.random.Generator) -> iv.IntervalArray:
    centre = np.column_stack([2.0 + rng.uniform(-0.05, 0.05, b),
                              6.0 + rng.uniform(-0.05, 0.05, b)])
    width = 10.0 ** rng.uniform(-3.0, -1.0, (b, 2))
    is_wide = rng.random(b) < wide
    width[is_wide] = rng.uniform(0.5, 2.0, (int(is_wide.sum()), 2))
    return iv.IntervalArray(centre - width / 2, centre + width / 2)


def make_problem(b: int, n: int, wide: float, seed: int):
    rng = np.random.default_rng(seed)
    boxes = make_boxes(b, wide, rng)
    theta = 2 * np.pi * np.arange(n) / n
    y = x_c_numpy(theta, 2.0, 6.0)
    return boxes, theta, y - 0.1, y + 0.1


# --- timing ----------------------------------------------------------------------------

def cases(boxes, theta, y_lo, y_hi):
    """name -> zero-argument callable, in table order."""
    inputs = {"theta": theta}
    leaves = x_c.box_leaves(boxes, inputs)
    targets = [iv.IntervalArray(y_lo.reshape(1, -1), y_hi.reshape(1, -1))]
    mid = boxes.mid
    L1, L2 = mid[:, 0:1].copy(), mid[:, 1:2].copy()
    return {
        "float point mode x_c(theta, L1, L2)": lambda: x_c(theta, L1, L2),
        "float, numpy expression directly": lambda: x_c_numpy(theta, L1, L2),
        "natural form (eval_boxes)": lambda: x_c.eval_boxes(boxes, inputs, form="natural"),
        "centred form (eval_boxes)": lambda: x_c.eval_boxes(boxes, inputs, form="centred"),
        "combined form (eval_boxes)": lambda: x_c.eval_boxes(boxes, inputs, form="combined"),
        "one HC4 sweep (hc4_revise)": lambda: hc4_revise(x_c.graph, leaves, targets),
        "contract(max_iter=1)": lambda: contract(x_c, boxes, inputs, y_lo, y_hi, max_iter=1),
    }


def run_size(b: int, n: int, args) -> dict[str, float]:
    boxes, theta, y_lo, y_hi = make_problem(b, n, args.wide, args.seed)
    out = {}
    for name, fn in cases(boxes, theta, y_lo, y_hi).items():
        out[name] = best_time(fn, args.repeat)
        iv.check_rounding_mode()
    return out


def sanity(b: int, n: int, args) -> list[str]:
    """A few facts about the results, so that the timings can be matched to work done."""
    boxes, theta, y_lo, y_hi = make_problem(b, n, args.wide, args.seed)
    inputs = {"theta": theta}
    lines = []
    truth = x_c_numpy(theta, boxes.mid[:, 0:1], boxes.mid[:, 1:2])
    for form in ("natural", "centred", "combined"):
        e = x_c.eval_boxes(boxes, inputs, form=form)
        with np.errstate(invalid="ignore"):
            w = e.hi - e.lo
        ok = bool(np.all((e.lo <= truth) & (truth <= e.hi)))
        lines.append(f"{form:8s}: median width {np.nanmedian(w):.3g}, mean width "
                     f"{np.nanmean(w):.3g}, encloses f(midpoint) everywhere: "
                     f"{'yes' if ok else 'NO'}")
    res = contract(x_c, boxes, inputs, y_lo, y_hi, max_iter=1)
    live = ~res.infeasible
    w0 = boxes.hi - boxes.lo
    w1 = np.where(live[:, None], res.boxes.hi - res.boxes.lo, 0.0)
    shrink = 1 - w1[live] / w0[live]
    lines.append(f"contract(max_iter=1): {int(res.infeasible.sum())} of {b} boxes proved "
                 f"infeasible; surviving boxes' widths shrank by {100 * np.median(shrink):.1f} % "
                 f"(median), {100 * shrink.max():.1f} % (max)")
    return lines


# --- profiling -------------------------------------------------------------------------

def profile(b: int, n: int, args, top: int = 8) -> None:
    boxes, theta, y_lo, y_hi = make_problem(b, n, args.wide, args.seed)
    fns = cases(boxes, theta, y_lo, y_hi)
    for name in ("natural form (eval_boxes)", "one HC4 sweep (hc4_revise)"):
        fn = fns[name]
        fn()                               # warm-up outside the profile
        prof = cProfile.Profile()
        prof.enable()
        fn()
        prof.disable()
        for sort in ("cumulative", "tottime"):
            s = io.StringIO()
            st = pstats.Stats(prof, stream=s).strip_dirs().sort_stats(sort)
            st.print_stats(top)
            body = s.getvalue()
            # keep the header line with the totals and the table itself
            lines = [ln for ln in body.splitlines() if ln.strip()]
            keep = [ln for ln in lines if "function calls" in ln]
            start = next((i for i, ln in enumerate(lines)
                          if ln.lstrip().startswith("ncalls")), None)
            if start is not None:
                keep += lines[start:]
            print(f"cProfile, {name}, B = {b}, N = {n}: top {top} by {sort} time")
            for ln in keep:
                print("    " + ln)
            print()


# --- output ----------------------------------------------------------------------------

def fmt_ms(t):
    ms = t * 1e3
    return f"{ms:.0f}" if ms >= 100 else f"{ms:.1f}" if ms >= 1 else f"{ms:.3f}"


def fmt_ns(v):
    return f"{v:.0f}" if v >= 100 else f"{v:.1f}" if v >= 10 else f"{v:.2f}"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--B", type=int, default=10**4, help="boxes (default 10^4)")
    ap.add_argument("--N", type=int, default=100, help="measurements (default 100)")
    ap.add_argument("--B-small", type=int, nargs="*", default=[10**3, 10**2],
                    help="box counts for the smaller-size columns (default 1000 100; "
                         "none given skips them)")
    ap.add_argument("--repeat", type=int, default=5, help="timed repeats, best taken (default 5)")
    ap.add_argument("--wide", type=float, default=0.05,
                    help="fraction of wide boxes (widths 0.5..2; default 0.05)")
    ap.add_argument("--seed", type=int, default=12345)
    ap.add_argument("--markdown", action="store_true", help="print the table in Markdown")
    ap.add_argument("--profile", action="store_true",
                    help="cProfile one natural evaluation and one HC4 sweep (top 8 functions)")
    args = ap.parse_args(argv)

    sizes = [args.B] + [b for b in args.B_small if b > 0 and b != args.B]
    results = {b: run_size(b, args.N, args) for b in sizes}

    prefix = "    " if args.markdown else ""
    env = [f"python {platform.python_version()}, numpy {np.__version__}, machine "
           f"{platform.machine()}, {os.cpu_count()} CPUs, load average "
           + ", ".join(f"{x:.2f}" for x in os.getloadavg()),
           SOURCE,
           "C kernels (_accel): "
           + ("in use" if _rounding.USE_ACCEL else "not in use (numpy kernels)"),
           f"model: {x_c.text}  ({len(x_c.graph.nodes)} nodes)",
           f"N = {args.N}, B = {', '.join(map(str, sizes))}, wide boxes {100 * args.wide:g} %, "
           f"best of {args.repeat} after 1 warm-up, seed = {args.seed}"]
    for line in env:
        print(prefix + line)
    print()

    ref = "float point mode x_c(theta, L1, L2)"
    headers = ["operation"]
    for b in sizes:
        headers += [f"B={b}: ms", f"B={b}: ns/(box·meas)"]
    headers += [f"vs float point mode (B={args.B})"]
    rows = []
    for name in results[args.B]:
        row = [name]
        for b in sizes:
            t = results[b][name]
            row += [fmt_ms(t), fmt_ns(t / (b * args.N) * 1e9)]
        row.append(fmt_ratio(results[args.B][name] / results[args.B][ref]))
        rows.append(row)
    print_table(headers, rows, args.markdown)
    print()
    for line in sanity(args.B, args.N, args):
        print(prefix + line)
    if args.profile:
        print()
        profile(args.B, args.N, args)
    return 0


if __name__ == "__main__":
    sys.exit(main())
