"""feasible_set: the guaranteed set of parameters consistent with bounded-error data."""

from __future__ import annotations

import contextlib
from typing import Any, Callable

from .. import checks
from .. import interval as iv
from ..expr.model import Model
from ..paving.resolution import eps_widths, rel
from ..paving.result import FeasibleSet
from ..paving.sivia import restrict_inner, sivia
from .box import parameter_box
from .data import Data


def feasible_set(model: Model, data: Data, box: dict[str, tuple[float, float]],
                 eps: float | rel | dict = 1e-3, outliers: int = 0, max_boxes: int = 10**6,
                 callback: Callable[[dict], None] | None = None,
                 max_memory: int | None = None, threads: int | None = None,
                 input_pieces: int | None = None, client: Any = None) -> FeasibleSet:
    """Inner and outer approximations of S = {p in box : f(t_k, p) in F_k for all k}.

    The box is paved (bisected and contracted, SIVIA) into inner boxes, proved to lie in S,
    and boundary boxes, undecided and no wider than ``eps``; the outer approximation (inner
    and boundary together) contains every point of S. The outer approximation is tested
    against the data's outer targets (rounded outward), the inner one against its inner
    targets (rounded inward), so every inner point is consistent with the exact data (see
    :class:`Data`). For a vector model (m outputs) F_k is a box: row k holds where every
    output meets its target.

    Parameters
    ----------
    model : Model
        The traced model (:func:`~boundfit.model`); its inputs must be the data's inputs.
    data : Data
        The measurements, with error bounds (or interval data): data without a bound give
        no F_k and are refused. For a vector model, one value per output and row (outputs
        matched by name where the data name them, else by position).
    box : dict of str to tuple of float
        Parameter name -> (lo, hi): the search range of every parameter of the model,
        finite, lo <= hi, each parameter occurring in the model. Exact bounds (ints of any
        size, ``Fraction``, ``Decimal``, decimal text) are rounded outward for the search
        and inward for the inner boxes, which stay inside the exact box.
    eps : float, rel or dict, optional
        The resolution, in the parameters' units: boxes no wider than this are left
        undecided (boundary). A number (every parameter's width), ``rel(f)`` (f times each
        parameter's range) or a dict parameter -> either, one entry per parameter (see
        :mod:`boundfit.paving.resolution`). Default 1e-3. The result's ``eps`` is the dict
        of widths used.
    outliers : int, optional
        q: tolerate up to q wrong measurements (the q-relaxed intersection: p is kept
        where at least N - q measurements hold). For vector data q counts rows: a bad
        camera frame spoils x and y together. 0 <= q < N. Default 0.
    max_boxes : int, optional
        The most boxes kept at once (inner, boundary and those still to process), a
        positive integer. Default 10**6.
    callback : callable, optional
        ``callback(info)`` after every batch of boxes, for progress reports: ``info`` is a
        dict of counters, "step", "inner", "boundary", "frontier" (boxes still to
        process), "processed" and "seconds" (since the start). Its return value is not
        used. Default None.
    max_memory : int, optional
        The most bytes that the paving's boxes and working arrays may take (docs/feasible.md
        gives the cost of a box). Default None (or 0): half the machine's memory, the
        physical memory or the cgroup limit where lower, 4 GiB where the system does not
        tell (:func:`~boundfit.paving.sivia.default_max_memory`).
    threads : int, optional
        The threads among which the compiled contractor shares the boxes of each step, a
        positive integer (more than 64 run as 64). Default None: the cores this process
        may run on. The boxes do not depend on it, except through ``max_memory``: each
        thread's scratch memory counts in ``meta["step_bytes"]``, so a tight memory budget
        may stop a run with more threads earlier.
    input_pieces : int, optional
        Interval inputs (errors in variables) are cut into about this many pieces per
        measurement, each with its own enclosure, so that the outer approximation comes
        closer to S and inner boxes can be proved where an input occurs several times in
        the model; 1: not cut. Default None: 8 (``INPUT_PIECES``) where some input is an
        interval, else 1. Both approximations stay guaranteed for any value
        (docs/feasible.md).
    client : dask.distributed.Client or str, optional
        A Client, or a scheduler address such as "tcp://host:8786", to run the paving on
        that cluster (docs/distributed.md; needs ``pip install 'boundfit[dask]'``): the
        same inner and boundary boxes as in process (in another order), the same status
        and counters but ``steps``. Default None: in process.

    Returns
    -------
    FeasibleSet
        ``inner`` and ``boundary`` boxes, ``status`` and ``eps`` (the dict of widths). The
        status is "complete" (eps reached everywhere), "budget_exhausted" (``max_boxes`` or
        ``max_memory`` was reached: the boundary boxes left are wider than eps;
        ``meta["limit"]`` says which) or "eps_below_resolution" (some boxes wider than eps
        could not be halved, eps being below the spacing of the doubles there;
        ``meta["unsplittable"]`` counts them); in every status the outer approximation
        contains S. ``meta`` holds the run's settings and counters ("steps",
        "boxes_processed", "bytes_per_box", "step_bytes", ...; "distributed" where a
        client was given, ``tasks`` 0 when the run was small enough to stay in process).

    Raises
    ------
    TypeError
        ``model`` not a Model (a plain function: decorate it with :func:`~boundfit.model`),
        ``data`` not a Data, ``box`` not a dict, ``callback`` not callable, ``client`` not
        a Client or an address.
    ValueError
        Inputs that differ between model and data, data without an error bound, outputs
        that do not match, a parameter without a range (or a range for an unknown one, or
        for one that does not occur in the model), a range that is infinite or inverted, a
        bad ``eps``, ``outliers`` not below the number of measurements, a ``max_boxes``,
        ``max_memory``, ``threads`` or ``input_pieces`` that is not a positive integer;
        :class:`~boundfit.distributed.SchedulerUnreachable` (a ValueError) for a scheduler
        address not reached within 10 s.
    ImportError
        A ``client`` without dask.distributed installed.

    See Also
    --------
    global_lsq : The least-squares parameters, with a proof.

    Examples
    --------
    >>> from fractions import Fraction
    >>> from boundfit import Data, feasible_set, model, rel
    >>> @model(inputs=["t"], params=["p"])
    ... def line(t, p):
    ...     return p * t
    >>> data = Data({"t": [1.0, 2.0, 3.0]}, y=[2.1, 3.9, 6.2], error=0.5)
    >>> res = feasible_set(line, data, {"p": (0, 10)}, eps=1e-3)
    >>> res.status
    'complete'
    >>> res.hull()          # S = [5.7/3, 4.4/2] = [1.9, 2.2]
    {'p': (1.9, 2.2)}
    >>> res.inner_contains({"p": 2.0}), res.contains({"p": 2.3})
    (True, False)

    The hull holds S exactly (here S is [max y_lo_k / t_k, min y_hi_k / t_k], computed
    with Fractions):

    >>> lo, hi = res.hull()["p"]
    >>> Fraction(lo) <= Fraction(data.y_lo[2]) / 3 and Fraction(data.y_hi[1]) / 2 <= hi
    True

    One wrong measurement: no p fits all four, ``outliers=1`` tolerates it:

    >>> wild = Data({"t": [1.0, 2.0, 3.0, 4.0]}, y=[2.1, 3.9, 6.2, 0.0], error=0.5)
    >>> feasible_set(line, wild, {"p": (0, 10)}).is_empty
    True
    >>> feasible_set(line, wild, {"p": (0, 10)}, outliers=1).hull()
    {'p': (1.9, 2.2)}

    eps per parameter, a width or a fraction of the range, and a budget:

    >>> @model(inputs=["t"], params=["a", "b"])
    ... def affine(t, a, b):
    ...     return a * t + b
    >>> box = {"a": (0, 5), "b": (-2, 2)}
    >>> feasible_set(affine, data, box, eps={"a": 0.25, "b": rel(0.05)}).eps
    {'a': 0.25, 'b': 0.2}
    >>> small = feasible_set(affine, data, box, max_boxes=20)
    >>> small.status, small.meta["limit"]
    ('budget_exhausted', 'max_boxes')

    Progress counters:

    >>> seen = []
    >>> _ = feasible_set(line, data, {"p": (0, 10)}, callback=seen.append)
    >>> sorted(seen[-1])
    ['boundary', 'frontier', 'inner', 'processed', 'seconds', 'step']
    """
    checks.model_and_data(model, data)
    box0, box_in = parameter_box(model, box)
    widths = eps_widths(eps, model.params, box0)
    pieces = _input_pieces(input_pieces, data)
    if threads is not None:
        checks.whole_number("threads", threads, 1)
    outliers = checks.whole_number("outliers", outliers, 0)
    if outliers >= data.n:
        raise ValueError(f"outliers={outliers} must be less than the number of measurements "
                         f"({data.n})")
    max_boxes = checks.whole_number("max_boxes", max_boxes, 1)
    checks.callback_or_none(callback)
    memory = _memory_limit(max_memory)
    y_lo, y_hi, inner_lo, inner_hi = data.output_targets(model.outputs)
    targets = [iv.IntervalArray(lo.reshape(1, -1), hi.reshape(1, -1)) for lo, hi in zip(y_lo, y_hi)]
    with _cluster_client(client) as dask_client:
        run = sivia(model, data.inputs, targets, box0, widths, int(outliers), int(max_boxes),
                    callback=callback, inner_targets=(inner_lo, inner_hi),
                    max_memory=memory, threads=threads, input_pieces=pieces,
                    client=dask_client)
    meta = {"model": model.text, "inputs": list(model.inputs), "outputs": list(model.outputs),
            "n_measurements": data.n,
            "outliers": int(outliers), "max_boxes": int(max_boxes), "steps": run.steps,
            "boxes_processed": run.boxes_processed, "max_memory": run.max_memory,
            "bytes_per_box": run.bytes_per_box, "step_bytes": run.step_bytes,
            "limit": run.limit, "unsplittable": run.unsplittable, "input_pieces": pieces}
    if run.distributed is not None:
        meta["distributed"] = run.distributed
    inner, boundary = restrict_inner(run.inner, run.boundary, box_in)
    result = FeasibleSet(model.params, inner, boundary, run.status, box0,
                         dict(zip(model.params, widths.tolist())), run.seconds, meta)
    result.model = model
    return result


def _cluster_client(client: Any):
    """A context giving the connected Client for ``client`` (None: a null context)."""
    if client is None:
        return contextlib.nullcontext(None)
    from ..distributed import client_for
    return client_for(client)


INPUT_PIECES = 8        # pieces per measurement of interval inputs, by default


def _input_pieces(value: Any, data: Data) -> int:
    """input_pieces checked: a positive integer, or None for the default."""
    if value is None:
        interval = any(isinstance(v, iv.IntervalArray) and bool((v.hi > v.lo).any())
                       for v in data.inputs.values())
        return INPUT_PIECES if interval else 1
    return checks.whole_number("input_pieces", value, 1)


def _memory_limit(value: Any) -> int | None:
    """max_memory checked: a positive number of bytes, or None/0 for sivia's default."""
    if value is None:
        return None
    try:
        return checks.whole_number("max_memory", value, 0) or None
    except ValueError:
        raise ValueError(f"max_memory must be a number of bytes (a positive integer, or "
                         f"None/0 for the default), got {value!r}") from None
