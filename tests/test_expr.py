"""boundfit.expr: tracing into a hash-consed graph, clear errors, point / natural / centred /
combined evaluation, forward-mode AD and the vectorized ``eval_boxes``.

Every formula is written once, as a function of a namespace ``F`` of elementary functions,
and evaluated three ways: traced by ``@model`` (namespace BF), in plain numpy (NP) and in
50-digit mpmath (MP, the oracle). Containment is checked against the mpmath value with exact
mpf comparisons (a slack of 1e-40 relative, far below any float rounding), never against a
rounded float.
"""

from __future__ import annotations

import math
from fractions import Fraction
from types import SimpleNamespace

import mpmath
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from mpmath import mpf

import boundfit as bf
from boundfit import (TracingError, atan, cos, exp, interval as iv, log, model, pown, sin, sqr,
                      sqrt, tan)
from boundfit.expr import Graph, Symbol

# --- three namespaces for one formula ---------------------------------------------------

BF = SimpleNamespace(sqrt=bf.sqrt, exp=bf.exp, log=bf.log, sin=bf.sin, cos=bf.cos, tan=bf.tan,
                     atan=bf.atan, sqr=bf.sqr, pown=bf.pown)
NP = SimpleNamespace(sqrt=np.sqrt, exp=np.exp, log=np.log, sin=np.sin, cos=np.cos, tan=np.tan,
                     atan=np.arctan, sqr=np.square, pown=lambda x, n: np.power(x, float(n)))
MP = SimpleNamespace(sqrt=mpmath.sqrt, exp=mpmath.exp, log=mpmath.log, sin=mpmath.sin,
                     cos=mpmath.cos, tan=mpmath.tan, atan=mpmath.atan, sqr=lambda x: x * x,
                     pown=lambda x, n: x ** n)

DPS = 50
SLACK = mpf("1e-40")


def slider_f(F, theta, L1, L2):
    """Piston position of a slider-crank (crank L1, rod L2)."""
    return L1 * F.cos(theta) + F.sqrt(L2**2 - (L1 * F.sin(theta))**2)


def every_f(F, x, a, b, c):
    """Every primitive: exp log sin cos tan atan sqrt abs pown(<0) pow(param exponent) div."""
    return (F.exp(a * x) * F.log(b + x * x)
            + F.sin(a * b) / F.cos(c * x)
            + F.tan(0.5 * c + 0.1)
            + F.atan(a - c) * F.sqrt(b * x + 2)
            + abs(a - 1.5 * b)
            + F.pown(b + x, -3)
            + (b + 1) ** c
            + x ** a / (c + 3)
            - a / (b * c))


@model(inputs=["theta"], params=["L1", "L2"])
def x_c(theta, L1, L2):
    return slider_f(BF, theta, L1, L2)


@model(inputs=["x"], params=["a", "b", "c"])
def every(x, a, b, c):
    return every_f(BF, x, a, b, c)


#: boxes of every's parameters where all of it is defined and smooth (a < 1.5 b)
EVERY_BOX = np.array([[0.2, 0.8], [1.0, 2.0], [0.1, 0.5]])
EVERY_X = (0.5, 1.5)
SLIDER_BOX = np.array([[1.5, 2.5], [5.0, 7.0]])


def oracle(formula, *arrays):
    """The exact real value (to 50 digits) of formula at float points, broadcast."""
    arrs = np.broadcast_arrays(*[np.asarray(a, dtype=float) for a in arrays])
    out = np.empty(arrs[0].shape, dtype=object)
    with mpmath.workdps(DPS):
        for idx in np.ndindex(out.shape):
            out[idx] = formula(MP, *[mpf(float(a[idx])) for a in arrs])
    return out


def assert_contains(enc: iv.IntervalArray, exact: np.ndarray, what: str = ""):
    """Every exact value lies in its interval (enc broadcast to exact's shape)."""
    lo = np.broadcast_to(enc.lo, exact.shape)
    hi = np.broadcast_to(enc.hi, exact.shape)
    bad = []
    with mpmath.workdps(DPS):
        for idx in np.ndindex(exact.shape):
            v = exact[idx]
            tol = SLACK * (1 + abs(v))
            if not (mpf(float(lo[idx])) - tol <= v <= mpf(float(hi[idx])) + tol):
                bad.append((idx, mpmath.nstr(v, 20), float(lo[idx]), float(hi[idx])))
    assert not bad, f"{what}: {len(bad)} values outside their enclosure, e.g. {bad[:3]}"


def random_boxes(rng, bounds, B, min_frac=0.0, max_frac=0.5):
    """B random sub-boxes of bounds ((n, 2) array) as (B, n, 2) floats."""
    lo, hi = bounds[:, 0], bounds[:, 1]
    span = hi - lo
    width = span * rng.uniform(min_frac, max_frac, size=(B, len(lo)))
    start = lo + (span - width) * rng.uniform(size=(B, len(lo)))
    return np.stack([start, start + width], axis=-1)


def points_in(boxes, S, rng):
    """(B, S, n) points in each of B boxes ((B, n, 2)): the two extreme corners, then random."""
    lo, hi = boxes[..., 0][:, None, :], boxes[..., 1][:, None, :]
    u = rng.uniform(size=(boxes.shape[0], S, boxes.shape[1]))
    u[:, 0, :], u[:, 1, :] = 0.0, 1.0
    return np.where(u == 1.0, hi, lo + (hi - lo) * u)


# --- 1. tracing ------------------------------------------------------------------------

def ops(m):
    return [n.op for n in m.graph.nodes]


def test_slider_crank_graph_shares_subexpressions():
    g = x_c.graph
    assert len(g.nodes) == 12
    assert ops(x_c).count("sin") == 1 and ops(x_c).count("cos") == 1
    uses = g.uses()
    by_name = {n.attr: i for i, n in enumerate(g.nodes) if n.op in ("input", "param")}
    assert uses[by_name["theta"]] == 2          # under sin and cos
    assert uses[by_name["L1"]] == 2             # L1*cos, L1*sin
    assert uses[by_name["L2"]] == 1
    assert g.outputs == [len(g.nodes) - 1] and uses[g.outputs[0]] == 0
    assert sorted(n.op for n in g.nodes).count("sqr") == 2   # L2**2 and (L1 sin)**2
    assert x_c.text == "((L1 * cos(theta)) + sqrt((sqr(L2) - sqr((L1 * sin(theta))))))"
    assert "nodes=12" in repr(x_c) and "inputs=['theta']" in repr(x_c)


def test_repeated_subexpression_is_one_node():
    @model(inputs=["t"], params=["a", "b"])
    def f(t, a, b):
        return a * sin(t) + b * sin(t) + (a * sin(t)) / (a * sin(t) + 1)

    g = f.graph
    assert ops(f).count("sin") == 1
    sin_id = ops(f).index("sin")
    mul_ids = [i for i, n in enumerate(g.nodes) if n.op == "mul" and n.args == (1, sin_id)]
    assert len(mul_ids) == 1                     # a*sin(t) written three times: one node
    assert g.uses()[sin_id] == 2                 # a*sin(t) and b*sin(t)
    assert g.uses()[mul_ids[0]] == 3

    # the same slider formula traced twice inside one model: 12 nodes + one sub node
    @model(inputs=["theta"], params=["L1", "L2"])
    def twice(theta, L1, L2):
        return slider_f(BF, theta, L1, L2) - slider_f(BF, theta, L1, L2)

    assert len(twice.graph.nodes) == 13
    last = twice.graph.nodes[-1]
    assert last.op == "sub" and last.args[0] == last.args[1]   # x - x is not rewritten
    # ... and its enclosure keeps the dependency (x - x over an interval is not 0)
    e = twice(0.3, iv.interval(1.9, 2.1), 6.0)
    assert e.lo < 0 < e.hi


@pytest.mark.parametrize("square", [
    lambda x: x * x, lambda x: x**2, lambda x: x**2.0, lambda x: np.square(x),
    lambda x: np.power(x, 2), lambda x: sqr(x), lambda x: pown(x, 2),
], ids=["x*x", "x**2", "x**2.0", "np.square", "np.power", "sqr", "pown"])
def test_squares_become_sqr(square):
    @model(params=["x"])
    def f(x):
        return square(x)

    assert ops(f) == ["param", "sqr"]
    for form in ("natural", "centred", "combined"):
        e = f.enclose(x=iv.interval(-1, 1), form=form)
        if form == "natural":
            assert iv.equal(e, iv.interval(0, 1))
        else:
            assert iv.subset(iv.interval(0, 1), e)
    assert iv.equal(f(iv.interval(-1, 1)), iv.interval(0, 1))
    assert iv.equal(f(iv.interval(-3, 2)), iv.interval(0, 9))

    # a product of two different symbols over the same box is not a square
    @model(params=["x", "y"])
    def g(x, y):
        return x * y

    assert iv.equal(g(iv.interval(-1, 1), iv.interval(-1, 1)), iv.interval(-1, 1))


@pytest.mark.parametrize("body", [
    lambda x: x + 0, lambda x: 0 + x, lambda x: x - 0, lambda x: x * 1, lambda x: 1 * x,
    lambda x: x / 1, lambda x: x**1, lambda x: +x, lambda x: pown(x, 1),
], ids=["x+0", "0+x", "x-0", "x*1", "1*x", "x/1", "x**1", "+x", "pown1"])
def test_identity_rewrites(body):
    @model(params=["x"])
    def f(x):
        return body(x)

    assert f.graph.outputs == [0]                       # the output is the leaf x itself
    assert all(op in ("param", "const") for op in ops(f))
    assert iv.equal(f(iv.interval(-1, 2)), iv.interval(-1, 2))


def test_constant_folding_is_rigorous():
    g = Graph()
    tenth = Symbol(g, g.constant(0.1))
    three_tenths = tenth * 3
    node = three_tenths.node
    assert node.op == "const"
    lo, hi = Fraction(float(node.attr.lo)), Fraction(float(node.attr.hi))
    assert lo < hi                                        # the product is not a double
    assert lo <= Fraction(0.1) * 3 <= hi                  # the exact product of the double
    assert lo <= Fraction(3, 10) <= hi                    # and the real 0.3
    assert 0.1 * 3 == 0.30000000000000004 and Fraction(0.1 * 3) > Fraction(3, 10)

    root = bf.sqrt(Symbol(g, g.constant(2)))
    assert root.node.op == "const"
    with mpmath.workdps(DPS):
        assert mpf(float(root.node.attr.lo)) < mpmath.sqrt(2) < mpf(float(root.node.attr.hi))
    # a chain of folds stays rigorous: (0.1 * 3) - 0.3 with the doubles 0.1 and 0.3
    diff = three_tenths - 0.3
    assert diff.node.op == "const"
    assert Fraction(float(diff.node.attr.lo)) <= Fraction(0.1) * 3 - Fraction(0.3) \
        <= Fraction(float(diff.node.attr.hi))
    # equal constants are one node
    assert g.constant(0.1) == tenth.id


def test_constants_in_a_model_are_intervals_in_interval_mode():
    @model(params=["p"])
    def f(p):
        return p * 0.1 + 0.3

    consts = [n.attr for n in f.graph.nodes if n.op == "const"]
    assert len(consts) == 2 and all(bool(c.is_point) for c in consts)
    e = f(iv.interval(1.0))
    # exact value of 1 * 0.1 + 0.3 (as doubles) lies in the enclosure
    exact = Fraction(0.1) + Fraction(0.3)
    assert Fraction(float(e.lo)) <= exact <= Fraction(float(e.hi))
    assert float(f(1.0)) == 0.1 + 0.3


def test_numpy_ufuncs_on_symbols():
    def with_numpy(x, p):
        return (np.sin(p) * np.cos(x) + np.sqrt(p) - np.exp(-x) + np.log(p) * np.tan(x)
                + np.arctan(x * p) + np.abs(x - p) + np.square(x) + np.power(p, 1.5)
                + np.divide(x, p) + np.multiply(p, 2) - np.subtract(x, 1) + np.negative(p)
                + np.add(x, p))

    def with_boundfit(x, p):
        return (sin(p) * cos(x) + sqrt(p) - exp(-x) + log(p) * tan(x)
                + atan(x * p) + abs(x - p) + sqr(x) + p**1.5
                + x / p + p * 2 - (x - 1) + (-p) + (x + p))

    m1 = model(inputs=["x"], params=["p"])(with_numpy)
    m2 = model(inputs=["x"], params=["p"])(with_boundfit)
    assert m1.text == m2.text
    assert sorted(ops(m1)) == sorted(ops(m2))
    for op in ("sin", "cos", "sqrt", "exp", "log", "tan", "atan", "abs", "sqr", "pow", "div"):
        assert op in ops(m1)
    x = np.linspace(0.1, 1.2, 7)
    np.testing.assert_array_equal(m1(x, 0.7), m2(x, 0.7))
    np.testing.assert_allclose(m1(x, 0.7), with_numpy(x, 0.7), rtol=1e-14)
    assert iv.equal(m1(x, iv.interval(0.6, 0.8)), m2(x, iv.interval(0.6, 0.8))).all()


def test_vector_model_traces_tuple_and_list():
    @model(inputs=["t"], params=["r", "w"])
    def circle(t, r, w):
        return r * cos(w * t), r * sin(w * t)

    @model(inputs=["t"], params=["r", "w"])
    def circle_list(t, r, w):
        return [r * cos(w * t), r * sin(w * t)]

    for m in (circle, circle_list):
        assert m.is_vector and m.n_outputs == 2
        assert ops(m).count("mul") == 3          # w*t is shared by both outputs
        x, y = m(np.array([0.0, 1.0]), 2.0, 0.5)
        np.testing.assert_allclose(x, 2 * np.cos(0.5 * np.array([0.0, 1.0])), rtol=1e-15)
        np.testing.assert_allclose(y, 2 * np.sin(0.5 * np.array([0.0, 1.0])), rtol=1e-15)


# --- 2. clear errors --------------------------------------------------------------------

def _branch(x, p):
    if p:
        return p
    return x


def _equal_branch(x, p):
    if p == 0:                  # Python `==` on a symbol must not silently be False
        return x
    return p * x


def _not_equal_branch(x, p):
    if p != 0:
        return p * x
    return x


@pytest.mark.parametrize("body, match", [
    (_branch, "branch on a symbol"),
    (lambda x, p: p and x, "branch on a symbol"),
    (lambda x, p: x if p > 1 else p, "comparisons"),
    (lambda x, p: p <= x, "comparisons"),
    (lambda x, p: max(x, p), "comparisons|min/max"),
    (lambda x, p: min(x, p), "comparisons|min/max"),
    (lambda x, p: math.sin(p), r"math\.sin|math module"),
    (lambda x, p: math.exp(p) * x, r"math module"),
    (lambda x, p: float(p), "no float value"),
    (lambda x, p: np.arcsinh(p), r"numpy\.arcsinh is not supported"),
    (lambda x, p: np.maximum(p, x), r"numpy\.maximum is not supported"),
    (lambda x, p: np.sum(p * x), r"numpy\.sum is not supported"),
    (lambda x, p: np.sin(p, dtype=float),
     r"numpy\.sin in a model takes no keyword arguments \(got dtype\)"),
    (lambda x, p: p + "1", r"real numbers, not str"),
    (lambda x, p: p * np.array([1.0, 2.0]), r"ndarray|array"),
    (lambda x, p: p + float("nan"), "finite"),
    (lambda x, p: p * True, "real numbers, not bool"),
    (lambda x, p: None, "must return an expression"),
    (lambda x, p: (p, "y"), "must return an expression"),
    (_equal_branch, "compar"),
    (_not_equal_branch, "compar"),
], ids=["if", "and", "gt", "le", "max", "min", "math.sin", "math.exp", "float", "arcsinh",
        "np.maximum", "np.sum", "ufunc-kwargs", "str", "ndarray", "nan", "bool",
        "None", "tuple-str", "eq", "ne"])
def test_untraceable_constructs(body, match):
    with pytest.raises(TracingError, match=match) as info:
        model(inputs=["x"], params=["p"])(body)
    assert "cannot trace model" in str(info.value) or "must return" in str(info.value)
    assert isinstance(info.value, TypeError)       # TracingError is a TypeError


def test_tracing_error_names_the_model():
    def kinematics(theta, L1):
        return math.cos(theta) * L1

    with pytest.raises(TracingError, match="cannot trace model 'kinematics'.*math"):
        model(inputs=["theta"], params=["L1"])(kinematics)


def test_symbols_of_two_models_cannot_mix():
    saved = {}

    @model(params=["p"])
    def first(p):
        saved["p"] = p
        return p

    with pytest.raises(TracingError, match="two different models"):
        @model(params=["q"])
        def second(q):
            return q + saved["p"]


@pytest.mark.parametrize("inputs, params, func, exc, match", [
    (["x"], ["p"], lambda x, q: q, ValueError, "must take exactly the inputs and params"),
    (["x"], ["p"], lambda x, p, q: p, ValueError, "must take exactly the inputs and params"),
    (["x"], ["p"], lambda x: x, ValueError, "must take exactly the inputs and params"),
    (["x"], ["p"], lambda *args: args[0], ValueError, "must take exactly"),
    (["x"], ["x"], lambda x: x, ValueError, "duplicated names"),
    (["x", "x"], ["p"], lambda x, p: p, ValueError, "duplicated names"),
    (["x"], [], lambda x: x, ValueError, "at least one parameter"),
])
def test_bad_model_definitions(inputs, params, func, exc, match):
    with pytest.raises(exc, match=match):
        model(inputs=inputs, params=params)(func)


def test_bare_decorator_is_rejected():
    with pytest.raises(TypeError, match=r"@model\(inputs=\[\.\.\.\], params=\[\.\.\.\]\)"):
        @model
        def f(x, p):
            return x * p


def test_signature_order_may_differ_from_declaration():
    @model(inputs=["x"], params=["a", "b"])
    def f(b, x, a):                 # traced by name; called in the order inputs, params
        return a * x - b

    assert float(f(2.0, 3.0, 1.0)) == 5.0
    assert float(f(x=2.0, b=1.0, a=3.0)) == 5.0


@pytest.mark.parametrize("args, kwargs, exc, match", [
    ((0.1,), {}, TypeError, r"missing 'L1', 'L2'"),
    ((), {"L1": 2.0, "L2": 6.0}, TypeError, r"missing 'theta'"),
    ((0.1, 2.0, 6.0, 1.0), {}, TypeError, r"takes 3 arguments \(theta, L1, L2\), got 4"),
    ((0.1, 2.0, 6.0), {"L3": 1.0}, TypeError, r"unknown argument 'L3'"),
    ((0.1, 2.0), {"L1": 2.0, "L2": 6.0}, TypeError, r"got 'L1' twice"),
    ((0.1, "2", 6.0), {}, TypeError, r"L1 must be real numbers"),
    ((0.1, None, 6.0), {}, TypeError, r"L1 must be real numbers"),
    ((0.1, 2.0, True), {}, TypeError, r"L2 must be real numbers"),
    ((0.1, 2.0, 1j), {}, TypeError, r"L2 must be real numbers"),
    ((["a"], 2.0, 6.0), {}, TypeError, r"theta must be real numbers"),
])
def test_bad_call_arguments(args, kwargs, exc, match):
    for call in (x_c, x_c.gradient, x_c.enclose):
        with pytest.raises(exc, match=match):
            call(*args, **kwargs)


def test_bad_form():
    with pytest.raises(ValueError, match="form must be one of natural, centred, combined"):
        x_c.enclose(0.1, iv.interval(1, 2), 6.0, form="mean-value")
    with pytest.raises(ValueError, match="form must be one of"):
        x_c.eval_boxes(SLIDER_BOX[None], {"theta": np.zeros(3)}, form="taylor")


# --- 3. point mode ----------------------------------------------------------------------

def test_point_mode_matches_numpy():
    rng = np.random.default_rng(1)
    theta = rng.uniform(-np.pi, np.pi, 50)
    L1, L2 = rng.uniform(1, 2, 50), rng.uniform(3, 6, 50)
    got = x_c(theta, L1, L2)
    assert isinstance(got, np.ndarray) and got.dtype == np.float64 and got.shape == (50,)
    np.testing.assert_allclose(got, slider_f(NP, theta, L1, L2), rtol=1e-15, atol=0)
    np.testing.assert_allclose(x_c(theta=theta, L2=L2, L1=L1), got, rtol=0, atol=0)
    assert float(x_c(theta=0.0, L1=2.0, L2=6.0)) == 8.0
    assert float(x_c(np.pi, 2, 6)) == pytest.approx(4.0, rel=1e-15)

    x = rng.uniform(*EVERY_X, 40)
    a, b, c = (rng.uniform(lo, hi, 40) for lo, hi in EVERY_BOX)
    np.testing.assert_allclose(every(x, a, b, c), every_f(NP, x, a, b, c), rtol=1e-14)


def test_point_mode_broadcasting():
    theta = np.linspace(0, 2 * np.pi, 7)              # (N,)
    L1 = np.array([[1.0], [1.5], [2.0]])              # (B, 1)
    L2 = np.array([[4.0], [5.0], [6.0]])
    out = x_c(theta, L1, L2)
    assert out.shape == (3, 7)
    np.testing.assert_allclose(out, slider_f(NP, theta, L1, L2), rtol=1e-15)
    for i in range(3):
        np.testing.assert_allclose(out[i], x_c(theta, L1[i, 0], L2[i, 0]), rtol=1e-15)
    value, jac = x_c.gradient(theta, L1, L2)
    assert value.shape == (3, 7) and jac.shape == (3, 7, 2)
    # scalar inputs: a 0-d value and a (n,) jacobian
    v0, j0 = x_c.gradient(0.0, 2.0, 6.0)
    assert np.shape(v0) == () and j0.shape == (2,)
    np.testing.assert_allclose(j0, [1.0, 1.0], rtol=1e-15)


# --- 4. natural interval mode ------------------------------------------------------------

def test_natural_slider_contains_points_in_boxes():
    rng = np.random.default_rng(2)
    boxes = random_boxes(rng, SLIDER_BOX, 12)
    theta = np.linspace(-3, 3, 9)
    enc = x_c.eval_boxes(boxes, {"theta": theta}, form="natural")       # (B, N)
    pts = points_in(boxes, 6, rng)                                       # (B, S, 2)
    exact = oracle(slider_f, theta[None, None, :], pts[..., 0, None], pts[..., 1, None])
    assert_contains(enc[:, None, :], exact, "slider natural")


def test_natural_errors_in_variables():
    """Inputs given as intervals: the enclosure holds for every input in its interval."""
    rng = np.random.default_rng(3)
    centre = np.linspace(-2.5, 2.5, 8)
    theta = iv.IntervalArray(centre - 0.05, centre + 0.05)
    box = (iv.interval(1.8, 2.2), iv.interval(5.5, 6.5))
    enc = x_c(theta, *box)
    assert isinstance(enc, iv.IntervalArray) and enc.shape == (8,)
    S = 30
    th = theta.lo + (theta.hi - theta.lo) * rng.uniform(size=(S, 1))
    th[0], th[1] = theta.lo, theta.hi
    L1 = rng.uniform(1.8, 2.2, size=(S, 1))
    L2 = rng.uniform(5.5, 6.5, size=(S, 1))
    assert_contains(enc, oracle(slider_f, th, L1, L2), "errors in variables")
    # the same through eval_boxes, with inputs as an IntervalArray
    enc_b = x_c.eval_boxes(np.array([[[1.8, 2.2], [5.5, 6.5]]]), {"theta": theta})
    assert enc_b.shape == (1, 8) and iv.equal(enc_b[0], enc).all()
    # point inputs inside the interval inputs give subsets
    assert iv.subset(x_c(centre, *box), enc).all()


def test_natural_every_primitive_contains_points():
    rng = np.random.default_rng(4)
    boxes = random_boxes(rng, EVERY_BOX, 10)
    x = np.linspace(*EVERY_X, 6)
    enc = every.eval_boxes(boxes, {"x": x})
    pts = points_in(boxes, 4, rng)
    exact = oracle(every_f, x[None, None, :], *(pts[..., j, None] for j in range(3)))
    assert_contains(enc[:, None, :], exact, "every natural")


def test_natural_equals_direct_interval_evaluation():
    theta = np.linspace(-3, 3, 11)
    L1, L2 = iv.interval(1.9, 2.1), iv.interval(5.0, 6.0)
    # (theta as point intervals: boundfit.cos of a float array is the plain numpy.cos)
    direct = slider_f(BF, iv.IntervalArray(theta), L1, L2)
    assert iv.equal(x_c(theta, L1, L2), direct).all()
    assert iv.equal(x_c(iv.IntervalArray(theta), L1, L2), direct).all()


@settings(max_examples=60, deadline=None)
@given(st.floats(-4, 4), st.floats(0, 2), st.floats(0.5, 3), st.floats(0, 1),
       st.floats(0, 1), st.floats(0, 1))
def test_natural_hypothesis(p_lo, p_w, x0, u, v, w):
    """A model with cancellation-prone structure: natural mode contains f at any point."""
    @model(inputs=["x"], params=["p"])
    def f(x, p):
        return atan(p * x) - p / (1 + sqr(p)) + exp(-sqr(p - x)) * cos(3 * p)

    def f_(F, x, p):
        return F.atan(p * x) - p / (1 + F.sqr(p)) + F.exp(-F.sqr(p - x)) * F.cos(3 * p)

    box = iv.interval(p_lo, p_lo + p_w)
    enc = f(x0, box)
    pts = np.array([p_lo, p_lo + p_w, p_lo + u * p_w, p_lo + v * p_w, p_lo + w * p_w])
    pts = np.clip(pts, p_lo, p_lo + p_w)
    assert_contains(enc, oracle(f_, x0, pts), "hypothesis natural")


# --- 5. gradients ----------------------------------------------------------------------

def mp_partials(formula, inputs, params):
    """The partial derivatives of formula w.r.t. params, by mpmath.diff at 50 digits."""
    with mpmath.workdps(DPS):
        xs = [mpf(float(v)) for v in inputs]
        ps = tuple(mpf(float(v)) for v in params)
        n = len(ps)
        return [mpmath.diff(lambda *q: formula(MP, *xs, *q), ps,
                            tuple(int(i == j) for i in range(n))) for j in range(n)]


def _check_point_gradient(m, formula, rng, sampler, count):
    for _ in range(count):
        xs, ps = sampler(rng)
        value, jac = m.gradient(*xs, *ps)
        with mpmath.workdps(DPS):
            exact_value = formula(MP, *[mpf(float(v)) for v in (*xs, *ps)])
        assert float(value) == pytest.approx(float(exact_value), rel=1e-13, abs=1e-13)
        exact = mp_partials(formula, xs, ps)
        assert jac.shape == (len(ps),)
        for j, d in enumerate(exact):
            assert jac[j] == pytest.approx(float(d), rel=1e-10, abs=1e-12), \
                f"d/d{m.params[j]} at {xs}, {ps}: {jac[j]} vs {mpmath.nstr(d, 17)}"


def test_point_gradient_slider_matches_mpmath():
    def sampler(rng):
        return ([rng.uniform(-np.pi, np.pi)], [rng.uniform(1, 2), rng.uniform(3, 6)])
    _check_point_gradient(x_c, slider_f, np.random.default_rng(5), sampler, 10)
    # closed form at one point
    th, L1, L2 = 0.7, 2.0, 6.0
    s = math.sqrt(L2**2 - (L1 * math.sin(th))**2)
    _, jac = x_c.gradient(th, L1, L2)
    np.testing.assert_allclose(jac, [math.cos(th) - L1 * math.sin(th)**2 / s, L2 / s],
                               rtol=1e-14)


def test_point_gradient_every_primitive_matches_mpmath():
    def sampler(rng):
        return ([rng.uniform(*EVERY_X)], [rng.uniform(lo, hi) for lo, hi in EVERY_BOX])
    _check_point_gradient(every, every_f, np.random.default_rng(6), sampler, 8)


@pytest.mark.parametrize("name, func, formula", [
    ("abs_neg", lambda x, p: abs(p - x), lambda F, x, p: abs(p - x)),
    ("pown-2", lambda x, p: pown(p, -2) * x, lambda F, x, p: F.pown(p, -2) * x),
    ("pown-1", lambda x, p: p**-1 + x, lambda F, x, p: F.pown(p, -1) + x),
    ("pown3neg", lambda x, p: pown(p - x, 3), lambda F, x, p: F.pown(p - x, 3)),
    ("pow_base", lambda x, p: x ** p, lambda F, x, p: x ** p),
    ("const_base", lambda x, p: 2.0 ** (p * x), lambda F, x, p: 2.0 ** (p * x)),
    ("pow_half", lambda x, p: (p + x) ** 0.5, lambda F, x, p: (p + x) ** 0.5),
    ("div", lambda x, p: x / p - p / x, lambda F, x, p: x / p - p / x),
    ("tan", lambda x, p: tan(p * x), lambda F, x, p: F.tan(p * x)),
    ("log", lambda x, p: log(p * x), lambda F, x, p: F.log(p * x)),
])
def test_point_gradient_single_primitives(name, func, formula):
    m = model(inputs=["x"], params=["p"])(func)
    rng = np.random.default_rng(7)
    for _ in range(5):
        x, p = rng.uniform(0.3, 1.2), rng.uniform(0.3, 1.2)
        if name == "abs_neg" and abs(p - x) < 1e-3:
            continue
        _, jac = m.gradient(x, p)
        exact = mp_partials(formula, [x], [p])[0]
        assert jac[0] == pytest.approx(float(exact), rel=1e-11, abs=1e-12), name


def test_point_gradient_of_pown_for_negative_base():
    @model(inputs=["x"], params=["p"])
    def f(x, p):
        return pown(p, -3) + pown(p, 3) * x

    p = np.array([-2.0, -0.5, 0.5, 2.0])
    _, jac = f.gradient(1.5, p)
    np.testing.assert_allclose(jac[..., 0], -3 * p**-4 + 3 * p**2 * 1.5, rtol=1e-14)
    e = f(1.5, iv.interval(-2.0, -1.0))
    assert_contains(e, oracle(lambda F, x, q: F.pown(q, -3) + F.pown(q, 3) * x,
                              1.5, np.linspace(-2, -1, 11)), "pown negative base")


def test_point_gradient_of_zeroth_power():
    """d/dp (p**0 * x + p) = 1 everywhere, also at p = 0 (not 0 * pown(0, -1) = NaN)."""
    @model(inputs=["x"], params=["p"])
    def f(x, p):
        return p**0 * x + p

    value, jac = f.gradient(2.0, np.array([0.0, 1.0]))
    np.testing.assert_array_equal(value, [2.0, 3.0])
    np.testing.assert_array_equal(jac[..., 0], [1.0, 1.0])


def _check_interval_jacobian(m, boxes, inputs, rng, S):
    """Interval jacobian over each box contains the point jacobian at points of the box."""
    n = boxes.shape[1]
    for box in boxes:
        ivbox = [iv.interval(lo, hi) for lo, hi in box]
        value, jac = m.gradient(*inputs, *ivbox)
        assert isinstance(jac, iv.IntervalArray)
        assert jac.shape == np.shape(inputs[0]) + (n,)
        nat = m(*inputs, *ivbox)
        assert iv.equal(value, nat).all()
        for _ in range(S):
            p = rng.uniform(box[:, 0], box[:, 1])
            v, j = m.gradient(*inputs, *p)
            assert jac.contains(j).all(), (box, p, j, jac)
            assert value.contains(v).all()


def test_interval_jacobian_contains_point_jacobians():
    rng = np.random.default_rng(8)
    theta = np.linspace(-3, 3, 13)
    _check_interval_jacobian(x_c, random_boxes(rng, SLIDER_BOX, 6), [theta], rng, 15)
    x = np.linspace(*EVERY_X, 5)
    _check_interval_jacobian(every, random_boxes(rng, EVERY_BOX, 6), [x], rng, 15)


def test_interval_jacobian_with_interval_inputs():
    rng = np.random.default_rng(9)
    theta = iv.IntervalArray(np.linspace(-3, 3, 7) - 0.1, np.linspace(-3, 3, 7) + 0.1)
    _, jac = x_c.gradient(theta, iv.interval(1.8, 2.2), iv.interval(5.0, 6.0))
    assert jac.shape == (7, 2)
    for _ in range(40):
        th = rng.uniform(theta.lo, theta.hi)
        _, j = x_c.gradient(th, rng.uniform(1.8, 2.2), rng.uniform(5.0, 6.0))
        assert jac.contains(j).all()


def test_jacobian_of_a_parameter_missing_from_an_output_is_zero():
    @model(inputs=["x"], params=["a", "b"])
    def f(x, a, b):
        return a * x, b + 0 * x

    (v1, v2), (j1, j2) = f.gradient(np.array([1.0, 2.0]), 3.0, 4.0)
    np.testing.assert_array_equal(j1, [[1.0, 0.0], [2.0, 0.0]])
    np.testing.assert_array_equal(j2, [[0.0, 1.0], [0.0, 1.0]])
    _, (k1, k2) = f.gradient(np.array([1.0, 2.0]), iv.interval(1, 2), iv.interval(3, 4))
    assert iv.equal(k1[:, 1], iv.IntervalArray([0.0, 0.0])).all()
    assert iv.equal(k1[:, 0], iv.IntervalArray([1.0, 2.0])).all()


# --- 6. centred and combined forms -----------------------------------------------------

def quad_f(F, x):
    return x**2 - 3 * (x - F.exp(x))


@model(params=["x"])
def quad(x):
    return quad_f(BF, x)


def _excess(form, r):
    e = quad.enclose(x=iv.interval(0.5 - r, 0.5 + r), form=form)
    with mpmath.workdps(DPS):
        lo, hi = quad_f(MP, mpf(0.5 - r)), quad_f(MP, mpf(0.5 + r))   # increasing there
        assert mpf(float(e.lo)) <= lo and hi <= mpf(float(e.hi))
        return (mpf(float(e.hi)) - mpf(float(e.lo))) - (hi - lo)


def test_centred_form_excess_shrinks_quadratically():
    radii = [0.2, 0.1, 0.05, 0.025, 0.0125]
    for form, low, high in (("centred", 3.0, 5.0), ("combined", 3.0, 5.0),
                            ("natural", 1.7, 2.3)):
        ex = [_excess(form, r) for r in radii]
        assert all(e > 0 for e in ex)
        ratios = [float(a / b) for a, b in zip(ex, ex[1:])]
        assert all(low < q < high for q in ratios), (form, ratios)
    # on small boxes the centred form beats the natural one
    assert _excess("centred", 0.0125) < _excess("natural", 0.0125) / 10


CENTRED_CASES = {
    "slider": (x_c, slider_f, SLIDER_BOX, [np.linspace(-3, 3, 7)]),
    "every": (every, every_f, EVERY_BOX, [np.linspace(*EVERY_X, 4)]),
    "quad": (quad, quad_f, np.array([[-2.0, 2.0]]), []),
}


@pytest.mark.parametrize("case", sorted(CENTRED_CASES))
@pytest.mark.parametrize("form", ["centred", "combined"])
def test_centred_and_combined_contain_true_range(case, form):
    m, formula, bounds, inputs = CENTRED_CASES[case]
    rng = np.random.default_rng(10)
    boxes = np.concatenate([random_boxes(rng, bounds, 4, 0.0, 0.05),
                            random_boxes(rng, bounds, 4, 0.3, 1.0)])
    if inputs:
        enc = m.eval_boxes(boxes, {m.inputs[0]: inputs[0]}, form=form)     # (B, N)
    else:
        enc = iv.stack([m.enclose(*[iv.interval(lo, hi) for lo, hi in b], form=form)
                        for b in boxes])[:, None]                          # (B, 1)
    pts = points_in(boxes, 40 if len(m.params) < 3 else 12, rng)          # (B, S, n)
    xs = [x[None, None, :] for x in inputs]
    exact = oracle(formula, *xs, *(pts[..., j, None] for j in range(pts.shape[-1])))
    assert_contains(enc[:, None, :], exact, f"{case} {form}")


def test_combined_is_intersection_of_natural_and_centred():
    rng = np.random.default_rng(11)
    boxes = random_boxes(rng, SLIDER_BOX, 10, 0.0, 1.0)
    theta = {"theta": np.linspace(-3, 3, 9)}
    nat = x_c.eval_boxes(boxes, theta, form="natural")
    cen = x_c.eval_boxes(boxes, theta, form="centred")
    com = x_c.eval_boxes(boxes, theta, form="combined")
    assert iv.equal(com, iv.intersect(nat, cen)).all()
    assert iv.subset(com, nat).all() and iv.subset(com, cen).all()
    assert (com.wid <= nat.wid).all() and (com.wid <= cen.wid).all()
    # the intersection is strictly tighter than the natural form somewhere
    assert (com.wid < nat.wid).any()


def test_centred_with_point_box_is_the_value():
    e = x_c.enclose(0.4, iv.interval(2.0), iv.interval(6.0), form="centred")
    with mpmath.workdps(DPS):
        v = slider_f(MP, mpf(0.4), mpf(2), mpf(6))
    assert_contains(e, np.array(v, dtype=object), "point box")
    assert float(e.wid) < 1e-14


# Boxes that reach outside the model's domain: the set-based interval semantics enclose the
# range over the part of the box where the model is defined (natural mode does), and
# "combined" is documented as "never worse than either" form. These fail in src (see report).

def test_centred_when_box_midpoint_is_outside_the_domain():
    @model(params=["p"])
    def root(p):
        return sqrt(p)

    box = iv.interval(-3.0, 1.0)                 # midpoint -1: sqrt undefined there
    assert iv.equal(root.enclose(p=box, form="natural"), iv.interval(0, 1))
    for form in ("centred", "combined"):
        e = root.enclose(p=box, form=form)
        assert iv.subset(iv.interval(0, 1), e), f"{form}: sqrt over [-3, 1] gave {e}"


def test_centred_when_box_midpoint_is_a_pole():
    @model(params=["p"])
    def recip(p):
        return 1 / p

    box = iv.interval(-1.0, 1.0)                 # 1/p takes every value |y| >= 1 here
    for form in ("centred", "combined"):
        e = recip.enclose(p=box, form=form)
        assert e.contains(np.array([-1.0, 1.0, 4.0, -1e6])).all(), f"{form}: {e}"


def test_centred_with_sqrt_at_zero():
    @model(inputs=["x"], params=["p"])
    def f(x, p):
        return sqrt(x * p)

    x = np.array([0.0, 1.0])                      # at x = 0 the value is 0 for every p
    assert iv.equal(f.enclose(x, iv.interval(1.0, 2.0), form="natural")[0], iv.interval(0.0))
    for form in ("centred", "combined"):
        e = f.enclose(x, iv.interval(1.0, 2.0), form=form)
        assert e.contains(np.array([0.0, 1.2])).all(), f"{form}: {e}"


@pytest.mark.parametrize("form", ["natural", "centred", "combined"])
def test_abs_of_an_empty_value_in_interval_mode(form):
    """A box where the model is nowhere defined is an empty enclosure, not a crash."""
    @model(inputs=["x"], params=["p"])
    def f(x, p):
        return abs(log(p * x))

    boxes = np.array([[[1.0, 2.0]], [[-2.0, -1.0]]])     # the second box: log undefined
    enc = f.eval_boxes(boxes, {"x": np.array([1.0, 3.0])}, form=form)
    assert enc.shape == (2, 2)
    assert enc.is_empty[1].all() and not enc.is_empty[0].any()


def test_interval_gradient_of_abs_where_undefined():
    @model(params=["p"])
    def f(p):
        return abs(sqrt(p))

    value, jac = f.gradient(iv.interval(-2.0, -1.0))
    assert bool(value.is_empty)
    assert bool(jac.is_empty.all())


# --- 7. eval_boxes ---------------------------------------------------------------------

@pytest.mark.parametrize("form", ["natural", "centred", "combined"])
def test_eval_boxes_equals_per_box_loop(form):
    rng = np.random.default_rng(12)
    boxes = random_boxes(rng, SLIDER_BOX, 7, 0.0, 1.0)
    theta = np.linspace(-3, 3, 11)
    out = x_c.eval_boxes(boxes, {"theta": theta}, form=form)
    assert isinstance(out, iv.IntervalArray) and out.shape == (7, 11)
    as_iv = iv.IntervalArray(boxes[..., 0], boxes[..., 1])
    out2 = x_c.eval_boxes(as_iv, {"theta": theta}, form=form)
    assert iv.equal(out, out2).all()
    for b in range(7):
        L1, L2 = iv.interval(*boxes[b, 0]), iv.interval(*boxes[b, 1])
        one = x_c(theta, L1, L2) if form == "natural" else \
            x_c.enclose(theta, L1, L2, form=form)
        assert iv.equal(out[b], one).all(), b
        assert iv.equal(out[b], x_c.enclose(theta=theta, L1=L1, L2=L2, form=form)).all()
    # the default form is natural
    if form == "natural":
        assert iv.equal(x_c.eval_boxes(boxes, {"theta": theta}), out).all()


def test_eval_boxes_vector_model():
    @model(inputs=["t"], params=["r", "w"])
    def circle(t, r, w):
        return r * cos(w * t), r * sin(w * t)

    rng = np.random.default_rng(13)
    boxes = random_boxes(rng, np.array([[1.0, 2.0], [0.5, 1.5]]), 5)
    t = np.linspace(0, 3, 8)
    for form in ("natural", "centred", "combined"):
        out = circle.eval_boxes(boxes, {"t": t}, form=form)
        assert isinstance(out, tuple) and len(out) == 2
        assert all(isinstance(o, iv.IntervalArray) and o.shape == (5, 8) for o in out)
        for b in range(5):
            r, w = iv.interval(*boxes[b, 0]), iv.interval(*boxes[b, 1])
            one = circle.enclose(t, r, w, form=form)
            assert all(iv.equal(o[b], e).all() for o, e in zip(out, one))
        pts = points_in(boxes, 10, rng)
        for k, comp in enumerate((lambda F, t, r, w: r * F.cos(w * t),
                                  lambda F, t, r, w: r * F.sin(w * t))):
            exact = oracle(comp, t[None, None, :], pts[..., 0, None], pts[..., 1, None])
            assert_contains(out[k][:, None, :], exact, f"circle[{k}] {form}")


@pytest.mark.parametrize("form", ["natural", "combined"])
def test_eval_boxes_output_independent_of_inputs_is_still_b_by_n(form):
    """The documented result is (B, N) for every output, also one that ignores the inputs."""
    @model(inputs=["x"], params=["a", "b"])
    def f(x, a, b):
        return a * x + b, a - b

    boxes = np.array([[[1.0, 2.0], [3.0, 4.0]]] * 3)
    out = f.eval_boxes(boxes, {"x": np.arange(5.0)}, form=form)
    assert [o.shape for o in out] == [(3, 5), (3, 5)]


def test_eval_boxes_interval_inputs_and_inputs_by_name():
    @model(inputs=["x", "y"], params=["p"])
    def f(x, y, p):
        return p * x - y

    boxes = np.array([[[1.0, 2.0]], [[-1.0, 0.0]]])
    x = iv.IntervalArray([0.0, 1.0, 2.0], [0.5, 1.5, 2.5])
    y = np.array([1.0, 2.0, 3.0])
    out = f.eval_boxes(boxes, {"y": y, "x": x})
    assert out.shape == (2, 3)
    expected = iv.IntervalArray([[-1.0, -1.0, -1.0], [-1.5, -3.5, -5.5]],
                                [[0.0, 1.0, 2.0], [-1.0, -2.0, -3.0]])
    assert iv.equal(out, expected).all()


@pytest.mark.parametrize("boxes, inputs, exc, match", [
    (np.zeros((3, 2)), {"theta": np.zeros(4)}, ValueError, r"\(B, n, 2\)"),
    (np.zeros((3, 2, 3)), {"theta": np.zeros(4)}, ValueError, r"\(B, n, 2\)"),
    (np.zeros((3, 3, 2)), {"theta": np.zeros(4)}, ValueError, r"shape \(B, 2\)"),
    (np.zeros((3, 1, 2)), {"theta": np.zeros(4)}, ValueError, r"shape \(B, 2\)"),
    (np.zeros((2, 2)), {"theta": np.zeros(4)}, ValueError, r"\(B, n, 2\)"),
    (iv.IntervalArray(np.zeros(3)), {"theta": np.zeros(4)}, ValueError, r"shape \(B, 2\)"),
    (iv.IntervalArray(np.zeros((3, 3))), {"theta": np.zeros(4)}, ValueError, r"\(B, 2\)"),
    (np.ones((3, 2, 2)), {"theta": np.zeros((4, 1))}, ValueError, "must be 1-d"),
    (np.ones((3, 2, 2)), {"theta": 0.5}, ValueError, "must be 1-d"),
    (np.ones((3, 2, 2)), {"theta": iv.IntervalArray(np.zeros((2, 2)))}, ValueError, "1-d"),
    (np.ones((3, 2, 2)), {"phi": np.zeros(4)}, TypeError, "unknown inputs"),
    (np.ones((3, 2, 2)), {}, TypeError, "missing inputs"),
    (np.ones((3, 2, 2)), {"theta": np.array(["a"])}, TypeError, "theta must be real"),
    (np.array([[[2.0, 1.0], [5.0, 6.0]]]), {"theta": np.zeros(4)}, ValueError, "lo > hi"),
])
def test_eval_boxes_rejects_bad_shapes(boxes, inputs, exc, match):
    with pytest.raises(exc, match=match):
        x_c.eval_boxes(boxes, inputs)
