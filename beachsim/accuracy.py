"""Accuracy levels ("fast" | "balanced" | "reference") and the references they are measured against.

A level is a named choice of the numerical settings of a run: the pair
integrator, the sub-step limit ``max_rel_change``, the time step and, for the
beach model, the operator splitting. :func:`resolve` turns a level plus any
explicit settings into concrete settings (explicit settings win);
:func:`apply_to_scene` does the same for a beach-model scene, so a scene can
say ``accuracy = "fast"`` and still fix, say, ``time.dt`` itself.

Every number in :data:`LEVELS` is chosen from the measured weak errors and
costs of ``benchmarks/bench_weak_error.py`` (``docs/performance_weak_error.md``)
and the comment beside it quotes the measurement. What each level means and
what it costs on the shipped scenes is in ``docs/accuracy.md``.

The reference of the multi-body process is its ``dt -> 0`` limit, which is
deterministic (the random order of the pair updates averages out): every
pebble in the process is abraded by the mean of the other pebbles in the
process, :func:`mean_field_limit`. Because the unified flow is linear in the
abrader's coefficients ``(b, c)`` (collisional rates
``-(1 + 2 b H_i + c K_i)``, friction independent of the abrader), the mean of
the rates over the partners is the rate under the mean coefficients; the core
kernels are called with those, no rate is written here.

Units: half-axes and lengths in mm; time in the unit in which the Eikonal
speed is 1 mm per unit; relative steps in time/mm (shape time).
"""
from __future__ import annotations

import copy
from dataclasses import asdict, dataclass
from typing import Any

import numba
import numpy as np
from scipy.integrate import solve_ivp

from beachsim._validate import check_choice, check_in_range, check_positive, check_ratios
from beachsim.friction import law_code
from beachsim.unified import SCHEMES, box_coefficients, unified_rates_any

__all__ = ["Level", "LEVELS", "LEVEL_NAMES", "DEFAULT_LEVEL", "TARGETS", "resolve", "scene_target",
           "apply_to_scene", "level_table", "mean_field_limit", "mean_field_rates", "population_statistics"]


@dataclass(frozen=True)
class Level:
    """The numerical settings one accuracy level stands for.

    Attributes
    ----------
    markov_scheme : str
        Pair integrator of the multi-body process (``beachsim.markov.simulate(scheme=...)``).
    markov_dt : float
        Relative step of the multi-body process (``dt`` with ``dt_mode="relative"``), time/mm:
        the shape time advanced per pair update by a pebble of the typical size.
    markov_max_rel : float
        Sub-step limit of the multi-body process (``max_rel_change``), 1.
    beach_scheme : str
        Pair integrator of the beach model's abrasion (``abrasion.scheme``).
    beach_dt : float
        Time step of the beach model's splitting (``time.dt``), model time units.
    beach_max_rel : float
        Sub-step limit of the beach model's abrasion (``abrasion.max_rel_change``), 1.
    beach_splitting : str
        Operator splitting of transport and abrasion (``time.splitting``).
    flow_method : str
        Integrator of the deterministic flows (``beachsim.flows``, ``method``).
    flow_rtol : float
        Its relative tolerance (``rtol``).
    """

    markov_scheme: str
    markov_dt: float
    markov_max_rel: float
    beach_scheme: str
    beach_dt: float
    beach_max_rel: float
    beach_splitting: str
    flow_method: str
    flow_rtol: float


LEVEL_NAMES = ("fast", "balanced", "reference")
DEFAULT_LEVEL = "balanced"

#: the accuracy levels; the comments quote the measurements that chose each number
#: (benchmarks/bench_weak_error.py, docs/performance_weak_error.md)
LEVELS: dict[str, Level] = {
    "fast": Level(
        markov_scheme="euler",
        markov_dt=1e-3,
        markov_max_rel=0.1,
        beach_scheme="euler",
        beach_dt=0.02,
        beach_max_rel=0.1,
        beach_splitting="lie",
        flow_method="DOP853",
        flow_rtol=1e-6,
    ),
    "balanced": Level(
        markov_scheme="euler",
        markov_dt=1e-4,
        markov_max_rel=0.1,
        beach_scheme="euler",
        beach_dt=0.01,
        beach_max_rel=0.05,
        beach_splitting="strang",
        flow_method="DOP853",
        flow_rtol=1e-10,
    ),
    "reference": Level(
        markov_scheme="euler",
        markov_dt=1e-5,
        markov_max_rel=0.02,
        beach_scheme="rk4",
        beach_dt=0.0025,
        beach_max_rel=0.02,
        beach_splitting="strang",
        flow_method="DOP853",
        flow_rtol=1e-12,
    ),
}

#: target -> {setting key -> Level attribute}. ``markov`` and ``flows`` are keyword arguments of
#: ``beachsim.markov.simulate`` and of the ``beachsim.flows`` functions; the others are dotted keys
#: of a scene: ``beach`` the beach model's, ``flow_scene`` and ``sigma_sweep`` the experiment scenes'.
TARGETS: dict[str, dict[str, str]] = {
    "markov": {"scheme": "markov_scheme", "dt": "markov_dt", "max_rel_change": "markov_max_rel"},
    "flows": {"method": "flow_method", "rtol": "flow_rtol"},
    "beach": {"time.dt": "beach_dt", "time.splitting": "beach_splitting", "abrasion.scheme": "beach_scheme",
              "abrasion.max_rel_change": "beach_max_rel"},
    "flow_scene": {"experiment.method": "flow_method", "experiment.rtol": "flow_rtol"},
    "sigma_sweep": {"sweep.dt": "markov_dt"},
}
#: the experiment kinds of ``beachsim.scenarios`` and the target of their numerical settings
_EXPERIMENT_TARGETS = {"steady_state": "flow_scene", "self_dual": "flow_scene", "sigma_sweep": "sigma_sweep"}
_SPLITTINGS = ("lie", "strang")
_FLOW_METHODS = ("DOP853", "RK45", "RK23", "Radau", "BDF", "LSODA")


def _check_setting(key: str, value: Any) -> Any:
    """Validate one concrete setting (what the level or the caller gives); returns it normalised."""
    leaf = key.rsplit(".", 1)[-1]
    if leaf == "scheme":
        check_choice(value, key, SCHEMES)
        return value
    if leaf == "splitting":
        check_choice(value, key, _SPLITTINGS)
        return value
    if leaf == "method":
        check_choice(value, key, _FLOW_METHODS)
        return value
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ValueError(f"{key} must be a number; got {value!r}")
    value = float(value)
    if leaf == "dt":
        if not (np.isfinite(value) and value > 0):
            raise ValueError(f"{key} must be a finite number in (0, inf); got {value!r}")
        return value
    if leaf == "rtol":
        return check_in_range(value, key, 0.0, 1e-3, lo_open=True)
    if leaf == "max_rel_change":
        # the widest range any consumer accepts; the model's schema narrows it
        return check_in_range(value, key, 0.0, 1.0, lo_open=True, hi_open=True)
    raise ValueError(f"unknown setting {key!r}")  # pragma: no cover - keys come from TARGETS


def resolve(level: str | None = None, target: str = "markov", **explicit: Any) -> dict[str, Any]:
    """Concrete numerical settings of ``level`` for ``target``; explicit settings win.

    Parameters
    ----------
    level : {"fast", "balanced", "reference"} or None
        The accuracy level; None means :data:`DEFAULT_LEVEL`.
    target : {"markov", "flows", "beach", "flow_scene", "sigma_sweep"}
        Which settings (:data:`TARGETS`): ``"markov"`` gives ``scheme``, ``dt``
        (relative step, time/mm) and ``max_rel_change`` of
        :func:`beachsim.markov.simulate`; ``"flows"`` gives ``method`` and
        ``rtol`` of the :mod:`beachsim.flows` functions; ``"beach"`` the dotted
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
        out[k] = _check_setting(k, v)
    out["accuracy"] = level
    out["overridden"] = sorted(given)
    return out


def scene_target(scene: dict) -> str:
    """The :data:`TARGETS` entry of a raw scene: ``"beach"``, or that of its experiment kind."""
    exp = scene.get("experiment")
    if isinstance(exp, dict) and "kind" in exp:
        kind = exp["kind"]
        if kind not in _EXPERIMENT_TARGETS:
            raise ValueError(f"experiment.kind must be one of {sorted(_EXPERIMENT_TARGETS)} for an accuracy "
                             f"level; got {kind!r}")
        return _EXPERIMENT_TARGETS[kind]
    return "beach"


def apply_to_scene(scene: dict) -> dict:
    """Fill the numerical settings of a raw scene from its top-level ``accuracy`` key.

    Meant to run on the scene as written by the user (TOML parsed, overrides
    applied), *before* the schema's defaults are filled in, so that a key the
    user wrote is told apart from a default. Keys the scene sets itself are
    kept (explicit settings win); the other keys of the scene's target
    (:func:`scene_target`, :data:`TARGETS`) get the level's value. The
    ``accuracy`` key is kept, holding the level, so the model can write it to
    the output's attributes. A scene without ``accuracy`` is returned
    unchanged (a copy): its defaults stay those of the schema.

    Parameters
    ----------
    scene : dict
        Nested scene dict (``{"accuracy": "fast", "time": {"dt": ...}, ...}``).

    Returns
    -------
    dict
        A new scene dict.

    Raises
    ------
    ValueError
        Unknown level, or an explicit value of a controlled key out of range
        (the model's own validation then checks the whole scene).
    """
    if not isinstance(scene, dict):
        raise ValueError(f"scene must be a dict of sections; got {type(scene).__name__}")
    out = copy.deepcopy(scene)
    if out.get("accuracy") is None:
        return out
    level = out["accuracy"]
    keys = TARGETS[scene_target(out)]
    explicit = {}
    for dotted in keys:
        sec, key = dotted.split(".")
        section = out.get(sec)
        if isinstance(section, dict) and section.get(key) is not None:
            explicit[dotted] = section[key]
    settings = resolve(level, scene_target(out), **explicit)
    for dotted in keys:
        sec, key = dotted.split(".")
        section = out.setdefault(sec, {})
        if not isinstance(section, dict):
            raise ValueError(f"scene section {sec!r} must be a table (dict); got {section!r}")
        section[key] = settings[dotted]
    return out


def level_table() -> list[dict[str, Any]]:
    """The levels as a list of plain dicts (for documentation and attributes)."""
    return [dict(level=name, **asdict(LEVELS[name])) for name in LEVEL_NAMES]


# --------------------------------------------------------------------------- mean-field reference
@numba.njit(cache=True)
def mean_field_rates(u, nu_s, nu_r, law, out):
    """Rates of every pebble abraded by the mean of the *other* pebbles, mm per unit time.

    ``u`` is ``(n, 3)`` half-axes (mm, any order within a row), ``out`` the
    ``(n, 3)`` result. Pebble ``i`` gets F^u under the coefficients
    ``(sum_{j != i} b_j, sum_{j != i} c_j) / (n - 1)``: the expected rate of
    an update of ``i`` with a partner drawn uniformly among the others (F^u is
    linear in the abrader's ``(b, c)``).
    """
    n = u.shape[0]
    bs = np.empty(n)
    cs = np.empty(n)
    sb = 0.0
    sc = 0.0
    for i in range(n):
        bs[i], cs[i] = box_coefficients(u[i, 0], u[i, 1], u[i, 2])
        sb += bs[i]
        sc += cs[i]
    for i in range(n):
        b = (sb - bs[i]) / (n - 1)
        c = (sc - cs[i]) / (n - 1)
        d1, d2, d3 = unified_rates_any(u[i, 0], u[i, 1], u[i, 2], b, c, nu_s, nu_r, law)
        out[i, 0] = d1
        out[i, 1] = d2
        out[i, 2] = d3


def mean_field_limit(y0, times, *, nu_s: float = 0.0, nu_r: float = 0.0, law: str = "friction10",
                     sand_size: float = 1e-3, rtol: float = 1e-10, atol: float = 1e-13) -> dict[str, np.ndarray]:
    """The ``dt -> 0`` limit of the multi-body process with uncorrelated draws (no omission).

    Each pebble in the process follows ``du_i/dT = F^u(u_i; mean_{j != i} (b_j, c_j))``
    in the process's population time ``T`` (the ``time`` coordinate of
    :func:`beachsim.markov.simulate`: per unit of it, every pebble in the
    process is abraded for one time unit on average, by a partner drawn
    uniformly among the others). A pebble whose smallest half-axis reaches
    ``sand_size`` leaves, as in the process; with fewer than two pebbles left
    the limit stops (so does the process). Integrated by DOP853 between the
    vanishing events (located by the solver's event finder).

    Parameters
    ----------
    y0 : array_like, shape (N, 3)
        Rows ``(y1, y2, y3)``, ``0 < y1 <= y2 <= 1``, ``y3 > 0`` mm, ``N >= 2``.
    times : array_like
        Increasing population times >= 0 at which the state is returned (time units).
    nu_s, nu_r : float
        Friction coefficients, mm per unit time.
    law : str
        Friction law name (``beachsim.friction.FRICTION_LAWS``).
    sand_size : float
        Vanishing threshold of the smallest half-axis, mm.
    rtol, atol : float
        DOP853 tolerances (atol in mm).

    Returns
    -------
    dict
        ``u``: ``(len(times), N, 3)`` sorted half-axes (NaN once vanished, and
        for every pebble after ``t_stop``); ``alive``: ``(len(times), N)`` bool; ``vanish_time``: ``(N,)`` (NaN if
        not vanished by the last time); ``t_stop``: population time at which
        fewer than two pebbles were left (inf if never).
    """
    y = np.array(y0, dtype=float)
    if y.ndim != 2 or y.shape[1] != 3 or y.shape[0] < 2:
        raise ValueError(f"y0 must have shape (N, 3) with N >= 2; got shape {y.shape}")
    check_ratios(y[:, 0], y[:, 1], ("y0[:, 0] (y1)", "y0[:, 1] (y2)"))
    check_positive(y[:, 2], "y0[:, 2] (y3, mm)")
    t_out = np.atleast_1d(np.asarray(times, dtype=float))
    check_positive(t_out, "times", allow_zero=True)
    if np.any(np.diff(t_out) < 0):
        raise ValueError(f"times must be increasing; got {t_out!r}")
    check_positive(nu_s, "nu_s", allow_zero=True)
    check_positive(nu_r, "nu_r", allow_zero=True)
    check_positive(sand_size, "sand_size")
    code = law_code(law)
    n = y.shape[0]
    u = np.column_stack([y[:, 0] * y[:, 2], y[:, 1] * y[:, 2], y[:, 2]])
    if np.any(u[:, 0] < sand_size):
        raise ValueError(f"y0 holds a pebble that is already sand (y1*y3 < sand_size={sand_size!r} mm)")
    out_u = np.full((t_out.size, n, 3), np.nan)
    vanish = np.full(n, np.nan)
    active = np.arange(n)
    t = 0.0
    t_stop = np.inf
    k_out = 0
    while k_out < t_out.size:
        m = active.size
        if m < 2:
            t_stop = t
            break
        buf = np.empty((m, 3))

        def rhs(_t, x, m=m, buf=buf):
            mean_field_rates(x.reshape(m, 3), float(nu_s), float(nu_r), code, buf)
            return buf.ravel().copy()

        def first_sand(_t, x, m=m):
            return float(np.min(x.reshape(m, 3))) - sand_size

        first_sand.terminal = True
        first_sand.direction = -1
        sol = solve_ivp(rhs, (t, t_out[-1]), u[active].ravel(), method="DOP853", rtol=rtol, atol=atol,
                        events=first_sand, dense_output=True)
        if sol.status < 0:
            raise RuntimeError(f"mean-field integration failed at T={sol.t[-1]!r}: {sol.message}")
        t_end_seg = sol.t[-1]
        while k_out < t_out.size and t_out[k_out] <= t_end_seg:
            out_u[k_out, active] = np.sort(sol.sol(t_out[k_out]).reshape(m, 3), axis=1)
            k_out += 1
        if sol.status == 0:
            break
        x = sol.y[:, -1].reshape(m, 3)
        gone = np.min(x, axis=1) <= sand_size * (1 + 1e-9)
        if not gone.any():  # pragma: no cover - the event is the minimum reaching sand_size
            gone[np.argmin(np.min(x, axis=1))] = True
        vanish[active[gone]] = t_end_seg
        u[active] = x
        active = active[~gone]
        t = t_end_seg
    alive = np.isfinite(out_u[:, :, 2])
    return {"u": out_u, "alive": alive, "vanish_time": vanish, "t_stop": t_stop}


def population_statistics(u) -> dict[str, float]:
    """Mean ``y1``, ``y2``, length ``2 u3`` (mm) and count of the finite rows of ``u`` (``(n, 3)``, mm)."""
    u = np.asarray(u, dtype=float)
    ok = np.isfinite(u).all(axis=1)
    v = np.sort(u[ok], axis=1)
    if v.shape[0] == 0:
        return {"mean_y1": np.nan, "mean_y2": np.nan, "mean_length": np.nan, "count": 0}
    return {"mean_y1": float(np.mean(v[:, 0] / v[:, 2])), "mean_y2": float(np.mean(v[:, 1] / v[:, 2])),
            "mean_length": float(np.mean(2.0 * v[:, 2])), "count": int(v.shape[0])}
