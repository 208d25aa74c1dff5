"""The value rules of beachsim: one set of checks for scene keys and function arguments alike.

Every check raises :class:`ValueCheckError` (a ``ValueError``) whose message
names the argument, the offending value and the allowed range; its
``reason`` and ``allowed`` attributes let :class:`beachsim.config.keys.Key`
re-phrase the same verdict as a scene error naming the file and dotted key.
Never ``assert``: these checks guard user input.
"""
from __future__ import annotations

import difflib
import math
import sys

import numpy as np

__all__ = ["ConfigWarning", "ValueCheckError", "range_text", "check_choice", "check_in_range", "check_number",
           "check_finite", "check_positive", "check_ratios", "check_box", "check_zingg_point", "closest"]


class ConfigWarning(UserWarning):
    """A scene value that is accepted but will not do all it asks (the command line shows it as one line)."""


class ValueCheckError(ValueError):
    """A value outside its allowed set: ``name``, ``value``, ``reason`` and ``allowed`` (text)."""

    def __init__(self, name: str, value, reason: str, allowed: str):
        self.name, self.value, self.reason, self.allowed = name, value, reason, allowed
        super().__init__(f"{name} {reason}; got {short_repr(value)}; allowed: {allowed}")


def short_repr(value, limit: int = 60) -> str:
    """``repr(value)``, cut in the middle when longer than ``limit`` (a 400-digit integer stays one line)."""
    try:
        r = repr(value)
    except ValueError:  # an int beyond Python's str-conversion digit limit
        return f"an integer of more than {sys.get_int_max_str_digits()} digits"
    return r if len(r) <= limit else f"{r[:limit // 2]}...{r[-10:]} ({len(r)} characters)"


def closest(value, choices) -> str:
    """``" (did you mean 'x'?)"`` for the closest string in ``choices``, or ``""``."""
    if not isinstance(value, str):
        return ""
    close = difflib.get_close_matches(value, [str(c) for c in choices], n=1, cutoff=0.6)
    return f" (did you mean {close[0]!r}?)" if close else ""


def _fmt(v: float) -> str:
    return str(int(v)) if float(v).is_integer() and abs(v) < 1e15 else repr(v)


def range_text(lo=None, hi=None, lo_open=False, hi_open=False) -> str:
    """``"[0, 1)"``-style text of an interval (``None``: unbounded)."""
    a = "-inf" if lo is None else _fmt(lo)
    b = "inf" if hi is None else _fmt(hi)
    return ("(" if lo_open or lo is None else "[") + f"{a}, {b}" + (")" if hi_open or hi is None else "]")


def check_choice(value, name: str, choices) -> object:
    """``value`` must be one of ``choices``; returns it."""
    choices = tuple(choices)
    if isinstance(value, (list, dict)) or value not in choices:
        raise ValueCheckError(name, value, "is not an allowed choice" + closest(value, choices),
                              "one of " + ", ".join(repr(c) for c in choices))
    return value


def check_number(value, name: str, *, integer: bool = False) -> float | int:
    """A finite real number (``bool`` refused), converted to ``float`` (or ``int`` with ``integer``)."""
    ok_types = (int, float, np.integer, np.floating)
    what = "integer" if integer else "number"
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, ok_types):
        raise ValueCheckError(name, value, f"must be {'an' if integer else 'a'} {what}", f"a finite {what}")
    if integer:
        if isinstance(value, (float, np.floating)):
            if not float(value).is_integer():
                raise ValueCheckError(name, value, "must be an integer", "an integer")
        return int(value)
    try:
        v = float(value)
    except OverflowError:  # an integer beyond the float range
        v = math.inf
    if not math.isfinite(v):
        raise ValueCheckError(name, value, "must be finite", "a finite number")
    return v


def check_in_range(value, name: str, lo=None, hi=None, *, lo_open: bool = False, hi_open: bool = False,
                   integer: bool = False) -> float | int:
    """A number in the interval from ``lo`` to ``hi`` (``None``: unbounded); returns it converted."""
    v = check_number(value, name, integer=integer)
    allowed = ("integer in " if integer else "") + range_text(lo, hi, lo_open, hi_open)
    if lo is not None and (v < lo or (lo_open and v == lo)):
        raise ValueCheckError(name, value, "is below the allowed range", allowed)
    if hi is not None and (v > hi or (hi_open and v == hi)):
        raise ValueCheckError(name, value, "is above the allowed range", allowed)
    return v


def _first_bad(arr: np.ndarray, bad: np.ndarray):
    return np.ravel(arr)[np.flatnonzero(bad)[0]]


def check_finite(arr, name: str) -> None:
    """Every entry of ``arr`` finite (no NaN, no inf)."""
    arr = np.asarray(arr, dtype=float)
    bad = ~np.isfinite(arr)
    if bad.any():
        raise ValueCheckError(name, _first_bad(arr, bad), "must be finite", "finite numbers")


def check_positive(arr, name: str, *, allow_zero: bool = False) -> None:
    """Every entry of ``arr`` finite and > 0 (>= 0 with ``allow_zero``)."""
    arr = np.asarray(arr, dtype=float)
    check_finite(arr, name)
    bad = arr < 0 if allow_zero else arr <= 0
    if bad.any():
        raise ValueCheckError(name, _first_bad(arr, bad), "must be in " + ("[0, inf)" if allow_zero else "(0, inf)"),
                              "[0, inf)" if allow_zero else "(0, inf)")


def check_ratios(r1, r2, names: tuple[str, str]) -> None:
    """Box ratios must satisfy 0 < r1 <= r2 <= 1."""
    r1 = np.asarray(r1, dtype=float)
    r2 = np.asarray(r2, dtype=float)
    for arr, name in ((r1, names[0]), (r2, names[1])):
        check_finite(arr, name)
        bad = (arr <= 0) | (arr > 1)
        if bad.any():
            raise ValueCheckError(name, _first_bad(arr, bad), "must be in (0, 1]", "(0, 1]")
    bad = np.broadcast_to(r1 > r2, np.broadcast_shapes(r1.shape, r2.shape))
    if bad.any():
        i = np.flatnonzero(bad)[0]
        v1 = np.ravel(np.broadcast_to(r1, bad.shape))[i]
        v2 = np.ravel(np.broadcast_to(r2, bad.shape))[i]
        raise ValueCheckError(f"{names[0]} <= {names[1]}", (float(v1), float(v2)),
                              "is required (box ratios u1/u3 <= u2/u3)", f"{names[0]} <= {names[1]}")


def check_box(y, name: str) -> tuple[float, float, float]:
    """A pebble given as (y1, y2, y3): 0 < y1 <= y2 <= 1 and y3 > 0 mm."""
    allowed = "(y1, y2, y3) with 0 < y1 <= y2 <= 1, y3 > 0"
    if isinstance(y, (str, bytes)):
        raise ValueCheckError(name, y, "must be a sequence (y1, y2, y3)", allowed)
    try:
        vals = tuple(float(v) for v in y)
    except (TypeError, ValueError):
        raise ValueCheckError(name, y, "must be a sequence of numbers (y1, y2, y3)", allowed) from None
    if len(vals) != 3:
        raise ValueCheckError(name, y, f"must have 3 entries (y1, y2, y3), not {len(vals)}", allowed)
    check_ratios(vals[0], vals[1], (f"{name}[0] (y1)", f"{name}[1] (y2)"))
    check_positive(vals[2], f"{name}[2] (y3, mm)")
    return vals


def check_zingg_point(p, name: str) -> tuple[float, float]:
    """A point ``(y1, y2)`` of the open Zingg triangle: 0 < y1 < y2 < 1."""
    allowed = "[y1, y2] with 0 < y1 < y2 < 1"
    if not (isinstance(p, (list, tuple, np.ndarray)) and len(p) == 2):
        raise ValueCheckError(name, p, "must be a list of two numbers", allowed)
    y1, y2 = (check_number(v, f"{name}[{i}]") for i, v in enumerate(p))
    if not 0.0 < y1 < y2 < 1.0:
        raise ValueCheckError(name, p, "must lie in the open Zingg triangle", allowed)
    return y1, y2
