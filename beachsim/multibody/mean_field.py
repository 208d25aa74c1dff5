"""The ``dt -> 0`` limit of the multi-body process: every pebble abraded by the mean of the others.

The reference the accuracy levels of the multi-body process are measured
against (``docs/accuracy.md``). The limit is deterministic (the random order
of the pair updates averages out). Because the unified flow is linear in the
abrader's coefficients ``(b, c)`` (collisional rates ``-(1 + 2 b H_i + c K_i)``,
friction independent of the abrader), the mean of the rates over the
partners is the rate under the mean coefficients; the core kernels are
called with those, no rate is written here.

Units: half-axes and lengths in mm; time in the unit in which the Eikonal
speed is 1 mm per unit; shape time in time/mm.
"""
from __future__ import annotations

import numba
import numpy as np
from scipy.integrate import solve_ivp

from beachsim.box.friction import law_code
from beachsim.box.metrics import shape_distance
from beachsim.box.unified import box_coefficients, unified_rates_any
from beachsim.config.options import PAPER_FIXED_POINT
from beachsim.config.values import check_positive, check_ratios

__all__ = ["mean_field_rates", "mean_field_limit", "mean_field_convergence_metric", "population_statistics"]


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
    :func:`beachsim.multibody.process.simulate`: per unit of it, every pebble in the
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
        Friction law name (``beachsim.box.friction.FRICTION_LAWS``).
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
                                  law: str = "friction10", target=PAPER_FIXED_POINT, sand_size: float = 1e-3,
                                  n_times: int = 4001) -> dict:
    """The ``dt -> 0`` limit of :func:`beachsim.multibody.measures.convergence_summary` (uncorrelated, no omission).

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


