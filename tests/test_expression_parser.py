"""The safe model-text parser: what it accepts, and what it rejects (with token and column)."""

from __future__ import annotations

import numpy as np
import pytest

from boundfit import interval as iv
from boundfit.io.expression import ExpressionError, parse_model

SLIDER = "L1*cos(theta) + sqrt(L2**2 - (L1*sin(theta))**2)"


def test_slider_crank_values_and_enclosure():
    m = parse_model(SLIDER, ["theta"], ["L1", "L2"])
    assert m.inputs == ("theta",) and m.params == ("L1", "L2")
    assert float(m(theta=0.0, L1=2.0, L2=6.0)) == 8.0
    theta = np.linspace(0, 3, 7)
    expect = 2 * np.cos(theta) + np.sqrt(36 - (2 * np.sin(theta)) ** 2)
    np.testing.assert_allclose(m(theta, 2.0, 6.0), expect, rtol=1e-14)
    band = m.eval_boxes(np.array([[[1.9, 2.1], [5.9, 6.1]]]), {"theta": theta})
    assert np.all(band.lo[0] <= expect) and np.all(expect <= band.hi[0])


@pytest.mark.parametrize("text, value", [
    ("a + 2*b - 3/a", 1 + 4 - 3), ("-a**2", -1.0), ("+a - -b", 3.0), ("a**-1", 1.0),
    ("pown(b, 3)", 8.0), ("pown(b, -1)", 0.5), ("abs(a - b)", 1.0), ("sqr(b)", 4.0),
    ("exp(log(b))", 2.0), ("atan(a) * 4", np.pi), ("tan(0*a)", 0.0), ("2*pi*a", 2 * np.pi),
    ("1e-3 * b", 2e-3), ("(a)", 1.0), ("b**0.5", np.sqrt(2)),
])
def test_accepted(text, value):
    m = parse_model(text, [], ["a", "b"])
    assert float(m(a=1.0, b=2.0)) == pytest.approx(value, rel=1e-14)


def test_interval_evaluation_is_rigorous():
    m = parse_model("a*a - a", [], ["a"])
    r = m(iv.IntervalArray(np.array([0.0]), np.array([1.0])))
    assert r.lo[0] <= -0.25 and r.hi[0] >= 0.0


@pytest.mark.parametrize("text, message, column", [
    ("a + c", "undefined name 'c'", 5),
    ("a * theta2", "undefined name 'theta2'", 5),
    ("cosh(a)", "unknown function 'cosh'", 1),
    ("a + np.sin(b)", "call of 'np.sin' is not allowed", 5),
    ("a.real + b", "attribute access 'a.real'", 1),
    ("__import__('os').system('x')", "call of \"__import__('os').system\"", 1),
    ("eval('a')", "unknown function 'eval'", 1),
    ("(lambda x: x)(a)", "call of 'lambda x: x' is not allowed", 2),
    ("lambda: a", "lambda 'lambda: a'", 1),
    ("[a for a in b]", "comprehension", 1),
    ("sum(x for x in a)", "unknown function 'sum'", 1),
    ("a[0] + b", "subscript 'a[0]'", 1),
    ("a < b", "comparison 'a < b'", 1),
    ("a if b else a", "conditional", 1),
    ("a and b", "boolean operator", 1),
    ("a // b", "operator '//'", 1),
    ("a % b", "operator '%'", 1),
    ("~a", "operator '~'", 1),
    ("'a' + b", "constant \"'a'\" is not a real number", 1),
    ("True * a", "constant 'True'", 1),
    ("1j * a", "constant '1j'", 1),
    ("sin", "function 'sin' used without a call", 1),
    ("sin(a, b)", "sin() takes 1 argument, got 2", 1),
    ("pown(a, b)", "exponent of pown(x, n) must be an integer", 9),
    ("sin(x=a)", "positional arguments only", 5),
    ("(a, b)", "tuple", 1),
    ("(b := a)", "assignment", 2),
])
def test_rejected_with_token_and_column(text, message, column):
    with pytest.raises(ExpressionError) as exc:
        parse_model(text, [], ["a", "b"])
    assert message in str(exc.value)
    assert exc.value.column == column
    assert f"at column {column}" in str(exc.value)


@pytest.mark.parametrize("text, message", [
    ("", "empty"), ("   ", "empty"), ("a +", "syntax error"), ("a = 1", "syntax error"),
    ("a\n+ b", "one line"), ("a+" * 15000 + "a", "too long"),
    ("-" * 9000 + "a", "nested too deeply"),
])
def test_rejected_text(text, message):
    with pytest.raises(ExpressionError, match=message):
        parse_model(text, [], ["a", "b"])


@pytest.mark.parametrize("inputs, params, message", [
    ([], ["a", "a"], "duplicated parameter 'a'"),
    (["a"], ["a"], "both as an input and a parameter"),
    ([], ["sin"], "name of a function"),
    ([], ["1a"], "not a valid name"),
    ([], ["lambda"], "not a valid name"),
    ([], [], "at least one parameter"),
])
def test_bad_names(inputs, params, message):
    with pytest.raises(ExpressionError, match=message):
        parse_model("1", inputs, params)


def test_never_evaluates_code(monkeypatch):
    import builtins
    def boom(*a, **k):
        raise AssertionError("eval/exec called")
    monkeypatch.setattr(builtins, "eval", boom)
    monkeypatch.setattr(builtins, "exec", boom)
    m = parse_model(SLIDER, ["theta"], ["L1", "L2"])
    assert float(m(0.0, 2.0, 6.0)) == 8.0
