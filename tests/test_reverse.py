"""Reverse operations (boundfit.interval.reverse) against the ITF1788 reverse vectors and
mpmath.

The vectors live in tests/data/itf1788_reverse.json (licences in
tests/data/itf1788_reverse_NOTICE.txt): sqrRev, absRev, pownRev, sinRev, cosRev, tanRev,
mulRev, mulRevToPair, powRev1, powRev2 (coshRev is not copied: boundfit has no cosh). All
records of one op go through one vectorized call (one per exponent for pownRev; the
one-input forms get x = entire). Every result must contain the expected set (for the
``valid`` records, which carry the tightest result in ``tightest``, that tightest result);
how many are tightest and how many ulps wider the others are is written to
build/reverse_report.txt (and printed with -s), and must stay within the documented bound.

The property tests draw x, a point p in x and c around f(p) (f(p) from mpmath, c's bounds
rounded outward from it) and require p in f_rev(c, x), with x up to 2**50 and any width.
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
from boundfit.interval.rounding import LIBM_ULPS

REPO_ROOT = Path(__file__).resolve().parents[1]
DATA_FILE = REPO_ROOT / "tests" / "data" / "itf1788_reverse.json"
REPORT_FILE = REPO_ROOT / "build" / "reverse_report.txt"
INF = math.inf
MAX = float(np.finfo(np.float64).max)

# The most ulps a bound may be wider than tightest, per op (a regression bound; see the
# reverse module's docstring). Roots, square roots and quotients are exact decisions.
ALLOWED_ULPS = {
    "sqrRev": 0, "absRev": 0, "pownRev": 0, "mulRev": 0, "mulRevToPair": 0,
    "sinRev": LIBM_ULPS + 1, "cosRev": LIBM_ULPS + 1, "tanRev": LIBM_ULPS + 1,
    # log, division, exp: the absolute error of log(c)/y is amplified by exp
    "powRev1": 2**12, "powRev2": 2**12,
}


# --- loading --------------------------------------------------------------------------------

def _load() -> dict[str, list]:
    grouped = defaultdict(list)
    for r in json.loads(DATA_FILE.read_text()):
        grouped[r["op"]].append(r)
    return grouped


RECORDS = _load()


def _bounds(value) -> tuple[float, float]:
    return (INF, -INF) if value is None else (float.fromhex(value[0]), float.fromhex(value[1]))


def _bound_arrays(values) -> tuple[np.ndarray, np.ndarray]:
    lo, hi = np.array([_bounds(v) for v in values], dtype=float).reshape(-1, 2).T
    return lo, hi


def _intervals(values) -> iv.IntervalArray:
    """One IntervalArray holding the given hex intervals (None: empty set)."""
    lo, hi = _bound_arrays(values)
    empty = lo > hi
    order = np.argsort(empty, kind="stable")
    stacked = iv.concatenate([iv.IntervalArray(lo[~empty], hi[~empty]),
                              iv.empty(int(empty.sum()))])
    return stacked[np.argsort(order)]


ENTIRE_HEX = ["-inf", "inf"]

UNARY = {"sqrRev": rev.sqr_rev, "absRev": rev.abs_rev, "sinRev": rev.sin_rev,
         "cosRev": rev.cos_rev, "tanRev": rev.tan_rev}


def _evaluate(op: str, records: list):
    """[(lo, hi)] per result piece over all records (one piece, two for mulRevToPair)."""
    args = [r["args_hex"] for r in records]
    if op in UNARY:
        c = _intervals([a[0] for a in args])
        x = _intervals([a[1] if len(a) == 2 else ENTIRE_HEX for a in args])
        y = UNARY[op](c, x)
        return [(y.lo, y.hi)]
    if op == "pownRev":
        c = _intervals([a[0] for a in args])
        x = _intervals([a[1] if len(a) == 3 else ENTIRE_HEX for a in args])
        exponents = np.array([a[-1] for a in args])
        lo, hi = np.empty(len(records)), np.empty(len(records))
        for n in np.unique(exponents):
            sel = exponents == n
            y = rev.pown_rev(c[sel], x[sel], int(n))
            lo[sel], hi[sel] = y.lo, y.hi
        return [(lo, hi)]
    if op == "mulRev":
        b = _intervals([a[0] for a in args])
        c = _intervals([a[1] for a in args])
        x = _intervals([a[2] if len(a) == 3 else ENTIRE_HEX for a in args])
        y = rev.mul_rev(b, c, x)
        return [(y.lo, y.hi)]
    if op == "mulRevToPair":
        b = _intervals([a[0] for a in args])
        c = _intervals([a[1] for a in args])
        return [(p.lo, p.hi) for p in rev.mul_rev_to_pair(b, c)]
    if op in ("powRev1", "powRev2"):
        f = rev.pow_rev1 if op == "powRev1" else rev.pow_rev2
        y = f(*(_intervals([a[k] for a in args]) for k in range(3)))
        return [(y.lo, y.hi)]
    raise KeyError(op)


def _targets(records: list):
    """Per result piece, the bounds a tight result must have (tightest where given)."""
    values = [r.get("tightest_hex", r["expected_hex"]) for r in records]
    if records[0]["op"] == "mulRevToPair":
        return [_bound_arrays([v[k] for v in values]) for k in range(2)]
    return [_bound_arrays(values)]


def _ordinal(x: np.ndarray) -> list[int]:
    """Doubles as integers in the same order, consecutive doubles one apart (-0 == +0)."""
    bits = np.ascontiguousarray(x, dtype=np.float64).view(np.int64)
    return np.where(bits < 0, -(bits & 0x7FFF_FFFF_FFFF_FFFF), bits).tolist()


def _ulps(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Signed ulp steps from b up to a (Python ints: the differences may exceed int64)."""
    return np.array([p - q for p, q in zip(_ordinal(a), _ordinal(b))], dtype=float)


STATS: dict[str, dict] = {}


def _summarize(op, n, tight, wider, max_ulps, empty_expected_nonempty):
    STATS[op] = dict(records=n, tight=tight, wider=wider, max_ulps=max_ulps,
                     nonempty_for_empty=empty_expected_nonempty)


@pytest.mark.parametrize("op", sorted(ALLOWED_ULPS))
def test_itf1788_reverse(op):
    records = RECORDS[op]
    assert records, f"no {op} vectors in {DATA_FILE}"
    pieces = _evaluate(op, records)
    targets = _targets(records)
    n = len(records)
    contained = np.ones(n, dtype=bool)
    wider = np.zeros(n)
    surplus = np.zeros(n, dtype=bool)       # nonempty where the target is empty
    for (lo, hi), (t_lo, t_hi) in zip(pieces, targets):
        t_empty = t_lo > t_hi
        r_empty = lo > hi
        contained &= t_empty | ((lo <= t_lo) & (hi >= t_hi))
        surplus |= t_empty & ~r_empty
        both = ~t_empty & ~r_empty
        w = np.maximum(_ulps(t_lo, lo), _ulps(hi, t_hi))
        wider = np.maximum(wider, np.where(both, w, 0.0))
    assert all(np.all((lo < hi) | (lo == hi) | ((lo == INF) & (hi == -INF))) for lo, hi in pieces)

    tight = contained & ~surplus & (wider == 0)
    loose = contained & ~tight
    _summarize(op, n, int(tight.sum()), int(loose.sum()),
               float(np.where(loose & ~surplus, wider, 0).max(initial=0)), int(surplus.sum()))

    def show(k):
        r = records[k]
        got = ", ".join(f"[{lo[k]!r}, {hi[k]!r}]" for lo, hi in pieces)
        return f"{r['source']}: {r['itl']}  got {got}"

    missing = [show(k) for k in range(n) if not contained[k]]
    assert not missing, f"{len(missing)} of {n} {op} results do not contain the expected set:\n" \
        + "\n".join(missing)
    allowed = ALLOWED_ULPS[op]
    too_wide = [show(k) + f"  ({wider[k]:.0f} ulps wider, allowed {allowed})"
                for k in range(n) if wider[k] > allowed]
    too_wide += [show(k) + "  (nonempty, expected empty)" for k in range(n) if surplus[k]]
    assert not too_wide, f"{len(too_wide)} of {n} {op} results too wide:\n" + "\n".join(too_wide)


@pytest.mark.skip(reason="coshRev: boundfit has no cosh (and so no cosh_rev); "
                         "its 10 vectors are not copied")
def test_itf1788_cosh_rev():
    pass


@pytest.fixture(scope="module", autouse=True)
def _report():
    yield
    if STATS or RANDOM_STATS:
        _write_report()


def _write_report():
    lines = ["ITF1788 reverse operations: results tightest / wider (max ulps wider per bound)", ""]
    for op in sorted(STATS):
        s = STATS[op]
        line = (f"{op:13s} {s['records']:4d} records: {s['tight']:4d} tightest, "
                f"{s['wider']:3d} wider (max {s['max_ulps']:.0f} ulps)")
        if s["nonempty_for_empty"]:
            line += f", {s['nonempty_for_empty']} nonempty where empty is tightest"
        lines.append(line)
    if RANDOM_STATS:
        lines += ["", "Random inputs against mpmath (the ITF vectors are mostly exact cases):", ""]
        for op in sorted(RANDOM_STATS):
            s = RANDOM_STATS[op]
            lines.append(f"{op:13s} {s['records']:4d} cases:   {s['tight']:4d} tightest, "
                         f"{s['wider']:3d} wider (median {s['median']:.0f}, max {s['max_ulps']:.0f} ulps)")
    text = "\n".join(lines) + "\n"
    REPORT_FILE.parent.mkdir(exist_ok=True)
    REPORT_FILE.write_text(text)
    print("\n" + text)


# --- tightness on random inputs (against mpmath) ---------------------------------------------

def _float_bounds_of(lo, hi) -> tuple[float, float]:
    return _float_down(lo), _float_up(hi)


def _wider_ulps(result_lo, result_hi, tight_lo, tight_hi) -> float:
    return float(max(_ulps(np.array([tight_lo]), np.array([result_lo]))[0],
                     _ulps(np.array([result_hi]), np.array([tight_hi]))[0]))


def _true_periodic_hull(branches, period, xl, xh):
    """Exact hull of x intersected with the branches (mpf pairs per period index k)."""
    lo = hi = None
    for k0 in (int(mpmath.floor(mpf(xl) / period)), int(mpmath.floor(mpf(xh) / period))):
        for k in range(k0 - 2, k0 + 3):
            for s, e in branches(k):
                a, b = max(s, mpf(xl)), min(e, mpf(xh))
                if a <= b:
                    lo = a if lo is None else min(lo, a)
                    hi = b if hi is None else max(hi, b)
    return lo, hi


RANDOM_ALLOWED = {"sinRev": LIBM_ULPS + 1, "cosRev": LIBM_ULPS + 1, "tanRev": LIBM_ULPS + 1,
                  "pownRev": 0, "powRev1": 2**12, "powRev2": 2**12}


@pytest.mark.parametrize("op", sorted(RANDOM_ALLOWED))
def test_tightness_on_random_inputs(op):
    """Generic inputs (the ITF vectors are mostly exact cases): how far from tightest."""
    rng = np.random.default_rng(sum(map(ord, op)))
    n = 300
    cases = []
    with mpmath.workprec(300):
        pi = mpmath.pi
        if op in ("sinRev", "cosRev", "tanRev"):
            if op == "tanRev":
                c = np.sort(np.tan(rng.uniform(-1.5, 1.5, (n, 2))), axis=1)
            else:
                c = np.sort(rng.uniform(-1, 1, (n, 2)), axis=1)
            x = np.sort(rng.uniform(-1, 1, (n, 2)) * 10.0 ** rng.integers(0, 7, n)[:, None], axis=1)
            f = {"sinRev": rev.sin_rev, "cosRev": rev.cos_rev, "tanRev": rev.tan_rev}[op]
            r = f(iv.IntervalArray(c[:, 0], c[:, 1]), iv.IntervalArray(x[:, 0], x[:, 1]))
            inv = mpmath.atan if op == "tanRev" else mpmath.asin
            for i in range(n):
                a, b = inv(mpf(c[i, 0])), inv(mpf(c[i, 1]))
                if op == "sinRev":
                    def br(k, a=a, b=b):
                        return [(a + 2 * k * pi, b + 2 * k * pi), (pi - b + 2 * k * pi, pi - a + 2 * k * pi)]
                elif op == "cosRev":
                    def br(k, a=a, b=b):
                        return [(a + 2 * k * pi - pi / 2, b + 2 * k * pi - pi / 2),
                                (pi / 2 - b + 2 * k * pi, pi / 2 - a + 2 * k * pi)]
                else:
                    def br(k, a=a, b=b):
                        return [(a + k * pi, b + k * pi)]
                lo, hi = _true_periodic_hull(br, pi if op == "tanRev" else 2 * pi, x[i, 0], x[i, 1])
                cases.append((r.lo[i], r.hi[i], None if lo is None else _float_bounds_of(lo, hi)))
        elif op == "pownRev":
            for m in (-7, -3, -2, -1, 3, 4, 5, 12, 101):
                y = np.concatenate([10.0 ** rng.uniform(-300, 300, 30), rng.uniform(0, 4, 10)])
                r = rev.pown_rev(iv.IntervalArray(y, y), None, m)
                for i, v in enumerate(y):
                    root = mpmath.root(mpf(v), abs(m))
                    root = 1 / root if m < 0 else root
                    lo = -root if m % 2 == 0 else root
                    cases.append((r.lo[i], r.hi[i], _float_bounds_of(lo, root)))
        else:
            y = rng.uniform(0.5, 3, n) * np.sign(rng.uniform(-1, 1, n))
            c1 = np.exp(rng.uniform(-10, 10, n))
            c2 = c1 * (1 + rng.uniform(0, 1e-3, n))
            if op == "powRev1":
                r = rev.pow_rev1(iv.IntervalArray(y, y), iv.IntervalArray(c1, c2))
                for i in range(n):
                    a, b = (mpf(c1[i]) ** (1 / mpf(y[i])), mpf(c2[i]) ** (1 / mpf(y[i])))
                    cases.append((r.lo[i], r.hi[i], _float_bounds_of(min(a, b), max(a, b))))
            else:
                base = np.abs(y) + 1
                r = rev.pow_rev2(iv.IntervalArray(base, base), iv.IntervalArray(c1, c2))
                for i in range(n):
                    la = mpmath.log(mpf(base[i]))
                    cases.append((r.lo[i], r.hi[i], _float_bounds_of(mpmath.log(mpf(c1[i])) / la,
                                                                     mpmath.log(mpf(c2[i])) / la)))
    widths = []
    for lo, hi, tight in cases:
        if tight is None:
            assert lo > hi, "nonempty result where the preimage is empty"
            widths.append(0.0)
            continue
        assert lo <= tight[0] and hi >= tight[1], f"[{lo!r}, {hi!r}] misses {tight}"
        widths.append(_wider_ulps(lo, hi, *tight))
    widths = np.array(widths)
    RANDOM_STATS[op] = dict(records=len(widths), tight=int(np.sum(widths == 0)),
                            wider=int(np.sum(widths > 0)), max_ulps=float(widths.max()),
                            median=float(np.median(widths)))
    assert widths.max() <= RANDOM_ALLOWED[op], f"{op}: up to {widths.max():.0f} ulps wider"


RANDOM_STATS: dict[str, dict] = {}


# --- examples ---------------------------------------------------------------------------

def I(lo, hi=None):  # noqa: E743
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
    assert _same(rev.sqrt_rev(I(1, 2), I(0, 3)), 1, 3)
    assert _same(rev.exp_rev(I(1, 1)), 0, 0)
    assert _same(rev.log_rev(I(0, 0)), 1, 1)
    assert _same(rev.atan_rev(I(0, 0)), 0, 0)
    assert rev.atan_rev(I(2, 3)).is_empty
    assert _same(rev.atan_rev(I(-2, 2)), -INF, INF)
    m = rev.mul_rev(I(-2, 1.1), I(-2.1, -0.4), I(-1, 0.1))      # -0.4/1.1 rounded up
    assert m.lo == -1 and m.hi == np.nextafter(-0.4 / 1.1, INF) and -0.4 / 1.1 < m.hi
    assert rev.mul_rev(I(-INF, -0.1), I(-2.1, -0.4), I(-1, 0)).is_empty   # 0 is only a limit
    assert _same(rev.mul_rev(I(0, 0), I(-1, 1), I(3, 4)), 3, 4)
    assert rev.sin_rev(I(2, 3)).is_empty
    assert rev.cos_rev(I(0.5, 0.6), I(-0.5, 0.5)).is_empty
    s = rev.sin_rev(I(0, 0), I(3, 3.5))
    assert s.lo == math.pi and s.hi == np.nextafter(math.pi, INF)


def test_broadcasting_and_empty_operands():
    c = iv.IntervalArray([0.0, 0.5, -3.0], [1.0, 0.6, -2.0])
    x = iv.interval(-10, 10)
    for f in (rev.sqr_rev, rev.abs_rev, rev.sqrt_rev, rev.exp_rev, rev.log_rev, rev.atan_rev,
              rev.sin_rev, rev.cos_rev, rev.tan_rev):
        y = f(c, x)
        assert y.shape == (3,)
        assert f(iv.empty(3), x).is_empty.all()
        assert f(c, iv.empty()).is_empty.all()
        assert f(c.reshape(3, 1), iv.IntervalArray([-1.0, 0.0], [1.0, 2.0])).shape == (3, 2)
    assert rev.pown_rev(c, x, 5).shape == (3,)
    assert rev.mul_rev(c, c, x).shape == (3,)
    assert rev.mul_rev(iv.empty(3), c, x).is_empty.all()
    with pytest.raises(TypeError):
        rev.pown_rev(c, x, 2.5)


def test_wide_x_spanning_many_periods():
    """The hull inside x, from the periods of x.lo and x.hi, for x of any width."""
    c = I(0.5, 0.5)
    for lo, hi in [(-1e6, 1e6), (0.1, 1e12), (-7.0, 7.0), (-2.0**49, 2.0**49)]:
        y = rev.sin_rev(c, I(lo, hi))
        assert y.lo >= lo and y.hi <= hi
        with mpmath.workprec(300):
            for bound in (y.lo.item(), y.hi.item()):     # each bound is next to a solution
                k = mpmath.nint((mpf(bound) - mpmath.pi / 6) / (2 * mpmath.pi))
                k2 = mpmath.nint((mpf(bound) - 5 * mpmath.pi / 6) / (2 * mpmath.pi))
                near = min(abs(mpf(bound) - mpmath.pi / 6 - 2 * k * mpmath.pi),
                           abs(mpf(bound) - 5 * mpmath.pi / 6 - 2 * k2 * mpmath.pi))
                assert near <= 8 * mpmath.mpf(np.spacing(abs(bound))), (lo, hi, bound)


def test_huge_x_falls_back_to_x():
    x = I(2.0**60, 2.0**61)
    assert _same(rev.sin_rev(I(0.5, 0.6), x), 2.0**60, 2.0**61)
    p = 2.0**60
    with mpmath.workprec(400):
        v = float(mpmath.sin(mpf(p)))
    assert _same(rev.sin_rev(I(v - 1e-9, v + 1e-9), I(p, p)), p, p)
    far = 0.9 if v < 0 else -0.9
    assert rev.sin_rev(I(far, far), I(p, p)).is_empty        # the forward image misses c


# --- constants and libm -----------------------------------------------------------------------

def test_half_pi_parts():
    with mpmath.workprec(400):
        rem = mpmath.pi / 2 - mpf(rev._H1)
        assert mpf(rev._R_LO) <= rem <= mpf(rev._R_HI)
        assert rev._R_HI == np.nextafter(rev._R_LO, INF)
        assert mpf(rev._HALF_PI_UP) > mpmath.pi / 2 > mpf(np.nextafter(rev._HALF_PI_UP, 0))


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
    """reverse.py widens numpy's arcsin and arccos by LIBM_ULPS, as trig.py does atan; check
    their error against mpmath (whole range, near +-1, near 0, subnormal)."""
    rng = np.random.default_rng(1788)
    x = np.concatenate([
        rng.uniform(-1, 1, 1500),
        1 - rng.uniform(0, 1e-6, 300), -1 + rng.uniform(0, 1e-12, 200),
        np.nextafter(1.0, 0) - np.arange(50) * 2.0**-53,
        rng.uniform(0.7, 0.71, 200), 10.0 ** rng.uniform(-320, -1, 300),
    ])
    x = np.clip(x, -1, 1)
    worst_asin = _libm_error_ulps(np.arcsin, mpmath.asin, x)
    worst_acos = _libm_error_ulps(np.arccos, mpmath.acos, np.abs(x))
    assert worst_asin < LIBM_ULPS and worst_acos < LIBM_ULPS, (worst_asin, worst_acos)


# --- property tests against mpmath ------------------------------------------------------------

def _float_down(v) -> float:
    """The greatest float <= the mpf v (-MAX..MAX, or -inf)."""
    f = float(v)
    if f == INF:
        return MAX
    if mpf(f) > v:
        f = float(np.nextafter(f, -INF))
    return f


def _float_up(v) -> float:
    f = float(v)
    if f == -INF:
        return -MAX
    if mpf(f) < v:
        f = float(np.nextafter(f, INF))
    return f


@st.composite
def _c_around(draw, v):
    """An interval of floats containing the real v, often tight, sometimes wide."""
    lo, hi = _float_down(v), _float_up(v)
    kind = draw(st.sampled_from(["tight", "tight", "ulps", "wide", "half"]))
    if kind == "ulps":
        k = draw(st.integers(0, 4))
        for _ in range(k):
            lo, hi = float(np.nextafter(lo, -INF)), float(np.nextafter(hi, INF))
    elif kind == "wide":
        w = draw(st.floats(0, 10))
        lo, hi = lo - w, hi + w
    elif kind == "half":
        lo, hi = (lo, INF) if draw(st.booleans()) else (-INF, hi)
    return lo, hi


_MAGNITUDES = st.sampled_from([1.0, 10.0, 1e3, 1e6, 1e12, 2.0**49])


@st.composite
def _x_and_point(draw, nonnegative=False):
    """An interval x (bounded, half-line or entire) and a finite float p in it."""
    scale = draw(_MAGNITUDES)
    lower = 0.0 if nonnegative else -scale
    p = draw(st.floats(lower, scale) | st.sampled_from(
        [0.0, math.pi / 2, math.pi, -math.pi / 2, 1.0, -1.0]).filter(lambda t: lower <= t))
    width = draw(st.sampled_from([0.0, 1e-12, 1e-3, 1.0, 10.0, 1e4, 1e8]))
    lo = p - width * draw(st.floats(0, 1))
    hi = p + width * draw(st.floats(0, 1))
    if draw(st.integers(0, 9)) == 0:
        lo = -INF
    if draw(st.integers(0, 9)) == 0:
        hi = INF
    if nonnegative:
        lo = max(lo, 0.0) if draw(st.booleans()) else lo
    return (min(lo, p), max(hi, p)), p


def _prec(*xs) -> int:
    """Enough bits that f(p) is resolved: the argument reduction of sin(2**49) and
    cos(1e-300) = 1 - 5e-601 both need more than 53 + |exponent of p| bits."""
    return 300 + 2 * max(abs(math.frexp(float(t))[1]) for t in xs)


def _unary_oracle(name):
    f = {"sqr": lambda t: t * t, "abs": abs, "sin": mpmath.sin, "cos": mpmath.cos,
         "tan": mpmath.tan, "atan": mpmath.atan, "sqrt": mpmath.sqrt, "exp": mpmath.exp,
         "log": mpmath.log}[name]

    def oracle(p):
        with mpmath.workprec(_prec(p)):
            return f(mpf(p))
    return oracle


UNARY_REV = {"sqr": rev.sqr_rev, "abs": rev.abs_rev, "sin": rev.sin_rev, "cos": rev.cos_rev,
             "tan": rev.tan_rev, "atan": rev.atan_rev, "sqrt": rev.sqrt_rev,
             "exp": rev.exp_rev, "log": rev.log_rev}


@st.composite
def _unary_case(draw, name):
    nonneg = name in ("sqrt", "log")
    x, p = draw(_x_and_point(nonnegative=nonneg))
    if name == "log" and p == 0:
        p = 1.0
        x = (min(x[0], 1.0), max(x[1], 1.0))
    if name == "exp" and abs(p) > 700:
        p = math.copysign(700.0, p)
        x = (min(x[0], p), max(x[1], p))
    return x, p, draw(_c_around(_unary_oracle(name)(p)))


def _check_points(result: iv.IntervalArray, xs, ps, cs):
    lo, hi = result.lo, result.hi
    for i, (x, p, c) in enumerate(zip(xs, ps, cs)):
        assert lo[i] <= p <= hi[i], f"x={x} c={c}: p={p!r} not in [{lo[i]!r}, {hi[i]!r}]"
        assert x[0] <= lo[i] and hi[i] <= x[1], f"x={x} c={c}: result [{lo[i]}, {hi[i]}] not in x"


def _arr(pairs) -> iv.IntervalArray:
    return iv.IntervalArray([q[0] for q in pairs], [q[1] for q in pairs])


PROPERTY = settings(max_examples=25, deadline=None)


@pytest.mark.parametrize("name", sorted(UNARY_REV))
@PROPERTY
@given(data=st.data())
def test_point_in_preimage_is_kept(name, data):
    cases = data.draw(st.lists(_unary_case(name), min_size=1, max_size=40))
    xs, ps, cs = zip(*cases)
    _check_points(UNARY_REV[name](_arr(cs), _arr(xs)), xs, ps, cs)


@pytest.mark.parametrize("n", [-7, -4, -3, -2, -1, 0, 1, 2, 3, 4, 5, 8, 13])
@PROPERTY
@given(data=st.data())
def test_pown_rev_keeps_points(n, data):
    def case(draw):
        x, p = draw(_x_and_point())
        if n < 0 and p == 0:
            p = 1.0
            x = (min(x[0], 1.0), max(x[1], 1.0))
        with mpmath.workprec(80 * abs(n) + 200):
            v = mpf(p) ** n
        return x, p, draw(_c_around(v))
    cases = data.draw(st.lists(st.composite(case)(), min_size=1, max_size=40))
    xs, ps, cs = zip(*cases)
    _check_points(rev.pown_rev(_arr(cs), _arr(xs), n), xs, ps, cs)


@st.composite
def _root_case(draw):
    """Points near exact roots and near overflow/underflow, for the exact root search."""
    n = draw(st.sampled_from([3, 5, 7, -3, -5, 4, -6]))
    p = draw(st.floats(1e-100, 1e100) | st.sampled_from([2.0, 3.0, 1.5, 0.5, 10.0])
             | st.floats(1e-300, 1e-200) | st.floats(1e40, 1e43))
    p = p if draw(st.booleans()) or n % 2 == 0 else -p
    with mpmath.workprec(2000):
        v = mpf(p) ** n
    return n, p, draw(_c_around(v))


@PROPERTY
@given(st.lists(_root_case(), min_size=1, max_size=40))
def test_pown_rev_roots(cases):
    for n in {c[0] for c in cases}:
        sel = [c for c in cases if c[0] == n]
        ps = [c[1] for c in sel]
        cs = [c[2] for c in sel]
        xs = [(-INF, INF)] * len(sel)
        _check_points(rev.pown_rev(_arr(cs), _arr(xs), n), xs, ps, cs)


def test_pown_rev_exact_roots_are_points():
    c = iv.IntervalArray([8.0, 2.0**-1074, 1.0, 3.375, 2.0**-30], [8.0, 2.0**-1074, 1.0, 3.375, 2.0**-30])
    y = rev.pown_rev(c, iv.interval(0, INF), 3)
    assert np.array_equal(y.lo[[0, 2, 3, 4]], [2.0, 1.0, 1.5, 2.0**-10])
    assert np.array_equal(y.hi[[0, 2, 3, 4]], [2.0, 1.0, 1.5, 2.0**-10])
    y = rev.pown_rev(iv.interval(0.125, 0.125), iv.interval(0, INF), -3)
    assert _same(y, 2.0, 2.0)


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
    if p == 0 and y <= 0:
        p = 1.0
        x = (min(x[0], 1.0), max(x[1], 1.0))
    with mpmath.workprec(_prec(p, y) + 100):
        v = mpf(p) ** mpf(y) if p > 0 else mpf(0)
    return x, p, y_range, y, draw(_c_around(v))


@PROPERTY
@given(st.lists(_pow_case(), min_size=1, max_size=30))
def test_pow_revs_keep_points(cases):
    xs, ps, ys_range, ys, cs = zip(*cases)
    _check_points(rev.pow_rev1(_arr(ys_range), _arr(cs), _arr(xs)), xs, ps, cs)
    _check_points(rev.pow_rev2(_arr(xs), _arr(cs), _arr(ys_range)), ys_range, ys, cs)
