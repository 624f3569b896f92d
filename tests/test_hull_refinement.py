"""The hull refinement (paving/hull_refinement.py, step 4 of paving/sivia.py) makes the
hull tight whatever eps, also with outliers (issue 16: on IBEX's circle-detection example
a coarser eps gave a 10x looser hull, because the refinement stopped after 64 rounds with
spurious boxes still at the bounds; it now has 256)."""

import numpy as np
import pytest

from boundfit import Data, feasible_set, model, sqrt


@model(inputs=["x", "y"], params=["cx", "cy", "r"])
def circle(x, y, cx, cy, r):
    return sqrt((x - cx)**2 + (y - cy)**2) - r


def circle_pixels():
    """IBEX's circle detection (Jaulin & Bazeille 2009) in small: 613 edge pixels of a
    200 x 200 image, three circles of 60 pixels (radii 30, 40, 25) and 433 of clutter."""
    rng = np.random.default_rng(16)
    xs, ys = [], []
    for cx, cy, r in ((60.0, 70.0, 30.0), (130.0, 120.0, 40.0), (80.0, 150.0, 25.0)):
        a = rng.uniform(0, 2 * np.pi, 60)
        xs += list(np.round(cx + r * np.cos(a)))
        ys += list(np.round(cy + r * np.sin(a)))
    xs += list(rng.integers(0, 200, 433).astype(float))
    ys += list(rng.integers(0, 200, 433).astype(float))
    return np.array(xs), np.array(ys)


@pytest.fixture(scope="module")
def hulls():
    x, y = circle_pixels()
    data = Data({"x": x, "y": y}, y=np.zeros(x.size), error=1.0)
    box = {"cx": (0, 200), "cy": (0, 200), "r": (5, 80)}
    return {eps: feasible_set(circle, data, box, eps=eps, outliers=556).hull()
            for eps in (4.0, 1.0)}


def test_a_coarse_eps_gives_the_fine_eps_hull_with_outliers(hulls):
    coarse, fine = hulls[4.0], hulls[1.0]
    for p in ("cx", "cy", "r"):
        assert abs(coarse[p][0] - fine[p][0]) < 1e-3 and abs(coarse[p][1] - fine[p][1]) < 1e-3


def test_every_circle_lies_in_the_hull(hulls):
    """The hull holds each of the three circles (57 pixels on it suffice)."""
    for h in hulls.values():
        for cx, cy, r in ((60.0, 70.0, 30.0), (130.0, 120.0, 40.0), (80.0, 150.0, 25.0)):
            assert h["cx"][0] <= cx <= h["cx"][1] and h["cy"][0] <= cy <= h["cy"][1]
            assert h["r"][0] <= r <= h["r"][1]
