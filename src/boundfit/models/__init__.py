"""Ready-made models: the paper's slider-crank (:mod:`boundfit.models.slider_crank`)."""

from . import slider_crank
from .slider_crank import (Mechanism, assembles, crank_pin, crank_pin_offset, positions,
                           rod_centre, rod_centre_offset, rotates_fully, slider_position,
                           slider_position_offset, x_c)

__all__ = ["slider_crank", "Mechanism", "assembles", "crank_pin", "crank_pin_offset",
           "positions", "rod_centre", "rod_centre_offset", "rotates_fully", "slider_position",
           "slider_position_offset", "x_c"]
