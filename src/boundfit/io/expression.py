"""Safe model text: a whitelist over Python's tokens, never ``eval`` or ``exec``.

``parse_model("L1*cos(theta) + sqrt(L2**2 - (L1*sin(theta))**2)", inputs=["theta"],
params=["L1", "L2"])`` returns a traced :class:`~boundfit.expr.model.Model`. Allowed:
numbers, the declared input and parameter names, ``pi``, the operators ``+ - * / **``,
unary ``-``/``+``, parentheses and calls of the supported functions
(:data:`FUNCTIONS`) with positional arguments. Anything else (attribute access, other
calls, subscripts, comparisons, lambdas, comprehensions, ...) is rejected with an
:class:`ExpressionError` naming the offending token and its column.

A number in model text denotes the decimal real it spells: ``0.1`` is one tenth, held as
its tightest enclosure [0.09999999999999999, 0.1]; a number that is a double (``3``,
``0.5``, ``2.0``) stays a point; ``pi`` is the real pi, enclosed the same way, and so are
named constants (``constants={"g": Decimal("9.81")}``, the command line's ``--const``). A
literal beyond the float64 range (``1e999``) is an error naming it and its column. Operations
on numbers alone are done in interval arithmetic (``2/3``, ``sqrt(2)``), except that
integers combine exactly by + - * and small powers, so that ``x**(1+1)`` is still pown (an
integer so folded beyond the float64 range, ``10**400``, is enclosed in [MAX, inf] where it
meets a variable or a function).
(In Python model code ``0.1`` is the double 0.1: Python rounds it before boundfit sees it.)

The text is parsed without recursion (operator precedence with explicit stacks, into a
postfix program), so a flat sum of thousands of terms is fine; nesting (parentheses,
signs, right-nested powers) deeper than :data:`MAX_DEPTH` is refused. Text that is not
accepted is explained through Python's ``ast``, which gives the precise construct.
"""

from __future__ import annotations

import ast
import inspect
import io
import keyword
import math
import tokenize
from typing import Any, Mapping, NamedTuple, Sequence

from .. import interval as iv
from ..expr import functions as fn
from ..interval import rounding as rnd
from ..expr.graph import TracingError
from ..expr.model import Model
from ..expr.operations import public_functions

#: name -> (callable, number of arguments): the model language's functions (one per public
#: operation of :mod:`boundfit.expr.operations`), abs and pown(x, n)
FUNCTIONS: dict[str, tuple[Any, int]] = {
    **{op.name: (getattr(fn, op.name), op.arity) for op in public_functions()},
    "abs": (abs, 1), "pown": (fn.pown, 2),
}
MAX_LENGTH = 20_000
#: most pending levels of parentheses, calls, signs and operators while parsing
MAX_DEPTH = 200
#: named constants (a declared input or parameter of the same name takes precedence):
#: the real pi lies between the double math.pi (below it) and the next double
CONSTANTS = {"pi": iv.IntervalArray(math.pi, math.nextafter(math.pi, math.inf))}

_BINOPS = {ast.Add: lambda a, b: a + b, ast.Sub: lambda a, b: a - b,
           ast.Mult: lambda a, b: a * b, ast.Div: lambda a, b: a / b,
           ast.Pow: lambda a, b: a ** b}
_UNARY = (ast.USub, ast.UAdd)
_OP_TEXT = {ast.FloorDiv: "//", ast.Mod: "%", ast.MatMult: "@", ast.BitAnd: "&",
            ast.BitOr: "|", ast.BitXor: "^", ast.LShift: "<<", ast.RShift: ">>",
            ast.Invert: "~", ast.Not: "not"}
_KIND = {ast.Attribute: "attribute access", ast.Subscript: "subscript", ast.Lambda: "lambda",
         ast.Compare: "comparison", ast.BoolOp: "boolean operator", ast.IfExp: "conditional",
         ast.ListComp: "comprehension", ast.SetComp: "comprehension",
         ast.DictComp: "comprehension", ast.GeneratorExp: "comprehension",
         ast.List: "list", ast.Tuple: "tuple", ast.Dict: "dict", ast.Set: "set",
         ast.Starred: "starred expression", ast.NamedExpr: "assignment (:=)",
         ast.JoinedStr: "string", ast.Await: "await", ast.Slice: "slice"}


class ExpressionError(ValueError):
    """A model text that is not a valid, safe model expression."""

    def __init__(self, message: str, text: str = "", column: int | None = None,
                 token: str | None = None):
        self.text, self.column, self.token, self.message = text, column, token, message
        where = f" at column {column}" if column is not None else ""
        shown = f" in {_excerpt(text, column)}" if text else ""
        super().__init__(f"{message}{where}{shown}")


def _excerpt(text: str, column: int | None, width: int = 60) -> str:
    """The text, or for a long one the part around the column, quoted."""
    if len(text) <= 2 * width:
        return repr(text)
    start = max(0, (column or 1) - 1 - width // 2)
    part = text[start:start + width]
    return ("..." if start else "") + repr(part) + ("..." if start + width < len(text) else "")


def _fail(text: str, node: ast.AST, message: str) -> ExpressionError:
    col = getattr(node, "col_offset", None)
    return ExpressionError(message, text, None if col is None else col + 1,
                           ast.get_source_segment(text, node))


def _token(text: str, node: ast.AST) -> str:
    seg = ast.get_source_segment(text, node)
    return seg if seg is not None else type(node).__name__


def check_names(inputs: Sequence[str], params: Sequence[str]) -> None:
    """Input and parameter names: identifiers, not functions or keywords, no duplicates."""
    seen: dict[str, str] = {}
    for kind, names in (("input", inputs), ("parameter", params)):
        for name in names:
            if not isinstance(name, str) or not name.isidentifier() or keyword.iskeyword(name):
                raise ExpressionError(f"{kind} name {name!r} is not a valid name (letters, "
                                      "digits and _, not starting with a digit)")
            if name in FUNCTIONS:
                raise ExpressionError(f"{kind} name {name!r} is the name of a function")
            if name in seen:
                what = "duplicated parameter" if kind == seen[name] == "parameter" else \
                    "duplicated input" if kind == seen[name] == "input" else \
                    "name used both as an input and a parameter"
                raise ExpressionError(f"{what} {name!r}")
            seen[name] = kind


class Step(NamedTuple):
    """One instruction of a parsed model: push a number or a variable, or apply an
    operation to the values on top of the stack."""

    kind: str           # "number", "name", "unary", "binary" or "call"
    value: Any          # the number, the name, or the operation
    count: int = 0      # arguments of a call


#: binary operators: (precedence, right-associative)
_PRECEDENCE = {"+": (1, False), "-": (1, False), "*": (2, False), "/": (2, False),
               "**": (4, True)}
_SIGN_PRECEDENCE = 3    # -a**2 = -(a**2), -a*b = (-a)*b
_BINARY_TEXT = {"+": ast.Add, "-": ast.Sub, "*": ast.Mult, "/": ast.Div, "**": ast.Pow}
#: int ** int is computed exactly while the result has at most this many bits
EXACT_POWER_BITS = 4096


def parse(text: str, names: Sequence[str]) -> list[Step]:
    """The postfix program of ``text`` over the variables ``names``, or ExpressionError."""
    if not isinstance(text, str) or not text.strip():
        raise ExpressionError("the model expression is empty")
    if "\n" in text.strip() or "\r" in text:
        raise ExpressionError("the model expression must be one line", text)
    src = text.strip()
    if len(src) > MAX_LENGTH:
        raise ExpressionError(f"the model expression is too long ({len(src)} characters, "
                              f"at most {MAX_LENGTH})")
    try:
        return _Parser(src, set(names)).run()
    except _Unexpected as exc:
        raise _explain(src, set(names), exc) from None


class _Unexpected(Exception):
    """A token the model grammar does not allow (explained by :func:`_explain`)."""

    def __init__(self, message: str, column: int | None):
        super().__init__(message)
        self.column = column


def _tokens(src: str):
    try:
        for tok in tokenize.generate_tokens(io.StringIO(src).readline):
            if tok.type in (tokenize.NEWLINE, tokenize.NL, tokenize.COMMENT,
                            tokenize.ENDMARKER):
                continue
            yield tok
    except (tokenize.TokenError, SyntaxError) as exc:
        raise _Unexpected(f"unreadable text ({exc.args[0]})", None) from None


class _Parser:
    """Operator precedence (shunting yard) over Python's tokens, with explicit stacks.

    ``ops`` holds pending operators, "(" and open calls; ``operands`` holds, for each value
    the program will have computed so far, (column, is an integer literal), which checks
    the exponent of pown(x, n).
    """

    def __init__(self, src: str, names: set[str]):
        self.src, self.names = src, names
        self.program: list[Step] = []
        self.ops: list[tuple] = []
        self.operands: list[tuple[int, bool]] = []

    def run(self) -> list[Step]:
        tokens = list(_tokens(self.src))
        expect_operand = True
        k = 0
        while k < len(tokens):
            tok = tokens[k]
            col = tok.start[1] + 1
            calls = (k + 1 < len(tokens) and tokens[k + 1].string == "("
                     and tok.type == tokenize.NAME)
            if expect_operand and calls and tok.string in FUNCTIONS:
                self.ops.append(("call", tok.string, 0, col))
                k += 1                                    # the "(" of the call
            elif expect_operand:
                expect_operand = self._operand(tok, col, calls)
            else:
                expect_operand = self._operator(tok, col)
            if len(self.ops) > MAX_DEPTH:
                raise ExpressionError(f"the model expression is nested too deeply (more than "
                                      f"{MAX_DEPTH} open parentheses, signs and operators)",
                                      self.src, col)
            k += 1
        if expect_operand:
            raise _Unexpected("the expression ends where a value is expected", None)
        while self.ops:
            if self.ops[-1][0] != "op":
                raise _Unexpected("unclosed parenthesis", self.ops[-1][-1])
            self._emit_op(self.ops.pop())
        return self.program

    # --- tokens --------------------------------------------------------------------------
    def _operand(self, tok, col: int, calls: bool) -> bool:
        """A token where a value must start; returns whether a value is still expected."""
        if tok.type == tokenize.NUMBER:
            value = _number(tok.string, col)
            self._push(Step("number", value), col, isinstance(value, int))
            return False
        if tok.type == tokenize.NAME and not calls and (tok.string in self.names
                                                        or tok.string in CONSTANTS):
            self._push(Step("name", tok.string), col, False)
            return False
        if tok.string in ("+", "-"):
            self.ops.append(("op", tok.string, _SIGN_PRECEDENCE, True, True, col))
            return True
        if tok.string == "(":
            self.ops.append(("paren", col))
            return True
        if tok.string == ")" and self.ops and self.ops[-1][0] == "call":
            return self._close(col, after_value=False)   # f() or f(a, b,)
        raise _Unexpected(f"unexpected {tok.string!r}", col)

    def _operator(self, tok, col: int) -> bool:
        """A token after a complete value; returns whether a value is expected next."""
        if tok.string in _PRECEDENCE:
            prec, right = _PRECEDENCE[tok.string]
            while self.ops and self.ops[-1][0] == "op" and (
                    self.ops[-1][2] > prec or (self.ops[-1][2] == prec and not right)):
                self._emit_op(self.ops.pop())
            self.ops.append(("op", tok.string, prec, right, False, col))
            return True
        if tok.string == ")":
            return self._close(col, after_value=True)
        if tok.string == ",":
            self._pop_to_bracket(col)
            if self.ops[-1][0] != "call":
                raise _Unexpected("',' outside a function call", col)
            _, name, count, start = self.ops.pop()
            self.ops.append(("call", name, count + 1, start))
            return True
        raise _Unexpected(f"unexpected {tok.string!r}", col)

    # --- brackets and calls --------------------------------------------------------------
    def _pop_to_bracket(self, col: int) -> None:
        while self.ops and self.ops[-1][0] == "op":
            self._emit_op(self.ops.pop())
        if not self.ops:
            raise _Unexpected("unmatched ')' or ','", col)

    def _close(self, col: int, after_value: bool) -> bool:
        """')': close a parenthesis or a call (whose last argument ends here if
        ``after_value``, else it had none or a trailing comma)."""
        self._pop_to_bracket(col)
        top = self.ops.pop()
        if top[0] == "call":
            _, name, count, start = top
            self._emit_call(name, count + after_value, start)
        return False

    # --- emitting the program ------------------------------------------------------------
    def _push(self, step: Step, col: int, integer: bool) -> None:
        self.program.append(step)
        self.operands.append((col, integer))

    def _emit_op(self, op: tuple) -> None:
        _, text, _, _, unary, col = op
        if unary:
            _, integer = self.operands.pop()
            self.program.append(Step("unary", text))
            self.operands.append((col, integer))
            return
        self.operands.pop()
        left_col, _ = self.operands.pop()
        self.program.append(Step("binary", text))
        self.operands.append((left_col, False))

    def _emit_call(self, name: str, count: int, col: int) -> None:
        arity = FUNCTIONS[name][1]
        if count != arity:
            raise _Unexpected(f"{name}() takes {arity} argument{'s' if arity > 1 else ''}, "
                              f"got {count}", col)
        args = self.operands[len(self.operands) - count:]
        del self.operands[len(self.operands) - count:]
        if name == "pown" and not args[1][1]:
            raise _Unexpected("the exponent of pown(x, n) must be an integer", args[1][0])
        self.program.append(Step("call", name, count))
        self.operands.append((col, False))


def _number(text: str, col: int) -> Any:
    """A numeric literal: an int as it is (exact), a decimal that is a double as that
    double, any other decimal as its tightest enclosure (a 0-d IntervalArray)."""
    try:
        value = ast.literal_eval(text)
    except (ValueError, SyntaxError):
        raise _Unexpected(f"invalid number {text!r}", col) from None
    if isinstance(value, int):
        if abs(value) > rnd.MAX:
            raise _Unexpected(f"the number {_short(text)} is beyond the float64 range (|x| <= "
                              f"{rnd.MAX:.17g})", col)
        return value
    if not isinstance(value, float):
        raise _Unexpected(f"{text!r} is not a real number", col)
    constant = iv.enclose(text.replace("_", ""))
    if not (math.isfinite(constant.lo) and math.isfinite(constant.hi)):
        raise _Unexpected(f"the number {text} is beyond the float64 range (|x| <= "
                          f"{rnd.MAX:.17g})", col)
    return float(constant.lo) if constant.lo == constant.hi else constant


def _short(text: str, width: int = 24) -> str:
    """A long literal as its first digits, '...' and its length."""
    return text if len(text) <= width else f"{text[:12]}... ({len(text)} digits)"


def _explain(src: str, names: set[str], exc: _Unexpected) -> ExpressionError:
    """The error for text the parser refused: Python's ast names the construct (a
    comparison, a lambda, ...) and its column; where ast cannot help (deep nesting), the
    parser's own message and column."""
    try:
        tree = ast.parse(src, mode="eval")
        _check(tree.body, src, names)
    except SyntaxError as err:
        col = err.offset if err.offset else None
        near = f" near {src[col - 1:col + 9]!r}" if col and col <= len(src) else ""
        return ExpressionError(f"syntax error ({err.msg}){near}", src, col)
    except ExpressionError as err:
        return err
    except (RecursionError, MemoryError):
        pass
    return ExpressionError(str(exc), src, exc.column)


def _check(node: ast.AST, text: str, names: set[str]) -> None:
    if isinstance(node, ast.Constant):
        v = node.value
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise _fail(text, node, f"constant {_token(text, node)!r} is not a real number")
        return
    if isinstance(node, ast.Name):
        if node.id in names or node.id in CONSTANTS:
            return
        if node.id in FUNCTIONS:
            raise _fail(text, node, f"function {node.id!r} used without a call "
                                    f"(write {node.id}(x))")
        raise _fail(text, node, f"undefined name {node.id!r} (not a declared input or "
                                f"parameter: {', '.join(sorted(names)) or 'none'})")
    if isinstance(node, ast.BinOp):
        if type(node.op) not in _BINOPS:
            op = _OP_TEXT.get(type(node.op), type(node.op).__name__)
            raise _fail(text, node, f"operator {op!r} is not allowed (only + - * / **)")
        _check(node.left, text, names)
        _check(node.right, text, names)
        return
    if isinstance(node, ast.UnaryOp):
        if type(node.op) not in _UNARY:
            op = _OP_TEXT.get(type(node.op), type(node.op).__name__)
            raise _fail(text, node, f"operator {op!r} is not allowed (only unary - and +)")
        _check(node.operand, text, names)
        return
    if isinstance(node, ast.Call):
        func = node.func
        if not isinstance(func, ast.Name):
            raise _fail(text, func, f"call of {_token(text, func)!r} is not allowed (only "
                                    f"the functions {', '.join(FUNCTIONS)})")
        if func.id not in FUNCTIONS:
            raise _fail(text, func, f"unknown function {func.id!r} (supported: "
                                    f"{', '.join(FUNCTIONS)})")
        if node.keywords or any(isinstance(a, ast.Starred) for a in node.args):
            bad = node.keywords[0] if node.keywords else next(
                a for a in node.args if isinstance(a, ast.Starred))
            raise _fail(text, bad, f"{func.id}() takes positional arguments only, got "
                                   f"{_token(text, bad)!r}")
        arity = FUNCTIONS[func.id][1]
        if len(node.args) != arity:
            raise _fail(text, node, f"{func.id}() takes {arity} argument"
                                    f"{'s' if arity > 1 else ''}, got {len(node.args)}")
        if func.id == "pown":
            n = node.args[1]
            if isinstance(n, ast.UnaryOp) and isinstance(n.op, (ast.USub, ast.UAdd)):
                n = n.operand
            if not (isinstance(n, ast.Constant) and isinstance(n.value, int)
                    and not isinstance(n.value, bool)):
                raise _fail(text, node.args[1], "the exponent of pown(x, n) must be an "
                                                f"integer, got {_token(text, node.args[1])!r}")
        for a in node.args:
            _check(a, text, names)
        return
    kind = _KIND.get(type(node), type(node).__name__)
    raise _fail(text, node, f"{kind} {_token(text, node)!r} is not allowed in a model")


def run(program: Sequence[Step], env: dict[str, Any]) -> Any:
    """The value of a parsed model for the variables in ``env`` (symbols while tracing)."""
    stack: list[Any] = []
    for step in program:
        if step.kind == "number":
            stack.append(step.value)
        elif step.kind == "name":
            stack.append(env[step.value] if step.value in env else CONSTANTS[step.value])
        elif step.kind == "unary":
            stack.append(-stack.pop() if step.value == "-" else stack.pop())
        elif step.kind == "binary":
            right = stack.pop()
            stack.append(_binary(step.value, stack.pop(), right))
        else:
            args = stack[len(stack) - step.count:]
            del stack[len(stack) - step.count:]
            stack.append(_call(step.value, args))
    return stack.pop()


def _binary(op: str, a: Any, b: Any) -> Any:
    """a op b, where numbers of the text are reals: two integers combine exactly (+, -, *,
    and ** while the power stays small); any other operation on numbers alone is done in
    interval arithmetic (2/3 is the enclosure of two thirds, not the double 2/3). An
    integer exponent stays an integer, so that ** means pown."""
    if _is_number(a) and _is_number(b):
        if not (isinstance(a, int) and isinstance(b, int) and _exact_int_op(op, a, b)):
            a = _real(a)
            b = b if op == "**" and isinstance(b, int) else _real(b)
    else:                               # an exact integer meets a variable: a real now
        a = _real(a) if _is_number(a) else a
        b = b if op == "**" and isinstance(b, int) or not _is_number(b) else _real(b)
    if op == "**":
        b = _integer_point(b)
    return _BINOPS[_BINARY_TEXT[op]](a, b)


def _real(value: int | float) -> Any:
    """A number of the text as a real: a double stays one, an exact integer beyond the
    float64 range (folded, such as 10**400) becomes its enclosure [MAX, inf]."""
    if isinstance(value, int) and abs(value) > rnd.MAX:
        return iv.enclose([value])[0]
    return iv.IntervalArray(value)


def _integer_point(value: Any) -> Any:
    """A folded constant exponent that is exactly an integer (``4/2``, ``2*1.0``: a point
    enclosure, so the real is that double) as an int, so that ``x**(4/2)`` is pown like
    ``x**2`` (defined for negative x); anything else as it is."""
    if isinstance(value, iv.IntervalArray) and value.ndim == 0 and bool(value.is_point):
        v = float(value.lo)
        if v.is_integer():
            return int(v)
    return value


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float))


def _exact_int_op(op: str, a: int, b: int) -> bool:
    if op == "**":
        return 0 <= b and b * max(a.bit_length(), 1) <= EXACT_POWER_BITS
    return op != "/"


def _call(name: str, args: list[Any]) -> Any:
    """A function of the model text; a number argument is the real it spells, so a
    function of numbers alone is an enclosure (sqrt(2) holds the real square root)."""
    func = FUNCTIONS[name][0]
    values = [_real(a) if _is_number(a) and not (name == "pown" and k == 1) else a
              for k, a in enumerate(args)]
    return func(*values)


def split_outputs(text: str) -> list[tuple[int, str]]:
    """The parts of a tuple model text "(e1, e2, ...)" or "e1, e2, ..." as (offset, part)
    (commas outside any bracket, or inside one pair of brackets around the whole text);
    [(0, text)] for one expression. Commas inside calls are the calls' own."""
    src = text.strip()
    lead = len(text) - len(text.lstrip())
    if "\n" in src or "\r" in text:
        return [(0, text)]                   # parse() refuses it: one line only
    try:
        toks = [t for t in _tokens(src) if t.type == tokenize.OP and t.string in "(),"]
    except _Unexpected:
        return [(0, text)]                   # parse() explains
    depth, pairs, opened, cuts = 0, {}, [], {0: [], 1: []}
    for i, t in enumerate(toks):
        if t.string == "(":
            opened.append(i)
            depth += 1
        elif t.string == ")" and opened:
            pairs[opened.pop()] = i
            depth -= 1
        elif t.string == "," and depth in cuts:
            cuts[depth].append(t.start[1])
    wrapped = (bool(toks) and toks[0].string == "(" and toks[0].start[1] == 0
               and pairs.get(0) == len(toks) - 1 and toks[-1].end[1] == len(src))
    commas = cuts[1] if wrapped and not cuts[0] else cuts[0]
    if not commas:
        return [(0, text)]
    bounds = [1 if wrapped and not cuts[0] else 0] + [c + 1 for c in commas]
    ends = commas + [len(src) - 1 if wrapped and not cuts[0] else len(src)]
    return [(lead + b, src[b:e]) for b, e in zip(bounds, ends)]


def _parse_outputs(text: str, names: list[str]) -> list[list[Step]]:
    """One program per output of a model text (see :func:`split_outputs`); errors point
    into the whole text."""
    programs = []
    for offset, part in split_outputs(text):
        if len(programs) or offset:
            if not part.strip():
                raise ExpressionError("an output of the tuple is empty", text.strip(),
                                      offset + 1)
        try:
            programs.append(parse(part, names))
        except ExpressionError as exc:
            if exc.column is None and not exc.text:
                raise
            column = None if exc.column is None else \
                exc.column + offset + len(part) - len(part.lstrip())
            raise ExpressionError(exc.message, text.strip(), column, exc.token) from None
    return programs


def constant_values(constants: Mapping[str, Any] | None, names: Sequence[str]) -> dict:
    """Named constants of a model text (``--const g=9.81``): each exact value (a Decimal, a
    Fraction, an int, a float; decimal text) as a number of the text is: a double where it
    is one, else its tightest enclosure. The names are identifiers that are not a function,
    ``pi``, or one of ``names`` (the inputs and parameters)."""
    values = {}
    for key, value in (constants or {}).items():
        if not isinstance(key, str) or not key.isidentifier() or keyword.iskeyword(key):
            raise ExpressionError(f"constant name {key!r} is not a valid name (letters, "
                                  "digits and _, not starting with a digit)")
        if key in FUNCTIONS or key in CONSTANTS or key in names:
            what = ("a function" if key in FUNCTIONS else "built in" if key in CONSTANTS
                    else "an input or a parameter")
            raise ExpressionError(f"constant {key!r} is {what}: give it another name")
        try:
            enc = iv.enclose([value])
        except (TypeError, ValueError):
            raise ExpressionError(f"constant {key!r} must be a number, got {value!r}") from None
        lo, hi = float(enc.lo[0]), float(enc.hi[0])
        if not (math.isfinite(lo) and math.isfinite(hi)):
            raise ExpressionError(f"constant {key!r} = {value} is not a finite number within "
                                  f"the float64 range")
        values[key] = lo if lo == hi else iv.IntervalArray(lo, hi)
    return values


def expression_function(text: str, inputs: Sequence[str], params: Sequence[str],
                        name: str = "model", constants: Mapping[str, Any] | None = None):
    """A Python function f(inputs..., params...) computing ``text`` (checked, not eval'd);
    a tuple text "(e1, e2)" gives a function returning a tuple (a vector model).
    ``constants``: name -> exact value, names the text may use (:func:`constant_values`)."""
    inputs, params = list(inputs), list(params)
    check_names(inputs, params)
    names = inputs + params
    fixed = constant_values(constants, names)
    programs = _parse_outputs(text, names + list(fixed))
    unused = sorted(set(fixed) - _names_in(text)) if fixed else []
    if unused:          # a misspelt name, as an unused --param is: refused alike
        raise ExpressionError(f"the constant(s) {unused} do not occur in the model", text)

    def func(*args, **kwargs):
        env = dict(fixed)
        env.update(zip(names, args))
        env.update(kwargs)
        values = tuple(run(program, env) for program in programs)
        return values if len(values) > 1 else values[0]

    func.__signature__ = inspect.Signature(
        [inspect.Parameter(n, inspect.Parameter.POSITIONAL_OR_KEYWORD) for n in names])
    func.__name__ = func.__qualname__ = name
    func.__doc__ = text.strip()
    return func


def _names_in(text: str) -> set[str]:
    """The names a (checked) model text uses (its NAME tokens: flat, whatever the text's
    length or nesting)."""
    return {tok.string for tok in tokenize.generate_tokens(io.StringIO(text).readline)
            if tok.type == tokenize.NAME}


def parse_model(text: str, inputs: Sequence[str], params: Sequence[str],
                name: str = "model", outputs: Sequence[str] | None = None,
                constants: Mapping[str, Any] | None = None) -> Model:
    """The :class:`Model` of a model text over the given inputs and parameters (a tuple
    text: a vector model, its outputs named ``outputs``); ``constants``: named constants
    the text may use, name -> exact value (``{"g": Decimal("9.81")}``: the real 9.81)."""
    if not params:
        raise ExpressionError("a model needs at least one parameter")
    try:
        return Model(expression_function(text, inputs, params, name, constants), inputs,
                     params, outputs)
    except TracingError as exc:        # a constant beyond the double range
        raise ExpressionError(str(exc), text.strip()) from None
