"""Accuracy levels ("fast" | "balanced" | "reference") and the references they are measured against.

A level is a named choice of the numerical settings of a run: the pair
integrator, the sub-step limit ``max_rel_change``, the time step and, for the
beach model, the operator splitting. :func:`resolve` turns a level plus any
explicit settings into concrete settings (explicit settings win);
:func:`apply_level` does the same for a scene (the beach model and the
experiment scenes call it with their target), so a scene can
say ``accuracy = "fast"`` and still fix, say, ``time.dt`` itself.

Every number in :data:`LEVELS` is chosen from the measured weak errors and
costs of ``benchmarks/bench_weak_error.py`` (``docs/performance_weak_error.md``)
and the comment beside it quotes the measurement. What each level means and
what it costs on the shipped scenes is in ``docs/accuracy.md``.

The references the levels are measured against live with the models
(:mod:`beachsim.multibody.mean_field` for the multi-body process,
:mod:`beachsim.scenes.measure` for the beach); this module is configuration
only and imports nothing above :mod:`beachsim.config`.

Units: half-axes and lengths in mm; time in the unit in which the Eikonal
speed is 1 mm per unit; relative steps in time/mm (shape time).
"""
from __future__ import annotations

import copy
from dataclasses import asdict, dataclass
from typing import Any, Callable

from beachsim.config.keys import ConfigError, Key
from beachsim.config.options import ADAPTIVE_METHODS, PAIR_SCHEMES, SPLITTINGS
from beachsim.config.values import check_choice

__all__ = ["Level", "LEVELS", "LEVEL_NAMES", "DEFAULT_LEVEL", "TARGETS", "SETTINGS", "resolve", "apply_level",
           "level_table"]


@dataclass(frozen=True)
class Level:
    """The numerical settings one accuracy level stands for.

    Attributes
    ----------
    multibody_scheme : str
        Pair integrator of the multi-body process (``beachsim.multibody.process.simulate(scheme=...)``).
    multibody_dt : float
        Relative step of the multi-body process (``dt`` with ``dt_mode="relative"``), time/mm:
        the shape time advanced per pair update by a pebble of the typical size.
    multibody_max_rel : float
        Sub-step limit of the multi-body process (``max_rel_change``), 1.
    beach_scheme : str
        Pair integrator of the beach model's abrasion (``abrasion.scheme``).
    beach_dt : float
        Time step of the beach model's splitting (``time.dt``), model time units.
    beach_max_rel : float
        Sub-step limit of the beach model's abrasion (``abrasion.max_rel_change``), 1.
    beach_splitting : str
        Operator splitting of transport and abrasion (``time.splitting``).
    beach_kdt : float
        Largest ``transport.restoring_rate * time.dt`` (dimensionless): the step of the transport's
        Euler update of the null-point drift; :func:`beach_time_step` caps ``beach_dt`` with it.
    flow_method : str
        Integrator of the deterministic flows (``beachsim.box.flows``, ``method``).
    flow_rtol : float
        Its relative tolerance (``rtol``).
    """

    multibody_scheme: str
    multibody_dt: float
    multibody_max_rel: float
    beach_scheme: str
    beach_dt: float
    beach_max_rel: float
    beach_splitting: str
    beach_kdt: float
    flow_method: str
    flow_rtol: float


LEVEL_NAMES = ("fast", "balanced", "reference")
DEFAULT_LEVEL = "balanced"

# The numbers below come from benchmarks/bench_weak_error.py (full run, docs/performance_weak_error.md).
# Multi-body process (64 pebbles, 64 seeds, weak error against the dt -> 0 mean-field limit):
#   the weak error is first order (observed 1.05) before sizes spread, ~5 x relative dt in mean y1;
#   once pebbles vanish it converges more slowly (order ~0.5: the update-order noise is amplified by
#   the size instability), e.g. survivors at T = 0.7 of the Fig. 8 start: -15 of 43 at dt 1e-3,
#   -7.9 at 1e-4, -1.5 at 1e-5. RK4 pair steps scale the mean-y1 error by 0.4-0.85 but make the mean
#   length error larger (collisional, dt 1e-3: 5.3e-2 against 4.4e-3 mm) and cost 1.5-2.5x: no
#   uniform gain, so every level is Euler.
#   max_rel_change 0.3 / 0.1 / 0.03 at dt 1e-4: identical within the noise (splits happen only near
#   extinction); at dt 1e-2 it matters (mean y1 error 1.8e-2 / 7.6e-3 / 3.2e-3), irrelevant at <= 1e-3.
# Beach model (shipped scenes at 1/10 of their pebbles, 6 seeds, against dt 0.00125 Strang):
#   combined, mean y1: Lie 1.1e-3 / 4.9e-4 / 1.0e-4 at dt 0.04 / 0.02 / 0.01 (order ~1); pebble count
#   +7.3 of 665 at 0.04, within noise (+-2) at <= 0.02; shape_grading mean x: Lie -0.125 / -0.081 /
#   -0.042 m, Strang -0.062 / -0.040 / -0.015 m at 0.04 / 0.02 / 0.01 (Strang halves the splitting
#   error; it stays first order because the transport step is Euler). RK4 at dt 0.02 removes the
#   combined mean-y1 bias (4.1e-4 -> 0 +- 2e-4) at 1.3x the cost of Euler. Below dt 0.005 every
#   statistic is within the noise (~1e-4 in mean y1).
# Flows (shipped flow scenes, against DOP853 rtol 1e-13): end-state error 6.6e-6 / 5.8e-10 / 2.2e-10 at
#   rtol 1e-6 / 1e-10 / 1e-12, wall 0.03 / 0.05 / 0.06 s (rtol 1e-12 is at DOP853's round-off floor).
LEVELS: dict[str, Level] = {
    "fast": Level(
        multibody_scheme="euler",
        multibody_dt=1e-3,        # mean-y1 weak error ~6e-3 (5e-3 .. 7e-3 over the cases) at 1/10 of the cost
        multibody_max_rel=0.1,    # splits are rare at dt <= 1e-3 (0.3 / 0.1 / 0.03 within 1e-3 at 3e-3)
        beach_scheme="euler",
        beach_dt=0.02,         # combined: mean y1 +4.9e-4, count within noise; 2x cheaper than 0.01
        beach_max_rel=0.1,     # combined at dt 0.04: 0.3 / 0.1 / 0.02 differ within the noise
        beach_splitting="lie",  # one transport call per step; Strang halves only the position error
        beach_kdt=0.1,         # restoring_rate * dt of the measured scenes (k = 5) at dt 0.02
        flow_method="DOP853",
        flow_rtol=1e-6,        # end-state error <= 7e-6, half the time of rtol 1e-10
    ),
    "balanced": Level(
        multibody_scheme="euler",
        multibody_dt=1e-4,        # the paper's step: mean-y1 weak error ~5e-4; late survivors -18 %
        multibody_max_rel=0.1,
        beach_scheme="rk4",    # the shipped scenes' choice; removes the pair-step bias at 1.3x cost
        beach_dt=0.01,         # combined mean y1 1.3e-4 +- 0.9e-4; shape_grading x -0.015 m (Strang)
        beach_max_rel=0.05,    # the schema default; 1.02 sub-steps per pair at dt 0.01
        beach_splitting="strang",
        beach_kdt=0.05,
        flow_method="DOP853",
        flow_rtol=1e-10,       # end-state error <= 6e-10 (the flows' default)
    ),
    "reference": Level(
        multibody_scheme="euler",
        multibody_dt=1e-5,        # mean-y1 weak error ~5e-5; late survivors -1.5 of 43 (the slowest statistic)
        multibody_max_rel=0.1,    # 0.3 / 0.1 / 0.03 at dt 1e-4: no difference beyond the noise
        beach_scheme="rk4",
        beach_dt=0.0025,       # every statistic within the noise of the dt 0.00125 reference; 5x balanced
        beach_max_rel=0.02,    # 1.17 sub-steps per pair at dt 0.01: keeps the split pairs accurate too
        beach_splitting="strang",
        beach_kdt=0.0125,
        flow_method="DOP853",
        flow_rtol=1e-12,       # at DOP853's round-off floor (error 2e-10 against rtol 1e-13)
    ),
}

#: target -> {setting key -> Level attribute}. ``multibody`` and ``flows`` are keyword arguments of
#: ``beachsim.multibody.process.simulate`` and of the ``beachsim.box.flows`` functions; the others are dotted keys
#: of a scene: ``beach`` the beach model's, ``flow_scene`` and ``sigma_sweep`` the experiment scenes'.
TARGETS: dict[str, dict[str, str]] = {
    "multibody": {"scheme": "multibody_scheme", "dt": "multibody_dt", "max_rel_change": "multibody_max_rel"},
    "flows": {"method": "flow_method", "rtol": "flow_rtol"},
    "beach": {"time.dt": "beach_dt", "time.splitting": "beach_splitting", "abrasion.scheme": "beach_scheme",
              "abrasion.max_rel_change": "beach_max_rel"},
    "flow_scene": {"experiment.method": "flow_method", "experiment.rtol": "flow_rtol"},
    "sigma_sweep": {"sweep.dt": "multibody_dt"},
}
#: the declaration of every setting a level controls, by its last name (one checker for all;
#: max_rel_change takes the widest range any consumer accepts, the beach schema narrows it)
SETTINGS: dict[str, Key] = {
    "scheme": Key("str", None, "-", "pair integrator", choices=PAIR_SCHEMES),
    "splitting": Key("str", None, "-", "operator splitting", choices=SPLITTINGS),
    "method": Key("str", None, "-", "flow integrator", choices=ADAPTIVE_METHODS),
    "dt": Key("float", None, "time unit", "time step", lo=0.0, lo_open=True),
    "rtol": Key("float", None, "1", "relative tolerance", lo=0.0, hi=1e-3, lo_open=True),
    "max_rel_change": Key("float", None, "1", "sub-step limit", lo=0.0, hi=1.0, lo_open=True, hi_open=True),
}


def _check_setting(key: str, value: Any, level: str) -> Any:
    """Validate one concrete setting (what the level or the caller gives); returns it normalised."""
    return SETTINGS[key.rsplit(".", 1)[-1]].check(value, key, f"accuracy {level!r}")


#: earlier names of targets, still accepted (with a DeprecationWarning)
OLD_TARGETS = {"markov": "multibody"}


def resolve(level: str | None = None, target: str = "multibody", **explicit: Any) -> dict[str, Any]:
    """Concrete numerical settings of ``level`` for ``target``; explicit settings win.

    Parameters
    ----------
    level : {"fast", "balanced", "reference"} or None
        The accuracy level; None means :data:`DEFAULT_LEVEL`.
    target : {"multibody", "flows", "beach", "flow_scene", "sigma_sweep"}
        Which settings (:data:`TARGETS`): ``"multibody"`` (formerly ``"markov"``) gives ``scheme``, ``dt``
        (relative step, time/mm) and ``max_rel_change`` of
        :func:`beachsim.multibody.process.simulate`; ``"flows"`` gives ``method`` and
        ``rtol`` of the :mod:`beachsim.box.flows` functions; ``"beach"`` the dotted
        scene keys ``time.dt`` (model time units), ``time.splitting``,
        ``abrasion.scheme``, ``abrasion.max_rel_change``; ``"flow_scene"`` and
        ``"sigma_sweep"`` those of the experiment scenes.
    **explicit
        Settings given by the user (keys as above; dotted keys through a dict:
        ``resolve("fast", "beach", **{"time.dt": 0.005})``). None means "not given".

    Returns
    -------
    dict
        Every key of the target with its value, plus ``"accuracy"`` (the level)
        and ``"overridden"`` (sorted keys whose value came from ``explicit``).

    Raises
    ------
    ValueError
        Unknown level, target or key, or a value outside its allowed range
        (the message names the key, the value and the allowed values).
    """
    level = DEFAULT_LEVEL if level is None else level
    check_choice(level, "accuracy", LEVEL_NAMES)
    if target in OLD_TARGETS:
        import warnings

        warnings.warn(f"accuracy target {target!r} is now {OLD_TARGETS[target]!r}", DeprecationWarning, stacklevel=2)
        target = OLD_TARGETS[target]
    check_choice(target, "target", tuple(TARGETS))
    keys = TARGETS[target]
    for k in explicit:
        if k not in keys:
            raise ValueError(f"{k!r} is not a setting an accuracy level controls for target {target!r}; "
                             f"allowed keys: {sorted(keys)}")
    lv = LEVELS[level]
    out: dict[str, Any] = {}
    given = []
    for k, attr in keys.items():
        v = explicit.get(k)
        if v is None:
            v = getattr(lv, attr)
        else:
            given.append(k)
        out[k] = _check_setting(k, v, level)
    out["accuracy"] = level
    out["overridden"] = sorted(given)
    return out


def level_table() -> list[dict[str, Any]]:
    """The levels as a list of plain dicts (for documentation and attributes)."""
    return [dict(level=name, **asdict(LEVELS[name])) for name in LEVEL_NAMES]


def apply_level(scene: dict, target: str, *, time_step: Callable[[str, dict], float] | None = None,
                source: str | None = None) -> dict:
    """Fill the numerical settings of a raw scene from its top-level ``accuracy`` key.

    Meant to run on the scene as written by the user (TOML parsed, overrides
    applied), *before* the schema's defaults are filled in, so that a key the
    user wrote is told apart from a default. Keys the scene sets itself are
    kept (explicit settings win); the other keys of ``target``
    (:data:`TARGETS`) get the level's value. The ``accuracy`` key is kept,
    holding the level, so the model can write it to the output's attributes.
    A scene without ``accuracy`` is returned unchanged (a copy).

    Parameters
    ----------
    scene : dict
        Nested scene dict (``{"accuracy": "fast", "time": {"dt": ...}, ...}``).
    target : str
        The :data:`TARGETS` entry of the scene (the beach model says ``"beach"``,
        an experiment scene the target of its kind).
    time_step : callable, optional
        ``time_step(level, scene) -> dt`` when the scene does not set ``time.dt``
        (the beach model caps the level's step by its own rates); the value is
        not counted as overridden.
    source : str, optional
        Where the scene came from: errors are then :class:`~beachsim.config.keys.ConfigError`
        naming it and the key (``accuracy`` for a bad level).

    Raises
    ------
    ValueError
        Unknown level, or an explicit value of a controlled key out of range.
    """
    if source is None:
        return _apply_level(scene, target, time_step)
    try:
        return _apply_level(scene, target, time_step)
    except ConfigError as e:  # a setting's error: name the scene's source instead of the level
        raise ConfigError(source, e.key, str(e).split(": ", 2)[-1]) from None
    except ValueError as e:
        raise ConfigError(source, "accuracy", str(e)) from None


def _apply_level(scene, target, time_step):
    if not isinstance(scene, dict):
        raise ValueError(f"scene must be a dict of sections; got {type(scene).__name__}")
    out = copy.deepcopy(scene)
    if out.get("accuracy") is None:
        return out
    level = out["accuracy"]
    check_choice(level, "accuracy", LEVEL_NAMES)
    keys = TARGETS[target]
    explicit = {}
    for dotted in keys:
        sec, key = dotted.split(".")
        section = out.get(sec)
        if isinstance(section, dict) and section.get(key) is not None:
            explicit[dotted] = section[key]
    derived = time_step is not None and "time.dt" in keys and "time.dt" not in explicit
    if derived:
        explicit["time.dt"] = time_step(level, out)
    settings = resolve(level, target, **explicit)
    if derived:
        settings["overridden"].remove("time.dt")
    for dotted in keys:
        sec, key = dotted.split(".")
        section = out.setdefault(sec, {})
        if not isinstance(section, dict):
            raise ValueError(f"scene section {sec!r} must be a table (dict); got {section!r}")
        section[key] = settings[dotted]
    return out
