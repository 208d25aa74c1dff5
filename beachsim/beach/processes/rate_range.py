"""How far the pair rates of a scene's pebbles may reach before they leave float64.

Validation (``Abrasion.check_config`` for ``pebbles.sand_threshold``, ``Lithology.check_config``
for the erodibility ratio) asks these bounds, so a scene whose rates would overflow in the kernels
is refused before it runs, naming the key.
"""
from __future__ import annotations

import math
import sys

import numpy as np


def largest_half_axis(cfg: dict) -> float:
    """The largest half-axis (mm) a pebble of the scene can have: the initial and supplied populations'.

    Abrasion only shrinks pebbles (a sub-step never grows an axis), so no pebble exceeds this.
    A population from a CSV file counts with its rows; one the file's check refuses counts as 0
    (that check names it).
    """
    from beachsim.beach.population import _read_csv, largest_length
    from beachsim.observations import ObservationError

    out = 0.0
    for sec in ("initial", "supply"):
        if sec == "supply" and "supply" not in cfg["processes"]:
            continue
        p = cfg[sec]
        if p.get("from_csv") is not None:
            try:
                u3 = _read_csv(p["from_csv"], cfg["pebbles"]["sand_threshold"])[2]
            except (ObservationError, OSError, ValueError):
                continue
            out = max(out, float(np.max(u3)) if u3.size else 0.0)
        else:
            out = max(out, 0.5 * largest_length(p))  # length: the longest axis, twice u3
    return out


#: Bloore's speed ``1 + 2 b H + c K`` is at most 4 times its largest term (three terms, the rest margin)
_SPEED_TERMS = 4.0


def rate_overflow_log(u_max: float, sand: float, ratio: float = 1.0) -> float:
    """``ln`` of the largest number the pair kernels form over ``ln(float64 max)``: > 0 overflows.

    The kernels (:func:`beachsim.box.unified.pair_rates_scale`, :mod:`beachsim.box.collisional`) form
    the Gauss curvature of the longest axis ``K_3 = u_3^2 q_1^2 q_2^2`` with ``q = 1 / u`` (mm): for a
    pebble not yet sand ``q_1^2 q_2^2 <= sand^-4``, times ``u_3^2 <= u_max^2`` and the abrader's
    ``c <= u_max^2`` (mm^2), times the pair's rate factor (the erodibility ratio, at most ``ratio``);
    the product ``q_1^2 q_2^2`` is formed first, so ``u_max`` counts as at least 1 mm. A sub-step
    of an infinite rate has length 0 (``max_rel_change / rate``): no number of sub-steps can follow
    such a pebble, so the run would fail whatever ``abrasion.max_substeps`` is.
    """
    big = math.log(sys.float_info.max)
    return (math.log(_SPEED_TERMS) + math.log(ratio) + 4.0 * (math.log(max(u_max, 1.0)) - math.log(sand))) / big - 1.0


def smallest_sand_threshold(u_max: float, ratio: float = 1.0) -> float:
    """The smallest ``pebbles.sand_threshold`` (mm) whose pair rates stay in float64 (:func:`rate_overflow_log`)."""
    return max(u_max, 1.0) * math.exp((math.log(_SPEED_TERMS) + math.log(ratio) - math.log(sys.float_info.max)) / 4.0)
