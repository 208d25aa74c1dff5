"""Argument checks that raise clear ``ValueError``s (never ``assert``).

Every message names the argument, the offending value and the allowed range.
"""
from __future__ import annotations

import numpy as np


def _first_bad(arr: np.ndarray, bad: np.ndarray):
    idx = np.flatnonzero(bad)[0]
    return np.ravel(arr)[idx]


def check_finite(arr, name: str) -> None:
    arr = np.asarray(arr, dtype=float)
    bad = ~np.isfinite(arr)
    if bad.any():
        raise ValueError(f"{name} must be finite; got {_first_bad(arr, bad)!r}")


def check_positive(arr, name: str, *, allow_zero: bool = False) -> None:
    arr = np.asarray(arr, dtype=float)
    check_finite(arr, name)
    bad = arr < 0 if allow_zero else arr <= 0
    if bad.any():
        rng = "[0, inf)" if allow_zero else "(0, inf)"
        raise ValueError(f"{name} must be in {rng}; got {_first_bad(arr, bad)!r}")


def check_ratios(r1, r2, names: tuple[str, str]) -> None:
    """Box ratios must satisfy 0 < r1 <= r2 <= 1."""
    r1 = np.asarray(r1, dtype=float)
    r2 = np.asarray(r2, dtype=float)
    for arr, name in ((r1, names[0]), (r2, names[1])):
        check_finite(arr, name)
        bad = (arr <= 0) | (arr > 1)
        if bad.any():
            raise ValueError(f"{name} must be in (0, 1]; got {_first_bad(arr, bad)!r}")
    bad = np.broadcast_to(r1 > r2, np.broadcast_shapes(r1.shape, r2.shape))
    if bad.any():
        i = np.flatnonzero(bad)[0]
        v1 = np.ravel(np.broadcast_to(r1, bad.shape))[i]
        v2 = np.ravel(np.broadcast_to(r2, bad.shape))[i]
        raise ValueError(f"{names[0]} <= {names[1]} is required (box ratios u1/u3 <= u2/u3); "
                         f"got {names[0]}={v1!r} > {names[1]}={v2!r}")


def check_box(y, name: str) -> tuple[float, float, float]:
    """A pebble given as (y1, y2, y3): 0 < y1 <= y2 <= 1 and y3 > 0."""
    try:
        vals = tuple(float(v) for v in y)
    except TypeError:
        raise ValueError(f"{name} must be a sequence (y1, y2, y3); got {y!r}") from None
    if len(vals) != 3:
        raise ValueError(f"{name} must have 3 entries (y1, y2, y3); got {len(vals)}: {y!r}")
    check_ratios(vals[0], vals[1], (f"{name}[0] (y1)", f"{name}[1] (y2)"))
    check_positive(vals[2], f"{name}[2] (y3, mm)")
    return vals


def check_choice(value, name: str, choices) -> None:
    if value not in choices:
        raise ValueError(f"{name} must be one of {sorted(choices)}; got {value!r}")


def check_in_range(value, name: str, lo: float, hi: float, *, lo_open=False, hi_open=False) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number; got {value!r}") from None
    ok = np.isfinite(v) and (v > lo if lo_open else v >= lo) and (v < hi if hi_open else v <= hi)
    if not ok:
        rng = f"{'(' if lo_open else '['}{lo}, {hi}{')' if hi_open else ']'}"
        raise ValueError(f"{name} must be in {rng}; got {value!r}")
    return v
