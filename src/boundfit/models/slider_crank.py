"""The planar slider-crank of the paper (section 4), as traced boundfit models.

Crank AB = L1 turns about A at the origin, rod BC = L2, slider C on the line y = e (the x
axis when there is no offset). With the crank angle theta (radians, from the x axis):

* B(theta)  = (L1 cos theta, L1 sin theta)                                  (4.2)
* X_C       = L1 cos theta + sqrt(L2^2 - (L1 sin theta)^2)                  (4.5)
* C2        = (B + C) / 2, the centre of the rod (its centre of mass in the paper)

and the calibration variant with a slider offset e and an encoder zero offset theta0
(the encoder reads theta, the crank is at theta + theta0):

* X_C = L1 cos(theta + theta0) + sqrt(L2^2 - (L1 sin(theta + theta0) - e)^2).

Every model is a :class:`boundfit.Model`: called with floats it gives point values (NaN where
the mechanism does not assemble), called with IntervalArrays (lengths as intervals
[L - dL, L + dL]) a guaranteed enclosure, and ``.gradient`` gives exact Jacobians (for
``scipy.optimize.least_squares``).

The assembly condition. The rod reaches the slider's line only if
L2 >= |L1 sin(theta + theta0) - e|; elsewhere the square root's argument is negative and the
mechanism does not exist. Point evaluation returns NaN there; the interval evaluation follows
IEEE 1788 (sqrt of a partly negative interval is taken over its non-negative part, and of a
wholly negative one is empty), so ``feasible_set`` proves boxes outside the domain infeasible
instead of failing on them. :func:`assembles` tests the condition for point values.

Lengths are in millimetres throughout this project (see docs/reproduce.md); angles in
radians.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import checks
from .. import interval as iv
from ..expr import cos, model, sin, sqrt
from ..interval.printing import plain_repr

UNIT = "mm"

__all__ = ["UNIT", "slider_position", "x_c", "crank_pin", "rod_centre", "slider_position_offset",
           "crank_pin_offset", "rod_centre_offset", "assembles", "rotates_fully", "positions",
           "Mechanism"]


@model(inputs=["theta"], params=["L1", "L2"], outputs=["X_C"])
def slider_position(theta, L1, L2):
    """X_C(theta; L1, L2), the slider's abscissa (eq. 4.5)."""
    return L1 * cos(theta) + sqrt(L2**2 - (L1 * sin(theta))**2)


x_c = slider_position


@model(inputs=["theta"], params=["L1"], outputs=["x_B", "y_B"])
def crank_pin(theta, L1):
    """B(theta; L1) = (x_B, y_B), the crank pin (eq. 4.2)."""
    return L1 * cos(theta), L1 * sin(theta)


@model(inputs=["theta"], params=["L1", "L2"], outputs=["x_C2", "y_C2"])
def rod_centre(theta, L1, L2):
    """C2(theta; L1, L2) = (B + C) / 2, the rod's centre: (x_B + X_C) / 2 simplifies to
    L1 cos theta + sqrt(L2^2 - (L1 sin theta)^2) / 2 (one occurrence of each term fewer,
    so a tighter interval enclosure), and y_C2 = y_B / 2."""
    return L1 * cos(theta) + sqrt(L2**2 - (L1 * sin(theta))**2) / 2, L1 * sin(theta) / 2


@model(inputs=["theta"], params=["L1", "L2", "e", "theta0"], outputs=["X_C"])
def slider_position_offset(theta, L1, L2, e, theta0):
    """X_C(theta; L1, L2, e, theta0): slider on the line y = e, encoder zero offset theta0."""
    return L1 * cos(theta + theta0) + sqrt(L2**2 - (L1 * sin(theta + theta0) - e)**2)


@model(inputs=["theta"], params=["L1", "theta0"], outputs=["x_B", "y_B"])
def crank_pin_offset(theta, L1, theta0):
    """B with the encoder zero offset: (L1 cos(theta + theta0), L1 sin(theta + theta0))."""
    return L1 * cos(theta + theta0), L1 * sin(theta + theta0)


@model(inputs=["theta"], params=["L1", "L2", "e", "theta0"], outputs=["x_C2", "y_C2"])
def rod_centre_offset(theta, L1, L2, e, theta0):
    """C2 for the offset mechanism: C = (X_C, e)."""
    a = theta + theta0
    return (L1 * cos(a) + sqrt(L2**2 - (L1 * sin(a) - e)**2) / 2, (L1 * sin(a) + e) / 2)


def assembles(theta, L1, L2, e=0.0, theta0=0.0) -> np.ndarray:
    """Point test of the assembly condition L2 >= |L1 sin(theta + theta0) - e| (broadcast)."""
    theta, L1, L2, e, theta0 = (np.asarray(v, dtype=float) for v in (theta, L1, L2, e, theta0))
    return L2 >= np.abs(L1 * np.sin(theta + theta0) - e)


def rotates_fully(L1, L2, e=0.0) -> bool:
    """Whether the crank can make a full revolution: L1 > 0 and L2 >= L1 + |e|."""
    return bool(L1 > 0 and L2 >= L1 + abs(e))


def positions(theta, L1, L2, e=0.0, theta0=0.0) -> dict[str, np.ndarray]:
    """Point positions of A, B, C and C2 (each an array (..., 2)) for drawing."""
    theta = np.asarray(theta, dtype=float)
    a = theta + theta0
    xb, yb = L1 * np.cos(a), L1 * np.sin(a)
    with np.errstate(invalid="ignore"):
        xc = xb + np.sqrt(L2**2 - (yb - e)**2)
    yc = np.full_like(xc, e)
    return {"A": np.zeros(theta.shape + (2,)), "B": np.stack([xb, yb], -1),
            "C": np.stack([xc, yc], -1), "C2": np.stack([(xb + xc) / 2, (yb + yc) / 2], -1)}


@dataclass(frozen=True)
class Mechanism:
    """A manufactured slider-crank: nominal lengths and a common tolerance dL (mm).

    The defaults (crank 50 mm, rod 150 mm, +-0.5 mm) are a small bench or robot-arm slider
    crank: rod/crank ratio 3 (lambda = L1/L2 = 1/3, within the 0.25-0.35 of engines and
    compressors), stroke 100 mm, and +-0.5 mm is the ISO 2768-m general tolerance for the
    120-400 mm range of the rod (the paper uses one dL for both links). Why these, and not
    the paper's (lost) values: docs/reproduce.md.
    """

    L1: float = 50.0
    L2: float = 150.0
    dL: float = 0.5
    e: float = 0.0
    theta0: float = 0.0

    def __post_init__(self):
        for name in ("L1", "L2", "dL", "e", "theta0"):
            checks.real_number(f"Mechanism.{name}", getattr(self, name), None)
        if self.dL < 0:
            raise ValueError(f"the tolerance dL must be >= 0, got {plain_repr(self.dL)}")
        if self.L1 - self.dL <= 0:
            raise ValueError(f"the crank L1 = {self.L1} must exceed its tolerance dL = {self.dL}")
        if not rotates_fully(self.L1 + self.dL, self.L2 - self.dL, self.e):
            raise ValueError(
                f"the crank cannot turn fully for every length in tolerance: need "
                f"L2 - dL >= L1 + dL + |e| ({self.L2 - self.dL:g} < "
                f"{self.L1 + self.dL + abs(self.e):g})")

    @property
    def nominal(self) -> dict[str, float]:
        return {"L1": float(self.L1), "L2": float(self.L2)}

    @property
    def stroke(self) -> float:
        """Slider travel for a centred mechanism: 2 L1."""
        return 2.0 * self.L1

    @property
    def ratio(self) -> float:
        """lambda = L1 / L2."""
        return self.L1 / self.L2

    def tolerance_box(self) -> dict[str, tuple[float, float]]:
        """{"L1": (L1 - dL, L1 + dL), "L2": (L2 - dL, L2 + dL)}."""
        return {"L1": (self.L1 - self.dL, self.L1 + self.dL),
                "L2": (self.L2 - self.dL, self.L2 + self.dL)}

    def intervals(self, shape=()) -> tuple[iv.IntervalArray, iv.IntervalArray]:
        """[L1 - dL, L1 + dL] and [L2 - dL, L2 + dL] as IntervalArrays of ``shape``
        (the bounds rounded outward: the real interval is contained)."""
        out = []
        for L in (self.L1, self.L2):
            x = iv.interval(L) + iv.interval(-self.dL, self.dL)
            out.append(iv.IntervalArray(np.full(shape, x.lo), np.full(shape, x.hi)))
        return out[0], out[1]

    def search_box(self, factor: float = 2.0) -> dict[str, tuple[float, float]]:
        """A wide a-priori box, [0, factor * L] per length: no initial guess needed."""
        return {"L1": (0.0, factor * self.L1), "L2": (0.0, factor * self.L2)}

    def sample(self, rng: np.random.Generator, size=None) -> np.ndarray:
        """Lengths drawn uniformly in the tolerance box, (..., 2) columns (L1, L2)."""
        shape = (2,) if size is None else tuple(np.atleast_1d(size)) + (2,)
        u = rng.uniform(-1.0, 1.0, shape)
        return np.array([self.L1, self.L2]) + self.dL * u
