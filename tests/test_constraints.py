"""The paving's constraint sets, one type per back end (paving/constraints.py,
paving/numpy_constraints.py): which one a model gets, what its complement requires, and
that the tests' switch to the numpy path (patching sivia.compile_tape) really switches."""

import numpy as np
import pytest

from boundfit import Data, feasible_set
from boundfit import interval as iv
from boundfit.paving.constraints import Constraints, TapeConstraints, failure_sets
from boundfit.paving.numpy_constraints import NumpyConstraints
from paths import crank, needs_tape, sivia


def _crank_case(n=12, q=2):
    theta = np.linspace(0.1, 3.0, n)
    y = np.asarray(crank(theta=theta, L1=2.0, L2=6.0), dtype=float)
    data = Data(inputs={"theta": theta}, y=y, error=0.05)
    targets = [iv.IntervalArray(data.y_lo.reshape(1, -1), data.y_hi.reshape(1, -1))]
    return data, targets, q


@needs_tape
def test_each_back_end_gets_its_own_type_and_so_does_its_complement():
    data, targets, q = _crank_case()
    inner = (data.inner_lo, data.inner_hi)
    tape = Constraints.make(crank, data.inputs, targets, q, np.ones(2))
    plain = Constraints.make(crank, data.inputs, targets, q, np.ones(2), compiled=False)
    assert isinstance(tape, TapeConstraints) and tape.tape is not None
    assert isinstance(plain, NumpyConstraints) and plain.tape is None
    assert tape.required == data.n - q and plain.q == q
    tape_c, plain_c = tape.complement(*inner), plain.complement(*inner)
    assert isinstance(tape_c, TapeConstraints) and tape_c.complement_of is tape
    assert isinstance(plain_c, NumpyConstraints) and plain_c.complement_of is plain
    # more than q rows fail: q + 1 of them meet a failure set; on numpy, the relaxed
    # intersection of the 2 ways x N rows keeps N - q - 1 outliers
    assert tape_c.required == q + 1 and tape_c.sets_lo.shape == (2, 1, data.n)
    assert plain_c.q == data.n - q - 1 and plain_c.ways == 2
    assert tape.settled_bytes > 0 and plain.settled_bytes == plain_c.settled_bytes == 0


def test_the_failure_sets_bound_one_output_each():
    lo, hi = np.array([[1.0, 2.0], [3.0, 4.0]]), np.array([[1.5, 2.5], [3.5, 4.5]])
    s_lo, s_hi = failure_sets(2, 2, lo, hi)
    assert s_lo.shape == s_hi.shape == (4, 2, 2)
    np.testing.assert_array_equal(s_hi[0, 0], lo[0])            # f_0 <= inner_lo_0
    np.testing.assert_array_equal(s_lo[1, 0], hi[0])            # f_0 >= inner_hi_0
    assert np.isneginf(s_lo[0]).all() and np.isposinf(s_hi[0, 1]).all()   # output 1 free
    np.testing.assert_array_equal(s_hi[2, 1], lo[1])
    np.testing.assert_array_equal(s_lo[3, 1], hi[1])
    with pytest.raises(ValueError, match="the inner targets need 4 bounds each, got 3"):
        failure_sets(2, 2, np.zeros(3), np.zeros(4))


@needs_tape
@pytest.mark.parametrize("patched", [False, True])
def test_patching_sivias_compiler_puts_the_paving_on_numpy(patched, monkeypatch):
    """The C/numpy comparisons of the test suite switch paths by patching sivia.compile_tape:
    the paving must then contract with the numpy type only, and otherwise with the C one."""
    data, _, _ = _crank_case(8, 0)
    calls = {TapeConstraints: 0, NumpyConstraints: 0}
    for kind in calls:
        def counted(self, *args, _kind=kind, _contract=kind.contract, **kwargs):
            calls[_kind] += 1
            return _contract(self, *args, **kwargs)
        monkeypatch.setattr(kind, "contract", counted)
    if patched:
        monkeypatch.setattr(sivia, "compile_tape", lambda *args, **kwargs: None)
    feasible_set(crank, data, {"L1": (1.0, 3.0), "L2": (5.0, 7.0)}, eps=0.5, threads=1)
    if patched:
        assert calls[NumpyConstraints] > 0 and calls[TapeConstraints] == 0
    else:
        assert calls[NumpyConstraints] == 0     # the C loop contracts inside pave()
