"""The Krawczyk step's interval quantities over the compiled tape (contract/tape_hessian.h)
against the numpy second-order AD (expr/hessian.py) and exact second derivatives.

H(X) encloses sum_k (grad f_k grad f_k^T - r_k hess f_k) over the box X, g(c) = -sum_k
r_k(c) grad f_k(c) and S(c) = sum_k r_k(c)^2 at its centre (global_lsq._krawczyk).
Without sin, cos, exp, log and atan2 both paths apply the same kernels in the same order
and must give the same bits; with them the C library's functions and numpy's may differ by
an ulp, and both must enclose the mpmath values at points of the box."""

from __future__ import annotations

import math

import mpmath
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from boundfit import Data, atan2, cos, exp, global_lsq, log, model, sin, sqr, sqrt, tan
from boundfit.contract import tape as tape_module
from boundfit.estimate.global_lsq import _krawczyk, _Objective

from paths import needs_tape
from test_global_lsq import brute_force

pytestmark = needs_tape

T = np.linspace(0.1, 2.0, 8)
NUMPY_OPS = {"sqr": sqr, "sqrt": sqrt, "exp": exp, "log": log, "sin": sin, "cos": cos,
             "atan2": atan2, "abs": abs}
MP_OPS = {"sqr": lambda x: x * x, "sqrt": mpmath.sqrt, "exp": mpmath.exp, "log": mpmath.log,
          "sin": mpmath.sin, "cos": mpmath.cos, "atan2": mpmath.atan2, "abs": mpmath.fabs}


def arith(o, t, a, b, c):
    """+ - * / neg sqr sqrt abs, every one on a parameter"""
    return ((a * t - b) / (c + t) - o["sqr"](a - c) + o["sqrt"](b * t + c) * a
            - (-b) * o["abs"](c - 0.5) + a / b)


def trig(o, t, a, b, c):
    """sin cos exp log atan2, and the arithmetic"""
    return (a * o["sin"](b * t + c) + o["cos"](a * t) * o["exp"](-b * t) + o["log"](c + t) * b
            + o["atan2"](a + t, c) - o["sin"](c) * o["cos"](c))


def kinks(o, t, a, b, c):
    """where the box may hold sqrt's 0, abs's kink, a zero divisor, log's 0, atan2's origin"""
    return (o["sqrt"](a - 1) + o["abs"](b - 1) * t + t / (c - 1) + o["log"](a - 0.5)
            + o["atan2"](b - 1, c - 1))


FORMS = {"arith": arith, "trig": trig, "kinks": kinks}
BOX = np.array([[0.6, 0.5, 0.7], [2.0, 2.0, 3.0]])      # a, b, c


def traced(name):
    form = FORMS[name]

    def f(t, a, b, c):
        return form(NUMPY_OPS, t, a, b, c)
    f.__name__ = name
    return model(inputs=["t"], params=["a", "b", "c"])(f)


MODELS = {name: traced(name) for name in FORMS}


def objective(name, seed=0):
    m = MODELS[name]
    with np.errstate(all="ignore"):
        y = np.asarray(m.func(t=T, a=1.3, b=1.1, c=1.7), dtype=float)
    y = np.where(np.isfinite(y), y, 0.0) + np.random.default_rng(seed).normal(0, 0.05, T.size)
    obj = _Objective(m, Data({"t": T}, y=y))
    assert obj.tape is not None
    return obj


def boxes(seed: int, count: int, width: float):
    rng = np.random.default_rng(seed)
    lo = rng.uniform(BOX[0], BOX[1], (count, 3))
    hi = np.minimum(lo + rng.uniform(0, width, (count, 3)) * (BOX[1] - BOX[0]), BOX[1])
    return lo, hi, np.clip(0.5 * (lo + hi), lo, hi)


def both(obj, lo, hi, c):
    with np.errstate(all="ignore"):
        return obj.second_order_c(lo, hi, c), obj.second_order_numpy(lo, hi, c)


def flat(second):
    """(ok, [(lo, hi)] of S(c), g(c) and H) as arrays (B,)"""
    ok, s_c, g_c, H = second
    return ok, [s_c] + list(g_c) + [h for row in H for h in row]


def both_paths(family: str, seed: int, width: float):
    """(ok, C parts, numpy parts) over 25 random boxes of a model of ``family``, after
    checking that both paths flag the same boxes and that some box is flagged ok."""
    obj = objective(family, seed % 7)
    lo, hi, c = boxes(seed, 25, width)
    (ok_c, parts_c), (ok_n, parts_n) = (flat(s) for s in both(obj, lo, hi, c))
    np.testing.assert_array_equal(ok_c, ok_n)
    assert ok_c.any()
    return ok_c, parts_c, parts_n


# --- the same bits where both paths use the same kernels --------------------------------------
@given(seed=st.integers(0, 2**32 - 1), width=st.sampled_from([1e-1, 1e-3, 1e-7]))
@settings(max_examples=40, deadline=None)
def test_c_hessian_is_the_numpy_one_bit_for_bit(seed, width):
    ok_c, parts_c, parts_n = both_paths("arith", seed, width)
    for x, y in zip(parts_c, parts_n):
        np.testing.assert_array_equal(x.lo[ok_c], y.lo[ok_c])
        np.testing.assert_array_equal(x.hi[ok_c], y.hi[ok_c])


def test_the_krawczyk_step_is_the_same_on_both_paths():
    obj = objective("arith", 3)
    lo, hi, _ = boxes(3, 200, 1e-3)
    c_path = _krawczyk(obj, lo, hi)
    obj.use_tape = False
    n_path = _krawczyk(obj, lo, hi)
    for x, y in zip(c_path, n_path):
        np.testing.assert_array_equal(x, y)


def test_the_one_sided_product_is_k_mul_bit_for_bit():
    """tape_loops.h's loop_mul_sided (one product per bound, without two_prod's guards,
    where an operand lies on one side of 0 and every bound is 0 or of magnitude in
    [2**-400, 2**400]; k_mul elsewhere) against loop_mul over intervals with ends at 0, -0,
    subnormals, the underflow threshold, the edges 2**+-400 of the guard-free range and their
    neighbours, huge values, infinities and random magnitudes."""
    rng = np.random.default_rng(0)
    special = np.array([0.0, -0.0, 5e-324, -5e-324, 2.0**-960, -(2.0**-960), 2.0**-961, 1e-300,
                        -1e-300, 1.0, -1.0, 2.0, -3.0, 2.0**1020, -(2.0**1020), 1e308,
                        -1e308, np.finfo(float).max, -np.finfo(float).max, np.inf, -np.inf])
    edges = np.array([2.0**400, 2.0**-400])
    edges = np.concatenate([edges, np.nextafter(edges, np.inf), np.nextafter(edges, 0.0)])
    special = np.concatenate([special, edges, -edges])
    pool = np.concatenate([special,
                           rng.standard_normal(4000) * 10.0**rng.integers(-310, 309, 4000)])
    ends = rng.choice(pool, (4, 200_000))
    a_lo, a_hi = np.minimum(ends[0], ends[1]), np.maximum(ends[0], ends[1])
    b_lo, b_hi = np.minimum(ends[2], ends[3]), np.maximum(ends[2], ends[3])
    out = [np.empty(a_lo.size) for _ in range(4)]
    with np.errstate(all="ignore"):
        tape_module._tape.kernel("mul", out[0], out[1], a_lo, a_hi, b_lo, b_hi)
        tape_module._tape.kernel("mul_sided", out[2], out[3], a_lo, a_hi, b_lo, b_hi)
    np.testing.assert_array_equal(out[2], out[0])
    np.testing.assert_array_equal(out[3], out[1])
    assert ((a_lo >= 0) | (a_hi < 0) | (b_lo >= 0) | (b_hi < 0)).mean() > 0.5


# --- sin cos exp log atan2: close to numpy, and enclosing the exact values -----------------------
def exact(name, obj, p, hessian=True):
    """(S(p), g(p), H(p)) of the objective at the point p, in mpmath (50 digits; the
    derivatives by mpmath.diff); H(p) is None unless ``hessian``. Each second derivative
    is taken once: H is symmetric, and the entries (i, j) and (j, i) add the same terms."""
    form = FORMS[name]
    y = [mpmath.mpf(v) for v in obj.y]
    n = len(p)
    with mpmath.workdps(50):
        p = [mpmath.mpf(float(v)) for v in p]
        S, g = mpmath.mpf(0), [mpmath.mpf(0)] * n
        H = [[mpmath.mpf(0)] * n for _ in range(n)]
        for t_float, yk in zip(T, y):
            tk = mpmath.mpf(float(t_float))

            def f(*q, tk=tk):
                return form(MP_OPS, tk, *q)
            r = yk - f(*p)
            d = [mpmath.diff(f, p, tuple(int(i == j) for i in range(n))) for j in range(n)]
            S += r * r
            for i in range(n):
                g[i] -= r * d[i]
            for i in range(n if hessian else 0):
                for j in range(i, n):
                    order = tuple(int(i == m) + int(j == m) for m in range(n))
                    term = d[i] * d[j] - r * mpmath.diff(f, p, order)
                    H[i][j] += term
                    if j != i:
                        H[j][i] += term
    return S, g, H if hessian else None


def holds(interval, value, b) -> bool:
    return mpmath.mpf(float(interval.lo[b])) <= value <= mpmath.mpf(float(interval.hi[b]))


@given(seed=st.integers(0, 2**32 - 1), width=st.sampled_from([1e-1, 1e-4]))
@settings(max_examples=8, deadline=None)
def test_c_hessian_encloses_the_exact_one_at_points_of_the_box(seed, width):
    for name in ("trig", "arith"):
        obj = objective(name, seed % 5)
        lo, hi, c = boxes(seed, 2, width)
        ok, s_c, g_c, H = both(obj, lo, hi, c)[0]
        assert ok.all()
        rng = np.random.default_rng(seed)
        for b in range(lo.shape[0]):
            S, g, _ = exact(name, obj, c[b], hessian=False)
            assert holds(s_c, S, b)
            assert all(holds(g_c[i], g[i], b) for i in range(3))
            for p in (lo[b], hi[b], rng.uniform(lo[b], hi[b])):
                _, _, Hp = exact(name, obj, p)
                for i in range(3):
                    for j in range(3):
                        assert holds(H[i][j], Hp[i][j], b), (name, b, i, j, p)


@given(seed=st.integers(0, 2**32 - 1), width=st.sampled_from([1e-1, 1e-3, 1e-7]))
@settings(max_examples=30, deadline=None)
def test_c_hessian_with_trig_holds_the_numpy_midpoints(seed, width):
    """Where C's and numpy's sin, cos, exp, log, atan2 may differ by an ulp: each C entry
    holds the midpoint of the numpy one, and is as wide within a relative 1e-9."""
    ok_c, parts_c, parts_n = both_paths("trig", seed, width)
    for x, y in zip(parts_c, parts_n):
        mid = 0.5 * y.lo[ok_c] + 0.5 * y.hi[ok_c]
        assert ((x.lo[ok_c] <= mid) & (mid <= x.hi[ok_c])).all()
        scale = np.abs(y.lo[ok_c]) + np.abs(y.hi[ok_c])
        np.testing.assert_array_less(np.abs((x.hi - x.lo)[ok_c] - (y.hi - y.lo)[ok_c]),
                                     1e-9 * scale + 1e-300)


# --- twice differentiable: the same flags as expr/hessian.py -----------------------------------
@given(seed=st.integers(0, 2**32 - 1), width=st.sampled_from([0.5, 0.1, 1e-3]))
@settings(max_examples=40, deadline=None)
def test_ok_flags_are_twice_differentiable_s(seed, width):
    obj = objective("kinks", seed % 5)
    rng = np.random.default_rng(seed)
    lo, hi, c = boxes(seed, 30, width)
    at_kink = rng.random((30, 3)) < 0.3     # some boxes put a kink (1 or 0.5 + ...) inside
    lo = np.where(at_kink, np.minimum(lo, 0.99), lo)
    hi = np.where(at_kink, np.maximum(hi, 1.01), hi)
    (ok_c, _, _, _), (ok_n, _, _, _) = both(obj, lo, hi, np.clip(0.5 * (lo + hi), lo, hi))
    np.testing.assert_array_equal(ok_c, ok_n)


def test_kink_boxes_give_both_flags():
    obj = objective("kinks")
    lo, hi, c = boxes(11, 200, 0.2)
    ok = obj.second_order_c(lo, hi, c)[0]
    assert 0 < ok.sum() < ok.size


@pytest.mark.parametrize("expr", ["sqrt", "abs", "div", "log"])
def test_a_data_column_at_a_kink_fails_every_box_on_both_paths(expr):
    """twice_differentiable checks the box-independent nodes too (sqrt of a data column
    at 0): the C path's flags are those of the numpy path (_static_smooth)."""
    def f(t, a, b):
        kink = {"sqrt": lambda: sqrt(t), "abs": lambda: abs(t), "div": lambda: 1 / t,
                "log": lambda: log(t)}[expr]()
        return a * kink + b * t
    m = model(inputs=["t"], params=["a", "b"])(f)
    t = np.linspace(0.0, 2.0, 5)
    obj = _Objective(m, Data({"t": t}, y=np.ones(5)))
    assert obj.tape is not None and not obj.static_smooth
    lo, hi = np.array([[1.0, 1.0]]), np.array([[1.1, 1.1]])
    (ok_c, _, _, _), (ok_n, _, _, _) = both(obj, lo, hi, 0.5 * (lo + hi))
    assert not ok_c.any() and not ok_n.any()


def test_a_model_the_tape_does_not_compile_keeps_the_numpy_step():
    @model(inputs=["t"], params=["a"])
    def tangent(t, a):
        return tan(a * t)
    t = np.linspace(0.1, 1.0, 6)
    obj = _Objective(tangent, Data({"t": t}, y=np.tan(0.7 * t)))
    assert obj.tape is None and obj.second_order
    _, _, alive, unique, _ = _krawczyk(obj, np.array([[0.69]]), np.array([[0.71]]))
    assert alive.all() and unique.all()


# --- global_lsq on both paths: enclosures of the brute-force minima ----------------------------
@model(inputs=["t"], params=["a", "b"])
def damped(t, a, b):
    return a * exp(-b * t) * cos(3 * t) + sqrt(a * t + 1) / (b + 2)


@model(inputs=["t"], params=["a", "b"])
def two_minima(t, a, b):
    return sqr(a) * t + abs(b - 0.3) * sqr(t) + atan2(b, 1 + t)


@pytest.mark.parametrize("m, truth, box", [
    (damped, (1.5, 0.8), {"a": (0.5, 3.0), "b": (0.1, 2.0)}),
    (two_minima, (0.8, 0.9), {"a": (-1.5, 1.5), "b": (0.4, 2.0)}),
])
def test_global_lsq_on_both_paths_encloses_the_brute_force_minimum(m, truth, box,
                                                                    monkeypatch):
    t = np.linspace(0.0, 2.0, 12)
    y = np.asarray(m.func(t=t, a=truth[0], b=truth[1]), dtype=float)
    data = Data({"t": t}, y=y + np.random.default_rng(5).normal(0, 0.02, t.size))
    p, s = brute_force(m, data, box)
    c_res = global_lsq(m, data, box)
    monkeypatch.setattr(_Objective, "second_order_c", _Objective.second_order_numpy)
    n_res = global_lsq(m, data, box)
    for res in (c_res, n_res):
        assert res.status == "complete", res
        lo, hi = float(res.minimum.lo), float(res.minimum.hi)
        assert lo <= s and s <= hi * (1 + 1e-9), (s, res)
        assert math.isclose(lo, float(c_res.minimum.lo), rel_tol=1e-9)


# --- threads: each box's bounds and Hessian are its own ---------------------------------------
@pytest.mark.parametrize("family", sorted(FORMS))
def test_threads_give_the_bits_of_one_thread(family):
    """lsq_bounds and lsq_hessian over 3000 boxes (enough work for several threads, up to 7)
    give the same bits with 1, 2, 3 and 7 threads, NaNs and infinities included."""
    obj = objective(family)
    lo, hi, c = boxes(11, 3000, 1e-2)
    y_lo, y_hi = obj.y_iv.lo.ravel(), obj.y_iv.hi.ravel()
    runs = [(obj.tape.lsq_bounds(lo, hi, y_lo, y_hi, threads),
             obj.tape.lsq_hessian(lo, hi, c, y_lo, y_hi, threads)) for threads in (1, 2, 3, 7)]
    for bounds, second in runs[1:]:
        for got, want in ((bounds, runs[0][0]), (second, runs[0][1])):
            assert got.keys() == want.keys()
            for key in want:
                np.testing.assert_array_equal(got[key], want[key], err_msg=key)


def test_global_lsq_is_the_same_search_with_threads():
    """global_lsq(threads=3) takes the steps of threads=1 on the 4-parameter slider-crank
    calibration (N = 400: a batch of more than about 25 boxes is shared among threads):
    the same minimiser boxes, enclosure, best point and counters."""
    from boundfit.models.slider_crank import slider_position_offset as f
    theta = np.linspace(0, 2 * np.pi, 400, endpoint=False)
    y = f(theta=theta, L1=50.0, L2=150.0, e=1.5, theta0=0.01) \
        + np.random.default_rng(0).uniform(0, 0.5, theta.size)
    data = Data({"theta": theta}, y=y)
    box = {"L1": (0, 100), "L2": (0, 300), "e": (-10, 10), "theta0": (-math.pi, math.pi)}
    one, three = (global_lsq(f, data, box, threads=k) for k in (1, 3))
    assert one.status == three.status == "complete" and one.n_boxes > 100
    np.testing.assert_array_equal(one.minimizers, three.minimizers)
    assert (float(one.minimum.lo), float(one.minimum.hi)) == \
        (float(three.minimum.lo), float(three.minimum.hi))
    assert np.array_equal(one.x, three.x) and one.fun == three.fun
    assert (one.n_boxes, one.n_iter, one.n_local) == (three.n_boxes, three.n_iter, three.n_local)
    with pytest.raises(ValueError, match="threads"):
        global_lsq(f, data, box, threads=0)
