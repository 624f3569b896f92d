"""``@model``: one Python function, traced once, evaluated in every mode.

>>> from boundfit import model, sqrt, cos, sin
>>> @model(inputs=["theta"], params=["L1", "L2"])
... def x_c(theta, L1, L2):
...     return L1 * cos(theta) + sqrt(L2**2 - (L1 * sin(theta))**2)
>>> float(x_c(theta=0.0, L1=2.0, L2=6.0))
8.0
"""

from __future__ import annotations

import inspect
import numbers
from typing import Any, Callable, Sequence

import numpy as np

from .. import interval as iv
from . import evaluate as ev
from .graph import Graph, Symbol, TracingError

FORMS = ("natural", "centred", "combined")


class Model:
    """A traced model y = f(inputs; params), possibly vector-valued.

    Call it like the function (positionally in the order inputs then params, or by name):
    floats give numpy floats, IntervalArrays give a rigorous natural enclosure. See
    :meth:`gradient`, :meth:`enclose` and :meth:`eval_boxes` for the other modes. Made by
    the :func:`model` decorator, which is the usual way.

    Parameters
    ----------
    func : callable
        The model function, taking exactly the inputs and params as arguments (by these
        names, in any order) and returning an expression of them, or a tuple of
        expressions for a vector model; it is called once, on symbols, to trace it.
    inputs : sequence of str
        The names of the inputs (regressors: one value per measurement, from the data).
    params : sequence of str
        The names of the parameters to estimate.
    outputs : str or sequence of str, optional
        The names of the outputs, one per element of a returned tuple. Default None: "y",
        or "y0", "y1", ... for a tuple.

    Attributes
    ----------
    inputs, params, outputs : tuple of str
        The names, as given (outputs as defaulted).
    n_outputs : int
        The number of outputs.
    text : str
        The traced expression(s) as text.

    Raises
    ------
    ValueError
        Names repeated among inputs and params, a function that does not take exactly
        them, or output names that are not one distinct non-empty string per output.
    TracingError
        Where the function does what one expression cannot record: branch on a symbol's
        value, call the math module's functions, return neither an expression nor a number.
    """

    def __init__(self, func: Callable, inputs: Sequence[str], params: Sequence[str],
                 outputs: Sequence[str] | None = None):
        self.func = func
        self.name = getattr(func, "__name__", "model")
        self.inputs = tuple(inputs)
        self.params = tuple(params)
        self.graph, self.is_vector = _trace(func, self.inputs, self.params)
        self.n_outputs = len(self.graph.outputs)
        self.outputs = _output_names(outputs, self.n_outputs, self.is_vector)

    # --- binding -----------------------------------------------------------------------
    @property
    def names(self) -> tuple[str, ...]:
        return self.inputs + self.params

    def bind(self, args: Sequence[Any], kwargs: dict[str, Any]) -> dict[str, Any]:
        """Leaf values by name from call arguments, with clear errors."""
        names = self.names
        if len(args) > len(names):
            raise TypeError(f"{self.name}() takes {len(names)} arguments "
                            f"({', '.join(names)}), got {len(args)}")
        values = dict(zip(names, args))
        for key, value in kwargs.items():
            if key not in names:
                raise TypeError(f"{self.name}() got an unknown argument {key!r}; "
                                f"its arguments are {', '.join(names)}")
            if key in values:
                raise TypeError(f"{self.name}() got {key!r} twice")
            values[key] = value
        missing = [n for n in names if n not in values]
        if missing:
            raise TypeError(f"{self.name}() is missing {', '.join(map(repr, missing))}")
        return {n: _leaf_value(n, v) for n, v in values.items()}

    def _result(self, outputs: list):
        return tuple(outputs) if self.is_vector else outputs[0]

    # --- modes -------------------------------------------------------------------------
    def __call__(self, *args: Any, **kwargs: Any):
        """Point value (floats) or natural interval inclusion (any IntervalArray argument)."""
        values = ev.evaluate(self.graph, self.bind(args, kwargs))
        return self._result([values[k] for k in self.graph.outputs])

    def gradient(self, *args: Any, **kwargs: Any):
        """(value, jacobian): the jacobian has the parameters on its last axis.

        Forward-mode automatic differentiation. With any IntervalArray argument, a rigorous
        enclosure of the value and of the jacobian over the box: every derivative is an
        interval computation, float arguments entering as point intervals (d(p/t)/dp at
        t = 3 contains 1/3). With floats only, plain floating point (not rigorous), like
        the point value.
        """
        leaves = self.bind(args, kwargs)
        values, partials = ev.gradient(self.graph, leaves, self.params)
        jacobians = [_stack(v, p) for v, p in zip(values, partials)]
        return self._result(values), self._result(jacobians)

    def enclose(self, *args: Any, form: str = "combined", **kwargs: Any):
        """An enclosure of the range over interval parameters (and inputs).

        ``form`` is "natural", "centred" (mean value form about the midpoint of the
        parameter box) or "combined" (their intersection). Rigorous in every form, also
        with float arguments: f(c) and the jacobian are evaluated in interval arithmetic
        with the floats as point intervals.
        """
        leaves = self.bind(args, kwargs)
        return self._result(self._enclose(leaves, form))

    def _enclose(self, leaves: dict[str, Any], form: str) -> list:
        if form not in FORMS:
            raise ValueError(f"form must be one of {', '.join(FORMS)}, got {form!r}")
        if form == "natural":
            return ev.natural(self.graph, leaves)
        if form == "centred":
            return ev.centred(self.graph, leaves, self.params)
        return ev.combined(self.graph, leaves, self.params)

    def eval_boxes(self, boxes: Any, inputs: dict[str, Any], form: str = "natural"):
        """Enclosures for B parameter boxes x N measurements in one vectorized pass.

        ``boxes``: IntervalArray of shape (B, n) or floats (B, n, 2), columns in the order
        of ``params``; ``inputs``: name -> array or IntervalArray of shape (N,). Returns
        (B, N) IntervalArrays (a tuple of them for vector models).
        """
        leaves = self.box_leaves(boxes, inputs)
        n_meas = max((leaves[name].shape[-1] for name in self.inputs), default=1)
        shape = (leaves[self.params[0]].shape[0], n_meas)
        return self._result([iv.IntervalArray._make(np.broadcast_to(r.lo, shape).copy(),
                                                    np.broadcast_to(r.hi, shape).copy())
                             for r in self._enclose(leaves, form)])

    def box_leaves(self, boxes: Any, inputs: dict[str, Any]) -> dict[str, Any]:
        """Leaf values for :meth:`eval_boxes`: params (B, 1), inputs (1, N)."""
        box = as_boxes(boxes, len(self.params))
        unknown = set(inputs) - set(self.inputs)
        if unknown:
            raise TypeError(f"unknown inputs {sorted(unknown)}; the model's inputs are "
                            f"{list(self.inputs)}")
        missing = [n for n in self.inputs if n not in inputs]
        if missing:
            raise TypeError(f"missing inputs {missing}")
        leaves: dict[str, Any] = {p: box[:, j:j + 1] for j, p in enumerate(self.params)}
        for name, value in inputs.items():
            value = _leaf_value(name, value)
            if np.ndim(value) != 1 and not (isinstance(value, iv.IntervalArray)
                                            and value.ndim == 1):
                raise ValueError(f"input {name!r} must be 1-d (one value per measurement)")
            leaves[name] = value.reshape(1, -1) if isinstance(value, iv.IntervalArray) \
                else np.asarray(value).reshape(1, -1)
        return leaves

    @property
    def text(self) -> str:
        """The traced expression(s) as text."""
        return self.graph.text()

    def __repr__(self) -> str:
        return (f"Model({self.name}: inputs={list(self.inputs)}, params={list(self.params)}, "
                f"outputs={list(self.outputs)}, nodes={len(self.graph.nodes)})\n  {self.text}")


def as_boxes(boxes: Any, n: int) -> iv.IntervalArray:
    """(B, n) IntervalArray from an IntervalArray or a (B, n, 2) float array."""
    if not isinstance(boxes, iv.IntervalArray):
        arr = np.asarray(boxes, dtype=float)
        if arr.ndim != 3 or arr.shape[2] != 2:
            raise ValueError(f"boxes must be an IntervalArray (B, n) or floats (B, n, 2), "
                             f"got shape {arr.shape}")
        boxes = iv.IntervalArray(arr[..., 0], arr[..., 1])
    if boxes.ndim != 2 or boxes.shape[1] != n:
        raise ValueError(f"boxes must have shape (B, {n}) (one column per parameter), "
                         f"got {boxes.shape}")
    return boxes


def _leaf_value(name: str, value: Any):
    """A leaf as floats where every value is a double, else as its tightest enclosure
    (big ints, long doubles, Fractions, Decimals are not rounded to nearest)."""
    if isinstance(value, iv.IntervalArray):
        return value
    arr = np.asarray(value)
    if arr.dtype.kind == "f" and arr.dtype.itemsize <= 8:
        return arr.astype(float)
    if arr.dtype.kind not in "iufO":
        raise TypeError(f"{name} must be real numbers or an IntervalArray, got {arr.dtype}")
    try:
        enclosed = iv.IntervalArray(value)
    except (TypeError, ValueError) as exc:
        raise TypeError(f"{name} must be real numbers or an IntervalArray ({exc})") from None
    return enclosed.lo if enclosed.is_point.all() else enclosed


def _stack(value, partials):
    """Partials as one array with the parameters on the last axis."""
    if isinstance(value, iv.IntervalArray) or any(isinstance(p, iv.IntervalArray)
                                                  for p in partials):
        shape = iv.as_interval(value).shape
        cols = [iv.as_interval(0.0 if p is None else p) for p in partials]
        return iv.stack([iv.IntervalArray._make(np.broadcast_to(c.lo, shape),
                                                np.broadcast_to(c.hi, shape)) for c in cols],
                        axis=-1)
    shape = np.shape(value)
    return np.stack([np.broadcast_to(0.0 if p is None else p, shape) for p in partials], axis=-1)


def _trace(func: Callable, inputs: Sequence[str], params: Sequence[str]) -> tuple[Graph, bool]:
    """The graph of func, and whether it returns a tuple (a vector model)."""
    names = list(inputs) + list(params)
    if len(set(names)) != len(names):
        raise ValueError(f"duplicated names among inputs and params: {names}")
    signature = inspect.signature(func)
    accepted = [p.name for p in signature.parameters.values()
                if p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY)]
    if sorted(accepted) != sorted(names):
        raise ValueError(f"{func.__name__}{signature} must take exactly the inputs and params "
                         f"{names}")
    graph = Graph()
    symbols = {n: Symbol(graph, graph.leaf("input" if n in inputs else "param", n))
               for n in names}
    try:
        result = func(**symbols)
    except TracingError as exc:
        raise TracingError(f"cannot trace model {func.__name__!r}: {exc}") from None
    outputs = result if isinstance(result, (tuple, list)) else (result,)
    for out in outputs:
        if isinstance(out, Symbol):
            graph.outputs.append(out.id)
        elif isinstance(out, numbers.Real) and not isinstance(out, bool):
            graph.outputs.append(graph.constant(out))
        else:
            raise TracingError(f"model {func.__name__!r} must return an expression of its "
                               f"arguments (or a tuple of them), got {type(out).__name__}")
    return graph.pruned(), isinstance(result, (tuple, list))


def _output_names(names: Sequence[str] | None, m: int, is_vector: bool) -> tuple[str, ...]:
    """The outputs' names: given, or "y" (one output) / "y0", "y1", ... (a tuple)."""
    if names is None:
        return tuple(f"y{j}" for j in range(m)) if is_vector else ("y",)
    names = (names,) if isinstance(names, str) else tuple(names)
    if len(names) != m:
        raise ValueError(f"outputs names {len(names)} output(s) ({', '.join(names)}) but the "
                         f"model returns {m}")
    if len(set(names)) != m or not all(isinstance(n, str) and n for n in names):
        raise ValueError(f"output names must be distinct non-empty strings, got {list(names)}")
    return names


def model(inputs: Sequence[str] = (), params: Sequence[str] = (),
          outputs: Sequence[str] | None = None) -> Callable[[Callable], Model]:
    """Decorator: trace ``func(inputs..., params...)`` into a :class:`Model`.

    The function is written with ``+ - * / **``, numbers and boundfit's functions
    (:func:`~boundfit.sqrt`, :func:`~boundfit.sin`, ...; numpy's ``np.sin`` and the like
    too). It is called once, on symbols, and recorded as an expression graph, which then
    evaluates on floats, on intervals and with derivatives.

    Parameters
    ----------
    inputs : sequence of str, optional
        The names of the inputs: the regressors given with each measurement (an angle, a
        time), which :class:`~boundfit.Data` supplies by name. Default (): none.
    params : sequence of str
        The names of the parameters to estimate (at least one).
    outputs : str or sequence of str, optional
        The names of the outputs (a model returning a tuple has one per element), which
        name the columns of vector data (:class:`~boundfit.Data` with ``y`` a dict) and of
        predictions. Default None: "y", or "y0", "y1", ... for a tuple.

    Returns
    -------
    callable
        The decorator: applied to the model function, it returns its :class:`Model`.
        The function must take exactly the inputs and params as arguments, by name.

    Raises
    ------
    TypeError
        When used bare, as ``@model`` without the names.
    ValueError
        Without params; when decorating, as :class:`Model` raises (repeated names, a
        function that does not take exactly the inputs and params, bad output names).
    TracingError
        When decorating a function that one expression cannot record (a branch on a
        symbol's value, ``math.sin``).

    Examples
    --------
    >>> from boundfit import model, cos, sin
    >>> from boundfit import interval as iv
    >>> @model(inputs=["t"], params=["a", "b"])
    ... def line(t, a, b):
    ...     return a * t + b
    >>> line
    Model(line: inputs=['t'], params=['a', 'b'], outputs=['y'], nodes=5)
      ((a * t) + b)
    >>> float(line(2.0, 1.0, 0.5))                     # floats: the point value
    2.5
    >>> line(t=2.0, a=iv.interval(1, 2), b=0.5)         # intervals: a rigorous enclosure
    interval(2.5, 4.5)
    >>> value, jacobian = line.gradient(2.0, 1.0, 0.5)  # d/da, d/db
    >>> jacobian.tolist()
    [2.0, 1.0]

    A vector model returns a tuple; ``outputs`` names its elements:

    >>> @model(inputs=["theta"], params=["L1", "L2"], outputs=["x", "y"])
    ... def arm(theta, L1, L2):
    ...     return L1 * cos(theta) + L2, L1 * sin(theta)
    >>> arm.outputs
    ('x', 'y')
    >>> [float(v) for v in arm(0.0, 1.0, 2.0)]
    [3.0, 0.0]
    """
    if callable(inputs):
        raise TypeError("use @model(inputs=[...], params=[...]), naming the parameters")
    if not params:
        raise ValueError("a model needs at least one parameter (params=[...])")

    def wrap(func: Callable) -> Model:
        return Model(func, inputs, params, outputs)
    return wrap
