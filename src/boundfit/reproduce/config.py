"""Settings of ``boundfit reproduce``: the defaults and the ``--quick`` preset."""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

from .. import checks
from ..models.slider_crank import Mechanism
from .armcal import Arm
from .scenario import Noise

#: limits of the command-line values (beyond them a run is pointless or far too long)
N_RANGE = (8, 2000)
RUNS_RANGE = (2, 100_000)
SEED_RANGE = (0, 2**63 - 1)


@dataclass(frozen=True)
class Config:
    """Everything a reproduction depends on. ``Config.default()`` and ``Config.quick()``
    are the two presets; override fields with :func:`dataclasses.replace` or
    :meth:`with_options`."""

    seed: int = 1
    n: int = 72                      # angles over one revolution (every 5 degrees)
    runs: int = 100                  # Monte Carlo runs of the MSE study (per noise)
    mechanism: Mechanism = field(default_factory=Mechanism)
    noise: Noise = field(default_factory=Noise)          # Table 1, Fig. 4, feasible sets
    gaussian_sigma: float = 0.5 / math.sqrt(12.0)       # MSE study's Gaussian noise
    gaussian_k: float = 3.0                             # ... and its +-k sigma bound
    eps_table: float = 0.02          # paving of the paper's interval data (mm)
    eps_point: float = 0.002         # paving of the point data of one mechanism (mm)
    eps_mse: float = 0.03            # pavings of the Monte Carlo runs (only the hull is used)
    eps_calibration: float = 0.15    # the 4-parameter paving
    band_pieces: int = 360           # theta sub-intervals of the Fig. 4 enclosure
    band_samples: int = 12           # sample mechanisms drawn in Fig. 4
    grid2: int = 31                  # initial guesses per axis, 2-parameter map
    grid4: int = 21                  # initial guesses per axis, 4-parameter map
    dL_sweep: tuple = (0.05, 0.1, 0.15, 0.2, 0.3, 0.5, 1.0, 2.0)
    claim_seeds: int = 50            # Table 1's claims rechecked for this many seeds
    calibration_e: float = 1.5       # slider offset of the calibration mechanism (mm)
    calibration_theta0_deg: float = 0.5  # its encoder zero offset (degrees)
    c2_resolution: int = 64          # C2 vs X_C: second pass paved to 1/64 of the hull
    c2_seeds: int = 20               # ... and the comparison repeated for this many seeds
    arm: Arm = field(default_factory=Arm)                # the 3R arm calibration study
    jobs: int = 0                    # worker processes for the Monte Carlo study (0: auto)
    quick_preset: bool = False

    @classmethod
    def default(cls) -> "Config":
        return cls()

    @classmethod
    def quick(cls) -> "Config":
        """A few seconds: fewer angles, runs and guesses, coarser pavings."""
        return cls(n=24, runs=6, eps_table=0.1, eps_point=0.01, eps_mse=0.05,
                   eps_calibration=1.0, band_pieces=90, band_samples=6, grid2=9, grid4=7,
                   dL_sweep=(0.1, 0.5, 1.0), claim_seeds=10, c2_resolution=32, c2_seeds=6,
                   arm=Arm.quick(), quick_preset=True)

    def with_options(self, seed=None, n=None, runs=None, noise=None, jobs=None) -> "Config":
        """A copy with command-line overrides (None: keep), validated."""
        out = self
        if seed is not None:
            out = replace(out, seed=checks.whole_number("seed", seed, *SEED_RANGE))
        if n is not None:
            out = replace(out, n=checks.whole_number("n", n, *N_RANGE))
        if runs is not None:
            out = replace(out, runs=checks.whole_number("runs", runs, *RUNS_RANGE))
        if noise is not None:
            if noise not in ("uniform", "gaussian"):
                raise ValueError(f"noise must be 'uniform' or 'gaussian', got {noise!r}")
            out = replace(out, noise=Noise(noise, sigma=out.gaussian_sigma, k=out.gaussian_k))
        if jobs is not None:
            out = replace(out, jobs=checks.whole_number("jobs", jobs, 0, 256))
        return out

    def command(self, out: str) -> str:
        """The exact command line that reproduces this configuration."""
        parts = ["boundfit", "reproduce", "--out", _quote(str(out))]
        if self.quick_preset:
            parts.append("--quick")
        parts += ["--seed", str(self.seed), "--n", str(self.n), "--runs", str(self.runs)]
        if self.noise.kind != "uniform":
            parts += ["--noise", self.noise.kind]
        return " ".join(parts)


def _quote(s: str) -> str:
    import shlex
    return shlex.quote(s)
