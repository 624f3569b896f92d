"""Reverse operations (boundfit.interval.reverse) against the ITF1788 reverse vectors and
mpmath.

* ITF1788: tests/data/itf1788_reverse.json (licences in tests/data/itf1788_reverse_NOTICE.txt)
  holds the suite's sqrRev, absRev, pownRev, sinRev, cosRev, tanRev, mulRev, mulRevToPair,
  powRev1 and powRev2 vectors; the suite's coshRev vectors are in
  tests/data/itf1788_extra.json (tests/data/make_itf1788_extra.py) and run against
  boundfit.interval.hyperbolic.cosh_rev. All records of one op go through one vectorized
  call (one per exponent for pownRev; the one-input forms get x = entire). Every result must
  contain the expected set (for the ``valid`` records, which carry the tightest result in
  ``tightest``, that tightest result) and stay within the documented distance from tightest
  (ALLOWED_ULPS; coshRev 2 LIBM_ULPS).
* Random inputs: the ITF vectors are mostly exact cases, so generic ones are compared with
  the tightest enclosure of the exact preimage computed by mpmath (RANDOM_ALLOWED).
* Properties (hypothesis): for x, a float p in x and c around f(p) (mpmath, c's bounds
  rounded outward), p must lie in f_rev(c, x) and the result in x; x up to 2**49 and of
  any width, half-lines and entire included (sin, cos, tan at huge x up to 1.8e308:
  test_huge_x_is_searched_like_small_x here and tests/test_trig_reduction.py).

How many results are tightest and how many ulps wider the others are is written to
build/reverse_report.txt (and printed with -s).
"""

from __future__ import annotations

import json
import math
from collections import defaultdict
from pathlib import Path

import mpmath
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from mpmath import mpf

from boundfit import interval as iv
from boundfit.interval import reverse as rev
from boundfit.interval.hyperbolic import cosh_rev
from boundfit.interval.rounding import LIBM_ULPS
from itf_records import bound_arrays, intervals

REPO_ROOT = Path(__file__).resolve().parents[1]
DATA_FILE = REPO_ROOT / "tests" / "data" / "itf1788_reverse.json"
EXTRA_FILE = REPO_ROOT / "tests" / "data" / "itf1788_extra.json"      # the coshRev vectors
REPORT_FILE = REPO_ROOT / "build" / "reverse_report.txt"
INF = math.inf
MAX = float(np.finfo(np.float64).max)

# Most ulps a bound may be wider than tightest (regression bounds; see reverse.py's docstring).
_TRIG = LIBM_ULPS + 1          # the libm margin on asin/acos/atan, one final rounding
ALLOWED_ULPS = {
    "sqrRev": 0, "absRev": 0, "pownRev": 0, "mulRev": 0, "mulRevToPair": 0,
    "sinRev": _TRIG, "cosRev": _TRIG, "tanRev": _TRIG,
    "powRev1": 16, "powRev2": 16,      # log, division, exp
}
RANDOM_ALLOWED = {"sinRev": _TRIG, "cosRev": _TRIG, "tanRev": _TRIG, "pownRev": 0,
                  "powRev1": 2**10, "powRev2": 16}


# --- data and float helpers ---------------------------------------------------------------

def _load() -> dict[str, list]:
    grouped = defaultdict(list)
    for r in json.loads(DATA_FILE.read_text()):
        grouped[r["op"]].append(r)
    grouped["coshRev"] = [r for r in json.loads(EXTRA_FILE.read_text()) if r["op"] == "coshRev"]
    return grouped


RECORDS = _load()
ENTIRE_HEX = ["-inf", "inf"]




def _arr(pairs) -> iv.IntervalArray:
    return iv.IntervalArray([q[0] for q in pairs], [q[1] for q in pairs])


def _ordinal(x) -> list[int]:
    """Doubles as integers in the same order, consecutive doubles one apart (-0 == +0)."""
    bits = np.ascontiguousarray(x, dtype=np.float64).view(np.int64)
    return np.where(bits < 0, -(bits & 0x7FFF_FFFF_FFFF_FFFF), bits).tolist()


def _ulps(a, b) -> np.ndarray:
    """Signed ulp steps from b up to a (Python ints: the differences may exceed int64)."""
    return np.array([p - q for p, q in zip(_ordinal(a), _ordinal(b))], dtype=float)


def _float_down(v) -> float:
    """The greatest float <= the real (mpf) v; -inf below -MAX."""
    f = float(v)
    if f == INF:
        return MAX
    if f != -INF and mpf(f) > v:
        f = float(np.nextafter(f, -INF))
    return f


def _float_up(v) -> float:
    """The least float >= the real (mpf) v; +inf above MAX."""
    f = float(v)
    if f == -INF:
        return -MAX
    if f != INF and mpf(f) < v:
        f = float(np.nextafter(f, INF))
    return f


# --- the report -------------------------------------------------------------------------------

ITF_STATS: dict[str, dict] = {}
RANDOM_STATS: dict[str, dict] = {}


@pytest.fixture(scope="module", autouse=True)
def _report():
    yield
    if ITF_STATS or RANDOM_STATS:
        _write_report()


def _write_report():
    lines = ["ITF1788 reverse vectors: results tightest / wider (max ulps a bound is wider)", ""]
    for op in sorted(ITF_STATS):
        s = ITF_STATS[op]
        line = (f"{op:13s} {s['n']:4d} records: {s['tight']:4d} tightest, "
                f"{s['wider']:3d} wider (max {s['max']:.0f} ulps)")
        if s["surplus"]:
            line += f", {s['surplus']} nonempty where empty is tightest"
        lines.append(line)
    if RANDOM_STATS:
        lines += ["", "Random inputs against mpmath (the ITF vectors are mostly exact cases):", ""]
        for op in sorted(RANDOM_STATS):
            s = RANDOM_STATS[op]
            lines.append(f"{op:13s} {s['n']:4d} cases:   {s['tight']:4d} tightest, "
                         f"{s['wider']:3d} wider (median {s['median']:.0f}, "
                         f"max {s['max']:.0f} ulps)")
    text = "\n".join(lines) + "\n"
    REPORT_FILE.parent.mkdir(exist_ok=True)
    REPORT_FILE.write_text(text)
    print("\n" + text)


# --- ITF1788 vectors --------------------------------------------------------------------------

UNARY_ITF = {"sqrRev": rev.sqr_rev, "absRev": rev.abs_rev, "sinRev": rev.sin_rev,
             "cosRev": rev.cos_rev, "tanRev": rev.tan_rev, "coshRev": cosh_rev}


def _evaluate(op: str, records: list) -> list[tuple[np.ndarray, np.ndarray]]:
    """Bounds of each result piece (two for mulRevToPair) over all records."""
    args = [r["args_hex"] for r in records]

    def column(k, optional_at=None):
        return intervals([a[k] if len(a) > (optional_at or k) else ENTIRE_HEX for a in args])

    if op in UNARY_ITF:
        y = UNARY_ITF[op](column(0), column(1))
        return [(y.lo, y.hi)]
    if op == "pownRev":                 # [c, p] or [c, x, p]
        c = column(0)
        x = intervals([a[1] if len(a) == 3 else ENTIRE_HEX for a in args])
        exponents = np.array([a[-1] for a in args])
        lo, hi = np.empty(len(records)), np.empty(len(records))
        for n in np.unique(exponents):
            sel = exponents == n
            y = rev.pown_rev(c[sel], x[sel], int(n))
            lo[sel], hi[sel] = y.lo, y.hi
        return [(lo, hi)]
    if op == "mulRev":                  # [b, c] or [b, c, x]
        y = rev.mul_rev(column(0), column(1), column(2))
        return [(y.lo, y.hi)]
    if op == "mulRevToPair":
        return [(p.lo, p.hi) for p in rev.mul_rev_to_pair(column(0), column(1))]
    if op in ("powRev1", "powRev2"):
        f = rev.pow_rev1 if op == "powRev1" else rev.pow_rev2
        y = f(column(0), column(1), column(2))
        return [(y.lo, y.hi)]
    raise KeyError(op)


def _targets(records: list) -> list[tuple[np.ndarray, np.ndarray]]:
    """Per result piece, the tightest bounds (the ``tightest`` field where given)."""
    values = [r.get("tightest_hex", r["expected_hex"]) for r in records]
    if records[0]["op"] == "mulRevToPair":
        return [bound_arrays([v[k] for v in values]) for k in range(2)]
    return [bound_arrays(values)]


@pytest.mark.parametrize("op", sorted(ALLOWED_ULPS))
def test_itf1788_reverse(op):
    _check_itf1788(op, ALLOWED_ULPS[op])


def test_itf1788_cosh_rev():
    """coshRev: acosh from libm, widened by LIBM_ULPS (plus libm's own error, below it)."""
    _check_itf1788("coshRev", 2 * LIBM_ULPS)


def _check_itf1788(op: str, allowed: int):
    records = RECORDS[op]
    assert records, f"no {op} vectors in {DATA_FILE}"
    pieces = _evaluate(op, records)
    n = len(records)
    contained = np.ones(n, dtype=bool)
    wider = np.zeros(n)
    surplus = np.zeros(n, dtype=bool)       # nonempty where the tightest result is empty
    for (lo, hi), (t_lo, t_hi) in zip(pieces, _targets(records)):
        assert np.all((lo <= hi) | ((lo == INF) & (hi == -INF))), "non-canonical empty set"
        t_empty, r_empty = t_lo > t_hi, lo > hi
        contained &= t_empty | ((lo <= t_lo) & (hi >= t_hi))
        surplus |= t_empty & ~r_empty
        w = np.maximum(_ulps(t_lo, lo), _ulps(hi, t_hi))
        wider = np.maximum(wider, np.where(~t_empty & ~r_empty, w, 0.0))

    tight = contained & ~surplus & (wider == 0)
    ITF_STATS[op] = dict(n=n, tight=int(tight.sum()), wider=int((contained & ~tight).sum()),
                         max=float(np.where(contained, wider, 0).max()),
                         surplus=int(surplus.sum()))

    def show(k):
        got = ", ".join(f"[{lo[k]!r}, {hi[k]!r}]" for lo, hi in pieces)
        return f"{records[k]['source']}: {records[k]['itl']}  got {got}"

    missing = [show(k) for k in range(n) if not contained[k]]
    assert not missing, (f"{len(missing)} of {n} {op} results miss the expected set:\n"
                         + "\n".join(missing))
    too_wide = [show(k) + f"  ({wider[k]:.0f} ulps wider, allowed {allowed})"
                for k in range(n) if wider[k] > allowed]
    too_wide += [show(k) + "  (nonempty, expected empty)" for k in range(n) if surplus[k]]
    assert not too_wide, f"{len(too_wide)} of {n} {op} results too wide:\n" + "\n".join(too_wide)


# --- tightness on random inputs ---------------------------------------------------------------

def _periodic_hull_exact(branches, period, xl, xh):
    """Exact hull of [xl, xh] intersected with the branches(k) (mpf pairs) of all periods k."""
    lo = hi = None
    for k0 in (int(mpmath.floor(mpf(xl) / period)), int(mpmath.floor(mpf(xh) / period))):
        for k in range(k0 - 2, k0 + 3):
            for s, e in branches(k):
                a, b = max(s, mpf(xl)), min(e, mpf(xh))
                if a <= b:
                    lo = a if lo is None else min(lo, a)
                    hi = b if hi is None else max(hi, b)
    return lo, hi


def _trig_cases(op, rng, n):
    pi = mpmath.pi
    if op == "tanRev":
        c = np.sort(np.tan(rng.uniform(-1.5, 1.5, (n, 2))), axis=1)
    else:
        c = np.sort(rng.uniform(-1, 1, (n, 2)), axis=1)
    x = np.sort(rng.uniform(-1, 1, (n, 2)) * 10.0 ** rng.integers(0, 7, n)[:, None], axis=1)
    f = {"sinRev": rev.sin_rev, "cosRev": rev.cos_rev, "tanRev": rev.tan_rev}[op]
    r = f(iv.IntervalArray(c[:, 0], c[:, 1]), iv.IntervalArray(x[:, 0], x[:, 1]))
    inverse = mpmath.atan if op == "tanRev" else mpmath.asin
    shift = -pi / 2 if op == "cosRev" else 0          # cos x = sin(x + pi/2)
    for i in range(n):
        a, b = inverse(mpf(c[i, 0])), inverse(mpf(c[i, 1]))
        if op == "tanRev":
            def branches(k, a=a, b=b):
                return [(a + k * pi, b + k * pi)]
        else:
            def branches(k, a=a, b=b):
                base = 2 * k * pi + shift
                return [(base + a, base + b), (base + pi - b, base + pi - a)]
        lo, hi = _periodic_hull_exact(branches, pi if op == "tanRev" else 2 * pi, *x[i])
        yield r.lo[i], r.hi[i], (None if lo is None else (_float_down(lo), _float_up(hi)))


def _pown_cases(rng):
    for m in (-7, -3, -2, -1, 2, 3, 4, 5, 12, 101):
        y = np.concatenate([10.0 ** rng.uniform(-300, 300, 25), rng.uniform(0, 4, 10),
                            2.0 ** rng.integers(-1074, 1024, 5).astype(float)])
        r = rev.pown_rev(iv.IntervalArray(y, y), None, m)
        for i, v in enumerate(y):
            root = mpmath.root(mpf(v), abs(m))
            root = 1 / root if m < 0 else root
            lo = -root if m % 2 == 0 else root
            yield r.lo[i], r.hi[i], (_float_down(lo), _float_up(root))


def _pow_cases(op, rng, n):
    y = rng.uniform(0.5, 3, n) * np.sign(rng.uniform(-1, 1, n))
    c1 = np.exp(rng.uniform(-10, 10, n))
    c2 = c1 * (1 + rng.uniform(0, 1e-3, n))
    c = iv.IntervalArray(c1, c2)
    if op == "powRev1":                 # x = c**(1/y)
        r = rev.pow_rev1(iv.IntervalArray(y, y), c)
        for i in range(n):
            a, b = mpf(c1[i]) ** (1 / mpf(y[i])), mpf(c2[i]) ** (1 / mpf(y[i]))
            yield r.lo[i], r.hi[i], (_float_down(min(a, b)), _float_up(max(a, b)))
    else:                               # y = log(c) / log(a)
        base = np.abs(y) + 1
        r = rev.pow_rev2(iv.IntervalArray(base, base), c)
        for i in range(n):
            la = mpmath.log(mpf(base[i]))
            yield r.lo[i], r.hi[i], (_float_down(mpmath.log(mpf(c1[i])) / la),
                                     _float_up(mpmath.log(mpf(c2[i])) / la))


@pytest.mark.parametrize("op", sorted(RANDOM_ALLOWED))
def test_tightness_on_random_inputs(op):
    rng = np.random.default_rng(sum(map(ord, op)))
    with mpmath.workprec(300):
        if op in ("sinRev", "cosRev", "tanRev"):
            cases = list(_trig_cases(op, rng, 300))
        elif op == "pownRev":
            cases = list(_pown_cases(rng))
        else:
            cases = list(_pow_cases(op, rng, 300))
    widths = []
    for lo, hi, tight in cases:
        if tight is None:
            assert lo > hi, f"[{lo!r}, {hi!r}] where the preimage is empty"
            widths.append(0.0)
            continue
        assert lo <= tight[0] and hi >= tight[1], f"[{lo!r}, {hi!r}] misses {tight}"
        widths.append(max(_ulps([tight[0]], [lo])[0], _ulps([hi], [tight[1]])[0]))
    widths = np.array(widths)
    RANDOM_STATS[op] = dict(n=len(widths), tight=int(np.sum(widths == 0)),
                            wider=int(np.sum(widths > 0)), max=float(widths.max()),
                            median=float(np.median(widths)))
    assert widths.max() <= RANDOM_ALLOWED[op], f"{op}: up to {widths.max():.0f} ulps wider"


def test_roots_at_every_binade():
    """pown_rev and sqr_rev on y = 2**k and its neighbours for every k (subnormals, overflow
    of 1/y included): each bound is the tightest enclosure of the exact root."""
    k = np.arange(-1074, 1024)
    y = np.concatenate([2.0**k, np.nextafter(2.0**k, INF), np.nextafter(2.0**k[1:], 0)])
    c = iv.IntervalArray(y, y)
    for m in (-3, -2, -1, 2, 3, 7):
        r = rev.sqr_rev(c) if m == 2 else rev.pown_rev(c, None, m)
        with mpmath.workprec(200):
            roots = [mpmath.root(mpf(v), abs(m)) for v in y.tolist()]
            roots = [1 / t for t in roots] if m < 0 else roots
            lo = np.array([_float_down(t) for t in roots])
            hi = np.array([_float_up(t) for t in roots])
        if m % 2 == 0:                  # the hull of +-root
            lo = -hi
        bad = np.flatnonzero((r.lo != lo) | (r.hi != hi))
        assert not bad.size, [(m, y[i], r[i], lo[i], hi[i]) for i in bad[:5]]


# --- examples and API -------------------------------------------------------------------------

def I(lo, hi=None):  # noqa: E743  (a short name for a 0-d interval)
    return iv.interval(lo, hi)


def _same(a: iv.IntervalArray, lo, hi) -> bool:
    return bool(np.all(a.lo == lo) and np.all(a.hi == hi))


def test_examples():
    assert _same(rev.sqr_rev(I(1, 4), I(0, 5)), 1, 2)
    assert _same(rev.abs_rev(I(1, 2), I(-5, 0)), -2, -1)
    assert _same(rev.pown_rev(I(8, 27), None, 3), 2, 3)
    assert _same(rev.pown_rev(I(-27, -8), None, 3), -3, -2)
    assert _same(rev.pown_rev(I(0.25, 1), I(0, 10), -2), 1, 2)
    assert rev.pown_rev(I(0, 0), None, -3).is_empty
    assert rev.pown_rev(I(2, 3), None, 0).is_empty
    assert _same(rev.pown_rev(I(1, 3), I(-5, 7), 0), -5, 7)
    assert _same(rev.sqrt_rev(I(1, 2), I(0, 3)), 1, 3)
    assert _same(rev.exp_rev(I(1, 1)), 0, 0)
    assert _same(rev.log_rev(I(0, 0)), 1, 1)
    assert _same(rev.atan_rev(I(0, 0)), 0, 0)
    assert rev.atan_rev(I(2, 3)).is_empty
    assert _same(rev.atan_rev(I(-2, 2)), -INF, INF)
    m = rev.mul_rev(I(-2, 1.1), I(-2.1, -0.4), I(-1, 0.1))     # -0.4/1.1 rounded up
    assert m.lo == -1 and m.hi == np.nextafter(-0.4 / 1.1, INF) and -0.4 / 1.1 < m.hi
    assert rev.mul_rev(I(-INF, -0.1), I(-2.1, -0.4), I(-1, 0)).is_empty  # 0 is only a limit
    assert _same(rev.mul_rev(I(0, 0), I(-1, 1), I(3, 4)), 3, 4)            # x * 0 = 0
    p = rev.pow_rev1(I(2, 2), I(4, 9))         # exp(log(c) / 2): a few ulps around [2, 3]
    assert p.lo <= 2 and p.hi >= 3 and _ulps([2.0], p.lo)[0] <= 8 and _ulps(p.hi, [3.0])[0] <= 8
    assert _same(rev.pown_rev(I(4, 9), I(0, INF), 2), 2, 3)   # integer exponents: tightest
    p = rev.pow_rev2(I(2, 2), I(4, 8))         # log(c) / log(a)
    assert p.lo <= 2 and p.hi >= 3 and _ulps([2.0], p.lo)[0] <= 8 and _ulps(p.hi, [3.0])[0] <= 8
    assert rev.pow_rev1(I(-INF, 0), I(-INF, 0.9), I(0, 1)).is_empty       # x**y >= 1 there
    assert rev.pown_rev(I(-INF, 0), I(0, 1), -1).is_empty     # 1/x < 0 needs x < 0
    assert rev.log_rev(I(-INF, 0), I(-1, 0)).is_empty            # log x <= 0 needs x > 0
    assert rev.sin_rev(I(2, 3)).is_empty
    assert rev.cos_rev(I(0.5, 0.6), I(-0.5, 0.5)).is_empty
    s = rev.sin_rev(I(0, 0), I(3, 3.5))
    assert s.lo == math.pi and s.hi == np.nextafter(math.pi, INF)
    assert _same(rev.tan_rev(I(-INF, INF), I(-100, 100)), -100, 100)


def test_broadcasting_and_empty_operands():
    c = iv.IntervalArray([0.0, 0.5, -3.0], [1.0, 0.6, -2.0])
    x = iv.interval(-10, 10)
    for f in (rev.sqr_rev, rev.abs_rev, rev.sqrt_rev, rev.exp_rev, rev.log_rev, rev.atan_rev,
              rev.sin_rev, rev.cos_rev, rev.tan_rev, lambda c, x: rev.pown_rev(c, x, -3),
              lambda c, x: rev.mul_rev(c, c, x), lambda c, x: rev.pow_rev1(c, c, x),
              lambda c, x: rev.pow_rev2(c, c, x)):
        assert f(c, x).shape == (3,)
        assert f(iv.empty(3), x).is_empty.all()
        assert f(c, iv.empty()).is_empty.all()
        assert f(c.reshape(3, 1), iv.IntervalArray([-1.0, 0.0], [1.0, 2.0])).shape == (3, 2)
    with pytest.raises(TypeError):
        rev.pown_rev(c, x, 2.5)


def test_wide_x_spanning_many_periods():
    """The hull inside x, from the periods of x.lo and x.hi, for x of any width."""
    pi = mpmath.pi
    for lo, hi in [(-1e6, 1e6), (0.1, 1e12), (-7.0, 7.0), (-2.0**49, 2.0**49), (-3e14, 5.0)]:
        y = rev.sin_rev(I(0.5, 0.5), I(lo, hi))
        assert lo <= y.lo and y.hi <= hi
        with mpmath.workprec(300):
            for bound in (y.lo.item(), y.hi.item()):     # each bound is next to a solution
                b = mpf(bound)
                near = min(abs(b - t - 2 * pi * mpmath.nint((b - t) / (2 * pi)))
                           for t in (pi / 6, 5 * pi / 6))
                assert near <= 4 * np.spacing(abs(bound)), (lo, hi, bound)


def _first_preimage_point(c_lo, c_hi, x_lo):
    """The least real x' >= x_lo with sin x' in [c_lo, c_hi] (mpmath, at the working
    precision), from the branches [asin c_lo, asin c_hi] and [pi - asin c_hi, pi - asin c_lo]
    of each period."""
    a, b, two_pi = mpmath.asin(mpf(c_lo)), mpmath.asin(mpf(c_hi)), 2 * mpmath.pi
    k0 = int(mpmath.floor(mpf(x_lo) / two_pi))
    starts = []
    for k in range(k0 - 1, k0 + 3):
        for s, e in ((a, b), (mpmath.pi - b, mpmath.pi - a)):
            s, e = s + k * two_pi, e + k * two_pi
            if e >= x_lo:
                starts.append(max(s, mpf(x_lo)))
    return min(starts)


def test_huge_x_is_searched_like_small_x():
    """Ends beyond 2**50 are searched relative to their own quadrant (reduction.py): the
    hull is as tight as below 2**50, not x itself."""
    with mpmath.workprec(1200):             # beyond the exponent 1024 of the largest x
        for x_lo, x_hi in ((2.0**60, 2.0**61), (1e300, 1.7976931348623157e308),
                           (-1e200, -1e199), (205097628711448.4, 205097628711458.4)):
            r = rev.sin_rev(I(0.5, 0.6), I(x_lo, x_hi))
            first = _first_preimage_point(0.5, 0.6, x_lo)
            assert mpf(r.lo.item()) <= first
            assert _ulps(np.array([r.lo.item()]), np.array([_float_down(first)]))[0] <= 1
            last = -_first_preimage_point(-0.6, -0.5, -x_hi)     # sin(-x) = -sin x
            assert mpf(r.hi.item()) >= last
            assert _ulps(np.array([r.hi.item()]), np.array([_float_up(last)]))[0] <= 1
        p = 2.0**60
        v = float(mpmath.sin(mpf(p)))
    assert _same(rev.sin_rev(I(v - 1e-9, v + 1e-9), I(p, p)), p, p)
    far = 0.9 if v < 0 else -0.9
    assert rev.sin_rev(I(far, far), I(p, p)).is_empty


# --- constants and libm ---------------------------------------------------------------------

def test_half_pi_parts():
    with mpmath.workprec(400):
        rem = mpmath.pi / 2 - mpf(rev._H1)
        assert mpf(rev._R_LO) <= rem <= mpf(rev._R_HI)
        assert rev._R_HI == np.nextafter(rev._R_LO, INF)
        assert mpf(rev._HALF_PI_UP) > mpmath.pi / 2 > mpf(np.nextafter(rev._HALF_PI_UP, 0))


def test_double_double_powers_within_the_decision_margin():
    """The root search decides r**m against c with a margin of m 2**-96: the double-double
    powers must be well inside it (bound 14 m 2**-106, see reverse.py)."""
    rng = np.random.default_rng(7)
    with mpmath.workprec(400):
        for m in (2, 3, 7, 31, 64, 255, 256, 400):
            r = np.concatenate([rng.uniform(0.5, 4, 60), 1 - rng.integers(1, 99, 20) * 2.0**-53])
            r = r[np.abs(m * np.log2(r)) < 790]
            h, l = rev._dd_pow(r, m)
            for ri, hi, li in zip(r.tolist(), h.tolist(), l.tolist()):
                exact = mpf(ri) ** m
                assert abs(mpf(hi) + mpf(li) - exact) <= 14 * m * mpf(2) ** -106 * exact


def _libm_error_ulps(f_np, f_mp, x: np.ndarray) -> float:
    y = f_np(x)
    worst = 0.0
    with mpmath.workprec(120):
        for xi, yi in zip(x.tolist(), y.tolist()):
            exact = f_mp(mpf(xi))
            if exact == 0:
                assert yi == 0
                continue
            ulp = mpf(float(np.spacing(abs(float(exact)))))
            worst = max(worst, float(abs(mpf(yi) - exact) / ulp))
    return worst


def test_asin_acos_libm_accuracy():
    """reverse.py widens numpy's arcsin and arccos by LIBM_ULPS (as trig.py does arctan):
    their error against mpmath over [-1, 1], near +-1, near 1/sqrt 2, tiny and subnormal."""
    rng = np.random.default_rng(1788)
    x = np.concatenate([
        rng.uniform(-1, 1, 1500),
        1 - rng.uniform(0, 1e-6, 300), -1 + rng.uniform(0, 1e-12, 200),
        np.nextafter(1.0, 0) - np.arange(50) * 2.0**-53,
        rng.uniform(0.7, 0.71, 200), 10.0 ** rng.uniform(-320, -1, 300),
    ])
    x = np.clip(x, -1, 1)
    worst_asin = _libm_error_ulps(np.arcsin, mpmath.asin, x)
    worst_acos = _libm_error_ulps(np.arccos, mpmath.acos, x)
    assert worst_asin < LIBM_ULPS and worst_acos < LIBM_ULPS, (worst_asin, worst_acos)


# --- properties against mpmath ----------------------------------------------------------------

def _prec(*xs) -> int:
    """Bits that resolve f(p): the argument reduction of sin(2**49) and cos(1e-300) =
    1 - 5e-601 both need more than 53 + |exponent of p| bits."""
    return 300 + 2 * max(abs(math.frexp(float(t))[1]) for t in xs)


@st.composite
def _c_around(draw, v):
    """An interval of floats containing the real v: tight, a few ulps, wide or a half-line."""
    lo, hi = _float_down(v), _float_up(v)
    kind = draw(st.sampled_from(["tight", "tight", "ulps", "wide", "half"]))
    if kind == "ulps":
        for _ in range(draw(st.integers(0, 4))):
            lo, hi = float(np.nextafter(lo, -INF)), float(np.nextafter(hi, INF))
    elif kind == "wide":
        w = draw(st.floats(0, 10))
        lo, hi = lo - w, hi + w
    elif kind == "half":
        lo, hi = (lo, INF) if draw(st.booleans()) else (-INF, hi)
    return lo, hi


_SPECIAL_POINTS = [0.0, -0.0, 1.0, -1.0, 5e-324, 1e-300, math.pi / 2, math.pi, -math.pi / 2,
                   3 * math.pi / 2, 1e6 * math.pi]


@st.composite
def _x_and_point(draw, nonnegative=False):
    """An interval x (bounded, a point, a half-line or entire) and a finite float p in it."""
    scale = draw(st.sampled_from([1.0, 10.0, 1e3, 1e6, 1e12, 2.0**49]))
    lower = 0.0 if nonnegative else -scale
    specials = [t for t in _SPECIAL_POINTS if lower <= t]
    p = draw(st.floats(lower, scale) | st.sampled_from(specials))
    width = draw(st.sampled_from([0.0, 1e-12, 1e-3, 1.0, 10.0, 1e4, 1e8]))
    lo = p - width * draw(st.floats(0, 1))
    hi = p + width * draw(st.floats(0, 1))
    if draw(st.integers(0, 9)) == 0:
        lo = -INF
    if draw(st.integers(0, 9)) == 0:
        hi = INF
    if nonnegative and draw(st.booleans()):
        lo = max(lo, 0.0)
    return (min(lo, p), max(hi, p)), p


def _check_points(result: iv.IntervalArray, xs, ps, cs):
    lo, hi = result.lo, result.hi
    for i, (x, p, c) in enumerate(zip(xs, ps, cs)):
        assert lo[i] <= p <= hi[i], f"x={x} c={c}: p={p!r} not in [{lo[i]!r}, {hi[i]!r}]"
        assert x[0] <= lo[i] and hi[i] <= x[1], f"x={x} c={c}: [{lo[i]}, {hi[i]}] not in x"


UNARY_REV = {  # name: (reverse, exact f, domain p >= 0)
    "sqr": (rev.sqr_rev, lambda t: t * t, False), "abs": (rev.abs_rev, abs, False),
    "sin": (rev.sin_rev, mpmath.sin, False), "cos": (rev.cos_rev, mpmath.cos, False),
    "tan": (rev.tan_rev, mpmath.tan, False), "atan": (rev.atan_rev, mpmath.atan, False),
    "exp": (rev.exp_rev, mpmath.exp, False), "sqrt": (rev.sqrt_rev, mpmath.sqrt, True),
    "log": (rev.log_rev, mpmath.log, True),
}
PROPERTY = settings(max_examples=25, deadline=None)


@st.composite
def _unary_case(draw, name):
    _, f, nonnegative = UNARY_REV[name]
    x, p = draw(_x_and_point(nonnegative=nonnegative))
    if (name == "log" and p == 0) or (name == "exp" and abs(p) > 700):
        p = 1.0
        x = (min(x[0], p), max(x[1], p))
    with mpmath.workprec(_prec(p)):
        v = f(mpf(p))
    return x, p, draw(_c_around(v))


@pytest.mark.parametrize("name", sorted(UNARY_REV))
@PROPERTY
@given(data=st.data())
def test_point_in_preimage_is_kept(name, data):
    cases = data.draw(st.lists(_unary_case(name), min_size=1, max_size=40))
    xs, ps, cs = zip(*cases)
    _check_points(UNARY_REV[name][0](_arr(cs), _arr(xs)), xs, ps, cs)


@st.composite
def _pown_case(draw, n):
    x, p = draw(_x_and_point())
    if n < 0 and p == 0:
        p = 1.0
        x = (min(x[0], p), max(x[1], p))
    with mpmath.workprec(80 * abs(n) + 200):
        v = mpf(p) ** n
    return x, p, draw(_c_around(v))


@pytest.mark.parametrize("n", [-7, -4, -3, -2, -1, 0, 1, 2, 3, 4, 5, 8, 13, 401])
@PROPERTY
@given(data=st.data())
def test_pown_rev_keeps_points(n, data):
    cases = data.draw(st.lists(_pown_case(n), min_size=1, max_size=40))
    xs, ps, cs = zip(*cases)
    _check_points(rev.pown_rev(_arr(cs), _arr(xs), n), xs, ps, cs)


@st.composite
def _extreme_root_case(draw):
    """Roots of tiny and huge values (the scaled root search, 1/y past overflow)."""
    n = draw(st.sampled_from([3, 5, 7, -1, -3, -5, 2, 4, -6]))
    p = draw(st.floats(1e-100, 1e100) | st.sampled_from([2.0, 3.0, 1.5, 0.5, 10.0])
             | st.floats(1e-300, 1e-200) | st.floats(1e40, 1e43) | st.floats(1e300, MAX)
             | st.floats(5e-324, 1e-307))
    p = p if n % 2 == 0 or draw(st.booleans()) else -p
    with mpmath.workprec(4000):
        v = mpf(p) ** n
    return n, p, draw(_c_around(v))


@PROPERTY
@given(st.lists(_extreme_root_case(), min_size=1, max_size=40))
def test_pown_rev_extreme_roots(cases):
    for n in {c[0] for c in cases}:
        sel = [c for c in cases if c[0] == n]
        xs = [(-INF, INF)] * len(sel)
        _check_points(rev.pown_rev(_arr([c[2] for c in sel]), _arr(xs), n), xs,
                      [c[1] for c in sel], [c[2] for c in sel])


@st.composite
def _mul_case(draw):
    x, p = draw(_x_and_point())
    b, q = draw(_x_and_point())
    with mpmath.workprec(2200):
        v = mpf(p) * mpf(q)
    return b, x, p, draw(_c_around(v))


@PROPERTY
@given(st.lists(_mul_case(), min_size=1, max_size=40))
def test_mul_rev_keeps_points(cases):
    bs, xs, ps, cs = zip(*cases)
    _check_points(rev.mul_rev(_arr(bs), _arr(cs), _arr(xs)), xs, ps, cs)
    lower, upper = rev.mul_rev_to_pair(_arr(bs), _arr(cs))
    for i, p in enumerate(ps):
        assert lower.lo[i] <= p <= lower.hi[i] or upper.lo[i] <= p <= upper.hi[i]


@st.composite
def _pow_case(draw):
    x, p = draw(_x_and_point(nonnegative=True))
    y_range, y = draw(_x_and_point())
    y = max(min(y, 50.0), -50.0)
    y_range = (min(y_range[0], y), max(y_range[1], y))
    if p == 0 and y <= 0:                      # 0**y is defined for y > 0 only
        p = 1.0
        x = (min(x[0], p), max(x[1], p))
    with mpmath.workprec(_prec(p, y) + 100):
        v = mpf(p) ** mpf(y) if p > 0 else mpf(0)
    return x, p, y_range, y, draw(_c_around(v))


@PROPERTY
@given(st.lists(_pow_case(), min_size=1, max_size=30))
def test_pow_revs_keep_points(cases):
    xs, ps, ys_range, ys, cs = zip(*cases)
    _check_points(rev.pow_rev1(_arr(ys_range), _arr(cs), _arr(xs)), xs, ps, cs)
    _check_points(rev.pow_rev2(_arr(xs), _arr(cs), _arr(ys_range)), ys_range, ys, cs)
