"""A short tour of the interval core, printed by ``boundfit demo``."""

from __future__ import annotations

from typing import TextIO

import numpy as np

from . import interval as iv


def run(out: TextIO) -> None:
    x = iv.interval(0, 1)
    natural = x * x - 3 * (x - iv.exp(x))
    grid = np.linspace(0, 1, 1025)
    pieces = iv.IntervalArray(grid[:-1], grid[1:])
    f = iv.sqr(pieces) - 3 * (pieces - iv.exp(pieces))
    lines = [
        "boundfit interval arithmetic: every result contains the exact set result.",
        f"  [1, 2] * [-3, 4]          = {iv.interval(1, 2) * iv.interval(-3, 4)}",
        f"  [-1, 1] * [-1, 1]         = {iv.interval(-1, 1) * iv.interval(-1, 1)}"
        f"   but sqr([-1, 1]) = {iv.sqr(iv.interval(-1, 1))}",
        f"  [1, 2] / [0, 1]           = {iv.interval(1, 2) / iv.interval(0, 1)}",
        f"  sqrt([-1, 4])             = {iv.sqrt(iv.interval(-1, 4))}",
        f"  0.1 + 0.2                 = {iv.interval(0.1) + iv.interval(0.2)}",
        f"  sin([0, 4])               = {iv.sin(iv.interval(0, 4))}",
        "Example 3.1 of the paper, f(x) = x^2 - 3(x - exp(x)) on [0, 1]:",
        f"  natural inclusion         = {natural}   (the paper: [0, 3e + 1])",
        f"  hull over 1024 pieces     = [{f.lo.min():.6f}, {f.hi.max():.6f}]"
        f"   (true range [3, 3e - 2] = [3, {3 * np.e - 2:.6f}])",
    ]
    out.write("\n".join(lines) + "\n")
