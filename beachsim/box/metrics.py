"""Shape statistics shared by the multi-body process and the beach model."""
from __future__ import annotations

import numpy as np

from beachsim.config.options import PAPER_FIXED_POINT


def shape_distance(y1, y2, target=PAPER_FIXED_POINT) -> float:
    """Mean Euclidean distance of the finite ``(y1, y2)`` points to ``target`` in the Zingg plane.

    NaN entries (pebbles that have left) are ignored; NaN if none is left.

    Parameters
    ----------
    y1, y2 : array_like
        Box ratios (dimensionless), any matching shape.
    target : (float, float)
        The point, typically a fixed point of the self-dual frictional flow.
    """
    y1 = np.asarray(y1, dtype=float).ravel()
    y2 = np.asarray(y2, dtype=float).ravel()
    ok = np.isfinite(y1) & np.isfinite(y2)
    if not ok.any():
        return float("nan")
    return float(np.mean(np.hypot(y1[ok] - target[0], y2[ok] - target[1])))
