"""Contractors: narrowing boxes of parameters (and interval inputs) without losing any
point that satisfies the constraints f(t_k, p) in [y_k]."""

from .hc4 import Contraction, contract, hc4_revise, intersect_over

__all__ = ["contract", "hc4_revise", "intersect_over", "Contraction"]
