"""Adversarial review of session 22 (operation registry, atan2/sinh/cosh/tanh, the tape's
backward skip, the bisection/constraints split, the shared number rules).

Each test says in its docstring what it shows. The tests that fail are findings (the code is
not fixed here); the ones that pass are what held, kept because they are cheap and assert
something exact (mpmath oracles at high precision, exact sampled points, bit-for-bit boxes).
"""

from __future__ import annotations

import contextlib
import importlib
import io
import math
from fractions import Fraction
from unittest import mock

import mpmath
import numpy as np
import pytest
from mpmath import mpf

import boundfit as bf
from boundfit import Data, feasible_set, global_lsq, model
from boundfit import interval as iv
from boundfit.cli import main
from boundfit.expr.hessian import hessian
from boundfit.interval.atan2 import atan2, atan2_rev
from boundfit.interval.hyperbolic import OVERFLOW_EDGE, TANH_ONE
from boundfit.interval.rounding import MAX
from paths import needs_tape

from boundfit.contract import tape as tape_module

sivia = importlib.import_module("boundfit.paving.sivia")


# --- helpers ------------------------------------------------------------------------------

def _c_kernel(name, *bounds):
    """One C element kernel of the tape (as tests/test_atan2.py calls it)."""
    arrays = [np.ascontiguousarray(b, dtype=float).ravel() for b in bounds]
    lo, hi = np.empty(arrays[0].size), np.empty(arrays[0].size)
    tape_module._tape.kernel(name, lo, hi, *arrays)
    return lo, hi


def _numpy_atan2(yl, yh, xl, xh):
    r = atan2(iv.IntervalArray(yl, yh), iv.IntervalArray(xl, xh))
    return r.lo, r.hi


def _c_atan2(yl, yh, xl, xh):
    return _c_kernel("atan2", yl, yh, xl, xh)


def _numpy_rev(z, y, x):
    ny, nx = atan2_rev(iv.IntervalArray(*z), iv.IntervalArray(*y), iv.IntervalArray(*x))
    return (ny.lo, ny.hi), (nx.lo, nx.hi)


def _c_rev(z, y, x):
    return _c_kernel("atan2_rev_y", *z, *y, *x), _c_kernel("atan2_rev_x", *z, *y, *x)


FORWARD = [pytest.param(_numpy_atan2, id="numpy"),
           pytest.param(_c_atan2, id="C", marks=needs_tape)]
REVERSE = [pytest.param(_numpy_rev, id="numpy"), pytest.param(_c_rev, id="C", marks=needs_tape)]

#: values at the edges: infinities, the largest double, subnormals, signed zeros
SPECIAL = [-math.inf, -MAX, -1e300, -1.0, -1e-300, -5e-324, -0.0, 0.0, 5e-324, 1e-300, 1.0,
           1e300, MAX, math.inf]


def _run_cli(args):
    """(exit status, stderr) of boundfit's main on args."""
    out, err = io.StringIO(), io.StringIO()
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            rc = main(args)
    except SystemExit as stop:
        rc = stop.code
    return rc, err.getvalue()


LANDMARKS = np.array([[6.0, 1.0], [-4.0, 5.0], [-5.0, -0.2], [1.0, -7.0], [3.0, 8.0]])


@pytest.fixture
def bearings_csv(tmp_path):
    """Bearings from (0.7, -0.4) to five landmarks (columns lx, ly, b, and e = 0.05)."""
    exact = np.arctan2(LANDMARKS[:, 1] + 0.4, LANDMARKS[:, 0] - 0.7)
    path = tmp_path / "bearings.csv"
    path.write_text("lx,ly,b,e\n" + "".join(f"{a!r},{b!r},{t!r},0.05\n" for (a, b), t
                                           in zip(LANDMARKS.tolist(), exact.tolist())))
    return path


BEARING_ARGS = ["--model", "atan2(ly - y, lx - x)", "--input", "lx", "--input", "ly",
                "--output", "b", "--param", "x=-3:3", "--param", "y=-3:3"]


# --- atan2: forward and reverse (held) ----------------------------------------------------

@pytest.mark.parametrize("f", FORWARD)
def test_atan2_contains_mpmath_at_every_special_point_of_special_boxes(f):
    """Every box whose ends are infinities, MAX, subnormals or signed zeros (8000 boxes):
    atan2's enclosure (numpy and the C kernel) holds mpmath's atan2 (300 bits) at every
    finite special point of the box but the origin. Held."""
    finite = [v for v in SPECIAL if math.isfinite(v)]
    ends = [(a, b) for a in SPECIAL for b in SPECIAL
            if a <= b and a != math.inf and b != -math.inf]
    boxes = np.array([(*y, *x) for y in ends for x in ends])
    lo, hi = f(*boxes.T)
    with mpmath.workprec(300):
        for y in finite:
            for x in finite:
                if y == 0 and x == 0:
                    continue
                down, up = _doubles_around(mpmath.atan2(mpf(y), mpf(x)))
                inside = ((boxes[:, 0] <= y) & (y <= boxes[:, 1])
                          & (boxes[:, 2] <= x) & (x <= boxes[:, 3]))
                wrong = inside & ~((lo <= down) & (up <= hi))
                assert not wrong.any(), (y, x, boxes[wrong][:3])


def _doubles_around(t):
    """The largest double <= t and the least double >= t (lo <= t iff lo <= the first)."""
    near = float(t)
    down = near if mpf(near) <= t else float(np.nextafter(near, -np.inf))
    up = near if mpf(near) >= t else float(np.nextafter(near, np.inf))
    return down, up


@pytest.mark.parametrize("rev", REVERSE)
def test_atan2_rev_keeps_every_exact_solution_on_extreme_boxes(rev):
    """Random boxes with ends among tiny, huge and ordinary values, points sampled in them
    and Z a few ulps to 0.5 around one point's exact angle: every sampled point whose exact
    angle (mpmath, 200 bits) lies in Z stays in (Y', X') (numpy and C). Held."""
    rng = np.random.default_rng(22)
    values = np.array([-MAX, -1e300, -3.0, -1.0, -1e-5, -1e-300, -5e-324, 0.0, 5e-324,
                       1e-300, 1e-5, 1.0, 3.0, 1e300, MAX])
    rows = []
    for _ in range(600):
        yl, yh = np.sort(rng.choice(values, 2, replace=False))
        xl, xh = np.sort(rng.choice(values, 2, replace=False))
        py = rng.choice([yl, yh, yl / 2 + yh / 2])
        px = rng.choice([xl, xh, xl / 2 + xh / 2])
        if py == 0 and px == 0:
            continue
        with mpmath.workprec(200):
            t = mpmath.atan2(mpf(py), mpf(px))
        w = float(rng.choice([0.0, 1e-12, 1e-3, 0.5]))
        zl = float(np.nextafter(float(t) - w, -np.inf))
        zh = float(np.nextafter(float(t) + w, np.inf))
        assert mpf(zl) <= t <= mpf(zh)
        rows.append((zl, zh, yl, yh, xl, xh, py, px))
    a = np.array(rows)
    (ryl, ryh), (rxl, rxh) = rev((a[:, 0], a[:, 1]), (a[:, 2], a[:, 3]), (a[:, 4], a[:, 5]))
    kept = (ryl <= a[:, 6]) & (a[:, 6] <= ryh) & (rxl <= a[:, 7]) & (a[:, 7] <= rxh)
    assert kept.all(), a[~kept][:3]


# --- hyperbolic functions near their edges (held) ----------------------------------------

def test_sinh_cosh_tanh_contain_mpmath_near_the_overflow_edge_and_the_tanh_plateau():
    """Point intervals at the 200 doubles on each side of OVERFLOW_EDGE, a 0.001 grid of
    [709, 711] (both signs) and of [18.5, 20.5] around TANH_ONE: sinh, cosh and tanh hold
    mpmath's value (300 bits); cosh/sinh never give inf as a lower bound below the edge.
    Held."""
    around = [OVERFLOW_EDGE]
    for direction in (-np.inf, np.inf):
        x = OVERFLOW_EDGE
        for _ in range(200):
            x = float(np.nextafter(x, direction))
            around.append(x)
    xs = np.array(around + list(np.linspace(709, 711, 2001)) + list(np.linspace(-711, -709, 2001))
                  + list(np.linspace(18.5, 20.5, 2001)) + [TANH_ONE, -TANH_ONE])
    with mpmath.workprec(300):
        for f, exact in ((iv.sinh, mpmath.sinh), (iv.cosh, mpmath.cosh),
                         (iv.tanh, mpmath.tanh)):
            r = f(iv.IntervalArray(xs, xs))
            for x, lo, hi in zip(xs, r.lo, r.hi):
                assert mpf(float(lo)) <= exact(mpf(float(x))) <= mpf(float(hi)), (f, x)
    below = np.array(around[:201])
    below = below[below <= OVERFLOW_EDGE]
    assert np.all(iv.cosh(iv.IntervalArray(below, below)).lo <= MAX)


# --- derivatives and global_lsq with the new functions (held) -----------------------------

@model(inputs=["t"], params=["a", "b"])
def _hyperbolic_bearing(t, a, b):
    return bf.atan2(a * t - 1, b + 0.5 * t) + bf.sinh(a * b) - bf.cosh(b - t) * bf.tanh(a + b * t)


def _hyperbolic_bearing_mp(t, a, b):
    return (mpmath.atan2(a * t - 1, b + mpf(0.5) * t) + mpmath.sinh(a * b)
            - mpmath.cosh(b - t) * mpmath.tanh(a + b * t))


@pytest.mark.parametrize("a0, b0, width, t", [(0.3, 1.2, 0.1, 0.7), (-1.5, 2.0, 1e-3, -1.1),
                                              (2.2, 0.4, 0.5, 1.9), (0.9, -0.2, 1e-6, 0.1)])
def test_gradient_and_hessian_of_atan2_sinh_cosh_tanh_enclose_mpmath(a0, b0, width, t):
    """Boxes away from atan2's cut: the interval gradient and Hessian (expr/hessian.py, with
    atan2's binary rule) hold mpmath.diff's first and second partials (50 digits) at
    sampled points of the box. Held."""
    box = {"a": iv.IntervalArray(np.array([[a0]]), np.array([[a0 + width]])),
           "b": iv.IntervalArray(np.array([[b0]]), np.array([[b0 + width]]))}
    _, grads, hess = hessian(_hyperbolic_bearing.graph, dict(box, t=np.array([[t]])), ["a", "b"])
    rng = np.random.default_rng(7)
    with mpmath.workdps(50):
        for _ in range(3):
            at = [mpf(float(a0 + width * rng.random())), mpf(float(b0 + width * rng.random()))]
            f = lambda x, y: _hyperbolic_bearing_mp(mpf(t), x, y)        # noqa: E731
            for i in range(2):
                order = [0, 0]
                order[i] = 1
                g = grads[0][i]
                assert float(g.lo.ravel()[0]) <= mpmath.diff(f, at, order) <= float(g.hi.ravel()[0])
                for j in range(i, 2):
                    order = [0, 0]
                    order[i] += 1
                    order[j] += 1
                    h = hess[0][(i, j)]
                    exact = mpmath.diff(f, at, order)
                    assert float(h.lo.ravel()[0]) <= exact <= float(h.hi.ravel()[0]), (i, j)


@model(inputs=["lx", "ly"], params=["x", "y"])
def _bearing(lx, ly, x, y):
    return bf.atan2(ly - y, lx - x)


def test_global_lsq_with_a_bearing_just_below_the_branch_cut_holds_the_minimiser():
    """Bearings to three landmarks, one measured at -pi + 0.003 (just below the cut, the
    model's values over the box reach +pi): global_lsq's minimum encloses S at the local
    minimiser refined by mpmath.findroot (40 digits), and a minimiser box holds it. Held."""
    marks = np.array([[-5.0, -0.4], [1.0, -7.0], [6.0, 1.0]])
    y = np.arctan2(marks[:, 1] + 0.4, marks[:, 0] - 0.7)
    y[0] = -math.pi + 0.003
    res = global_lsq(_bearing, Data(inputs={"lx": marks[:, 0], "ly": marks[:, 1]}, y=y),
                     {"x": (-1.0, 2.0), "y": (-1.0, 1.0)})

    def s(px, py):
        return sum((mpf(float(t)) - mpmath.atan2(mpf(float(b)) - py, mpf(float(a)) - px)) ** 2
                   for (a, b), t in zip(marks, y))

    with mpmath.workdps(40):
        p = mpmath.findroot(lambda u, v: [mpmath.diff(s, (u, v), (1, 0)),
                                          mpmath.diff(s, (u, v), (0, 1))],
                            [mpf(0.7025), mpf(-0.3912)])
        best = s(*p)
        assert res.status == "complete"
        assert mpf(float(res.minimum.lo)) <= best <= mpf(float(res.minimum.hi))
    assert any(b[0, 0] <= float(p[0]) <= b[0, 1] and b[1, 0] <= float(p[1]) <= b[1, 1]
               for b in res.minimizers)


# --- exact numbers, arity, model text (held) ----------------------------------------------

def test_exact_number_arguments_give_rigorous_enclosures():
    """boundfit.atan2 / cosh / sinh of a Fraction, a Decimal, 10**400: enclosures holding
    the exact value (mpmath at 300 bits); cosh(10**400) is [MAX, inf] (never inf as the
    lower bound); wrong arity is a TypeError naming the function. Held."""
    from decimal import Decimal
    with mpmath.workprec(300):
        r = bf.atan2(Fraction(1, 3), Fraction(-1, 7))
        assert mpf(float(r.lo)) <= mpmath.atan2(mpf(1) / 3, mpf(-1) / 7) <= mpf(float(r.hi))
        r = bf.atan2(Decimal("0.1"), Decimal("-1e-400"))
        assert mpf(float(r.lo)) <= mpmath.atan2(mpf("0.1"), mpf("-1e-400")) <= mpf(float(r.hi))
        r = bf.atan2(0, -10**400)
        assert mpf(float(r.lo)) <= mpmath.pi <= mpf(float(r.hi))
    assert (float(bf.cosh(10**400).lo), float(bf.cosh(10**400).hi)) == (MAX, math.inf)
    assert (float(bf.sinh(-10**400).lo), float(bf.sinh(-10**400).hi)) == (-math.inf, -MAX)
    with pytest.raises(TypeError, match=r"atan2\(\) takes 2 arguments \(1 given\)"):
        bf.atan2(1.0)
    with pytest.raises(TypeError, match=r"cosh\(\) takes 1 argument \(2 given\)"):
        bf.cosh(1.0, 2.0)


@pytest.mark.parametrize("text, message", [
    ("atan2(ly - y)", "atan2() takes 2 arguments, got 1"),
    ("atan2(ly - y, lx - x, 1)", "atan2() takes 2 arguments, got 3"),
    ("atan2(ly - y, lx - x) + cosh(1e999)", "the number 1e999 is beyond the float64 range"),
    ("atan2(y=ly, x=lx)", "positional arguments only"),
])
def test_model_text_mistakes_with_atan2_and_cosh_are_clear_errors(bearings_csv, tmp_path,
                                                                   text, message):
    """The command line refuses a wrong atan2 arity, an overflowing literal and keyword
    arguments with exit status 2 and a message saying what is wrong. Held."""
    args = ["estimate", "--data", str(bearings_csv), *BEARING_ARGS, "--error", "0.05",
            "--out", str(tmp_path / "o"), "--no-plots", "-q"]
    args[args.index("atan2(ly - y, lx - x)")] = text
    rc, err = _run_cli(args)
    assert rc == 2 and message in err, err


# --- C and numpy paths -------------------------------------------------------------------

def _both_paths(mdl, data, box, **kwargs):
    c = feasible_set(mdl, data, box, **kwargs)
    with mock.patch.object(sivia, "compile_tape", lambda *args, **kw: None):
        p = feasible_set(mdl, data, box, **kwargs)
    return c, p


@needs_tape
def test_shared_subexpressions_give_the_same_boxes_on_both_paths():
    """A model whose parameter part uses + - * / neg sqr sqrt abs with one node used three
    times (s = sqr(a - b t)), with an outlier allowed: the C tape (with its backward skip of
    unnarrowed total nodes) gives the numpy path's boxes bit for bit. Held (also: 64 random
    models mixing these with sin/cos/exp/log and shared nodes, outliers 0 and 2, gave the
    same C boxes before and after the skip commit d90a501, the two extensions built side by
    side)."""
    @model(inputs=["t"], params=["a", "b"])
    def shared(t, a, b):
        s = bf.sqr(a - b * t)
        return s - 2 * s * a + bf.sqrt(s + 1) / (1 + bf.sqr(b)) - abs(a * b) - (-s)

    t = np.linspace(-1, 1, 5)
    y = np.array([float(shared(tt, 0.4, -0.3)) for tt in t])
    y += np.random.default_rng(3).uniform(-0.05, 0.05, 5)
    c, p = _both_paths(shared, Data(inputs={"t": t}, y=y, error=0.3),
                       {"a": (0.0, 1.0), "b": (-1.0, 0.0)}, eps=0.05, outliers=1)
    assert len(c.inner) > 100 and len(c.boundary) > 100
    np.testing.assert_array_equal(c.inner, p.inner)
    np.testing.assert_array_equal(c.boundary, p.boundary)


@needs_tape
@pytest.mark.parametrize("constant_part", ["abs(t - t)", "abs(t)"])
def test_abs_of_an_input_expression_gives_the_same_boxes_on_both_paths(constant_part):
    """FINDING. docs/feasible.md and sivia's docstring: for models whose parameter-dependent
    part uses + - * / neg sqr sqrt abs the C and numpy paths give the same boxes bit for
    bit. f = abs(t - t) - a b - 1.5 (t + b)^2 (the abs is parameter-free, at 0) on five rows
    t = -1 .. 1: C gives 152 inner + 186 boundary boxes, numpy 152 + 240; with abs(t) (0 at
    the row t = 0): C 152 + 186, numpy 152 + 179. Both pavings are rigorous (an 81 x 81
    grid decided in Fractions: no feasible point missed, no inner sample infeasible); they
    are not the same paving. The same difference was there before this session (the
    extension built at d90a501~1 gives the same counts)."""
    extra = {"abs(t - t)": lambda t: abs(t - t), "abs(t)": lambda t: abs(t)}[constant_part]

    @model(inputs=["t"], params=["a", "b"])
    def f(t, a, b):
        return extra(t) - a * b - 1.5 * bf.sqr(t + b)

    t = np.linspace(-1, 1, 5)
    y = np.array([float(f(tt, 0.4, -0.3)) for tt in t])
    c, p = _both_paths(f, Data(inputs={"t": t}, y=y, error=0.15),
                       {"a": (-1.0, 1.0), "b": (-1.0, 1.0)}, eps=0.05)
    assert (len(c.inner), len(c.boundary)) == (len(p.inner), len(p.boundary))
    np.testing.assert_array_equal(c.boundary, p.boundary)


# --- the command line: TOML vs flags, number rules ----------------------------------------

def test_cli_error_overrides_the_config_files_error_column(bearings_csv, tmp_path):
    """FINDING. docs/cli.md: 'Options on the command line override the file', and
    merge_options: '--error' replaces 'every error bound' of the file. A config with
    error_column = "e" and --error 0.01 on the command line is refused instead: 'give
    either --error or --error-column, not both' (the user gave only --error)."""
    config = tmp_path / "p.toml"
    config.write_text(f'model = "atan2(ly - y, lx - x)"\ndata = "{bearings_csv.name}"\n'
                      'inputs = ["lx", "ly"]\noutput = "b"\nerror_column = "e"\neps = 0.05\n'
                      '[params]\nx = [-3, 3]\ny = [-3, 3]\n')
    rc, err = _run_cli(["estimate", "--config", str(config), "--error", "0.01",
                        "--out", str(tmp_path / "o"), "--no-plots", "-q"])
    assert rc == 0, err


def test_lsq_refuses_a_negative_tolerance_below_the_doubles(bearings_csv):
    """FINDING (minor). checks.py's module docstring: 'Numbers are compared exactly, whatever
    their type: a Decimal just below 0 is below 0, not the double -0.0'. The CLI's _real
    converts the text to a float first and real_number compares that float: --tol=-1e-400
    (a negative tolerance as typed) becomes -0.0 and is accepted as 0 (exit 0)."""
    rc, err = _run_cli(["lsq", "--data", str(bearings_csv), *BEARING_ARGS, "--tol=-1e-400",
                        "-q"])
    assert rc == 2 and "--tol" in err, (rc, err)


def test_eps_below_the_doubles_is_not_reported_as_zero(bearings_csv, tmp_path):
    """FINDING (message). --eps 1e-400 is refused (checks.real_number: 'a tolerance 1e-400
    is refused, its float is 0', by design) with '--eps must be a finite number > 0, got
    0.0': the message reports a value the user did not give instead of naming '1e-400' and
    saying that it rounds to 0 (or accepting it as eps_below_resolution, like 1e-320)."""
    rc, err = _run_cli(["estimate", "--data", str(bearings_csv), *BEARING_ARGS,
                        "--error", "0.05", "--eps", "1e-400", "--max-boxes", "50",
                        "--out", str(tmp_path / "o"), "--no-plots", "-q"])
    assert rc == 0 or ("1e-400" in err and "got 0.0" not in err), err


def test_a_ufunc_keyword_is_not_reported_as_an_unsupported_ufunc():
    """FINDING. np.arctan2(a, b, out=...) in a model: the TracingError says 'numpy.arctan2
    is not supported in a model; supported: ..., np.arctan2, ...' (graph.py's
    __array_ufunc__ gives one message for an unknown ufunc, a method such as .outer and a
    keyword): the message contradicts itself instead of naming the keyword."""
    with pytest.raises(bf.TracingError) as caught:
        model(inputs=["t"], params=["a", "b"])(
            lambda t, a, b: np.arctan2(a, b * t, out=np.empty(1)))
    message = str(caught.value)
    assert "out" in message or "np.arctan2" not in message.split("supported:")[-1], message


# --- global_lsq on exact ranges ----------------------------------------------------------

@model(inputs=["t"], params=["a", "b"])
def _line(t, a, b):
    return a * t + b


@pytest.mark.parametrize("a_range", [(Fraction(1, 3), Fraction(1, 3)), ("0.1", "0.1")],
                         ids=["Fraction 1/3", "decimal 0.1"])
def test_global_lsq_is_not_complete_with_an_infinite_upper_bound(a_range):
    """FINDING. A parameter range that is one exact number no double holds (a = 1/3, or the
    text 0.1): no upper bound can be taken at a point of the exact range, so fx = inf, x =
    None and the minimum is [0.000694..., inf] (1/3) or [0.0249..., inf] (0.1); yet the
    status is "complete", success True, message 'the global minimum and every minimiser
    are enclosed to the tolerance' (rtol 1e-8): the tolerance test inf - lo <= rtol * inf
    passes. The lower bound is right (exact minimum (1/30)^2 * 0.625 for 1/3)."""
    t = np.linspace(0, 1, 5)
    res = global_lsq(_line, Data(inputs={"t": t}, y=0.3 * t + 1),
                     {"a": a_range, "b": (0.0, 2.0)})
    assert res.status != "complete" or math.isfinite(float(res.minimum.hi)), (
        res.status, res.minimum, res.fx)


def test_global_lsq_on_a_range_one_subnormal_wide_warns_nothing():
    """FINDING (minor). a in [0, 5e-324]: the result is right (the minimum holds S's exact
    minimum at a = 0, computed in Fractions, to 3e-9 relative) but numpy RuntimeWarnings
    ('invalid value encountered in divide', 'divide by zero') escape to the user from
    global_lsq.py (the half-width 5e-324 * 0.5 = 0 divided by a zero scale: NaN in the
    'done' and 'narrow' tests) and paving/bisection.py (width / scale): 1954 of them with
    warnings shown always."""
    import warnings
    t = np.linspace(0, 1, 5)
    y = 0.3 * t + 1
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        res = global_lsq(_line, Data(inputs={"t": t}, y=y), {"a": (0.0, 5e-324), "b": (0.0, 2.0)})
    exact = [Fraction(v) for v in y]
    mean = sum(exact) / len(exact)
    at_zero = sum((v - mean) ** 2 for v in exact)
    assert Fraction(float(res.minimum.lo)) <= at_zero
    assert not [w for w in caught if issubclass(w.category, RuntimeWarning)], len(caught)


# --- the hull at atan2's branch cut (held) ------------------------------------------------

def _wedge_hull(marks, bearings, error):
    """The exact hull of {P : |atan2(L_k - P) - y_k| <= E, k = 0, 1} for two landmarks whose
    wedges meet in a quadrilateral: its vertices are where the wedges' edges cross, each edge
    at angle y_k +- E clipped to [-pi, pi] (atan2 takes no value beyond)."""
    vertices = []
    for t0 in (max(mpf(bearings[0]) - error, -mpmath.pi), min(mpf(bearings[0]) + error, mpmath.pi)):
        for t1 in (max(mpf(bearings[1]) - error, -mpmath.pi),
                   min(mpf(bearings[1]) + error, mpmath.pi)):
            a = mpmath.matrix([[-mpmath.cos(t0), mpmath.cos(t1)],
                               [-mpmath.sin(t0), mpmath.sin(t1)]])
            rhs = mpmath.matrix([mpf(marks[1][0]) - mpf(marks[0][0]),
                                 mpf(marks[1][1]) - mpf(marks[0][1])])
            u = mpmath.lu_solve(a, rhs)[0]
            vertices.append((mpf(marks[0][0]) - u * mpmath.cos(t0),
                             mpf(marks[0][1]) - u * mpmath.sin(t0)))
    return {name: (min(v[i] for v in vertices), max(v[i] for v in vertices))
            for i, name in enumerate("xy")}


@pytest.mark.parametrize("marks", [[[-5.0, -0.4], [1.0, -7.0]], [[-5.0, -0.41], [0.5, -7.0]]],
                         ids=["bearing pi", "bearing just above -pi"])
def test_refined_hull_holds_the_exact_extremes_at_the_branch_cut(marks):
    """Two landmarks, one straight to the left of (0.7, -0.4) (bearing fl(pi), or -3.1398:
    the target reaches beyond +-pi): the refined hull of the C paving holds the exact hull of
    the feasible quadrilateral (mpmath, 200 bits; 1e-15 tight). Held."""
    marks = np.array(marks)
    bearings = np.arctan2(marks[:, 1] + 0.4, marks[:, 0] - 0.7)
    data = Data(inputs={"lx": marks[:, 0], "ly": marks[:, 1]}, y=bearings, error=0.02)
    res = feasible_set(_bearing, data, {"x": (-1.0, 2.0), "y": (-1.5, 0.5)}, eps=0.01)
    with mpmath.workprec(200):
        exact = _wedge_hull(marks, bearings, mpf(0.02))
        for name, (lo, hi) in res.hull().items():
            assert mpf(lo) <= exact[name][0] and exact[name][1] <= mpf(hi), name
