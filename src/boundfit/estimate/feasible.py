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

    A vector model (m outputs) takes vector data (:class:`Data` with ``y`` an (N, m) array
    or a dict by output name): F_k is then a box, row k holds where every output meets its
    target, and ``outliers=q`` tolerates up to q wrong ROWS (a bad camera frame spoils x
    and y together).

    ``box``: parameter name -> (lo, hi), finite; ``eps``: boxes no wider than this are
    left undecided (boundary): a width, ``rel(f)`` (f times each parameter's range), or a
    dict parameter -> either (see :mod:`boundfit.paving.resolution`); the result's
    ``eps`` is the dict of widths used. ``outliers=q`` tolerates up to q wrong measurements
    (q-relaxed intersection); ``callback(info)`` receives progress counters after every
    batch of boxes. The outer approximation is tested against the data's outer targets
    (rounded outward), the inner one against its inner targets (rounded inward), so every
    inner point is consistent with the exact data (see :class:`Data`).

    Budgets: ``max_boxes`` bounds the boxes kept; ``max_memory`` (bytes; None or 0: half
    the machine's memory (physical, or the cgroup limit where lower):
    :func:`~boundfit.paving.sivia.default_max_memory`)
    bounds the memory the paving's boxes and working arrays take (docs/feasible.md gives
    the cost of a box). Reaching either stops with status "budget_exhausted" (the outer
    approximation stays guaranteed; ``meta["limit"]`` says which). Status
    "eps_below_resolution": some boxes wider than eps could not be halved, because eps is
    below the spacing of the doubles there (``meta["unsplittable"]`` counts them); they are
    boundary, and the outer approximation is still guaranteed.

    ``threads``: the compiled contractor shares the boxes of each step among this many
    threads (None: the cores this process may use, at most 64); the result does not depend
    on it, except through ``max_memory``: each thread's scratch memory counts in
    ``meta["step_bytes"]``, so a tight memory budget may stop a run with more threads
    earlier.

    ``input_pieces``: interval inputs (errors in variables) are cut into about this many
    pieces per measurement, each with its own enclosure, so that the outer approximation
    comes closer to the set and inner boxes can be proved where an input occurs several
    times in the model (None: INPUT_PIECES where some input is an interval, else 1; 1:
    not cut). Both approximations stay guaranteed for any value (docs/feasible.md).

    ``client``: a ``dask.distributed.Client``, or a scheduler address ("tcp://host:8786"),
    runs the paving on that cluster (docs/distributed.md; needs ``pip install
    'boundfit[dask]'``): the same inner and boundary boxes as in process (in another
    order), the same status and counters but ``steps``; ``meta["distributed"]`` says how it
    ran (``tasks`` 0: it was small enough to stay in process). None: in process.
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
