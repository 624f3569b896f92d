"""feasible_set: the guaranteed set of parameters consistent with bounded-error data."""

from __future__ import annotations

import numbers
from typing import Any, Callable

import numpy as np

from .. import interval as iv
from ..expr.model import Model
from ..paving.result import FeasibleSet
from ..paving.sivia import sivia
from .box import parameter_box
from .data import Data


def feasible_set(model: Model, data: Data, box: dict[str, tuple[float, float]],
                 eps: float = 1e-3, outliers: int = 0, max_boxes: int = 10**6,
                 callback: Callable[[dict], None] | None = None) -> FeasibleSet:
    """Inner and outer approximations of S = {p in box : f(t_k, p) in [y_k] for all k}.

    ``box``: parameter name -> (lo, hi), finite; ``eps``: boxes no wider than this are
    left undecided (boundary); ``outliers=q`` tolerates up to q wrong measurements
    (q-relaxed intersection); ``max_boxes`` bounds the work (the outer approximation stays
    guaranteed when it is reached, status "budget_exhausted"); ``callback(info)`` receives
    progress counters after every batch of boxes.
    """
    if not isinstance(model, Model):
        raise TypeError("model must be a boundfit Model (decorate the function with @model)")
    if not isinstance(data, Data):
        raise TypeError("data must be a boundfit.Data")
    if model.is_vector:
        raise ValueError(f"feasible_set needs a model with one output; {model.name!r} has "
                         f"{model.n_outputs}")
    box0 = parameter_box(model, box)
    eps = _positive("eps", eps)
    if isinstance(outliers, bool) or not isinstance(outliers, numbers.Integral) or outliers < 0:
        raise ValueError(f"outliers must be an integer >= 0, got {outliers!r}")
    if outliers >= data.n:
        raise ValueError(f"outliers={outliers} must be less than the number of measurements "
                         f"({data.n})")
    if isinstance(max_boxes, bool) or not isinstance(max_boxes, numbers.Integral) or max_boxes < 1:
        raise ValueError(f"max_boxes must be a positive integer, got {max_boxes!r}")
    if set(data.inputs) != set(model.inputs):
        raise ValueError(f"the data's inputs {sorted(data.inputs)} differ from the model's "
                         f"{sorted(model.inputs)}")
    targets = [iv.IntervalArray(data.y_lo.reshape(1, -1), data.y_hi.reshape(1, -1))]
    run = sivia(model, data.inputs, targets, box0, eps, int(outliers), int(max_boxes),
                callback=callback)
    meta = {"model": model.text, "inputs": list(model.inputs), "n_measurements": data.n,
            "outliers": int(outliers), "max_boxes": int(max_boxes), "steps": run.steps,
            "boxes_processed": run.boxes_processed}
    return FeasibleSet(model.params, run.inner, run.boundary, run.status, box0, eps,
                       run.seconds, meta)


def _positive(name: str, value: Any) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a positive number, got {value!r}") from None
    if not (np.isfinite(v) and v > 0):
        raise ValueError(f"{name} must be a positive number, got {value!r}")
    return v
