"""Ready-made models: the paper's slider-crank (:mod:`boundfit.models.slider_crank`) and the
serial planar nR arm (:mod:`boundfit.models.arm`)."""

from . import arm, slider_crank
from .arm import planar_arm
from .slider_crank import (Mechanism, assembles, crank_pin, crank_pin_offset, positions,
                           rod_centre, rod_centre_offset, rotates_fully, slider_position,
                           slider_position_offset, x_c)

__all__ = ["arm", "slider_crank", "Mechanism", "assembles", "crank_pin", "crank_pin_offset",
           "planar_arm", "positions", "rod_centre", "rod_centre_offset", "rotates_fully",
           "slider_position", "slider_position_offset", "x_c"]
