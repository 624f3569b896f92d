"""Adversarial checks of a15b861, d552450, 489fef6, 6984976 (session 22b)."""

from __future__ import annotations

import importlib
import math
from decimal import Decimal
from fractions import Fraction
from unittest import mock

import mpmath
import numpy as np
import pytest

import boundfit as bf
from boundfit import Data, feasible_set, global_lsq, model
from boundfit import interval as iv
from boundfit.checks import Invalid, real_number
from boundfit.cli import main
from boundfit.estimate.lsq_result import GlobalLSQResult
from boundfit.expr.evaluate import gradient
from paths import needs_tape

sivia = importlib.import_module("boundfit.paving.sivia")
MAX = 1.7976931348623157e308


@model(inputs=["t"], params=["a", "b"])
def _line(t, a, b):
    return a * t + b


def test_no_upper_bound_survives_save_and_load(tmp_path):
    """a = 1/3 exactly (no double): status no_upper_bound, success False, the lower bound
    at most the exact minimum over b (in Fractions); save/load keeps status and message."""
    t = np.linspace(0, 1, 5)
    res = global_lsq(_line, Data(inputs={"t": t}, y=0.3 * t + 1),
                     {"a": (Fraction(1, 3), Fraction(1, 3)), "b": (0.0, 2.0)})
    assert res.status == "no_upper_bound" and not res.success
    assert not math.isfinite(float(res.minimum.hi))
    r = [Fraction(1, 3) * Fraction(tt) - Fraction(0.3 * tt + 1) for tt in t]
    exact_min = sum((v - sum(r) / len(r)) ** 2 for v in r)    # min over b of S(1/3, b)
    assert Fraction(float(res.minimum.lo)) <= exact_min
    path = tmp_path / "r.npz"
    res.save(path)
    back = GlobalLSQResult.load(path)
    assert back.status == "no_upper_bound" and back.message == res.message
    assert float(back.minimum.lo) == float(res.minimum.lo)


def test_a_range_with_doubles_in_it_never_ends_no_upper_bound():
    """a in [1/3, 1/3 + 1e-15] (doubles inside): the search evaluates a point and ends
    with a finite upper bound, not no_upper_bound."""
    t = np.linspace(0, 1, 5)
    res = global_lsq(_line, Data(inputs={"t": t}, y=0.3 * t + 1),
                     {"a": (Fraction(1, 3), Fraction(1, 3) + Fraction(1, 10**15)),
                      "b": (0.0, 2.0)})
    assert res.status == "complete" and math.isfinite(float(res.minimum.hi)), res.status


def _both_paths(mdl, data, box, **kwargs):
    c = feasible_set(mdl, data, box, **kwargs)
    with mock.patch.object(sivia, "compile_tape", lambda *args, **kw: None):
        p = feasible_set(mdl, data, box, **kwargs)
    return c, p


def _covered(points, boxes):
    """Per point: inside one of the boxes (rows of lo, hi per parameter)."""
    b = np.asarray(boxes)
    lo, hi = b[:, :, 0], b[:, :, 1]
    return np.array([bool(((lo <= p) & (p <= hi)).all(axis=1).any()) for p in points])


@pytest.mark.parametrize("kink", ["sqrt", "abs", "div"])
def test_numpy_mean_value_form_keeps_every_feasible_grid_point(kink):
    """sqrt(t), abs(t), 1/(t + 2) of a data column with a row on sqrt's/abs's kink
    (t = 0), times a parameter: every point of a 41 x 41 grid that is feasible, decided
    exactly in Fractions, lies in the numpy path's (and the C path's) outer boxes."""
    g = {"sqrt": lambda t: bf.sqrt(t), "abs": lambda t: abs(t), "div": lambda t: 1 / (t + 2)}
    ge = {"sqrt": lambda t: None, "abs": lambda t: abs(t), "div": lambda t: 1 / (t + 2)}
    h = g[kink]

    @model(inputs=["t"], params=["a", "b"])
    def f(t, a, b):
        return a * h(t) + b * b * t - a * b

    t = np.array([0.0, 0.25, 1.0]) if kink == "sqrt" else np.array([-1.0, 0.0, 0.5])
    y = np.array([float(f(tt, 0.5, -0.4)) for tt in t])
    err = 0.1
    c, p = _both_paths(f, Data(inputs={"t": t}, y=y, error=err),
                       {"a": (-1.0, 1.0), "b": (-1.0, 1.0)}, eps=0.05)
    grid = np.linspace(-1, 1, 41)
    pts = [(a, b) for a in grid for b in grid]

    def hx(tt):
        if kink == "sqrt":
            r = {0.0: Fraction(0), 0.25: Fraction(1, 2), 1.0: Fraction(1)}[tt]
            return r
        return ge[kink](Fraction(tt))

    def feasible(a, b):
        a, b = Fraction(a), Fraction(b)
        return all(abs(a * hx(tt) + b * b * Fraction(tt) - a * b - Fraction(yy)) <= Fraction(err)
                   for tt, yy in zip(t, y))

    want = np.array([feasible(a, b) for a, b in pts])
    assert want.sum() > 5
    for res in (c, p):
        outer = np.concatenate([np.asarray(res.inner).reshape(-1, 2, 2),
                                np.asarray(res.boundary).reshape(-1, 2, 2)])
        got = _covered(np.array(pts), outer)
        assert not (want & ~got).any(), [pt for pt, w, g_ in zip(pts, want, got) if w and not g_]


@pytest.mark.parametrize("value, ok", [
    (MAX, True), (-MAX, False), (Fraction(MAX), True), (2**1024, False),
    (Fraction(5e-324) / 2, True), (-0.0, True), (Decimal("-0"), True),
    (Decimal("-1e-400"), False), (Fraction(-1, 10**400), False), (Decimal("1e400"), False),
    (Decimal("NaN"), False), (Decimal("-Infinity"), False)])
def test_real_number_edges(value, ok):
    """low 0: exact and double comparisons; refusals name what was typed."""
    if ok:
        assert real_number("--tol", value) == float(value)
    else:
        with pytest.raises(Invalid) as caught:
            real_number("--tol", value)
        assert "--tol" in str(caught.value)
        if isinstance(value, Decimal):
            assert str(value).lower() in str(caught.value).lower(), str(caught.value)


def test_strict_positive_refuses_half_the_least_subnormal_and_names_it():
    """Fraction(5e-324)/2 rounds to 0.0: refused where > 0 is asked, the message saying it
    rounds to 0.0."""
    with pytest.raises(Invalid) as caught:
        real_number("--eps", Fraction(5e-324) / 2, strict=True)
    assert "rounds to 0.0" in str(caught.value)


REPEATED = {"x - x + a": lambda s, a: s - s + a,
            "x / x * a": lambda s, a: s / s * a,
            "atan2(x, x) + a": lambda s, a: bf.atan2(s, s) + a,
            "x * x - a": lambda s, a: s * s - a}


@needs_tape
@pytest.mark.parametrize("name", list(REPEATED))
def test_a_node_used_as_both_arguments_gives_the_same_boxes_on_both_paths(name):
    """x = a t + b + 3 used as both arguments of one node: C and numpy boxes bit for bit
    (a budget of 120 boxes keeps it short; both paths stop at the same boxes)."""
    fn = REPEATED[name]

    @model(inputs=["t"], params=["a", "b"])
    def f(t, a, b):
        return fn(a * t + b + 3, a)

    t = np.linspace(0, 1, 3)
    y = np.array([float(f(tt, 0.5, 0.2)) for tt in t])
    c, p = _both_paths(f, Data(inputs={"t": t}, y=y, error=0.1),
                       {"a": (0.3, 0.7), "b": (0.0, 0.4)}, eps=0.2,
                       max_boxes=120)
    assert len(c.boundary) > 0
    np.testing.assert_array_equal(c.inner, p.inner)
    np.testing.assert_array_equal(c.boundary, p.boundary)


@pytest.mark.parametrize("name", list(REPEATED))
def test_gradient_of_a_repeated_node_encloses_mpmath(name):
    """Interval gradient at a point box of f(x, x) with x = a t + b + 3 against mpmath.diff."""
    fn = REPEATED[name]

    @model(inputs=["t"], params=["a", "b"])
    def f(t, a, b):
        return fn(a * t + b + 3, a) + bf.cos(t) * a

    mp = {"x - x + a": lambda s, a: a, "x / x * a": lambda s, a: a,
          "atan2(x, x) + a": lambda s, a: mpmath.atan2(s, s) + a,
          "x * x - a": lambda s, a: s * s - a}[name]
    tt, a0, b0 = 0.7, 0.3, -0.2
    leaves = {"t": np.array([tt]), "a": iv.IntervalArray(np.array([a0])),
              "b": iv.IntervalArray(np.array([b0]))}
    _, partials = gradient(f.graph, leaves, ["a", "b"], interval=True)
    ga, gb = partials[0]

    def mf(a, b):
        return mp(a * mpmath.mpf(tt) + b + 3, a) + mpmath.cos(mpmath.mpf(tt)) * a

    with mpmath.workdps(40):
        da = mpmath.diff(mf, (mpmath.mpf(a0), mpmath.mpf(b0)), (1, 0))
        db = mpmath.diff(mf, (mpmath.mpf(a0), mpmath.mpf(b0)), (0, 1))
    for g_, d in ((ga, da), (gb, db)):
        if g_ is None:
            assert abs(d) < 1e-30
        else:
            lo, hi = (mpmath.mpf(float(np.ravel(e)[0])) for e in (g_.lo, g_.hi))
            assert lo <= d <= hi, (g_, d)


# --- problem file vs command line: measurement bounds (d552450) ---------------------------

_TOML = ('model = "a*t+b"\ndata = "d.csv"\ninputs = ["t"]\n{bounds}eps = 0.1\n'
         '[params]\na = [-1, 1]\nb = [-1, 1]\n')


def _cli(tmp_path, bounds, *flags, capsys):
    t = np.linspace(0, 1, 6)
    y = 0.5 * t + 0.2
    (tmp_path / "d.csv").write_text("t,y,lo,hi,e\n" + "".join(
        f"{a},{b},{b - 0.1},{b + 0.1},0.1\n" for a, b in zip(t, y)))
    (tmp_path / "p.toml").write_text(_TOML.format(bounds=bounds))
    try:
        rc = main(["estimate", "--config", str(tmp_path / "p.toml"), *flags,
                   "--out", str(tmp_path / "o"), "--no-plots", "-q"])
    except SystemExit as stop:
        rc = stop.code
    return rc, capsys.readouterr().err


def test_cli_error_replaces_the_files_lo_and_hi_columns(tmp_path, capsys):
    """lo/hi columns in the file, --error 0.05 given: --error wins (the hull of a is
    0.2 wide, as for error 0.05 on y; the file's +-0.1 columns give 0.4)."""
    import json
    rc, err = _cli(tmp_path, 'lo_column = "lo"\nhi_column = "hi"\n', "--error", "0.05",
                   "--output", "y", capsys=capsys)
    assert rc == 0, err
    hull = json.loads((tmp_path / "o" / "summary.json").read_text())["hull"]["a"]
    assert hull[1] - hull[0] < 0.25, hull


def test_cli_half_an_interval_pair_is_refused_clearly(tmp_path, capsys):
    """error in the file, --lo-column alone: refused (exit 2) naming both flags."""
    rc, err = _cli(tmp_path, 'output = "y"\nerror = 0.1\n', "--lo-column", "lo",
                   capsys=capsys)
    assert rc == 2 and "--hi-column" in err, err


def test_cli_lo_hi_columns_replace_the_files_output_and_error(tmp_path, capsys):
    """FINDING. A file with output = "y" and error = 0.1, and --lo-column lo --hi-column hi
    on the command line: merge_options drops the file's error (ALTERNATIVES) but keeps its
    output, then build_problem refuses with '--output does not go with
    --lo-column/--hi-column' (exit 2): a flag the user never typed (it is the file's key
    'output'), and the command line does not win as docs/cli.md says. The same file without
    output runs (exit 0)."""
    rc, err = _cli(tmp_path, 'output = "y"\nerror = 0.1\n', "--lo-column", "lo",
                   "--hi-column", "hi", capsys=capsys)
    assert rc == 0 or "--output" not in err, err


@pytest.mark.parametrize("numpy_only", [False, True], ids=["C", "numpy"])
def test_abs_of_an_interval_input_across_its_kink_keeps_every_feasible_grid_point(numpy_only):
    """a |u| + b with interval inputs u = [c - 0.3, c + 0.3] (c = -1, 0, 0.5; the middle one
    straddles abs's kink): every point of a 41 x 41 grid that is feasible (some u of the
    interval fits: a |U| + b meets [y - e, y + e], decided in Fractions) is in the outer
    boxes (a budget of 300 boxes keeps it short: the outer boxes hold S all the same)."""
    @model(inputs=["u"], params=["a", "b"])
    def f(u, a, b):
        return a * abs(u) + b

    c = [-1.0, 0.0, 0.5]
    u = iv.IntervalArray(np.array([x - 0.3 for x in c]), np.array([x + 0.3 for x in c]))
    y = np.array([0.5 * abs(x) - 0.2 for x in c])
    data, box = Data(inputs={"u": u}, y=y, error=0.05), {"a": (-1.0, 1.0), "b": (-1.0, 1.0)}
    if numpy_only:
        with mock.patch.object(sivia, "compile_tape", lambda *args, **kw: None):
            res = feasible_set(f, data, box, eps=0.1, max_boxes=300)
    else:
        res = feasible_set(f, data, box, eps=0.1, max_boxes=300)
    lo_u = [Fraction(float(v)) for v in u.lo]
    hi_u = [Fraction(float(v)) for v in u.hi]

    def feasible(a, b):
        a, b = Fraction(a), Fraction(b)
        for lo, hi, yy in zip(lo_u, hi_u, y):
            m_lo = Fraction(0) if lo <= 0 <= hi else min(abs(lo), abs(hi))
            m_hi = max(abs(lo), abs(hi))
            v = sorted([a * m_lo + b, a * m_hi + b])
            if v[1] < Fraction(yy) - Fraction(0.05) or v[0] > Fraction(yy) + Fraction(0.05):
                return False
        return True

    grid = np.linspace(-1, 1, 41)
    pts = np.array([(a, b) for a in grid for b in grid])
    want = np.array([feasible(a, b) for a, b in pts])
    outer = np.concatenate([np.asarray(res.inner).reshape(-1, 2, 2),
                            np.asarray(res.boundary).reshape(-1, 2, 2)])
    got = _covered(pts, outer)
    assert want.sum() > 5
    assert not (want & ~got).any(), pts[want & ~got]
