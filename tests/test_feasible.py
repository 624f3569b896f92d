"""feasible_set: guaranteed inner/outer approximations of a bounded-error feasible set.

The properties checked are the guarantees themselves, against an independent oracle:

* outer contains every feasible point: the true parameter p* of data generated with errors
  inside the bounds is in some outer box (exact comparison), and points of the initial box
  outside every outer box violate some constraint;
* inner is inside: points of inner boxes (random ones with a 1e-9 margin in floats, corners
  exactly with mpmath) satisfy every constraint.

The oracle evaluates the crank model in numpy floats first; anything within the float
rounding noise of a constraint bound is decided exactly with mpmath (mpf(float) is exact
and the bounds are floats), so no test depends on a tolerance in the dangerous direction.
"""

from __future__ import annotations

import importlib
import json
import os
import zipfile
from fractions import Fraction

import matplotlib

matplotlib.use("Agg")

import mpmath  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from mpmath import mpf  # noqa: E402

from boundfit import Data, FeasibleSet, cos, feasible_set, model, sin, sqrt  # noqa: E402
from boundfit import interval as iv  # noqa: E402
from boundfit.paving import default_max_memory  # noqa: E402

sivia_module = importlib.import_module("boundfit.paving.sivia")
tape_module = importlib.import_module("boundfit.contract.tape")

mpmath.mp.prec = 200


@model(inputs=["theta"], params=["L1", "L2"])
def x_c(theta, L1, L2):
    return L1 * cos(theta) + sqrt(L2**2 - (L1 * sin(theta))**2)


@model(inputs=["t"], params=["p"])
def square(t, p):
    return p**2 + 0 * t


P_STAR = np.array([2.0, 6.0])
BOX = {"L1": (0.0, 10.0), "L2": (0.0, 20.0)}
BOX0 = np.array([BOX["L1"], BOX["L2"]])


# --- the oracle ------------------------------------------------------------------------
def f_float(points, theta):
    """(P, N) model values and sqrt arguments at float points (P, 2) and angles (N,)."""
    L1, L2 = points[:, :1], points[:, 1:]
    g = L2**2 - (L1 * np.sin(theta))**2
    return L1 * np.cos(theta) + np.sqrt(np.maximum(g, 0.0)), g


def f_exact(theta, L1, L2):
    """The model at one point, exactly enough (200 bits); None outside its domain."""
    th, a, b = mpf(float(theta)), mpf(float(L1)), mpf(float(L2))
    g = b * b - (a * mpmath.sin(th))**2
    if g < 0:
        return None
    return a * mpmath.cos(th) + mpmath.sqrt(g)


def satisfied_exact(point, theta, y_lo, y_hi):
    """Per measurement: is y_lo_k <= f(theta_k, point) <= y_hi_k, exactly (bounds given
    as floats or mpf)."""
    out = []
    for t, lo, hi in zip(theta, y_lo, y_hi):
        v = f_exact(t, point[0], point[1])
        out.append(v is not None and mpf(lo) <= v <= mpf(hi))
    return np.array(out)


def exact_targets(data):
    """The exact [y_k - e_hi_k, y_k - e_lo_k] of data given as doubles (200-bit mpf
    differences of doubles are exact), or the interval data themselves: not Data's
    rounded targets."""
    if data.y is None:
        return list(data.y_lo), list(data.y_hi)
    e_lo, e_hi = data.error
    assert np.array_equal(e_lo.lo, e_lo.hi) and np.array_equal(e_hi.lo, e_hi.hi)
    y = [mpf(float(v)) for v in data.y]
    return ([v - mpf(float(e)) for v, e in zip(y, e_hi.lo)],
            [v - mpf(float(e)) for v, e in zip(y, e_lo.lo)])


def check_inner_points(points, theta, data, q=0, tol=1e-9):
    """Every point satisfies at least N - q constraints, with a tolerance in floats."""
    f, g = f_float(points, theta)
    margin = tol * (1.0 + np.abs(data.y_lo) + np.abs(data.y_hi))
    ok = (g >= -tol * (1.0 + points[:, 1:]**2)) & (f >= data.y_lo - margin) & \
         (f <= data.y_hi + margin)
    n_ok = ok.sum(axis=1)
    bad = np.flatnonzero(n_ok < data.n - q)
    assert bad.size == 0, (f"{bad.size} inner points violate constraints, e.g. "
                           f"{points[bad[0]].tolist()} satisfies {n_ok[bad[0]]} of {data.n}")


def check_inner_corners_exact(boxes, theta, data, q=0):
    """The corners of (closed) inner boxes satisfy at least N - q constraints of the exact
    data, exactly."""
    lo, hi = exact_targets(data)
    for box in boxes:
        for c in ((0, 0), (0, 1), (1, 0), (1, 1)):
            point = (box[0, c[0]], box[1, c[1]])
            n_ok = int(satisfied_exact(point, theta, lo, hi).sum())
            assert n_ok >= data.n - q, (f"corner {point} of inner box {box.tolist()} "
                                        f"satisfies only {n_ok} of {data.n} constraints")


def inside_any(points, boxes):
    """(P,) mask: the point lies in some closed box."""
    if boxes.shape[0] == 0:
        return np.zeros(points.shape[0], dtype=bool)
    p = points[:, None, :]
    return np.all((boxes[None, :, :, 0] <= p) & (p <= boxes[None, :, :, 1]), axis=2).any(axis=1)


def contains(boxes, point):
    return bool(inside_any(np.asarray(point, dtype=float)[None, :], boxes)[0])


def check_outside_points(points, theta, data, q=0):
    """Every point violates more than q constraints: decided in floats where the violation
    is far above the rounding noise, exactly (mpmath) otherwise."""
    f, g = f_float(points, theta)
    viol = np.maximum(data.y_lo - f, f - data.y_hi)
    surely = (viol > 1e-6 * (1.0 + np.abs(f))) | (g < -1e-9 * (1.0 + points[:, 1:]**2))
    unsure = np.flatnonzero(surely.sum(axis=1) <= q)
    for i in unsure:
        n_ok = int(satisfied_exact(points[i], theta, data.y_lo, data.y_hi).sum())
        assert data.n - n_ok > q, (f"point {points[i].tolist()} outside every outer box "
                                   f"satisfies {n_ok} of {data.n} constraints (q={q}): "
                                   "a feasible point is missing from the outer approximation")
    return len(unsure)


def sample_in_boxes(boxes, k, rng):
    """k uniform points in each box, (M*k, n)."""
    if boxes.shape[0] == 0:
        return np.zeros((0, boxes.shape[1]))
    lo = np.repeat(boxes[:, :, 0], k, axis=0)
    hi = np.repeat(boxes[:, :, 1], k, axis=0)
    return lo + (hi - lo) * rng.random(lo.shape)


def eps_of(res) -> np.ndarray:
    """The widths of res.eps in the order of res.params."""
    return np.array([res.eps[p] for p in res.params])


def outside_samples(res, rng, n_uniform=2000, per_box=6):
    """Points of the initial box outside every outer box, many of them close to it."""
    outer = res.outer
    pts = [BOX0[:, 0] + (BOX0[:, 1] - BOX0[:, 0]) * rng.random((n_uniform, 2))]
    if outer.shape[0]:
        grown = outer.copy()
        pad = 2 * eps_of(res)
        grown[:, :, 0] -= pad
        grown[:, :, 1] += pad
        pts.append(sample_in_boxes(grown, per_box, rng))
        h = res.hull()
        hull = np.array([h["L1"], h["L2"]])
        w = hull[:, 1] - hull[:, 0] + 4 * eps_of(res)
        pts.append(hull[:, 0] - 2 * eps_of(res) + w * rng.random((500, 2)))
    pts = np.concatenate(pts)
    pts = pts[np.all((pts >= BOX0[:, 0]) & (pts <= BOX0[:, 1]), axis=1)]
    return pts[~inside_any(pts, outer)]


# --- data ------------------------------------------------------------------------------
def make_data(seed, n=30, kind="symmetric", E=0.5, p=P_STAR):
    """Crank data from p with errors strictly inside their bounds, checked exactly."""
    rng = np.random.default_rng(seed)
    theta = np.sort(rng.uniform(0.0, 2 * np.pi, n))
    f = np.asarray(x_c(theta, p[0], p[1]), dtype=float)
    if kind == "symmetric":
        e = E * (1 - 1e-9) * (2 * rng.random(n) - 1)
        error = E
        e_lo, e_hi = np.full(n, -E), np.full(n, E)
    elif kind == "paper":                     # 0.5 * rand, e in [0, 0.5]
        e = 0.5 * rng.random(n)
        error = (0.0, 0.5)
        e_lo, e_hi = np.zeros(n), np.full(n, 0.5)
    elif kind == "asymmetric":
        e = -0.3 + 0.5 * (1 - 1e-9) * rng.random(n) + 1e-10
        error = (-0.3, 0.2)
        e_lo, e_hi = np.full(n, -0.3), np.full(n, 0.2)
    elif kind == "per_k":
        E_k = 0.1 + 0.6 * rng.random(n)
        e = E_k * (1 - 1e-9) * (2 * rng.random(n) - 1)
        error = E_k
        e_lo, e_hi = -E_k, E_k
    else:
        raise AssertionError(kind)
    y = f + e
    # test-side sanity: p really is consistent with the data as the user states them
    for k in range(n):
        r = mpf(float(y[k])) - f_exact(theta[k], p[0], p[1])
        assert mpf(float(e_lo[k])) <= r <= mpf(float(e_hi[k])), (seed, k)
    return theta, y, Data(inputs={"theta": theta}, y=y, error=error)


def make_data_at_bounds(seed, n=25, E=0.3):
    """Errors of exactly +-E (up to the last ulp): p* on the boundary of the feasible set."""
    rng = np.random.default_rng(seed)
    theta = np.sort(rng.uniform(0.0, 2 * np.pi, n))
    sign = rng.choice([-1.0, 1.0], n)
    y = np.empty(n)
    for k in range(n):
        fk = f_exact(theta[k], *P_STAR)
        yk = float(fk + sign[k] * E)
        # the float nearest to f + sign*E may overshoot by an ulp: step back inside
        while abs(mpf(yk) - fk) > E:
            yk = float(np.nextafter(yk, -np.inf if sign[k] > 0 else np.inf))
        y[k] = yk
    return theta, y, Data(inputs={"theta": theta}, y=y, error=E)


def run(data, box=BOX, eps=1e-2, **kw):
    return feasible_set(x_c, data, box=box, eps=eps, **kw)


@pytest.fixture(scope="module")
def paper():
    theta, y, data = make_data(0, n=30, kind="paper")
    return theta, data, run(data, eps=1e-2)


# --- 1. the guarantee: p* is in the outer approximation ---------------------------------
@pytest.mark.parametrize("kind", ["symmetric", "paper", "asymmetric", "per_k"])
@pytest.mark.parametrize("seed", range(4))
def test_true_parameter_in_outer(kind, seed):
    theta, y, data = make_data(seed, n=25, kind=kind)
    res = run(data, eps=2e-2)
    assert res.status == "complete"
    assert not res.is_empty
    assert contains(res.outer, P_STAR), res


@pytest.mark.parametrize("seed", range(4))
def test_true_parameter_in_outer_with_errors_at_the_bounds(seed):
    theta, y, data = make_data_at_bounds(seed)
    assert satisfied_exact(P_STAR, theta, data.y_lo, data.y_hi).all()   # test sanity
    res = run(data, eps=1e-2)
    assert contains(res.outer, P_STAR), res


@pytest.mark.parametrize("seed", range(3))
def test_true_parameter_in_outer_other_truths(seed):
    rng = np.random.default_rng(100 + seed)
    p = np.array([rng.uniform(0.5, 3.0), rng.uniform(4.0, 9.0)])
    theta, y, data = make_data(seed, n=20, kind="paper", p=p)
    res = run(data, eps=2e-2)
    assert contains(res.outer, p), (p, res)


@pytest.mark.parametrize("seed", range(3))
def test_true_parameter_in_outer_with_uncertain_inputs(seed):
    rng = np.random.default_rng(seed)
    n, d = 20, 0.02
    theta = np.sort(rng.uniform(0.0, 2 * np.pi, n))
    true_theta = theta + d * (1 - 1e-6) * (2 * rng.random(n) - 1)
    noise = 0.1 * (1 - 1e-9) * (2 * rng.random(n) - 1)
    y = np.asarray(x_c(true_theta, *P_STAR), dtype=float) + noise
    th_iv = iv.IntervalArray(theta - d, theta + d)
    assert np.all((th_iv.lo <= true_theta) & (true_theta <= th_iv.hi))
    data = Data(inputs={"theta": th_iv}, y=y, error=0.1)
    res = run(data, eps=2e-2)
    assert contains(res.outer, P_STAR), res
    # inner points: some angle in each [theta_k] fits the measurement (sampled ranges)
    pts = sample_in_boxes(res.inner, 3, rng)[:200]
    grid = np.linspace(th_iv.lo, th_iv.hi, 101)                   # (101, N)
    for p in pts:
        f, _ = f_float(p[None, :], grid.ravel())
        f = f.reshape(grid.shape)
        tol = 1e-5
        assert np.all((f.min(axis=0) <= data.y_hi + tol) & (f.max(axis=0) >= data.y_lo - tol)), p


@pytest.mark.parametrize("seed", range(3))
def test_true_parameter_in_outer_with_interval_data(seed):
    theta, y, _ = make_data(seed, n=25, kind="paper")
    data = Data(inputs={"theta": theta}, y_lo=y - 0.5, y_hi=y)
    res = run(data, eps=2e-2)
    assert contains(res.outer, P_STAR), res
    check_inner_corners_exact(res.inner[:20], theta, data)


def test_parameter_the_model_does_not_use():
    """A parameter absent from the expression is an error naming it (issue 16): its axis
    would be bisected to eps all along the boundary for nothing, until the budget ends."""
    @model(inputs=["t"], params=["a", "b"])
    def only_a(t, a, b):
        return a * t

    t = np.array([1.0, 2.0, 3.0])
    data = Data(inputs={"t": t}, y=2.0 * t, error=0.1)
    with pytest.raises(ValueError, match=r"\['b'\] do not occur in the model"):
        feasible_set(only_a, data, box={"a": (0.0, 5.0), "b": (-1.0, 1.0)}, eps=1e-2)


# --- 2. inner is inner, 3. outside is outside ---------------------------------------------
@pytest.mark.parametrize("kind, seed, eps", [("paper", 0, 1e-2), ("symmetric", 1, 3e-3),
                                             ("asymmetric", 2, 1e-2), ("per_k", 3, 1e-2)])
def test_inner_points_satisfy_every_constraint(kind, seed, eps):
    theta, y, data = make_data(seed, n=20, kind=kind)
    res = run(data, eps=eps)
    assert res.inner.shape[0] > 0
    rng = np.random.default_rng(seed)
    check_inner_points(sample_in_boxes(res.inner, 20, rng), theta, data)
    check_inner_corners_exact(res.inner[:40], theta, data)


@pytest.mark.parametrize("kind, seed, eps", [("paper", 0, 1e-2), ("symmetric", 1, 3e-3),
                                             ("asymmetric", 2, 1e-2)])
def test_points_outside_outer_violate_a_constraint(kind, seed, eps):
    theta, y, data = make_data(seed, n=20, kind=kind)
    res = run(data, eps=eps)
    pts = outside_samples(res, np.random.default_rng(seed))
    assert pts.shape[0] > 1000
    check_outside_points(pts, theta, data)


def test_boxes_are_a_paving_of_part_of_the_initial_box(paper):
    theta, data, res = paper
    for boxes in (res.inner, res.boundary):
        assert boxes.ndim == 3 and boxes.shape[1:] == (2, 2)
        assert np.isfinite(boxes).all()
        assert np.all(boxes[:, :, 0] <= boxes[:, :, 1])
        assert np.all(boxes[:, :, 0] >= BOX0[:, 0]) and np.all(boxes[:, :, 1] <= BOX0[:, 1])
    assert np.all((res.boundary[:, :, 1] - res.boundary[:, :, 0]) <= eps_of(res))
    assert np.array_equal(res.outer, np.concatenate([res.inner, res.boundary]))
    # boxes of a paving do not overlap: their volumes add up to at most the hull's
    h = res.hull()
    hull_vol = (h["L1"][1] - h["L1"][0]) * (h["L2"][1] - h["L2"][0])
    assert res.volume()["outer"] <= hull_vol * (1 + 1e-12)


def test_point_box():
    theta, y, data = make_data(0, n=20, kind="symmetric")
    res = run(data, box={"L1": (2.0, 2.0), "L2": (6.0, 6.0)})
    assert contains(res.outer, P_STAR)
    far = run(data, box={"L1": (2.0, 2.0), "L2": (7.0, 7.0)})
    assert far.is_empty and far.status == "complete"


# --- 4. empty sets ---------------------------------------------------------------------
def test_error_bound_much_smaller_than_the_noise_is_empty():
    theta, y, _ = make_data(0, n=30, kind="paper")
    res = run(Data(inputs={"theta": theta}, y=y, error=1e-3), eps=1e-2)
    assert res.is_empty and res.status == "complete"
    assert res.inner.shape == (0, 2, 2) and res.boundary.shape == (0, 2, 2)
    assert res.outer.shape == (0, 2, 2)
    assert res.hull() == {"L1": None, "L2": None}
    assert res.volume() == {"inner": 0.0, "boundary": 0.0, "outer": 0.0}
    assert res.components() == []


def test_box_far_from_the_truth_is_empty():
    theta, y, data = make_data(1, n=30, kind="symmetric")
    res = run(data, box={"L1": (5.0, 6.0), "L2": (15.0, 16.0)})
    assert res.is_empty and res.status == "complete"


def test_model_undefined_on_the_whole_box_is_empty_not_a_crash():
    theta = np.linspace(0.0, np.pi, 21)           # includes sin(theta) = 1
    data = Data(inputs={"theta": theta}, y=np.zeros(21), error=100.0)
    res = run(data, box={"L1": (5.0, 6.0), "L2": (1.0, 2.0)})   # L2 < L1: sqrt(<0)
    assert res.is_empty and res.status == "complete"
    assert "empty" in repr(res)


# --- 5. outliers -----------------------------------------------------------------------
@pytest.fixture(scope="module")
def with_outliers():
    theta, y, _ = make_data(5, n=30, kind="symmetric", E=0.3)
    y = y.copy()
    y[[4, 17]] += 10.0                                   # two wrong measurements
    data = Data(inputs={"theta": theta}, y=y, error=0.3)
    runs = {q: run(data, eps=2e-2, outliers=q) for q in (0, 2, 3)}
    return theta, data, runs


def test_outliers_zero_excludes_the_truth(with_outliers):
    theta, data, runs = with_outliers
    res = runs[0]
    assert res.is_empty or not contains(res.outer, P_STAR)


@pytest.mark.parametrize("q", [2, 3])
def test_outliers_tolerated_contain_the_truth(with_outliers, q):
    theta, data, runs = with_outliers
    assert runs[q].status == "complete"
    assert contains(runs[q].outer, P_STAR), runs[q]
    assert runs[q].meta["outliers"] == q


@pytest.mark.parametrize("q", [2, 3])
def test_outliers_inner_and_outside(with_outliers, q):
    theta, data, runs = with_outliers
    res = runs[q]
    rng = np.random.default_rng(q)
    check_inner_points(sample_in_boxes(res.inner, 10, rng), theta, data, q=q)
    check_inner_corners_exact(res.inner[:15], theta, data, q=q)
    check_outside_points(outside_samples(res, rng, n_uniform=1000, per_box=3), theta, data, q=q)


def test_more_outliers_never_shrink_the_set(with_outliers):
    theta, data, runs = with_outliers
    small, big = runs[2], runs[3]
    # S(2) is inside S(3): inner(2) (inside S(2)) is covered by outer(3) (covers S(3))
    rng = np.random.default_rng(0)
    pts = np.concatenate([sample_in_boxes(small.inner, 10, rng),
                          small.inner[:, :, 0], small.inner[:, :, 1]])
    assert inside_any(pts, big.outer).all()
    assert inside_any(np.array([P_STAR]), small.outer).all()

    def hull(boxes):
        return boxes[:, :, 0].min(axis=0), boxes[:, :, 1].max(axis=0)
    lo2, hi2 = hull(small.inner)
    lo3, hi3 = hull(big.outer)
    assert np.all(lo3 <= lo2) and np.all(hi2 <= hi3)
    # the hulls of the outer approximations, up to the undecided eps-boxes
    lo2, hi2 = hull(small.outer)
    assert np.all(lo3 <= lo2 + 2 * eps_of(small)) and np.all(hi2 - 2 * eps_of(small) <= hi3)
    assert big.volume()["outer"] >= small.volume()["inner"]


# --- 6. budget -------------------------------------------------------------------------
@pytest.mark.parametrize("max_boxes", [1, 10, 60])
def test_budget_exhausted_keeps_the_guarantee(max_boxes):
    theta, y, data = make_data(2, n=20, kind="paper")
    res = run(data, eps=1e-3, max_boxes=max_boxes)
    assert res.status == "budget_exhausted"
    assert contains(res.outer, P_STAR)
    assert res.meta["max_boxes"] == max_boxes and res.meta["limit"] == "max_boxes"
    rng = np.random.default_rng(max_boxes)
    check_inner_points(sample_in_boxes(res.inner, 10, rng), theta, data)
    check_outside_points(outside_samples(res, rng, n_uniform=1000, per_box=3), theta, data)
    assert "budget_exhausted" in repr(res)


# --- 7. determinism --------------------------------------------------------------------
def test_deterministic():
    theta, y, data = make_data(3, n=20, kind="paper")
    a = run(data, eps=1e-2)
    b = run(Data(inputs={"theta": theta.copy()}, y=y.copy(), error=(0.0, 0.5)), eps=1e-2)
    assert np.array_equal(a.inner, b.inner)
    assert np.array_equal(a.boundary, b.boundary)
    assert a.status == b.status
    assert {k: v for k, v in a.meta.items()} == {k: v for k, v in b.meta.items()}


# --- 8. progress -----------------------------------------------------------------------
def test_callback_progress_and_silence(capsys):
    theta, y, data = make_data(4, n=20, kind="paper")
    infos = []
    res = run(data, eps=1e-2, callback=infos.append)
    assert len(infos) >= 2
    assert [i["step"] for i in infos] == list(range(1, len(infos) + 1))
    for key in ("inner", "boundary", "frontier", "processed", "seconds"):
        assert all(key in i for i in infos), key
    for key in ("inner", "boundary", "processed", "seconds"):
        values = [i[key] for i in infos]
        assert values == sorted(values), key
    processed = [i["processed"] for i in infos]
    assert all(a < b for a, b in zip(processed, processed[1:]))
    last = infos[-1]
    assert last["frontier"] == 0
    assert last["inner"] == res.inner.shape[0] and last["boundary"] == res.boundary.shape[0]
    assert res.meta["steps"] == last["step"] and res.meta["boxes_processed"] == last["processed"]
    out = capsys.readouterr()
    assert out.out == "" and out.err == ""
    run(data, eps=1e-2)                                 # no callback: silent
    out = capsys.readouterr()
    assert out.out == "" and out.err == ""


def test_callback_exception_propagates():
    theta, y, data = make_data(4, n=20, kind="paper")

    def stop(info):
        raise KeyboardInterrupt
    with pytest.raises(KeyboardInterrupt):
        run(data, eps=1e-2, callback=stop)


# --- 9. summaries ----------------------------------------------------------------------
def test_hull_contains_truth(paper):
    theta, data, res = paper
    h = res.hull()
    assert set(h) == {"L1", "L2"}
    for j, p in enumerate(("L1", "L2")):
        lo, hi = h[p]
        assert isinstance(lo, float) and isinstance(hi, float)
        assert lo <= P_STAR[j] <= hi
        assert lo == res.outer[:, j, 0].min() and hi == res.outer[:, j, 1].max()
        assert BOX0[j, 0] <= lo <= hi <= BOX0[j, 1]


def test_volume_consistency(paper):
    theta, data, res = paper

    def vol(b):
        return float(np.sum(np.prod(b[:, :, 1] - b[:, :, 0], axis=1)))
    v = res.volume()
    assert v["inner"] == pytest.approx(vol(res.inner), rel=1e-12)
    assert v["boundary"] == pytest.approx(vol(res.boundary), rel=1e-12)
    assert v["outer"] == pytest.approx(vol(res.outer), rel=1e-12)
    assert v["outer"] == pytest.approx(v["inner"] + v["boundary"], rel=1e-12)
    assert 0 < v["inner"] <= v["outer"]


def test_two_components():
    rng = np.random.default_rng(0)
    n = 12
    y = 4.0 + 0.1 * (1 - 1e-9) * (2 * rng.random(n) - 1)
    data = Data(inputs={"t": np.zeros(n)}, y=y, error=0.1)
    res = feasible_set(square, data, box={"p": (-5.0, 5.0)}, eps=1e-3)
    assert res.status == "complete"
    comps = res.components()
    assert len(comps) == 2
    assert sum(c.shape[0] for c in comps) == res.n_boxes
    near = sorted(float(c[:, 0, 0].min()) for c in comps)
    assert near[0] < 0 < near[1]
    for c, p in zip(sorted(comps, key=lambda c: c[:, 0, 0].min()), (-2.0, 2.0)):
        assert contains(c, [p])
        assert np.all(np.abs(c[:, 0, :] - p) < 0.1)
    # outside is outside in 1-d as well: |p^2 - y_k| > 0.1 for some k
    pts = np.linspace(-5, 5, 20001)
    pts = pts[~inside_any(pts[:, None], res.outer)]
    for p in pts:
        fk = mpf(float(p))**2
        assert any(fk < mpf(float(lo)) or fk > mpf(float(hi))
                   for lo, hi in zip(data.y_lo, data.y_hi)), p


def test_components_of_a_connected_set(paper):
    theta, data, res = paper
    comps = res.components()
    assert len(comps) >= 1
    assert sum(c.shape[0] for c in comps) == res.n_boxes
    assert [c.shape[0] for c in comps] == sorted((c.shape[0] for c in comps), reverse=True)
    assert contains(comps[0], P_STAR)


# --- 10. persistence -------------------------------------------------------------------
def test_save_load_round_trip(paper, tmp_path):
    theta, data, res = paper
    path = tmp_path / "fs.npz"
    res.save(path)
    assert sorted(os.listdir(tmp_path)) == ["fs.npz"]          # no temp file left behind
    back = FeasibleSet.load(path)
    assert np.array_equal(back.inner, res.inner) and np.array_equal(back.boundary, res.boundary)
    assert back.params == res.params
    assert back.status == res.status
    assert back.eps == res.eps
    assert back.time == res.time
    assert np.array_equal(back.box, res.box)
    # load adds the writer's version to meta; everything else comes back unchanged
    assert {k: v for k, v in back.meta.items() if k != "boundfit_version"} == res.meta
    assert isinstance(back.meta["boundfit_version"], str)
    assert repr(back) == repr(res)
    res.save(str(path))                                        # str paths, overwriting
    assert np.array_equal(FeasibleSet.load(str(path)).outer, res.outer)


def test_save_relative_path_and_any_suffix(paper, tmp_path, monkeypatch):
    theta, data, res = paper
    monkeypatch.chdir(tmp_path)
    res.save("result.fs")
    assert os.listdir(tmp_path) == ["result.fs"]
    assert np.array_equal(FeasibleSet.load("result.fs").outer, res.outer)


def test_save_load_empty(tmp_path):
    theta, y, _ = make_data(0, n=20, kind="paper")
    res = run(Data(inputs={"theta": theta}, y=y, error=1e-3))
    assert res.is_empty
    res.save(tmp_path / "empty.npz")
    back = FeasibleSet.load(tmp_path / "empty.npz")
    assert back.is_empty and back.inner.shape == (0, 2, 2) and back.boundary.shape == (0, 2, 2)
    assert back.status == "complete"


@pytest.mark.parametrize("content", ["garbage", "truncated", "other_npz", "npy", "bad_json"])
def test_load_corrupted_file_raises_clear_error(paper, tmp_path, content):
    theta, data, res = paper
    path = tmp_path / "bad.npz"
    if content == "garbage":
        path.write_bytes(b"this is not a feasible set" * 10)
    elif content == "truncated":
        res.save(tmp_path / "good.npz")
        raw = (tmp_path / "good.npz").read_bytes()
        path.write_bytes(raw[: len(raw) // 2])
    elif content == "other_npz":
        with open(path, "wb") as f:
            np.savez(f, a=np.zeros(3))
    elif content == "npy":
        with open(path, "wb") as f:
            np.save(f, np.zeros(3))
    elif content == "bad_json":
        with open(path, "wb") as f:
            np.savez(f, inner=res.inner, boundary=res.boundary, box=res.box,
                     meta=np.array("{not json"))
    with pytest.raises(ValueError, match="not a boundfit feasible-set file"):
        FeasibleSet.load(path)


def test_load_wrong_format_version(paper, tmp_path):
    theta, data, res = paper
    path = tmp_path / "v.npz"
    res.save(path)
    with np.load(path) as z:
        parts = {k: z[k] for k in z.files}
    meta = json.loads(str(parts["meta"]))
    meta["format_version"] = 999
    parts["meta"] = np.array(json.dumps(meta))
    with open(path, "wb") as f:
        np.savez(f, **parts)
    with pytest.raises(ValueError, match="not a boundfit feasible-set file"):
        FeasibleSet.load(path)


def test_load_missing_file(tmp_path):
    with pytest.raises(FileNotFoundError):
        FeasibleSet.load(tmp_path / "nope.npz")


def test_save_into_missing_directory_leaves_nothing(paper, tmp_path):
    theta, data, res = paper
    with pytest.raises(OSError):
        res.save(tmp_path / "no" / "such" / "dir" / "fs.npz")
    assert os.listdir(tmp_path) == []


def test_failed_save_keeps_the_old_file_and_leaves_no_temp(paper, tmp_path, monkeypatch):
    theta, data, res = paper
    path = tmp_path / "fs.npz"
    res.save(path)
    before = path.read_bytes()

    def boom(*args, **kwargs):
        raise OSError("disk full")
    monkeypatch.setattr(np, "savez_compressed", boom)
    with pytest.raises(OSError, match="disk full"):
        res.save(path)
    assert os.listdir(tmp_path) == ["fs.npz"]
    assert path.read_bytes() == before
    assert zipfile.is_zipfile(path)


# --- 11. plot --------------------------------------------------------------------------
def _n_rects(ax):
    return sum(len(c.get_paths()) for c in ax.collections)


def test_plot(paper):
    import matplotlib.pyplot as plt
    from matplotlib.axes import Axes
    theta, data, res = paper
    try:
        ax = res.plot()
        assert isinstance(ax, Axes)
        assert _n_rects(ax) == res.n_boxes
        assert ax.get_xlabel() == "L1" and ax.get_ylabel() == "L2"
        x0, x1 = ax.get_xlim()
        assert x0 <= res.hull()["L1"][0] and res.hull()["L1"][1] <= x1
        fig, ax2 = plt.subplots()
        assert res.plot(ax=ax2, dims=("L2", "L1")) is ax2
        assert ax2.get_xlabel() == "L2" and ax2.get_ylabel() == "L1"
        assert _n_rects(ax2) == res.n_boxes
    finally:
        plt.close("all")


@pytest.mark.parametrize("dims", [("L1", "L3"), ("L1",), ("L1", "L2", "L1"), ("x", "y")])
def test_plot_dims_validation(paper, dims):
    import matplotlib.pyplot as plt
    theta, data, res = paper
    try:
        with pytest.raises(ValueError, match="dims"):
            res.plot(dims=dims)
    finally:
        plt.close("all")


def test_plot_empty():
    import matplotlib.pyplot as plt
    theta, y, _ = make_data(0, n=20, kind="paper")
    res = run(Data(inputs={"theta": theta}, y=y, error=1e-3))
    try:
        ax = res.plot()
        assert _n_rects(ax) == 0
    finally:
        plt.close("all")


# --- 12. repr --------------------------------------------------------------------------
def test_repr(paper):
    theta, data, res = paper
    r = repr(res)
    assert res.status in r
    assert f"{res.inner.shape[0]} inner" in r and f"{res.boundary.shape[0]} boundary" in r
    assert "L1" in r and "L2" in r


def test_repr_empty_names_status_and_counts():
    theta, y, _ = make_data(0, n=20, kind="paper")
    res = run(Data(inputs={"theta": theta}, y=y, error=1e-3))
    r = repr(res)
    assert "complete" in r and "0 inner" in r and "0 boundary" in r and "empty" in r


# --- 13. bad input ---------------------------------------------------------------------
THETA = np.linspace(0, 1, 5)
Y = np.ones(5)


@pytest.mark.parametrize("kwargs, exc, match", [
    (dict(inputs={"theta": THETA}, y=[1, 1, np.nan, 1, 1], error=0.5), ValueError,
     r"y has a non-finite value .*nan.* at measurement 2"),
    (dict(inputs={"theta": THETA}, y=[1, 1, np.inf, 1, 1], error=0.5), ValueError,
     "y has a non-finite"),
    (dict(inputs={"theta": [0, np.nan, 0, 0, 0]}, y=Y, error=0.5), ValueError,
     r"input 'theta' has a non-finite"),
    (dict(inputs={"theta": THETA[:4]}, y=Y, error=0.5), ValueError,
     r"input 'theta' has 4 values for 5 measurements"),
    (dict(inputs={"theta": iv.IntervalArray(THETA[:3])}, y=Y, error=0.5), ValueError,
     r"input 'theta' has 3 values for 5 measurements"),
    (dict(inputs={"theta": THETA}, y_lo=[0, 0, 2, 0, 0], y_hi=Y), ValueError,
     r"y_lo > y_hi at measurement 2"),
    (dict(inputs={"theta": THETA}, y_lo=Y[:4], y_hi=Y), ValueError, "different lengths"),
    (dict(inputs={"theta": THETA}, y_lo=[0, 0, np.nan, 0, 0], y_hi=Y), ValueError,
     "y_lo has a non-finite"),
    (dict(inputs={"theta": THETA}, y=Y, error=-0.1), ValueError, "error bounds must be >= 0"),
    (dict(inputs={"theta": THETA}, y=Y, error=[0.1, 0.1, -0.1, 0.1, 0.1]), ValueError,
     r"error bounds must be >= 0.*measurement 2"),
    (dict(inputs={"theta": THETA}, y=Y, error=np.nan), ValueError, "error must be finite"),
    (dict(inputs={"theta": THETA}, y=Y, error=[0.1, 0.2]), ValueError,
     "error bounds have 2 values for 5 measurements"),
    (dict(inputs={"theta": THETA}, y=Y, error=(0.5, 0.0)), ValueError,
     "error lower bound > upper bound"),
    (dict(inputs={"theta": THETA}, y=Y, error=(0.0, np.inf)), ValueError,
     "error upper bound must be finite"),
    (dict(inputs={"theta": THETA}, y=Y, error=(0.0, 0.1, 0.2)), ValueError, r"pair \(e_lo, e_hi\)"),
    (dict(inputs={"theta": THETA}, y=Y, error=0.1, y_lo=Y), ValueError, "not both"),
    (dict(inputs={"theta": THETA}, y_lo=Y), ValueError, "both y_lo and y_hi"),
    (dict(inputs={"theta": THETA}, y_lo=Y, y_hi=Y, error=0.1), ValueError, "error applies to y"),
    (dict(inputs={}, y=[], error=0.1), ValueError, "no measurements"),
    (dict(inputs={"theta": THETA}, y=["a"] * 5, error=0.1), TypeError, "y must be real numbers"),
    (dict(inputs={"theta": THETA}, y=np.ones((5, 1, 1)), error=0.1), ValueError, "1-d"),
])
def test_bad_data(kwargs, exc, match):
    with pytest.raises(exc, match=match):
        Data(**kwargs)


GOOD = Data(inputs={"theta": THETA}, y=np.asarray(x_c(THETA, 2.0, 6.0), dtype=float), error=0.5)


@pytest.mark.parametrize("kwargs, exc, match", [
    (dict(box={"L1": (0, np.inf), "L2": (0, 20)}), ValueError,
     r"range of 'L1' must be finite"),
    (dict(box={"L1": (-np.inf, 1), "L2": (0, 20)}), ValueError, "must be finite"),
    (dict(box={"L1": (0, np.nan), "L2": (0, 20)}), ValueError, "must be finite"),
    (dict(box={"L1": (0, 10), "L2": (20, 0)}), ValueError, r"range of 'L2' is inverted"),
    (dict(box={"L1": (0, 10), "L2": (0, 20), "L3": (0, 1)}), ValueError,
     r"unknown parameter\(s\) \['L3'\]"),
    (dict(box={"L1": (0, 10)}), ValueError, r"no range given for parameter\(s\) \['L2'\]"),
    (dict(box={"L1": (0, 10), "L2": 5}), ValueError, "must be a pair of numbers"),
    (dict(box={"L1": (0, 10), "L2": (0, 1, 2)}), ValueError, "must be a pair of numbers"),
    (dict(box=[(0, 10), (0, 20)]), TypeError, "box must be a dict"),
    (dict(eps=0), ValueError, "eps must be a positive number"),
    (dict(eps=-1e-3), ValueError, "eps must be a positive number"),
    (dict(eps=np.nan), ValueError, "eps must be a positive number"),
    (dict(eps=np.inf), ValueError, "eps must be a positive number"),
    (dict(eps="small"), ValueError, "eps must be a positive number"),
    (dict(outliers=5), ValueError,
     r"outliers=5 must be less than the number of measurements \(5\)"),
    (dict(outliers=50), ValueError, "must be less than the number of measurements"),
    (dict(outliers=-1), ValueError, "outliers must be an integer >= 0"),
    (dict(outliers=1.5), ValueError, "outliers must be an integer >= 0"),
    (dict(outliers=True), ValueError, "outliers must be an integer >= 0"),
    (dict(max_boxes=0), ValueError, "max_boxes must be a positive integer"),
    (dict(max_boxes=10.5), ValueError, "max_boxes must be a positive integer"),
])
def test_bad_arguments(kwargs, exc, match):
    args = dict(box=BOX, eps=1e-2)
    args.update(kwargs)
    with pytest.raises(exc, match=match):
        feasible_set(x_c, GOOD, **args)


def test_bad_model_and_data_objects():
    with pytest.raises(TypeError, match="must be a boundfit Model"):
        feasible_set(lambda theta, L1, L2: L1, GOOD, box=BOX)
    with pytest.raises(TypeError, match="data must be a boundfit.Data"):
        feasible_set(x_c, {"theta": THETA, "y": Y}, box=BOX)


def test_data_inputs_must_match_the_model():
    wrong = Data(inputs={"angle": THETA}, y=Y, error=0.5)
    with pytest.raises(ValueError, match=r"inputs \['angle'\] differ from the model's \['theta'\]"):
        feasible_set(x_c, wrong, box=BOX)
    extra = Data(inputs={"theta": THETA, "t": THETA}, y=Y, error=0.5)
    with pytest.raises(ValueError, match="differ from the model's"):
        feasible_set(x_c, extra, box=BOX)
    none = Data(y=Y, error=0.5)
    with pytest.raises(ValueError, match="differ from the model's"):
        feasible_set(x_c, none, box=BOX)


def test_vector_model_needs_vector_data():
    @model(inputs=["t"], params=["a"])
    def two(t, a):
        return a * t, a + t
    with pytest.raises(ValueError, match=r"the model has 2 output\(s\) \(y0, y1\) but the data "
                                         r"have 1 value\(s\) per measurement"):
        feasible_set(two, Data(inputs={"t": THETA}, y=Y, error=0.5), box={"a": (0, 1)})


@pytest.mark.parametrize("kwargs, text", [
    (dict(y=[1.0, np.nan], error=0.1), "y has a non-finite value (nan) at measurement 1"),
    (dict(y_lo=[0.0, 2.0], y_hi=[1.0, 1.0]), "y_lo > y_hi at measurement 1 (2.0 > 1.0)"),
    (dict(y=[1.0, 1.0], error=[0.1, -0.1]), "got -0.1 at measurement 1"),
])
def test_bad_data_messages_show_plain_numbers(kwargs, text):
    """Messages quote the offending value as the user wrote it, not numpy's repr
    (np.float64(nan))."""
    with pytest.raises(ValueError) as info:
        Data(**kwargs)
    assert text in str(info.value)


# --- 14. eps below the resolution of the doubles -------------------------------------------
@model(inputs=["t"], params=["p"])
def scaled(t, p):
    return p * t


@pytest.mark.parametrize("eps", [1e-17, 1e-300])
@pytest.mark.parametrize("compiled", [True, False])
def test_eps_below_resolution_stops_with_its_status(eps, compiled, monkeypatch):
    """eps below the spacing of the doubles near the bound 0.9: the box around it cannot be
    halved to eps; it stays boundary, the status says so, and the run ends after a few
    dozen boxes instead of filling max_boxes."""
    if not compiled:
        monkeypatch.setattr(sivia_module, "compile_tape", lambda *args, **kwargs: None)
    data = Data(inputs={"t": [1.0]}, y=[1.0], error=0.1)
    res = feasible_set(scaled, data, box={"p": (0.5, 0.95)}, eps=eps)
    assert res.status == "eps_below_resolution"
    assert res.meta["unsplittable"] >= 1 and res.meta["boxes_processed"] < 200
    wide = res.boundary[(res.boundary[:, 0, 1] - res.boundary[:, 0, 0]) > eps]
    assert wide.shape[0] == res.meta["unsplittable"]
    for lo, hi in wide[:, 0, :]:
        assert np.nextafter(lo, np.inf) == hi           # no double strictly inside
    lo, hi = res.hull()["p"]                            # the outer guarantee, exactly
    assert Fraction(lo) <= 1 - Fraction(0.1) and hi == 0.95
    assert "eps_below_resolution" in repr(res)


def test_boxes_are_halved_across_a_dimension_that_can_be_halved():
    """_bisect: a dimension with no double strictly inside is skipped for another one; a box
    with none is returned as it is; subnormal widths are handled."""
    one_ulp = np.nextafter(1.0, 2.0)
    lo = np.array([[1.0, 0.0], [1.0, 0.0], [0.0, 0.0], [0.0, 0.0]])
    hi = np.array([[one_ulp, 1.0], [one_ulp, 5e-324], [1e-323, 5e-324], [5e-324, 5e-324]])
    halves, stuck = sivia_module._bisect(sivia_module._Boxes(lo, hi), np.ones(2), 1e-400)
    (h_lo, h_hi), (s_lo, s_hi) = (halves.lo, halves.hi), (stuck.lo, stuck.hi)
    np.testing.assert_array_equal(s_lo, lo[[1, 3]])
    np.testing.assert_array_equal(s_hi, hi[[1, 3]])
    # box 0 is halved across its second dimension, box 2 across its first (at 5e-324)
    np.testing.assert_array_equal(h_hi[:2], [[one_ulp, 0.5], [5e-324, 5e-324]])
    np.testing.assert_array_equal(h_lo[2:], [[1.0, 0.5], [5e-324, 0.0]])


# --- 15. the memory budget -------------------------------------------------------------------
def test_max_memory_stops_with_budget_exhausted_and_the_guarantee():
    theta, y, data = make_data(2, n=20, kind="paper")
    probe = run(data, eps=1e-2, max_boxes=1)
    per_box, step = probe.meta["bytes_per_box"], probe.meta["step_bytes"]
    compiled = tape_module._tape is not None and tape_module.rnd.USE_ACCEL
    settled = 6 * 2 * 3 if compiled else 0        # both sides' bits: 20 measurements, 3 bytes
    assert per_box == 96 * 2 + settled and step > 0
    limit = step + 300 * per_box
    res = run(data, eps=1e-3, max_memory=limit)
    assert res.status == "budget_exhausted" and res.meta["limit"] == "max_memory"
    assert res.meta["max_memory"] == limit
    assert res.n_boxes * per_box <= limit                     # held at most the limit
    assert res.n_boxes > 100
    assert contains(res.outer, P_STAR)
    check_inner_corners_exact(res.inner[:30], theta, data)
    rng = np.random.default_rng(0)
    check_outside_points(outside_samples(res, rng, n_uniform=1000, per_box=3), theta, data)


def test_max_memory_below_one_step_keeps_the_whole_box():
    theta, y, data = make_data(2, n=20, kind="paper")
    res = run(data, eps=1e-3, max_memory=1000)
    assert res.status == "budget_exhausted" and res.meta["limit"] == "max_memory"
    np.testing.assert_array_equal(res.boundary, BOX0[None])
    assert res.inner.shape[0] == 0 and res.meta["boxes_processed"] == 0


@pytest.mark.parametrize("value", [None, 0])
def test_max_memory_default_is_half_the_machine_memory(value, monkeypatch, tmp_path):
    theta, y, data = make_data(2, n=20, kind="paper")
    res = run(data, eps=5e-2, max_memory=value)
    physical = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    assert res.meta["max_memory"] == default_max_memory() <= physical // 2
    assert res.status == "complete" and res.meta["limit"] is None
    # without a container limit: half the physical memory; with one below it: half that
    monkeypatch.setattr(sivia_module, "CGROUP_LIMITS", ())
    assert default_max_memory() == int(0.5 * physical)
    limit_file = tmp_path / "memory.max"
    limit_file.write_text(f"{physical // 4}\n")
    monkeypatch.setattr(sivia_module, "CGROUP_LIMITS", (str(tmp_path / "none"), str(limit_file)))
    assert default_max_memory() == int(0.5 * (physical // 4))
    limit_file.write_text("max\n")                    # cgroup v2 without a limit
    assert default_max_memory() == int(0.5 * physical)


@pytest.mark.parametrize("value", [-1, 1.5, "1GB", True, 2.0**40])
def test_bad_max_memory(value):
    with pytest.raises(ValueError, match="max_memory must be a number of bytes"):
        feasible_set(x_c, GOOD, box=BOX, eps=1e-2, max_memory=value)


@model(inputs=["t"], params=["a", "b"])
def line(t, a, b):
    return a * t + b


@pytest.mark.parametrize("compiled", [True, False])
def test_memory_model_bounds_the_measured_peak(compiled, monkeypatch):
    """tracemalloc (which sees numpy's arrays and the C loop's lists of boxes, not the C
    contractor's scratch, which the model takes from Tape.scratch_bytes) measures less than
    the model: the most boxes held at once times bytes_per_box, plus step_bytes. On the C
    path the boxes dominate (the cost per box is what is checked), on the numpy path the
    working memory of a chunk."""
    import tracemalloc
    if compiled and (tape_module._tape is None or not tape_module.rnd.USE_ACCEL):
        pytest.skip("the C contractor is not built")
    if not compiled:
        monkeypatch.setattr(sivia_module, "compile_tape", lambda *args, **kwargs: None)
    rng = np.random.default_rng(0)
    t = np.linspace(0, 3, 5)
    data = Data(inputs={"t": t}, y=t + 2 + rng.uniform(-0.09, 0.09, 5), error=0.1)
    infos = []
    tracemalloc.start()
    try:
        base = tracemalloc.get_traced_memory()[0]
        res = feasible_set(line, data, box={"a": (0, 4), "b": (0, 4)},
                           eps=2e-5 if compiled else 1e-3, callback=infos.append)
        peak = tracemalloc.get_traced_memory()[1] - base
    finally:
        tracemalloc.stop()
    held = max(i["inner"] + i["boundary"] + i["frontier"] for i in infos)
    per_box, step = res.meta["bytes_per_box"], res.meta["step_bytes"]
    assert peak <= held * per_box + step, (peak, held, per_box, step)
    if compiled:
        assert held * per_box > 2 * step and peak > held * per_box / 3


@pytest.mark.parametrize("mv", [False, True])
@pytest.mark.parametrize("case", ["crank", "line"])
def test_numpy_working_memory_model_on_a_full_chunk(case, mv):
    """The numpy contractors on a full chunk of boxes, both sides: tracemalloc's peak is
    below the model (NUMPY_BYTES_PER_ELEMENT * (n + 1) per node and element), and above a
    third of it where the mean value contractor runs (its gradients are the n + 1; without
    it the model is about 4 times too high)."""
    import tracemalloc
    if case == "crank":
        mdl, truth, data = x_c, P_STAR, make_data(0, n=30, kind="symmetric")[2]
    else:
        t = np.linspace(0, 3, 50)
        mdl, truth, data = line, np.array([1.0, 2.0]), Data(inputs={"t": t}, y=t + 2, error=0.1)
    targets = [iv.IntervalArray(data.y_lo.reshape(1, -1), data.y_hi.reshape(1, -1))]
    side = sivia_module._Constraints.make(mdl, data.inputs, targets, 0,
                                          np.full(2, 10.0 if mv else -1.0), compiled=False)
    chunk = min(4096, (1 << 19) // data.n)               # as sivia's
    rng = np.random.default_rng(1)
    half = rng.uniform(1e-3, 0.3, (chunk, 2))
    lo = truth + rng.normal(0, 0.1, (chunk, 2)) - half
    for s in (side, side.complement(data.inner_lo, data.inner_hi)):
        tracemalloc.start()
        try:
            base = tracemalloc.get_traced_memory()[0]
            s.contract(lo, lo + 2 * half, 3, 0.1)
            peak = tracemalloc.get_traced_memory()[1] - base
        finally:
            tracemalloc.stop()
        model_bytes = sivia_module._working_bytes(s, chunk)
        assert peak <= model_bytes, (peak, model_bytes)
        assert peak > model_bytes / (3 if mv else 6), (peak, model_bytes)
