"""Vector measurements: models with several outputs (an arm's x and y), their data, their
feasible sets on both paths, outliers counted by rows, and bad input."""

from __future__ import annotations

from unittest import mock

from fractions import Fraction

import mpmath
import numpy as np
import pytest

from boundfit import Data, feasible_set, model
from boundfit.models import planar_arm, rod_centre
from paths import needs_tape, sivia

mpmath.mp.prec = 200


def _arm_poses(n: int, N: int, rng) -> dict:
    return {f"q{i}": rng.uniform(-1.5, 1.5, N) for i in range(1, n + 1)}


def _arm_data(truth: dict, arm, N: int, E: float, seed: int, bad_rows=()):
    rng = np.random.default_rng(seed)
    n = sum(p.startswith("L") for p in arm.params)
    inputs = _arm_poses(n, N, rng)
    x, y = arm(**inputs, **truth)
    x = x + rng.uniform(-E, E, N)
    y = y + rng.uniform(-E, E, N)
    for k in bad_rows:                # a bad frame: both coordinates wrong
        x[k] += 10 * E + 0.5
        y[k] -= 10 * E + 0.5
    return inputs, {"x": x, "y": y}


def _mp_arm(inputs_k: dict, p: dict, n: int, offsets: bool):
    """(x, y) of the nR arm at one pose, in mpmath (the exact values of the doubles)."""
    x = y = mpmath.mpf(0)
    readings = offset = mpmath.mpf(0)
    for i in range(1, n + 1):
        readings += mpmath.mpf(inputs_k[f"q{i}"])
        if offsets:
            offset += mpmath.mpf(p[f"d{i}"])
        a = readings + offset
        x += mpmath.mpf(p[f"L{i}"]) * mpmath.cos(a)
        y += mpmath.mpf(p[f"L{i}"]) * mpmath.sin(a)
    return x, y


def _points_of(boxes: np.ndarray, count: int, rng) -> np.ndarray:
    """Corners and random points of the first boxes ((B, n, 2)) -> (M, n) points."""
    pts = []
    for b in boxes[:count]:
        pts += [b[:, 0], b[:, 1], rng.uniform(b[:, 0], b[:, 1])]
    return np.array(pts)


# --- the models ----------------------------------------------------------------------------

def test_planar_arm_kinematics_match_a_direct_formula():
    arm = planar_arm(3, offsets=True, base=True, orientation=True)
    assert arm.params == ("L1", "L2", "L3", "d1", "d2", "d3", "x0", "y0")
    assert arm.inputs == ("q1", "q2", "q3") and arm.outputs == ("x", "y", "phi")
    rng = np.random.default_rng(3)
    q = rng.uniform(-3, 3, (3, 50))
    p = dict(L1=1.2, L2=0.8, L3=0.3, d1=0.01, d2=-0.02, d3=0.03, x0=0.5, y0=-0.25)
    x, y, phi = arm(q1=q[0], q2=q[1], q3=q[2], **p)
    a1 = q[0] + p["d1"]
    a2 = a1 + q[1] + p["d2"]
    a3 = a2 + q[2] + p["d3"]
    np.testing.assert_allclose(x, 0.5 + 1.2 * np.cos(a1) + 0.8 * np.cos(a2) + 0.3 * np.cos(a3),
                               rtol=0, atol=1e-13)
    np.testing.assert_allclose(y, -0.25 + 1.2 * np.sin(a1) + 0.8 * np.sin(a2) + 0.3 * np.sin(a3),
                               rtol=0, atol=1e-13)
    np.testing.assert_allclose(phi, a3, rtol=0, atol=1e-13)


@pytest.mark.parametrize("bad", [0, 17, 1.5, True])
def test_planar_arm_refuses_bad_joint_counts(bad):
    with pytest.raises(ValueError, match="1 to 16 joints"):
        planar_arm(bad)


def test_rod_centre_names_its_outputs():
    assert rod_centre.outputs == ("x_C2", "y_C2")


# --- feasible sets -----------------------------------------------------------------------

@pytest.mark.parametrize("seed", range(8))
def test_arm_feasible_set_holds_the_truth_and_inner_points_are_feasible(seed):
    arm = planar_arm(2, offsets=True)
    truth = dict(L1=1.0, L2=0.6, d1=0.02, d2=-0.03)
    E = 0.01
    inputs, y = _arm_data(truth, arm, 12, E, seed)
    box = dict(L1=(0.9, 1.1), L2=(0.5, 0.7), d1=(-0.1, 0.1), d2=(-0.1, 0.1))
    res = feasible_set(arm, Data(inputs, y=y, error=E), box, eps=4e-3)
    assert res.status == "complete"
    boxes = np.concatenate([res.inner, res.boundary])
    at = np.array([truth[p] for p in arm.params])
    assert ((boxes[:, :, 0] <= at) & (at <= boxes[:, :, 1])).all(axis=1).any()
    rng = np.random.default_rng(seed)
    for point in _points_of(res.inner, 10, rng):
        p = dict(zip(arm.params, point))
        for k in range(12):
            xk, yk = _mp_arm({n: v[k] for n, v in inputs.items()}, p, 2, True)
            for value, target in ((xk, y["x"][k]), (yk, y["y"][k])):
                assert abs(value - mpmath.mpf(target)) <= mpmath.mpf(E)


@needs_tape
@pytest.mark.parametrize("outliers", [0, 1, 2])
@pytest.mark.parametrize("which", ["arm", "crank"])
def test_vector_paths_give_the_same_boxes(which, outliers, monkeypatch):
    # The two paths agree whatever the hull refinement's cap; 64 rounds (not 256) keep the
    # numpy path's per-round Python loop short on the 4-parameter arm.
    monkeypatch.setattr(sivia, "HULL_ROUNDS", 64)
    rng = np.random.default_rng(outliers)
    if which == "arm":
        mdl = planar_arm(2, offsets=True)
        truth = dict(L1=1.0, L2=0.6, d1=0.02, d2=-0.03)
        inputs, y = _arm_data(truth, mdl, 10, 0.02, outliers, bad_rows=range(outliers))
        box = dict(L1=(0.8, 1.2), L2=(0.4, 0.8), d1=(-0.1, 0.1), d2=(-0.1, 0.1))
        eps = 0.02
    else:
        mdl = rod_centre
        theta = rng.uniform(0, 6.2, 10)
        xc, yc = rod_centre(theta=theta, L1=2.0, L2=6.0)
        y = {"x_C2": xc + rng.uniform(0, 0.05, 10), "y_C2": yc + rng.uniform(0, 0.05, 10)}
        inputs = {"theta": theta}
        box = dict(L1=(0, 4), L2=(4, 8))
        eps = 2e-3
    data = Data(inputs, y=y, error=(0.0, 0.05)) if which == "crank" else \
        Data(inputs, y=y, error=0.02)
    compiled = feasible_set(mdl, data, box, eps=eps, outliers=outliers)
    with mock.patch.object(sivia, "compile_tape", lambda *a, **k: None):
        plain = feasible_set(mdl, data, box, eps=eps, outliers=outliers)
    assert compiled.inner.shape[0] + compiled.boundary.shape[0] > 0
    np.testing.assert_array_equal(compiled.inner, plain.inner)
    np.testing.assert_array_equal(compiled.boundary, plain.boundary)


def test_outliers_count_rows_not_coordinates():
    """One frame wrong in x AND y is one outlier: outliers=1 keeps the truth; counting the
    coordinates would need 2."""
    arm = planar_arm(2)
    truth = dict(L1=1.0, L2=0.6)
    inputs, y = _arm_data(truth, arm, 10, 0.01, 5, bad_rows=[3])
    data = Data(inputs, y=y, error=0.01)
    box = dict(L1=(0.5, 1.5), L2=(0.3, 0.9))
    strict = feasible_set(arm, data, box, eps=1e-3)
    assert strict.is_empty
    robust = feasible_set(arm, data, box, eps=1e-3, outliers=1)
    hull = robust.hull()
    assert hull["L1"][0] <= 1.0 <= hull["L1"][1] and hull["L2"][0] <= 0.6 <= hull["L2"][1]
    assert robust.inner.shape[0] > 0


def test_vector_data_by_position_and_by_name_give_the_same_set():
    arm = planar_arm(2)
    inputs, y = _arm_data(dict(L1=1.0, L2=0.6), arm, 8, 0.01, 1)
    box = dict(L1=(0.5, 1.5), L2=(0.3, 0.9))
    by_name = feasible_set(arm, Data(inputs, y={"y": y["y"], "x": y["x"]},
                                     error={"y": 0.01, "x": 0.01}), box, eps=1e-3)
    by_pos = feasible_set(arm, Data(inputs, y=np.stack([y["x"], y["y"]], axis=1),
                                    error=[0.01, 0.01]), box, eps=1e-3)
    np.testing.assert_array_equal(by_name.inner, by_pos.inner)
    np.testing.assert_array_equal(by_name.boundary, by_pos.boundary)


def test_vector_errors_per_output_and_per_value():
    inputs = {"t": np.arange(3.0)}
    y = np.array([[1.0, 10.0], [2.0, 20.0], [3.0, 30.0]])
    per_output = Data(inputs, y=y, error=[0.5, 2.0])
    np.testing.assert_array_equal(per_output.y_lo, y - [0.5, 2.0])
    per_value = Data(inputs, y=y, error=np.array([[0.125, 1], [0.25, 2], [0.5, 4]]))
    np.testing.assert_array_equal(per_value.y_hi, y + [[0.125, 1], [0.25, 2], [0.5, 4]])
    asym = Data(inputs, y=y, error=([0.0, -1.0], [0.5, 1.0]))
    np.testing.assert_array_equal(asym.y_lo, y - [0.5, 1.0])
    np.testing.assert_array_equal(asym.y_hi, y + [0.0, 1.0])
    intervals = Data(inputs, y_lo=y - 1, y_hi=y + 1)
    assert intervals.n == 3 and intervals.n_outputs == 2


@model(inputs=["t"], params=["a", "b"], outputs=["u", "v"])
def _two(t, a, b):
    return a * t, b + t


@pytest.mark.parametrize("kwargs, match", [
    (dict(y=np.ones((3, 3)), error=0.1), "has 2 output"),
    (dict(y={"u": [1, 2, 3], "w": [1, 2, 3]}, error=0.1), r"outputs \['u', 'w'\] differ"),
    (dict(y={"u": [1, 2, 3], "v": [1, 2, 3]}, error={"u": 0.1, "z": 0.1}),
     "'z', which is not an output"),
    (dict(y={"u": [1, 2, 3], "v": [1, float("nan"), 3]}, error=0.1), "output 'v'.*measurement 1"),
    (dict(y=np.ones((3, 2)), error=[0.1, 0.2, 0.3]), r"shape \(3,\)"),
    (dict(y=np.ones((2, 2)), error=0.1), "3 values for 2 measurements"),
])
def test_bad_vector_data_is_a_clear_error(kwargs, match):
    with pytest.raises(ValueError, match=match):
        data = Data({"t": np.arange(3.0)}, **kwargs)
        feasible_set(_two, data, dict(a=(0, 1), b=(0, 1)), eps=0.1)


# --- guaranteed predictions ----------------------------------------------------------------

def _fitted_arm(seed: int):
    arm = planar_arm(2, offsets=True)
    truth = dict(L1=1.0, L2=0.6, d1=0.02, d2=-0.03)
    inputs, y = _arm_data(truth, arm, 12, 0.01, seed)
    box = dict(L1=(0.9, 1.1), L2=(0.5, 0.7), d1=(-0.1, 0.1), d2=(-0.1, 0.1))
    return arm, feasible_set(arm, Data(inputs, y=y, error=0.01), box, eps=4e-3)


@pytest.mark.parametrize("seed", range(3))
def test_predict_encloses_f_over_points_of_the_outer_boxes(seed):
    arm, res = _fitted_arm(seed)
    rng = np.random.default_rng(100 + seed)
    new = _arm_poses(2, 40, rng)
    band = res.predict(new)
    assert band.lo.shape == (40, 2) and band.outputs == ("x", "y")
    outer = res.outer
    picks = outer[rng.integers(0, outer.shape[0], 300)]
    points = rng.uniform(picks[:, :, 0], picks[:, :, 1])
    points = np.concatenate([points, outer[:, :, 0], outer[:, :, 1]])
    for k in range(0, 40, 7):
        for point in points:
            xk, yk = _mp_arm({n: v[k] for n, v in new.items()}, dict(zip(arm.params, point)),
                             2, True)
            assert band.lo[k, 0] <= xk <= band.hi[k, 0]
            assert band.lo[k, 1] <= yk <= band.hi[k, 1]
    inside = ~np.isnan(band.inner_lo)
    assert inside.any() == (res.inner.shape[0] > 0)
    assert (band.inner_lo[inside] >= band.lo[inside]).all()
    assert (band.inner_hi[inside] <= band.hi[inside]).all()
    assert (band.inner_lo[inside] <= band.inner_hi[inside]).all()


def test_predict_inner_band_is_reached_by_inner_points():
    """f = a + b t over inner boxes: the range over an inner box B is [f(lo corner), f(hi
    corner)] for t >= 0, so the inner band must lie in the range over the inner boxes."""
    @model(inputs=["t"], params=["a", "b"])
    def line(t, a, b):
        return a + b * t
    t = np.linspace(0, 1, 6)
    data = Data({"t": t}, y=1.0 + 2.0 * t, error=0.25)
    res = feasible_set(line, data, dict(a=(0, 2), b=(1, 3)), eps=0.01)
    new = np.array([0.0, 0.25, 0.5, 2.0])
    band = res.predict({"t": new})
    inner = res.inner
    for k, tk in enumerate(new):
        lows = [Fraction(a) + Fraction(b) * Fraction(tk) for a, b in inner[:, :, 0]]
        highs = [Fraction(a) + Fraction(b) * Fraction(tk) for a, b in inner[:, :, 1]]
        assert Fraction(band.inner_lo[k, 0]) >= min(lows)
        assert Fraction(band.inner_hi[k, 0]) <= max(highs)
        assert band.inner_hi[k, 0] - band.inner_lo[k, 0] > 0.5 * float(max(highs) - min(lows))


def test_predict_needs_its_model_after_load(tmp_path):
    arm, res = _fitted_arm(0)
    res.save(tmp_path / "set.npz")
    loaded = type(res).load(tmp_path / "set.npz")
    new = {"q1": [0.1], "q2": [0.2]}
    with pytest.raises(ValueError, match="pass model="):
        loaded.predict(new)
    np.testing.assert_array_equal(loaded.predict(new, model=arm).lo, res.predict(new).lo)
    with pytest.raises(ValueError, match="model's inputs"):
        res.predict({"q1": [0.1]})
    with pytest.raises(ValueError, match="different numbers of rows"):
        res.predict({"q1": [0.1, 0.2], "q2": [0.2]})


# --- global least squares -------------------------------------------------------------------

def test_global_lsq_of_a_vector_model_encloses_the_least_squares_minimum():
    from scipy.optimize import least_squares

    from boundfit import global_lsq
    arm = planar_arm(2)
    inputs, y = _arm_data(dict(L1=1.0, L2=0.6), arm, 15, 0.01, 0)
    data = Data(inputs, y=y, error=0.01)
    res = global_lsq(arm, data, dict(L1=(0.5, 1.5), L2=(0.3, 0.9)))
    assert res.status == "complete"

    def residuals(p):
        x, yy = arm(**inputs, L1=p[0], L2=p[1])
        return np.concatenate([y["x"] - x, y["y"] - yy])
    best = least_squares(residuals, [1.0, 0.6], xtol=1e-15, ftol=1e-15, gtol=1e-15)
    s_min = float((best.fun**2).sum())
    assert res.minimum.lo <= s_min * (1 + 1e-12) and s_min <= res.minimum.hi * (1 + 1e-9)
    hull = list(res.hull().values())
    assert all(hull[j][0] - 1e-9 <= best.x[j] <= hull[j][1] + 1e-9 for j in range(2))


def test_predict_with_interval_inputs_has_an_outer_band_only():
    from boundfit import interval as iv
    arm, res = _fitted_arm(0)
    q = np.array([0.1, 0.7])
    exact = res.predict({"q1": q, "q2": q})
    wide = res.predict({"q1": iv.IntervalArray(q - 1e-3, q + 1e-3), "q2": q})
    assert (wide.lo <= exact.lo).all() and (wide.hi >= exact.hi).all()
    assert np.isnan(wide.inner_lo).all() and np.isnan(wide.inner_hi).all()


def test_a_tuple_text_is_a_vector_model():
    from boundfit.io.expression import parse_model
    m = parse_model("(a*t, b + t)", ["t"], ["a", "b"], outputs=["u", "v"])
    assert m.is_vector and m.outputs == ("u", "v")
    assert [float(v) for v in m(t=2.0, a=3.0, b=1.0)] == [6.0, 3.0]
    same = parse_model("a*t, b + t", ["t"], ["a", "b"])
    assert same.text == m.text and same.outputs == ("y0", "y1")
