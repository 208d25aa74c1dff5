"""The beach model's scene schema, assembled from the base keys and the processes' declarations.

A scene is a nested dict (read from TOML by :mod:`beachsim.scenes`, or
written in Python). Its top-level keys and the sections ``domain``,
``initial``, ``time`` and ``output`` belong to the model itself
(:data:`BASE_SCHEMA`); every other section is the ``parameters`` declaration
of a process (:class:`beachsim.beach.engine.process.Process`).
:func:`build_schema` puts them together for a set of process classes (the
shipped ones and a user's), :func:`validate_config` checks a scene against
it and fills every default, and :func:`schema_markdown` renders it, so the
documentation and the error messages come from the same declarations.

Units: lengths of the domain in m, pebble lengths (``length = 2 u3``, the
longest axis) in mm, time in the model time unit (the unit in which the
Eikonal abrasion speed is 1 mm per unit when ``abrasion.rate = 1``).
"""
from __future__ import annotations

import math
import warnings

from typing import Any

from beachsim.beach.engine import timescale
from beachsim.beach.engine.budget import MAX_STEPS
from beachsim.beach.declarations import SCENE_OUTPUTS
from beachsim.beach.engine.diagnostics import diagnostic_names
from beachsim.beach.engine.process import Process, check_declarations, check_relations
from beachsim.beach.engine.tables import output_table_markdown, process_table_markdown, variables_table_markdown
from beachsim.beach.population import check_population, population_keys
from beachsim.beach.processes import PROCESSES
from beachsim.config.accuracy import DEFAULT_LEVEL, LEVEL_NAMES, LEVELS, apply_level
from beachsim.config.values import ConfigWarning, check_choice
from beachsim.config.keys import ConfigError, Key, convert_quantities, defaults, keys_table_markdown, validate_sections

__all__ = ["ConfigError", "Key", "BASE_SCHEMA", "SCHEMA", "PROCESS_NAMES", "DIAGNOSTICS", "build_schema",
           "validate_config", "default_config", "schema_markdown", "beach_time_step"]

#: names a scene may list in ``processes`` (the shipped process classes)
PROCESS_NAMES = tuple(PROCESSES)
#: the diagnostics ``output.diagnostics`` may list with the shipped processes (the engine's, then theirs)
DIAGNOSTICS = diagnostic_names(PROCESSES.values(), outputs=SCENE_OUTPUTS)

#: the model's own keys (section -> key -> Key; top-level Keys directly); process sections are added
BASE_SCHEMA: dict[str, Any] = {
    "title": Key("str", "beachsim scene", "-", "title of the run (netCDF global attribute)"),
    "seed": Key("int", 0, "1", "root seed of numpy's SeedSequence; same seed, same output", lo=0,
                hi=2**63 - 1),
    "accuracy": Key("str", None, "-", "numerical accuracy level (docs/accuracy.md): sets time.dt, "
                    "time.splitting, abrasion.scheme and abrasion.max_rel_change unless the scene sets "
                    "them itself (None: the defaults below)", choices=LEVEL_NAMES,
                    nullable=True),
    "threads": Key("int", 1, "1", "numba threads used by the parallel kernels (output does not depend on it)",
                   lo=1, hi=256),
    "step_path": Key("str", "auto", "-", "how a step is run: fused (the second transport half-step inside the "
                     "pairing pass, up to about 1.2x faster; the shipped transport, abrasion, friction and "
                     "longshore_transport only), general "
                     "(the processes one after the other; any scene), or auto (fused whenever the scene allows it). "
                     "The two draw the walk's noise in different orders: same distribution, not the same numbers "
                     "(docs/performance.md)", choices=("auto", "general", "fused")),
    "processes": Key("str_list", ["transport", "abrasion"], "-",
                     "the processes this scene runs (only these run; order is fixed by the driver)",
                     choices=PROCESS_NAMES),
    "pebbles": {
        "sand_threshold": Key("float", 1.0, "mm", "a pebble whose smallest half-axis falls below this is sand "
                              "(1 mm: the 2 mm sand/granule boundary): initial and supplied pebbles are drawn "
                              "above it, abrasion grinds pebbles below it to sand (was abrasion.sand_threshold)",
                              lo=0.0, lo_open=True),
    },
    "domain": {
        "length": Key("float", 30.0, "m", "cross-shore length L; x = 0 seaward edge, x = L berm crest",
                      lo=1e-6),
        "n_cells": Key("int", 30, "1", "number of cells of equal width", lo=1, hi=10**6),
        "origin_lon": Key("float", None, "degrees_east", "longitude of x = 0 (None: no lon/lat output)",
                          lo=-180.0, hi=180.0, nullable=True),
        "origin_lat": Key("float", None, "degrees_north", "latitude of x = 0", lo=-90.0, hi=90.0,
                          nullable=True),
        "bearing": Key("float", None, "degree", "compass bearing of the +x direction (seaward edge to berm); "
                       "or give landward_lon and landward_lat instead", lo=0.0, hi=360.0, hi_open=True,
                       nullable=True),
        "landward_lon": Key("float", None, "degrees_east", "longitude of x = L (the berm crest), instead of "
                            "bearing; the great-circle distance between the two ends must equal length "
                            "within 1 %", lo=-180.0, hi=180.0, nullable=True),
        "landward_lat": Key("float", None, "degrees_north", "latitude of x = L (with landward_lon)", lo=-90.0,
                            hi=90.0, nullable=True),
        "location_source": Key("str", None, "-", "where the transect's coordinates come from (written as the "
                               "global attribute geolocation_source)", nullable=True),
        # the optional longshore axis (issue 24): absent, the scene is the 1D cross-shore model unchanged
        "longshore_length": Key("float", None, "m", "longshore length of a 2D (y longshore, x cross-shore) beach; "
                                "y = 0 at the origin's end (None: a 1D transect). Needs longshore_cells and the "
                                "longshore_transport process", lo=0.0, lo_open=True, nullable=True),
        "longshore_cells": Key("int", None, "1", "number of longshore cells of equal length (with "
                               "longshore_length); cells are (y, x), flat index iy * n_cells + ix", lo=1, hi=10**6,
                               nullable=True),
        "longshore_bearing": Key("float", None, "degree", "compass bearing of +y (along the shore from y = 0) of a "
                                 "geolocated 2D beach (None: bearing + 90, i.e. +y to the right looking landward)",
                                 lo=0.0, hi=360.0, hi_open=True, nullable=True),
    },
    "initial": population_keys(10000, 40.0, 0.5, 10.0, 100.0, 0.6, 0.8, 0.05, "initial"),
    "time": {
        "dt": Key("float", 0.01, "time unit", "time step of the splitting", lo=0.0, lo_open=True),
        "t_end": Key("float", 2.0, "time unit", "end time (rounded up to a whole number of steps)", lo=0.0,
                     lo_open=True),
        "splitting": Key("str", "strang", "-", "operator splitting of transport and abrasion",
                         choices=("lie", "strang")),
        "output_every": Key("int", 10, "steps", "steps between output times (t = 0 and t_end always)",
                            lo=1, hi=10**9),
        "unit_seconds": Key("float", None, "s", "what one model time unit lasts physically. One unit is the "
                            "time in which abrasion at abrasion.rate = 1 wears 1 mm off a pebble's surface at "
                            "the Eikonal speed, so this is the beach's time to wear 1 mm (e.g. 44712 if that "
                            "takes one semidiurnal tide of wave action). None: no physical scale; figures "
                            "label model time units. Only labels the output: the run does not change",
                            lo=0.0, lo_open=True, nullable=True),
        "origin": Key("str", None, "-", "UTC date (and time) of t = 0, ISO 8601 ('2020-01-01' or "
                      "'2020-01-01 06:00:00'): with a physical time scale (unit_seconds, or wave forcing, "
                      "whose forcing.time_origin it must equal) the output's time counts from it (CF units "
                      "'seconds since ORIGIN'). None: the nominal 1970-01-01", nullable=True),
    },
    "output": {
        "diagnostics": Key("str_list", list(diagnostic_names(PROCESSES.values(), default_only=True, outputs=SCENE_OUTPUTS)), "-",
                           "per-cell diagnostics to write (domain totals are always written); the field's "
                           "measures grain_size, sphericity and sneed_folk_fractions are written only when "
                           "listed", choices=DIAGNOSTICS),
        "length_bins": Key("int", 16, "1", "number of log-spaced length bins", lo=1, hi=1000),
        "length_min": Key("float", 2.0, "mm", "lower edge of the first length bin (smaller: first bin)",
                          lo=0.0, lo_open=True),
        "length_max": Key("float", 512.0, "mm", "upper edge of the last length bin (larger: last bin)",
                          lo=0.0, lo_open=True),
        "shape_bins": Key("int", 10, "1", "bins of y1 and of y2 on (0, 1]", lo=1, hi=200),
        "snapshot_times": Key("float_list", [], "time unit", "times of per-pebble snapshots (off if empty); "
                              "one given twice is refused; two in one step or one after the run's end is a warning",
                              lo=0.0),
        "complevel": Key("int", 4, "1", "zlib compression level of the netCDF variables", lo=0, hi=9),
    },
}

_SECTION_DOCS = {
    "pebbles": "What every pebble of the scene shares, whichever process made or moves it.",
    "domain": "The cross-shore transect (and, with longshore_length and longshore_cells, the longshore axis of a "
              "2D beach).",
    "initial": "The pebbles at t = 0 (x_max None: the domain length). Lengths below twice the sand "
               "threshold over y1 are redrawn (the distributions are truncated at the sand threshold).",
    "time": "Time stepping.",
    "output": "What is written.",
}
#: where process sections go among the base sections (documentation order)
_BEFORE = "time"


def build_schema(classes: dict[str, type[Process]] | None = None) -> dict[str, Any]:
    """The scene schema for the given process classes (name -> class; default: the shipped ones).

    The ``processes`` key allows exactly these names; each class with
    ``parameters`` contributes its section.

    Raises
    ------
    ValueError
        A malformed process declaration, or a section name taken twice.
    """
    classes = PROCESSES if classes is None else classes
    check_declarations(classes)
    out: dict[str, Any] = {}
    for name, decl in BASE_SCHEMA.items():
        if name == _BEFORE:
            for cls in classes.values():
                if not cls.parameters:
                    continue
                if cls.section in BASE_SCHEMA or cls.section in out:
                    raise ValueError(f"process {cls.name!r}: section {cls.section!r} is already taken; choose "
                                     f"another section name")
                out[cls.section] = dict(cls.parameters)
        out[name] = decl
    p = BASE_SCHEMA["processes"]
    out["processes"] = Key(p.type, p.default, p.unit, p.doc, choices=tuple(classes))
    # the diagnostics are those the engine and the classes declare (a user's process may add one)
    d = BASE_SCHEMA["output"]["diagnostics"]
    names = diagnostic_names(classes.values(), outputs=SCENE_OUTPUTS)
    default = diagnostic_names(classes.values(), default_only=True, outputs=SCENE_OUTPUTS)
    out["output"] = {**out["output"], "diagnostics": Key(d.type, list(default), d.unit, d.doc, choices=names)}
    return out


#: the schema of the shipped processes
SCHEMA = build_schema()


def section_doc(section: str, classes: dict[str, type[Process]] | None = None) -> str:
    """The one-line description of a section (base or process)."""
    for cls in (PROCESSES if classes is None else classes).values():
        if cls.section == section and cls.parameters:
            return cls.section_doc
    return _SECTION_DOCS.get(section, "")


def default_config(classes: dict[str, type[Process]] | None = None) -> dict:
    """A deep copy of the full default scene."""
    return defaults(SCHEMA if classes is None else build_schema(classes))


def validate_config(cfg: dict, source: str = "<config>", *, processes: dict[str, type[Process]] | None = None) -> dict:
    """Check a scene against the schema and return a new dict with every default filled.

    Parameters
    ----------
    cfg : dict
        Nested scene configuration (sections of keys, see :func:`schema_markdown`).
        Missing keys and sections take their defaults.
    source : str
        Where the configuration came from (a file name); starts every error message.
    processes : dict, optional
        User process classes (name -> class) added to, or replacing, the shipped ones.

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
    classes = {**PROCESSES, **(processes or {})}
    schema = SCHEMA if not processes else build_schema(classes)
    if not isinstance(cfg, dict):
        raise ConfigError(source, "", f"a scene must be a dict of sections; got {type(cfg).__name__}")
    cfg = _moved_keys(cfg, source)
    # quantity strings ("6 h") become numbers in the declared units before anything reads a raw value
    seconds = model_time_seconds(cfg, schema, source)
    cfg = convert_quantities(cfg, schema, source, seconds)
    if cfg.get("accuracy") is not None:
        # the level fills the numerical keys the scene does not set itself (explicit keys win),
        # before the defaults are filled so that a written key is told apart from a default
        schema["accuracy"].check(cfg["accuracy"], "accuracy", source)
        cfg = apply_level(cfg, "beach", time_step=lambda level, raw: beach_time_step(level, raw, schema, classes),
                          source=source)
    out = validate_sections(cfg, schema, source, model_time_seconds=seconds)
    check_relations(out["processes"], classes, source)
    _check_base(out, source)
    for name in out["processes"]:  # the constraints of the processes the scene runs, and only those
        classes[name].check_config(out, source)
    return out


def model_time_seconds(cfg: dict, schema: dict | None = None, source: str = "<config>") -> float | None:
    """Seconds per model time unit of a raw scene: ``time.unit_seconds``, 1 with wave forcing, else None.

    What a quantity string of a key declared in ``"time unit"`` (``dt = "6 h"``)
    is converted with; None: model time has no physical scale and such strings
    are refused (:func:`beachsim.beach.engine.timescale.model_time_seconds`).
    """
    key = (SCHEMA if schema is None else schema)["time"]["unit_seconds"]
    return timescale.model_time_seconds(cfg, lambda raw: key.check(raw, "time.unit_seconds", source))


#: keys that moved to another section: old dotted key -> new (the old one is still read, with a warning)
MOVED_KEYS = {"abrasion.sand_threshold": "pebbles.sand_threshold"}


def _moved_keys(cfg: dict, source: str) -> dict:
    """A copy of a raw scene with each key of :data:`MOVED_KEYS` put in its new place (DeprecationWarning).

    Raises
    ------
    ConfigError
        Both the old and the new key are given with different values.
    """
    import warnings

    out = None
    for old, new in MOVED_KEYS.items():
        (os_, ok), (ns, nk) = old.split("."), new.split(".")
        sec = cfg.get(os_)
        if not (isinstance(sec, dict) and ok in sec):
            continue
        out = out or {k: (dict(v) if isinstance(v, dict) else v) for k, v in cfg.items()}
        value = out[os_].pop(ok)
        target = out.setdefault(ns, {})
        if not isinstance(target, dict):
            continue  # validation names the malformed section
        if nk in target and target[nk] != value:
            raise ConfigError(source, old, f"moved to {new}, which the scene also gives: {value!r} there, "
                              f"{target[nk]!r} here; give {new} only")
        target[nk] = value
        warnings.warn(f"{source}: {old} is now {new} (a property of the pebbles); the old key is read for now",
                      DeprecationWarning, stacklevel=3)
    return cfg if out is None else out


def beach_time_step(level: str | None, scene: dict, schema: dict | None = None, classes=None) -> float:
    """The level's ``time.dt`` for a raw beach scene (model time units).

    The level's ``beach_dt`` was measured on scenes with ``abrasion.rate = 1``
    and ``transport.restoring_rate = 5``. The two operators' dimensionless
    steps are the box time per step ``rate * dt`` and the transport's
    ``restoring_rate * dt``, so the step is capped to keep both at most what
    was measured: ``dt = min(beach_dt, beach_dt / rate, beach_kdt / restoring_rate)``
    (a term only when the scene runs that process, the null-point law for
    the transport term; keys the scene does not set take the schema's
    defaults of ``schema``, by default :data:`SCHEMA`). It is never enlarged.
    Each term is the process's own ``Process.time_step_limit`` (``classes``:
    name -> class, default the shipped ones).
    """
    level = DEFAULT_LEVEL if level is None else level
    check_choice(level, "accuracy", LEVEL_NAMES)
    lv = LEVELS[level]
    schema = SCHEMA if schema is None else schema
    # a raw scene may write its rates with units ("5 /day"): read them in the declared units
    scene = convert_quantities(scene, schema, "<scene>", model_time_seconds(scene, schema))

    def get(sec, key):
        v = scene.get(sec, {}).get(key) if isinstance(scene.get(sec), dict) else None
        return schema[sec][key].default if v is None else v

    procs = scene.get("processes", schema["processes"].default)
    dt = lv.beach_dt
    for name in procs:  # each process caps the step by its own dimensionless step (Process.time_step_limit)
        cls = classes.get(name) if classes is not None else PROCESSES.get(name)
        if cls is None:
            continue  # an unknown name: validation reports it
        cap = cls.time_step_limit(lv, lambda key, sec=cls.section: get(sec, key))
        if cap is not None:
            dt = min(dt, cap)
    return dt


def _check_base(c: dict, source: str) -> None:
    """Constraints between the model's own keys (each names the keys involved)."""
    check_population(c, "initial", source, c["domain"]["length"])
    o = c["output"]
    if not o["length_min"] < o["length_max"]:
        raise ConfigError(source, "output.length_max", f"must exceed output.length_min = {o['length_min']!r}; "
                          f"got {o['length_max']!r}")
    _check_geolocation(c["domain"], source)
    _check_longshore(c, source)
    dt = c["time"]["dt"]
    if c["time"]["t_end"] < dt:
        raise ConfigError(source, "time.t_end", f"must be >= time.dt = {dt!r}; got {c['time']['t_end']!r}")
    _check_snapshot_times(c, source)
    _check_origin(c, source)


def _check_longshore(c: dict, source: str) -> None:
    """The longshore axis: length and cells together, at most 10^6 cells, run by ``longshore_transport``."""
    d = c["domain"]
    given = [k for k in ("longshore_length", "longshore_cells") if d[k] is not None]
    if len(given) == 1:
        other = ({"longshore_length", "longshore_cells"} - set(given)).pop()
        raise ConfigError(source, f"domain.{other}", f"a 2D beach needs both domain.longshore_length and "
                          f"domain.longshore_cells; got only domain.{given[0]} = {d[given[0]]!r}")
    if not given:
        if d["longshore_bearing"] is not None:
            raise ConfigError(source, "domain.longshore_bearing", "needs a longshore axis (domain.longshore_length "
                              f"and longshore_cells); got {d['longshore_bearing']!r} on a 1D transect")
        return
    if d["n_cells"] * d["longshore_cells"] > 10**6:
        raise ConfigError(source, "domain.longshore_cells", f"n_cells * longshore_cells must be <= 10^6; got "
                          f"{d['n_cells']} * {d['longshore_cells']}")
    if "longshore_transport" not in c["processes"]:
        raise ConfigError(source, "processes", "a 2D beach (domain.longshore_cells) needs 'longshore_transport' "
                          f"(it keeps the pebbles' longshore positions and cells); got {c['processes']!r}")
    if d["longshore_bearing"] is not None and d["origin_lon"] is None:
        raise ConfigError(source, "domain.longshore_bearing", "needs a geolocated beach (domain.origin_lon, "
                          "origin_lat, bearing)")


def _check_origin(c: dict, source: str) -> None:
    """``time.origin`` is a real date, needs a physical time scale, and agrees with wave forcing's origin."""
    origin = c["time"]["origin"]
    if origin is None:
        return
    d = timescale.parse_origin(origin, source, "time.origin")
    if timescale.model_time_seconds(c) is None:
        raise ConfigError(source, "time.origin", f"dates need a physical time scale: give time.unit_seconds "
                          f"(seconds per model time unit) too; got origin {origin!r} without one")
    if "forcing" in c["processes"]:
        f = timescale.parse_origin(c["forcing"]["time_origin"], source, "forcing.time_origin")
        if f != d:
            raise ConfigError(source, "time.origin", f"must equal forcing.time_origin "
                              f"({c['forcing']['time_origin']!r}), the origin of the wave record's times; got "
                              f"{origin!r}")


def _check_snapshot_times(c: dict, source: str) -> None:
    """A time given twice is refused; two times in one step, or a time after the run's end, are a warning.

    The driver writes a snapshot at the first step ``k`` with ``t <= k dt`` (``Driver._snapshots``):
    two times in one step give one snapshot (a coarser ``time.dt`` may merge them; the warning says so). A time after the
    last step is not written by this run but by a longer one (``--set time.t_end=...`` shortens a scene
    without editing its snapshot list; ``resume --set time.t_end`` extends a run): it is a warning.
    """
    dt, times = c["time"]["dt"], c["output"]["snapshot_times"]
    steps_float = c["time"]["t_end"] / dt
    if not steps_float <= MAX_STEPS:  # the step count check (beachsim.beach.memory) names time.dt and t_end
        return
    n_steps = max(1, math.ceil(steps_float - 1e-9))
    steps = {}
    late = [t for t in times if not t / dt - 1e-9 <= n_steps]  # in floats: t / dt may overflow to inf
    times = [t for t in times if t / dt - 1e-9 <= n_steps]
    if late:
        # the message does not name the source: the cases of an ensemble warn once, not once each
        warnings.warn(f"output.snapshot_times: {len(late)} time(s) after the run's end "
                      f"(time.t_end = {c['time']['t_end']!r}), from {min(late)!r}: no snapshot is written for "
                      "them", ConfigWarning, stacklevel=2)
    shared = []
    for t in sorted(times):
        k = max(0, math.ceil(t / dt - 1e-9))
        if k in steps and steps[k] == t:
            raise ConfigError(source, "output.snapshot_times", f"{t!r} is given twice; give each time once")
        if k in steps:
            shared.append((steps[k], t, k))
        steps.setdefault(k, t)
    if shared:  # a coarser time.dt (--set) may merge times: the scene still runs, and says what it writes
        a, b, k = shared[0]
        warnings.warn(f"output.snapshot_times: {a!r} and {b!r} fall in one step (step {k} of time.dt = {dt!r}; "
                      f"{len(shared)} such pair(s)): one snapshot is written for them, at the end of the step",
                      ConfigWarning, stacklevel=2)


def _check_geolocation(d: dict, source: str) -> None:
    """origin_lon/lat with either bearing or the landward end, consistent with domain.length."""
    from beachsim.beach.engine.diagnostics import great_circle_distance

    names = ("origin_lon", "origin_lat", "bearing", "landward_lon", "landward_lat")
    given = {n: d[n] for n in names if d[n] is not None}
    if not given:
        if d.get("location_source") is not None:
            raise ConfigError(source, "domain.location_source", "needs the coordinates it describes "
                              "(domain.origin_lon, origin_lat and bearing or landward_lon/landward_lat)")
        return
    end = d["landward_lon"] is not None or d["landward_lat"] is not None
    need = ("origin_lon", "origin_lat") + (("landward_lon", "landward_lat") if end else ("bearing",))
    missing = [f"domain.{n}" for n in need if d[n] is None]
    if missing:
        raise ConfigError(source, "domain.origin_lon", f"a geolocated transect needs origin_lon and origin_lat "
                          f"with either bearing or landward_lon and landward_lat; missing {', '.join(missing)}; "
                          f"got {given!r}")
    if end and d["bearing"] is not None:
        raise ConfigError(source, "domain.bearing", "give bearing or landward_lon/landward_lat, not both; "
                          f"got {given!r}")
    if end:
        dist = great_circle_distance(d["origin_lon"], d["origin_lat"], d["landward_lon"], d["landward_lat"])
        if abs(dist - d["length"]) > 0.01 * d["length"]:
            raise ConfigError(source, "domain.length", f"must equal the great-circle distance {dist:.4g} m "
                              f"between (origin_lon, origin_lat) and (landward_lon, landward_lat) within "
                              f"1 %; got {d['length']!r}")


def schema_markdown(heading_level: int = 3, *, processes: dict[str, type[Process]] | None = None,
                    declarations: bool = False) -> str:
    """Render the schema as Markdown: one table per section (top-level keys first).

    Columns: key, type, default, unit, allowed, description. With
    ``processes``, the user's process sections are included. With
    ``declarations``, also the tables of the processes, the variables they
    declare and the output variables (what ``beachsim schema`` prints).
    """
    classes = {**PROCESSES, **(processes or {})}
    schema = SCHEMA if not processes else build_schema(classes)
    head = "#" * heading_level
    top = [(n, v) for n, v in schema.items() if isinstance(v, Key)]
    parts = [f"{head} Top level\n\n" + keys_table_markdown(top)]
    for name, sec in schema.items():
        if isinstance(sec, dict):
            parts.append(f"{head} [{name}]\n\n{section_doc(name, classes)}\n\n"
                         + keys_table_markdown(sec.items(), f"{name}."))
    if declarations:
        cls = list(classes.values())
        parts += [f"{head} Processes\n\n" + process_table_markdown(cls),
                  f"{head} Variables\n\n" + variables_table_markdown(cls),
                  f"{head} Output variables\n\n" + output_table_markdown(cls, SCENE_OUTPUTS)]
    return "\n\n".join(parts) + "\n"
