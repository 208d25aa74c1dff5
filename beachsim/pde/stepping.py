"""IMEX ARS(2,2,2) time stepping with a linear implicit stabiliser and an adaptive step.

The semi-discrete PDE is ``du/dt = N(u)`` for the spectral coefficients
``u = (a_lm)`` of the support or radial function. Near a sphere of radius
``R`` the flow linearises to ``du_l/dt = D (2 - l (l + 1)) u_l`` with the
diffusivity ``D = b / R^2 + c / R^3``; at a sharp tip ``D`` is large and the
explicit step limit ``~ 1 / (D L^2)`` falls to about 1e-7 time units. The
stabilised splitting

    du/dt = [N(u) - A u] + A u,     A_l = -D_ref max(l (l + 1) - 2, 0),

treats ``A u`` implicitly (it is diagonal in ``l``, so the implicit solve
is a division) and the rest explicitly, with ``D_ref = safety * d_max`` the
largest linearised diffusivity on the grid at the start of the step
(:class:`beachsim.pde.status.RhsInfo`). For the model problem
``u' = -a lambda u`` the scheme is stable for every step when
``D_ref >= a`` (checked in ``tests/pde/test_pde_stepping.py``). Degrees 0 and 1
(size and translation) are not stabilised, so a sphere is advanced by the
explicit second-order part alone.

ARS(2,2,2) (Ascher, Ruuth & Spiteri 1997) with ``g = 1 - 1/sqrt(2)``,
``d = 1 - 1/(2 g)``::

    U2 = (u + dt g F(u)) / (1 - dt g A)
    U3 = (u + dt (d F(u) + (1 - d) F(U2)) + dt (1 - g) A U2) / (1 - dt g A)
    u_new = U3                      (F = N - A u; stiffly accurate)

Step size: ``dt = dt_factor * min(R_min / v)`` over the grid (``R_min``
the smaller principal radius of curvature, ``v`` the normal speed), i.e. a
fixed fraction of the time in which the sharpest feature moves by its own
radius; steps are shortened to land exactly on output times and on the
stop size. A step whose stage or result is not convex (or not star-shaped)
is retried with half the step; persistent failure raises
:class:`~beachsim.pde.status.ConvexityLostError` or
:class:`~beachsim.pde.status.StarShapeLostError`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from beachsim.pde.status import (ConvexityLostError, PDEError, RhsInfo, ST_NONCONVEX, ST_NOT_STAR,
                                 StarShapeLostError)

GAMMA = 1.0 - 1.0 / math.sqrt(2.0)
DELTA = 1.0 - 1.0 / (2.0 * GAMMA)


def stabiliser_eigenvalues(l: np.ndarray) -> np.ndarray:
    """``-max(l (l + 1) - 2, 0)`` per coefficient: the operator ``A / D_ref``."""
    lf = l.astype(float)
    return -np.maximum(lf * (lf + 1.0) - 2.0, 0.0)


#: modes with dt * D_ref * l (l + 1) below this are left explicit (see _stabiliser)
Z_EXPLICIT = 1.5


def _stabiliser(a_full, dt):
    """Per-mode implicit operator for the step ``dt`` from the full stabiliser ``a_full <= 0``.

    With ``Z = -dt a_full`` the largest stiffness a mode can have, the
    operator is ``-max(Z - Z_EXPLICIT, 0) / dt``: modes that the explicit
    second-order part integrates stably (``Z <= 2`` for real negative
    eigenvalues) carry no stabiliser, and so none of its splitting error, while
    for stiffer modes the damping exceeds the minimum the scalar model
    ``u' = -a lambda u`` needs for every ``0 <= a <= D_ref``.
    """
    z = -dt * a_full
    return -np.maximum(z - Z_EXPLICIT, 0.0) / dt


def ars222_step(u, n_u, dt, rhs, a_eig):
    """One ARS(2,2,2) step from ``u`` with ``N(u) = n_u`` and implicit diagonal operator ``a_eig``.

    Returns ``(u_new, None)``, or ``(None, info)`` when the stage state fails
    (``info`` from ``rhs``).
    """
    f1 = n_u - a_eig * u
    den = 1.0 - dt * GAMMA * a_eig
    u2 = (u + dt * GAMMA * f1) / den
    n2, info = rhs(u2)
    if n2 is None:
        return None, info
    f2 = n2 - a_eig * u2
    return (u + dt * (DELTA * f1 + (1.0 - DELTA) * f2) + dt * (1.0 - GAMMA) * a_eig * u2) / den, None


@dataclass
class RunResult:
    """Recorded states of a run."""

    times: list = field(default_factory=list)
    states: list = field(default_factory=list)
    infos: list = field(default_factory=list)
    dts: list = field(default_factory=list)
    steps: list = field(default_factory=list)
    status: str = "t_end"
    message: str = ""
    n_steps: int = 0
    n_rejected: int = 0


def _failure(info: RhsInfo, t: float, dt: float, rep_name: str, friction: bool = False) -> PDEError:
    where = np.array2string(np.asarray(info.where), precision=3)
    if info.status == ST_NONCONVEX:
        why = ("Sliding friction (eq slidingassumption: f decreases with R) flattens the face nearest the "
               "centroid and then digs into it, sooner for larger n and weaker b, c; this is the PDE's own "
               "behaviour, not a numerical failure, if it persists when degree is raised. "
               if friction else "")
        return ConvexityLostError(
            f"convexity lost near t={t:.6g} (the step was halved down to {dt:.3g}): a principal radius of "
            f"curvature is {info.min_radius:.3g} mm (not positive) at direction {where} in the {rep_name} "
            f"representation. {why}Otherwise the degree is too low for the shape (see the tail_energy "
            "diagnostic) or the shape has developed an edge: raise degree, or stop earlier (t_end, "
            "stop_fraction, on_failure='stop').")
    if info.status == ST_NOT_STAR:
        return StarShapeLostError(
            f"the body stopped being star-shaped about its centroid near t={t:.6g} (direction {where}): "
            "the radial function is not positive or the surface is tangent to a ray from the centroid. "
            "Raise degree, or use representation='support' for collisional flow.")
    return PDEError(f"right-hand side failed near t={t:.6g} with status {info.status}")


def integrate(rep, u0, *, t_out, t_end, dt_factor, size_of, stop_size=None, safety=1.1,
              max_steps=1_000_000, max_halvings=12, post_step=None, on_record=None,
              size_lower_bound=None, on_failure="raise", friction=False,
              record_steps=None) -> RunResult:
    """Advance ``u0`` with ARS(2,2,2), recording at the times ``t_out``.

    Parameters
    ----------
    rep : SupportRep or RadialRep
        Provides ``rhs(u) -> (N(u) or None, RhsInfo)`` and ``grid.l``.
    u0 : numpy.ndarray
        Initial coefficients (complex).
    t_out : array_like
        Increasing output times in ``(0, t_end]``, landed on exactly (the
        initial and the final state are always recorded).
    record_steps : int, optional
        Also record after every this many accepted steps.
    t_end : float
        Last time, time units.
    dt_factor : float
        Step as a fraction of the smallest ``R_min / v``.
    size_of : callable
        ``size_of(u)`` -> body size (mm) compared with ``stop_size``.
    size_lower_bound : callable, optional
        A cheap ``size_lower_bound(u) <= size_of(u)``; the exact size is only
        computed when the bound is at or below ``stop_size``.
    on_failure : {"raise", "stop"}
        On loss of convexity or star shape raise the error, or end the run
        there (``status`` "convexity_lost" / "star_shape_lost", ``message`` set).
    friction : bool
        Only changes the wording of the convexity error.
    stop_size : float, optional
        Stop (landing exactly, by the secant method on the last step) when the size reaches this.
    safety : float
        ``D_ref = safety * d_max``.
    max_steps, max_halvings : int
        Limits on accepted steps and on successive step halvings.
    post_step : callable, optional
        ``post_step(u) -> u`` after every accepted step (re-centring).
    on_record : callable, optional
        ``on_record(t, u) -> dict`` extra information stored per record.
    """
    a_unit = stabiliser_eigenvalues(rep.grid.l)
    res = RunResult()
    u = u0
    n_u, info = rep.rhs(u)
    if n_u is None:
        raise _failure(info, 0.0, 0.0, rep.name)
    t = 0.0
    t_out = [float(x) for x in t_out if 0.0 < x <= t_end]
    if not t_out or t_out[-1] < t_end:
        t_out.append(float(t_end))
    k_out = 0

    def record(tt, uu, ii, dt):
        res.times.append(tt)
        res.states.append(uu.copy() if on_record is None else on_record(tt, uu))
        res.infos.append(ii)
        res.dts.append(dt)
        res.steps.append(res.n_steps)

    record(0.0, u, info, np.nan)
    last_dt = np.nan
    while True:
        if res.n_steps >= max_steps:
            raise PDEError(f"max_steps={max_steps} reached at t={t:.6g} (step {last_dt:.3g}); "
                           "raise max_steps or dt_factor, or lower the degree")
        t_target = t_out[k_out]
        dt = dt_factor * info.t_scale
        landing = False
        if t + dt >= t_target - 1e-12 * max(1.0, abs(t_target)):
            dt, landing = t_target - t, True
        elif t + 2.0 * dt > t_target:
            dt = 0.5 * (t_target - t)   # two equal steps instead of a sliver
        a_full = safety * info.d_max * a_unit
        fail = None
        for _ in range(max_halvings + 1):
            a_eig = _stabiliser(a_full, dt)
            u_new, fail = ars222_step(u, n_u, dt, rep.rhs, a_eig)
            if fail is None:
                n_new, info_new = rep.rhs(u_new)
                if n_new is not None:
                    break
                fail = info_new
            res.n_rejected += 1
            dt *= 0.5
            landing = False
        else:
            err = _failure(fail, t, dt, rep.name, friction)
            if on_failure == "stop":
                res.status = "convexity_lost" if isinstance(err, ConvexityLostError) else "star_shape_lost"
                res.message = str(err)
                return res
            raise err
        if dt < 1e-13 * max(t_end, 1e-300):
            raise PDEError(f"the time step collapsed to {dt:.3g} at t={t:.6g}: the body is vanishing "
                           "(use stop_fraction) or the shape is singular")
        stopped = False
        if stop_size is not None and (size_lower_bound is None or size_lower_bound(u_new) <= stop_size):
            s_new = size_of(u_new)
            if s_new <= stop_size:
                u_new, n_new, info_new, dt = _land_on_size(rep, u, n_u, dt, a_eig, size_of, stop_size,
                                                           size_of(u), s_new)
                stopped = True
                landing = False
        if post_step is not None and not stopped:
            u_pp = post_step(u_new)
            if u_pp is not u_new:
                u_new = u_pp
                n_new, info_new = rep.rhs(u_new)
                if n_new is None:
                    raise _failure(info_new, t + dt, dt, rep.name)
        t = t_target if landing else t + dt
        u, n_u, info = u_new, n_new, info_new
        res.n_steps += 1
        last_dt = dt
        if stopped:
            res.status = "stop_fraction"
            record(t, u, info, dt)
            return res
        if landing:
            record(t, u, info, dt)
            k_out += 1
            if k_out >= len(t_out):
                res.status = "t_end"
                return res
        elif record_steps is not None and res.n_steps % record_steps == 0:
            record(t, u, info, dt)


def _land_on_size(rep, u, n_u, dt, a_eig, size_of, stop_size, s0, s1, tol=1e-10):
    """Secant / regula falsi on the step so the size after it equals ``stop_size``."""
    lo, f_lo = 0.0, s0 - stop_size
    hi, f_hi = dt, s1 - stop_size
    best = None
    side = 0
    for _ in range(40):
        d = hi - f_hi * (hi - lo) / (f_hi - f_lo)
        if not (lo < d < hi):
            d = 0.5 * (lo + hi)
        u_try, fail = ars222_step(u, n_u, d, rep.rhs, a_eig)
        n_try, info_try = (None, fail) if fail is not None else rep.rhs(u_try)
        if n_try is None:
            hi = d     # a failed (non-convex) trial is treated as overshooting
            continue
        f = size_of(u_try) - stop_size
        best = (u_try, n_try, info_try, d)
        if abs(f) <= tol * stop_size:
            break
        # Illinois variant of regula falsi: halve the retained end's value to avoid stagnation
        if f > 0.0:
            lo, f_lo = d, f
            if side == 1:
                f_hi *= 0.5
            side = 1
        else:
            hi, f_hi = d, f
            if side == -1:
                f_lo *= 0.5
            side = -1
    if best is None:
        raise PDEError("could not land on the stop size")
    return best
