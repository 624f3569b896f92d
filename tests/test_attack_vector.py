"""Attacks on the vector-measurement work: predict (inner band claims, outputs that do not
depend on every parameter or input), global_lsq (upper bounds where the model is defined
but not differentiable, argument checks, the box budget, damaged result files), Data with
vector measurements, and the command line with vector models.

Every test here failed on the code it was written against, except the last one (which
checks that the two paths agree on duplicated and parameter-valued outputs, a case the
other tests do not cover)."""

from __future__ import annotations

import importlib
import json
from pathlib import Path
from unittest import mock

import numpy as np
import pytest

from boundfit import Data, feasible_set, global_lsq, model, sin, sqr, sqrt
from boundfit.cli import main
from boundfit.estimate.global_lsq import GlobalLSQResult
from boundfit.models import planar_arm

sivia = importlib.import_module("boundfit.paving.sivia")


# --- predict: the inner band must be reached by some inner point -----------------------------

@model(inputs=["t"], params=["a", "b"])
def _pole(t, a, b):
    return a + 1 / (t - b)


@model(inputs=["t"], params=["a", "b"])
def _gap(t, a, b):
    return a + 5 * (b - t) / sqrt(sqr(b - t) - 0.01)


@pytest.mark.parametrize("mdl, y_true, reachable", [
    # at t = 1.2 over a in [1, 2], b in [0.5, 1.5]: f = a + 1/(1.2 - b) takes the values
    # (-inf, 2 - 1/0.3] (b > 1.2) and [1 + 1/0.7, inf) (b < 1.2), nothing in between
    (_pole, lambda t: 1.5 + 1 / (t - 1.0), [(-np.inf, 2 - 1 / 0.3), (1 + 1 / 0.7, np.inf)]),
    # at t = 1.2: f is undefined where |b - 1.2| < 0.1; the term 5 d / sqrt(d^2 - 0.01) is
    # <= -5 * 0.5 / sqrt(0.24) for d < -0.1 and >= 5 * 0.3 / sqrt(0.08) for d > 0.1
    (_gap, lambda t: 1.5 + 5 * (1 - t) / np.sqrt((1 - t) ** 2 - 0.01),
     [(-np.inf, 2 - 5 * 0.7 / np.sqrt(0.48)), (1 + 5 * 0.3 / np.sqrt(0.08), np.inf)]),
])
def test_predict_inner_band_does_not_bridge_a_pole_or_a_domain_gap(mdl, y_true, reachable):
    """The inner box is [1, 2] x [0.5, 1.5] (the data at t = 10, 20 allow all of it). At
    the new input t = 1.2 the model has a pole / an undefined gap inside that box: the
    corners' values do not bound an interval of reached values (no intermediate value
    theorem across a pole), yet the inner band claims one."""
    t = np.array([10.0, 20.0])
    res = feasible_set(mdl, Data({"t": t}, y=y_true(t), error=0.6),
                       dict(a=(1, 2), b=(0.5, 1.5)), eps=0.05)
    assert res.inner.shape[0] > 0
    band = res.predict({"t": np.array([1.2])})
    lo, hi = band.inner_lo[0, 0], band.inner_hi[0, 0]
    if np.isnan(lo):
        return                             # no claim: fine
    assert any(a - 1e-9 <= lo and hi <= b + 1e-9 for a, b in reachable), \
        f"inner band [{lo}, {hi}] holds values no inner point reaches ({reachable})"


# --- predict: outputs that depend on some parameters or inputs only -------------------------

def test_predict_arm_with_orientation_output():
    """planar_arm(2, orientation=True): phi = q1 + q2 depends on no parameter; predict
    crashed in numpy ("all input arrays must have the same shape")."""
    arm = planar_arm(2, orientation=True)
    rng = np.random.default_rng(0)
    q = {"q1": rng.uniform(-1.5, 1.5, 10), "q2": rng.uniform(-1.5, 1.5, 10)}
    x, y, phi = arm(**q, L1=1.0, L2=0.6)
    res = feasible_set(arm, Data(q, y={"x": x, "y": y, "phi": phi}, error=0.01),
                       dict(L1=(0.5, 1.5), L2=(0.3, 0.9)), eps=1e-3)
    assert res.inner.shape[0] > 0
    band = res.predict({"q1": [0.0], "q2": [0.5]})
    assert band.lo[0, 2] <= 0.5 <= band.hi[0, 2]
    assert band.lo.shape == (1, 3)


@model(inputs=["t"], params=["a", "b"], outputs=["u", "v"])
def _mixed(t, a, b):
    return a * t + b, a * b


@model(inputs=["t"], params=["a", "b"], outputs=["u", "v"])
def _with_constant(t, a, b):
    return a * t + b, 1.0


@pytest.mark.parametrize("mdl, second", [(_mixed, 0.5), (_with_constant, 1.0)])
def test_predict_outputs_with_different_dependence(mdl, second):
    t = np.linspace(0, 1, 5)
    y = np.stack([t + 0.5, np.full(5, second)], 1)
    res = feasible_set(mdl, Data({"t": t}, y=y, error=0.1), dict(a=(0, 2), b=(0, 1)),
                       eps=0.05)
    assert res.inner.shape[0] > 0
    band = res.predict({"t": np.array([0.3, 2.0])})
    assert band.lo.shape == (2, 2)


def test_cli_predict_with_an_output_of_the_parameters_only(tmp_path, capsys):
    """The same crash through the command line: exit status 1, "internal error"."""
    rng = np.random.default_rng(0)
    q1, q2 = rng.uniform(-1.5, 1.5, 20), rng.uniform(-1.5, 1.5, 20)
    x = np.cos(q1) + 0.6 * np.cos(q1 + q2) + rng.uniform(-0.009, 0.009, 20)
    data = tmp_path / "arm.csv"
    data.write_text("q1,q2,x,c\n" + "".join(f"{float(a)!r},{float(b)!r},{float(c)!r},0.6\n"
                                             for a, b, c in zip(q1, q2, x)))
    poses = tmp_path / "poses.csv"
    poses.write_text("q1,q2\n0.0,0.5\n1.0,-0.5\n")
    out = tmp_path / "out"
    rc = main(["estimate", "--model", "(L1*cos(q1) + L2*cos(q1+q2), L1*L2)", "--data",
               str(data), "--input", "q1,q2", "--output", "x,c", "--error", "x=0.01",
               "--error", "c=0.05", "--param", "L1=0.5:1.5", "--param", "L2=0.3:0.9",
               "--predict", str(poses), "--out", str(out), "-q"])
    err = capsys.readouterr().err
    assert rc == 0, err
    assert (out / "predictions.csv").exists()


# --- global_lsq ---------------------------------------------------------------------------

@model(inputs=["t"], params=["a"])
def _sqrt_at(t, a):
    return sqrt(a * t)


def test_global_lsq_finds_an_upper_bound_where_sqrt_reaches_zero():
    """t = 0 is a measurement: sqrt(a * 0) = 0 is defined everywhere but not differentiable,
    so no box is "valid" and S is never bounded above: budget exhausted, min S in [0, inf],
    no x, although S(0.5) = 0 exactly (a point evaluation needs no derivative)."""
    t = np.array([0.0, 1.0, 2.0])
    data = Data({"t": t}, y=np.sqrt(0.5 * t), error=0.1)
    res = global_lsq(_sqrt_at, data, {"a": (0, 1)}, max_boxes=2000)
    assert np.isfinite(float(res.minimum.hi)), res
    assert res.x is not None


@model(inputs=["t"], params=["p"])
def _wave(t, p):
    return sin(p * t)


def _wave_data():
    t = np.linspace(0, 2, 15)
    return Data(inputs={"t": t}, y=np.sin(2.5 * t), error=0.1)


@pytest.mark.parametrize("kw, name", [
    (dict(batch=0), "batch"), (dict(batch=1.5), "batch"), (dict(max_boxes=0), "max_boxes"),
    (dict(max_boxes=2.5), "max_boxes"), (dict(max_local="x"), "max_local"),
    (dict(n_local=-1), "n_local"), (dict(callback=5), "callback"),
])
def test_global_lsq_refuses_bad_search_arguments(kw, name):
    """batch=0 gave numpy's "attempt to get argmin of an empty sequence", 1.5 a slice
    TypeError, max_boxes=0 a silent "budget_exhausted" (feasible_set refuses it)."""
    with pytest.raises((ValueError, TypeError), match=name):
        global_lsq(_wave, _wave_data(), {"p": (0, 8)}, **kw)


@model(inputs=["t"], params=["a", "b"])
def _valley(t, a, b):
    return (a + b) * t


def test_global_lsq_keeps_to_its_box_budget():
    """max_boxes is the budget of box evaluations; the final re-evaluation of the boxes
    left doubles it (max_boxes=100: 201 evaluated)."""
    t = np.linspace(0.5, 2, 9)
    y = 0.8 * t + np.random.default_rng(3).normal(0, 0.01, t.size)
    res = global_lsq(_valley, Data({"t": t}, y=y, error=0.1), {"a": (0, 1), "b": (0, 1)},
                     max_boxes=100, rtol=1e-300, xtol=1e-15)     # a line of minimisers
    assert res.status == "budget_exhausted"
    assert res.n_boxes <= 100, res.n_boxes


def _damaged(tmp_path: Path, change) -> Path:
    res = global_lsq(_wave, _wave_data(), {"p": (0, 8)})
    path = tmp_path / "lsq.npz"
    res.save(path)
    with np.load(path) as npz:
        arrays = {k: npz[k] for k in npz.files}
    meta = json.loads(str(arrays["meta"]))
    change(arrays, meta)
    arrays["meta"] = np.array(json.dumps(meta))
    np.savez(path, **arrays)
    return path


@pytest.mark.parametrize("damage", [
    lambda a, m: m.__setitem__("minimum", []),           # IndexError escaped
    lambda a, m: m.__setitem__("minimum", [0.1]),        # IndexError escaped
    lambda a, m: m.__setitem__("minimum", [0.0, 0.1, 5.0]),
    lambda a, m: a.__setitem__("x", np.array([np.inf])),
    lambda a, m: a.__setitem__("x", np.array([100.0])),  # outside the search box [0, 8]
    lambda a, m: m.__setitem__("status", "empty"),       # "empty" with a minimiser box
    lambda a, m: m.__setitem__("minimum", None),         # no minimum, status complete
    lambda a, m: m.__setitem__("fx", 1e10),              # fx is minimum.hi
    lambda a, m: m.__setitem__("n_boxes", 2.7),
], ids=["minimum []", "minimum [lo]", "minimum 3 numbers", "x inf", "x outside box",
        "empty with boxes", "no minimum", "fx not minimum.hi", "n_boxes 2.7"])
def test_global_lsq_load_refuses_what_save_never_writes(tmp_path, damage):
    path = _damaged(tmp_path, damage)
    with pytest.raises(ValueError, match="not a boundfit global_lsq file"):
        GlobalLSQResult.load(path)


# --- Data with vector measurements ----------------------------------------------------------

_T = {"t": np.arange(3.0)}
_Y = np.array([[1.0, 10.0], [2.0, 20.0], [3.0, 30.0]])


@pytest.mark.parametrize("kwargs", [
    dict(y_lo=_Y - 1, y_hi=_Y + 1, error=0.1),                   # error silently dropped
    dict(y=_Y, y_lo=_Y - 7, y_hi=_Y + 7, error=0.1),             # y_lo, y_hi silently dropped
    dict(y={"u": _Y, "v": _Y[:, ::-1]}, error=0.1),              # (N, 2) per output
    dict(y={1: _Y[:, 0], "1": _Y[:, 1]}, error=0.1),             # two outputs named "1"
    dict(y=np.ones((3, 0)), error=0.1),                          # numpy: "need at least one
])                                                               # array to stack"
def test_bad_vector_data_is_refused_clearly(kwargs):
    """As for one output (y with y_lo/y_hi, error with interval data: refused there)."""
    with pytest.raises((ValueError, TypeError)) as info:
        Data(_T, **kwargs)
    assert "stack" not in str(info.value)


# --- the command line with vector models ----------------------------------------------------

def test_cli_output_columns_named_like_the_outputs_in_another_order(tmp_path, capsys):
    """A model file with outputs ("x", "y") and --output y,x: the columns went to the
    outputs by position, column y to output x, and the run "proved" the set EMPTY. Either
    match the names or refuse the run; a silently swapped fit is neither."""
    rng = np.random.default_rng(0)
    q1, q2 = rng.uniform(-1.5, 1.5, 15), rng.uniform(-1.5, 1.5, 15)
    x = np.cos(q1) + 0.6 * np.cos(q1 + q2) + rng.uniform(-0.009, 0.009, 15)
    y = np.sin(q1) + 0.6 * np.sin(q1 + q2) + rng.uniform(-0.009, 0.009, 15)
    data = tmp_path / "arm.csv"
    data.write_text("q1,q2,x,y\n" + "".join(f"{float(a)!r},{float(b)!r},{float(c)!r},{float(d)!r}\n"
                                             for a, b, c, d in zip(q1, q2, x, y)))
    (tmp_path / "arm_model.py").write_text("from boundfit.models import planar_arm\n"
                                           "arm = planar_arm(2)\n")
    summaries = []
    for order in ("x,y", "y,x"):
        out = tmp_path / f"out_{order.replace(',', '')}"
        rc = main(["estimate", "--model-file", f"{tmp_path / 'arm_model.py'}:arm",
                   "--data", str(data), "--output", order, "--error", "0.01",
                   "--param", "L1=0.5:1.5", "--param", "L2=0.3:0.9", "--eps", "1e-2",
                   "--out", str(out), "-q"])
        capsys.readouterr()
        if order == "y,x" and rc == 2:
            assert not out.exists()
            return
        assert rc == 0
        summaries.append(json.loads((out / "summary.json").read_text()))
    assert summaries[0]["hull"] == summaries[1]["hull"]


def test_multiline_tuple_text_is_split_at_its_commas():
    """split_outputs took token columns for offsets in the whole text: a second-line comma
    cut the first line ("an output of the tuple is empty" for a text with none). Either
    parse it or say the text must be one line (as for "(a*t,\\n b)")."""
    from boundfit.io.expression import ExpressionError, parse_model
    try:
        m = parse_model("a*t,\n b, a", ["t"], ["a", "b"])
    except ExpressionError as exc:
        assert "one line" in str(exc), str(exc)
        return
    assert [float(v) for v in m(t=2.0, a=3.0, b=5.0)] == [6.0, 5.0, 3.0]


# --- passes: both paths agree on duplicated and parameter-valued outputs ---------------------

@model(inputs=["t"], params=["a", "b"], outputs=["u", "v", "w"])
def _dup(t, a, b):
    return a, a, b * t


@pytest.mark.parametrize("outliers", [0, 1])
def test_paths_agree_on_an_output_repeated_and_a_parameter_as_output(outliers):
    t = np.array([0.0, 0.5, 1.0, 2.0])
    y = np.stack([np.full(4, 1.0), np.full(4, 1.02), 0.5 * t], 1)
    y[0] += 1.0                                   # one bad row
    data = Data({"t": t}, y=y, error=0.05)
    box = dict(a=(0, 3), b=(0, 1))
    compiled = feasible_set(_dup, data, box, eps=0.02, outliers=outliers)
    with mock.patch.object(sivia, "compile_tape", lambda *a, **k: None):
        plain = feasible_set(_dup, data, box, eps=0.02, outliers=outliers)
    np.testing.assert_array_equal(compiled.inner, plain.inner)
    np.testing.assert_array_equal(compiled.boundary, plain.boundary)
    assert compiled.is_empty == (outliers == 0)
    for b in compiled.inner:                      # corners: rows failing <= outliers
        for a_, b_ in ((b[0, 0], b[1, 0]), (b[0, 1], b[1, 1])):
            ok = ((np.abs(a_ - y[:, 0]) <= 0.05) & (np.abs(a_ - y[:, 1]) <= 0.05)
                  & (np.abs(b_ * t - y[:, 2]) <= 0.05))
            assert (~ok).sum() <= outliers
