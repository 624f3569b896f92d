"""Reverse operations (IEEE 1788-2015 section 10.5.4): the backward rules of contractors.

``f_rev(c, x)`` encloses the hull of ``{x' in x : f(x') in c}``, the part of ``x`` that
``f`` maps into ``c`` (``x`` defaults to the entire line). It always contains that set
(rigour) and is usually the tightest binary64 interval, or a few ulps wider
(see "Tightness" below). Every function is vectorized: operands broadcast like numpy
arrays and run through :func:`kernel.apply` in chunks (or are compositions of vectorized
operations), with no Python loop per element. Empty operands give empty results.

======================  ===========================================================
``sqr_rev(c, x)``       ``x**2 in c``: ``x`` meets ``+-sqrt(c)``
``abs_rev(c, x)``       ``|x| in c``
``pown_rev(c, x, n)``   ``x**n in c`` for an integer ``n`` (IEEE ``pownRev``)
``sqrt_rev(c, x)``      ``sqrt(x) in c``: ``x`` meets ``sqr(c & [0, inf])``
``exp_rev(c, x)``       ``x`` meets ``log(c)``
``log_rev(c, x)``       ``x`` meets ``exp(c)``
``sin_rev(c, x)``       ``sin x in c``, ``x`` of any width (the hull inside ``x``)
``cos_rev(c, x)``       ``cos x in c``
``tan_rev(c, x)``       ``tan x in c``
``atan_rev(c, x)``      ``atan x in c``
``mul_rev(b, c, x)``    ``x*b' in c`` for some ``b'`` in ``b``
``mul_rev_to_pair``     ``(b, c)``: that set as two intervals (IEEE ``mulRevToPair``)
``pow_rev1(b, c, x)``   ``x**y in c`` for some ``y`` in ``b`` (IEEE ``powRev1``)
``pow_rev2(a, c, x)``   ``a'**x in c`` for some ``a'`` in ``a`` (IEEE ``powRev2``)
======================  ===========================================================

``add`` and ``sub`` need no function of their own: the reverse of ``z = x + y`` for ``x`` is
``intersect(x, sub(z, y))``, of ``z = x - y`` it is ``intersect(x, add(z, y))``. The
reverses of sinh, cosh, tanh and atan2 are in hyperbolic.py and atan2.py.

How the results are made rigorous
---------------------------------
* Two-piece preimages (sqr, abs, even powers, mul, pow) are intersected with ``x`` piece
  by piece before the hull is taken: ``sqr_rev([1, 4], [0, 5]) = [1, 2]``, not ``[-2, 2]``.
  A piece that meets ``x`` only in a limit point of the closed hull, proved not to be in
  the set, is dropped: ``mul_rev([-inf, -0.1], [-2.1, -0.4], [-1, 0])`` is empty
  (``x = c'/b'`` tends to 0 as ``b' -> -inf`` but never reaches it).
* Roots (``pown_rev``, ``sqr_rev``) are exact decisions, not libm: a candidate root ``r``
  (``numpy.power`` after an exact scaling by a power of two, one Newton step) is accepted
  as a lower bound only when ``r**n <= c`` is *proved*, by binary powering in
  double-double arithmetic (relative error below ``14 n 2**-106``, decided against a
  margin of ``n 2**-96``) or, in the near-exact cases, by ``elementary.power_up`` (which
  decides exact powers such as ``2**3 = 8``). For ``|n| > 400`` (or if no candidate is proved) an
  ``exp(log(c) / n)`` enclosure with libm margins is used instead.
* sin, cos, tan: the preimage of ``c`` is a union of branches ``[N pi/2 + T, N' pi/2 + T']``
  repeating with the period, where ``T`` is an asin, acos or atan value of magnitude at most
  ``pi/4`` (asin(v) = pi/2 - acos(v) for v > 1/sqrt 2, atan(v) = pi/2 - atan(1/v) for v > 1,
  and so on), from numpy widened by ``LIBM_ULPS`` ulps (arcsin/arccos are measured against
  mpmath in tests/test_reverse.py, arctan in the libm accuracy tests). ``N pi/2`` is
  enclosed from a three-part pi/2 (``fl(pi/2)`` plus a bracketed remainder; ``N fl(pi/2)``
  is exact via TwoProduct) and added to ``T`` with one final outward rounding. For each end
  of ``x`` the branches of the period holding it and of its neighbours are considered: the
  lower bound is the start of the first branch that can reach ``x.lo`` (the upper bound
  mirrors), so an ``x`` spanning any number of periods costs the same.
* An end of ``x`` of magnitude ``>= 2**50``, where the float period index is not proved, is
  searched relative to its own quadrant: ``x = n pi/2 + r`` by the proved argument reduction
  of reduction.py (``n mod 4`` exact, ``r`` enclosed), the branches shifted by ``-n mod 4``
  quadrants, and the bound found is ``x + (b - r)`` rounded outward. An infinite end is
  kept as it is. Where an end is infinite or huge the result is also emptied when the
  forward image ``f(x)`` misses ``c`` (near a huge x a branch rounds out to an ulp of x,
  which may hold no point of the preimage).
* exp_rev, log_rev, sqrt_rev, pow_rev1 and pow_rev2 are compositions of the rigorous
  forward operations (``pow_rev1``: ``exp(mul_rev(b, log c))``; ``pow_rev2``:
  ``mul_rev(log a, log c)``), plus the points 0 and 1 of pow's domain handled exactly.

Tightness (binary64; measured by tests/test_reverse.py, reported in
build/reverse_report.txt): sqr, abs, pown (``|n| <= 400``), mul and mulRevToPair give the
tightest result (mul inherits div_extended: one ulp beyond the error-free range,
``2**-960`` to ``2**995``); sin, cos, tan are at most ``LIBM_ULPS + 1`` ulps wider (the libm
margin on ``T``, and only where the bound is not an end of ``x``); atan, exp and log
inherit the ``LIBM_ULPS`` widening of tan, log and exp; pow_rev2 is a few ulps wider
(log, log, division), pow_rev1 more where ``|log c|`` is large, since exp turns the
absolute error of ``log(c) / y`` into a relative one (median 9, max 69 ulps for
``|log c| <= 10``; about ``|log c|`` times a few ulps in general).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from . import rounding as rnd
from .arithmetic import div, div_extended
from .array import IntervalArray, as_interval, entire
from .elementary import exp, log, power_down, power_up, sqrt
from .elementwise import apply
from .reduction import reduce_enclosed
from .setops import hull, intersect
from .trig import cos, sin, tan

INF = rnd.INF

# pi/2 = _H1 + rem with _R_LO <= rem <= _R_HI (checked against mpmath in the tests).
_H1 = float.fromhex("0x1.921fb54442d18p+0")          # fl(pi/2) < pi/2
_R_LO = float.fromhex("0x1.1a62633145c06p-54")
_R_HI = float.fromhex("0x1.1a62633145c07p-54")
_HALF_PI_UP = float(np.nextafter(_H1, INF))         # the least float above pi/2
_LIMIT = 2.0**50                                     # float period index proved below this
_SQRT_HALF = 0.7071067811865476                      # branch switch of asin/acos


# --- helpers on floats ----------------------------------------------------------------

def _entire_default(x: Any) -> IntervalArray:
    return entire(()) if x is None else as_interval(x)


def _exact_at(arg, value, at, exact):
    hit = arg == at
    return np.where(hit, exact, value) if hit.any() else value


def _hull_of_pieces(xl, xh, pieces):
    """Hull of x intersected with each piece [pl, ph] (a piece with pl > ph is empty)."""
    lo = np.full(np.broadcast(xl, xh).shape, INF)
    hi = np.full(lo.shape, -INF)
    for pl, ph in pieces:
        il = np.maximum(xl, pl)
        ih = np.minimum(xh, ph)
        ok = il <= ih
        lo = np.where(ok, np.minimum(lo, il), lo)
        hi = np.where(ok, np.maximum(hi, ih), hi)
    return lo, hi, lo > hi


def _half_pi_multiple_plus(n, t, up: bool):
    """A bound (lower, or upper when ``up``) of the real n*pi/2 + t, n integer-valued.

    n*fl(pi/2) = p + e exactly (TwoProduct; |n| < 2**52), n*rem lies in a rounded product
    of n with [_R_LO, _R_HI], p + t = s + e2 exactly (TwoSum); the small terms are summed
    with rounding in the safe direction and added to s with one final rounding.
    """
    p, e = rnd.two_prod(n, _H1)
    if up:
        r = rnd.mul_up(n, np.where(n >= 0, _R_HI, _R_LO))
        s, e2 = rnd.two_sum(p, t)
        return rnd.add_up(s, rnd.add_up(rnd.add_up(e, e2), r))
    r = rnd.mul_down(n, np.where(n >= 0, _R_LO, _R_HI))
    s, e2 = rnd.two_sum(p, t)
    return rnd.add_down(s, rnd.add_down(rnd.add_down(e, e2), r))


def _asin_parts(v, up: bool):
    """asin(v) = N*pi/2 + T for v in [-1, 1], |T| <= pi/4; returns N and a bound of T.

    |v| <= 1/sqrt(2): N = 0, T = asin v; v > 1/sqrt 2: N = 1, T = -acos v;
    v < -1/sqrt 2: N = -1, T = acos(-v). asin 0 = 0 and acos 1 = 0 are exact.
    """
    a = np.abs(v)
    asin = np.arcsin(v)
    acos = np.arccos(a)
    if up:
        t_mid = rnd.libm_up(asin)
        t_pos = np.minimum(-rnd.libm_down(acos), 0.0)
        t_neg = rnd.libm_up(acos)
    else:
        t_mid = rnd.libm_down(asin)
        t_pos = -rnd.libm_up(acos)
        t_neg = np.maximum(rnd.libm_down(acos), 0.0)
    t_mid = _exact_at(v, t_mid, 0.0, 0.0)
    one = a == 1.0
    t_pos = np.where(one, 0.0, t_pos)
    t_neg = np.where(one, 0.0, t_neg)
    n = np.where(v > _SQRT_HALF, 1.0, np.where(v < -_SQRT_HALF, -1.0, 0.0))
    t = np.where(v > _SQRT_HALF, t_pos, np.where(v < -_SQRT_HALF, t_neg, t_mid))
    return n, t


def _atan_parts(v, up: bool):
    """atan(v) = N*pi/2 + T, |T| <= pi/4: N = 0 for |v| <= 1, else N = sign v and
    T = -atan(1/v) (1/v rounded in the safe direction); atan(+-inf) = +-pi/2 exactly."""
    big = np.abs(v) > 1.0
    safe = np.where(big, v, 2.0)
    if up:
        t_mid = rnd.libm_up(np.arctan(v))
        inv = rnd.div_down(1.0, safe)
        t_big = -rnd.libm_down(np.arctan(inv))
        t_big = np.where(v > 0, np.minimum(t_big, 0.0), t_big)
    else:
        t_mid = rnd.libm_down(np.arctan(v))
        inv = rnd.div_up(1.0, safe)
        t_big = -rnd.libm_up(np.arctan(inv))
        t_big = np.where(v < 0, np.maximum(t_big, 0.0), t_big)
    t_mid = _exact_at(v, t_mid, 0.0, 0.0)
    t_big = np.where(inv == 0, 0.0, t_big)
    n = np.where(big, np.sign(v), 0.0)
    return n, np.where(big, t_big, t_mid)


# --- periodic preimages -----------------------------------------------------------------

def _periodic_hull(xl, xh, branches, period: int, offset: int):
    """Bounds of the hull of x intersected with a periodic union of branches.

    ``branches`` lists, in increasing order, the branches of period 0 as
    (sN, sT, eN, eT): the branch is [sN pi/2 + s, eN pi/2 + e] with sT <= s and e <= eT;
    period j adds j*period to sN and eN. All branches of period j lie in
    [(j*period + offset) pi/2, ((j+1)*period + offset) pi/2].

    If x.lo lies in period j, the first branch ending at or after x.lo is in period j or
    j+1, and the last branch starting at or before x.hi is in period j or j-1. The float
    estimate of j is off by at most one for |x| < 2**50, so four periods are searched.
    Among them the lower bound takes the start of the first branch whose upper-rounded end
    reaches x.lo: that branch is the true one or an earlier one, so its start is a lower
    bound. The upper bound mirrors.

    An end of magnitude >= 2**50 is searched in coordinates relative to its own quadrant:
    x = n pi/2 + r (reduction.reduce_enclosed: q = n mod 4 proved, r_dn <= r <= r_up). The
    union is invariant under shifts by 4 quadrants (period divides 4), so shifted by
    -n pi/2 it is the same union with every N lowered by q, and x becomes r (r_dn for the
    lower bound: a branch reaching r reaches r_dn; r_up for the upper). A bound b found
    there is the real n pi/2 + b = x + (b - r), rounded outward. Infinite ends are kept.
    The third result marks where an end is infinite or huge (see the return).
    """
    lo, found_lo = _first_start(xl, branches, period, offset)
    hi, found_hi = _last_end(xh, branches, period, offset)
    lo = np.where(found_lo, np.maximum(xl, lo), xl)
    hi = np.where(found_hi, np.minimum(xh, hi), xh)
    # where an end is infinite or huge the caller also tests the forward image: a branch
    # near a huge x rounds out to a whole ulp of x, which may hold no preimage point
    return lo, hi, ~((np.abs(xl) < _LIMIT) & (np.abs(xh) < _LIMIT))


def _local(x):
    """Where |x| >= 2**50 (finite): q and r_dn <= r <= r_up of x = n pi/2 + r."""
    big = (np.abs(x) >= _LIMIT) & np.isfinite(x)
    if not big.any():
        return big, 0, x, x
    q, r_dn, r_up = reduce_enclosed(np.where(big, x, 0.0))
    return big, np.where(big, q, 0), r_dn, r_up


def _period_index(x, period: int, offset):
    """The float estimate of the period j holding x (branches of period j lie in
    [(j*period + offset) pi/2, ((j+1)*period + offset) pi/2])."""
    return np.floor((x - offset * _H1) / (period * _H1))


def _first_start(xl, branches, period: int, offset: int):
    """A lower bound of the start of the first branch that reaches x.lo, and whether one
    was found (x.lo finite)."""
    big, q, r_dn, r_up = _local(xl)
    ok = np.isfinite(xl)
    x_safe = np.where(ok, np.where(big, r_dn, xl), 0.0)
    j0 = _period_index(x_safe, period, offset - q)      # the shifted union's periods
    shape = np.broadcast(xl, x_safe).shape
    sel_n, sel_t = np.zeros(shape), np.zeros(shape)
    found = np.zeros(shape, dtype=bool)
    for dj in (2, 1, 0, -1):
        base = (j0 + dj) * period - q
        for s_n, s_t, e_n, e_t in reversed(branches):
            reach = _compare(base + e_n, e_t, x_safe, end=True)
            sel_n = np.where(reach, base + s_n, sel_n)
            sel_t = np.where(reach, s_t, sel_t)
            found |= reach
    start = _half_pi_multiple_plus(sel_n, sel_t, up=False)
    if big.any():
        start = np.where(big, rnd.add_down(xl, rnd.add_down(start, -r_up)), start)
    return start, found & ok


def _last_end(xh, branches, period: int, offset: int):
    """An upper bound of the end of the last branch that starts at or below x.hi."""
    big, q, r_dn, r_up = _local(xh)
    ok = np.isfinite(xh)
    x_safe = np.where(ok, np.where(big, r_up, xh), 0.0)
    j0 = _period_index(x_safe, period, offset - q)
    shape = np.broadcast(xh, x_safe).shape
    sel_n, sel_t = np.zeros(shape), np.zeros(shape)
    found = np.zeros(shape, dtype=bool)
    for dj in (-2, -1, 0, 1):
        base = (j0 + dj) * period - q
        for s_n, s_t, e_n, e_t in branches:
            reach = _compare(base + s_n, s_t, x_safe, end=False)
            sel_n = np.where(reach, base + e_n, sel_n)
            sel_t = np.where(reach, e_t, sel_t)
            found |= reach
    end = _half_pi_multiple_plus(sel_n, sel_t, up=True)
    if big.any():
        end = np.where(big, rnd.add_up(xh, rnd.add_up(end, -r_dn)), end)
    return end, found & ok


def _compare(n, t, x, end: bool):
    """end: may the branch end n pi/2 + t reach x (is its upper bound >= x)? Else: may the
    start n pi/2 + t lie at or below x (is its lower bound <= x)?

    Decided from the float value v = fl(fl(n fl(pi/2)) + t) where it is farther than
    2**-49 (|n| + |v| + |x|) from x (its error, and that of v - x, are below half that);
    only the rest get the rigorous bound. Either answer is valid there: "yes" because it is
    the rigorous test, "no" because then the real endpoint is on the far side of x.
    """
    v = n * _H1 + t
    diff = v - x
    margin = 2.0**-49 * (np.abs(n) + np.abs(v) + np.abs(x))
    answer = diff > margin if end else diff < -margin
    unsure = np.abs(diff) <= margin
    if unsure.any():
        n, t, x = (np.broadcast_to(a, unsure.shape)[unsure] for a in (n, t, x))
        bound = _half_pi_multiple_plus(n, t, up=end)
        answer[unsure] = (bound >= x) if end else (bound <= x)
    return answer


def _forward_miss(forward, xl, xh, cl, ch, mask):
    """Where mask: does the forward image f(x) miss c (so the preimage in x is empty)?"""
    miss = np.zeros(mask.shape, dtype=bool)
    if mask.any():
        image = forward(IntervalArray._make(xl[mask], xh[mask], False))
        miss[mask] = (image.hi < cl[mask]) | (image.lo > ch[mask])
    return miss


def _sincos_rev_kernel(which: str):
    shift = 0 if which == "sin" else -1        # cos x = sin(x + pi/2)
    forward = sin if which == "sin" else cos

    def kernel(cl, ch, xl, xh):
        cl, ch, xl, xh = np.broadcast_arrays(cl, ch, xl, xh)
        lo_c = np.maximum(cl, -1.0)
        hi_c = np.minimum(ch, 1.0)
        no_c = lo_c > hi_c
        lo_c = np.where(no_c, 0.0, lo_c)
        hi_c = np.where(no_c, 0.0, hi_c)
        a_n, a_t = _asin_parts(lo_c, up=False)     # asin(c.lo) >= a_n pi/2 + a_t
        b_n, b_t = _asin_parts(hi_c, up=True)      # asin(c.hi) <= b_n pi/2 + b_t
        # sin^-1 c = U_k [asin c.lo, asin c.hi] + 2k pi  u  [pi - asin c.hi, pi - asin c.lo] + 2k pi
        branches = [(a_n + shift, a_t, b_n + shift, b_t),
                    (2 - b_n + shift, -b_t, 2 - a_n + shift, -a_t)]
        lo, hi, unproved = _periodic_hull(xl, xh, branches, 4, -1 + shift)
        empty = no_c | (lo > hi)
        empty |= _forward_miss(forward, xl, xh, cl, ch, unproved & ~empty)
        return lo, hi, empty

    return kernel


def _tan_rev_kernel(cl, ch, xl, xh):
    cl, ch, xl, xh = np.broadcast_arrays(cl, ch, xl, xh)
    a_n, a_t = _atan_parts(cl, up=False)
    b_n, b_t = _atan_parts(ch, up=True)
    lo, hi, unproved = _periodic_hull(xl, xh, [(a_n, a_t, b_n, b_t)], 2, -1)
    empty = lo > hi
    empty |= _forward_miss(tan, xl, xh, cl, ch, unproved & ~empty)
    return lo, hi, empty


# --- roots for pown_rev -------------------------------------------------------------------

# Each double-double product below has a relative error under 7 * 2**-106 (Joldes, Muller,
# Popescu 2017, DWTimesDW1); in r**m an error in a partial power is raised to at most the
# m-th power, so r**m is within about 14 m 2**-106 relative. Decisions need a margin of
# m * 2**-96, 64 times that.
_DD_TOL_PER_N = 2.0**-96
_DD_MAX_N = 400             # scaled powers stay within [2**-800, 2**800]


def _dd_mul(ah, al, bh, bl):
    """(ah + al)(bh + bl) in double-double (DWTimesDW1, al*bl dropped)."""
    p, e = rnd.two_prod(ah, bh)
    e = e + (ah * bl + al * bh)
    h = p + e
    return h, e - (h - p)


def _dd_pow(r, n: int):
    """r**n in double-double, by binary powering (r > 0 float, moderate magnitude)."""
    result = None
    sq = (r, np.zeros_like(r))
    while True:
        if n & 1:
            result = sq if result is None else _dd_mul(*result, *sq)
        n >>= 1
        if not n:
            return result
        sq = _dd_mul(*sq, *sq)


def _root(y, m: int, inverse: bool, up: bool):
    """A bound (lower, or upper when ``up``) of y**(1/m), or of y**(-1/m) when ``inverse``,
    for y >= 0 (0 and inf allowed) and an integer m >= 1. See the module docstring."""
    zero, inf = y == 0, y == INF
    special = np.where(zero, INF if inverse else 0.0, np.where(inf, 0.0 if inverse else INF, 0.0))
    is_special = zero | inf
    safe = np.where(is_special, 1.0, y)
    if m == 1 and not inverse:
        value = safe
    elif m <= 2 and (m == 1) == inverse:
        # 1/y and sqrt(y) are tightest where the error-free transformations apply; the
        # rest (|y| beyond 2**+-900) goes through the scaled search
        if inverse:
            value = rnd.div_up(1.0, safe) if up else rnd.div_down(1.0, safe)
        else:
            value = rnd.sqrt_up(safe) if up else rnd.sqrt_down(safe)
        extreme = (safe < 2.0**-900) | (safe > 2.0**900)
        if extreme.any():
            value = value.copy()
            found = _root_search(safe[extreme], m, inverse, up)
            value[extreme] = np.where(np.isnan(found), value[extreme], found)
    else:
        if m <= _DD_MAX_N:
            value = _root_search(safe, m, inverse, up)
        else:
            value = np.full(safe.shape, np.nan)
        failed = np.isnan(value)
        if failed.any():
            value = np.where(failed, _root_via_log(safe, m, inverse, up), value)
    return np.where(is_special, special, value)


def _root_search(y, m: int, inverse: bool, up: bool):
    """The tightest float bound of the root among candidates, each proved; NaN if none.

    y = M 2**E (M in [0.5, 1)); with E = m s + t (direct) or -E = m s + t (inverse),
    0 <= t < m, the root is 2**s times the root of the scaled y' = M 2**t (M 2**-t); that
    root lies in (0.5, 4), so its m-th power stays in a moderate range where the
    double-double products are accurate (see _DD_TOL_PER_N). G(r) = r**m A - B with
    (A, B) = (1, y') or (y', 1) is increasing in r, zero at the root. The numpy.power
    guess gets one Newton step (from the double-double residual) and the four floats
    around it are tried: a candidate is a lower bound when G(r) <= 0 is proved (an upper
    bound when G(r) >= 0 is).
    """
    mant, expo = np.frexp(y)
    expo = expo.astype(np.float64)
    s = np.floor((-expo if inverse else expo) / m)
    t = (-expo if inverse else expo) - m * s
    scaled = np.ldexp(mant, (-t if inverse else t).astype(np.int64))

    def residual(r):
        h, l = _dd_pow(r, m)
        if inverse:
            h, e = rnd.two_prod(h, scaled)
            return (h - 1.0) + (e + l * scaled), h
        return (h - scaled) + l, h

    guess = np.power(scaled, (-1.0 if inverse else 1.0) / m)
    d, h = residual(guess)
    guess = guess - d * guess / (m * h)             # Newton: G'(r) = m r**(m-1) A ~ m h / r
    tol = m * _DD_TOL_PER_N
    result = np.full(y.shape, np.nan)
    for k in ((2, 1, 0, -1) if up else (-2, -1, 0, 1)):
        r = rnd.succ_n(guess, k) if k > 0 else rnd.pred_n(guess, -k)
        d, h = residual(r)
        proved = (d > tol * h) if up else (d < -tol * h)
        unsure = ~proved & (np.abs(d) <= tol * h)
        if unsure.any():                            # exact powers: r**m A == B
            ru, yu = r[unsure], scaled[unsure]
            if up:
                p = power_down(ru, m)
                proved[unsure] = (rnd.mul_down(p, yu) >= 1.0) if inverse else (p >= yu)
            else:
                p = power_up(ru, m)
                proved[unsure] = (rnd.mul_up(p, yu) <= 1.0) if inverse else (p <= yu)
        result = np.where(proved, r, result)
    # 2**s r is exact unless it overflows or is subnormal (only 1/y gets there); then the
    # exact scaling back says on which side of 2**s r the rounded value fell
    s = s.astype(np.int64)
    out = np.ldexp(result, s)
    back = np.ldexp(out, -s)
    if up:
        return np.where(back < result, rnd.succ(out), out)
    return np.where(back > result, np.maximum(rnd.pred(out), 0.0), out)


def _root_via_log(y, m: int, inverse: bool, up: bool):
    """exp(+-log(y) / m) with libm margins (a valid, looser fallback)."""
    ly = np.log(y)
    l_lo = _exact_at(y, rnd.libm_down(ly), 1.0, 0.0)
    l_hi = _exact_at(y, rnd.libm_up(ly), 1.0, 0.0)
    if inverse:
        l_lo, l_hi = -l_hi, -l_lo
    if up:
        q = rnd.div_up(l_hi, float(m))
        return _exact_at(q, rnd.libm_up(np.exp(q)), 0.0, 1.0)
    q = rnd.div_down(l_lo, float(m))
    return _exact_at(q, np.maximum(rnd.libm_down(np.exp(q)), 0.0), 0.0, 1.0)


def _odd_root(v, m: int, up: bool):
    """A bound of the real m-th root of v for odd m: -root(-v) for v < 0."""
    out = np.empty(v.shape)
    neg = v < 0
    out[~neg] = _root(v[~neg], m, False, up)
    out[neg] = -_root(-v[neg], m, False, not up)
    return out


def _pown_rev_kernel(n: int):
    m = abs(n)

    def kernel(cl, ch, xl, xh):
        cl, ch, xl, xh = np.broadcast_arrays(cl, ch, xl, xh)
        if n == 0:                                  # x**0 = 1 everywhere
            miss = (cl > 1.0) | (ch < 1.0)
            return xl, xh, miss
        if n > 0 and n % 2 == 1:                    # odd: increasing bijection
            lo = np.maximum(_odd_root(cl, m, up=False), xl)
            hi = np.minimum(_odd_root(ch, m, up=True), xh)
            return lo, hi, lo > hi
        if n > 0:                                   # even: |x| in root(c & [0, inf])
            c0 = np.maximum(cl, 0.0)
            r_lo = _root(c0, m, False, False)
            r_hi = _root(np.maximum(ch, 0.0), m, False, True)
            r_lo = np.where(ch < 0, INF, r_lo)      # c misses [0, inf]: no piece
            return _hull_of_pieces(xl, xh, [(-r_hi, -r_lo), (r_lo, r_hi)])
        # n < 0: x**n = 1 / x**m, never 0; positive values come from x > 0 (and, for even
        # m, from x < 0), decreasing in |x|: |x| in [c.hi**(-1/m), max(c.lo, 0)**(-1/m)]
        pos = ch > 0
        r_lo = np.where(pos, _root(np.maximum(ch, 0.0), m, True, False), INF)
        r_hi = np.where(pos, _root(np.maximum(cl, 0.0), m, True, True), -INF)
        if m % 2 == 0:
            pieces = [(-r_hi, -r_lo), (r_lo, r_hi)]
        else:   # odd m: negative values y in [c.lo, min(c.hi, 0)] from x = -(-y)**(-1/m)
            neg = cl < 0
            n_lo = np.where(neg, -_root(-np.minimum(ch, 0.0), m, True, True), INF)
            n_hi = np.where(neg, -_root(np.where(neg, -cl, 0.0), m, True, False), -INF)
            pieces = [(n_lo, n_hi), (r_lo, r_hi)]
        lo, hi, empty = _hull_of_pieces(xl, xh, pieces)
        # x = 0 is outside the domain; [0, 0] can only be the limit of the closed hull
        return lo, hi, empty | ((lo == 0) & (hi == 0))

    return kernel


# --- simple kernels ---------------------------------------------------------------------

def _abs_rev_kernel(cl, ch, xl, xh):
    c_lo = np.where(ch < 0, INF, np.maximum(cl, 0.0))
    return _hull_of_pieces(xl, xh, [(-ch, -c_lo), (c_lo, ch)])


def _sqrt_rev_kernel(cl, ch, xl, xh):
    c_lo = np.maximum(cl, 0.0)
    lo = np.maximum(np.maximum(rnd.mul_down(c_lo, c_lo), 0.0), xl)
    hi = np.minimum(rnd.mul_up(ch, ch), xh)
    return lo, hi, (ch < 0) | (lo > hi)


def _atan_rev_kernel(cl, ch, xl, xh):
    # atan maps onto (-pi/2, pi/2); a float c.lo <= -_HALF_PI_UP lies below -pi/2.
    lo = np.where(cl <= -_HALF_PI_UP, -INF,
                  _exact_at(cl, rnd.libm_down(np.tan(np.clip(cl, -_H1, _H1))), 0.0, 0.0))
    hi = np.where(ch >= _HALF_PI_UP, INF,
                  _exact_at(ch, rnd.libm_up(np.tan(np.clip(ch, -_H1, _H1))), 0.0, 0.0))
    miss = (ch <= -_HALF_PI_UP) | (cl >= _HALF_PI_UP)
    lo, hi = np.maximum(lo, xl), np.minimum(hi, xh)
    return lo, hi, miss | (lo > hi)


# --- public functions ---------------------------------------------------------------------

def sqr_rev(c: Any, x: Any = None) -> IntervalArray:
    """``hull {x' in x : x'**2 in c}``: x met with [-sqrt c.hi, -sqrt c.lo] and with
    [sqrt c.lo, sqrt c.hi], piece by piece, before the hull is taken.

    Parameters
    ----------
    c : IntervalArray or array_like
        The values ``x'**2`` must take (anything :func:`as_interval` takes: numbers are points,
        exact values enclosed outward).
    x : IntervalArray or array_like, optional
        The argument's prior enclosure, broadcast with the others; default None: the entire
        line.

    Returns
    -------
    IntervalArray
        An enclosure of the hull within ``x``, rounded outward (the tightest: the roots are
        sqrt's correctly rounded directed bounds); empty where no point qualifies or an operand
        is empty.

    Examples
    --------
    >>> from boundfit import interval as iv
    >>> iv.sqr_rev(iv.interval(0, 4))
    interval(-2, 2)
    >>> iv.sqr_rev(iv.interval(1, 4), iv.interval(0, 5))    # not [-2, 2]
    interval(1, 2)
    >>> iv.sqr_rev(iv.interval(-2, -1))
    empty()
    """
    root = sqrt(c)
    xs = _entire_default(x)
    return hull(intersect(xs, -root), intersect(xs, root))


def abs_rev(c: Any, x: Any = None) -> IntervalArray:
    """``hull {x' in x : |x'| in c}``: x met with [-c.hi, -c.lo] and with [c.lo, c.hi]
    (c's part below 0 left out), piece by piece (exact: no rounding).

    Parameters
    ----------
    c : IntervalArray or array_like
        The values ``|x'|`` must take (anything :func:`as_interval` takes: numbers are points,
        exact values enclosed outward).
    x : IntervalArray or array_like, optional
        The argument's prior enclosure, broadcast with the others; default None: the entire
        line.

    Returns
    -------
    IntervalArray
        An enclosure of the hull within ``x``, rounded outward; empty where no point
        qualifies or an operand is empty.

    Examples
    --------
    >>> from boundfit import interval as iv
    >>> iv.abs_rev(iv.interval(1, 2))
    interval(-2, 2)
    >>> iv.abs_rev(iv.interval(1, 2), iv.interval(0, 5))
    interval(1, 2)
    """
    return apply(_abs_rev_kernel, c, _entire_default(x), creates_empty=True)


def pown_rev(c: Any, x: Any, n: int) -> IntervalArray:
    """``hull {x' in x : x'**n in c}`` for an integer n (IEEE 1788 pownRev).

    Odd n > 0: x met with [root c.lo, root c.hi]; even n > 0: with the two pieces
    +-[root c.lo, root c.hi] of c's part at or above 0; n = 0: x where 1 is in c, else
    empty; n < 0: x' = 0 is outside the domain (pown_rev([0, 0], x, -1) is empty) but the
    hull is closed: pown_rev([-inf, 0], [-1, 1], -1) = [-1, 0]. The roots are decided
    exactly (a candidate is kept only where its power is proved on the right side of c's
    bound), not taken from libm.

    Parameters
    ----------
    c : IntervalArray or array_like
        The values ``x'**n`` must take (anything :func:`as_interval` takes: numbers are points,
        exact values enclosed outward).
    x : IntervalArray or array_like or None
        The argument's prior enclosure, broadcast with ``c``; None: the entire line.
    n : int
        The exponent (a Python or numpy integer, not a bool or a float).

    Returns
    -------
    IntervalArray
        An enclosure of the hull within ``x``, rounded outward (the tightest for ``|n| <= 400``);
        empty where no point qualifies or an operand is empty.

    Raises
    ------
    TypeError
        If ``n`` is not an integer.

    Examples
    --------
    >>> from boundfit import interval as iv
    >>> iv.pown_rev(iv.interval(8), None, 3)
    interval(2, 2)
    >>> iv.pown_rev(iv.interval(2), None, 3)            # the cube root of 2, enclosed
    interval(1.259921049894873, 1.2599210498948732)
    >>> iv.pown_rev(iv.interval(1, 4), iv.interval(0, 5), 2)
    interval(1, 2)
    >>> iv.pown_rev(iv.interval(0), iv.interval(-5, 5), -1)
    empty()
    """
    if isinstance(n, (bool, np.bool_)) or not isinstance(n, (int, np.integer)):
        raise TypeError(f"pown exponent must be an integer, got {type(n).__name__}")
    return apply(_pown_rev_kernel(int(n)), c, _entire_default(x), creates_empty=True)


def sqrt_rev(c: Any, x: Any = None) -> IntervalArray:
    """``hull {x' in x : sqrt(x') in c}`` = x met with ``[max(c.lo, 0)**2, c.hi**2]``.

    Parameters
    ----------
    c : IntervalArray or array_like
        The values ``sqrt(x')`` must take (anything :func:`as_interval` takes: numbers are points,
        exact values enclosed outward).
    x : IntervalArray or array_like, optional
        The argument's prior enclosure, broadcast with the others; default None: the entire
        line.

    Returns
    -------
    IntervalArray
        An enclosure of the hull within ``x``, rounded outward (the squares' exact error
        terms decide the rounding: the tightest, but for one ulp where c.lo or c.hi is tiny
        or huge); empty where no point qualifies or an operand is empty.

    Examples
    --------
    >>> from boundfit import interval as iv
    >>> iv.sqrt_rev(iv.interval(1, 2))
    interval(1, 4)
    >>> iv.sqrt_rev(iv.interval(-2, -1))
    empty()
    """
    return apply(_sqrt_rev_kernel, c, _entire_default(x), creates_empty=True)


def exp_rev(c: Any, x: Any = None) -> IntervalArray:
    """``hull {x' in x : exp(x') in c}`` = x met with log(c) (c's part above 0).

    Parameters
    ----------
    c : IntervalArray or array_like
        The values exp(x') must take (anything :func:`as_interval` takes: numbers are points,
        exact values enclosed outward).
    x : IntervalArray or array_like, optional
        The argument's prior enclosure, broadcast with the others; default None: the entire
        line.

    Returns
    -------
    IntervalArray
        An enclosure of the hull within ``x``, rounded outward (:func:`log`'s ``LIBM_ULPS``
        widening); empty where no point qualifies or an operand is empty.

    Examples
    --------
    >>> from boundfit import interval as iv
    >>> iv.exp_rev(iv.interval(0, 1))
    interval(float('-inf'), 0)
    >>> iv.exp_rev(iv.interval(-1, 0))
    empty()
    """
    return intersect(_entire_default(x), log(c))


def log_rev(c: Any, x: Any = None) -> IntervalArray:
    """``hull {x' in x : log(x') in c}`` = x met with exp(c), empty where that is [0, 0]
    (x' = 0 is outside log's domain, only the limit of exp at -inf).

    Parameters
    ----------
    c : IntervalArray or array_like
        The values log(x') must take (anything :func:`as_interval` takes: numbers are points,
        exact values enclosed outward).
    x : IntervalArray or array_like, optional
        The argument's prior enclosure, broadcast with the others; default None: the entire
        line.

    Returns
    -------
    IntervalArray
        An enclosure of the hull within ``x``, rounded outward (:func:`exp`'s ``LIBM_ULPS``
        widening); empty where no point qualifies or an operand is empty.

    Examples
    --------
    >>> from boundfit import interval as iv
    >>> iv.log_rev(iv.interval(0, 1))
    interval(1, 2.718281828459046)
    >>> iv.log_rev(iv.interval(0), iv.interval(2, 3))
    empty()
    """
    r = intersect(_entire_default(x), exp(c))
    return _masked(r, (r.lo == 0) & (r.hi == 0))


def atan_rev(c: Any, x: Any = None) -> IntervalArray:
    """``hull {x' in x : atan(x') in c}`` = x met with tan(c), c's part in (-pi/2, pi/2);
    an end of c beyond +-pi/2 leaves that side of x unbounded.

    Parameters
    ----------
    c : IntervalArray or array_like
        The values atan(x') must take (anything :func:`as_interval` takes: numbers are points,
        exact values enclosed outward).
    x : IntervalArray or array_like, optional
        The argument's prior enclosure, broadcast with the others; default None: the entire
        line.

    Returns
    -------
    IntervalArray
        An enclosure of the hull within ``x``, rounded outward (libm's tan widened by
        ``LIBM_ULPS`` ulps); empty where no point qualifies or an operand is empty.

    Examples
    --------
    >>> from boundfit import interval as iv
    >>> iv.atan_rev(iv.interval(0, 1))              # [0, tan 1]
    interval(0, 1.5574077246549027)
    >>> iv.atan_rev(iv.interval(-2, 2))             # atan takes all of (-pi/2, pi/2)
    interval(float('-inf'), float('inf'))
    >>> iv.atan_rev(iv.interval(2, 3))
    empty()
    """
    return apply(_atan_rev_kernel, c, _entire_default(x), creates_empty=True)


def sin_rev(c: Any, x: Any = None) -> IntervalArray:
    """``hull {x' in x : sin(x') in c}``, for x of any width.

    The preimage is a periodic union of branches bounded by asin, acos or atan values
    and multiples of pi/2 (enclosed from a three-part pi/2): the lower bound is the start
    of the first branch that reaches x.lo, the upper bound the end of the last one that
    starts at or below x.hi, so an x of any width or magnitude costs the same.

    Parameters
    ----------
    c : IntervalArray or array_like
        The values sin(x') must take (anything :func:`as_interval` takes: numbers are points,
        exact values enclosed outward).
    x : IntervalArray or array_like, optional
        The argument's prior enclosure, broadcast with the others; default None: the entire
        line.

    Returns
    -------
    IntervalArray
        An enclosure of the hull within ``x``, rounded outward (at most ``LIBM_ULPS + 1`` ulps
        wider than the tightest where a bound is not an end of x); empty where no point
        qualifies or an operand is empty.

    Examples
    --------
    >>> from boundfit import interval as iv
    >>> iv.sin_rev(iv.interval(0), iv.interval(3, 3.5))      # pi, rounded outward
    interval(3.141592653589793, 3.1415926535897936)
    >>> iv.sin_rev(iv.interval(1), iv.interval(0, 10))       # [pi/2, 5 pi/2]
    interval(1.5707963267948966, 7.853981633974484)
    >>> iv.sin_rev(iv.interval(-1, 1))
    interval(float('-inf'), float('inf'))
    >>> iv.sin_rev(iv.interval(2, 3))
    empty()
    """
    return apply(_sincos_rev_kernel("sin"), c, _entire_default(x), creates_empty=True)


def cos_rev(c: Any, x: Any = None) -> IntervalArray:
    """``hull {x' in x : cos(x') in c}``, for x of any width.

    The preimage is a periodic union of branches bounded by asin, acos or atan values
    and multiples of pi/2 (enclosed from a three-part pi/2): the lower bound is the start
    of the first branch that reaches x.lo, the upper bound the end of the last one that
    starts at or below x.hi, so an x of any width or magnitude costs the same.

    Parameters
    ----------
    c : IntervalArray or array_like
        The values cos(x') must take (anything :func:`as_interval` takes: numbers are points,
        exact values enclosed outward).
    x : IntervalArray or array_like, optional
        The argument's prior enclosure, broadcast with the others; default None: the entire
        line.

    Returns
    -------
    IntervalArray
        An enclosure of the hull within ``x``, rounded outward (at most ``LIBM_ULPS + 1`` ulps
        wider than the tightest where a bound is not an end of x); empty where no point
        qualifies or an operand is empty.

    Examples
    --------
    >>> from boundfit import interval as iv
    >>> iv.cos_rev(iv.interval(1), iv.interval(-1, 7))       # [0, 2 pi]
    interval(0, 6.283185307179587)
    >>> iv.cos_rev(iv.interval(-1, 0.5), iv.interval(0, 3))  # [pi/3, 3]
    interval(1.0471975511965974, 3)
    """
    return apply(_sincos_rev_kernel("cos"), c, _entire_default(x), creates_empty=True)


def tan_rev(c: Any, x: Any = None) -> IntervalArray:
    """``hull {x' in x : tan(x') in c}``, the poles pi/2 + k pi excluded (the hull is
    closed), for x of any width.

    The preimage is a periodic union of branches bounded by asin, acos or atan values
    and multiples of pi/2 (enclosed from a three-part pi/2): the lower bound is the start
    of the first branch that reaches x.lo, the upper bound the end of the last one that
    starts at or below x.hi, so an x of any width or magnitude costs the same.

    Parameters
    ----------
    c : IntervalArray or array_like
        The values tan(x') must take (anything :func:`as_interval` takes: numbers are points,
        exact values enclosed outward).
    x : IntervalArray or array_like, optional
        The argument's prior enclosure, broadcast with the others; default None: the entire
        line.

    Returns
    -------
    IntervalArray
        An enclosure of the hull within ``x``, rounded outward (at most ``LIBM_ULPS + 1`` ulps
        wider than the tightest where a bound is not an end of x); empty where no point
        qualifies or an operand is empty.

    Examples
    --------
    >>> from boundfit import interval as iv
    >>> iv.tan_rev(iv.interval(1), iv.interval(0, 1))        # pi/4
    interval(0.7853981633974481, 0.7853981633974485)
    >>> iv.tan_rev(iv.interval(0), iv.interval(-1, 4))       # [0, pi]
    interval(0, 3.1415926535897936)
    """
    return apply(_tan_rev_kernel, c, _entire_default(x), creates_empty=True)


def _fix_zero_factor(b: IntervalArray, c: IntervalArray, pieces):
    """x * 0 = 0: where 0 is in both b and c every x qualifies (the quotient c / b of
    div_extended leaves b' = 0 out: [-2, 0] / [-1, 0] = [0, inf], [0, 1] / [0, 0] empty)."""
    p1, p2 = pieces
    every = ((b.lo <= 0) & (b.hi >= 0) & (c.lo <= 0) & (c.hi >= 0))
    if not np.any(every):
        return p1, p2
    every = np.broadcast_to(every, p1.shape)
    lo1 = np.where(every, -INF, p1.lo)
    hi1 = np.where(every, INF, p1.hi)
    lo2 = np.where(every, INF, p2.lo)
    hi2 = np.where(every, -INF, p2.hi)
    return IntervalArray._make(lo1, hi1, True), IntervalArray._make(lo2, hi2, True)


def _drop_lone_point(piece: IntervalArray, point: float, in_set: np.ndarray) -> IntervalArray:
    """piece, emptied where it is exactly [point, point] and point is not in the set.

    Closed hulls bring in limit points: x = c'/b' for b' -> -inf gives the closure [0, 21]
    of (0, 21], and exp of it the closure of (1, ...]. Where such a piece meets x only in
    the limit point, which is proved not to belong to the preimage, the piece is dropped.
    """
    lone = (piece.lo == point) & (piece.hi == point) & ~np.asarray(in_set)
    return _masked(piece, lone)


def mul_rev_to_pair(b: Any, c: Any) -> tuple[IntervalArray, IntervalArray]:
    """``{x : x b' in c for some b' in b}`` as two intervals (IEEE 1788 mulRevToPair).

    The set is the quotient c / b of :func:`div_extended` (two unbounded pieces where 0 is
    inside b and not in c), and the entire line where 0 is in both b and c (x 0 = 0).

    Parameters
    ----------
    b : IntervalArray or array_like
        The other factor (anything :func:`as_interval` takes).
    c : IntervalArray or array_like
        The values the product must take, broadcast with ``b``.

    Returns
    -------
    lower, upper : IntervalArray
        The pieces, rounded outward (the tightest, as :func:`div_extended`); where the set
        is one interval it is ``lower`` and ``upper`` is empty; both empty where the set
        is (b = [0, 0] and 0 not in c, or an operand empty).

    Examples
    --------
    >>> from boundfit import interval as iv
    >>> iv.mul_rev_to_pair(iv.interval(-2, 1.1), iv.interval(-2.1, -0.4))
    (interval(float('-inf'), -0.3636363636363636), interval(0.2, float('inf')))
    >>> iv.mul_rev_to_pair(iv.interval(2, 4), iv.interval(1, 2))
    (interval(0.25, 1), empty())
    """
    b, c = as_interval(b), as_interval(c)
    p1, p2 = _fix_zero_factor(b, c, div_extended(c, b))
    swap = np.broadcast_to(p1.is_empty & ~p2.is_empty, p1.shape)
    if swap.any():
        p1, p2 = (IntervalArray._make(np.where(swap, p2.lo, p1.lo), np.where(swap, p2.hi, p1.hi)),
                  IntervalArray._make(np.where(swap, p1.lo, p2.lo), np.where(swap, p1.hi, p2.hi)))
    return p1, p2


def mul_rev(b: Any, c: Any, x: Any = None) -> IntervalArray:
    """``hull {x' in x : x' b' in c for some b' in b}`` (IEEE 1788 mulRev).

    Each piece of :func:`mul_rev_to_pair` meets x before the hull is taken, so the gap
    between two unbounded pieces is not filled in; a piece that meets x only in a limit
    point not in the set is dropped: mul_rev([-inf, -0.1], [-2.1, -0.4], [-1, 0]) is
    empty (x' = c'/b' tends to 0 as b' -> -inf but never reaches it).

    Parameters
    ----------
    b : IntervalArray or array_like
        The other factor (anything :func:`as_interval` takes).
    c : IntervalArray or array_like
        The values the product x' b' must take (anything :func:`as_interval` takes: numbers are
        points, exact values enclosed outward).
    x : IntervalArray or array_like, optional
        The argument's prior enclosure, broadcast with the others; default None: the entire
        line.

    Returns
    -------
    IntervalArray
        An enclosure of the hull within ``x``, rounded outward (the tightest, as
        :func:`div_extended`); empty where no point qualifies or an operand is empty.

    Examples
    --------
    >>> from boundfit import interval as iv
    >>> iv.mul_rev(iv.interval(2, 4), iv.interval(1, 2))
    interval(0.25, 1)
    >>> iv.mul_rev(iv.interval(-2, 1.1), iv.interval(-2.1, -0.4), iv.interval(-1, 0.1))
    interval(-1, -0.3636363636363636)
    >>> iv.mul_rev(iv.interval(0), iv.interval(-1, 2))     # x' 0 = 0 is in c for every x'
    interval(float('-inf'), float('inf'))
    """
    b, c = as_interval(b), as_interval(c)
    xs = _entire_default(x)
    # b bounded and away from 0: the quotient set c / b is closed, and one division is
    # its hull; b = [0, 0]: all or nothing; elsewhere (b meets 0 or is unbounded) the
    # two-piece path, on those elements only
    regular = ((b.lo > 0) | (b.hi < 0)) & (b.lo > -INF) & (b.hi < INF)
    if np.all(regular):
        return intersect(xs, div(c, b))
    zero = (b.lo == 0) & (b.hi == 0)        # x * 0 = 0: every x if 0 is in c, else none
    easy = regular | zero
    if not np.any(easy):
        return _mul_rev_pieces(b, c, xs)
    fast = intersect(xs, div(c, IntervalArray._make(np.where(zero, 1.0, b.lo),
                                                    np.where(zero, 1.0, b.hi))))
    shape = fast.shape
    if np.any(zero):
        z = np.broadcast_to(zero, shape)
        keep = np.broadcast_to((c.lo <= 0) & (c.hi >= 0), shape)
        x_lo, x_hi = np.broadcast_to(xs.lo, shape), np.broadcast_to(xs.hi, shape)
        fast = IntervalArray._make(np.where(z, np.where(keep, x_lo, INF), fast.lo),
                                   np.where(z, np.where(keep, x_hi, -INF), fast.hi), True)
    if np.all(easy):
        return fast
    where = np.flatnonzero(np.broadcast_to(~easy, shape))

    def part(a):
        return IntervalArray._make(np.broadcast_to(a.lo, shape).ravel()[where],
                                   np.broadcast_to(a.hi, shape).ravel()[where], True)
    general = _mul_rev_pieces(part(b), part(c), part(xs))
    lo, hi = fast.lo.ravel().copy(), fast.hi.ravel().copy()
    lo[where], hi[where] = general.lo, general.hi
    return IntervalArray._make(lo.reshape(shape), hi.reshape(shape), True)


def _mul_rev_pieces(b: IntervalArray, c: IntervalArray, xs: IntervalArray) -> IntervalArray:
    p1, p2 = mul_rev_to_pair(b, c)
    zero_in = (c.lo <= 0) & (c.hi >= 0)             # x' = 0 qualifies iff 0 is in c
    return hull(_drop_lone_point(intersect(xs, p1), 0.0, zero_in),
                _drop_lone_point(intersect(xs, p2), 0.0, zero_in))


def _masked(a: IntervalArray, empty: np.ndarray) -> IntervalArray:
    """a, emptied where the mask is true."""
    empty = np.broadcast_to(empty, a.shape)
    if not empty.any():
        return a
    return IntervalArray._make(np.where(empty, INF, a.lo), np.where(empty, -INF, a.hi), True)


def _where_point(mask: np.ndarray, lo: Any, hi: Any) -> IntervalArray:
    """[lo, hi] where the mask is true, empty elsewhere."""
    return IntervalArray._make(np.where(mask, lo, INF), np.where(mask, hi, -INF), True)


def pow_rev1(b: Any, c: Any, x: Any = None) -> IntervalArray:
    """``hull {x' in x : x'**y in c for some y in b}`` (IEEE 1788 powRev1, the base).

    pow's domain: x' >= 0, and ``0**y = 0`` only for y > 0. For x' > 0, ``x'**y in c`` iff
    log(x') y lies in log(c), so log(x') is in mul_rev_to_pair(b, log(c)), mapped back
    by exp (x' = 1 belongs iff 1 is in c; x' = 0 iff 0 is in c and b has a y > 0).

    Parameters
    ----------
    b : IntervalArray or array_like
        The exponents (anything :func:`as_interval` takes).
    c : IntervalArray or array_like
        The values ``x'**y`` must take (anything :func:`as_interval` takes: numbers are points,
        exact values enclosed outward).
    x : IntervalArray or array_like, optional
        The argument's prior enclosure, broadcast with the others; default None: the entire
        line.

    Returns
    -------
    IntervalArray
        An enclosure of the hull within ``x``, rounded outward (built from log, division and
        exp: some ulps wider than the tightest, more where ``|log c|`` is large); empty where no
        point qualifies or an operand is empty.

    Examples
    --------
    >>> from boundfit import interval as iv
    >>> iv.pow_rev1(iv.interval(2), iv.interval(4, 9))       # [2, 3], rounded outward
    interval(1.9999999999999991, 3.0000000000000027)
    >>> iv.pow_rev1(iv.interval(2), iv.interval(-4, -1))     # no negative bases
    empty()
    """
    b, c, xs = as_interval(b), as_interval(c), _entire_default(x)
    p1, p2 = mul_rev_to_pair(b, log(c))
    one_in = (c.lo <= 1) & (c.hi >= 1)
    pieces = [_drop_lone_point(intersect(xs, exp(p)), 1.0, one_in) for p in (p1, p2)]
    positive = hull(*pieces)
    positive = _masked(positive, positive.hi <= 0)  # only x' > 0 (exp's 0 is a limit)
    zero = (xs.lo <= 0) & (xs.hi >= 0) & (c.lo <= 0) & (c.hi >= 0) & (b.hi > 0)
    return hull(positive, _where_point(zero, 0.0, 0.0))


def pow_rev2(a: Any, c: Any, x: Any = None) -> IntervalArray:
    """``hull {y in x : a'**y in c for some a' in a}`` (IEEE 1788 powRev2, the exponent).

    For a' > 0, ``a'**y in c`` iff y log(a') lies in log(c): y is in
    mul_rev_to_pair(log(a), log(c)) (y = 0 belongs iff 1 is in c); a' = 0 adds every
    y > 0 when 0 is in c; negative a' are outside pow's domain.

    Parameters
    ----------
    a : IntervalArray or array_like
        The bases (anything :func:`as_interval` takes).
    c : IntervalArray or array_like
        The values ``a'**y`` must take (anything :func:`as_interval` takes: numbers are points,
        exact values enclosed outward).
    x : IntervalArray or array_like, optional
        The exponent's prior enclosure, broadcast with the others; default None: the
        entire line.

    Returns
    -------
    IntervalArray
        An enclosure of the hull within ``x``, rounded outward (a few ulps wider than the
        tightest: log, log and a division); empty where no point qualifies or an operand is
        empty.

    Examples
    --------
    >>> from boundfit import interval as iv
    >>> iv.pow_rev2(iv.interval(2), iv.interval(4, 8))       # [2, 3], rounded outward
    interval(1.9999999999999987, 3.000000000000002)
    >>> iv.pow_rev2(iv.interval(1), iv.interval(2))          # 1**y = 1 for every y
    empty()
    """
    a, c, xs = as_interval(a), as_interval(c), _entire_default(x)
    p1, p2 = mul_rev_to_pair(log(a), log(c))
    one_in = (c.lo <= 1) & (c.hi >= 1)
    part = hull(_drop_lone_point(intersect(xs, p1), 0.0, one_in),
                _drop_lone_point(intersect(xs, p2), 0.0, one_in))
    zero_base = (a.lo <= 0) & (a.hi >= 0) & (c.lo <= 0) & (c.hi >= 0) & (xs.hi > 0)
    return hull(part, _where_point(zero_base, np.maximum(xs.lo, 0.0), xs.hi))


__all__ = ["sqr_rev", "abs_rev", "pown_rev", "sqrt_rev", "exp_rev", "log_rev", "atan_rev",
           "sin_rev", "cos_rev", "tan_rev", "mul_rev", "mul_rev_to_pair", "pow_rev1", "pow_rev2"]
