#!/usr/bin/env python3
"""Throughput of boundfit's interval arithmetic against float numpy, crival and mpmath.iv.

For each operation (+, -, *, /, sqr, sqrt, exp, sin) on N random intervals (default 10**6)
it reports, in nanoseconds per element (best of --repeat timings after one warm-up call):

* float:    the same numpy float64 operation on N floats (x + y, np.square(x), np.sin(x), ...);
* boundfit: ``boundfit.interval`` on an ``IntervalArray`` of N intervals;
* crival:   the ``ival`` module of the PyPI package crival (numpy interval arrays over a C
            library with correctly rounded functions), on the same N intervals;
* mpmath.iv: scalar interval objects in a Python loop over a smaller sample (--mp-n,
            default 2000), scaled per element.

Ratios: boundfit / float, boundfit / crival, and mpmath / boundfit (the speed-up).
Operand construction is outside the timed region for every library.

A second table compares tightness on --tight-n (default 10**5) point-ish intervals (width
0 to 4 ulps): the mean width of the result in ulps for boundfit and crival, and how often
boundfit's result is wider than crival's (crival is the tightest binary64 enclosure).

Usage:  python benchmarks/bench_interval.py [--n N] [--repeat R] [--markdown]
"""

from __future__ import annotations

import argparse
import platform
import sys

import numpy as np

from boundfit import interval as iv
from benchlib import best_time, fmt_ratio, print_table, source_fingerprint


SOURCE = source_fingerprint(("interval",))   # taken at import, i.e. the code that is timed

try:  # crival installs the module `ival`
    import ival as crival
    CRIVAL_ERROR = None
except Exception as exc:  # noqa: BLE001  (not installed, or its C library failed to load)
    crival = None
    CRIVAL_ERROR = f"{type(exc).__name__}: {exc}"

try:
    from mpmath import iv as mpiv
    import mpmath
    MPMATH_ERROR = None
except Exception as exc:  # noqa: BLE001
    mpiv = None
    MPMATH_ERROR = f"{type(exc).__name__}: {exc}"

OPS = ["add", "sub", "mul", "div", "sqr", "sqrt", "exp", "sin"]
LABEL = {"add": "X + Y", "sub": "X - Y", "mul": "X * Y", "div": "X / Y",
         "sqr": "sqr(X)", "sqrt": "sqrt(X)", "exp": "exp(X)", "sin": "sin(X)"}


# --- data ------------------------------------------------------------------------------

def make_data(n: int, seed: int) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Finite, nonzero-width random intervals: general, positive, divisor excluding zero."""
    rng = np.random.default_rng(seed)

    def widths(k):
        return rng.uniform(1e-6, 1.0, k)

    def general(k):
        lo = rng.uniform(-10.0, 10.0, k)
        return lo, lo + widths(k)

    x = general(n)
    y = general(n)
    pos_lo = rng.uniform(1e-3, 100.0, n)
    positive = (pos_lo, pos_lo + widths(n))
    a = rng.uniform(0.5, 10.0, n)
    b = a + widths(n)
    neg = rng.random(n) < 0.5                      # half the divisors negative, none contain 0
    divisor = (np.where(neg, -b, a), np.where(neg, -a, b))
    return {"x": x, "y": y, "positive": positive, "divisor": divisor}


def operands(op: str, data: dict) -> tuple[str, ...]:
    """Which data sets an operation reads."""
    return {"add": ("x", "y"), "sub": ("x", "y"), "mul": ("x", "y"), "div": ("x", "divisor"),
            "sqr": ("x",), "sqrt": ("positive",), "exp": ("x",), "sin": ("x",)}[op]


# --- timing ----------------------------------------------------------------------------

FLOAT_FN = {
    "add": lambda x, y: x + y, "sub": lambda x, y: x - y, "mul": lambda x, y: x * y,
    "div": lambda x, y: x / y, "sqr": np.square, "sqrt": np.sqrt, "exp": np.exp, "sin": np.sin,
}

BOUNDFIT_FN = {
    "add": lambda x, y: x + y, "sub": lambda x, y: x - y, "mul": lambda x, y: x * y,
    "div": lambda x, y: x / y, "sqr": iv.sqr, "sqrt": iv.sqrt, "exp": iv.exp, "sin": iv.sin,
}


def crival_fn(op: str):
    binary = {"add": lambda x, y: x + y, "sub": lambda x, y: x - y,
              "mul": lambda x, y: x * y, "div": lambda x, y: x / y}
    if op in binary:
        return binary[op]
    return getattr(crival, op)     # crival.sqr, .sqrt, .exp, .sin (the tight versions)


def mpmath_fn(op: str):
    binary = {"add": lambda x, y: x + y, "sub": lambda x, y: x - y,
              "mul": lambda x, y: x * y, "div": lambda x, y: x / y}
    if op in binary:
        return binary[op]
    return {"sqr": lambda x: x ** 2, "sqrt": mpiv.sqrt, "exp": mpiv.exp, "sin": mpiv.sin}[op]


def time_float(op, data, names, repeat):
    args = [data[k][0] for k in names]
    fn = FLOAT_FN[op]
    return best_time(lambda: fn(*args), repeat)


def time_boundfit(op, data, names, repeat):
    args = [iv.IntervalArray(*data[k]) for k in names]
    fn = BOUNDFIT_FN[op]
    return best_time(lambda: fn(*args), repeat)


def time_crival(op, data, names, repeat):
    args = [crival.Interval(*data[k]) for k in names]
    fn = crival_fn(op)
    return best_time(lambda: fn(*args), repeat)


def time_mpmath(op, data, names, repeat, m):
    cols = [[mpiv.mpf([float(lo), float(hi)]) for lo, hi in zip(data[k][0][:m], data[k][1][:m])]
            for k in names]
    fn = mpmath_fn(op)
    if len(cols) == 1:
        (xs,) = cols
        run = lambda: [fn(x) for x in xs]  # noqa: E731
    else:
        xs, ys = cols
        run = lambda: [fn(x, y) for x, y in zip(xs, ys)]  # noqa: E731
    return best_time(run, repeat)


# --- tightness -------------------------------------------------------------------------

def _ordinal(x: np.ndarray) -> np.ndarray:
    """Floats mapped to integers so that consecutive floats differ by 1 (+0 and -0 both 0)."""
    i = np.ascontiguousarray(x, dtype=np.float64).view(np.int64)
    return np.where(i < 0, -(i & np.int64(0x7FFFFFFFFFFFFFFF)), i)


def ulp_width(lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    return (_ordinal(hi) - _ordinal(lo)).astype(np.float64)


def tightness(n: int, seed: int):
    """Mean result width in ulps on point-ish intervals (0 to 4 ulps wide), per op."""
    rng = np.random.default_rng(seed + 1)

    def pointish(lo):
        k = rng.integers(0, 5, lo.size)
        hi = lo + k * np.abs(np.spacing(lo))
        return lo, np.maximum(hi, lo)

    x = pointish(rng.uniform(-10.0, 10.0, n))
    y = pointish(rng.uniform(-10.0, 10.0, n))
    p = pointish(rng.uniform(1e-3, 100.0, n))
    a = rng.uniform(0.5, 10.0, n)
    d = pointish(np.where(rng.random(n) < 0.5, -a, a))
    sets = {"x": x, "y": y, "positive": p, "divisor": d}
    rows = []
    for op in OPS:
        names = operands(op, sets)
        b = BOUNDFIT_FN[op](*[iv.IntervalArray(*sets[k]) for k in names])
        c = crival_fn(op)(*[crival.Interval(*sets[k]) for k in names])
        wb = ulp_width(b.lo, b.hi)
        wc = ulp_width(np.asarray(c.lo), np.asarray(c.hi))
        contains = bool(np.all((b.lo <= c.lo) & (c.hi <= b.hi)))
        rows.append({"op": LABEL[op], "boundfit": wb.mean(), "crival": wc.mean(),
                     "wider": float(np.mean(wb > wc)), "excess": float(np.mean(wb - wc)),
                     "contains": contains})
    return rows


# --- output ----------------------------------------------------------------------------

def fmt(v, spec="{:.2f}"):
    return "n/a" if v is None else spec.format(v)


def fmt_ns(v):
    if v is None:
        return "n/a"
    return f"{v:.0f}" if v >= 100 else f"{v:.2f}"


def environment_lines(args):
    lines = [f"python {platform.python_version()}, numpy {np.__version__}, "
             f"machine {platform.machine()}, {platform.processor() or platform.platform()}"]
    lines.append(SOURCE)
    lines.append("crival " + (_version("crival") if crival else f"unavailable ({CRIVAL_ERROR})"))
    lines.append("mpmath " + (mpmath.__version__ if mpiv else f"unavailable ({MPMATH_ERROR})")
                 + (f" (backend {mpmath.libmp.BACKEND}), iv.prec = {mpiv.prec}" if mpiv else ""))
    lines.append(f"n = {args.n}, mpmath sample = {args.mp_n}, "
                 f"best of {args.repeat} after 1 warm-up, seed = {args.seed}")
    return lines


def _version(dist):
    try:
        from importlib.metadata import version
        return version(dist) + (f" (libival {crival.version()})" if crival else "")
    except Exception:  # noqa: BLE001
        return "?"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--n", type=int, default=10**6, help="intervals per array (default 10^6)")
    ap.add_argument("--repeat", type=int, default=5, help="timed repeats, best taken (default 5)")
    ap.add_argument("--mp-n", type=int, default=2000, help="mpmath.iv sample size (default 2000)")
    ap.add_argument("--tight-n", type=int, default=10**5,
                    help="intervals for the tightness table (default 10^5; 0 skips it)")
    ap.add_argument("--seed", type=int, default=12345)
    ap.add_argument("--markdown", action="store_true", help="print the tables in Markdown")
    args = ap.parse_args(argv)

    data = make_data(args.n, args.seed)
    m = min(args.mp_n, args.n)
    results = []
    for op in OPS:
        names = operands(op, data)
        t_f = time_float(op, data, names, args.repeat) / args.n
        t_b = time_boundfit(op, data, names, args.repeat) / args.n
        t_c = time_crival(op, data, names, args.repeat) / args.n if crival else None
        t_m = time_mpmath(op, data, names, args.repeat, m) / m if mpiv else None
        results.append((op, t_f, t_b, t_c, t_m))
        iv.check_rounding_mode()   # no library may leave the FPU in a directed mode

    headers = ["op", "float ns/elem", "boundfit ns/elem", "boundfit/float",
               "crival ns/elem", "boundfit/crival", "mpmath.iv ns/elem", "speed-up vs mpmath"]
    rows = []
    for op, t_f, t_b, t_c, t_m in results:
        rows.append([LABEL[op], fmt_ns(t_f * 1e9), fmt_ns(t_b * 1e9), fmt_ratio(t_b / t_f),
                     fmt_ns(t_c * 1e9 if t_c else None), fmt_ratio(t_b / t_c if t_c else None),
                     fmt_ns(t_m * 1e9 if t_m else None), fmt_ratio(t_m / t_b if t_m else None)])

    prefix = "" if not args.markdown else "    "
    for line in environment_lines(args):
        print(prefix + line)
    print()
    print_table(headers, rows, args.markdown)
    print()

    # Targets from the issue: within 10x of the float op for +, -, *;
    # >= 1000x faster than mpmath.iv.
    print("Targets: boundfit/float <= 10x for +, -, *; speed-up vs mpmath.iv >= 1000x")
    for op, t_f, t_b, _, t_m in results:
        notes = []
        if op in ("add", "sub", "mul"):
            r = t_b / t_f
            notes.append(f"vs float {r:.1f}x ({'met' if r <= 10 else 'MISSED'})")
        if t_m:
            s = t_m / t_b
            notes.append(f"vs mpmath {s:.0f}x ({'met' if s >= 1000 else 'MISSED'})")
        print(f"  {LABEL[op]:8s} " + ", ".join(notes))
    if crival is None:
        print(f"\ncrival could not be imported ({CRIVAL_ERROR}); its columns are n/a.")

    if args.tight_n and crival is not None:
        print()
        print(f"Tightness on {args.tight_n} point-ish intervals (input width 0-4 ulps): "
              "mean result width in ulps")
        trows = tightness(args.tight_n, args.seed)
        print_table(["op", "boundfit ulps", "crival ulps", "mean excess", "boundfit wider",
                     "boundfit contains crival"],
                    [[r["op"], fmt(r["boundfit"]), fmt(r["crival"]), fmt(r["excess"]),
                      f"{100 * r['wider']:.1f}%", "yes" if r["contains"] else "NO"] for r in trows],
                    args.markdown)
    elif args.tight_n:
        print("\nTightness comparison skipped: crival unavailable.")
    return 0


if __name__ == "__main__":
    sys.exit(main())
