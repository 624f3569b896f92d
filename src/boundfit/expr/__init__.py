"""Models as code: tracing a Python function into an expression graph, evaluated as points,
natural or centred interval inclusions, with exact derivatives (forward-mode AD).
The model language's functions (``sqrt``, ``sin``, ...) come from :mod:`.operations`."""

from . import functions
from .functions import *  # noqa: F403 - the model language's functions, one per operation
from .graph import Graph, Node, Symbol, TracingError
from .model import Model, as_boxes, model

__all__ = ["model", "Model", "as_boxes", "Graph", "Node", "Symbol", "TracingError",
           *functions.__all__]
