"""global_lsq: guaranteed global least squares by interval branch and bound."""

import math
from fractions import Fraction

import numpy as np
import pytest
from scipy.optimize import least_squares

from boundfit import Data, cos, exp, model, sin, sqrt
from boundfit import interval as iv
from boundfit.estimate.global_lsq import GlobalLSQResult, global_lsq
from paths import needs_tape


def hull_array(res) -> np.ndarray:
    """The (n, 2) array of res.hull(), rows in res.params order."""
    h = res.hull()
    return np.array([h[p] for p in res.params], dtype=float)


@model(inputs=["t"], params=["p"])
def wave(t, p):
    return sin(p * t)


@model(inputs=["t"], params=["p"])
def quartic(t, p):
    return ((p**2 - 4)**2 + 0.5 * p) * t


@model(inputs=["t"], params=["p"])
def square(t, p):
    return p**2 * t


@model(inputs=["t"], params=["a", "b"])
def decay(t, a, b):
    return a * exp(-b * t)


@model(inputs=["theta"], params=["L1", "L2"])
def x_c(theta, L1, L2):
    return L1 * cos(theta) + sqrt(L2**2 - (L1 * sin(theta))**2)


def point_S(m, data, p):
    """S(p) in floats (nan where the model is undefined)."""
    with np.errstate(all="ignore"):
        v = m(**data.inputs, **dict(zip(m.params, np.atleast_1d(p))))
    return float(np.sum((data.y - v) ** 2))


def brute_force(m, data, box, n=400, refine=5):
    """Dense grid over the box, the best grid points refined by LM, clipped to the box."""
    names = m.params
    axes = [np.linspace(*box[k], n if len(names) == 1 else int(np.sqrt(n) * 4))
            for k in names]
    grid = np.stack([g.ravel() for g in np.meshgrid(*axes, indexing="ij")], axis=1)
    S = np.array([point_S(m, data, p) for p in grid])
    S = np.where(np.isfinite(S), S, np.inf)
    lo = np.array([box[k][0] for k in names])
    hi = np.array([box[k][1] for k in names])
    best_p, best_S = grid[np.argmin(S)], S.min()
    for i in np.argsort(S)[:refine]:
        def r(p):
            with np.errstate(all="ignore"):
                v = m(**data.inputs, **dict(zip(names, p)))
            out = data.y - v
            return np.where(np.isfinite(out), out, 1e10)
        x = np.clip(least_squares(r, grid[i], method="lm", xtol=1e-15, ftol=1e-15,
                                  gtol=1e-15).x, lo, hi)
        s = point_S(m, data, x)
        if np.isfinite(s) and s < best_S:
            best_p, best_S = x, s
    return best_p, best_S


def near_a_box(res, p, slack=1e-9):
    scale = res.box[:, 1] - res.box[:, 0]
    return any(np.all((b[:, 0] - slack * scale <= p) & (p <= b[:, 1] + slack * scale))
               for b in res.minimizers)


def check_enclosure(m, data, box, **kw):
    res = global_lsq(m, data, box, **kw)
    p, s = brute_force(m, data, box)
    assert res.status == "complete", res
    assert near_a_box(res, p), (p, res)
    lo, hi = float(res.minimum.lo), float(res.minimum.hi)
    assert lo <= s and s <= hi * (1 + 1e-9) + 1e-300, (s, res)
    assert lo <= res.fx <= hi
    assert res.contains(res.x) or near_a_box(res, res.x)
    return res, p, s


def data_wave():
    t = np.linspace(0, 2, 15)
    y = np.sin(2.5 * t) + np.random.default_rng(1).normal(0, 0.02, t.size)
    return Data(inputs={"t": t}, y=y, error=0.1)


def data_many_minima():
    t = np.linspace(0, 10, 40)
    y = np.sin(2.5 * t) + np.random.default_rng(1).normal(0, 0.02, t.size)
    return Data(inputs={"t": t}, y=y, error=0.1)


def data_quartic():
    t = np.linspace(0.1, 1, 12)
    q = lambda p: (p**2 - 4)**2 + 0.5 * p  # noqa: E731
    P = np.linspace(-3, 3, 200001)
    y = q(P[np.argmin(q(P))]) * t + np.random.default_rng(2).normal(0, 0.01, t.size)
    return Data(inputs={"t": t}, y=y, error=0.1)


# --- proven enclosure against brute force --------------------------------------------------
def test_wave_enclosure_and_local_minimum_rejected():
    data = data_wave()
    res, p, s = check_enclosure(wave, data, {"p": (0, 8)})
    assert abs(res.x[0] - 2.5) < 0.05
    # the second local minimum near p = 6.2 is rejected: no minimiser box near it
    assert all(b[0, 1] < 3 for b in res.minimizers)
    # LM from a far start lands in the local minimum
    far = least_squares(lambda q: data.y - np.sin(q * data.inputs["t"]), [5.0], method="lm")
    assert abs(far.x[0] - 6.2) < 0.05
    assert 2 * far.cost > 1000 * float(res.minimum.hi)


def test_quartic_enclosure_and_local_minimum_rejected():
    data = data_quartic()
    res, p, s = check_enclosure(quartic, data, {"p": (-3, 3)})
    assert res.x[0] < 0                       # global minimum near p = -2
    assert all(b[0, 1] < 0 for b in res.minimizers)
    far = least_squares(lambda q: data.y - ((q**2 - 4)**2 + 0.5 * q) * data.inputs["t"],
                        [3.0], method="lm")
    assert far.x[0] > 1.5                     # the local minimum near p = +2
    assert point_S(quartic, data, far.x) > 10 * float(res.minimum.hi)


def test_decay_two_parameters():
    t = np.linspace(0, 3, 20)
    y = 2.0 * np.exp(-1.3 * t) + np.random.default_rng(3).normal(0, 0.01, t.size)
    data = Data(inputs={"t": t}, y=y, error=0.1)
    res, p, s = check_enclosure(decay, data, {"a": (0, 5), "b": (0, 4)})
    assert np.allclose(res.x, [2.0, 1.3], atol=0.05)


def test_slider_crank_small_enclosure():
    theta = np.linspace(0, 2 * np.pi, 10, endpoint=False)
    y = x_c(theta=theta, L1=2.0, L2=6.0) + np.random.default_rng(4).normal(0, 0.01, 10)
    data = Data(inputs={"theta": theta}, y=y, error=0.1)
    check_enclosure(x_c, data, {"L1": (0, 5), "L2": (0, 10)})


def test_every_global_minimiser_enclosed():
    """S(p) = sum (y - p^2 t)^2 has two global minimisers, +-sqrt(c): both are kept."""
    t = np.linspace(0, 1, 8)
    data = Data(inputs={"t": t}, y=2.25 * t, error=0.1)
    res = global_lsq(square, data, {"p": (-3, 3)})
    assert res.status == "complete"
    assert near_a_box(res, np.array([1.5])) and near_a_box(res, np.array([-1.5]))
    assert float(res.minimum.lo) == 0.0 or float(res.minimum.lo) <= 1e-20
    assert all(abs(abs(b[0].mean()) - 1.5) < 1e-6 for b in res.minimizers)


def test_minimum_on_the_boundary():
    """On p in [3, 8] the minimum of the wave problem is at the face p = 3."""
    data = data_wave()
    res, p, s = check_enclosure(wave, data, {"p": (3, 8)})
    assert near_a_box(res, np.array([3.0]))
    assert abs(res.x[0] - 3.0) < 1e-6


# --- slider crank from no guess -----------------------------------------------------------
def test_slider_crank_from_no_guess():
    theta = np.linspace(0, 2 * np.pi, 30, endpoint=False)
    y = x_c(theta=theta, L1=2.0, L2=6.0) + np.random.default_rng(0).normal(0, 0.01, 30)
    data = Data(inputs={"theta": theta}, y=y, error=0.1)
    res = global_lsq(x_c, data, {"L1": (0, 10), "L2": (0, 20)}, tol=1e-8)
    assert res.status == "complete"
    hull = hull_array(res)
    assert np.all(np.abs(hull - np.array([[2.0], [6.0]])) < 0.01)
    assert np.all(hull[:, 1] - hull[:, 0] < 1e-6)
    lo, hi = float(res.minimum.lo), float(res.minimum.hi)
    assert 0 < lo <= hi and hi - lo < 1e-4 * hi
    assert point_S(x_c, data, res.x) <= hi * (1 + 1e-12)
    # LM from a far start where the mechanism does not assemble cannot even begin
    with pytest.raises(ValueError):
        least_squares(lambda p: data.y - x_c(theta=theta, L1=p[0], L2=p[1]), [9.0, 3.0],
                      method="lm")
    assert "complete" in repr(res) and "L1" in repr(res)


# --- budget, callback, errors ---------------------------------------------------------------
def test_budget_exhausted_still_encloses():
    data = data_many_minima()
    res = global_lsq(wave, data, {"p": (0, 8)}, max_boxes=3, batch=1)
    assert res.status == "budget_exhausted"
    p, s = brute_force(wave, data, {"p": (0, 8)})
    assert near_a_box(res, p)
    assert float(res.minimum.lo) <= s <= float(res.minimum.hi) * (1 + 1e-9)


def test_callback_stops():
    seen = []
    res = global_lsq(wave, data_many_minima(), {"p": (0, 8)}, batch=1,
                     callback=lambda st: seen.append(st) or st["iteration"] >= 3)
    assert res.status == "stopped" and len(seen) == 3
    assert seen[-1]["lower"] <= seen[-1]["upper"]


def test_undefined_everywhere_is_empty():
    theta = np.linspace(0.5, 1.5, 5)
    data = Data(inputs={"theta": theta}, y=np.ones(5), error=0.1)
    res = global_lsq(x_c, data, {"L1": (5, 6), "L2": (0.1, 1)})
    assert res.status == "empty" and res.minimizers.shape == (0, 2, 2)
    assert bool(res.minimum.is_empty) and not res.success


def test_bad_arguments():
    data = data_wave()
    with pytest.raises(ValueError, match="unknown"):
        global_lsq(wave, data, {"p": (0, 1), "q": (0, 1)})
    with pytest.raises(ValueError, match="no range"):
        global_lsq(decay, data, {"a": (0, 1)})
    with pytest.raises(ValueError, match="finite"):
        global_lsq(wave, data, {"p": (0, np.inf)})
    assert isinstance(global_lsq(wave, data, {"p": (2, 3)}), GlobalLSQResult)


def test_box_bounds_contain_sampled_values():
    """Lower bounds of S and of its gradient over random boxes hold at sampled points."""
    from boundfit.estimate.global_lsq import _Objective
    theta = np.linspace(0, 2 * np.pi, 12, endpoint=False)
    y = x_c(theta=theta, L1=2.0, L2=6.0) + np.random.default_rng(5).normal(0, 0.05, 12)
    data = Data(inputs={"theta": theta}, y=y, error=0.1)
    obj = _Objective(x_c, data)
    rng = np.random.default_rng(6)
    c = rng.uniform([0.5, 3], [4, 9], (300, 2))
    w = rng.uniform(0, 0.5, (300, 2))
    lo, hi = c - w, c + w
    res = obj.boxes(lo, hi)
    for _ in range(5):
        p = lo + (hi - lo) * rng.random(lo.shape)
        with np.errstate(all="ignore"):
            v, J = x_c.gradient(theta=theta[None], L1=p[:, :1], L2=p[:, 1:])
        r = y[None] - v
        S = np.sum(r**2, axis=1)
        g = np.einsum("bk,bkj->bj", r, J)          # dS/dp / (-2)
        ok = np.all(np.isfinite(r), axis=1)
        assert np.all(res["lb"][ok] <= S[ok] * (1 + 1e-12))
        assert np.all(~ok | ~res["defined"] | np.isfinite(res["lb"]))
        good = res["valid"] & ok
        assert np.all(res["g_lo"][good] <= g[good] + 1e-9)
        assert np.all(g[good] <= res["g_hi"][good] + 1e-9)
    S_mid = np.array([point_S(x_c, data, m) for m in res["mid"]])
    fin = np.isfinite(res["ub"])
    assert fin.sum() > 100
    assert np.all(S_mid[fin] <= res["ub"][fin] * (1 + 1e-12))


def test_decimal_measurements_enclose_the_exact_minimiser():
    """y = 0.1, 0.2 as decimals (not doubles): S(p) = (1/10 - p)**2 + (2/10 - 2p)**2 has its
    unique minimiser p = 1/10 exactly, which no double equals; the hull must hold it and
    the minimum interval must hold S = 0."""
    @model(inputs=["t"], params=["p"])
    def line(t, p):
        return p * t

    data = Data(inputs={"t": [1.0, 2.0]}, y=iv.enclose(["0.1", "0.2"]), error=0.1)
    res = global_lsq(line, data, box={"p": (-1, 1)})
    lo, hi = (Fraction(float(v)) for v in hull_array(res)[0])
    assert lo <= Fraction(1, 10) <= hi
    assert float(res.minimum.lo) == 0.0


@pytest.mark.parametrize("a_range, minimum, minimiser", [
    (("0.1", "0.3"), Fraction(1, 5), Fraction(3, 10)),        # S decreases towards 3/10
    ((Fraction(1, 3), Fraction(1, 3)), Fraction(5, 36), Fraction(1, 3)),   # no double in it
])
def test_an_exact_search_range_encloses_the_exact_minimum(a_range, minimum, minimiser):
    """The minimum over the exact range (decimal or rational bounds, rounded outward for
    the search): upper bounds come from points of the exact range only, and the face the
    slope test keeps lies between the inward and outward rounded bounds."""
    @model(inputs=["t"], params=["a"])
    def line(t, a):
        return a * t

    data = Data(inputs={"t": [1.0, 2.0]}, y=[0.5, 1.0], error=0.1)
    res = global_lsq(line, data, box={"a": a_range})
    assert Fraction(float(res.minimum.lo)) <= minimum
    assert float(res.minimum.hi) == np.inf or minimum <= Fraction(float(res.minimum.hi))
    lo, hi = (Fraction(float(v)) for v in hull_array(res)[0])
    assert lo <= minimiser <= hi


# --- Krawczyk steps never lose a minimiser ----------------------------------------------------
@model(inputs=["t"], params=["a", "b"])
def valley(t, a, b):
    return (a + b) * t


def test_flat_valley_keeps_the_whole_line_of_minimisers():
    """S depends on a + b only: every point of a segment is a global minimiser, the Hessian
    is singular everywhere (Y = any matrix still gives a valid Krawczyk operator)."""
    t = np.linspace(0.5, 2, 9)
    y = 0.8 * t + np.random.default_rng(3).normal(0, 0.01, t.size)
    res = global_lsq(valley, Data(inputs={"t": t}, y=y, error=0.1),
                     {"a": (0, 1), "b": (0, 1)}, max_boxes=4000)
    c = float(np.dot(t, y) / np.dot(t, t))            # the minimising a + b
    for a in np.linspace(max(0.0, c - 1) + 1e-3, min(1.0, c) - 1e-3, 25):
        assert near_a_box(res, np.array([a, c - a]), slack=1e-6), a


@pytest.mark.parametrize("seed", range(3))
def test_krawczyk_keeps_the_minimiser_of_boxes_around_it(seed):
    from boundfit.estimate.global_lsq import _Objective, _krawczyk
    theta = np.linspace(0, 2 * np.pi, 30, endpoint=False)
    y = x_c(theta=theta, L1=2.0, L2=6.0) + np.random.default_rng(seed).normal(0, 0.01, 30)
    data = Data(inputs={"theta": theta}, y=y, error=0.1)
    best = global_lsq(x_c, data, {"L1": (0, 10), "L2": (0, 20)})
    x = best.x
    obj = _Objective(x_c, data)
    rng = np.random.default_rng(seed)
    for width in (1e-1, 1e-3, 1e-6):
        lo = x - width * rng.random((20, 2))
        hi = x + width * rng.random((20, 2))
        n_lo, n_hi, alive, unique, _ = _krawczyk(obj, lo, hi)
        assert alive.all()
        h = hull_array(best)
        assert ((n_lo <= h[:, 0]) & (h[:, 1] <= n_hi)).all()
        assert ((n_lo >= lo) & (n_hi <= hi)).all()
        if width <= 1e-3:
            assert unique.all()       # a tiny box around a nondegenerate minimum: unique


def test_krawczyk_drops_boxes_without_stationary_points():
    from boundfit.estimate.global_lsq import _Objective, _krawczyk
    theta = np.linspace(0, 2 * np.pi, 30, endpoint=False)
    y = x_c(theta=theta, L1=2.0, L2=6.0)
    obj = _Objective(x_c, Data(inputs={"theta": theta}, y=y, error=0.1))
    lo, hi = np.array([[2.5, 6.5]]), np.array([[2.501, 6.501]])
    _, _, alive, _, _ = _krawczyk(obj, lo, hi)
    assert not alive.any()


# --- the result object: OptimizeResult names, tolerances, files -------------------------------
def test_result_reads_like_an_optimize_result(tmp_path):
    data = data_wave()
    res = global_lsq(wave, data, {"p": (0, 8)}, rtol=1e-10)
    assert res.success and res.message.startswith("the global minimum")
    assert res.fun == res.fx and res.nit == res.n_iter and res.nfev == res.n_boxes
    assert res.minimizers.ndim == 3 and res.minimizers.shape[1:] == (1, 2)
    lo, hi = float(res.minimum.lo), float(res.minimum.hi)
    assert hi - lo <= 1e-10 * hi
    res.save(tmp_path / "lsq.npz")
    back = GlobalLSQResult.load(tmp_path / "lsq.npz")
    np.testing.assert_array_equal(back.minimizers, res.minimizers)
    np.testing.assert_array_equal(back.x, res.x)
    assert (float(back.minimum.lo), float(back.minimum.hi)) == (lo, hi)
    assert (back.status, back.fx, back.n_boxes, back.params) == (res.status, res.fx,
                                                                 res.n_boxes, res.params)


def test_absolute_tolerance_stops_earlier():
    data = data_wave()
    loose = global_lsq(wave, data, {"p": (0, 8)}, tol=1e-3, rtol=0.0, xtol=1e-3)
    assert float(loose.minimum.hi) - float(loose.minimum.lo) <= 1e-3
    tight = global_lsq(wave, data, {"p": (0, 8)}, tol=0.0, rtol=1e-12, xtol=1e-12)
    assert float(tight.minimum.hi) - float(tight.minimum.lo) <= 1e-12 * float(tight.minimum.hi)
    p, s = brute_force(wave, data, {"p": (0, 8)})
    for res in (loose, tight):
        assert float(res.minimum.lo) <= s <= float(res.minimum.hi) * (1 + 1e-9)


@pytest.mark.parametrize("kw", [dict(tol=-1), dict(rtol=float("nan")), dict(xtol=0),
                                dict(tol=0, rtol=0), dict(tol=True)])
def test_bad_tolerances(kw):
    with pytest.raises(ValueError):
        global_lsq(wave, data_wave(), {"p": (0, 8)}, **kw)


@pytest.mark.parametrize("damage", ["empty", "not npz", "no x", "bad status", "outside"])
def test_load_refuses_damaged_files(tmp_path, damage):
    res = global_lsq(wave, data_wave(), {"p": (0, 8)})
    path = tmp_path / "lsq.npz"
    res.save(path)
    if damage == "empty":
        path.write_bytes(b"")
    elif damage == "not npz":
        path.write_text("hello")
    else:
        with np.load(path) as npz:
            arrays = {k: npz[k] for k in npz.files}
        if damage == "no x":
            del arrays["x"]
        elif damage == "bad status":
            import json
            meta = json.loads(str(arrays["meta"]))
            meta["status"] = "great"
            arrays["meta"] = np.array(json.dumps(meta))
        else:
            arrays["minimizers"] = arrays["minimizers"] + 100.0
        np.savez(path, **arrays)
    with pytest.raises(ValueError, match="not a boundfit global_lsq file"):
        GlobalLSQResult.load(path)


# --- the compiled bounds agree with the numpy ones -------------------------------------------
@model(inputs=["t"], params=["p"])
def nowhere(t, p):
    return sqrt(-1 - p * p) * t


@needs_tape
@pytest.mark.parametrize("which", ["crank", "offset crank", "decay", "nowhere"])
def test_compiled_bounds_equal_the_numpy_bounds(which):
    from boundfit.estimate.global_lsq import _Objective
    from boundfit.models.slider_crank import slider_position_offset
    rng = np.random.default_rng(5)
    theta = np.linspace(0, 2 * np.pi, 25, endpoint=False)
    if which == "nowhere":           # undefined on every box: empty bounds on both paths
        t = np.linspace(1, 2, 5)
        m, inputs, box = nowhere, {"t": t}, np.array([[0.0], [2.0]])
        y = t.copy()
    elif which == "decay":
        t = np.linspace(0, 3, 12)
        m, inputs, box = decay, {"t": t}, np.array([[0.0, 0.0], [3.0, 2.0]])
        y = 2.0 * np.exp(-0.7 * t) + rng.normal(0, 0.01, t.size)
    elif which == "crank":
        m, inputs, box = x_c, {"theta": theta}, np.array([[0.0, 0.0], [10.0, 20.0]])
        y = x_c(theta=theta, L1=2.0, L2=6.0) + rng.normal(0, 0.01, theta.size)
    else:
        m, inputs = slider_position_offset, {"theta": theta}
        box = np.array([[40.0, 140.0, -5.0, -0.2], [60.0, 160.0, 5.0, 0.2]])
        y = slider_position_offset(theta=theta, L1=50.0, L2=150.0, e=1.5, theta0=0.01) \
            + rng.uniform(0, 0.5, theta.size)
    obj = _Objective(m, Data(inputs=inputs, y=y, error=0.5))
    assert obj.tape is not None
    n = box.shape[1]
    lo = rng.uniform(box[0], box[1], (300, n))
    hi = np.minimum(lo + rng.uniform(0, 1, (300, n)) * 0.05 * (box[1] - box[0]), box[1])
    compiled = obj.boxes(lo, hi)
    obj.use_tape = False
    plain = obj.boxes(lo, hi)
    for key in ("defined", "valid", "mid"):
        np.testing.assert_array_equal(compiled[key], plain[key])
    if which == "offset crank":      # sin/cos of a parameter: C's and numpy's may differ by
        for key in ("lb", "g_lo"):   # an ulp; both are rigorous, so compare with slack
            np.testing.assert_allclose(compiled[key], plain[key], rtol=1e-12, atol=1e-12)
        for key in ("ub", "g_hi"):
            np.testing.assert_allclose(compiled[key], plain[key], rtol=1e-12, atol=1e-12)
    else:
        for key in ("lb", "ub", "g_lo", "g_hi"):
            np.testing.assert_array_equal(compiled[key], plain[key])


def test_a_search_ended_on_xtol_says_that_its_enclosure_is_wider():
    tight = global_lsq(wave, data_wave(), {"p": (0, 8)}, rtol=1e-30, xtol=1e-6)
    assert tight.status == "complete" and not tight.tol_reached
    assert "wider than tol/rtol" in tight.message
    normal = global_lsq(wave, data_wave(), {"p": (0, 8)})
    assert normal.tol_reached and normal.message.startswith("the global minimum")


@pytest.mark.parametrize("seed", range(3))
def test_the_second_order_bound_is_below_s_everywhere_in_the_box(seed):
    """The Taylor lower bound of _krawczyk (S(c) + 2 g.d + d^T H d over the box) never
    exceeds S at a point of the box: checked at corners and random points, with S there
    summed in Fractions from float exponentials, and a margin for their rounding."""
    from boundfit.estimate.global_lsq import _Objective, _krawczyk
    t = np.linspace(0.1, 2.0, 12)
    y = 2.0 * np.exp(-0.7 * t) + np.random.default_rng(seed).normal(0, 0.05, t.size)
    data = Data(inputs={"t": t}, y=y, error=0.1)
    obj = _Objective(decay, data)
    rng = np.random.default_rng(seed)
    centre = np.array([2.0, 0.7])
    for width in (0.3, 1e-2, 1e-5):
        lo = centre - width * rng.random((10, 2))
        hi = centre + width * rng.random((10, 2))
        _, _, alive, _, t_lb = _krawczyk(obj, lo, hi)
        for b in range(10):
            pts = [lo[b], hi[b], np.array([lo[b, 0], hi[b, 1]]), rng.uniform(lo[b], hi[b])]
            for a, k in pts:
                f = [Fraction(a) * Fraction(math.exp(-k * tk)) for tk in t]
                s_float = float(sum((Fraction(yk) - fk) ** 2 for yk, fk in zip(y, f)))
                assert t_lb[b] <= s_float * (1 + 1e-9) + 1e-12, (width, b, a, k)


def test_a_parameter_range_one_double_wide_does_not_stall_the_bisection():
    """L1 in [2, 2 + ulp]: no double lies strictly inside, so L1 cannot be halved and the
    shared bisection (paving/bisection.py) halves L2 instead. global_lsq's own rule picked
    L1 (its widest scaled dimension) every time and split it into [2, 2] and the whole box
    again, until the budget was spent (budget_exhausted after 3000 evaluations, 1501
    copies of two boxes left)."""
    theta = np.linspace(0.1, 6.0, 40)
    y = np.asarray(x_c.func(theta=theta, L1=2.0, L2=6.0))
    res = global_lsq(x_c, Data({"theta": theta}, y=y), {"L1": (2.0, 2.0 + 4e-16), "L2": (5, 7)},
                     n_local=0, max_boxes=3000, xtol=1e-12)
    assert res.status == "complete" and res.n_boxes < 100
    assert len(np.unique(res.minimizers.reshape(len(res.minimizers), -1), axis=0)) == \
        len(res.minimizers)                                 # no box twice
    assert res.contains({"L1": 2.0, "L2": 6.0})
    assert float(res.minimum.lo) == 0.0 and float(res.minimum.hi) < 1e-20
