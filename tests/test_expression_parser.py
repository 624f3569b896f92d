"""The safe model-text parser: what it accepts, and what it rejects (with token and column)."""

from __future__ import annotations

import math
from decimal import Decimal
from fractions import Fraction

import mpmath
import numpy as np
import pytest
from hypothesis import given, strategies as st

import boundfit as bf
from boundfit import interval as iv
from boundfit.io.expression import ExpressionError, parse_model
from strategies import examples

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
    ("sec(a)", "unknown function 'sec'", 1),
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
    ("a + (a, b)", "tuple '(a, b)' is not allowed", 5),   # a tuple only as the whole text
    ("((a, b), b)", "tuple '(a, b)' is not allowed", 2),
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


# --- numbers in model text are the decimal reals they spell ------------------------------
def constants(m):
    return [n.attr for n in m.graph.nodes if n.op == "const"]


@pytest.mark.parametrize("literal", ["0.1", "1e-3", "2.675", "123456789.123456789", "1e-310",
                                     "0.3", "1_000.000_1", "1e300"])
def test_decimal_literal_is_enclosed(literal):
    exact = Fraction(Decimal(literal.replace("_", "")))
    m = parse_model(f"{literal} * p", [], ["p"])
    (c,) = constants(m)
    assert Fraction(float(c.lo)) < exact < Fraction(float(c.hi))
    assert math.nextafter(float(c.lo), math.inf) == float(c.hi)        # tightest
    y = m.enclose(p=iv.interval(1.0))
    assert Fraction(float(y.lo)) <= exact <= Fraction(float(y.hi))
    assert parse_model(m.text, [], ["p"]).text == m.text                # prints as it parses


@pytest.mark.parametrize("literal", ["0.5", "3", "0.25", "1e3", "2.0", "0x10", "1_024"])
def test_literal_that_is_a_double_stays_a_point(literal):
    (c,) = constants(parse_model(f"{literal} * p", [], ["p"]))
    assert c.is_point and Fraction(float(c.lo)) == Fraction(Decimal(str(eval(literal))))


def test_pi_is_the_real_pi():
    (c,) = constants(parse_model("pi * p", [], ["p"]))
    with mpmath.workprec(400):
        assert mpmath.mpf(float(c.lo)) < mpmath.pi < mpmath.mpf(float(c.hi))
    assert math.nextafter(float(c.lo), math.inf) == float(c.hi)


@pytest.mark.parametrize("text, check", [
    ("2/3 * p", lambda lo, hi: lo < Fraction(2, 3) < hi),
    ("sqrt(2) * p", lambda lo, hi: lo**2 < 2 < hi**2),
    ("(1 - 0.1) * p", lambda lo, hi: lo < Fraction(9, 10) < hi),
    ("2**-1**2 * p", lambda lo, hi: lo == hi == Fraction(1, 2)),       # Python's precedence
    ("p * (2**60 + 1)", lambda lo, hi: lo < 2**60 + 1 < hi),
    ("p * 9**9**9", lambda lo, hi: hi == math.inf),                   # no huge int computed
])
def test_arithmetic_of_numbers_alone_is_enclosed(text, check):
    (c,) = constants(parse_model(text, [], ["p"]))
    hi = math.inf if math.isinf(c.hi) else Fraction(float(c.hi))
    assert check(Fraction(float(c.lo)), hi), c


def test_integer_exponents_stay_pown():
    m = parse_model("x**2 + x**(1+1) + x**2.0 + pown(x, 3) + x**0.5", ["x"], ["p"])
    ops = [n.op for n in m.graph.nodes]
    assert ops.count("sqr") == 1 and ops.count("pown") == 1 and ops.count("pow") == 1


# --- long flat models; nesting limits ------------------------------------------------------
def test_flat_500_term_model_parses_solves_and_prints():
    text = " + ".join(f"{k % 7 + 1}*a*x**{k % 4}" for k in range(500)) + " + b"
    m = parse_model(text, ["x"], ["a", "b"])
    x = np.array([0.5, 2.0])
    expect = sum((k % 7 + 1) * x ** (k % 4) for k in range(500)) + 3.0
    np.testing.assert_allclose(m(x, 1.0, 3.0), expect, rtol=1e-13)
    band = m.eval_boxes(np.array([[[0.9, 1.1], [2.0, 4.0]]]), {"x": x})
    assert np.all(band.lo[0] <= expect) and np.all(expect <= band.hi[0])
    assert parse_model(m.text, ["x"], ["a", "b"]).text == m.text
    assert m.text.count("+") == 500


@pytest.mark.parametrize("op", ["+", "*", "-", "/"])
def test_20000_character_flat_expression(op):
    text = op.join(["a"] * 10_000)
    assert len(text) == 19_999
    m = parse_model(text, [], ["a"])
    assert len(m.text) > len(text)
    assert np.isfinite(float(m(a=1.0)))


@pytest.mark.parametrize("text", ["(" * 300 + "a" + ")" * 300, "a**" * 300 + "a",
                                  "sin(" * 300 + "a" + ")" * 300, "-(" * 150 + "a" + ")" * 150])
def test_deep_nesting_is_a_clear_error(text):
    with pytest.raises(ExpressionError, match="nested too deeply") as exc:
        parse_model(text, [], ["a"])
    assert len(str(exc.value)) < 300


def test_error_deep_in_a_long_text_is_located():
    text = "a+" * 9000 + "a.real"
    with pytest.raises(ExpressionError, match="unexpected '.'") as exc:
        parse_model(text, [], ["a"])
    assert exc.value.column == 18_002 and len(str(exc.value)) < 300


# --- the parser reads text as Python does ----------------------------------------------------
BF = {"sin": bf.sin, "sqrt": bf.sqrt, "exp": bf.exp}


@st.composite
def expressions(draw, depth=0, need_name=True):
    """Text of an expression over a and b; every operator has a name below it, so that
    Python (which would round 2/3 before boundfit sees it) and the parser agree. The
    operands of / and ** are parenthesized: "a+1" / "3" would read a + 1/3 (a constant
    quotient that Python folds); + - * of the digits are exact either way."""
    if depth > 3 or draw(st.integers(0, 3)) == 0:
        if need_name or draw(st.booleans()):
            return draw(st.sampled_from(["a", "b"]))
        return str(draw(st.integers(0, 9)))
    kind = draw(st.sampled_from(["bin", "bin", "bin", "neg", "call", "paren"]))
    if kind == "neg":
        return draw(st.sampled_from(["-", "+"])) + draw(expressions(depth + 1, need_name))
    if kind == "call":
        return f"{draw(st.sampled_from(sorted(BF)))}({draw(expressions(depth + 1, True))})"
    if kind == "paren":
        return f"({draw(expressions(depth + 1, need_name))})"
    first = draw(expressions(depth + 1, True))
    second = draw(expressions(depth + 1, False))
    if draw(st.booleans()):
        first, second = second, first
    space = draw(st.sampled_from(["", " "]))
    op = draw(st.sampled_from(['+', '-', '*', '/', '**']))
    if op in ("/", "**"):
        first, second = f"({first})", f"({second})"
    return f"{first}{space}{op}{space}{second}"


@examples(60)
@given(text=expressions())
def test_parser_agrees_with_python(text):
    try:
        python = bf.Model(eval(f"lambda a, b: {text}", dict(BF)), [], ["a", "b"])
    except ZeroDivisionError:
        return
    assert parse_model(text, [], ["a", "b"]).text == python.text, text


@pytest.mark.parametrize("text, n", [("x**(4/2)", 2), ("x**(6/2)", 3), ("x**(2*1.0)", 2),
                                     ("x**(1+1.0)", 2), ("x**(2**0.0)", 1), ("x**(-4/2)", -2)])
def test_a_constant_exponent_that_is_an_integer_is_pown(text, n):
    """4/2 folds to the point [2, 2], exactly the integer 2: x**(4/2) must mean x**2,
    defined for negative x (pow would give the empty set there)."""
    m = parse_model(text + " * a", ["x"], ["a"])
    for x in (-1.5, -2.0, 3.0):
        got = m(iv.IntervalArray(x), iv.IntervalArray(1.0))
        exact = Fraction(x) ** n
        assert Fraction(float(got.lo)) <= exact <= Fraction(float(got.hi)), (text, x)
