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
        msg = str(e)
        if path is not None:
            m = re.search(r"key '?([A-Za-z0-9_.\-]+)'?", msg)
            line = key_line(path, m.group(1)) if m else None
            if line is not None and f"{path}:" not in msg:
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
    for ov in ovs:
        raw = apply_override(raw, ov)
        kind, cfg = _validate(raw, f"{src} with --set {ov}", None)
    return Scene(name=name, path=path, kind=kind, config=cfg, overrides=ovs, description=desc)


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
    for key in ("config", "scene_config", "configuration"):
        v = attrs.get(key)
        if isinstance(v, str):
            try:
                d = json.loads(v)
            except json.JSONDecodeError:
                continue
            if isinstance(d, dict):
                return d
    return None


def _flatten(d: Mapping, prefix: str = "") -> dict[str, Any]:
    out = {}
    for k, v in d.items():
        key = f"{prefix}{k}"
        if isinstance(v, Mapping):
            out.update(_flatten(v, key + "."))
        else:
            out[key] = v
    return out


def friction_of(attrs: Mapping) -> tuple[str, float, float] | None:
    """``(law, nu_s, nu_r)`` of the scene that wrote a file, or None without friction.

    Reads the stored configuration (any section holding keys ``law``,
    ``nu_s``, ``nu_r``), or, for the deterministic-flow files, the ``law``,
    ``nu_s``, ``nu_r`` attributes themselves.
    """
    from beachsim.friction import FRICTION_LAWS

    cfg = config_from_attrs(attrs)
    flat = _flatten(cfg) if cfg is not None else dict(attrs)
    law = next((v for k, v in flat.items() if k.split(".")[-1] == "law" and v in FRICTION_LAWS), None)
    nus = [v for k, v in flat.items() if k.split(".")[-1] == "nu_s"]
    nur = [v for k, v in flat.items() if k.split(".")[-1] == "nu_r"]
    enabled = [v for k, v in flat.items() if k.split(".")[-1] == "enabled" and k.split(".")[0] == "friction"]
    if law is None or law == "none" or not nus or not nur or (enabled and not enabled[0]):
        return None
    try:
        nu_s, nu_r = float(nus[0]), float(nur[0])
    except (TypeError, ValueError):
        return None
    if nu_s == 0 and nu_r == 0:
        return None
    return str(law), nu_s, nu_r
