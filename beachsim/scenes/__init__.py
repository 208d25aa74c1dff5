"""Scenes: scene files (TOML, ``--set`` overrides, shipped scenes), validation, experiment scenes, docs.

A *scene* is a TOML file in ``scenarios/``. Two kinds exist: **beach
scenes** (the default), the configuration of the agent-based beach model,
validated by :func:`beachsim.beach.schema.validate_config`; and
**experiment scenes**, with a top-level ``[experiment]`` table naming one of
the paper's experiments, validated by
:func:`beachsim.scenes.experiment_schema.validate_experiment`. Both use the
one :class:`beachsim.config.keys.Key` checker. Errors are
:class:`ScenarioError` naming the file (and line), the key, the value and
the allowed range. Nothing is run or written before a scene validates.

Modules: ``files``, ``overrides``, ``load``, ``kinds`` (the scene kinds), ``experiment_schema``, ``ensemble_schema``
(the ``[ensemble]`` section),
``attrs`` (configuration stored in output files), ``measure`` (accuracy
measurements of beach runs), ``docs`` (generated documentation).
"""
from beachsim.scenes.attrs import config_from_attrs, friction_of
from beachsim.scenes.docs import (
    DOC_BLOCKS, scale_up_hint, scene_comment, schema_markdown, shipped_scenes_markdown, update_doc,
)
from beachsim.scenes.ensemble_schema import ENSEMBLE_SCHEMA, Case, parse_sweep, sweep_cases
from beachsim.scenes.experiment_schema import (
    EXPERIMENT_KINDS, EXPERIMENT_SCHEMA, EXPERIMENT_TARGETS, experiment_friction, validate_experiment,
)
from beachsim.scenes.files import (
    SCENARIO_DIR, ScenarioError, describe, key_line, read_toml, resolve_scene, scenario_dir, shipped_scenes,
)
from beachsim.scenes.kinds import SCENE_KINDS, BeachScene, ExperimentScene, SceneKind, kind_for, register_kind
from beachsim.scenes.load import Scene, apply_to_scene, list_scenes, load_scene, scene_kind
from beachsim.scenes.overrides import apply_override, parse_override

__all__ = ["Scene", "ScenarioError", "SceneKind", "SCENE_KINDS", "BeachScene", "ExperimentScene", "kind_for",
           "register_kind", "load_scene", "list_scenes", "scene_kind", "apply_to_scene",
           "read_toml", "resolve_scene", "scenario_dir", "shipped_scenes", "describe", "key_line", "SCENARIO_DIR",
           "parse_override", "apply_override", "config_from_attrs", "friction_of", "EXPERIMENT_KINDS",
           "EXPERIMENT_SCHEMA", "EXPERIMENT_TARGETS", "experiment_friction", "validate_experiment",
           "schema_markdown", "scene_comment", "ENSEMBLE_SCHEMA", "Case", "parse_sweep", "sweep_cases", "scale_up_hint", "shipped_scenes_markdown", "update_doc", "DOC_BLOCKS"]
