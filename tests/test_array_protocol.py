"""IntervalArray as a numpy citizen: np.sum / np.dot (rigorous, against exact Fraction
oracles), np.concatenate / np.stack / np.where, dtype, len, iteration, the evaluable repr,
and the TypeErrors of what is not supported (docs/interval_array.md)."""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, strategies as st

from boundfit import interval as iv
from boundfit.interval import IntervalArray, empty, interval
from boundfit.interval.printing import plain_repr
from strategies import INF, MAX, EMPTY, examples, finite_floats, intervals, is_empty, to_array

NAMES = {"interval": interval, "IntervalArray": IntervalArray, "empty": empty}


# --- exact oracles ----------------------------------------------------------------------------

def exact_sum(values):
    """The exact sum of doubles, Fractions and infinities of one sign (a Fraction, or +-inf)."""
    infinite = [v for v in values if isinstance(v, float) and math.isinf(v)]
    if infinite:
        assert len(set(infinite)) == 1, "a lower (upper) bound is never +inf (-inf)"
        return infinite[0]
    return sum((Fraction(v) for v in values), Fraction(0))


def exact_product_bounds(x, y):
    """min and max of {a b : a in x, b in y} for nonempty x, y (0 * inf = 0: the hull of a
    closed product, as IEEE 1788 defines it), exactly: Fractions or +-inf."""
    def product(a, b):
        if a == 0 or b == 0:
            return Fraction(0)
        if math.isinf(a) or math.isinf(b):
            return math.copysign(INF, a) * math.copysign(1.0, b)
        return Fraction(a) * Fraction(b)
    corners = [product(a, b) for a in x for b in y]
    return min(corners), max(corners)


def assert_encloses(result, lower, upper, what):
    """result (0-d, nonempty) contains [lower, upper] (exact values, or +-inf)."""
    lo, hi = float(result.lo), float(result.hi)
    assert lo <= hi and lo < INF and hi > -INF, f"{what}: {result!r} is not an interval"
    assert (lo == -INF) if lower == -INF else (lo == -INF or Fraction(lo) <= lower), \
        f"{what}: lower bound {lo!r} above the exact {lower}"
    assert (hi == INF) if upper == INF else (hi == INF or Fraction(hi) >= upper), \
        f"{what}: upper bound {hi!r} below the exact {upper}"


def assert_sum_encloses(result, pairs, what):
    if any(is_empty(p) for p in pairs):
        assert bool(result.is_empty), f"{what}: a sum with an empty term is {result!r}"
        return
    assert_encloses(result, exact_sum([p[0] for p in pairs]), exact_sum([p[1] for p in pairs]),
                    what)


def assert_dot_encloses(result, xs, ys, what):
    if any(is_empty(p) for p in xs + ys):
        assert bool(result.is_empty), f"{what}: a product with an empty factor is {result!r}"
        return
    bounds = [exact_product_bounds(x, y) for x, y in zip(xs, ys)]
    assert_encloses(result, exact_sum([b[0] for b in bounds]), exact_sum([b[1] for b in bounds]),
                    what)


# --- np.sum -----------------------------------------------------------------------------------

@examples(400)
@given(st.lists(intervals, min_size=1, max_size=40))
def test_sum_encloses_the_exact_sum(pairs):
    x = to_array(pairs)
    for result in (np.sum(x), x.sum(), iv.sum(x), x.sum(axis=0)):
        assert result.shape == ()
        assert_sum_encloses(result, pairs, "sum")


@examples(300)
@given(st.lists(st.tuples(finite_floats, finite_floats).map(sorted).map(tuple),
                min_size=1, max_size=70))
def test_pairwise_sum_error_bound(pairs):
    """Where no partial sum can overflow (every |bound| <= MAX / n), each bound is within
    gamma_h sum |bound_i| of the exact sum: h = ceil(log2 n) roundings, each within 2**-52
    of its partial sum (gamma_h = h u / (1 - h u), u = 2**-52)."""
    total = to_array(pairs).sum()
    n = len(pairs)
    h = math.ceil(math.log2(n))
    gamma = Fraction(h, 2**52) / (1 - Fraction(h, 2**52))
    for got, side in ((float(total.lo), [p[0] for p in pairs]),
                      (float(total.hi), [p[1] for p in pairs])):
        if max(abs(v) for v in side) > MAX / n:
            continue                        # containment only: test_sum_encloses_...
        error = abs(Fraction(got) - exact_sum(side))
        assert error <= gamma * sum(abs(Fraction(v)) for v in side), (got, side)


@examples(200)
@given(st.integers(1, 5), st.integers(1, 6), st.data())
def test_sum_over_each_axis_encloses_each_slice(m, n, data):
    pairs = data.draw(st.lists(intervals, min_size=m * n, max_size=m * n))
    x = to_array(pairs).reshape(m, n)
    grid = [pairs[i * n:(i + 1) * n] for i in range(m)]
    by_rows, by_columns = np.sum(x, axis=1), x.sum(axis=-2, keepdims=True)
    assert by_rows.shape == (m,) and by_columns.shape == (1, n)
    for i in range(m):
        assert_sum_encloses(by_rows[i], grid[i], f"row {i}")
    for j in range(n):
        assert_sum_encloses(by_columns[0, j], [row[j] for row in grid], f"column {j}")


SPECIAL_TERMS = st.sampled_from([(5e-324, 5e-324), (-5e-324, 2.2250738585072014e-308),
                                 (MAX, MAX), (-MAX, -MAX), (1e308, MAX), (-INF, 1.0),
                                 (-1.0, INF), (1.0, 1.0 + 2**-52), (2.0**-1074, 2.0**-1060),
                                 (0.1, 0.1), (-0.0, 0.0), EMPTY])


@examples(300)
@given(st.lists(SPECIAL_TERMS | intervals, min_size=1, max_size=30))
def test_sum_with_subnormal_huge_infinite_and_empty_terms(pairs):
    assert_sum_encloses(to_array(pairs).sum(), pairs, "sum")


def test_sum_special_values():
    assert iv.equal(IntervalArray([-INF, 2.0], [1.0, INF]).sum(), iv.entire())
    assert bool(iv.concatenate([IntervalArray([1.0, 2.0]), iv.empty(1)]).sum().is_empty)
    overflow = IntervalArray([MAX, MAX]).sum()              # 2 MAX: beyond the doubles
    assert float(overflow.lo) == MAX and float(overflow.hi) == INF
    tiny = IntervalArray([5e-324] * 3).sum()                # exact: 3 * 2**-1074
    assert float(tiny.lo) == float(tiny.hi) == 3 * 5e-324
    rounded = IntervalArray([0.1, 0.2]).sum()               # 0.1 + 0.2 is not a double
    assert float(rounded.lo) == 0.3 and float(rounded.hi) == 0.30000000000000004


def test_sum_of_integers_is_exact_and_equals_numpy():
    values = np.arange(-50.0, 61.0).reshape(3, 37)
    x = IntervalArray(values, values + 1)
    for axis in (None, 0, 1, -1, (0, 1), (1, 0)):
        for keepdims in (False, True):
            total = x.sum(axis=axis, keepdims=keepdims)
            assert np.array_equal(total.lo, np.sum(values, axis=axis, keepdims=keepdims))
            assert np.array_equal(total.hi, np.sum(values + 1, axis=axis, keepdims=keepdims))


def test_sum_of_two_is_one_addition_and_pairwise_is_tighter_than_a_loop():
    x = IntervalArray([0.1, 0.7], [0.2, 0.9])
    assert iv.equal(x.sum(), x[0] + x[1])
    terms = IntervalArray(np.full(1024, 0.1))
    loop = terms[0]
    for t in terms[1:]:
        loop = loop + t
    assert iv.subset(terms.sum(), loop) and not iv.equal(terms.sum(), loop)


def test_sum_axes_shapes_and_errors():
    x = IntervalArray(np.zeros((2, 0, 3)))
    assert np.sum(x, axis=1).shape == (2, 3)
    assert np.all(np.sum(x, axis=1).lo == 0) and np.all(np.sum(x, axis=1).hi == 0)
    assert np.sum(x, axis=(0, 2), keepdims=True).shape == (1, 0, 1)
    assert iv.equal(iv.sum(3), interval(3))                 # a number is a point
    with pytest.raises(np.exceptions.AxisError):
        x.sum(axis=3)
    with pytest.raises(ValueError, match="repeats"):
        x.sum(axis=(0, -3))
    with pytest.raises(TypeError, match="axis must be"):
        x.sum(axis=1.0)
    with pytest.raises(TypeError, match="numpy.sum on IntervalArray does not take out="):
        np.sum(x, out=np.zeros(3))
    with pytest.raises(TypeError, match="initial="):
        np.sum(x, initial=1.0)
    assert np.sum(x, 1, None, None, True).shape == (2, 1, 3)   # numpy's positional order


def test_builtin_sum_of_intervals():
    items = [interval(1, 2), interval(-1, 0.5), interval(0.25)]
    assert iv.equal(sum(items), iv.stack(items).sum())


# --- np.dot -----------------------------------------------------------------------------------

@examples(300)
@given(st.integers(1, 12).flatmap(lambda n: st.tuples(
    st.lists(intervals, min_size=n, max_size=n), st.lists(intervals, min_size=n, max_size=n))))
def test_dot_encloses_the_exact_inner_product(operands):
    xs, ys = operands
    a, b = to_array(xs), to_array(ys)
    for result in (np.dot(a, b), iv.dot(a, b), a @ b):
        assert_dot_encloses(result, xs, ys, "dot")


@examples(150)
@given(st.integers(1, 3), st.integers(1, 4), st.integers(1, 3), st.data())
def test_matrix_dot_encloses_each_entry(m, k, n, data):
    xs = data.draw(st.lists(SPECIAL_TERMS | intervals, min_size=m * k, max_size=m * k))
    ys = data.draw(st.lists(SPECIAL_TERMS | intervals, min_size=k * n, max_size=k * n))
    a, b = to_array(xs).reshape(m, k), to_array(ys).reshape(k, n)
    for product in (np.dot(a, b), a @ b):
        assert product.shape == (m, n)
        for i in range(m):
            for j in range(n):
                assert_dot_encloses(product[i, j], xs[i * k:(i + 1) * k],
                                    [ys[t * n + j] for t in range(k)], f"entry ({i}, {j})")


@pytest.mark.parametrize("shapes", [((3,), (3,)), ((2, 3), (3,)), ((3,), (3, 4)),
                                    ((2, 3), (3, 4)), ((2, 2, 3), (4, 3, 5)), ((), (2, 3)),
                                    ((2, 3), ()), ((4, 0), (0, 2)), ((0, 3), (3,))])
def test_dot_shapes_as_numpy(shapes):
    """Small integers: every product and sum is exact, so the bounds are numpy's dot of
    the float bounds (a point matrix times an interval one)."""
    rng = np.random.default_rng(7)
    a_values, b_lo = (rng.integers(-9, 10, s).astype(float) for s in shapes)
    b_hi = b_lo + 1
    result = np.dot(IntervalArray(a_values), IntervalArray(b_lo, b_hi))
    lo, hi = _point_dot_bounds(a_values, b_lo, b_hi)
    assert result.shape == np.shape(lo)
    assert np.array_equal(result.lo, lo) and np.array_equal(result.hi, hi)


def _point_dot_bounds(a, b_lo, b_hi):
    """Bounds of dot(a, [b_lo, b_hi]) for a point matrix a: each product a_k b_k has
    bounds a_k b_lo, a_k b_hi ordered by the sign of a_k."""
    pos, neg = np.maximum(a, 0), np.minimum(a, 0)
    return (np.dot(pos, b_lo) + np.dot(neg, b_hi), np.dot(pos, b_hi) + np.dot(neg, b_lo))


@pytest.mark.parametrize("shapes", [((2, 1, 3, 4), (5, 4, 2)), ((3,), (2, 3, 4)),
                                    ((2, 3, 4), (4,)), ((0, 2, 3), (3, 1))])
def test_matmul_broadcasts_leading_dimensions_as_numpy(shapes):
    rng = np.random.default_rng(11)
    a_values, b_lo = (rng.integers(-9, 10, s).astype(float) for s in shapes)
    result = IntervalArray(a_values) @ IntervalArray(b_lo, b_lo + 1)
    pos, neg = np.maximum(a_values, 0), np.minimum(a_values, 0)
    assert result.shape == np.matmul(a_values, b_lo).shape
    assert np.array_equal(result.lo, pos @ b_lo + neg @ (b_lo + 1))
    assert np.array_equal(result.hi, pos @ (b_lo + 1) + neg @ b_lo)
    with pytest.raises(ValueError, match="leading dimensions"):
        IntervalArray(np.ones((2, 3, 4))) @ IntervalArray(np.ones((3, 4, 2)))


def test_dot_errors_and_mixed_operands():
    a = IntervalArray(np.ones((2, 3)))
    with pytest.raises(ValueError, match=r"dot: shapes \(2, 3\) and \(2, 3\) are not aligned: "
                                         r"3 \(dim 1\) != 2 \(dim 0\)"):
        np.dot(a, a)
    with pytest.raises(TypeError, match="numpy.dot on IntervalArray does not take out="):
        np.dot(a, np.ones(3), out=np.zeros(2))
    assert iv.equal(np.dot(np.ones((1, 2)), a), IntervalArray([[2.0, 2.0, 2.0]])).all()
    assert iv.equal(np.dot(a, [1, 2, 3]), IntervalArray([6.0, 6.0])).all()


def test_matmul_blocks_agree_with_one_block(monkeypatch):
    """Products summed in blocks of rows (a bound on the memory) give the same entries."""
    rng = np.random.default_rng(3)
    lo = rng.standard_normal((7, 5))
    a = IntervalArray(lo, lo + rng.random((7, 5)))
    b = IntervalArray(lo.T, lo.T + 0.5)
    whole = a @ b
    monkeypatch.setattr(iv.linalg, "PRODUCTS_PER_BLOCK", 5 * 7 * 2)   # two rows a block
    assert iv.equal(a @ b, whole).all() and iv.equal(np.dot(a, b), whole).all()


# --- concatenate, stack, where ----------------------------------------------------------------

X = IntervalArray([[0.0, 1.0], [2.0, -INF]], [[0.5, 1.0], [3.0, 0.0]])
WITH_EMPTY = iv.intersect(IntervalArray([[0.0, 0.0]], [[1.0, 1.0]]),
                          IntervalArray([[0.5, 2.0]], [[3.0, 3.0]]))      # [0.5, 1], empty


def same(a, b) -> bool:
    return a.shape == b.shape and bool(np.all(iv.equal(a, b)))


def from_bounds(join, parts, **kwargs) -> IntervalArray:
    """What joining the bounds with numpy gives."""
    parts = [iv.as_interval(p) for p in parts]
    return IntervalArray._make(join([p.lo for p in parts], **kwargs),
                               join([p.hi for p in parts], **kwargs))


@pytest.mark.parametrize("parts, axis", [([X, WITH_EMPTY, np.zeros((1, 2))], 0),
                                         ([X, X.T], 1), ([X, X.T], -1),
                                         ([X, WITH_EMPTY, [[7, 8]]], None)])
def test_concatenate_as_numpy(parts, axis):
    joined = np.concatenate(parts, axis=axis)
    assert same(joined, from_bounds(np.concatenate, parts, axis=axis))
    assert same(iv.concatenate(parts, axis=axis), joined)
    expected = from_bounds(np.concatenate, parts, axis=axis)
    assert joined.is_empty.tolist() == expected.is_empty.tolist()
    assert joined.is_empty.any() == any(WITH_EMPTY is p for p in parts)


@pytest.mark.parametrize("axis", [0, 1, 2, -1])
def test_stack_as_numpy(axis):
    parts = [X, X.T, iv.concatenate([WITH_EMPTY] * 2)]
    stacked = np.stack(parts, axis=axis)
    assert stacked.shape == np.stack([X.lo] * 3, axis=axis).shape
    assert same(stacked, from_bounds(np.stack, parts, axis=axis))
    assert stacked.is_empty.sum() == 2


def test_stack_and_concatenate_mixed_operands_and_errors():
    assert same(iv.stack([interval(1, 2), 3.0]), IntervalArray([1.0, 3.0], [2.0, 3.0]))
    with pytest.raises(ValueError, match="stack: all input arrays must have the same shape"):
        np.stack([X, X[0]])
    with pytest.raises(ValueError, match="need at least one array"):
        iv.concatenate([])
    with pytest.raises(TypeError, match="numpy.concatenate on IntervalArray does not take out="):
        np.concatenate([X, X], out=np.zeros((4, 2)))
    with pytest.raises(np.exceptions.AxisError):
        np.concatenate([X, X], axis=2)


def test_where_broadcasts_and_keeps_empty_sets():
    condition = np.array([True, False])
    chosen = np.where(condition, WITH_EMPTY, X)
    assert chosen.shape == (2, 2)
    assert chosen.is_empty.tolist() == [[False, False], [False, False]]
    assert same(chosen, IntervalArray([[0.5, 1.0], [0.5, -INF]], [[1.0, 1.0], [1.0, 0.0]]))
    flipped = np.where(~condition, WITH_EMPTY, X)
    assert flipped.is_empty.tolist() == [[False, True], [False, True]]
    assert same(np.where(condition, 1.0, interval(2, 3)), IntervalArray([1.0, 2.0], [1.0, 3.0]))
    assert same(iv.where(True, X, 0.0), X)


def test_where_refuses_what_is_not_a_condition():
    with pytest.raises(TypeError, match="IntervalArray is not a condition"):
        np.where(X)
    with pytest.raises(TypeError, match="condition is an IntervalArray"):
        np.where(X, X, X)
    with pytest.raises(TypeError, match="must be booleans, got dtype float64"):
        np.where(np.array([1.0, 0.0]), X, X)
    with pytest.raises(ValueError, match=r"where: shapes \(3,\), \(2, 2\) and \(\) do not"):
        np.where(np.array([True, False, True]), X, 0.0)


# --- dtype, len, iteration, shape queries -----------------------------------------------------

def test_dtype_len_iteration_and_shape_queries():
    assert X.dtype == np.float64 and iv.empty(3).dtype == np.dtype("float64")
    assert len(X) == 2 and [row.shape for row in X] == [(2,), (2,)]
    assert same(iv.stack(list(X)), X)
    assert np.shape(X) == (2, 2) and np.ndim(X) == 2 and np.size(X) == 4 and np.size(X, 1) == 2
    with pytest.raises(TypeError, match="len"):
        len(interval(1, 2))
    with pytest.raises(TypeError, match="iteration"):
        iter(interval(1, 2)).__next__()


# --- repr ---------------------------------------------------------------------------------------

REPR_FLOATS = st.sampled_from([-0.0, 0.0, 5e-324, -5e-324, 0.1, 1e16, 2.0**53, 2.0**60, MAX,
                               -MAX, 1.0 / 3]) | finite_floats


def bitwise_same(a, b) -> bool:
    """Same shape and the same doubles bound for bound (the sign of zero included)."""
    return (a.shape == b.shape and a.lo.tobytes() == b.lo.tobytes()
            and a.hi.tobytes() == b.hi.tobytes())


@examples(300)
@given(st.lists(intervals | st.tuples(REPR_FLOATS, REPR_FLOATS).map(sorted).map(tuple),
                min_size=1, max_size=12), st.sampled_from([None, (1, -1), (-1, 1)]))
def test_repr_evaluates_back_to_the_same_array(pairs, shape):
    x = to_array(pairs) if shape is None else to_array(pairs).reshape(shape)
    text = repr(x)
    assert "np." not in text and "array(" not in text
    assert bitwise_same(eval(text, dict(NAMES)), x), text
    for element in x.ravel():                       # the 0-d elements too
        assert bitwise_same(eval(repr(element), dict(NAMES)), element), repr(element)


def test_repr_text():
    assert repr(interval(1, 2)) == "interval(1, 2)"
    assert repr(interval(0.1, 2.5)) == "interval(0.1, 2.5)"
    assert repr(iv.empty()) == "empty()"
    assert repr(iv.entire()) == "interval(float('-inf'), float('inf'))"
    assert repr(interval(-0.0, 0.0)) == "interval(-0.0, 0)"
    assert repr(IntervalArray([0.0, 1.5], [1.0, 2.0])) == "IntervalArray([  0, 1.5], [  1,   2])"
    assert repr(iv.concatenate([interval(1, 2).reshape(1), iv.empty(1)])) == (
        "IntervalArray([            1,  float('inf')],\n"
        "              [            2, float('-inf')],\n"
        "              empty=[False, True])")
    assert repr(IntervalArray(np.ones((2, 2)))) == (
        "IntervalArray([[1, 1],\n"
        "               [1, 1]],\n"
        "              [[1, 1],\n"
        "               [1, 1]])")
    for zero_size in (IntervalArray(np.zeros(0)), IntervalArray(np.zeros((0, 3)))):
        assert bitwise_same(eval(repr(zero_size), dict(NAMES)), zero_size), repr(zero_size)
    assert str(X) == ("IntervalArray([[[   0, 0.5], [   1,   1]],\n"
                      "               [[   2,   3], [-inf,   0]]])")


def test_constructor_empty_mask():
    x = IntervalArray([1.0, np.nan], [2.0, np.nan], empty=[False, True])
    assert x.is_empty.tolist() == [False, True] and x.lo[1] == INF and x.hi[1] == -INF
    assert iv.equal(x.sum(), iv.empty())
    assert not IntervalArray([1.0], [2.0], empty=False).is_empty.any()
    with pytest.raises(TypeError, match="empty must be booleans"):
        IntervalArray([1.0], [2.0], empty=[0])
    with pytest.raises(ValueError, match="lo > hi"):
        IntervalArray([1.0, 3.0], [2.0, 2.0], empty=[True, False])
    with pytest.raises(ValueError, match=r"shapes \(2,\) and \(2,\) and \(3,\)"):
        IntervalArray([1.0, 1.0], [2.0, 2.0], empty=[True, False, True])


# --- what is not supported, and the messages -----------------------------------------------

@pytest.mark.parametrize("call, name", [
    (lambda: np.linalg.inv(X), "numpy.linalg.inv"), (lambda: np.sort(X), "numpy.sort"),
    (lambda: np.mean(X), "numpy.mean"), (lambda: np.array_equal(X, X), "numpy.array_equal"),
    (lambda: np.save("unused.npy", X), "numpy.save")])
def test_unsupported_functions_name_themselves_and_the_supported_ones(call, name):
    with pytest.raises(TypeError) as info:
        call()
    message = str(info.value)
    assert message.startswith(f"{name} is not supported on IntervalArray")
    for supported in ("numpy.sum", "numpy.dot", "numpy.concatenate", "numpy.stack", "numpy.where"):
        assert supported in message


def test_unsupported_ufuncs_list_the_supported_ones():
    with pytest.raises(TypeError, match=r"numpy.add.reduce is not supported on IntervalArray "
                                        r"\(numpy.sum is: the rigorous sum\).*numpy.sin"):
        np.add.reduce(X)
    with pytest.raises(TypeError, match=r"numpy.arcsin is not supported.*numpy.arctan"):
        np.arcsin(X)


def test_a_traced_symbol_handles_the_function_itself():
    """A model's Symbol outranks IntervalArray: numpy asks it, and it says what it cannot
    trace (instead of IntervalArray claiming the call)."""
    from boundfit import model
    from boundfit.expr.graph import TracingError

    with pytest.raises(TracingError, match="numpy.concatenate is not supported in a model"):
        @model(params=["a"])
        def f(a):
            return np.concatenate([a, IntervalArray([1.0])])


def test_messages_show_numbers_not_numpy_scalars():
    assert plain_repr(np.float64(2.0)) == "2.0" and plain_repr(np.int64(3)) == "3"
    assert plain_repr((np.int64(3),)) == "(3,)" and plain_repr([np.True_, "a"]) == "[True, 'a']"
    assert plain_repr(np.str_("x")) == "'x'"
    for bad in (lambda: IntervalArray(np.float64(2.0), np.float64(1.0)),
                lambda: IntervalArray(np.array([np.complex128(1j), 2**60], dtype=object)),
                lambda: IntervalArray(np.array([np.True_, 2**60], dtype=object)),
                lambda: np.dot(IntervalArray(np.ones(np.int64(2))), IntervalArray(np.ones(3)))):
        with pytest.raises((TypeError, ValueError)) as info:
            bad()
        assert "np." not in str(info.value), str(info.value)
