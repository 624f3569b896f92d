"""Models as code: tracing a Python function into an expression graph, evaluated as points,
natural or centred interval inclusions, with exact derivatives (forward-mode AD)."""

from .functions import atan, cos, exp, log, pown, sin, sqr, sqrt, tan
from .graph import Graph, Node, Symbol, TracingError
from .model import Model, as_boxes, model

__all__ = ["model", "Model", "as_boxes", "Graph", "Node", "Symbol", "TracingError",
           "sqrt", "exp", "log", "sin", "cos", "tan", "atan", "sqr", "pown"]
