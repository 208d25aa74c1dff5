"""Scene files: TOML reading, ``--set`` overrides, validation, and the paper's experiments.

A *scene* is a TOML file in ``scenarios/`` (read with :mod:`tomllib`). Two
kinds exist:

* **beach scenes** (the default): the configuration of the agent-based beach
  model, validated by :func:`beachsim.model.schema.validate_config` (the
  model's one declarative schema) and run by :class:`beachsim.model.Beach`;
* **experiment scenes**: a top-level ``[experiment]`` table naming one of the
  paper's deterministic or multi-body experiments (``kind`` in
  :data:`EXPERIMENT_KINDS`), validated by :data:`EXPERIMENT_SCHEMA` here.

Errors are :class:`ScenarioError` (a ``ValueError``) whose one-line message
names the file, and the line for malformed TOML; the schema's errors name
the dotted key, the value and the allowed range, and for unknown keys the
closest valid key. Nothing is run or written before a scene validates.

Command-line overrides ``KEY=VALUE`` (``abrasion.nu_s=2.0``) are parsed as
TOML values (a bare word that is not valid TOML is taken as a string, so
``friction.law=friction_multi`` works without quotes) and the result goes
through the same validation, with the override named in the message.
"""
from __future__ import annotations

import copy
import difflib
import json
import os
import re
import tomllib
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

#: the directory of the shipped scenes (repository root); ``BEACHSIM_SCENARIOS`` overrides it
SCENARIO_DIR = Path(__file__).resolve().parents[1] / "scenarios"


class ScenarioError(ValueError):
    """An invalid scene: unreadable or malformed file, bad key or value, bad override."""


@dataclass
class Scene:
    """A validated scene.

    Attributes
    ----------
    name : str
        Scene name (file stem), used for default output names.
    path : Path or None
        The TOML file (None for a scene built from a dict).
    kind : str
        ``"beach"`` or the experiment kind.
    config : dict
        The validated configuration with defaults filled in.
    overrides : list of str
        The ``KEY=VALUE`` overrides applied, in order.
    description : str
        One line from the file's leading comment.
    """

    name: str
    path: Path | None
    kind: str
    config: dict
    overrides: list[str] = field(default_factory=list)
    description: str = ""


# ------------------------------------------------------------------ files
def scenario_dir() -> Path:
    """Directory of the shipped scenes (``$BEACHSIM_SCENARIOS`` if set)."""
    env = os.environ.get("BEACHSIM_SCENARIOS")
    return Path(env) if env else SCENARIO_DIR


def shipped_scenes() -> list[str]:
    """Names of the shipped scenes, sorted."""
    d = scenario_dir()
    return sorted(p.stem for p in d.glob("*.toml")) if d.is_dir() else []


def resolve_scene(scene: str | os.PathLike) -> Path:
    """Path of a scene given as a file path or as the name of a shipped scene.

    Raises
    ------
    ScenarioError
        Naming the closest shipped scene when neither exists.
    """
    p = Path(scene)
    if p.is_file():
        return p
    if p.suffix == "" and p.parent == Path("."):
        cand = scenario_dir() / f"{p.name}.toml"
        if cand.is_file():
            try:  # shorter messages: relative to the working directory when inside it
                return cand.relative_to(Path.cwd())
            except ValueError:
                return cand
    names = shipped_scenes()
    close = difflib.get_close_matches(p.stem, names, n=1)
    hint = f"; did you mean {close[0]!r}?" if close else ""
    raise ScenarioError(f"scene {str(scene)!r} is neither a file nor a shipped scene (shipped: "
                        f"{', '.join(names) or 'none'}){hint}")


def read_toml(path: str | os.PathLike) -> dict:
    """Parse a TOML file; a malformed file raises :class:`ScenarioError` with ``file:line:column``."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as e:
        raise ScenarioError(f"{p}: cannot read scene file: {e.strerror or e}") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        msg = str(e)
        m = re.search(r"\(at line (\d+), column (\d+)\)", msg)
        if m:
            line, col = int(m.group(1)), int(m.group(2))
            what = msg[:m.start()].strip()
            src = text.splitlines()[line - 1].strip() if 0 < line <= len(text.splitlines()) else ""
            raise ScenarioError(f"{p}:{line}:{col}: malformed TOML: {what}" +
                                (f" in {src!r}" if src else "")) from None
        raise ScenarioError(f"{p}: malformed TOML: {msg}") from None


def describe(path: str | os.PathLike) -> str:
    """The one-line description of a scene: its first comment line (without ``#``)."""
    try:
        for line in Path(path).read_text(encoding="utf-8").splitlines():
            s = line.strip()
            if s.startswith("#"):
                return s.lstrip("#").strip()
            if s:
                break
    except OSError:
        pass
    return ""


def key_line(path: str | os.PathLike, dotted: str) -> int | None:
    """Line number where ``dotted`` (``section.key``) is set in a simple TOML file, if found."""
    try:
        lines = Path(path).read_text(encoding="utf-8").splitlines()
    except OSError:
        return None
    parts = dotted.split(".")
    table: list[str] = []
    for n, line in enumerate(lines, 1):
        s = line.split("#", 1)[0].strip()
        h = re.fullmatch(r"\[\[?\s*([^\]]+?)\s*\]\]?", s)
        if h:
            table = [t.strip().strip('"') for t in h.group(1).split(".")]
            if table == parts:
                return n
            continue
        m = re.match(r'("?[A-Za-z0-9_\-.]+"?)\s*=', s)
        if m:
            full = table + [t.strip().strip('"') for t in m.group(1).split(".")]
            if full == parts:
                return n
    return None


# ------------------------------------------------------------------ overrides
def parse_override(expr: str) -> tuple[list[str], Any]:
    """Split ``"section.key=VALUE"`` into the key path and the TOML-parsed value.

    Raises
    ------
    ScenarioError
        If there is no ``=`` or the key is empty or malformed.
    """
    if "=" not in expr:
        raise ScenarioError(f"--set {expr!r}: expected KEY=VALUE, e.g. abrasion.nu_s=2.0")
    key, raw = expr.split("=", 1)
    key = key.strip()
    parts = key.split(".")
    if not key or any(not re.fullmatch(r"[A-Za-z0-9_\-]+", p) for p in parts):
        raise ScenarioError(f"--set {expr!r}: KEY must be dotted names like abrasion.nu_s; got {key!r}")
    raw = raw.strip()
    if raw == "":
        raise ScenarioError(f"--set {expr!r}: missing VALUE after '='")
    try:
        value = tomllib.loads(f"v = {raw}")["v"]
    except tomllib.TOMLDecodeError:
        if re.fullmatch(r"[A-Za-z_][A-Za-z0-9_\-]*", raw):
            value = raw  # a bare word: a string choice such as a law name
        else:
            raise ScenarioError(f"--set {expr!r}: VALUE {raw!r} is not a TOML value (numbers, true/false, "
                                f"\"strings\", [arrays])") from None
    return parts, value


def apply_override(cfg: Mapping, expr: str) -> dict:
    """A deep copy of ``cfg`` with one ``KEY=VALUE`` override applied (sections created as needed)."""
    parts, value = parse_override(expr)
    out = copy.deepcopy(dict(cfg))
    node = out
    for k, p in enumerate(parts[:-1]):
        nxt = node.get(p)
        if nxt is None:
            nxt = node[p] = {}
        elif not isinstance(nxt, dict):
            raise ScenarioError(f"--set {expr!r}: {'.'.join(parts[:k + 1])!r} is a value, not a section")
        node = nxt
    node[parts[-1]] = value
    return out


# ------------------------------------------------------------------ loading and validation
def scene_kind(raw: Mapping) -> str:
    """``"beach"`` or the experiment kind named in ``[experiment]``."""
    exp = raw.get("experiment")
    if isinstance(exp, Mapping):
        return str(exp.get("kind", "?"))
    return "beach"


def _validate(raw: dict, source: str, path: Path | None) -> tuple[str, dict]:
    kind = scene_kind(raw)
    try:
        if kind == "beach":
            return kind, _validate_beach(raw, source)
        return kind, validate_experiment(raw, source)
    except ScenarioError:
        raise
    except ValueError as e:
        # the schema's ConfigError names the dotted key; add the line where the file sets it
        msg = str(e)
        key = getattr(e, "key", None)
        if path is not None and key:
            line = key_line(path, re.sub(r"\[\d+\]$", "", key))
            if line is not None:
                msg = f"{msg} (line {line})"
        raise ScenarioError(msg) from e


def _validate_beach(raw: dict, source: str) -> dict:
    try:
        from beachsim.model.schema import validate_config
    except ImportError as e:
        raise ScenarioError(f"{source}: beach scenes need the beach model (beachsim.model), which is not "
                            f"available in this installation ({e})") from None
    return validate_config(raw, source)


def load_scene(scene: str | os.PathLike | Mapping, overrides: Iterable[str] = (), *, seed: int | None = None,
               name: str | None = None) -> Scene:
    """Read, override and validate a scene; nothing is run or written.

    Parameters
    ----------
    scene : str, path or mapping
        A shipped scene name, a TOML file, or an already-parsed configuration.
    overrides : iterable of str
        ``KEY=VALUE`` strings applied in order, each validated.
    seed : int, optional
        Replaces the scene's seed (``seed`` key).
    name : str, optional
        Scene name (default: the file stem, or ``"scene"`` for a mapping).

    Raises
    ------
    ScenarioError
        One-line message naming the file (and line) or override, the key, the
        value and the allowed range.
    """
    if isinstance(scene, Mapping):
        path, raw, src = None, copy.deepcopy(dict(scene)), name or "<config>"
        name = name or "scene"
        desc = ""
    else:
        path = resolve_scene(scene)
        raw, src = read_toml(path), str(path)
        name = name or path.stem
        desc = describe(path)
    kind, cfg = _validate(raw, src, path)
    ovs = list(overrides)
    if seed is not None:
        ovs.append(f"{_seed_key(kind)}={int(seed)}")
    if ovs:
        # validate once after all overrides (one alone may be inconsistent, e.g. a law before its
        # coefficients); an error on an overridden key names that override
        for ov in ovs:
            raw = apply_override(raw, ov)
        try:
            kind, cfg = _validate(raw, f"{src} with --set {' --set '.join(ovs)}", None)
        except ScenarioError as e:
            key = getattr(e.__cause__, "key", None) or _error_key(str(e))
            mine = [ov for ov in ovs if key and re.match(re.escape(ov.split("=", 1)[0].strip()) + r"($|[.\[])", key)]
            if mine:
                raise ScenarioError(str(e).replace(f"with --set {' --set '.join(ovs)}", f"with --set {mine[-1]}")) \
                    from e.__cause__
            raise
    return Scene(name=name, path=path, kind=kind, config=cfg, overrides=ovs, description=desc)


def _error_key(msg: str) -> str | None:
    # "<source>: <dotted key>: <message>" (the form of every schema error)
    parts = msg.split(": ")
    return parts[1] if len(parts) > 2 and re.fullmatch(r"[A-Za-z0-9_.\-\[\]]+", parts[1]) else None


def _seed_key(kind: str) -> str:
    return "seed" if kind == "beach" else "experiment.seed"


def list_scenes() -> list[tuple[str, str, str]]:
    """``(name, kind, description)`` of every shipped scene (kind from the file, not validated)."""
    out = []
    for name in shipped_scenes():
        p = scenario_dir() / f"{name}.toml"
        try:
            kind = scene_kind(read_toml(p))
        except ScenarioError:
            kind = "invalid"
        out.append((name, kind, describe(p)))
    return out


# ------------------------------------------------------------------ configuration in output files
def config_from_attrs(attrs: Mapping) -> dict | None:
    """The scene configuration stored in a file's global attributes (JSON), if any."""
    for key in ("config_json", "config", "scene_config", "configuration"):
        v = attrs.get(key)
        if isinstance(v, str):
            try:
                d = json.loads(v)
            except json.JSONDecodeError:
                continue
            if isinstance(d, dict):
                return d
    return None


def friction_of(attrs: Mapping) -> tuple[str, float, float] | None:
    """``(law, nu_s, nu_r)`` of the scene that wrote a file, or None without friction.

    Beach files: the stored configuration's ``friction`` section when
    ``processes`` holds ``"friction"`` (``nu_s = nu_r = None`` means: from
    ``friction.fixed_point`` by :func:`beachsim.flows.critical_friction`).
    Experiment files: their ``friction`` section. Single-flow files of
    :mod:`beachsim.flows`: their ``law``, ``nu_s``, ``nu_r`` attributes.
    """
    cfg = config_from_attrs(attrs)
    if cfg is not None and "experiment" in cfg:
        f = cfg.get("friction", {})
        law, nu_s, nu_r = (f.get("law", "none"), f.get("nu_s"), f.get("nu_r"))
        point = f.get("fixed_point")
    elif cfg is not None:
        if "friction" not in cfg.get("processes", ()):
            return None
        f = cfg.get("friction", {})
        law, nu_s, nu_r, point = f.get("law", "friction10"), f.get("nu_s"), f.get("nu_r"), f.get("fixed_point")
    else:
        law, nu_s, nu_r, point = attrs.get("law"), attrs.get("nu_s"), attrs.get("nu_r"), None
    if law in (None, "none"):
        return None
    if nu_s is None or nu_r is None:
        if point is None:
            return None
        from beachsim.flows import critical_friction
        nu_s, nu_r = critical_friction(float(point[0]), float(point[1]), law=str(law))
    nu_s, nu_r = float(nu_s), float(nu_r)
    if nu_s == 0 and nu_r == 0:
        return None
    return str(law), nu_s, nu_r


# ------------------------------------------------------------------ experiment scenes
#: kinds of experiment scene and what each reproduces
EXPERIMENT_KINDS = {
    "steady_state": "steady-state flow (eq steady / yf_stat) of pebbles in a frozen abrader: Type I and II "
                    "trajectories and loitering points (paper Fig. 2a, 4)",
    "self_dual": "self-dual flow with friction (eq yf_self) from several shapes: attractor or saddle at the "
                 "friction's fixed point (paper Fig. 5)",
    "sigma_sweep": "multi-body process with sigma-omission (section 5) over a range of sigma and seeds: the "
                   "convergence measure against sigma (paper Fig. 8)",
}


@dataclass(frozen=True)
class ExpKey:
    """Declaration of one experiment-scene key (type, default, unit, range, description).

    ``type``: ``"str"``, ``"int"``, ``"float"``, ``"float_list"``, ``"str_list"``,
    ``"boxes"`` (a list of ``[y1, y2, y3]``: 0 < y1 <= y2 <= 1, y3 > 0 mm) or
    ``"point"`` (``[y1, y2]`` in the open Zingg triangle), ``"sigma_list"``
    (numbers > 0, ``inf`` allowed). ``kinds``: the
    experiment kinds that use the key (empty: all). ``required``: no default.
    """

    type: str
    default: Any
    unit: str
    doc: str
    lo: float | None = None
    hi: float | None = None
    lo_open: bool = False
    choices: tuple | None = None
    nullable: bool = False
    kinds: tuple = ()
    required: bool = False

    def allowed(self) -> str:
        if self.choices is not None:
            return "one of " + ", ".join(repr(c) for c in self.choices)
        if self.type == "boxes":
            return "list of [y1, y2, y3] with 0 < y1 <= y2 <= 1, y3 > 0"
        if self.type == "point":
            return "[y1, y2] with 0 < y1 < y2 < 1"
        if self.type == "sigma_list":
            return "list of numbers in (0, inf]"
        if self.type in ("str", "str_list"):
            return "any string" + ("s" if self.type == "str_list" else "")
        lo = "-inf" if self.lo is None else f"{self.lo:g}"
        hi = "inf" if self.hi is None else f"{self.hi:g}"
        rng = ("(" if self.lo_open or self.lo is None else "[") + f"{lo}, {hi}" + (")" if self.hi is None else "]")
        what = {"int": "integer in ", "float": "", "float_list": "list of numbers in "}[self.type]
        return what + rng


def _methods():
    from beachsim.flows import METHODS
    return tuple(METHODS)


_K_FLOW = ("steady_state", "self_dual")
EXPERIMENT_SCHEMA: dict[str, dict[str, ExpKey]] = {
    "experiment": {
        "kind": ExpKey("str", None, "-", "which experiment", choices=tuple(EXPERIMENT_KINDS), required=True),
        "title": ExpKey("str", "", "-", "title of the run (netCDF global attribute)"),
        "seed": ExpKey("int", 0, "1", "root seed of numpy's SeedSequence (sigma_sweep)", lo=0, hi=2.0 ** 63),
        "method": ExpKey("str", "DOP853", "-", "integrator of beachsim.flows", choices=("DOP853", "RK45", "Radau",
                         "BDF", "LSODA", "RK23"), kinds=_K_FLOW),
        "rtol": ExpKey("float", 1e-10, "1", "relative tolerance of the integrator", lo=0.0, hi=1e-3, lo_open=True,
                       kinds=_K_FLOW),
    },
    "friction": {
        "law": ExpKey("str", "none", "-", "friction law (box limit) of beachsim.friction",
                      choices=("none", "friction10", "friction_multi")),
        "nu_s": ExpKey("float", None, "mm per time unit", "sliding coefficient (None: from fixed_point)",
                       lo=0.0, nullable=True),
        "nu_r": ExpKey("float", None, "mm per time unit", "rolling coefficient (None: from fixed_point)",
                       lo=0.0, nullable=True),
        "fixed_point": ExpKey("point", None, "1", "(y1, y2) of the self-dual fixed point; nu_s, nu_r from "
                              "beachsim.flows.critical_friction", nullable=True),
    },
    "pebbles": {
        "y0": ExpKey("boxes", None, "1, 1, mm", "initial pebbles [y1, y2, y3]", kinds=_K_FLOW, required=True),
        "names": ExpKey("str_list", [], "-", "a name per pebble (default run_0, run_1, ...)", kinds=_K_FLOW),
    },
    "abrader": {
        "z": ExpKey("boxes", [[1.0, 1.0, 0.5]], "1, 1, mm", "frozen abrader [z1, z2, z3]: one for all pebbles "
                    "or one per pebble", kinds=("steady_state",)),
    },
    # defaults: those of beachsim.markov_experiments (tests/test_scenarios.py checks they agree)
    "sweep": {
        "sigmas": ExpKey("sigma_list", [float("inf"), 4.0, 2.0, 1.0, 0.5, 0.3, 0.2, 0.1], "1",
                         "omission thresholds sigma on |log(y3_i / y3_j)| (inf: no omission)", lo=0.0,
                         lo_open=True, kinds=("sigma_sweep",)),
        "n_seeds": ExpKey("int", 4, "1", "independent runs per sigma (seeds experiment.seed + 0, 1, ...)", lo=1,
                          hi=1000, kinds=("sigma_sweep",)),
        "n_pebbles": ExpKey("int", 64, "1", "pebbles per run (almost identical at the start)", lo=2, hi=10 ** 6,
                            kinds=("sigma_sweep",)),
        "dt": ExpKey("float", 1e-4, "time per mm", "relative step: dt times the geometric-mean size (a step "
                     "in shape time)", lo=0.0, hi=0.1, lo_open=True, kinds=("sigma_sweep",)),
        "tau": ExpKey("float", 0.3, "time per mm", "shape time at which the convergence measure is taken",
                      lo=0.0, hi=10.0, lo_open=True, kinds=("sigma_sweep",)),
        "sigma_rule": ExpKey("str", "max_sequential", "-", "reading of the omission rule (docs/markov.md)",
                             choices=("max_sequential", "max_simultaneous", "nearest_sequential",
                                      "nearest_simultaneous"), kinds=("sigma_sweep",)),
    },
}


def _exp_check(k: ExpKey, v, dotted: str, source: str):
    def fail(msg):
        unit = "" if k.unit in ("-", "1") else f" ({k.unit})"
        raise ScenarioError(f"{source}: {dotted}: {msg}; got {v!r}; allowed: {k.allowed()}{unit}")

    if v is None:
        if k.nullable:
            return None
        fail("must be given")
    t = k.type
    if t in ("str", "str_list", "int", "float", "float_list"):
        # the beach schema's checker serves the shared types (one set of rules and messages)
        from beachsim.model.schema import ConfigError, Key, _check_value

        decl = Key(t, None, k.unit, k.doc, lo=k.lo, hi=k.hi, lo_open=k.lo_open, choices=k.choices,
                   nullable=k.nullable)
        try:
            return _check_value(decl, v, dotted, source)
        except ConfigError as e:
            raise ScenarioError(str(e)) from None
    if t == "sigma_list":
        if not isinstance(v, list) or not v:
            fail("must be a non-empty list of numbers")
        out = []
        for i, x in enumerate(v):
            if isinstance(x, bool) or not isinstance(x, (int, float)) or x != x or x <= 0:
                raise ScenarioError(f"{source}: {dotted}[{i}]: must be a number > 0 or inf; got {x!r}; "
                                    f"allowed: {k.allowed()}")
            out.append(float(x))
        return out
    if t == "float_list":
        if not isinstance(v, list) or not v:
            fail("must be a non-empty list of numbers")
        item = ExpKey("float", None, k.unit, k.doc, k.lo, k.hi, k.lo_open)
        return [_exp_check(item, x, f"{dotted}[{i}]", source) for i, x in enumerate(v)]
    if t == "point":
        if not (isinstance(v, list) and len(v) == 2 and all(isinstance(x, (int, float)) and not isinstance(x, bool)
                                                             for x in v)):
            fail("must be a list of two numbers")
        if not 0.0 < v[0] < v[1] < 1.0:
            fail("must lie in the open Zingg triangle")
        return [float(x) for x in v]
    if t == "boxes":
        if not isinstance(v, list) or not v:
            fail("must be a non-empty list of [y1, y2, y3]")
        from beachsim._validate import check_box
        out = []
        for i, b in enumerate(v):
            try:
                out.append(list(check_box(b, f"{dotted}[{i}]")))
            except (ValueError, TypeError) as e:
                raise ScenarioError(f"{source}: {dotted}[{i}]: {e}; allowed: {k.allowed()}") from None
        return out
    raise AssertionError(f"unhandled schema type {t}")  # a bug in EXPERIMENT_SCHEMA, not user input


def _exp_suggest(dotted: str) -> str:
    keys = [f"{s}.{k}" for s, sec in EXPERIMENT_SCHEMA.items() for k in sec] + list(EXPERIMENT_SCHEMA)
    close = difflib.get_close_matches(dotted, keys, n=1, cutoff=0.6)
    if not close:
        leaf = dotted.rsplit(".", 1)[-1]
        by_leaf = {k.rsplit(".", 1)[-1]: k for k in keys}
        near = difflib.get_close_matches(leaf, list(by_leaf), n=1, cutoff=0.75)
        close = [by_leaf[near[0]]] if near else []
    return f"; did you mean {close[0]!r}?" if close else ""


def validate_experiment(raw: Mapping, source: str = "<config>") -> dict:
    """Check an experiment scene against :data:`EXPERIMENT_SCHEMA`; returns it with defaults filled.

    Keys of sections that the chosen kind does not use are rejected (naming
    the kinds that use them), so a scene never carries settings that do nothing.
    """
    kind = None
    if raw.get("accuracy") is not None:
        # a level fills experiment.method / experiment.rtol or sweep.dt unless the scene sets them
        from beachsim.accuracy import LEVELS, apply_to_scene

        if raw["accuracy"] not in LEVELS:
            raise ScenarioError(f"{source}: accuracy: is not an allowed choice; got {raw['accuracy']!r}; "
                                f"allowed: one of {', '.join(repr(k) for k in LEVELS)}")
        try:
            raw = apply_to_scene(dict(raw))
        except ValueError as e:
            raise ScenarioError(f"{source}: accuracy: {e}") from None
    raw = {k: v for k, v in raw.items() if k != "accuracy"}
    exp = raw.get("experiment")
    if isinstance(exp, Mapping):
        kind = _exp_check(EXPERIMENT_SCHEMA["experiment"]["kind"], exp.get("kind"), "experiment.kind", source)
    out: dict[str, dict] = {}
    for sec, keys in EXPERIMENT_SCHEMA.items():
        out[sec] = {n: copy.deepcopy(k.default) for n, k in keys.items() if not k.kinds or kind in k.kinds}
    for sec, given in raw.items():
        if sec not in EXPERIMENT_SCHEMA:
            raise ScenarioError(f"{source}: {sec}: unknown key{_exp_suggest(sec)}")
        if not isinstance(given, Mapping):
            raise ScenarioError(f"{source}: {sec}: must be a section (a table of keys); got {given!r}")
        for name, v in given.items():
            dotted = f"{sec}.{name}"
            if name not in EXPERIMENT_SCHEMA[sec]:
                raise ScenarioError(f"{source}: {dotted}: unknown key{_exp_suggest(dotted)}")
            k = EXPERIMENT_SCHEMA[sec][name]
            if k.kinds and kind not in k.kinds:
                raise ScenarioError(f"{source}: {dotted}: not used by experiment kind {kind!r} (only by "
                                    f"{', '.join(k.kinds)})")
            out[sec][name] = _exp_check(k, v, dotted, source)
    for sec, keys in EXPERIMENT_SCHEMA.items():
        for name, k in keys.items():
            if k.required and (not k.kinds or kind in k.kinds) and out[sec].get(name) is None:
                raise ScenarioError(f"{source}: {sec}.{name}: required key missing; allowed: {k.allowed()}")
    _exp_relations(out, source)
    return {s: v for s, v in out.items() if v}


def _exp_relations(c: dict, source: str) -> None:
    f = c["friction"]
    given = f["nu_s"] is not None, f["nu_r"] is not None
    if given[0] != given[1]:
        raise ScenarioError(f"{source}: friction.nu_s: give both nu_s and nu_r, or neither; got nu_s={f['nu_s']!r}, "
                            f"nu_r={f['nu_r']!r}")
    if f["law"] == "none" and (given[0] or f["fixed_point"] is not None):
        raise ScenarioError(f"{source}: friction.law: is 'none' but friction coefficients or a fixed point are "
                            f"given; allowed: 'friction10', 'friction_multi' with them")
    if f["law"] != "none":
        if given[0] and f["fixed_point"] is not None:
            raise ScenarioError(f"{source}: friction.fixed_point: give either nu_s and nu_r or fixed_point, not "
                                f"both; got fixed_point={f['fixed_point']!r}")
        if not given[0] and f["fixed_point"] is None:
            raise ScenarioError(f"{source}: friction.fixed_point: law {f['law']!r} needs nu_s and nu_r or a "
                                f"fixed_point; got neither")
    kind = c["experiment"]["kind"]
    if kind in _K_FLOW:
        n = len(c["pebbles"]["y0"])
        names = c["pebbles"]["names"]
        if names and len(names) != n:
            raise ScenarioError(f"{source}: pebbles.names: needs one name per pebble ({n}); got {len(names)}")
        if names and len(set(names)) != len(names):
            raise ScenarioError(f"{source}: pebbles.names: names must be distinct; got {names!r}")
    if kind == "steady_state":
        nz = len(c["abrader"]["z"])
        if nz not in (1, len(c["pebbles"]["y0"])):
            raise ScenarioError(f"{source}: abrader.z: needs 1 abrader or one per pebble "
                                f"({len(c['pebbles']['y0'])}); got {nz}")
    if kind == "sigma_sweep" and (f["law"] == "none" or f["fixed_point"] is None):
        raise ScenarioError(f"{source}: friction.fixed_point: sigma_sweep measures convergence to the fixed point "
                            f"of a friction law: give friction.law and friction.fixed_point (not nu_s, nu_r); got "
                            f"law={f['law']!r}, fixed_point={f['fixed_point']!r}")


def experiment_friction(cfg: Mapping) -> tuple[str, float, float]:
    """``(law, nu_s, nu_r)`` of a validated experiment scene (from the fixed point when given)."""
    f = cfg["friction"]
    if f["law"] == "none":
        return "none", 0.0, 0.0
    if f["fixed_point"] is not None:
        from beachsim.flows import critical_friction
        nu_s, nu_r = critical_friction(*f["fixed_point"], law=f["law"])
        return f["law"], nu_s, nu_r
    return f["law"], float(f["nu_s"]), float(f["nu_r"])


# ------------------------------------------------------------------ running experiment scenes
_TRAJ_VARS = ("u1", "u2", "u3", "y1", "y2", "y3")
_PER_RUN_ATTRS = ("status", "t_sphere", "n_relabel", "z1", "z2", "z3", "b0", "c0", "t_end", "nfev")


def pack_runs(runs: Mapping[str, "xr.Dataset"], attrs: Mapping | None = None) -> "xr.Dataset":
    """Stack trajectories of different lengths into one Dataset over ``(run, sample)``.

    ``time`` becomes a variable over (run, sample); samples past a run's end
    are NaN. Attributes that differ between runs become variables over ``run``.
    """
    import numpy as np
    import xarray as xr

    names = list(runs)
    n = max(ds.sizes["time"] for ds in runs.values())
    data = {}
    for v in ("time",) + _TRAJ_VARS:
        arr = np.full((len(names), n), np.nan)
        for i, ds in enumerate(runs.values()):
            vals = ds[v].values
            arr[i, :vals.size] = vals
        src = next(iter(runs.values()))[v]
        data[v] = (("run", "sample"), arr, dict(src.attrs))
    data["n_samples"] = ("run", np.array([ds.sizes["time"] for ds in runs.values()]), {"units": "1"})
    first = next(iter(runs.values())).attrs
    for a in _PER_RUN_ATTRS:
        if a in first:
            vals = [ds.attrs.get(a) for ds in runs.values()]
            data[a] = ("run", np.array(vals, dtype=object if isinstance(vals[0], str) else float))
    out = xr.Dataset(data, coords={"run": ("run", np.array(names, dtype=object))})
    common = {k: v for k, v in first.items() if k not in _PER_RUN_ATTRS}
    out.attrs.update(common)
    out.attrs.update(attrs or {})
    return out


def unpack_runs(ds: "xr.Dataset") -> dict[str, "xr.Dataset"]:
    """Inverse of :func:`pack_runs`: one time-series Dataset per run, attributes restored."""
    import xarray as xr

    out = {}
    for i, name in enumerate(ds.run.values):
        n = int(ds.n_samples.values[i])
        t = ds.time.values[i, :n]
        d = xr.Dataset({v: ("time", ds[v].values[i, :n], dict(ds[v].attrs)) for v in _TRAJ_VARS},
                       coords={"time": ("time", t, dict(ds.time.attrs))})
        d.attrs.update(ds.attrs)
        for a in _PER_RUN_ATTRS:
            if a in ds:
                val = ds[a].values[i]
                d.attrs[a] = val if isinstance(val, str) else float(val)
        out[str(name)] = d
    return out


def run_experiment(scene: Scene, *, progress=None, stop=None) -> "xr.Dataset":
    """Run an experiment scene; returns its Dataset (parameters and seed in the attributes).

    Parameters
    ----------
    scene : Scene
        From :func:`load_scene`, ``kind`` in :data:`EXPERIMENT_KINDS`.
    progress : callable, optional
        Called as ``progress(done, total)`` after each unit of work (a trajectory, a run).
    stop : callable, optional
        Returns True when the run should stop early; the Dataset then holds
        the units completed so far and ``interrupted = 1`` in its attributes.
    """
    from beachsim import __version__, flows

    cfg = scene.config
    kind = cfg["experiment"]["kind"]
    law, nu_s, nu_r = experiment_friction(cfg)
    attrs = {"scene": scene.name, "experiment_kind": kind, "title": cfg["experiment"].get("title") or scene.name,
             "config": json.dumps(cfg), "seed": int(cfg["experiment"]["seed"]), "interrupted": 0,
             "beachsim_version": __version__, "Conventions": "CF-1.10",
             "references": "G. Domokos and G. W. Gibbons, The evolution of pebble size and shape in space and time",
             "nu_s": nu_s, "nu_r": nu_r, "law": law}
    if kind == "sigma_sweep":
        return _run_sigma_sweep(scene, attrs, law, nu_s, nu_r, progress=progress, stop=stop)
    y0s = cfg["pebbles"]["y0"]
    names = cfg["pebbles"]["names"] or [f"run_{k}" for k in range(len(y0s))]
    runs = {}
    for k, (name, y0) in enumerate(zip(names, y0s)):
        if stop is not None and stop():
            attrs["interrupted"] = 1
            break
        common = dict(nu_s=nu_s, nu_r=nu_r, law=law, method=cfg["experiment"]["method"], rtol=cfg["experiment"]["rtol"])
        if kind == "steady_state":
            zs = cfg["abrader"]["z"]
            runs[name] = flows.steady_state(y0, zs[k] if len(zs) > 1 else zs[0], **common)
        else:
            runs[name] = flows.self_dual(y0, **common)
        if progress is not None:
            progress(k + 1, len(y0s))
    if not runs:
        raise ScenarioError(f"{scene.name}: stopped before the first trajectory finished; nothing to write")
    return pack_runs(runs, attrs)


def _run_sigma_sweep(scene, attrs, law, nu_s, nu_r, *, progress=None, stop=None):
    """The Fig. 8 experiment: :func:`beachsim.markov_experiments.sigma_sweep`, one sigma at a time."""
    import xarray as xr

    try:
        from beachsim.markov_experiments import sigma_sweep
    except ImportError as e:
        raise ScenarioError(f"{scene.name}: the sigma sweep needs the multi-body process (beachsim.markov): "
                            f"{e}") from None
    cfg = scene.config
    sw = cfg["sweep"]
    seed = int(cfg["experiment"]["seed"])
    seeds = [seed + k for k in range(sw["n_seeds"])]
    parts = []
    for k, sigma in enumerate(sw["sigmas"]):
        if stop is not None and stop():
            attrs["interrupted"] = 1
            break
        parts.append(sigma_sweep([sigma], seeds, sigma_rule=sw["sigma_rule"], tau=sw["tau"],
                                 target=tuple(cfg["friction"]["fixed_point"]), law=law, n=sw["n_pebbles"],
                                 dt=sw["dt"]))
        if progress is not None:
            progress(k + 1, len(sw["sigmas"]))
    if not parts:
        raise ScenarioError(f"{scene.name}: stopped before the first sigma finished; nothing to write")
    ds = xr.concat(parts, "sigma", combine_attrs="override")
    ds["sigma"].attrs.update(units="1", long_name="omission threshold on |log(y3_i / y3_j)| (inf: none)")
    ds["metric"].attrs.update(units="1", long_name=f"mean distance to the fixed point at shape time tau = "
                                                   f"{sw['tau']:g}")
    ds.attrs.update(attrs)
    return ds


# ------------------------------------------------------------------ documentation
def experiment_schema_markdown(heading_level: int = 3) -> str:
    """:data:`EXPERIMENT_SCHEMA` as Markdown tables (key, type, default, unit, allowed, used by, description)."""
    head = "#" * heading_level
    parts = [f"{head} Experiment kinds\n\n| kind | what it runs |\n|---|---|\n" +
             "\n".join(f"| `{k}` | {v} |" for k, v in EXPERIMENT_KINDS.items())]
    for sec, keys in EXPERIMENT_SCHEMA.items():
        rows = ["| key | type | default | unit | allowed | used by | description |", "|---|---|---|---|---|---|---|"]
        for name, k in keys.items():
            default = "(required)" if k.required else "(derived)" if k.default is None else repr(k.default)
            rows.append(f"| `{sec}.{name}` | {k.type} | {default} | {k.unit} | {k.allowed()} | "
                        f"{', '.join(k.kinds) or 'all'} | {k.doc} |")
        parts.append(f"{head} [{sec}]\n\n" + "\n".join(rows))
    return "\n\n".join(parts) + "\n"


def schema_markdown(*, experiment: bool = False, heading_level: int = 3) -> str:
    """The beach-scene schema (from :mod:`beachsim.model.schema`) or the experiment schema as Markdown."""
    if experiment:
        return experiment_schema_markdown(heading_level)
    from beachsim.model.schema import schema_markdown as beach_markdown

    return beach_markdown(heading_level)


def scene_comment(path: str | os.PathLike) -> str:
    """The leading comment block of a scene file as one paragraph (without ``#``)."""
    out = []
    for line in Path(path).read_text(encoding="utf-8").splitlines():
        s = line.strip()
        if not s.startswith("#"):
            break
        out.append(s.lstrip("#").strip())
    return " ".join(w for w in " ".join(out[1:]).split())


def scale_up_hint(path: str | os.PathLike) -> str:
    """The "Scale up: ..." sentence of a scene's leading comment, if any."""
    m = re.search(r"Scale up:\s*(.*)", scene_comment(path))
    return m.group(1).strip() if m else ""


def shipped_scenes_markdown() -> str:
    """Table of the shipped scenes: name, kind, what it shows, how to scale it up."""
    rows = ["| scene | kind | what it shows | scale up |", "|---|---|---|---|"]
    for name, kind, desc in list_scenes():
        hint = scale_up_hint(scenario_dir() / f"{name}.toml").replace("|", "/")
        rows.append(f"| `{name}` | {kind} | {desc} | {hint} |")
    return "\n".join(rows) + "\n"


#: generated blocks of docs/scenarios.md: name -> generator
DOC_BLOCKS = {
    "shipped_scenes": shipped_scenes_markdown,
    "beach_schema": lambda: schema_markdown(heading_level=3),
    "experiment_schema": lambda: schema_markdown(experiment=True, heading_level=3),
}


def update_doc(path: str | os.PathLike, *, check: bool = False) -> bool:
    """Rewrite the generated blocks of a Markdown file (``docs/scenarios.md``) from the schemas.

    A block is the text between ``<!-- generated: NAME -->`` and
    ``<!-- end generated: NAME -->`` for NAME in :data:`DOC_BLOCKS`; the rest
    of the file (the hand-written parts) is kept. Returns True when the file
    changed (or, with ``check``, would change; then nothing is written).
    """
    p = Path(path)
    text = p.read_text(encoding="utf-8")
    new = text
    for name, make in DOC_BLOCKS.items():
        begin, end = f"<!-- generated: {name} -->", f"<!-- end generated: {name} -->"
        if begin not in new or end not in new:
            raise ScenarioError(f"{p}: missing the markers {begin} ... {end}")
        head, rest = new.split(begin, 1)
        _, tail = rest.split(end, 1)
        new = f"{head}{begin}\n\n{make().strip()}\n\n{end}{tail}"
    if new != text and not check:
        p.write_text(new, encoding="utf-8")
    return new != text
