"""The serial planar nR arm, as a traced boundfit model built for any n.

Joint i turns by its encoder reading q_i plus an unknown zero offset d_i (the encoder's
zero is where the link is not), link i has length L_i, and the base sits at (x0, y0). The
absolute angle of link i is the sum of the joint angles before it and its own:

    a_i = (q_1 + ... + q_i) + (d_1 + ... + d_i)
    x   = x0 + sum_i L_i cos a_i
    y   = y0 + sum_i L_i sin a_i
    phi = a_n                                   (the end effector's orientation)

The encoder readings are the inputs q1 .. qn (radians), measured per pose; the unknowns are
the parameters L1 .. Ln, and with ``offsets=True`` d1 .. dn, with ``base=True`` x0, y0.
The readings' sum q_1 + ... + q_i does not depend on the parameters: it is computed once per
pose (an interval, rounded outward), and the offsets' sum once per box.

>>> arm = planar_arm(2)
>>> arm.params, arm.outputs
(('L1', 'L2'), ('x', 'y'))
>>> [round(float(v), 12) for v in arm(q1=0.0, q2=1.5707963267948966, L1=1.0, L2=0.5)]
[1.0, 0.5]
"""

from __future__ import annotations

import inspect
import numbers

from ..expr import cos, sin
from ..expr.model import Model
from ..interval.printing import plain_repr

__all__ = ["planar_arm"]


def planar_arm(n: int, offsets: bool = False, base: bool = False,
               orientation: bool = False) -> Model:
    """The nR planar arm's end effector (x, y[, phi]) as a model of the joint readings.

    ``n``: joints (1 to 16); ``offsets``: estimate the joints' zero offsets d1 .. dn;
    ``base``: estimate the base position x0, y0; ``orientation``: a third output phi, the
    end link's absolute angle (an orientation measurement, e.g. from a camera marker). The
    parameters come in the order L1 .. Ln, d1 .. dn, x0, y0 (those chosen).
    """
    if isinstance(n, bool) or not isinstance(n, numbers.Integral) or not 1 <= n <= 16:
        raise ValueError(f"planar_arm needs 1 to 16 joints, got {plain_repr(n)}")
    for name, flag in (("offsets", offsets), ("base", base), ("orientation", orientation)):
        if not isinstance(flag, bool):
            raise TypeError(f"planar_arm's {name} must be True or False, got {plain_repr(flag)}")
    n = int(n)
    inputs = [f"q{i}" for i in range(1, n + 1)]
    params = [f"L{i}" for i in range(1, n + 1)]
    params += [f"d{i}" for i in range(1, n + 1)] if offsets else []
    params += ["x0", "y0"] if base else []
    outputs = ["x", "y", "phi"] if orientation else ["x", "y"]

    def kinematics(**v):
        x = v["x0"] if base else 0.0
        y = v["y0"] if base else 0.0
        readings = offset = None
        for i in range(1, n + 1):
            readings = v[f"q{i}"] if readings is None else readings + v[f"q{i}"]
            if offsets:
                offset = v[f"d{i}"] if offset is None else offset + v[f"d{i}"]
            angle = readings + offset if offsets else readings
            x = x + v[f"L{i}"] * cos(angle)
            y = y + v[f"L{i}"] * sin(angle)
        return (x, y, angle) if orientation else (x, y)

    kinematics.__name__ = f"planar_arm_{n}R"
    kinematics.__signature__ = inspect.Signature(
        [inspect.Parameter(a, inspect.Parameter.KEYWORD_ONLY) for a in inputs + params])
    return Model(kinematics, inputs, params, outputs)
