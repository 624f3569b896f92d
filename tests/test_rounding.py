"""The rounding model's building blocks: neighbours, error-free transformations, mode check."""

import platform
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from boundfit.interval import rounding as rnd

any_float = st.floats(allow_nan=False)
finite = st.floats(allow_nan=False, allow_infinity=False)
EDGES = np.array([0.0, -0.0, 5e-324, -5e-324, 2.0**-1022, 2.0**-1021, 2.0**-968, 2.0**-967,
                  1.0, -1.0, rnd.MAX, -rnd.MAX, np.inf, -np.inf])


def _samples():
    rng = np.random.default_rng(7)
    x = rng.standard_normal(20000) * 10.0 ** rng.integers(-320, 308, 20000)
    powers = 2.0 ** np.arange(-1074, 1024)
    return np.concatenate([x, EDGES, powers, -powers, np.nextafter(powers, 0)])


def test_succ_and_pred_are_the_neighbouring_floats():
    x = _samples()
    with np.errstate(all="ignore"):
        assert np.array_equal(rnd.succ(x), np.nextafter(x, np.inf))
        assert np.array_equal(rnd.pred(x), np.nextafter(x, -np.inf))


@settings(max_examples=300, deadline=None)
@given(st.lists(finite, min_size=1, max_size=20), st.lists(finite, min_size=1, max_size=20))
def test_two_sum_is_exact(xs, ys):
    from fractions import Fraction
    n = min(len(xs), len(ys))
    a, b = np.array(xs[:n]), np.array(ys[:n])
    with np.errstate(all="ignore"):
        s, e = rnd.two_sum(a, b)
    for ai, bi, si, ei in zip(a, b, s, e):
        if np.isfinite(si):
            assert Fraction(ai) + Fraction(bi) == Fraction(si) + Fraction(ei)


@settings(max_examples=300, deadline=None)
@given(st.lists(finite, min_size=1, max_size=20), st.lists(finite, min_size=1, max_size=20))
def test_two_prod_is_exact_or_gives_the_sign_or_says_unknown(xs, ys):
    from fractions import Fraction
    n = min(len(xs), len(ys))
    a, b = np.array(xs[:n]), np.array(ys[:n])
    with np.errstate(all="ignore"):
        p, e = rnd.two_prod(a, b)
    for ai, bi, pi, ei in zip(a, b, p, e):
        exact = Fraction(ai) * Fraction(bi)
        if pi == 0 and exact != 0:      # underflow: e carries only the sign of the product
            assert np.sign(ei) == (1 if exact > 0 else -1)
        elif np.isfinite(pi) and np.isfinite(ei):
            assert exact == Fraction(pi) + Fraction(ei)


@settings(max_examples=300, deadline=None)
@given(st.lists(any_float, min_size=1, max_size=20), st.lists(any_float, min_size=1, max_size=20))
def test_directed_operations_bracket_the_exact_result(xs, ys):
    from fractions import Fraction
    n = min(len(xs), len(ys))
    a, b = np.array(xs[:n]), np.array(ys[:n])
    pairs = [(rnd.add_down, rnd.add_up, lambda u, v: u + v),
             (rnd.mul_down, rnd.mul_up, lambda u, v: u * v),
             (rnd.div_down, rnd.div_up, lambda u, v: u / v)]
    with np.errstate(all="ignore"):
        for down, up, exact in pairs:
            lo, hi = down(a, b), up(a, b)
            for ai, bi, l, h in zip(a, b, lo, hi):
                if not (np.isfinite(ai) and np.isfinite(bi)) or (exact is pairs[2][2] and bi == 0):
                    continue
                v = exact(Fraction(ai), Fraction(bi))
                assert (l == -np.inf or Fraction(l) <= v) and (h == np.inf or v <= Fraction(h))


def test_sqrt_directed_rounding_brackets_the_root():
    from fractions import Fraction
    x = np.abs(_samples())
    x = x[np.isfinite(x)]
    with np.errstate(all="ignore"):
        lo, hi = rnd.sqrt_down(x), rnd.sqrt_up(x)
    for xi, l, h in zip(x[::7], lo[::7], hi[::7]):
        assert Fraction(l) ** 2 <= Fraction(xi) <= Fraction(h) ** 2


def test_a_directed_rounding_mode_is_detected_in_a_subprocess():
    """Switching the process to upward rounding (as `import codac` does) must make boundfit
    refuse to compute. Done in a child process: the test process keeps its rounding mode."""
    script = (
        "import ctypes, ctypes.util\n"
        "libm = ctypes.CDLL(ctypes.util.find_library('m'))\n"
        "from boundfit import interval as iv\n"
        "iv.interval(1, 2) + 1\n"
        "libm.fesetround(0x800)  # FE_UPWARD on x86-64\n"
        "try:\n"
        "    iv.interval(1, 2) + 1\n"
        "except iv.RoundingModeError:\n"
        "    print('refused')\n"
    )
    if not (sys.platform.startswith("linux") and platform.machine() == "x86_64"):
        pytest.skip("fesetround constants are those of x86-64 Linux")
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                         timeout=60)
    assert out.stdout.strip() == "refused", out.stderr
