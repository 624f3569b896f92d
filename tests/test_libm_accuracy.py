"""The measured error of numpy's exp, log, sin, cos, tan, arctan, arcsin, arccos on this
platform, and of the C library's asin, acos, exp and log (the C contractor calls those;
Python's math module calls the same functions).

boundfit widens every libm result by LIBM_ULPS ulps each side, and trig results at
|x| >= REDUCTION_LIMIT also by REDUCTION_ERROR absolute (tan: times 1 + tan**2). This test
measures, against mpmath at 200 bits above the argument's exponent, the error in ulps of the
correct result on a few thousand fixed samples per function (huge trig arguments, doubles
next to multiples of pi/2, subnormal inputs and results, the overflow and underflow edges),
evaluated the ways boundfit calls libm (contiguous arrays, strided views, single elements),
and fails if the widening would not cover it. Run with ``-s`` to see the figures.
"""

import math

import mpmath
import numpy as np
import pytest
from mpmath import mpf

from boundfit.interval import trig
from boundfit.interval.rounding import LIBM_ULPS

REDUCTION_LIMIT = getattr(trig, "REDUCTION_LIMIT", math.inf)
REDUCTION_ERROR = getattr(trig, "REDUCTION_ERROR", 0.0)
RNG = np.random.default_rng(20240601)
N = 1000


def log_uniform(lo_exp, hi_exp, n=N, signed=True):
    x = 10.0 ** RNG.uniform(lo_exp, hi_exp, n)
    return x * RNG.choice([-1.0, 1.0], n) if signed else x


def near_half_pi_multiples():
    k = np.concatenate([np.arange(1, 200), RNG.integers(1, 2**62, 300, dtype=np.int64)])
    with mpmath.workprec(300):
        centres = [float(mpmath.pi * int(j) / 2) for j in k]
    out = []
    for c in centres:
        out += [c, math.nextafter(c, math.inf), math.nextafter(c, -math.inf), -c]
    return np.array(out + [6381956970095103 * 2.0**797, -6381956970095103 * 2.0**797])


SUBNORMALS = np.concatenate([[5e-324, 1e-323, 2.0**-1022 - 2.0**-1074],
                             RNG.uniform(0, 2.0**-1022, 200)])
TRIG = np.concatenate([RNG.uniform(-10, 10, N), log_uniform(-320, 308.25), log_uniform(1, 7),
                       near_half_pi_multiples(), SUBNORMALS, -SUBNORMALS,
                       [2.0**20, 2.0**50, 1e22, 1.7976931348623157e308]])
SAMPLES = {
    "exp": np.concatenate([RNG.uniform(-745.2, 709.78, N), RNG.uniform(-1, 1, N),
                           log_uniform(-320, 2, 500), SUBNORMALS, -SUBNORMALS,
                           [709.78, 709.782712893384, -708.39, -745.13, -744.44, 1e-300]]),
    "log": np.concatenate([log_uniform(-323.3, 308.25, N, signed=False),
                           1 + RNG.uniform(-1e-3, 1e-3, N), RNG.uniform(0.5, 2, 500),
                           SUBNORMALS, [1.7976931348623157e308, 1.0 - 2**-53, 1.0 + 2**-52]]),
    "sin": TRIG, "cos": TRIG, "tan": TRIG,
    "arctan": np.concatenate([RNG.uniform(-10, 10, N), log_uniform(-320, 308.25, 2 * N),
                              SUBNORMALS, [1.7976931348623157e308, 2.0**27, 2.0**-27]]),
}
UNIT = np.concatenate([RNG.uniform(-1, 1, N), 1 - log_uniform(-16, -1, N, signed=False),
                       -1 + log_uniform(-16, -1, N, signed=False), log_uniform(-320, 0, 500),
                       SUBNORMALS, [1.0, -1.0, 0.0, 0.7071067811865476, -0.7071067811865476]])
SAMPLES.update({"arcsin": UNIT, "arccos": UNIT, "libc asin": UNIT, "libc acos": UNIT,
                "libc exp": SAMPLES["exp"], "libc log": SAMPLES["log"]})
ORACLES = {"exp": mpmath.exp, "log": mpmath.log, "sin": mpmath.sin, "cos": mpmath.cos,
           "tan": mpmath.tan, "arctan": mpmath.atan, "arcsin": mpmath.asin,
           "arccos": mpmath.acos, "libc asin": mpmath.asin, "libc acos": mpmath.acos,
           "libc exp": mpmath.exp, "libc log": mpmath.log}
def _libc(f):
    """The C library's function (Python's math module calls it) over an array; overflow
    gives inf as in C."""
    def safe(v):
        try:
            return f(v)
        except OverflowError:
            return math.inf
    return np.vectorize(safe, otypes=[float])


FUNCTIONS = {"libc asin": _libc(math.asin), "libc acos": _libc(math.acos),
             "libc exp": _libc(math.exp), "libc log": _libc(math.log)}


def libm_values(f, x):
    """f over x as one contiguous array, as a strided view and element by element."""
    interleaved = np.empty(2 * x.size)
    interleaved[::2] = x
    singles = np.array([f(x[i:i + 1])[0] for i in range(x.size)])
    return [f(x), f(interleaved[::2]), singles]


def measure(name):
    """Per sample: (x, exact value, worst libm error (absolute), that error in ulps)."""
    x = SAMPLES[name]
    runs = libm_values(FUNCTIONS.get(name) or getattr(np, name), x)
    rows = []
    for i, xi in enumerate(x):
        with mpmath.workprec(200 + max(0, math.frexp(xi)[1])):
            exact = ORACLES[name](mpf(float(xi)))
        ulp = mpf(2) ** (max(mpmath.frexp(exact)[1], -1021) - 53) if exact else mpf(2) ** -1074
        error = max(abs(mpf(float(run[i])) - exact) for run in runs)
        rows.append((float(xi), exact, error, error / ulp))
    return rows


@pytest.mark.parametrize("name", list(SAMPLES))
def test_libm_error_below_the_widening(name):
    rows = measure(name)
    far_reaching = name in ("sin", "cos", "tan")
    near = [r for r in rows if not (far_reaching and abs(r[0]) >= REDUCTION_LIMIT)]
    far = [r for r in rows if far_reaching and abs(r[0]) >= REDUCTION_LIMIT]
    x, _, _, worst = max(near, key=lambda r: r[3])
    print(f"\nlibm {name}: max error {float(worst):.3f} ulps over {len(near)} samples "
          f"(at x = {x!r})", end="")
    assert worst < LIBM_ULPS, f"{name}({x!r}) is {float(worst):.2f} ulps off"
    if far:
        x, _, _, worst = max(far, key=lambda r: r[3])

        def uncovered(row):
            """The error left after the absolute margin, in ulps of the exact value."""
            _, exact, error, in_ulps = row
            margin = REDUCTION_ERROR * (1 + exact**2 if name == "tan" else 1)
            return max(mpf(0), error - margin) * in_ulps / error if error else 0
        rest = max(map(uncovered, far))
        print(f"; |x| >= 2**{math.log2(REDUCTION_LIMIT):g}: max {float(worst):.3f} ulps "
              f"(at x = {x!r}), {float(rest):.3f} ulps beyond the absolute margin, "
              f"over {len(far)} samples", end="")
        assert rest < LIBM_ULPS
