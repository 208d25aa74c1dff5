"""Scene files: TOML reading, ``--set`` overrides, validation, and the paper's experiments.

A *scene* is a TOML file in ``scenarios/`` (read with :mod:`tomllib`). Two
kinds exist:

* **beach scenes** (the default): the configuration of the agent-based beach
  model, validated by :func:`beachsim.beach.schema.validate_config` (the
  model's one declarative schema) and run by :class:`beachsim.beach.Beach`;
* **experiment scenes**: a top-level ``[experiment]`` table naming one of the
  paper's deterministic or multi-body experiments (``kind`` in
  :data:`EXPERIMENT_KINDS`), validated by :data:`EXPERIMENT_SCHEMA` here.

Each kind is an object of :data:`beachsim.scenes.kinds.SCENE_KINDS`, which
recognises, validates and seeds its scenes (:class:`beachsim.scenes.kinds.SceneKind`).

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
import os
import re
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path

from beachsim.scenes.files import ScenarioError, describe, key_line, read_toml, resolve_scene, scenario_dir, \
    shipped_scenes
from beachsim.scenes.kinds import SceneKind, kind_for
from beachsim.scenes.overrides import apply_override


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
        The kind the scene is listed and reported as: ``"beach"`` or the
        experiment kind (``scene_kind.label``).
    config : dict
        The validated configuration with defaults filled in.
    overrides : list of str
        The ``KEY=VALUE`` overrides applied, in order.
    description : str
        One line from the file's leading comment.
    processes : dict
        User process classes (name -> class) the beach scene was validated with
        (run it with ``Beach(scene.config, processes=scene.processes)``).
    memory : beachsim.beach.memory.MemoryEstimate or None
        A beach scene's memory estimate (checked against the available memory).
    ensemble : dict
        The validated ``[ensemble]`` section of a beach scene (``members``,
        ``sweep``; defaults when absent), see
        :mod:`beachsim.scenes.ensemble_schema`; not part of ``config``.
    scene_kind : beachsim.scenes.kinds.SceneKind
        The kind object (from :data:`beachsim.scenes.kinds.SCENE_KINDS`) that
        validated the scene and that runs, writes and summarises it (default:
        the kind that claims ``config``).
    """

    name: str
    path: Path | None
    kind: str
    config: dict
    overrides: list[str] = field(default_factory=list)
    description: str = ""
    processes: dict = field(default_factory=dict)
    memory: object = None
    ensemble: dict = field(default_factory=lambda: {"members": 1, "sweep": {}})
    scene_kind: SceneKind | None = None

    def __post_init__(self):
        if self.scene_kind is None:
            self.scene_kind = kind_for(self.config)


def scene_kind(raw: Mapping) -> str:
    """The kind label of a parsed scene: ``"beach"`` or the experiment kind named in ``[experiment]``."""
    return kind_for(raw).label(raw)


def _validate(raw: dict, source: str, path: Path | None, processes=None) -> tuple[SceneKind, str, dict, dict]:
    kind = kind_for(raw)
    try:
        return (kind, kind.label(raw)) + kind.validate(raw, source, processes)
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


def load_scene(scene: str | os.PathLike | Mapping, overrides: Iterable[str] = (), *, seed: int | None = None,
               name: str | None = None, processes: dict | None = None) -> Scene:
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
    processes : dict, optional
        User process classes (name -> class) a beach scene may list, with
        their parameter sections (:class:`beachsim.beach.Process`).

    Raises
    ------
    ScenarioError
        One-line message naming the file (and line) or override, the key, the
        value and the allowed range.
    """
    if isinstance(scene, Mapping):
        path, raw, src = None, copy.deepcopy(dict(scene)), name or "<config>"
        raw = resolve_paths(raw, Path.cwd(), processes)  # a scene built in code: from the working directory
        name = name or "scene"
        desc = ""
    else:
        path = resolve_scene(scene)
        raw, src = read_toml(path), str(path)
        raw = resolve_paths(raw, path.parent, processes)
        name = name or path.stem
        desc = describe(path)
    ovs = list(overrides)
    if not ovs and seed is None:
        kind, label, cfg, ensemble = _validate(raw, src, path, processes)
    else:
        # the scene is judged with its overrides, validated once after all of them (the file alone may
        # lack what an override gives, friction.nu_s in the file and --set friction.nu_r; one override
        # alone may be inconsistent, a law before its coefficients); the file alone is validated only
        # when that fails, to tell the file's own error (with its line) from an override's
        try:
            kind = kind_for(raw)
        except ScenarioError:
            _validate(raw, src, path, processes)  # the file's own error
            raise
        base = raw
        if seed is not None:
            ovs.append(f"{kind.seed_key}={int(seed)}")
        for ov in ovs:
            raw = apply_override(raw, ov)
        raw = resolve_paths(raw, Path.cwd(), processes)  # a path given with --set: from the working directory
        try:
            kind, label, cfg, ensemble = _validate(raw, f"{src} with --set {' --set '.join(ovs)}", None, processes)
        except ScenarioError as e:
            key = getattr(e.__cause__, "key", None) or _error_key(str(e))
            mine = [ov for ov in ovs if key and re.match(re.escape(ov.split("=", 1)[0].strip()) + r"($|[.\[])", key)]
            if mine:  # an error on an overridden key names that override
                raise ScenarioError(str(e).replace(f"with --set {' --set '.join(ovs)}", f"with --set {mine[-1]}")) \
                    from e.__cause__
            try:
                _validate(base, src, path, processes)
            except ScenarioError as file_error:  # the file's own error (with its line), no override involved
                raise file_error from file_error.__cause__
            raise
    memory = kind.resources(cfg, f"{src} with --set {' --set '.join(ovs)}" if ovs else src, processes)
    return Scene(name=name, path=path, kind=label, config=cfg, overrides=ovs, description=desc,
                 processes=dict(processes or {}), memory=memory, ensemble=ensemble, scene_kind=kind)


def resolve_paths(raw: dict, base: Path, processes: dict | None = None) -> dict:
    """A scene with its file paths (keys of unit ``"path"``: ``forcing.file``, ``initial.from_csv``,
    ``supply.from_csv``, a user process's) made absolute, a relative one taken from ``base``.

    ``base`` is the scene file's folder (so a scene and its data files travel together), or the
    working directory for a scene given as a dict and for a path given with ``--set``. The absolute
    path is what ``config_json`` keeps, so a resumed run or ``Beach.from_dataset`` finds the file from
    any working directory. ``..`` is allowed: a scene may name any file its user can read (the rule
    and the reason are in docs/scenarios.md, "Files a scene reads"); ``~`` is not expanded.
    """
    from beachsim.beach.processes import PROCESSES  # the schemas (numba): not for beachsim list
    from beachsim.beach.schema import SCHEMA, build_schema

    schema = build_schema({**PROCESSES, **(processes or {})}) if processes else SCHEMA
    base = Path(os.path.abspath(base))
    for sec, keys in schema.items():
        if not (isinstance(keys, dict) and isinstance(raw.get(sec), dict)):
            continue
        for k, decl in keys.items():
            v = raw[sec].get(k)
            if decl.unit == "path" and isinstance(v, str) and v:
                if "\0" in v:  # os.stat would raise "embedded null byte", naming nothing
                    raise ScenarioError(f"{sec}.{k}: the path holds a NUL character, which no file name may "
                                        "hold; give the file's name")
                raw[sec][k] = os.path.join(base, v)  # an absolute v stays as it is
    return raw


def _error_key(msg: str) -> str | None:
    # "<source>: <dotted key>: <message>" (the form of every schema error)
    parts = msg.split(": ")
    return parts[1] if len(parts) > 2 and re.fullmatch(r"[A-Za-z0-9_.\-\[\]]+", parts[1]) else None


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


def apply_to_scene(scene: dict) -> dict:
    """Fill a raw scene's numerical settings from its ``accuracy`` key (beach or experiment scene).

    The target is the scene's kind: a beach scene's ``time.dt`` is
    :func:`beachsim.beach.schema.beach_time_step`; an experiment scene's keys
    are those of its kind (:data:`beachsim.scenes.experiment_schema.EXPERIMENT_TARGETS`).
    Explicit keys win; a scene without ``accuracy`` is returned unchanged (a copy).
    """
    from beachsim.scenes.experiment_schema import EXPERIMENT_TARGETS

    if not isinstance(scene, Mapping):
        raise ValueError(f"experiment.kind must be one of {sorted(EXPERIMENT_TARGETS)} for an accuracy level; "
                         f"got {None!r}")
    return kind_for(scene).accuracy(scene)
