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
           "apply_to_scene", "beach_time_step", "level_table", "mean_field_limit", "mean_field_rates",
           "mean_field_convergence_metric",
           "population_statistics",
           "BEACH_STATS", "shipped_beach_scene", "beach_final_pebbles", "beach_statistics", "paired_weak_errors"]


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
    beach_kdt : float
        Largest ``transport.restoring_rate * time.dt`` (dimensionless): the step of the transport's
        Euler update of the null-point drift; :func:`beach_time_step` caps ``beach_dt`` with it.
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
        markov_scheme="euler",
        markov_dt=1e-3,        # mean-y1 weak error ~6e-3 (5e-3 .. 7e-3 over the cases) at 1/10 of the cost
        markov_max_rel=0.1,    # splits are rare at dt <= 1e-3 (0.3 / 0.1 / 0.03 within 1e-3 at 3e-3)
        beach_scheme="euler",
        beach_dt=0.02,         # combined: mean y1 +4.9e-4, count within noise; 2x cheaper than 0.01
        beach_max_rel=0.1,     # combined at dt 0.04: 0.3 / 0.1 / 0.02 differ within the noise
        beach_splitting="lie",  # one transport call per step; Strang halves only the position error
        beach_kdt=0.1,         # restoring_rate * dt of the measured scenes (k = 5) at dt 0.02
        flow_method="DOP853",
        flow_rtol=1e-6,        # end-state error <= 7e-6, half the time of rtol 1e-10
    ),
    "balanced": Level(
        markov_scheme="euler",
        markov_dt=1e-4,        # the paper's step: mean-y1 weak error ~5e-4; late survivors -18 %
        markov_max_rel=0.1,
        beach_scheme="rk4",    # the shipped scenes' choice; removes the pair-step bias at 1.3x cost
        beach_dt=0.01,         # combined mean y1 1.3e-4 +- 0.9e-4; shape_grading x -0.015 m (Strang)
        beach_max_rel=0.05,    # the schema default; 1.02 sub-steps per pair at dt 0.01
        beach_splitting="strang",
        beach_kdt=0.05,
        flow_method="DOP853",
        flow_rtol=1e-10,       # end-state error <= 6e-10 (the flows' default)
    ),
    "reference": Level(
        markov_scheme="euler",
        markov_dt=1e-5,        # mean-y1 weak error ~5e-5; late survivors -1.5 of 43 (the slowest statistic)
        markov_max_rel=0.1,    # 0.3 / 0.1 / 0.03 at dt 1e-4: no difference beyond the noise
        beach_scheme="rk4",
        beach_dt=0.0025,       # every statistic within the noise of the dt 0.00125 reference; 5x balanced
        beach_max_rel=0.02,    # 1.17 sub-steps per pair at dt 0.01: keeps the split pairs accurate too
        beach_splitting="strang",
        beach_kdt=0.0125,
        flow_method="DOP853",
        flow_rtol=1e-12,       # at DOP853's round-off floor (error 2e-10 against rtol 1e-13)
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
    (:func:`scene_target`, :data:`TARGETS`) get the level's value; a beach
    scene's ``time.dt`` is :func:`beach_time_step` (the level's step, capped
    for fast abrasion or strong restoring drift). The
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
    target = scene_target(out)
    if target == "beach" and "time.dt" not in explicit:
        explicit["time.dt"] = beach_time_step(level, out)
        settings = resolve(level, target, **explicit)
        settings["overridden"].remove("time.dt")
    else:
        settings = resolve(level, target, **explicit)
    for dotted in keys:
        sec, key = dotted.split(".")
        section = out.setdefault(sec, {})
        if not isinstance(section, dict):
            raise ValueError(f"scene section {sec!r} must be a table (dict); got {section!r}")
        section[key] = settings[dotted]
    return out


def beach_time_step(level: str | None, scene: dict) -> float:
    """The level's ``time.dt`` for a raw beach scene (model time units).

    The level's ``beach_dt`` was measured on scenes with ``abrasion.rate = 1``
    and ``transport.restoring_rate = 5``. The two operators' dimensionless
    steps are the box time per step ``rate * dt`` and the transport's
    ``restoring_rate * dt``, so the step is capped to keep both at most what
    was measured: ``dt = min(beach_dt, beach_dt / rate, beach_kdt / restoring_rate)``
    (a term only when the scene runs that process, the null-point law for
    the transport term; keys the scene does not set take the schema's
    defaults). It is never enlarged.
    """
    from beachsim.model.schema import SCHEMA

    level = DEFAULT_LEVEL if level is None else level
    check_choice(level, "accuracy", LEVEL_NAMES)
    lv = LEVELS[level]

    def get(sec, key):
        v = scene.get(sec, {}).get(key) if isinstance(scene.get(sec), dict) else None
        return SCHEMA[sec][key].default if v is None else v

    procs = scene.get("processes", SCHEMA["processes"].default)
    dt = lv.beach_dt
    if "abrasion" in procs:
        rate = float(get("abrasion", "rate"))
        if rate > 1.0:
            dt = min(dt, lv.beach_dt / rate)
    if "transport" in procs and get("transport", "law") == "null_point":
        k = float(get("transport", "restoring_rate"))
        if k > 0.0:
            dt = min(dt, lv.beach_kdt / k)
    return dt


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
        for every pebble after ``t_stop``); ``tau``: ``(len(times), N)`` shape time
        ``integral dT / u3`` (time/mm, NaN as ``u``); ``alive``: ``(len(times), N)``
        bool; ``vanish_time``: ``(N,)`` (NaN if not vanished by the last time); ``t_stop``: population time at which
        fewer than two pebbles were left (inf if never); ``final_u`` ``(N, 3)`` and
        ``final_tau`` ``(N,)``: each pebble's state at vanishing, at ``t_stop`` or at
        the last time, whichever comes first.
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
    out_tau = np.full((t_out.size, n), np.nan)
    vanish = np.full(n, np.nan)
    active = np.arange(n)
    tau = np.zeros(n)
    t = 0.0
    t_stop = np.inf
    k_out = 0
    while k_out < t_out.size:
        m = active.size
        if m < 2:
            t_stop = t
            break
        buf = np.empty((m, 3))

        # state: the m half-axis triples, then the m shape times (d tau / dT = 1 / u3)
        def rhs(_t, x, m=m, buf=buf):
            uu = x[:3 * m].reshape(m, 3)
            mean_field_rates(uu, float(nu_s), float(nu_r), code, buf)
            r = np.concatenate([buf.ravel(), 1.0 / uu.max(axis=1)])
            # a trial stage far past a vanishing (stiff near extinction) can overflow: a huge finite
            # rate makes the solver reject and shrink that step instead of propagating inf/NaN
            bad = ~np.isfinite(r)
            if bad.any():
                r[bad] = -1e150
            return r

        def first_sand(_t, x, m=m):
            return float(np.min(x[:3 * m])) - sand_size

        first_sand.terminal = True
        first_sand.direction = -1
        x0 = np.concatenate([u[active].ravel(), tau[active]])
        sol = solve_ivp(rhs, (t, t_out[-1]), x0, method="DOP853", rtol=rtol, atol=atol, events=first_sand,
                        dense_output=True)
        if sol.status < 0:
            raise RuntimeError(f"mean-field integration failed at T={sol.t[-1]!r}: {sol.message}")
        t_end_seg = sol.t[-1]
        while k_out < t_out.size and t_out[k_out] <= t_end_seg:
            xs = sol.sol(t_out[k_out])
            state = np.sort(xs[:3 * m].reshape(m, 3), axis=1)
            if not (np.isfinite(xs).all() and (state > 0).all()):
                raise RuntimeError(f"mean-field integration produced a non-finite or non-positive state at "
                                   f"T={t_out[k_out]!r}; tighten rtol/atol")
            out_u[k_out, active] = state
            out_tau[k_out, active] = xs[3 * m:]
            k_out += 1
        if sol.status == 0:
            xe = sol.y[:, -1]
            u[active] = np.sort(xe[:3 * m].reshape(m, 3), axis=1)
            tau[active] = xe[3 * m:]
            break
        xe = sol.y[:, -1]
        x = xe[:3 * m].reshape(m, 3)
        gone = np.min(x, axis=1) <= sand_size * (1 + 1e-9)
        if not gone.any():  # pragma: no cover - the event is the minimum reaching sand_size
            gone[np.argmin(np.min(x, axis=1))] = True
        vanish[active[gone]] = t_end_seg
        u[active] = np.sort(x, axis=1)
        tau[active] = xe[3 * m:]
        active = active[~gone]
        t = t_end_seg
    alive = np.isfinite(out_u[:, :, 2])
    return {"u": out_u, "tau": out_tau, "alive": alive, "vanish_time": vanish, "t_stop": t_stop,
            "final_u": u, "final_tau": tau}


def mean_field_convergence_metric(y0, *, tau: float = 0.3, nu_s: float = 0.0, nu_r: float = 0.0,
                                  law: str = "friction10", target=(0.5, 0.8), sand_size: float = 1e-3,
                                  n_times: int = 4001) -> dict:
    """The ``dt -> 0`` limit of :func:`beachsim.markov.convergence_summary` (uncorrelated, no omission).

    Each pebble of :func:`mean_field_limit` is taken at the moment its own
    shape time reaches ``tau`` (time/mm; linear interpolation between
    ``n_times`` output times, as the process's measure does between records),
    and the measure is the mean distance of those ``(y1, y2)`` to ``target``
    over the pebbles that reached ``tau`` before vanishing. Every pebble has
    reached ``tau`` or vanished by ``T = tau * max(y3)`` (its size only falls).

    Returns
    -------
    dict
        ``metric``, ``n_reached``, ``n_vanished_before``, ``tau``.
    """
    from beachsim.metrics import shape_distance

    check_positive(tau, "tau")
    y = np.asarray(y0, dtype=float)
    ts = np.linspace(0.0, tau * float(np.max(y[:, 2])) * (1 + 1e-9), int(n_times))
    mf = mean_field_limit(y, ts, nu_s=nu_s, nu_r=nu_r, law=law, sand_size=sand_size)
    a1, a2 = [], []
    for p in range(y.shape[0]):
        ok = mf["alive"][:, p]
        # the state at leaving (or at the stop) is the last point, as in the process's measure
        tp = np.append(mf["tau"][ok, p], mf["final_tau"][p])
        up = np.vstack([mf["u"][ok, p], mf["final_u"][p]])
        if tp[-1] < tau:
            continue
        k = int(np.searchsorted(tp, tau))
        w = 1.0 if k == 0 else (tau - tp[k - 1]) / (tp[k] - tp[k - 1])
        st = up[k] if k == 0 else up[k - 1] + w * (up[k] - up[k - 1])
        a1.append(st[0] / st[2])
        a2.append(st[1] / st[2])
    n_reached = len(a1)
    return {"metric": shape_distance(np.array(a1), np.array(a2), target) if n_reached else float("nan"),
            "n_reached": n_reached, "n_vanished_before": int(y.shape[0] - n_reached), "tau": float(tau)}


def population_statistics(u) -> dict[str, float]:
    """Mean ``y1``, ``y2``, length ``2 u3`` (mm) and count of the finite rows of ``u`` (``(n, 3)``, mm)."""
    u = np.asarray(u, dtype=float)
    ok = np.isfinite(u).all(axis=1)
    v = np.sort(u[ok], axis=1)
    if v.shape[0] == 0:
        return {"mean_y1": np.nan, "mean_y2": np.nan, "mean_length": np.nan, "count": 0}
    return {"mean_y1": float(np.mean(v[:, 0] / v[:, 2])), "mean_y2": float(np.mean(v[:, 1] / v[:, 2])),
            "mean_length": float(np.mean(2.0 * v[:, 2])), "count": int(v.shape[0])}


# --------------------------------------------------------------------------- measuring a beach run
#: statistics of the active pebbles compared by :func:`paired_weak_errors`
BEACH_STATS = ("mean_y1", "mean_y2", "mean_length", "count", "mean_x", "grading")


def shipped_beach_scene(name: str, *, scale: float, seed: int, settings: dict,
                        t_end: float | None = None) -> dict:
    """A shipped beach scene (raw dict) prepared for accuracy measurements.

    ``scale`` times its pebbles (initial count and supply rate: the in-cell
    pairing makes the law of a pebble independent of the count), the given
    ``seed``, numerical ``settings`` (dotted keys, e.g. ``{"time.dt": 0.005}``),
    optionally another end time (model time units), and the cheapest output
    (totals at ``t = 0`` and ``t_end`` only).
    """
    from beachsim import scenarios

    check_positive(scale, "scale")
    raw = scenarios.read_toml(scenarios.resolve_scene(name))
    if "experiment" in raw:
        raise ValueError(f"scene {name!r} is an experiment scene, not a beach scene")
    raw["seed"] = int(seed)
    ini = raw.setdefault("initial", {})
    ini["count"] = max(2, int(round(ini.get("count", 10000) * scale)))
    if "supply" in raw.get("processes", []):
        raw.setdefault("supply", {})["rate"] = raw["supply"].get("rate", 100.0) * scale
    raw.setdefault("output", {}).update(diagnostics=["count"], snapshot_times=[])
    tm = raw.setdefault("time", {})
    if t_end is not None:
        tm["t_end"] = float(t_end)
    tm["output_every"] = 10**6  # t = 0 and t_end only
    for dotted, v in settings.items():
        sec, key = dotted.split(".")
        raw.setdefault(sec, {})[key] = v
    return raw


def beach_final_pebbles(scene: dict) -> tuple[dict[str, np.ndarray], float]:
    """Run a beach scene; the final active pebbles and the wall time of the run (s).

    Returns ``({"y1", "y2", "length" (mm), "x" (m), "substeps"}, wall)``;
    ``substeps`` is the run's mean number of sub-steps per pair update.
    """
    import time

    from beachsim.model import Beach

    b = Beach(scene)
    t0 = time.perf_counter()
    ds = b.run()
    wall = time.perf_counter() - t0
    p = b.pebbles()
    u3 = p["u3"]
    return {"y1": p["u1"] / u3, "y2": p["u2"] / u3, "length": 2.0 * u3, "x": p["x"],
            "substeps": float(ds.attrs.get("abrasion_mean_substeps", 0.0))}, wall


def beach_statistics(sample: dict) -> dict[str, float]:
    """:data:`BEACH_STATS` of a :func:`beach_final_pebbles` sample.

    Means of ``y1``, ``y2``, length (mm) and position ``x`` (m), the count, and
    the grading ``corr(x, ln length)`` (NaN with fewer than 3 pebbles or all at one x).
    """
    n = sample["x"].size
    if n == 0:
        return {**{k: float("nan") for k in BEACH_STATS}, "count": 0}
    grading = (float(np.corrcoef(sample["x"], np.log(sample["length"]))[0, 1])
               if n > 2 and np.ptp(sample["x"]) > 0 and np.ptp(sample["length"]) > 0 else float("nan"))
    return {"mean_y1": float(sample["y1"].mean()), "mean_y2": float(sample["y2"].mean()),
            "mean_length": float(sample["length"].mean()), "count": n, "mean_x": float(sample["x"].mean()),
            "grading": grading}


def paired_weak_errors(samples, refs) -> dict:
    """Weak errors of runs against references paired by seed.

    ``samples[k]`` and ``refs[k]`` are :func:`beach_final_pebbles` samples of
    the same scene and seed (hence the same initial population, whose
    sampling noise then cancels) at two numerical settings. Returns, for each
    of :data:`BEACH_STATS`, ``(mean difference, its standard error)`` over the
    pairs, and ``W1_y1``, ``W1_y2``, ``W1_length`` (mm), ``W1_x`` (m): the 1D
    Wasserstein distances between the pooled distributions.
    """
    from scipy.stats import wasserstein_distance

    if len(samples) != len(refs) or not samples:
        raise ValueError(f"samples and refs must be non-empty lists of equal length; got {len(samples)} "
                         f"and {len(refs)}")
    d = np.array([[beach_statistics(a)[s] - beach_statistics(b)[s] for s in BEACH_STATS]
                  for a, b in zip(samples, refs)], dtype=float)
    out: dict = {}
    for i, s in enumerate(BEACH_STATS):
        col = d[:, i][np.isfinite(d[:, i])]
        out[s] = (float(col.mean()) if col.size else float("nan"),
                  float(col.std(ddof=1) / np.sqrt(col.size)) if col.size > 1 else float("nan"))
    for v in ("y1", "y2", "length", "x"):
        a = np.concatenate([smp[v] for smp in samples])
        b = np.concatenate([smp[v] for smp in refs])
        out[f"W1_{v}"] = float(wasserstein_distance(a, b)) if a.size and b.size else float("nan")
    return out
