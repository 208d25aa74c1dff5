"""The one declarative configuration schema of the beach model.

A scene is a nested dict (read from TOML by the scenarios layer, or written
in Python) whose sections and keys are declared here, each with its type,
default, unit, allowed range or choices and a one-line description.
:func:`validate_config` checks a scene against it and returns a new dict with
every default filled in; :func:`schema_markdown` renders the same
declarations as Markdown tables, so the documentation and the error messages
come from one place.

Units: lengths of the domain in m, pebble lengths (``length = 2 u3``, the
longest axis) in mm, time in the model time unit (the unit in which the
Eikonal abrasion speed is 1 mm per unit when ``abrasion.rate = 1``).
"""
from __future__ import annotations

import copy
import difflib
import math
from dataclasses import dataclass
from typing import Any

__all__ = ["ConfigError", "Key", "SCHEMA", "PROCESS_NAMES", "DIAGNOSTICS", "validate_config",
           "default_config", "schema_markdown"]

#: names a scene may list in ``processes`` (the built-in process classes)
PROCESS_NAMES = ("transport", "abrasion", "friction", "supply", "export")

#: diagnostics a scene may ask for in ``output.diagnostics``
DIAGNOSTICS = ("count", "volume", "sand_volume", "mean_length", "mean_y1", "mean_y2",
               "size_distribution", "shape_distribution", "zingg_fractions")

_REQUIRED = object()


class ConfigError(ValueError):
    """An invalid scene configuration; the message names source, dotted key, value and allowed range."""

    def __init__(self, source: str, key: str, message: str):
        self.source, self.key = source, key
        super().__init__(f"{source}: {key}: {message}" if key else f"{source}: {message}")


@dataclass(frozen=True)
class Key:
    """Declaration of one configuration key.

    ``type`` is one of ``"int"``, ``"float"``, ``"str"``, ``"str_list"``,
    ``"float_list"``; ``nullable`` keys accept ``None`` (meaning: derived from
    other keys, see the description).
    """

    type: str
    default: Any
    unit: str
    doc: str
    lo: float | None = None
    hi: float | None = None
    lo_open: bool = False
    hi_open: bool = False
    choices: tuple | None = None
    nullable: bool = False
    length: int | None = None  # exact length of a list, if fixed

    def allowed(self, choices: tuple | None = None) -> str:
        """Human-readable allowed range or choices (``choices`` overrides the declared ones)."""
        choices = self.choices if choices is None else tuple(choices)
        if choices is not None:
            what = "each of " if self.type.endswith("_list") else "one of "
            return what + ", ".join(repr(c) for c in choices)
        lo = "-inf" if self.lo is None else _fmt(self.lo)
        hi = "inf" if self.hi is None else _fmt(self.hi)
        br = ("(" if self.lo_open or self.lo is None else "[") + f"{lo}, {hi}" + (
            ")" if self.hi_open or self.hi is None else "]")
        if self.type == "str":
            return "any string"
        if self.type.endswith("_list"):
            n = f"{self.length} " if self.length else ""
            return f"list of {n}numbers in {br}"
        return f"integer in {br}" if self.type == "int" else br


def _fmt(v: float) -> str:
    return str(int(v)) if float(v).is_integer() and abs(v) < 1e15 else repr(v)


def _population(count, length, log_sd, lo_len, hi_len, y1, y2, sd, what):
    """Keys describing a population of pebbles (declared once, used by ``initial`` and ``supply``)."""
    keys = {
        "length_distribution": Key("str", "lognormal", "-", f"distribution of {what} lengths 2 u3",
                                   choices=("lognormal", "loguniform", "fixed")),
        "length": Key("float", length, "mm", "median length (lognormal) or the length (fixed)",
                      lo=0.0, lo_open=True),
        "log_sd": Key("float", log_sd, "1", "standard deviation of ln(length) (lognormal)", lo=0.0, hi=5.0),
        "min_length": Key("float", lo_len, "mm", "smallest length (loguniform)", lo=0.0, lo_open=True),
        "max_length": Key("float", hi_len, "mm", "largest length (loguniform)", lo=0.0, lo_open=True),
        "shape_distribution": Key("str", "normal", "-",
                                  "distribution of box ratios (y1, y2): fixed, normal (truncated to the "
                                  "Zingg triangle), triangle (uniform over y1 <= y2 <= 1)",
                                  choices=("fixed", "normal", "triangle")),
        "y1": Key("float", y1, "1", "mean (normal) or value (fixed) of y1 = u1/u3", lo=0.0, hi=1.0,
                  lo_open=True),
        "y2": Key("float", y2, "1", "mean (normal) or value (fixed) of y2 = u2/u3", lo=0.0, hi=1.0,
                  lo_open=True),
        "shape_sd": Key("float", sd, "1", "standard deviation of y1 and y2 (normal)", lo=0.0, hi=1.0),
        "x_min": Key("float", 0.0, "m", f"{what} positions are uniform on [x_min, x_max]", lo=0.0),
        "x_max": Key("float", None, "m", f"upper end of the {what} positions (None: see section doc)",
                     lo=0.0, nullable=True),
    }
    if count is not None:
        keys = {"count": Key("int", count, "1", "number of pebbles at t = 0", lo=0, hi=10**9), **keys}
    return keys


#: section -> key -> Key; top-level scalars are Keys directly in the dict
SCHEMA: dict[str, Any] = {
    "title": Key("str", "beachsim scene", "-", "title of the run (netCDF global attribute)"),
    "seed": Key("int", 0, "1", "root seed of numpy's SeedSequence; same seed, same output", lo=0,
                hi=2**63 - 1),
    "accuracy": Key("str", None, "-", "numerical accuracy level (docs/accuracy.md): sets time.dt, "
                    "time.splitting, abrasion.scheme and abrasion.max_rel_change unless the scene sets "
                    "them itself (None: the defaults below)", choices=("fast", "balanced", "reference"),
                    nullable=True),
    "threads": Key("int", 1, "1", "numba threads used by the parallel kernels (output does not depend on it)",
                   lo=1, hi=256),
    "processes": Key("str_list", ["transport", "abrasion"], "-",
                     "the processes this scene runs (only these run; order is fixed by the driver)",
                     choices=PROCESS_NAMES),
    "domain": {
        "length": Key("float", 30.0, "m", "cross-shore length L; x = 0 seaward edge, x = L berm crest",
                      lo=1e-6),
        "n_cells": Key("int", 30, "1", "number of cells of equal width", lo=1, hi=10**6),
        "origin_lon": Key("float", None, "degrees_east", "longitude of x = 0 (None: no lon/lat output)",
                          lo=-180.0, hi=180.0, nullable=True),
        "origin_lat": Key("float", None, "degrees_north", "latitude of x = 0", lo=-90.0, hi=90.0,
                          nullable=True),
        "bearing": Key("float", None, "degree", "compass bearing of the +x direction (seaward edge to berm)",
                       lo=0.0, hi=360.0, hi_open=True, nullable=True),
    },
    "initial": _population(10000, 40.0, 0.5, 10.0, 100.0, 0.6, 0.8, 0.05, "initial"),
    "transport": {
        "law": Key("str", "null_point", "-", "drift law: null_point (each size has its own equilibrium "
                   "position) or uniform_drift (drift speed by size, constant in x)",
                   choices=("null_point", "uniform_drift")),
        "diffusivity": Key("float", 0.5, "m^2 per time unit", "random-walk diffusivity D", lo=0.0),
        "restoring_rate": Key("float", 5.0, "1 per time unit", "null_point: rate k of the drift "
                              "k (x_eq(length) - x) towards the null point", lo=0.0),
        "fine_length": Key("float", 2.0, "mm", "null_point: length whose null point is x = 0",
                           lo=0.0, lo_open=True),
        "coarse_length": Key("float", 128.0, "mm", "null_point: length whose null point is x = L",
                             lo=0.0, lo_open=True),
        "drift_speed": Key("float", 1.0, "m per time unit", "uniform_drift: speed a in a ln(length / "
                           "pivot_length) (coarse up-beach, fine seaward)", lo=0.0),
        "pivot_length": Key("float", 40.0, "mm", "uniform_drift: length with zero drift",
                            lo=0.0, lo_open=True),
        "shape_drift": Key("float", 0.0, "m per time unit", "extra up-beach drift per unit flatness "
                           "y2 - y1 (discs further up-beach, Bluck's shape zones)", lo=0.0),
    },
    "abrasion": {
        "rate": Key("float", 1.0, "1", "box-equation time advanced per model time unit (abrasion speed "
                    "relative to transport)", lo=0.0, lo_open=True),
        "scheme": Key("str", "euler", "-", "pair integrator of beachsim.unified (euler: the paper's recursion)",
                      choices=("euler", "rk4")),
        "max_rel_change": Key("float", 0.05, "1", "largest relative change of a half-axis per sub-step",
                              lo=0.0, hi=0.5, lo_open=True),
        "max_substeps": Key("int", 1000, "1", "sub-steps allowed per pair and step before failing",
                            lo=1, hi=10**7),
        "sand_threshold": Key("float", 1.0, "mm", "a pebble whose smallest half-axis falls below this is sand "
                              "(1 mm: the 2 mm sand/granule boundary)", lo=0.0, lo_open=True),
    },
    "friction": {
        "law": Key("str", "friction10", "-", "friction law (box limit) of beachsim.friction",
                   choices=("friction10", "friction_multi")),
        "nu_s": Key("float", None, "mm per time unit", "sliding coefficient (None: from fixed_point)",
                    lo=0.0, nullable=True),
        "nu_r": Key("float", None, "mm per time unit", "rolling coefficient (None: from fixed_point)",
                    lo=0.0, nullable=True),
        "fixed_point": Key("float_list", [0.5, 0.8], "1", "(y1, y2) of the self-dual fixed point; used "
                           "when nu_s and nu_r are None (beachsim.flows.critical_friction)",
                           lo=0.0, hi=1.0, lo_open=True, hi_open=True, length=2),
    },
    "supply": {
        "rate": Key("float", 100.0, "pebbles per time unit", "mean rate of new pebbles (Poisson)", lo=0.0),
        **_population(None, 60.0, 0.4, 20.0, 120.0, 0.6, 0.8, 0.1, "supplied"),
    },
    "export": {
        "boundary": Key("str", "offshore", "-", "the absorbing boundary (x = 0); pebbles crossing it leave",
                        choices=("offshore",)),
    },
    "time": {
        "dt": Key("float", 0.01, "time unit", "time step of the splitting", lo=0.0, lo_open=True),
        "t_end": Key("float", 2.0, "time unit", "end time (rounded up to a whole number of steps)", lo=0.0,
                     lo_open=True),
        "splitting": Key("str", "strang", "-", "operator splitting of transport and abrasion",
                         choices=("lie", "strang")),
        "output_every": Key("int", 10, "steps", "steps between output times (t = 0 and t_end always)",
                            lo=1, hi=10**9),
    },
    "output": {
        "diagnostics": Key("str_list", list(DIAGNOSTICS), "-", "per-cell diagnostics to write (domain "
                           "totals are always written)", choices=DIAGNOSTICS),
        "length_bins": Key("int", 16, "1", "number of log-spaced length bins", lo=1, hi=1000),
        "length_min": Key("float", 2.0, "mm", "lower edge of the first length bin (smaller: first bin)",
                          lo=0.0, lo_open=True),
        "length_max": Key("float", 512.0, "mm", "upper edge of the last length bin (larger: last bin)",
                          lo=0.0, lo_open=True),
        "shape_bins": Key("int", 10, "1", "bins of y1 and of y2 on (0, 1]", lo=1, hi=200),
        "snapshot_times": Key("float_list", [], "time unit", "times of per-pebble snapshots (off if empty)",
                              lo=0.0),
        "complevel": Key("int", 4, "1", "zlib compression level of the netCDF variables", lo=0, hi=9),
    },
}

_SECTION_DOCS = {
    "domain": "The cross-shore transect.",
    "initial": "The pebbles at t = 0 (x_max None: the domain length). Lengths below twice the sand "
               "threshold over y1 are redrawn (the distributions are truncated at the sand threshold).",
    "transport": "Size-selective drift plus a random walk (process `transport`).",
    "abrasion": "In-cell pairwise abrasion through the unified box flow (process `abrasion`).",
    "friction": "The friction law added to the collisional flow F^u (process `friction`).",
    "supply": "New pebbles entering the domain (process `supply`; x_max None: the seaward cell).",
    "export": "Absorbing offshore boundary (process `export`; without it x = 0 reflects).",
    "time": "Time stepping.",
    "output": "What is written.",
}


def _flat_keys(schema=SCHEMA, prefix=""):
    for name, v in schema.items():
        if isinstance(v, Key):
            yield prefix + name, v
        else:
            yield from _flat_keys(v, prefix + name + ".")


_ALL_KEYS = dict(_flat_keys())


def default_config() -> dict:
    """A deep copy of the full default scene."""
    def walk(s):
        return {k: (copy.deepcopy(v.default) if isinstance(v, Key) else walk(v)) for k, v in s.items()}
    return walk(SCHEMA)


def _suggest(dotted: str) -> str:
    keys = list(_ALL_KEYS) + [k for k, v in SCHEMA.items() if isinstance(v, dict)]
    close = difflib.get_close_matches(dotted, keys, n=1, cutoff=0.6)
    if not close:  # a right key in the wrong section
        leaf = dotted.rsplit(".", 1)[-1]
        by_leaf = {k.rsplit(".", 1)[-1]: k for k in keys}
        near = difflib.get_close_matches(leaf, list(by_leaf), n=1, cutoff=0.75)
        close = [by_leaf[near[0]]] if near else []
    return f"; did you mean {close[0]!r}?" if close else ""


def _check_value(key: Key, value, dotted: str, source: str, choices=None):
    def fail(msg):
        unit = "" if key.unit in ("-", "1") else f" ({key.unit})"
        raise ConfigError(source, dotted, f"{msg}; got {value!r}; allowed: {key.allowed(choices)}{unit}")

    if value is None:
        if key.nullable:
            return None
        fail("must not be None")
    t = key.type
    if t == "str":
        if not isinstance(value, str):
            fail("must be a string")
        allowed = choices or key.choices
        if allowed is not None and value not in allowed:
            close = difflib.get_close_matches(value, list(allowed), n=1, cutoff=0.6)
            fail("is not an allowed choice" + (f" (did you mean {close[0]!r}?)" if close else ""))
        return value
    if t.endswith("_list"):
        if not isinstance(value, (list, tuple)):
            fail("must be a list")
        if key.length is not None and len(value) != key.length:
            fail(f"must have {key.length} entries")
        item = Key(t[:-5], None, key.unit, key.doc, key.lo, key.hi, key.lo_open, key.hi_open,
                   choices or key.choices)
        out = []
        for i, v in enumerate(value):
            try:
                out.append(_check_value(item, v, f"{dotted}[{i}]", source, choices))
            except ConfigError:
                close = difflib.get_close_matches(v, list(choices or key.choices or ()), n=1, cutoff=0.6) \
                    if isinstance(v, str) else []
                fail(f"entry {i} ({v!r}) is not allowed" + (f" (did you mean {close[0]!r}?)" if close else ""))
        if t == "str_list" and len(set(out)) != len(out):
            fail("must not repeat an entry")
        return out
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        fail("must be an integer" if t == "int" else "must be a number")
    if t == "int":
        if isinstance(value, float):
            if not value.is_integer():
                fail("must be an integer")
            value = int(value)
    else:
        value = float(value)
        if not math.isfinite(value):
            fail("must be finite")
    if key.lo is not None and (value < key.lo or (key.lo_open and value == key.lo)):
        fail("is below the allowed range")
    if key.hi is not None and (value > key.hi or (key.hi_open and value == key.hi)):
        fail("is above the allowed range")
    return value


def validate_config(cfg: dict, source: str = "<config>", *, extra_processes: tuple[str, ...] = ()) -> dict:
    """Check a scene against :data:`SCHEMA` and return a new dict with every default filled.

    Parameters
    ----------
    cfg : dict
        Nested scene configuration (sections of keys, see :func:`schema_markdown`).
        Missing keys and sections take their defaults.
    source : str
        Where the configuration came from (a file name); starts every error message.
    extra_processes : tuple of str
        Names of user processes (``Beach(..., processes=...)``) also allowed in ``processes``.

    Returns
    -------
    dict
        The validated configuration: every section and key present, values
        converted to ``int``/``float``/``list``.

    Raises
    ------
    ConfigError
        Naming the source, the dotted key, the value and the allowed range;
        for an unknown key, the closest valid key.
    """
    if not isinstance(cfg, dict):
        raise ConfigError(source, "", f"a scene must be a dict of sections; got {type(cfg).__name__}")
    names = PROCESS_NAMES + tuple(extra_processes)
    if cfg.get("accuracy") is not None:
        # the level fills the numerical keys the scene does not set itself (explicit keys win),
        # before the defaults are filled so that a written key is told apart from a default
        from beachsim.accuracy import apply_to_scene

        _check_value(SCHEMA["accuracy"], cfg["accuracy"], "accuracy", source)
        try:
            cfg = apply_to_scene(cfg)
        except ConfigError:
            raise
        except ValueError as e:
            raise ConfigError(source, "accuracy", str(e)) from None
    out = default_config()

    def walk(given, schema, target, prefix):
        for name, value in given.items():
            dotted = prefix + str(name)
            if name not in schema:
                raise ConfigError(source, dotted, f"unknown key{_suggest(dotted)}")
            decl = schema[name]
            if isinstance(decl, Key):
                target[name] = _check_value(decl, value, dotted, source,
                                            names if dotted == "processes" else None)
            else:
                if not isinstance(value, dict):
                    raise ConfigError(source, dotted, f"must be a section (a table of keys); got {value!r}")
                walk(value, decl, target[name], dotted + ".")

    walk(cfg, SCHEMA, out, "")
    _check_relations(out, source)
    return out


def _check_relations(c: dict, source: str) -> None:
    """Constraints between keys (each names the keys involved)."""
    procs = c["processes"]
    L = c["domain"]["length"]
    for needs, need in (("friction", "abrasion"), ("export", "transport")):
        if needs in procs and need not in procs:
            raise ConfigError(source, "processes", f"{needs!r} requires {need!r}; got {procs!r}")
    for sec in ("initial", "supply"):
        p = c[sec]
        # default upper ends: the domain length (initial), the seaward cell (supply)
        xmax = p["x_max"] if p["x_max"] is not None else (L if sec == "initial" else L / c["domain"]["n_cells"])
        if not p["x_min"] < xmax <= L:
            raise ConfigError(source, f"{sec}.x_max", f"need {sec}.x_min < {sec}.x_max <= domain.length = {L}; "
                              f"got x_min={p['x_min']!r}, x_max={p['x_max']!r}")
        if p["length_distribution"] == "loguniform" and not p["min_length"] < p["max_length"]:
            raise ConfigError(source, f"{sec}.max_length", f"must exceed {sec}.min_length = "
                              f"{p['min_length']!r}; got {p['max_length']!r}")
        if p["shape_distribution"] != "triangle" and p["y1"] > p["y2"]:
            raise ConfigError(source, f"{sec}.y1", f"must be <= {sec}.y2 = {p['y2']!r} (box ratios u1/u3 <= "
                              f"u2/u3); got {p['y1']!r}")
        thr = c["abrasion"]["sand_threshold"]
        if p["length_distribution"] == "fixed" and p["shape_distribution"] == "fixed" \
                and p["length"] / 2 * p["y1"] < thr:
            raise ConfigError(source, f"{sec}.length", f"gives a smallest half-axis length/2 * y1 = "
                              f"{p['length'] / 2 * p['y1']!r} mm below abrasion.sand_threshold = {thr!r}")
    t = c["transport"]
    if not t["fine_length"] < t["coarse_length"]:
        raise ConfigError(source, "transport.coarse_length", f"must exceed transport.fine_length = "
                          f"{t['fine_length']!r}; got {t['coarse_length']!r}")
    dt = c["time"]["dt"]
    if "transport" in procs and t["law"] == "null_point":
        if t["restoring_rate"] * dt >= 1.0:
            raise ConfigError(source, "time.dt", f"restoring_rate * dt must be < 1 (an explicit step would "
                              f"overshoot the null point); got dt={dt!r} with transport.restoring_rate="
                              f"{t['restoring_rate']!r}")
    f = c["friction"]
    if (f["nu_s"] is None) != (f["nu_r"] is None):
        raise ConfigError(source, "friction.nu_s", f"give both nu_s and nu_r, or neither (then fixed_point "
                          f"is used); got nu_s={f['nu_s']!r}, nu_r={f['nu_r']!r}")
    y1, y2 = f["fixed_point"]
    if f["nu_s"] is None and not y1 < y2:
        raise ConfigError(source, "friction.fixed_point", f"needs y1 < y2 (open Zingg triangle); got {[y1, y2]!r}")
    o = c["output"]
    if not o["length_min"] < o["length_max"]:
        raise ConfigError(source, "output.length_max", f"must exceed output.length_min = {o['length_min']!r}; "
                          f"got {o['length_max']!r}")
    d = c["domain"]
    geo = [d["origin_lon"], d["origin_lat"], d["bearing"]]
    if any(v is None for v in geo) and any(v is not None for v in geo):
        raise ConfigError(source, "domain.origin_lon", f"give origin_lon, origin_lat and bearing together, or "
                          f"none; got {geo!r}")
    if c["time"]["t_end"] < dt:
        raise ConfigError(source, "time.t_end", f"must be >= time.dt = {dt!r}; got {c['time']['t_end']!r}")


def schema_markdown(heading_level: int = 3) -> str:
    """Render :data:`SCHEMA` as Markdown: one table per section (top-level keys first).

    Columns: key, type, default, unit, allowed, description.
    """
    head = "#" * heading_level

    def table(items, prefix):
        rows = ["| key | type | default | unit | allowed | description |", "|---|---|---|---|---|---|"]
        for name, k in items:
            default = "(derived)" if k.default is None else repr(k.default)
            rows.append(f"| `{prefix}{name}` | {k.type} | {default} | {k.unit} | {k.allowed()} | {k.doc} |")
        return "\n".join(rows)

    top = [(n, v) for n, v in SCHEMA.items() if isinstance(v, Key)]
    parts = [f"{head} Top level\n\n" + table(top, "")]
    for name, sec in SCHEMA.items():
        if isinstance(sec, dict):
            parts.append(f"{head} [{name}]\n\n{_SECTION_DOCS.get(name, '')}\n\n" + table(sec.items(), f"{name}."))
    return "\n\n".join(parts) + "\n"
