"""The simulated experiment: mechanism, angles, noise and the data sets (all seeded).

* The paper's data (Table 1): the interval evaluation [X_C](theta_k) with lengths
  [L - dL, L + dL] (eq. 4.6), plus one noise draw r_k per angle: S_k = [X_C]_k + r_k, with
  r_k = 0.5 rand (uniform on [0, 0.5], the paper's "WGN = 0.5 rand"). Its lower bounds and
  its upper bounds are the two point data sets the paper fits separately.
* Point data from one manufactured mechanism: true lengths L* drawn uniformly in the
  tolerance box, y_k = X_C(theta_k; L*) + e_k.

Every random quantity comes from its own named stream of ``numpy.random.SeedSequence(seed)``
so that, e.g., changing the number of Monte Carlo runs does not change Table 1.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .. import checks
from .. import interval as iv
from ..models.slider_crank import Mechanism, slider_position

STREAMS = ("truth", "table1", "point", "fig4", "mse", "initial_guess", "calibration", "c2",
           "arm")          # new names go at the end: the others keep their draws


@dataclass(frozen=True)
class Noise:
    """Additive measurement error e_k.

    ``kind="uniform"``: e = bound * rand, uniform on [0, bound] (the paper: bound 0.5);
    the error bounds [0, bound] are guaranteed. ``kind="gaussian"``: e ~ N(0, sigma^2);
    a set-membership method needs bounds, taken as [-k sigma, k sigma], which hold only with
    probability erf(k / sqrt 2) per measurement (0.9973 for k = 3).
    """

    kind: str = "uniform"
    bound: float = 0.5
    sigma: float = 0.5 / math.sqrt(12.0)
    k: float = 3.0

    def __post_init__(self):
        if self.kind not in ("uniform", "gaussian"):
            raise ValueError(f"noise kind must be 'uniform' or 'gaussian', got {self.kind!r}")
        for name in ("bound", "sigma", "k"):
            checks.real_number(f"noise {name}", getattr(self, name), 0.0, strict=True)

    @property
    def guaranteed(self) -> bool:
        return self.kind == "uniform"

    @property
    def bounds(self) -> tuple[float, float]:
        """(e_lo, e_hi): the error bounds a bounded-error method is given."""
        if self.kind == "uniform":
            return 0.0, float(self.bound)
        return -self.k * self.sigma, self.k * self.sigma

    @property
    def mean(self) -> float:
        return 0.5 * self.bound if self.kind == "uniform" else 0.0

    @property
    def std(self) -> float:
        return self.bound / math.sqrt(12.0) if self.kind == "uniform" else self.sigma

    def sample(self, rng: np.random.Generator, size) -> np.ndarray:
        if self.kind == "uniform":
            return self.bound * rng.random(size)
        return rng.normal(0.0, self.sigma, size)

    @property
    def label(self) -> str:
        if self.kind == "uniform":
            return f"{self.bound:g}*rand, uniform on [0, {self.bound:g}] mm (the paper)"
        return (f"Gaussian, sigma = {self.sigma:.4g} mm (bounds +-{self.k:g} sigma "
                f"= +-{self.k * self.sigma:.4g} mm, probabilistic)")

    @property
    def short(self) -> str:
        return "0.5 rand" if (self.kind == "uniform" and self.bound == 0.5) else \
            (f"{self.bound:g} rand" if self.kind == "uniform" else f"N(0, {self.sigma:.3g}^2)")


def stream(seed: int, name: str) -> np.random.Generator:
    """The independent random stream ``name`` of ``seed``."""
    return np.random.default_rng(np.random.SeedSequence(int(seed),
                                                        spawn_key=(STREAMS.index(name),)))


def angles(n: int) -> np.ndarray:
    """n crank angles over one revolution, theta_k = 2 pi k / n (radians)."""
    return 2.0 * np.pi * np.arange(n) / n


@dataclass
class Scenario:
    """The experiment of the paper's section 5, configurable and seeded."""

    mechanism: Mechanism = field(default_factory=Mechanism)
    n: int = 72
    noise: Noise = field(default_factory=Noise)
    seed: int = 1

    def __post_init__(self):
        self.theta = angles(checks.whole_number("the number of angles n", self.n, 4))
        self.truth = self.mechanism.sample(stream(self.seed, "truth"))

    def rng(self, name: str) -> np.random.Generator:
        return stream(self.seed, name)

    def enclosure(self, theta=None) -> iv.IntervalArray:
        """[X_C](theta) by natural interval evaluation with the lengths in tolerance (4.6)."""
        theta = self.theta if theta is None else np.asarray(theta, dtype=float)
        L1, L2 = self.mechanism.intervals(theta.shape)
        return slider_position(theta, L1, L2)

    def interval_data(self) -> dict[str, np.ndarray]:
        """The paper's data: S_k = [X_C]_k + r_k (rounded outward). Keys: lo, hi (the two
        point data sets), r (the noise), x_lo, x_hi (the enclosure without noise)."""
        X = self.enclosure()
        r = self.noise.sample(self.rng("table1"), self.n)
        S = X + r
        return {"lo": S.lo.copy(), "hi": S.hi.copy(), "r": r, "x_lo": X.lo.copy(),
                "x_hi": X.hi.copy()}

    def point_data(self) -> dict[str, np.ndarray]:
        """One manufactured mechanism (lengths ``truth``) measured once per angle."""
        e = self.noise.sample(self.rng("point"), self.n)
        f = slider_position(self.theta, *self.truth)
        return {"y": f + e, "e": e, "f": f}
