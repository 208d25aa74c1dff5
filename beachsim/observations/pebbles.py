"""Measured pebbles as a CSV file: reading, validation, writing.

Format (one pebble a row, a header row first, comma separated, ``#`` lines
are comments)::

    long_mm,intermediate_mm,short_mm,x_m,time,lithology
    62.0,41.5,20.1,12.5,0,flint

* the three axes (full caliper lengths, mm), with the column names
  ``long_mm, intermediate_mm, short_mm`` or ``long, intermediate, short`` or
  the geologists' ``a, b, c`` (with or without ``_mm``); they must satisfy
  ``long >= intermediate >= short > 0``;
* optional ``x_m`` (or ``x``): station position across the beach, m
  (x = 0 the seaward edge, as in the scenes);
* optional ``time`` (any number: model time for simulated samples, or the
  campaign's own clock), and ``lithology`` (free text).

In the model's terms a pebble's half-axes are ``u = axis / 2`` and its box
ratios ``y1 = short / long`` and ``y2 = intermediate / long``.
"""
from __future__ import annotations

import csv
import math
import os
from dataclasses import dataclass, field

import numpy as np

from beachsim.config.input_files import InputFileError, read_input_text

#: accepted names of the three axis columns (lower case), in the order long, intermediate, short
AXIS_COLUMNS = (("long_mm", "long", "a_mm", "a"), ("intermediate_mm", "intermediate", "b_mm", "b"),
                ("short_mm", "short", "c_mm", "c"))
_X_COLUMNS = ("x_m", "x")
_WRITE_HEADER = ("long_mm", "intermediate_mm", "short_mm", "x_m", "time", "lithology")


class ObservationError(ValueError):
    """Invalid field data; the message names the file, the row or key, the value and what is allowed."""


@dataclass
class PebbleSample:
    """Measured (or simulated) pebbles.

    Attributes
    ----------
    long, intermediate, short : (n,) float arrays
        The three axes, mm, ``long >= intermediate >= short > 0``.
    x : (n,) float array
        Station position, m (NaN where not recorded).
    time : (n,) float array
        Sampling time (NaN where not recorded).
    lithology : list of str
        Lithology per pebble ("" where not recorded).
    source : str
        File name (or a description) used in messages.
    """

    long: np.ndarray
    intermediate: np.ndarray
    short: np.ndarray
    x: np.ndarray
    time: np.ndarray
    lithology: list = field(default_factory=list)
    source: str = "<sample>"

    def __len__(self) -> int:
        return int(self.long.size)

    @property
    def y1(self) -> np.ndarray:
        """Box ratio ``short / long`` (S/L)."""
        return self.short / self.long

    @property
    def y2(self) -> np.ndarray:
        """Box ratio ``intermediate / long`` (I/L)."""
        return self.intermediate / self.long

    @property
    def has_x(self) -> bool:
        """True when every pebble has a station position."""
        return bool(self.x.size) and bool(np.all(np.isfinite(self.x)))

    def stations(self) -> np.ndarray:
        """The distinct station positions (m, sorted); empty without positions."""
        return np.unique(self.x[np.isfinite(self.x)])

    def at_station(self, x: float) -> "PebbleSample":
        """The pebbles of the station at ``x`` (m)."""
        m = self.x == x
        return self.subset(m)

    def subset(self, mask) -> "PebbleSample":
        """The pebbles selected by a boolean mask or index array."""
        idx = np.arange(len(self))[mask]
        return PebbleSample(self.long[idx], self.intermediate[idx], self.short[idx], self.x[idx], self.time[idx],
                            [self.lithology[i] for i in idx], self.source)


def _column(header: list[str], names: tuple[str, ...], path: str, what: str, required: bool) -> int | None:
    lower = [h.strip().lower() for h in header]
    found = [i for i, h in enumerate(lower) if h in names]
    if len(found) > 1:
        raise ObservationError(f"{path}: header: more than one {what} column ({', '.join(header[i] for i in found)})")
    if not found:
        if required:
            # the header is not echoed: the file may be anything a scene or option names
            raise ObservationError(f"{path}: header: no {what} column; expected one of {', '.join(names)}")
        return None
    return found[0]


def _number(text: str, path: str, row: int, col: str, *, optional: bool) -> float:
    s = text.strip()
    if s == "" and optional:
        return math.nan
    try:
        v = float(s)
    except ValueError:
        raise ObservationError(f"{path}: row {row}: {col} is not a number") from None
    if not math.isfinite(v):
        raise ObservationError(f"{path}: row {row}: {col} is not allowed; allowed: a finite number")
    return v


def read_pebbles(path: str | os.PathLike) -> PebbleSample:
    """Read and validate a pebble CSV (format in the module docstring).

    Rows are numbered as the file's lines (the first line is row 1). The file is read by
    :mod:`beachsim.config.input_files` (a regular UTF-8 file within its size limit); messages name
    the file, the row and the column, never the file's text or values.

    Raises
    ------
    ObservationError
        Missing file, not a regular file, too large, not UTF-8 text, missing or repeated axis columns,
        a value that is not a
        finite number, non-positive axes, axes out of order, a negative ``x_m``,
        some rows with a station position and others without, or no pebbles.
    """
    path = os.fspath(path)
    try:
        text = read_input_text(path, "pebbles", "pebble file")
    except InputFileError as e:
        raise ObservationError(str(e)) from None
    lines = [(i, ln) for i, ln in enumerate(text.splitlines(), 1) if ln.strip() and not ln.lstrip().startswith("#")]
    if not lines:
        raise ObservationError(f"{path}: empty pebble file; expected a header row such as "
                               f"{','.join(_WRITE_HEADER)}")
    reader = csv.reader(ln for _, ln in lines)
    rows, numbers = [], []
    try:
        for r in reader:
            rows.append(r)
            numbers.append(lines[reader.line_num - 1][0])  # the file's line where the row ends
    except csv.Error:
        raise ObservationError(f"{path}: row {lines[min(reader.line_num, len(lines)) - 1][0]}: not a CSV "
                               "row") from None
    header = rows[0]
    cols = [_column(header, names, path, names[1] + " axis", True) for names in AXIS_COLUMNS]
    cx = _column(header, _X_COLUMNS, path, "station position", False)
    ct = _column(header, ("time",), path, "time", False)
    cl = _column(header, ("lithology",), path, "lithology", False)
    out = {k: [] for k in ("long", "intermediate", "short", "x", "time", "lithology")}
    for row, fields in zip(numbers[1:], rows[1:]):
        if len(fields) != len(header):
            raise ObservationError(f"{path}: row {row}: {len(fields)} fields, the header has {len(header)}")
        a, b, c = (_number(fields[k], path, row, header[k], optional=False) for k in cols)
        if not c > 0:
            raise ObservationError(f"{path}: row {row}: {header[cols[2]]} is not allowed; allowed: > 0 mm")
        if not a >= b >= c:
            raise ObservationError(f"{path}: row {row}: axes must satisfy long >= intermediate >= short "
                                   f"({header[cols[0]]} >= {header[cols[1]]} >= {header[cols[2]]})")
        x = _number(fields[cx], path, row, header[cx], optional=True) if cx is not None else math.nan
        if x < 0:
            raise ObservationError(f"{path}: row {row}: {header[cx]} is not allowed; allowed: >= 0 m "
                                   f"(x = 0 is the seaward edge)")
        out["long"].append(a)
        out["intermediate"].append(b)
        out["short"].append(c)
        out["x"].append(x)
        out["time"].append(_number(fields[ct], path, row, "time", optional=True) if ct is not None else math.nan)
        out["lithology"].append(fields[cl].strip() if cl is not None else "")
    if not out["long"]:
        raise ObservationError(f"{path}: no pebbles (only a header row)")
    x = np.array(out["x"])
    if np.isfinite(x).any() and not np.isfinite(x).all():
        first = numbers[1 + int(np.flatnonzero(~np.isfinite(x))[0])]
        raise ObservationError(f"{path}: row {first}: {header[cx]} is empty; give a station position for every "
                               f"pebble or for none")
    return PebbleSample(np.array(out["long"]), np.array(out["intermediate"]), np.array(out["short"]), x,
                        np.array(out["time"]), out["lithology"], path)


def _fmt(v: float) -> str:
    return "" if not math.isfinite(v) else f"{v:.6g}"


def write_pebbles(sample: PebbleSample, path: str | os.PathLike) -> None:
    """Write ``sample`` as a pebble CSV that :func:`read_pebbles` reads back (6 significant digits)."""
    with open(os.fspath(path), "w", newline="", encoding="utf-8") as f:
        w = csv.writer(f)
        w.writerow(_WRITE_HEADER)
        lith = sample.lithology or [""] * len(sample)
        for k in range(len(sample)):
            w.writerow([_fmt(sample.long[k]), _fmt(sample.intermediate[k]), _fmt(sample.short[k]),
                        _fmt(sample.x[k]), _fmt(sample.time[k]), lith[k]])
