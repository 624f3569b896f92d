"""Attacks on the guard-free C row kernels (session 23): mul_sided (971f9e5), mul_rev
(1623073), add/sub (11ff45d). Every element of a grid of intervals built from the edge
values of the fast paths (2**+-400, 2**1000 and their neighbours, signed zeros, subnormals,
values near overflow, infinities, empties) meets every other one; the C row kernels must
give the bits (signs of zeros included) of the numpy kernels, and for finite bounds the
bounds must enclose the exact result (Fractions) and be the tightest floats."""

from __future__ import annotations

import functools
import math
from fractions import Fraction

import numpy as np
import pytest

from boundfit import Data, atan2, feasible_set, log, model, sqrt
from boundfit import interval as iv
from boundfit.contract import tape as tape_module
from boundfit.interval import arithmetic
from boundfit.interval import rounding as rnd
from paths import sivia

needs_tape = pytest.mark.skipif(getattr(tape_module, "_tape", None) is None,
                                reason="C tape not built")


def _edges() -> np.ndarray:
    """Magnitudes at and around the thresholds of the fast paths, both signs."""
    centres = [2.0**-400, 2.0**400, 2.0**1000, 2.0**-1022, 2.0**-800, 2.0**500,
               np.finfo(float).max, 1.0, 0.1]
    mags = [5e-324, 3.0, 2.0**401 * 0.75]
    for c in centres:
        mags += [c, np.nextafter(c, 0.0), np.nextafter(c, np.inf)]
    mags = np.array([m for m in mags if np.isfinite(m)])
    return np.concatenate([mags, -mags, [0.0, -0.0, np.inf, -np.inf]])


@functools.lru_cache(maxsize=1)
def _grid():
    """All intervals [a, b] (a <= b, not both the same infinity) of the edge values, and
    an empty one; then every pair of them as two operand rows (built once, read-only)."""
    e = _edges()
    lo, hi = np.meshgrid(e, e, indexing="ij")
    keep = (lo <= hi) & ~((lo == hi) & np.isinf(lo))
    lo, hi = lo[keep], hi[keep]
    lo, hi = np.append(lo, np.inf), np.append(hi, -np.inf)        # the empty interval
    i, j = np.meshgrid(np.arange(lo.size), np.arange(lo.size), indexing="ij")
    i, j = i.ravel(), j.ravel()
    rows = [lo[i], hi[i], lo[j], hi[j]]
    for r in rows:
        r.setflags(write=False)
    return (rows[0], rows[1]), (rows[2], rows[3])


def _c_kernel(name, *bounds):
    lo, hi = np.empty(bounds[0].size), np.empty(bounds[0].size)
    tape_module._tape.kernel(name, lo, hi, *[np.ascontiguousarray(b) for b in bounds])
    return lo, hi


def _same_bits(got, want, where=None):
    """assert the two bound arrays are the same floats with the same signs (where)."""
    if where is None:
        where = np.ones(got.size, bool)
    bad = where & ~((got == want) | (np.isnan(got) & np.isnan(want)))
    bad |= where & (np.signbit(got) != np.signbit(want))
    k = np.flatnonzero(bad)
    assert k.size == 0, f"{k.size} differ, first at {k[:3]}: got {got[k[:3]]} want {want[k[:3]]}"


def _down(x: Fraction) -> float:
    f = float(x)
    return f if Fraction(f) <= x else float(np.nextafter(f, -np.inf))


def _up(x: Fraction) -> float:
    f = float(x)
    return f if Fraction(f) >= x else float(np.nextafter(f, np.inf))


def _empty(lo, hi):
    return lo > hi


def _tame(*bounds):
    """every bound 0 or of magnitude in [2**-400, 2**400] (the commits' "tame")."""
    ok = np.ones(bounds[0].size, bool)
    for b in bounds:
        ok &= (b == 0) | ((np.abs(b) >= 2.0**-400) & (np.abs(b) <= 2.0**400))
    return ok


def _check_enclosure(lo, hi, exact_lo, exact_hi, tight, where):
    """lo <= exact_lo and hi >= exact_hi; the tightest floats where `tight`, else at most
    one ulp further out."""
    d, u = _down(exact_lo), _up(exact_hi)
    assert Fraction(lo) <= exact_lo and Fraction(hi) >= exact_hi, where
    if tight:
        assert (lo, hi) == (d, u), where
    else:
        assert lo >= np.nextafter(d, -np.inf) and hi <= np.nextafter(u, np.inf), where


@needs_tape
def test_mul_sided_gives_the_bits_of_k_mul_and_numpy_at_the_tame_edges():
    (al, ah), (bl, bh) = _grid()
    lo, hi = _c_kernel("mul_sided", al, ah, bl, bh)
    ref_lo, ref_hi = _c_kernel("mul", al, ah, bl, bh)          # k_mul, with the guards
    _same_bits(lo, ref_lo)
    _same_bits(hi, ref_hi)
    live = ~(_empty(al, ah) | _empty(bl, bh))
    with np.errstate(all="ignore"):
        np_lo, np_hi = arithmetic._mul_kernel(al, ah, bl, bh)
    _same_bits(lo, np_lo, live)
    _same_bits(hi, np_hi, live)


@needs_tape
@pytest.mark.parametrize("name", ["mul_sided", "mul_rev"])
def test_all_tame_rows_take_only_the_fast_pass_and_keep_the_bits(name, monkeypatch):
    """A row where every element is tame and one-sided (no second pass at all), and the
    same row with one element moved just past 2**400 or below 2**-400."""
    (al, ah), (bl, bh) = _grid()
    one_side = ~((bl <= 0) & (bh >= 0)) if name == "mul_rev" else ~((al < 0) & (ah >= 0))
    row = np.flatnonzero(_tame(al, ah, bl, bh) & one_side & ~_empty(al, ah) & ~_empty(bl, bh))
    assert row.size > 1000
    for spoil in (None, np.nextafter(2.0**400, np.inf), np.nextafter(2.0**-400, 0)):
        a_l, a_h, b_l, b_h = al[row].copy(), ah[row].copy(), bl[row].copy(), bh[row].copy()
        if spoil is not None:
            b_l[17] = b_h[17] = spoil
        if name == "mul_sided":
            lo, hi = _c_kernel("mul_sided", a_l, a_h, b_l, b_h)
            with np.errstate(all="ignore"):
                w_lo, w_hi = arithmetic._mul_kernel(a_l, a_h, b_l, b_h)
        else:
            monkeypatch.setattr(rnd, "USE_ACCEL", False)        # the numpy kernels
            xl, xh = np.full(row.size, -np.inf), np.full(row.size, np.inf)
            lo, hi = _c_kernel("mul_rev", a_l, a_h, b_l, b_h, xl, xh)
            want = iv.mul_rev(iv.IntervalArray(a_l, a_h), iv.IntervalArray(b_l, b_h),
                              iv.IntervalArray(xl, xh))
            w_lo, w_hi = want.lo, want.hi
        _same_bits(lo, w_lo)
        _same_bits(hi, w_hi)


@needs_tape
def test_mul_sided_is_the_tightest_enclosure_of_the_exact_product():
    """Finite operands (products below 2**1000): the bounds enclose the exact min and max
    of the corner products; where every bound is tame (the guard-free path), they are the
    tightest floats, elsewhere at most one ulp wider (mul's documented loss)."""
    (al, ah), (bl, bh) = _grid()
    ok = np.isfinite(al) & np.isfinite(ah) & np.isfinite(bl) & np.isfinite(bh)
    ok &= np.maximum(np.abs(al), np.abs(ah)) * np.maximum(np.abs(bl), np.abs(bh)) < 2.0**1000
    rng = np.random.default_rng(1)
    k = np.concatenate([rng.choice(np.flatnonzero(ok & t), 2000, replace=False)
                        for t in (_tame(al, ah, bl, bh), ~_tame(al, ah, bl, bh))])
    lo, hi = _c_kernel("mul_sided", al[k], ah[k], bl[k], bh[k])
    for t in range(k.size):
        x = (Fraction(al[k][t]), Fraction(ah[k][t]))
        y = (Fraction(bl[k][t]), Fraction(bh[k][t]))
        prods = [p * q for p in x for q in y]
        tight = bool(_tame(al[k][t:t + 1], ah[k][t:t + 1], bl[k][t:t + 1], bh[k][t:t + 1])[0])
        _check_enclosure(lo[t], hi[t], min(prods), max(prods), tight, (x, y))


@needs_tape
@pytest.mark.parametrize("pure", [True, False])
def test_mul_rev_gives_the_bits_of_numpy_at_the_tame_edges(pure, monkeypatch):
    """x & c / b with x the entire line (so that the quotient shows): C's tame path
    against iv.mul_rev where b is bounded (test_tape's rule), pure numpy and with the
    interval extension's kernels."""
    if pure:
        monkeypatch.setattr(rnd, "USE_ACCEL", False)
    (bl, bh), (cl, ch) = _grid()
    xl, xh = np.full(bl.size, -np.inf), np.full(bl.size, np.inf)
    lo, hi = _c_kernel("mul_rev", bl, bh, cl, ch, xl, xh)
    want = iv.mul_rev(iv.IntervalArray(bl, bh, empty=_empty(bl, bh)),
                      iv.IntervalArray(cl, ch, empty=_empty(cl, ch)),
                      iv.IntervalArray(xl, xh))
    empty = want.lo > want.hi
    assert np.array_equal(_empty(lo, hi), empty)
    bounded = np.isfinite(bl) & np.isfinite(bh) & ~empty
    _same_bits(lo, want.lo, bounded)
    _same_bits(hi, want.hi, bounded)


@needs_tape
def test_mul_rev_quotient_is_the_tightest_enclosure_where_b_excludes_zero():
    (bl, bh), (cl, ch) = _grid()
    ok = np.isfinite(bl) & np.isfinite(bh) & np.isfinite(cl) & np.isfinite(ch)
    ok &= ((bl > 0) | (bh < 0)) & (cl <= ch) & (bl <= bh)
    with np.errstate(all="ignore"):
        q = np.maximum(np.abs(cl), np.abs(ch)) / np.minimum(np.abs(bl), np.abs(bh))
        r = np.minimum(np.abs(cl), np.abs(ch)) / np.maximum(np.abs(bl), np.abs(bh))
    ok &= (q < 2.0**1000) & ((r == 0) | (r > 2.0**-1000))
    rng = np.random.default_rng(2)
    k = np.concatenate([rng.choice(np.flatnonzero(ok & t), 2000, replace=False)
                        for t in (_tame(bl, bh, cl, ch), ~_tame(bl, bh, cl, ch))])
    xl, xh = np.full(k.size, -np.inf), np.full(k.size, np.inf)
    lo, hi = _c_kernel("mul_rev", bl[k], bh[k], cl[k], ch[k], xl, xh)
    for t in range(k.size):
        b = (Fraction(bl[k][t]), Fraction(bh[k][t]))
        c = (Fraction(cl[k][t]), Fraction(ch[k][t]))
        quots = [p / s for p in c for s in b]
        tight = bool(_tame(bl[k][t:t + 1], bh[k][t:t + 1], cl[k][t:t + 1], ch[k][t:t + 1])[0])
        _check_enclosure(lo[t], hi[t], min(quots), max(quots), tight, (b, c))


@needs_tape
@pytest.mark.parametrize("name", ["add", "sub"])
def test_sum_rows_give_numpy_bits_for_edge_rows_and_mixed_rows(name):
    """Whole grid rows (not moderate: they hold MAX and inf) and the moderate part of the
    grid alone, and moderate rows with one element just above 2**1000."""
    (al, ah), (bl, bh) = _grid()
    ref = arithmetic._add_kernel if name == "add" else arithmetic._sub_kernel
    mod = np.maximum.reduce([np.abs(al), np.abs(ah), np.abs(bl), np.abs(bh)]) <= 2.0**1000
    rows = [np.ones(al.size, bool), mod]
    spoil = np.flatnonzero(mod)[::997]
    for s in spoil[:5]:
        row = mod.copy()
        row[np.flatnonzero(~mod & (np.abs(ah) == np.nextafter(2.0**1000, np.inf)))[0]] = True
        row[s] = True
        rows.append(row)
    for row in rows:
        a_l, a_h, b_l, b_h = al[row], ah[row], bl[row], bh[row]
        lo, hi = _c_kernel(name, a_l, a_h, b_l, b_h)
        with np.errstate(all="ignore"):
            w_lo, w_hi = ref(a_l, a_h, b_l, b_h)
        live = ~(_empty(a_l, a_h) | _empty(b_l, b_h))
        _same_bits(lo, w_lo, live)
        _same_bits(hi, w_hi, live)


@needs_tape
@pytest.mark.parametrize("name", ["add", "sub"])
def test_moderate_sums_are_the_tightest_enclosure(name):
    (al, ah), (bl, bh) = _grid()
    mod = np.maximum.reduce([np.abs(al), np.abs(ah), np.abs(bl), np.abs(bh)]) <= 2.0**1000
    mod &= ~(_empty(al, ah) | _empty(bl, bh))
    k = np.random.default_rng(3).choice(np.flatnonzero(mod), 3000, replace=False)
    lo, hi = _c_kernel(name, al[k], ah[k], bl[k], bh[k])
    for t in range(k.size):
        a = (Fraction(al[k][t]), Fraction(ah[k][t]))
        b = (Fraction(bl[k][t]), Fraction(bh[k][t]))
        ex = (a[0] + b[0], a[1] + b[1]) if name == "add" else (a[0] - b[1], a[1] - b[0])
        assert lo[t] == _down(ex[0]) and hi[t] == _up(ex[1]), (t, a, b)


# --- whole pavings: C path against numpy path ----------------------------------------------

@model(inputs=["t"], params=["a", "b"])
def scaled_product(t, a, b):
    return a * b * t + (a * t) * (b * b) * 1e120 - a / (b * 1e241)


def _paving_case(case):
    """Parameter ranges that straddle 2**400 (~2.6e120) or 2**-400 (~3.9e-121), or hold
    ~1e150 / ~1e-150, so that the products and quotients of the contraction cross the
    tame edges from box to box."""
    a_true, b_true, box = {
        "huge": (3e120, 4e-121, {"a": (1e120, 1e121), "b": (1e-121, 1e-120)}),
        "e150": (3e150, 4e-151, {"a": (1e150, 1e151), "b": (1e-151, 1e-150)}),
        "tiny": (3e-121, 4e120, {"a": (1e-121, 1e-120), "b": (1e120, 1e121)}),
    }[case]
    t = np.linspace(0.5, 2.0, 12)
    y = a_true * b_true * t + (a_true * t) * (b_true * b_true) * 1e120 - a_true / (b_true * 1e241)
    return Data(inputs={"t": t}, y=y, error=0.05 * np.abs(y) + 1e-3), box, (a_true, b_true)


@needs_tape
@pytest.mark.parametrize("case, q", [("huge", 0), ("huge", 2), ("e150", 0), ("tiny", 2)])
def test_pavings_across_the_tame_edges_are_the_numpy_paths_boxes(case, q, monkeypatch):
    """The same boxes from both paths, and the true parameters (exact data) in one of them."""
    data, box, truth = _paving_case(case)
    eps = {k: (hi - lo) / 40 for k, (lo, hi) in box.items()}
    c = feasible_set(scaled_product, data, box, eps=eps, outliers=q, max_boxes=4000)
    boxes = np.concatenate([c.inner, c.boundary])
    assert boxes.shape[0] > 10
    assert np.any(np.all((boxes[:, :, 0] <= truth) & (truth <= boxes[:, :, 1]), axis=1))
    monkeypatch.setattr(sivia, "compile_tape", lambda *args, **kwargs: None)
    p = feasible_set(scaled_product, data, box, eps=eps, outliers=q, max_boxes=4000)
    np.testing.assert_array_equal(c.inner, p.inner)
    np.testing.assert_array_equal(c.boundary, p.boundary)
    assert (c.status, c.meta["steps"]) == (p.status, p.meta["steps"])


# --- predictions.csv bands (38a3086) -------------------------------------------------------

def _band_values():
    rng = np.random.default_rng(4)
    tiny = [5e-324, 1e-323, 2.0**-1022, np.nextafter(2.0**-1022, 0), 0.1, 1 / 3,
            np.finfo(float).max, 2.0**400, 2.0**-400, 1e23, 9007199254740993.0]
    values = tiny + [-v for v in tiny] + list(rng.standard_normal(150) *
                                             10.0 ** rng.integers(-300, 300, 150))
    bands = []
    for v in values:
        bands += [(v, v), (v, float(np.nextafter(v, np.inf))),
                  (float(np.nextafter(v, -np.inf)), v)]
    return bands + [(0.0, 0.0), (-0.0, 0.0), (-0.0, -0.0), (-np.inf, 1.0), (1.0, np.inf)]


@pytest.mark.parametrize("inner", [True, False])
def test_band_texts_read_back_as_the_doubles_and_round_the_right_way(inner):
    """Each cell reads back as its double; as an exact decimal (Fraction) an outer band's
    ends lie outside [lo, hi], an inner band's inside it and never cross; under a caller's
    decimal context of 3 digits too."""
    import decimal

    from boundfit.io.estimate_files import _band_texts
    with decimal.localcontext(decimal.Context(prec=3)):
        for lo, hi in _band_values():
            lo_text, hi_text = _band_texts(lo, hi, inner=inner)
            assert float(lo_text) == lo and float(hi_text) == hi, (lo, hi)
            if not (math.isfinite(lo) and math.isfinite(hi)):
                continue
            lo_x, hi_x = Fraction(lo_text), Fraction(hi_text)
            if inner:
                assert Fraction(lo) <= lo_x <= hi_x <= Fraction(hi), (lo, hi, lo_text, hi_text)
            else:
                assert lo_x <= Fraction(lo) and Fraction(hi) <= hi_x, (lo, hi, lo_text, hi_text)
    assert _band_texts(np.nan, np.nan, inner=inner) == ["", ""]


# --- smoothness flags (1836a91) ------------------------------------------------------------

@model(inputs=["t"], params=["a", "b"])
def kinks(t, a, b):
    return sqrt(abs(a - t)) + log(b) * t + atan2(b - 1, a - t) / (a + 0.25)


@needs_tape
def test_pavings_through_kinks_are_the_numpy_paths_boxes(monkeypatch):
    """abs, sqrt at 0, log near 0, atan2 through its origin and cut, a divisor holding 0:
    boxes where the mean value form must be refused; both paths give the same boxes."""
    t = np.linspace(0.0, 1.0, 7)
    a_true, b_true = 0.5, 1.0
    y = (np.sqrt(np.abs(a_true - t)) + np.log(b_true) * t
         + np.arctan2(b_true - 1, a_true - t) / (a_true + 0.25))
    data = Data(inputs={"t": t}, y=y, error=0.3)
    box = {"a": (-1.0, 1.0), "b": (0.0, 2.0)}
    c = feasible_set(kinks, data, box, eps=0.08, max_boxes=3000)
    monkeypatch.setattr(sivia, "compile_tape", lambda *args, **kwargs: None)
    p = feasible_set(kinks, data, box, eps=0.08, max_boxes=3000)
    np.testing.assert_array_equal(c.inner, p.inner)
    np.testing.assert_array_equal(c.boundary, p.boundary)
    boxes = np.concatenate([c.inner, c.boundary])
    truth = np.array([a_true, b_true])
    assert np.any(np.all((boxes[:, :, 0] <= truth) & (truth <= boxes[:, :, 1]), axis=1))


# --- the Hessian of global_lsq across 2**+-400 ---------------------------------------------

@model(inputs=["t"], params=["a", "b"])
def huge_hessian(t, a, b):
    return a * b * t - (a * t) * (b * b) * 1e120 + b * b * 1e240 + a / (b * 1e241)


@needs_tape
def test_second_order_terms_across_the_tame_edges_are_the_numpy_bits():
    """Boxes around a = 2**400, b = 2**-400 (half of them on each side of each edge): the
    C tape's S(c), gradient and Hessian enclosures are the numpy path's, bit for bit."""
    from boundfit.estimate.global_lsq import _Objective
    t = np.linspace(0.5, 2.0, 8)
    obj = _Objective(huge_hessian, Data({"t": t}, y=1.2 * t))
    rng = np.random.default_rng(0)
    centre = np.array([2.0**400, 2.0**-400])
    lo = centre * rng.uniform(0.5, 1.0, (50, 2))
    hi = centre * rng.uniform(1.0, 2.0, (50, 2))
    c = 0.5 * lo + 0.5 * hi
    with np.errstate(all="ignore"):
        ok_c, *parts_c = obj.second_order_c(lo, hi, c)
        ok_n, *parts_n = obj.second_order_numpy(lo, hi, c)
    np.testing.assert_array_equal(ok_c, ok_n)
    assert ok_c.sum() > 0

    def flat(parts):
        s, g, hessian = parts
        return [s] + list(g) + [h for row in hessian for h in row]
    for x, y in zip(flat(parts_c), flat(parts_n)):
        _same_bits(x.lo, y.lo, ok_c)
        _same_bits(x.hi, y.hi, ok_c)
