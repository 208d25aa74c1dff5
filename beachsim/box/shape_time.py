"""Shape time: the clock of the size-free (y1, y2) flow, ``tau = integral dt / u3`` (time per mm).

Defined once here for the multi-body process and the beach model's abrasion.
"""
import math

import numba


@numba.njit(cache=True)
def shape_time_increment(h, a, b):
    """``integral dt / u3`` over an update of length ``h`` in which ``u3`` goes linearly from ``a`` to ``b``.

    Exact for the Euler step (the path is a straight line in time). ``h`` in
    time units, ``a`` and ``b`` in mm; returns time per mm.
    """
    if abs(a - b) <= 1e-12 * a:
        return h / a
    return h * math.log(a / b) / (a - b)
