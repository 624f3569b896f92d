"""The shared bisection (paving/bisection.py) gives the splits its two callers made before
it was shared: sivia's _split_axis/_bisect and global_lsq's own halving in _Search.step.
The expected values below were computed with that old code (commit fd3d9b2) on these
boxes, before the code was moved: a fixed table, not recomputed by the test."""

import numpy as np
import pytest

from boundfit.paving.bisection import Boxes, bisect, split_axis, stack_bounds

D = 5e-324                              # the smallest subnormal
ABOVE_1 = np.nextafter(1.0, 2.0)

# name: (lo, hi, scale, eps, the old axes, the old midpoints (float.hex))
SIVIA = {
    "plain": ([[0.0, 0.0]], [[1.0, 2.0]], [1.0, 4.0], 0.0, [0], ["0x1.0p-1"]),
    "eps per dimension": ([[0.0, 0.0]], [[1.0, 2.0]], [1.0, 4.0], [1.5, 0.1], [1], ["0x1.0p+0"]),
    "a tie: the first": ([[0.0, -1.0]], [[2.0, 1.0]], [1.0, 1.0], 0.0, [0], ["0x1.0p+0"]),
    "relative width": ([[0.0, 0.0]], [[1.0, 3.0]], [0.5, 4.0], 0.0, [0], ["0x1.0p-1"]),
    "no double inside": ([[1.0, 0.0]], [[ABOVE_1, 1e-300]], [1e-17, 1.0], 0.0, [1],
                         ["0x1.56e1fc2f8f359p-998"]),
    "stuck": ([[1.0, 1.0]], [[1.0, ABOVE_1]], [1.0, 1.0], 0.0, [-1], ["0x1.0p+0"]),
    "eps above every width": ([[0.0, 0.0]], [[1.0, 2.0]], [1.0, 1.0], 3.0, [-1],
                              ["0x1.0p+0"]),
    "near the largest double": ([[0.85e308, 0.0]], [[1.7e308, 1.0]], [1.7e308, 1.0], 0.0,
                                [1], ["0x1.0p-1"]),
    "subnormal": ([[3 * D, 0.0]], [[6 * D, 1e-320]], [3 * D, 1.0], 0.0, [0],
                  ["0x0.0000000000005p-1022"]),
    "several boxes": ([[0.0, 0.0], [0.0, 0.0], [-3.0, 1.0]], [[1.0, 2.0], [3.0, 0.5], [-2.0, 1.0]],
                      [1.0, 1.0], 0.0, [1, 0, 0], ["0x1.0p+0", "0x1.8p+0", "-0x1.4p+1"]),
}

# global_lsq's halving (scale: the search box's half widths; every box it halved could be):
# name: (lo, hi, scale, the old halves' lo and hi, left halves first)
LSQ = {
    "plain": ([[0.0, 0.0]], [[1.0, 2.0]], [0.5, 2.0],
              [[0.0, 0.0], [0.5, 0.0]], [[0.5, 2.0], [1.0, 2.0]]),
    "a tie: the first": ([[0.0, -1.0]], [[2.0, 1.0]], [1.0, 1.0],
                         [[0.0, -1.0], [1.0, -1.0]], [[1.0, 1.0], [2.0, 1.0]]),
    "relative width": ([[0.0, 0.0]], [[1.0, 3.0]], [0.25, 2.0],
                       [[0.0, 0.0], [0.5, 0.0]], [[0.5, 3.0], [1.0, 3.0]]),
    "several boxes": ([[0.0, 0.0], [0.0, 0.0], [-3.0, 1.0], [0.1, 0.2]],
                      [[1.0, 2.0], [3.0, 0.5], [-2.0, 1.5], [0.3, 0.7]], [1.0, 1.0],
                      [[0.0, 0.0], [0.0, 0.0], [-3.0, 1.0], [0.1, 0.2], [0.0, 1.0], [1.5, 0.0],
                       [-2.5, 1.0], [0.1, 0.44999999999999996]],
                      [[1.0, 1.0], [1.5, 0.5], [-2.5, 1.5], [0.3, 0.44999999999999996],
                       [1.0, 2.0], [3.0, 0.5], [-2.0, 1.5], [0.3, 0.7]]),
    "as wide as the doubles": ([[-1e308, 0.0]], [[1e308, 2.0]], [1e308, 1.0],
                               [[-1e308, 0.0], [0.0, 0.0]], [[0.0, 2.0], [1e308, 2.0]]),
    "inexact midpoint": ([[0.1, 1 / 3]], [[0.7, 2 / 3]], [0.3, 1 / 6],
                         [[0.1, 1 / 3], [0.39999999999999997, 1 / 3]],
                         [[0.39999999999999997, 2 / 3], [0.7, 2 / 3]]),
}


def _arrays(lo, hi, scale):
    return np.array(lo), np.array(hi), np.array(scale)


@pytest.mark.parametrize("name", SIVIA)
def test_the_pavings_splits_are_the_old_ones(name):
    lo, hi, scale, eps, axes, mids = SIVIA[name]
    lo, hi, scale = _arrays(lo, hi, scale)
    eps = np.asarray(eps)
    axis, mid = split_axis(lo, hi, scale, eps)
    assert axis.tolist() == axes
    assert [float(m).hex() for m in mid] == [float.hex(float.fromhex(m)) for m in mids]
    halves, stuck = bisect(Boxes(lo, hi), scale, eps)
    cut = np.array(axes) >= 0
    assert np.array_equal(stuck.lo, lo[~cut]) and np.array_equal(stuck.hi, hi[~cut])
    rows = np.flatnonzero(cut)
    assert len(halves) == 2 * rows.size
    left, right = halves[:rows.size], halves[rows.size:]        # every left half first
    np.testing.assert_array_equal(left.lo, lo[rows])
    np.testing.assert_array_equal(right.hi, hi[rows])
    want_left_hi, want_right_lo = hi[rows].copy(), lo[rows].copy()
    want_left_hi[np.arange(rows.size), axis[cut]] = mid[cut]
    want_right_lo[np.arange(rows.size), axis[cut]] = mid[cut]
    np.testing.assert_array_equal(left.hi, want_left_hi)
    np.testing.assert_array_equal(right.lo, want_right_lo)


@pytest.mark.parametrize("name", LSQ)
def test_global_lsqs_splits_are_the_old_ones(name):
    lo, hi, scale, want_lo, want_hi = LSQ[name]
    lo, hi, scale = _arrays(lo, hi, scale)
    halves, stuck = bisect(Boxes(lo, hi), scale, 0.0)
    assert len(stuck) == 0
    np.testing.assert_array_equal(halves.lo, np.array(want_lo))
    np.testing.assert_array_equal(halves.hi, np.array(want_hi))


def test_the_halves_cover_the_box_and_share_one_face():
    rng = np.random.default_rng(0)
    lo = rng.uniform(-5, 0, (50, 3))
    hi = lo + rng.uniform(1e-9, 5, (50, 3))
    halves, stuck = bisect(Boxes(lo, hi), np.ones(3), 0.0)
    assert len(stuck) == 0 and len(halves) == 100
    left, right = halves[:50], halves[50:]
    np.testing.assert_array_equal(np.minimum(left.lo, right.lo), lo)
    np.testing.assert_array_equal(np.maximum(left.hi, right.hi), hi)
    assert ((left.hi == right.lo).sum(axis=1) == 1).all()       # the shared face
    assert (left.hi - left.lo <= hi - lo).all() and (right.hi - right.lo <= hi - lo).all()
    np.testing.assert_array_equal(stack_bounds(lo, hi)[:, :, 0], lo)
