"""Second derivatives (expr/hessian.py): every entry encloses the exact second partial at
every point of the box, checked with mpmath's numerical differentiation at 60 digits."""

from __future__ import annotations

import mpmath
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from boundfit import atan, cos, exp, interval as iv, log, model, pown, sin, sqr, sqrt, tan
from boundfit.expr.hessian import hessian, supports, twice_differentiable
from boundfit.expr.evaluate import evaluate
from strategies import examples

mpmath.mp.dps = 60


@model(inputs=["t"], params=["a", "b", "c"])
def mixed(t, a, b, c):
    return a * exp(-b * t) + sqrt(c + t) * sin(a * b) - log(1 + sqr(c)) / (b + 2) \
        + atan(a * c) + pown(b - t, 3) + tan(0.3 * c) * cos(b)


def _mp(t, a, b, c):
    return a * mpmath.exp(-b * t) + mpmath.sqrt(c + t) * mpmath.sin(a * b) \
        - mpmath.log(1 + c**2) / (b + 2) + mpmath.atan(a * c) + (b - t)**3 \
        + mpmath.tan(mpmath.mpf("0.3") * c) * mpmath.cos(b)


@examples(25)
@given(st.floats(0.2, 2.0), st.floats(0.1, 1.5), st.floats(0.5, 2.0), st.floats(0.0, 2.0),
       st.floats(1e-6, 0.2))
def test_hessian_encloses_mpmath_second_derivatives(a, b, c, t, width):
    lo = np.array([a, b, c])
    box = {p: iv.IntervalArray(np.array([[v]]), np.array([[v + width]]))
           for p, v in zip("abc", lo)}
    out = hessian(mixed.graph, dict(box, t=np.array([[t]])), ["a", "b", "c"])
    assert out is not None
    values, grads, hess = out
    rng = np.random.default_rng(int(a * 1e6) % 2**32)
    for _ in range(3):
        p = lo + width * rng.random(3)
        at = [mpmath.mpf(float(x)) for x in p]
        for i in range(3):
            for j in range(i, 3):
                order = [0, 0, 0]
                order[i] += 1
                order[j] += 1
                exact = mpmath.diff(lambda x, y, z: _mp(mpmath.mpf(t), x, y, z), at, order)
                h = hess[0].get((i, j))
                value = ((0.0, 0.0) if h is None
                         else (float(h.lo.ravel()[0]), float(h.hi.ravel()[0])))
                assert value[0] <= exact <= value[1], (i, j, value, exact)


def test_twice_differentiable_excludes_the_edges_of_domains():
    @model(inputs=[], params=["a"])
    def root(a):
        return sqrt(a) + abs(a - 1)
    box = {"a": iv.IntervalArray(np.array([[0.0]]), np.array([[0.5]]))}
    values = evaluate(root.graph, box, interval=True)
    assert not np.any(twice_differentiable(root.graph, values))
    box = {"a": iv.IntervalArray(np.array([[0.25]]), np.array([[0.5]]))}
    values = evaluate(root.graph, box, interval=True)
    assert np.all(twice_differentiable(root.graph, values))


def test_a_variable_exponent_is_not_covered():
    @model(inputs=[], params=["a", "b"])
    def power(a, b):
        return a ** b
    assert not supports(power.graph)
    assert hessian(power.graph, {"a": iv.IntervalArray(1.0, 2.0),
                                 "b": iv.IntervalArray(1.0, 2.0)}, ["a", "b"]) is None


@pytest.mark.parametrize("n", [-2, 1, 2, 5])
def test_pown_second_derivative(n):
    @model(inputs=[], params=["a"])
    def power(a):
        return pown(a, n)
    a = iv.IntervalArray(np.array([[1.5]]), np.array([[1.5]]))
    _, _, hess = hessian(power.graph, {"a": a}, ["a"])
    exact = n * (n - 1) * 1.5 ** (n - 2)
    h = hess[0].get((0, 0))
    lo, hi = (0.0, 0.0) if h is None else (float(h.lo.ravel()[0]), float(h.hi.ravel()[0]))
    assert lo <= exact <= hi and hi - lo <= 1e-14 * max(1.0, abs(exact))
