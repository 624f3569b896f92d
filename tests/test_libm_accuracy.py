"""The measured error of numpy's exp, log, sin, cos, tan, arctan, arcsin, arccos, sinh, cosh,
tanh, arcsinh, arccosh, arctanh on this platform, and of the C library's asin, acos, exp,
log, sinh, cosh, tanh, asinh, acosh, atanh (the C contractor calls those; Python's math
module calls the same functions).

boundfit widens every libm result by LIBM_ULPS ulps each side. sin, cos and tan are only
called on reduced arguments |r| <= pi/4 (+ 2**-31): interval/reduction.py reduces x
modulo pi/2 itself, with a proved error bound, so libm's own argument reduction is never
relied on. This test measures, against mpmath at 200 bits above the argument's exponent,
the error in ulps of the correct result on a few thousand fixed samples per function (for
sin, cos, tan: the reduced range, tiny and subnormal arguments, the edges +-pi/4 and the
reduced arguments of the hardest doubles, tests/data/trig_hard_cases.json; for the
hyperbolic functions tiny and subnormal arguments, the overflow edge of sinh and cosh
(hyperbolic.OVERFLOW_EDGE, 710.4758...), tanh where it reaches 1 (|x| from 18.5 to 20.5),
arccosh near 1 and arctanh near +-1; elsewhere the overflow and underflow edges), evaluated
the ways boundfit calls libm (contiguous arrays, strided views, single elements), and fails
if the widening would not cover it. Run with ``-s`` to see the figures.

The hyperbolic functions are glibc's (numpy calls libm for them on x86-64 without AVX-512;
tanh is numpy's own SIMD code) and come closest to the widening: sinh and cosh near the
overflow edge reach 1.89 ulps (glibc computes them as (exp(x/2) / 2) * exp(x/2) there, whose
error is about 2 * 0.502 * sqrt(2) + 0.5 = 1.92 ulps at most).
"""

import json
import math
from pathlib import Path

import mpmath
import numpy as np
import pytest
from mpmath import mpf

from boundfit.interval.hyperbolic import OVERFLOW_EDGE, TANH_ONE, TANH_ULPS
from boundfit.interval.reduction import QUARTER_PI, reduce_half_pi
from boundfit.interval.rounding import LIBM_ULPS

HARD_CASES = Path(__file__).resolve().parent / "data" / "trig_hard_cases.json"
RNG = np.random.default_rng(20240601)
N = 1000


def log_uniform(lo_exp, hi_exp, n=N, signed=True):
    x = 10.0 ** RNG.uniform(lo_exp, hi_exp, n)
    return x * RNG.choice([-1.0, 1.0], n) if signed else x


def reduced_hard_cases():
    """r_hi of the doubles closest to multiples of pi/2 (and of their neighbours)."""
    x = np.array([float.fromhex(c["x"]) for c in json.loads(HARD_CASES.read_text())])
    x = np.concatenate([x, -x, np.nextafter(x, math.inf), np.nextafter(x, 0)])
    return reduce_half_pi(x)[1]


SUBNORMALS = np.concatenate([[5e-324, 1e-323, 2.0**-1022 - 2.0**-1074],
                             RNG.uniform(0, 2.0**-1022, 200)])
EDGE = QUARTER_PI * (1 + 2.0**-31)        # the reduced arguments reach at most this
TRIG = np.concatenate([RNG.uniform(-EDGE, EDGE, 2 * N), log_uniform(-320, -0.105),
                       EDGE - log_uniform(-17, -1, N // 2, signed=False), reduced_hard_cases(),
                       SUBNORMALS, -SUBNORMALS, [EDGE, -EDGE, QUARTER_PI, 2.0**-61]])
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
HYPERBOLIC = np.concatenate([
    RNG.uniform(-25, 25, N), log_uniform(-320, 2.85), RNG.uniform(-OVERFLOW_EDGE, OVERFLOW_EDGE, N),
    OVERFLOW_EDGE - log_uniform(-13, 0, N // 2, signed=False), SUBNORMALS, -SUBNORMALS,
    [OVERFLOW_EDGE, -OVERFLOW_EDGE, 709.78, 710.4644190222069, 0.474189239545998,
     0.6946952887293733, 2.0**-26, -(2.0**-26), 0.0]])
NEAR_ONE = 1 - log_uniform(-16, -1, N, signed=False)    # 1 - 1e-16 .. 0.9
# the worst arguments of searches of 60000 to 300000 samples per function over the regions
# of large error (libc tanh: 450000 samples of [1e-4, 2]; glibc documents 2 ulps for it)
WORST_FOUND = {"tanh": [0.5118958486774847, 0.2281292362721975, 0.24616563566022454],
               "arcsinh": [0.5012574055179588], "arccosh": [1.0258148504637392],
               "arctanh": [0.12092390211274018, 0.23377800792285722]}
SAMPLES.update({
    "sinh": HYPERBOLIC, "cosh": HYPERBOLIC,
    "tanh": np.concatenate([RNG.uniform(-25, 25, N), log_uniform(-320, 1.5),
                            RNG.uniform(18.5, 20.5, N // 2), -RNG.uniform(18.5, 20.5, N // 2),
                            SUBNORMALS, -SUBNORMALS, [TANH_ONE, -TANH_ONE, 19.06, 2.0**-26, 0.0],
                            WORST_FOUND["tanh"]]),
    "arcsinh": np.concatenate([log_uniform(-320, 308.25, 2 * N), RNG.uniform(-3, 3, N),
                               SUBNORMALS, -SUBNORMALS, [1.7976931348623157e308, 2.0**-26],
                               WORST_FOUND["arcsinh"]]),
    "arccosh": np.concatenate([2 - NEAR_ONE, 1 + log_uniform(-1, 1, N // 2, signed=False),
                               log_uniform(0, 308.25, N, signed=False),
                               [1.0, 1.0 + 2.0**-52, 1.0 + 2.0**-51, 1.7976931348623157e308],
                               WORST_FOUND["arccosh"]]),
    "arctanh": np.concatenate([RNG.uniform(-1, 1, N)[1:], NEAR_ONE, -NEAR_ONE,
                               log_uniform(-320, 0, 500), SUBNORMALS, -SUBNORMALS,
                               [1.0 - 2.0**-53, -1.0 + 2.0**-53, 2.0**-26, 0.0],
                               WORST_FOUND["arctanh"]]),
})
SAMPLES.update({"arcsin": UNIT, "arccos": UNIT, "libc asin": UNIT, "libc acos": UNIT,
                "libc exp": SAMPLES["exp"], "libc log": SAMPLES["log"]})
ORACLES = {"exp": mpmath.exp, "log": mpmath.log, "sin": mpmath.sin, "cos": mpmath.cos,
           "tan": mpmath.tan, "arctan": mpmath.atan, "arcsin": mpmath.asin,
           "arccos": mpmath.acos, "libc asin": mpmath.asin, "libc acos": mpmath.acos,
           "libc exp": mpmath.exp, "libc log": mpmath.log, "sinh": mpmath.sinh,
           "cosh": mpmath.cosh, "tanh": mpmath.tanh, "arcsinh": mpmath.asinh,
           "arccosh": mpmath.acosh, "arctanh": mpmath.atanh}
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
# the C library's hyperbolic functions (for the C tape), on numpy's samples: numpy's tanh is
# its own SIMD code, the other five are glibc's
for _name, (_numpy_name, _f) in {
        "libc sinh": ("sinh", math.sinh), "libc cosh": ("cosh", math.cosh),
        "libc tanh": ("tanh", math.tanh), "libc asinh": ("arcsinh", math.asinh),
        "libc acosh": ("arccosh", math.acosh), "libc atanh": ("arctanh", math.atanh)}.items():
    SAMPLES[_name], ORACLES[_name], FUNCTIONS[_name] = (SAMPLES[_numpy_name],
                                                      ORACLES[_numpy_name], _libc(_f))


#: Functions widened by more than LIBM_ULPS: tanh (hyperbolic.TANH_ULPS), because numpy falls
#: back to the C library's tanh, which errs by more than 2 ulps (a C kernel calling tanh
#: needs the same margin).
MARGINS = {"tanh": TANH_ULPS, "libc tanh": TANH_ULPS}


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
    x, _, _, worst = max(rows, key=lambda r: r[3])
    print(f"\nlibm {name}: max error {float(worst):.3f} ulps over {len(rows)} samples "
          f"(at x = {x!r})", end="")
    margin = MARGINS.get(name, LIBM_ULPS)
    assert worst < margin, f"{name}({x!r}) is {float(worst):.2f} ulps off (margin {margin})"


# atan2(y, x), numpy's and the C library's (interval/atan2.py and the C tape call them):
# angles in every quadrant, ratios |y/x| from 1e-300 to 1e300 (results near 0, +-pi/2 and
# +-pi), the diagonals, subnormal and huge arguments.
_MAGNITUDES = np.concatenate([log_uniform(-300, 300, 2 * N, signed=False), RNG.uniform(0.5, 2, N),
                              SUBNORMALS, [1.7976931348623157e308, 1.0]])
_ATAN2_X = RNG.choice(_MAGNITUDES, 3 * N) * RNG.choice([-1.0, 1.0], 3 * N)
_ATAN2_Y = np.concatenate([_ATAN2_X[:N] * (1 + RNG.uniform(-1e-3, 1e-3, N)),
                           RNG.choice(_MAGNITUDES, 2 * N)]) * RNG.choice([-1.0, 1.0], 3 * N)
ATAN2_FUNCTIONS = {"arctan2": np.arctan2, "libc atan2": np.vectorize(math.atan2, otypes=[float])}


@pytest.mark.parametrize("name", list(ATAN2_FUNCTIONS))
def test_libm_atan2_error_below_the_widening(name):
    f = ATAN2_FUNCTIONS[name]
    runs = [f(_ATAN2_Y, _ATAN2_X), f(np.repeat(_ATAN2_Y, 2)[::2], np.repeat(_ATAN2_X, 2)[::2]),
            np.array([f(_ATAN2_Y[i:i + 1], _ATAN2_X[i:i + 1])[0] for i in range(_ATAN2_X.size)])]
    worst, at = 0.0, None
    for i, (y, x) in enumerate(zip(_ATAN2_Y, _ATAN2_X)):
        with mpmath.workprec(300):
            exact = mpmath.atan2(mpf(float(y)), mpf(float(x)))
        ulp = mpf(2) ** (max(mpmath.frexp(exact)[1], -1021) - 53) if exact else mpf(2) ** -1074
        error = max(abs(mpf(float(run[i])) - exact) for run in runs) / ulp
        if error > worst:
            worst, at = float(error), (float(y), float(x))
    print(f"\nlibm {name}: max error {worst:.3f} ulps over {_ATAN2_X.size} samples "
          f"(at y, x = {at!r})", end="")
    assert worst < LIBM_ULPS, f"{name}{at!r} is {worst:.2f} ulps off"
