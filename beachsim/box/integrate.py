"""Time integration of the deterministic box flows: one interface, several schemes.

Schemes
-------
``"euler"`` (the paper's recursion) and ``"rk4"`` are fixed-step and compiled;
``"DOP853"``, ``"RK45"``, ``"Radau"``, ``"LSODA"`` (and the other
``scipy.integrate.solve_ivp`` methods) are adaptive and call the compiled
right-hand side.

Flows (``mode``)
----------------
0 steady state (abrader frozen, eq steady / yf_stat), 1 self-dual (the
abrader is the pebble itself, eq selfdual / yf_self), 2 two-body (both evolve,
eqs yf_box3D, zf_box3D).

The state is the six half-axes ``(u1, u2, u3, v1, v2, v3)`` in mm of the pebble
and its abrader. Events: a pebble *vanishes* when its smallest half-axis falls
below ``sand_size`` (terminal); the pebble *reaches the sphere* when
``1 - u_min / u_max < sphere_tol`` (recorded; terminal only if asked); an axis
*overtakes* another (the box is relabelled, counted).
"""
from __future__ import annotations

import math

import numba
import numpy as np

from beachsim.box.unified import box_coefficients, max_relative_rate, pair_rates, sort3, unified_rates_any
from beachsim.config.options import ADAPTIVE_METHODS, PAIR_SCHEMES

_jit = numba.njit(cache=True)

FIXED_SCHEMES = {name: code for code, name in enumerate(PAIR_SCHEMES)}
ADAPTIVE_SCHEMES = ADAPTIVE_METHODS
MODES = {"steady_state": 0, "self_dual": 1, "two_body": 2}

# status codes of the compiled fixed-step loop
ST_T_END, ST_VANISHED, ST_STEP_TOO_LARGE, ST_SPHERE = 0, 1, 2, 3
STATUS_NAMES = {ST_T_END: "t_end", ST_VANISHED: "vanished",
                ST_STEP_TOO_LARGE: "step_too_large", ST_SPHERE: "sphere"}


class StepTooLargeError(ValueError):
    """A fixed time step would make the integration unstable (axis change too large)."""


@_jit
def flow_rhs(mode, s0, s1, s2, s3, s4, s5, b0, c0, nu_s, nu_r, law):
    """Right-hand side of the flow ``mode`` for the state ``s`` (mm per unit time)."""
    if mode == 0:
        d0, d1, d2 = unified_rates_any(s0, s1, s2, b0, c0, nu_s, nu_r, law)
        return d0, d1, d2, 0.0, 0.0, 0.0
    if mode == 1:
        b, c = box_coefficients(s0, s1, s2)
        d0, d1, d2 = unified_rates_any(s0, s1, s2, b, c, nu_s, nu_r, law)
        return d0, d1, d2, d0, d1, d2
    return pair_rates(s0, s1, s2, s3, s4, s5, nu_s, nu_r, law)


@_jit
def flow_rhs_array(mode, s, b0, c0, nu_s, nu_r, law):
    """Array version of :func:`flow_rhs` for scipy's solvers."""
    r = flow_rhs(mode, s[0], s[1], s[2], s[3], s[4], s[5], b0, c0, nu_s, nu_r, law)
    out = np.empty(6)
    for i in range(6):
        out[i] = r[i]
    return out


@_jit
def _stage(s, k, h):
    out = np.empty(6)
    for i in range(6):
        out[i] = s[i] + h * k[i]
    return out


@_jit
def _rhs(mode, s, b0, c0, nu_s, nu_r, law):
    return flow_rhs_array(mode, s, b0, c0, nu_s, nu_r, law)


@_jit
def fixed_step_integrate(mode, state0, b0, c0, nu_s, nu_r, law, scheme, dt, t_end,
                         record_every, sand, max_rel, sphere_tol, stop_at_sphere):
    """Compiled fixed-step loop (Euler or RK4) with events.

    Returns ``(times, states, n_rec, status, t_sphere, n_relabel, fail_rate)``:
    recorded times and states (the first ``n_rec`` rows are valid), the
    stop status (``ST_*``), the first time the sphere was reached (NaN if
    never), the number of relabelling events and, when the step was too large,
    the relative rate (1/time) at the failing state.
    """
    n_steps = int(math.ceil(t_end / dt - 1e-12))
    n_max = n_steps // record_every + 3
    times = np.empty(n_max)
    states = np.empty((n_max, 6))
    s = state0.copy()
    t = 0.0
    times[0] = 0.0
    states[0] = s
    n_rec = 1
    n_relabel = 0
    t_sphere = 0.0 if 1.0 - s[0] / s[2] < sphere_tol else np.nan
    status = ST_T_END
    fail_rate = 0.0
    evolve_z = mode == 2
    for step in range(n_steps):
        h = min(dt, t_end - t)
        k1 = _rhs(mode, s, b0, c0, nu_s, nu_r, law)
        if scheme == 0:
            new = _stage(s, k1, h)
        else:
            k2 = _rhs(mode, _stage(s, k1, 0.5 * h), b0, c0, nu_s, nu_r, law)
            k3 = _rhs(mode, _stage(s, k2, 0.5 * h), b0, c0, nu_s, nu_r, law)
            k4 = _rhs(mode, _stage(s, k3, h), b0, c0, nu_s, nu_r, law)
            new = np.empty(6)
            for i in range(6):
                new[i] = s[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
        # stability: every evolving half-axis finite, positive, bounded relative change
        ok = True
        n_check = 6 if evolve_z else 3
        for i in range(n_check):
            if not math.isfinite(new[i]) or new[i] <= 0.0 or abs(new[i] - s[i]) > max_rel * s[i]:
                ok = False
        if not ok:
            fail_rate = max(max_relative_rate(s[0], s[1], s[2], k1[0], k1[1], k1[2]),
                            max_relative_rate(s[3], s[4], s[5], k1[3], k1[4], k1[5]))
            status = ST_STEP_TOO_LARGE
            break
        # relabel: re-sort each box (u1 <= u2 <= u3)
        a0, a1, a2 = sort3(new[0], new[1], new[2])
        if a0 != new[0] or a1 != new[1]:
            n_relabel += 1
        new[0], new[1], new[2] = a0, a1, a2
        if mode == 1:
            new[3], new[4], new[5] = a0, a1, a2
        elif mode == 2:
            e0, e1, e2 = sort3(new[3], new[4], new[5])
            if e0 != new[3] or e1 != new[4]:
                n_relabel += 1
            new[3], new[4], new[5] = e0, e1, e2
        s = new
        t = t + h if step < n_steps - 1 else t_end
        vanished = s[0] < sand or (evolve_z and s[3] < sand)
        at_sphere = 1.0 - s[0] / s[2] < sphere_tol
        if at_sphere and math.isnan(t_sphere):
            t_sphere = t
        last = vanished or (at_sphere and stop_at_sphere) or step == n_steps - 1
        if (step + 1) % record_every == 0 or last:
            times[n_rec] = t
            states[n_rec] = s
            n_rec += 1
        if vanished:
            status = ST_VANISHED
            break
        if at_sphere and stop_at_sphere:
            status = ST_SPHERE
            break
    return times, states, n_rec, status, t_sphere, n_relabel, fail_rate


def adaptive_integrate(mode, state0, b0, c0, nu_s, nu_r, law, method, t_end, *,
                       rtol, atol, sand, sphere_tol, stop_at_sphere, t_eval=None, max_step=np.inf):
    """Integrate with ``scipy.integrate.solve_ivp`` and the compiled right-hand side.

    Returns the same tuple as :func:`fixed_step_integrate` (``fail_rate`` is 0)
    plus the solver's number of right-hand-side evaluations. When the solver stops because the
    step falls below the time resolution at an extinction (remaining lifetime below 1e-9 of
    ``t``), the pebble is reported as vanished at that state (its smallest axis may then still
    be above ``sand``).
    """
    from scipy.integrate import solve_ivp

    args = (int(mode), float(b0), float(c0), float(nu_s), float(nu_r), int(law))

    def fun(t, s):
        return flow_rhs_array(args[0], s, *args[1:])

    def vanish_y(t, s):
        return min(s[0], s[1], s[2]) - sand

    def vanish_z(t, s):
        return min(s[3], s[4], s[5]) - sand

    def sphere(t, s):
        return (1.0 - min(s[0], s[1], s[2]) / max(s[0], s[1], s[2])) - sphere_tol

    def overtake_12(t, s):
        return s[1] - s[0]

    def overtake_23(t, s):
        return s[2] - s[1]

    vanish_y.terminal = True
    vanish_z.terminal = True
    sphere.terminal = bool(stop_at_sphere)
    sphere.direction = -1.0
    events = [vanish_y, sphere, overtake_12, overtake_23]
    if mode == 2:
        events.append(vanish_z)
    # a trial stage beyond a vanishing axis can give NaN; the solver rejects that step
    # and shrinks it, so the warning is noise (accepted states are checked finite later)
    with np.errstate(invalid="ignore", divide="ignore"):
        sol = solve_ivp(fun, (0.0, float(t_end)), np.asarray(state0, dtype=float), method=method,
                        rtol=rtol, atol=atol, events=events, t_eval=t_eval, max_step=max_step)
    times = np.asarray(sol.t, dtype=float)
    # with t_eval, sol.y is an empty list when the run ends before the first requested time
    states = np.asarray(sol.y, dtype=float).reshape(6, -1).T.copy()
    if len(times) == 0 or times[0] > 0.0:
        # the initial state is always part of the trajectory
        times = np.concatenate([[0.0], times])
        states = np.vstack([np.asarray(state0, dtype=float)[None, :], states])
    underflow = False
    if sol.status == -1:
        # Near extinction the remaining lifetime u/|du| ~ u^3/c can drop below the spacing
        # of double-precision times: the pebble is gone within the time resolution.
        last = states[-1]
        k = flow_rhs_array(int(mode), last, *args[1:])
        rate = max(max_relative_rate(last[0], last[1], last[2], k[0], k[1], k[2]),
                   max_relative_rate(last[3], last[4], last[5], k[3], k[4], k[5]))
        if 1.0 / rate < 1e-9 * max(times[-1], 1.0):
            underflow = True
        else:
            raise RuntimeError(f"solve_ivp({method}) failed at t={times[-1]:.6g}: {sol.message}")
    # append terminal event states that t_eval may have skipped
    ev_t = [te for te in sol.t_events]
    status = ST_T_END
    term_idx = [0, 4] if mode == 2 else [0]
    for i in term_idx:
        if len(ev_t[i]):
            status = ST_VANISHED
            if times[-1] < ev_t[i][0]:
                times = np.append(times, ev_t[i][0])
                states = np.vstack([states, sol.y_events[i][0]])
    if underflow:
        status = ST_VANISHED
    if stop_at_sphere and len(ev_t[1]) and status == ST_T_END:
        status = ST_SPHERE
    t_sphere = float(ev_t[1][0]) if len(ev_t[1]) else np.nan
    if sphere(0.0, np.asarray(state0, dtype=float)) < 0:
        t_sphere = 0.0
    n_relabel = len(ev_t[2]) + len(ev_t[3])
    # relabel: sort each box at the recorded times
    states[:, :3] = np.sort(states[:, :3], axis=1)
    states[:, 3:] = np.sort(states[:, 3:], axis=1)
    return times, states, len(times), status, t_sphere, n_relabel, 0.0, sol.nfev
