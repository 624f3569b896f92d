"""boundfit.models.slider_crank: kinematics in point and interval mode, the assembly domain,
the calibration variant and the Mechanism dataclass.

Point values are checked against closed forms and against an independent numpy geometry
(|AB| = L1, |BC| = L2, C on the slider's line); interval values against dense samples of the
boxes; the assembly domain against feasible_set, which must prove boxes where the mechanism
cannot exist infeasible (an empty result, not an exception).
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from boundfit import Data, feasible_set
from boundfit import interval as iv
from boundfit.models import (Mechanism, assembles, crank_pin, crank_pin_offset, positions,
                             rod_centre, rod_centre_offset, rotates_fully, slider_position,
                             slider_position_offset, x_c)

THETA = np.linspace(0.0, 2 * np.pi, 73)


def ivs(lo, hi, shape):
    return iv.IntervalArray(np.full(shape, float(lo)), np.full(shape, float(hi)))


# --- point mode ---------------------------------------------------------------------------
def test_closed_forms():
    assert x_c is slider_position
    assert float(x_c(0.0, 50.0, 150.0)) == 200.0                     # top dead centre
    assert float(x_c(np.pi, 50.0, 150.0)) == pytest.approx(100.0, abs=1e-12)
    assert float(x_c(np.pi / 2, 50.0, 150.0)) == pytest.approx(math.sqrt(150**2 - 50**2),
                                                               rel=1e-15)
    assert float(x_c(0.0, 2.0, 6.0)) == 8.0


@pytest.mark.parametrize("L1,L2,e,t0", [(50.0, 150.0, 0.0, 0.0), (50.0, 150.0, 1.5, 0.01),
                                         (30.0, 80.0, -4.0, -0.3), (2.0, 6.0, 0.5, 1.0)])
def test_geometry_independently(L1, L2, e, t0):
    """|AB| = L1, |BC| = L2, C = (X_C, e), C2 the midpoint, C right of B."""
    xb, yb = crank_pin_offset(THETA, L1, t0)
    xc = slider_position_offset(THETA, L1, L2, e, t0)
    assert np.allclose(np.hypot(xb, yb), L1, rtol=1e-14)
    assert np.allclose(np.hypot(xc - xb, e - yb), L2, rtol=1e-12)
    assert np.all(xc >= xb)
    x2, y2 = rod_centre_offset(THETA, L1, L2, e, t0)
    assert np.allclose(x2, (xb + xc) / 2, rtol=1e-14, atol=1e-12)
    assert np.allclose(y2, (yb + e) / 2, rtol=1e-14, atol=1e-12)
    p = positions(THETA, L1, L2, e, t0)
    assert np.allclose(p["C"][:, 0], xc) and np.allclose(p["C2"][:, 1], y2)


def test_offset_variant_reduces_to_the_plain_model():
    assert np.array_equal(slider_position_offset(THETA, 50.0, 150.0, 0.0, 0.0),
                          slider_position(THETA, 50.0, 150.0))
    assert np.allclose(slider_position_offset(THETA, 50.0, 150.0, 0.0, 0.2),
                       slider_position(THETA + 0.2, 50.0, 150.0), rtol=1e-14)
    b0 = crank_pin(THETA, 50.0)
    b1 = crank_pin_offset(THETA, 50.0, 0.0)
    assert all(np.array_equal(a, b) for a, b in zip(b0, b1))
    c0 = rod_centre(THETA, 50.0, 150.0)
    c1 = rod_centre_offset(THETA, 50.0, 150.0, 0.0, 0.0)
    assert all(np.allclose(a, b, atol=1e-12) for a, b in zip(c0, c1))


def test_gradient_against_finite_differences():
    p = np.array([50.2, 149.7, 1.3, 0.02])
    _, J = slider_position_offset.gradient(THETA, *p)
    assert J.shape == (THETA.size, 4)
    for j in range(4):
        h = 1e-6 * max(1.0, abs(p[j]))
        up, dn = p.copy(), p.copy()
        up[j] += h
        dn[j] -= h
        fd = (slider_position_offset(THETA, *up) - slider_position_offset(THETA, *dn)) / (2 * h)
        assert np.allclose(J[:, j], fd, rtol=1e-6, atol=1e-6)


# --- interval mode ------------------------------------------------------------------------
@pytest.mark.parametrize("seed", range(3))
def test_interval_enclosures_contain_samples(seed):
    rng = np.random.default_rng(seed)
    mech = Mechanism()
    L1, L2 = mech.intervals(THETA.shape)
    X = x_c(THETA, L1, L2)
    bx, by = crank_pin(THETA, L1)
    cx, cy = rod_centre(THETA, L1, L2)
    lengths = np.vstack([mech.sample(rng, 200),
                         [[a, b] for a in mech.tolerance_box()["L1"]
                          for b in mech.tolerance_box()["L2"]]])
    for l1, l2 in lengths:
        assert np.all((X.lo <= x_c(THETA, l1, l2)) & (x_c(THETA, l1, l2) <= X.hi))
        px, py = crank_pin(THETA, l1)
        assert np.all((bx.lo <= px) & (px <= bx.hi) & (by.lo <= py) & (py <= by.hi))
        qx, qy = rod_centre(THETA, l1, l2)
        assert np.all((cx.lo <= qx) & (qx <= cx.hi) & (cy.lo <= qy) & (qy <= cy.hi))
    # natural evaluation overestimates (L1 occurs twice), but boundedly: to first order its
    # width is 2 dL (|cos theta| + (L2 + L1 sin^2 theta) / sqrt(L2^2 - L1^2 sin^2 theta)),
    # below 2 dL (2 + lambda) for lambda = L1 / L2 = 1/3
    vals = np.array([x_c(THETA, a, b) for a, b in lengths])
    spread = vals.max(0) - vals.min(0)
    assert np.all(X.hi - X.lo >= spread)
    assert np.all(X.hi - X.lo <= 2 * mech.dL * (2 + mech.ratio) + 1e-9)


def test_interval_theta_and_offset_enclosure():
    rng = np.random.default_rng(7)
    T = iv.IntervalArray(THETA[:-1], THETA[1:])
    n = T.shape[0]
    X = slider_position_offset(T, ivs(49.5, 50.5, n), ivs(149.5, 150.5, n), ivs(1.0, 2.0, n),
                               ivs(-0.01, 0.01, n))
    for _ in range(300):
        k = rng.integers(n)
        th = rng.uniform(THETA[k], THETA[k + 1])
        v = slider_position_offset(th, rng.uniform(49.5, 50.5), rng.uniform(149.5, 150.5),
                                   rng.uniform(1.0, 2.0), rng.uniform(-0.01, 0.01))
        assert X.lo[k] <= v <= X.hi[k]


# --- the assembly condition ---------------------------------------------------------------
def test_point_mode_is_nan_where_the_mechanism_does_not_assemble():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        v = x_c(THETA, 50.0, 30.0)
    ok = assembles(THETA, 50.0, 30.0)
    assert not ok.all() and ok.any()
    assert np.all(np.isnan(v[~ok])) and np.all(np.isfinite(v[ok]))
    assert np.array_equal(assembles(THETA, 50.0, 150.0, 1.0), np.ones(THETA.size, bool))
    assert rotates_fully(50, 150) and not rotates_fully(50, 49) and not rotates_fully(50, 51, 2)


def test_interval_mode_is_empty_over_a_wholly_non_assembling_box():
    th = np.array([np.pi / 2])
    X = x_c(th, ivs(100, 120, 1), ivs(10, 50, 1))           # L2 < L1 |sin| everywhere
    assert X.lo[0] > X.hi[0] or np.isnan(X.lo[0]) or X.is_empty().all()


def _data(truth, n=36, seed=0, e=(0.0, 0.5)):
    rng = np.random.default_rng(seed)
    th = 2 * np.pi * np.arange(n) / n
    y = x_c(th, *truth) + rng.uniform(e[0], e[1], n)
    return th, Data(inputs={"theta": th}, y=y, error=e)


def test_feasible_set_proves_a_non_assembling_box_infeasible():
    th, data = _data((50.0, 150.0))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        res = feasible_set(x_c, data, box={"L1": (100.0, 120.0), "L2": (10.0, 50.0)}, eps=0.05)
    assert res.is_empty and res.status == "complete"


def test_feasible_set_across_the_domain_boundary():
    """A box mostly outside the assembly domain: no failure, truth kept, and every outer box
    holds some point where the mechanism assembles at every measured angle."""
    th, data = _data((50.0, 150.0), n=24, seed=1)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        res = feasible_set(x_c, data, box={"L1": (0.0, 300.0), "L2": (0.0, 160.0)}, eps=0.01)
    assert res.status == "complete" and not res.is_empty
    outer = res.outer
    assert np.any(np.all((outer[:, :, 0] <= [50, 150]) & ([50, 150] <= outer[:, :, 1]), axis=1))
    s = np.abs(np.sin(th)).max()
    assert np.all(outer[:, 1, 1] >= outer[:, 0, 0] * s - 1e-9)
    h = res.hull()
    assert h["L1"][1] - h["L1"][0] < 1.0 and h["L2"][1] - h["L2"][0] < 1.0


def test_feasible_set_four_parameters_contains_truth():
    rng = np.random.default_rng(3)
    n = 48
    th = 2 * np.pi * np.arange(n) / n
    truth = np.array([50.2, 149.7, 1.5, math.radians(0.5)])
    y = slider_position_offset(th, *truth) + 0.5 * rng.random(n)
    res = feasible_set(slider_position_offset, Data(inputs={"theta": th}, y=y, error=(0.0, 0.5)),
                       box={"L1": (45, 55), "L2": (145, 155), "e": (-5, 5),
                            "theta0": (-0.1, 0.1)}, eps=0.5, max_boxes=20000)
    outer = res.outer
    assert np.any(np.all((outer[:, :, 0] <= truth) & (truth <= outer[:, :, 1]), axis=1))
    # the 2-parameter model cannot explain these data
    res2 = feasible_set(x_c, Data(inputs={"theta": th}, y=y, error=(0.0, 0.5)),
                        box={"L1": (0, 100), "L2": (0, 300)}, eps=0.01)
    assert res2.is_empty


# --- Mechanism ----------------------------------------------------------------------------
def test_mechanism_defaults_and_helpers():
    m = Mechanism()
    assert (m.L1, m.L2, m.dL, m.e, m.theta0) == (50.0, 150.0, 0.5, 0.0, 0.0)
    assert m.stroke == 100.0 and m.ratio == pytest.approx(1 / 3)
    assert m.tolerance_box() == {"L1": (49.5, 50.5), "L2": (149.5, 150.5)}
    assert m.search_box() == {"L1": (0.0, 100.0), "L2": (0.0, 300.0)}
    L1, L2 = m.intervals((3,))
    assert L1.shape == (3,) and np.all(L1.lo <= 49.5) and np.all(L1.hi >= 50.5)
    assert np.all(L2.lo <= 149.5) and np.all(L2.hi >= 150.5)
    s = m.sample(np.random.default_rng(0), 1000)
    assert s.shape == (1000, 2)
    assert np.all(np.abs(s - [50, 150]) <= 0.5) and s.std(0).min() > 0.25


@pytest.mark.parametrize("kwargs", [dict(dL=-0.1), dict(L1=0.3, dL=0.5), dict(L2=50.0),
                                    dict(L1=float("nan")), dict(e=120.0), dict(L1="50")])
def test_mechanism_rejects_bad_values(kwargs):
    with pytest.raises(ValueError):
        Mechanism(**kwargs)
