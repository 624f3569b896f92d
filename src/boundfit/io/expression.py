"""Safe model text: a whitelist over Python's ``ast``, never ``eval`` or ``exec``.

``parse_model("L1*cos(theta) + sqrt(L2**2 - (L1*sin(theta))**2)", inputs=["theta"],
params=["L1", "L2"])`` returns a traced :class:`~boundfit.expr.model.Model`. Allowed:
numbers, the declared input and parameter names, ``pi``, the operators ``+ - * / **``,
unary ``-``/``+``, parentheses and calls of the supported functions
(:data:`FUNCTIONS`) with positional arguments. Anything else (attribute access, other
calls, subscripts, comparisons, lambdas, comprehensions, ...) is rejected with an
:class:`ExpressionError` naming the offending token and its column.
"""

from __future__ import annotations

import ast
import inspect
import keyword
import math
from typing import Any, Sequence

from ..expr import functions as fn
from ..expr.model import Model

#: name -> (callable, number of arguments)
FUNCTIONS: dict[str, tuple[Any, int]] = {
    "sqrt": (fn.sqrt, 1), "exp": (fn.exp, 1), "log": (fn.log, 1), "sin": (fn.sin, 1),
    "cos": (fn.cos, 1), "tan": (fn.tan, 1), "atan": (fn.atan, 1), "sqr": (fn.sqr, 1),
    "abs": (abs, 1), "pown": (fn.pown, 2),
}
MAX_LENGTH = 20_000
#: named constants (a declared input or parameter of the same name takes precedence)
CONSTANTS = {"pi": math.pi}

_BINOPS = {ast.Add: lambda a, b: a + b, ast.Sub: lambda a, b: a - b,
           ast.Mult: lambda a, b: a * b, ast.Div: lambda a, b: a / b,
           ast.Pow: lambda a, b: a ** b}
_UNARY = {ast.USub: lambda a: -a, ast.UAdd: lambda a: a}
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
        self.text, self.column, self.token = text, column, token
        where = f" at column {column}" if column is not None else ""
        shown = f" in {text!r}" if text else ""
        super().__init__(f"{message}{where}{shown}")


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


def parse(text: str, names: Sequence[str]) -> ast.Expression:
    """The checked syntax tree of ``text`` over the variables ``names``."""
    if not isinstance(text, str) or not text.strip():
        raise ExpressionError("the model expression is empty")
    if "\n" in text.strip() or "\r" in text:
        raise ExpressionError("the model expression must be one line", text)
    src = text.strip()
    if len(src) > MAX_LENGTH:
        raise ExpressionError(f"the model expression is too long ({len(src)} characters, "
                              f"at most {MAX_LENGTH})")
    try:
        tree = ast.parse(src, mode="eval")
    except (RecursionError, MemoryError):
        raise ExpressionError("the model expression is nested too deeply") from None
    except SyntaxError as exc:
        col = exc.offset if exc.offset else None
        near = f" near {src[col - 1:col + 9]!r}" if col and col <= len(src) else ""
        raise ExpressionError(f"syntax error ({exc.msg}){near}", src, col) from None
    try:
        _check(tree.body, src, set(names))
    except RecursionError:
        raise ExpressionError("the model expression is nested too deeply") from None
    return tree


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


def _evaluate(node: ast.AST, env: dict[str, Any]) -> Any:
    if isinstance(node, ast.Constant):
        return node.value
    if isinstance(node, ast.Name):
        return env[node.id] if node.id in env else CONSTANTS[node.id]
    if isinstance(node, ast.BinOp):
        return _BINOPS[type(node.op)](_evaluate(node.left, env), _evaluate(node.right, env))
    if isinstance(node, ast.UnaryOp):
        return _UNARY[type(node.op)](_evaluate(node.operand, env))
    if isinstance(node, ast.Call):
        func = FUNCTIONS[node.func.id][0]
        args = [_evaluate(a, env) for a in node.args]
        if node.func.id == "pown":
            args[1] = int(args[1])
        return func(*args)
    raise AssertionError(f"unchecked node {type(node).__name__}")   # _check rejects it


def expression_function(text: str, inputs: Sequence[str], params: Sequence[str],
                        name: str = "model"):
    """A Python function f(inputs..., params...) computing ``text`` (checked, not eval'd)."""
    inputs, params = list(inputs), list(params)
    check_names(inputs, params)
    names = inputs + params
    tree = parse(text, names)

    def func(*args, **kwargs):
        env = dict(zip(names, args))
        env.update(kwargs)
        return _evaluate(tree.body, env)

    func.__signature__ = inspect.Signature(
        [inspect.Parameter(n, inspect.Parameter.POSITIONAL_OR_KEYWORD) for n in names])
    func.__name__ = func.__qualname__ = name
    func.__doc__ = text.strip()
    return func


def parse_model(text: str, inputs: Sequence[str], params: Sequence[str],
                name: str = "model") -> Model:
    """The :class:`Model` of a model text over the given inputs and parameters."""
    if not params:
        raise ExpressionError("a model needs at least one parameter")
    func = expression_function(text, inputs, params, name)
    try:
        return Model(func, inputs, params)
    except RecursionError:
        raise ExpressionError("the model expression is nested too deeply") from None
