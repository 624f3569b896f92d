"""Generate tests/data/trig_hard_cases.json: in every binade [2**e, 2**(e+1)), e = 0 ... 1023,
the double closest to a multiple of pi/2 (the hardest argument reduction there).

Run from the repository root: ``.venv/bin/python tests/data/make_trig_hard_cases.py``
(about ten seconds; needs mpmath). The doubles of binade e are x = M 2**E, E = e - 52,
M in [2**52, 2**53), and |x - k pi/2| = (pi/2) |M alpha - k| with alpha = 2**E 2/pi, so the
task is the least |M alpha - k| over M in that range: a closest-lattice-point search in
two dimensions, exact in rational arithmetic.

The points (M, M alpha - k) form a lattice. Scaled so that the target box
|M - C| <= H, |M alpha - k| <= delta (C, H the centre and half-length of the M range) is
the unit square, its basis is Lagrange-Gauss reduced; every lattice point of the square
lies within sqrt 2 of the centre, so its coefficients in the reduced basis fall in small
ranges that are enumerated, and each candidate is checked exactly. delta starts at
4 / (range length) and doubles until the box holds a point, so the least one found is the
least of all (the search is exhaustive, not a heuristic). alpha is 2**E times 2/pi to
1216 bits (reduction.TWO_OVER_PI_HEX, which the tests check against mpmath), exact to
2**-245 in its fraction, so M alpha is known to 2**-190: the winner is separated from the
runner-up by far more (the test re-checks the table with mpmath).

Each record: ``x`` (float.hex), ``e``, ``k`` (the multiple of pi/2, as a decimal string),
``log2_r`` (log2 of |x - k pi/2|, 3 decimals). ``closest_in_range`` is also used by
tests/test_trig_reduction.py, which checks it against brute force on small analogues.
"""

from __future__ import annotations

import json
import math
from fractions import Fraction
from pathlib import Path

HERE = Path(__file__).resolve().parent
OUT = HERE / "trig_hard_cases.json"
HEX_BITS = 1216


def two_over_pi() -> int:
    """floor(2/pi * 2**1216), read from the library (one source of the constant)."""
    from boundfit.interval.reduction import TWO_OVER_PI_HEX
    return int(TWO_OVER_PI_HEX, 16)


def _gauss_reduce(vectors, dot):
    """Lagrange-Gauss reduction of two lattice vectors given as integer pairs."""
    b1, b2 = vectors
    while True:
        if dot(b1, b1) > dot(b2, b2):
            b1, b2 = b2, b1
        mu = round(dot(b1, b2) / dot(b1, b1))
        if mu == 0:
            return b1, b2
        b2 = (b2[0] - mu * b1[0], b2[1] - mu * b1[1])


def closest_in_range(alpha: Fraction, lo: int, hi: int) -> tuple[int, int]:
    """(M, k) with lo <= M < hi minimizing |M alpha - k| (exact; ties: the smaller M)."""
    centre, half = Fraction(lo + hi - 1, 2), Fraction(hi - 1 - lo, 2) or Fraction(1, 2)
    delta = Fraction(4, hi - lo)
    while True:
        best = None
        for m, k in _box_points(alpha, centre, half, delta):
            if lo <= m < hi:
                d = abs(m * alpha - k)
                if d <= delta and (best is None or (d, m) < best[0]):
                    best = ((d, m), (m, k))
        if best is not None:
            return best[1]
        delta *= 2


def _box_points(alpha, centre, half, delta):
    """Lattice points (M, k) near the box |M - centre| <= half, |M alpha - k| <= delta."""
    def coords(v):
        return (Fraction(v[0]) / half, (v[0] * alpha - v[1]) / delta)

    def dot(u, v):
        cu, cv = coords(u), coords(v)
        return cu[0] * cv[0] + cu[1] * cv[1]

    b1, b2 = _gauss_reduce(((1, 0), (0, 1)), dot)
    g1, g2 = coords(b1), coords(b2)
    t = (centre / half, Fraction(0))
    det = g1[0] * g2[1] - g1[1] * g2[0]
    ti = (t[0] * g2[1] - t[1] * g2[0]) / det           # t = ti g1 + tj g2
    tj = (g1[0] * t[1] - g1[1] * t[0]) / det
    n1 = dot(b1, b1)
    mu = dot(b1, b2) / n1
    star = dot(b2, b2) - mu * mu * n1                  # |g2*|**2
    reach_j = math.isqrt(int(2 / star) + 1) + 2
    for j in range(math.floor(tj) - reach_j, math.ceil(tj) + reach_j + 1):
        rest = 2 - (j - tj) ** 2 * star
        if rest < 0:
            continue
        reach_i = math.isqrt(int(rest / n1) + 1) + 2
        centre_i = ti - mu * (j - tj)
        for i in range(math.floor(centre_i) - reach_i, math.ceil(centre_i) + reach_i + 1):
            yield (i * b1[0] + j * b2[0], i * b1[1] + j * b2[1])


def hard_case(e: int, big: int) -> dict:
    """The double of [2**e, 2**(e+1)) closest to a multiple of pi/2."""
    E = e - 52
    alpha = Fraction(big * 2**E, 2**HEX_BITS) if E >= 0 else Fraction(big, 2**(HEX_BITS - E))
    whole = math.floor(alpha)
    m, k = closest_in_range(alpha - whole, 2**52, 2**53)
    k += m * whole
    x = math.ldexp(float(m), E)
    import mpmath
    with mpmath.workprec(1400):
        r = mpmath.mpf(m) * mpmath.mpf(2) ** E - k * mpmath.pi / 2
        log2_r = float(mpmath.log(abs(r), 2))
    return {"x": x.hex(), "e": e, "k": str(k), "log2_r": round(log2_r, 3)}


def main() -> None:
    big = two_over_pi()
    cases = [hard_case(e, big) for e in range(1024)]
    OUT.write_text("[\n" + ",\n".join(json.dumps(c) for c in cases) + "\n]\n")
    worst = min(cases, key=lambda c: c["log2_r"])
    print(f"{len(cases)} binades; closest: x = {float.fromhex(worst['x'])!r}, "
          f"|r| = 2**{worst['log2_r']}")


if __name__ == "__main__":
    main()
