"""Fitted parameters: ``KEY=LO:HI`` specifications and their scaled coordinates."""
from __future__ import annotations

import copy
from dataclasses import dataclass

import numpy as np

from beachsim.beach.processes import PROCESSES
from beachsim.beach.schema import SCHEMA, build_schema
from beachsim.config.keys import Key


class CalibrationError(ValueError):
    """Invalid calibration input (a fit specification, observations that do not fit the scene)."""


#: ranges with lo > 0 spanning at least this factor are searched in log scale
LOG_RATIO = 4.0


@dataclass(frozen=True)
class Parameter:
    """A scene key fitted within ``[lo, hi]`` (its units are the key's).

    The search runs on a scaled coordinate ``s`` in [0, 1]: linear in the
    value, or linear in its logarithm when ``lo > 0`` and ``hi / lo >=``
    :data:`LOG_RATIO` (rates and coefficients known to an order of magnitude;
    the misfit is then closer to a quadratic in ``s``).

    Attributes
    ----------
    key : str
        ``section.key``.
    lo, hi : float
        The search range.
    unit : str
        The key's unit (default: the shipped schema's; ``""`` for a key it
        does not know, e.g. a user process's not given through :func:`parse_parameter`).
    """

    key: str
    lo: float
    hi: float
    unit: str | None = None

    def __post_init__(self):
        if self.unit is None:
            try:
                unit = _key(self.key).unit
            except CalibrationError:
                unit = ""
            object.__setattr__(self, "unit", unit)

    @property
    def log(self) -> bool:
        """True when the scaled coordinate is logarithmic."""
        return self.lo > 0 and self.hi / self.lo >= LOG_RATIO

    def value(self, s: float) -> float:
        """The key's value at the scaled coordinate ``s`` in [0, 1]."""
        if self.log:
            return float(np.exp(np.log(self.lo) + float(s) * np.log(self.hi / self.lo)))
        return self.lo + float(s) * (self.hi - self.lo)

    def scaled(self, v: float) -> float:
        """The scaled coordinate of the value ``v``."""
        if self.log:
            return float(np.log(float(v) / self.lo) / np.log(self.hi / self.lo))
        return (float(v) - self.lo) / (self.hi - self.lo)

    def slope(self, s: float) -> float:
        """``d value / d s`` at ``s`` (converts scaled standard errors to the key's units)."""
        return self.value(s) * np.log(self.hi / self.lo) if self.log else self.hi - self.lo


def _schema(processes: dict | None) -> dict:
    return build_schema({**PROCESSES, **processes}) if processes else SCHEMA


def _key(dotted: str, processes: dict | None = None) -> Key:
    sec, _, name = dotted.partition(".")
    decl = _schema(processes).get(sec)
    if not isinstance(decl, dict) or not isinstance(decl.get(name), Key):
        raise CalibrationError(f"--fit {dotted!r}: not a key of the beach scene schema (section.key, e.g. "
                               f"transport.restoring_rate)")
    return decl[name]


def parse_parameter(spec: str, processes: dict | None = None) -> Parameter:
    """``"transport.restoring_rate=1:20"`` -> :class:`Parameter`; the range must be inside the key's allowed one.

    Parameters
    ----------
    spec : str
        ``KEY=LO:HI``.
    processes : dict, optional
        User process classes (name -> class) whose sections' keys may be fitted too.

    Raises
    ------
    CalibrationError
        Naming the specification, the problem and what is allowed.
    """
    if "=" not in spec or ":" not in spec.partition("=")[2]:
        raise CalibrationError(f"--fit {spec!r}: expected KEY=LO:HI, e.g. transport.restoring_rate=1:20")
    key, _, rng = spec.partition("=")
    key = key.strip()
    k = _key(key, processes)
    if k.type != "float":
        raise CalibrationError(f"--fit {spec!r}: {key} is a {k.type} key; only float keys can be fitted")
    a, _, b = rng.partition(":")
    try:
        lo, hi = float(a), float(b)
    except ValueError:
        raise CalibrationError(f"--fit {spec!r}: LO and HI must be numbers; got {a!r}, {b!r}") from None
    if not (np.isfinite(lo) and np.isfinite(hi) and lo < hi):
        raise CalibrationError(f"--fit {spec!r}: need finite LO < HI; got {lo!r}, {hi!r}")
    for v in (lo, hi):
        k.check(v, key, f"--fit {spec!r}")
    return Parameter(key, lo, hi, k.unit)


def check_parameters(params, processes: dict | None = None) -> list[Parameter]:
    """A non-empty list of distinct parameters (strings are parsed, with the keys of ``processes`` too)."""
    out = [parse_parameter(p, processes) if isinstance(p, str) else p for p in params]
    if not out:
        raise CalibrationError("nothing to fit: give at least one --fit KEY=LO:HI")
    keys = [p.key for p in out]
    if len(set(keys)) != len(keys):
        raise CalibrationError(f"--fit: a key is given twice in {keys}")
    return out


def with_values(config: dict, values: dict) -> dict:
    """A deep copy of a scene ``config`` with ``{"section.key": value}`` set."""
    out = copy.deepcopy(config)
    for dotted, v in values.items():
        sec, _, name = dotted.partition(".")
        out.setdefault(sec, {})[name] = float(v)
    return out
