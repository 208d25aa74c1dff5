"""The paper's deterministic-flow figures: Fig. 1, 2a, 3 and 5, computed from the core.

Every curve comes from :mod:`beachsim.box.flows` / :mod:`beachsim.box.analysis` (or
the component kernels of :mod:`beachsim.box.collisional`); this module only evaluates and
draws. Each ``fig*`` function returns a :class:`matplotlib.figure.Figure`
(built without pyplot, so no global state and no backend is touched) whose
title holds the parameters; writing files is the caller's business.

Units: box ratios y1, y2 dimensionless, size y3 in mm, friction
coefficients in mm per unit time.
"""
from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
import scipy.integrate
import xarray as xr
from matplotlib.figure import Figure

from beachsim.box import flows
from beachsim.box.analysis import (
    bracketing_collisional, bracketing_friction, component_slopes, friction_slopes, loitering_sizes,
    self_dual_field, self_dual_field_kernel, self_dual_jacobian, self_dual_slope,
)
from beachsim.box.collisional import components
from beachsim.box.friction import law_code
from beachsim.plots.zingg import draw_zingg_frame, mark_fixed_points, self_dual_fixed_points, triangle_grid
from beachsim.config.options import PAPER_FIXED_POINT

#: the paper's Fig. 2 initial pebbles and spherical abraders (y1, y2, y3) / (z1, z2, z3)
PAPER_STEADY_STATE = {
    "type_I": ((0.278, 0.329, 1.0), (1.0, 1.0, 0.5)),
    "type_II": ((0.83, 0.91, 1.0), (1.0, 1.0, 0.1)),
}
#: initial shapes of the Fig. 5 trajectories (size y3 set separately)
FIG5_STARTS = ((0.12, 0.2), (0.2, 0.95), (0.35, 0.4), (0.6, 0.62), (0.8, 0.98), (0.93, 0.95), (0.15, 0.6),
               (0.7, 0.85))


# ------------------------------------------------------------------ Fig. 1
def fig1_component_flows(n: int = 41) -> Figure:
    """Fig. 1: the Eikonal, mean-curvature and Gaussian component flows in the Zingg triangle.

    Streamlines of ``(F^X_1, F^X_2)`` for X = E, M, G, eq (components); the
    Eikonal flows away from the sphere S, the other two towards it.
    """
    y1, y2, inside = triangle_grid(n)
    e1, m1, g1 = components.py_func(y1, y2)
    e2, m2, g2 = components.py_func(y2, y1)
    fig = Figure(figsize=(12, 4.3), layout="constrained")
    axes = fig.subplots(1, 3)
    for ax, (name, u, v) in zip(axes, (("Eikonal  F^E", e1, e2), ("Mean curvature  F^M", m1, m2),
                                        ("Gaussian  F^G", g1, g2))):
        # direction only: the magnitudes differ by orders of magnitude across the triangle
        norm = np.hypot(u, v)
        norm[norm == 0] = 1.0
        uu = np.ma.masked_where(~inside, u / norm)
        vv = np.ma.masked_where(~inside, v / norm)
        ax.streamplot(y1, y2, uu, vv, density=1.1, color="tab:blue", linewidth=0.8, arrowsize=0.8)
        draw_zingg_frame(ax, classes=False)
        ax.set_title(name)
    fig.suptitle("Fig. 1: component flows of the box equations (eq components); S = sphere")
    return fig


# ------------------------------------------------------------------ Fig. 3
def _slope_segments(ax, pts, slopes, colors, names, length=0.055):
    for (p, q) in pts:
        for s, col in zip(slopes(p, q), colors):
            d = np.array([1.0, s]) / np.hypot(1.0, s)
            ax.plot([p - length * d[0], p + length * d[0]], [q - length * d[1], q + length * d[1]],
                    color=col, lw=1.4, solid_capstyle="round")
        ax.plot([p], [q], "k.", ms=3)
    for col, name in zip(colors, names):
        ax.plot([], [], color=col, lw=1.6, label=name)


def fig3_bracketing(law: str = "friction10", n: int = 81) -> Figure:
    """Fig. 3: the bracketing conditions for homothetic solutions.

    (a) collisional, eq (neccond_collision): the Eikonal slope ``y'^E`` lies
    between ``y'^M`` and ``y'^G``; (b) self-dual with friction, eq (neccond):
    ``y'^C`` lies between ``y'^S`` and ``y'^R``. The background shows the sign
    of each product (blue: < 0, bracketed); short segments show the slopes at
    sample points.
    """
    y1, y2, inside = triangle_grid(n, eps=2e-3)
    with np.errstate(all="ignore"):
        pa = np.where(inside, bracketing_collisional(np.where(inside, y1, 0.5), np.where(inside, y2, 0.6)), np.nan)
        pb = np.where(inside, bracketing_friction(np.where(inside, y1, 0.5), np.where(inside, y2, 0.6), law), np.nan)
    pts = [(a, b) for a in (0.2, 0.4, 0.6, 0.8) for b in (0.3, 0.5, 0.7, 0.9) if a < b - 0.05]
    fig = Figure(figsize=(10.5, 5), layout="constrained")
    axa, axb = fig.subplots(1, 2)
    for ax, prod in ((axa, pa), (axb, pb)):
        ax.pcolormesh(y1, y2, np.ma.masked_invalid(np.sign(prod)), cmap="coolwarm", vmin=-1.5, vmax=1.5,
                      shading="auto", alpha=0.35, gid="bracketing_sign")
        draw_zingg_frame(ax, classes=False)
    _slope_segments(axa, pts, lambda p, q: component_slopes(p, q), ("tab:red", "tab:green", "tab:blue"),
                    ("y'E (Eikonal)", "y'M (mean curvature)", "y'G (Gaussian)"))
    _slope_segments(axb, pts, lambda p, q: (self_dual_slope(p, q), *friction_slopes(p, q, law)),
                    ("tab:red", "tab:green", "tab:blue"),
                    ("y'C (self-dual collisional)", "y'S (sliding)", "y'R (rolling)"))
    frac_a = np.nanmean(pa[inside] < 0)
    frac_b = np.nanmean(pb[inside] < 0)
    axa.set_title(f"(a) collisional: bracketed on {100 * frac_a:.1f}% of the interior")
    axb.set_title(f"(b) self-dual + friction ({law}): bracketed on {100 * frac_b:.1f}%")
    for ax in (axa, axb):
        ax.legend(loc="lower right", fontsize=7)
    fig.suptitle("Fig. 3: bracketing conditions, eqs (neccond_collision) and (neccond)")
    return fig


# ------------------------------------------------------------------ Fig. 2a
def steady_state_runs(cases: Mapping[str, tuple] | None = None, *, nu_s: float = 0.0, nu_r: float = 0.0,
                      law: str = "none", method: str = "DOP853") -> dict[str, xr.Dataset]:
    """Integrate the steady-state flow (eq steady / yf_stat) for each ``name -> (y0, z)``.

    Default: the paper's Fig. 2 Type I and Type II pebbles.
    """
    cases = PAPER_STEADY_STATE if cases is None else cases
    return {name: flows.steady_state(y0, z, nu_s=nu_s, nu_r=nu_r, law=law, method=method)
            for name, (y0, z) in cases.items()}


def turning_points(ds: xr.Dataset) -> list[dict]:
    """Interior extrema of ``y1`` and ``y2`` along a trajectory (the loitering points L1, L2).

    Each entry: ``{"axis": 1 or 2, "time", "y1", "y2", "y3", "lambda"}`` where
    ``lambda`` is the loitering size ``lambda_i(y1, y2, b, c)`` of eq
    (quadratic) at that point (mm), for steady-state runs whose attributes
    hold the abrader coefficients ``b0, c0``; at a turning point of ``y_i``
    one expects ``y3 = lambda_i`` to within the sampling of the trajectory.
    """
    out = []
    for axis in (1, 2):
        y = ds[f"y{axis}"].values
        d = np.diff(y)
        idx = np.flatnonzero(np.sign(d[:-1]) * np.sign(d[1:]) < 0) + 1
        for i in idx:
            p = dict(axis=axis, time=float(ds.time[i]), y1=float(ds.y1[i]), y2=float(ds.y2[i]),
                     y3=float(ds.y3[i]), kind="min" if d[i - 1] < 0 else "max")
            if "b0" in ds.attrs and ds.attrs.get("flow") == "steady_state":
                lam = loitering_sizes(p["y1"], p["y2"], ds.attrs["b0"], ds.attrs["c0"])
                p["lambda"] = float(lam[axis - 1])
            out.append(p)
    return out


def fig2a_steady_state(runs: Mapping[str, xr.Dataset] | None = None) -> Figure:
    """Fig. 2a: steady-state Type I (O -> S) and Type II (S -> S loop) trajectories with L1, L2.

    Parameters
    ----------
    runs : mapping name -> Dataset, optional
        Outputs of :func:`beachsim.box.flows.steady_state`; default
        :func:`steady_state_runs` (the paper's two pebbles).
    """
    runs = steady_state_runs() if runs is None else runs
    fig = Figure(figsize=(10.5, 5), layout="constrained")
    ax, axz = fig.subplots(1, 2)
    draw_zingg_frame(ax, classes=False)
    colors = ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple")
    for (name, ds), col in zip(runs.items(), colors):
        z = (ds.attrs.get("z1", np.nan), ds.attrs.get("z2", np.nan), ds.attrs.get("z3", np.nan))
        lab = (f"{name.replace('_', ' ')}: y0=({float(ds.y1[0]):.3g}, {float(ds.y2[0]):.3g}, "
               f"{float(ds.y3[0]):.3g} mm), z=({z[0]:.3g}, {z[1]:.3g}, {z[2]:.3g} mm)")
        ax.plot(ds.y1, ds.y2, color=col, lw=1.5, label=lab)
        ax.plot(ds.y1[0], ds.y2[0], "o", color=col, ms=5)
        axz.plot(ds.time, ds.y1, color=col, lw=1.2, label=f"{name} y1")
        axz.plot(ds.time, ds.y2, color=col, lw=1.2, ls="--", label=f"{name} y2")
        for p in turning_points(ds):
            ax.plot(p["y1"], p["y2"], "kD", ms=5, gid="loitering_point")
            txt = f"L{p['axis']}"
            if "lambda" in p:
                txt += f" (y3={p['y3']:.3g}, λ{p['axis']}={p['lambda']:.3g} mm)"
            ax.annotate(txt, (p["y1"], p["y2"]), xytext=(6, -12 if p["axis"] == 1 else 6),
                        textcoords="offset points", fontsize=7)
    ax.legend(loc="upper left", fontsize=7)
    ax.set_title("trajectories in the Zingg triangle (L1, L2: turning points of y1, y2)")
    axz.set(xlabel="time (Eikonal units)", ylabel="box ratio", title="y1 (solid), y2 (dashed) over time")
    axz.legend(fontsize=7)
    fig.suptitle("Fig. 2a: steady-state flow (eq steady), frozen spherical abraders")
    return fig


# ------------------------------------------------------------------ Fig. 5
def friction_runs(law: str = "friction10", target=PAPER_FIXED_POINT, *, starts: Sequence = FIG5_STARTS,
                  y3: float = 10.0, method: str = "DOP853") -> tuple[dict[str, xr.Dataset], float, float]:
    """Self-dual frictional trajectories (eq yf_self) with the fixed point put at ``target``.

    The friction coefficients come from :func:`beachsim.box.flows.critical_friction`.

    Returns
    -------
    runs, nu_s, nu_r
        ``runs`` maps ``"start_k"`` to the :func:`beachsim.box.flows.self_dual` output.
    """
    nu_s, nu_r = flows.critical_friction(target[0], target[1], law)
    runs = {f"start_{k}": flows.self_dual((a, b, y3), nu_s=nu_s, nu_r=nu_r, law=law, method=method)
            for k, (a, b) in enumerate(starts)}
    return runs, nu_s, nu_r


def saddle_separatrices(y1: float, y2: float, nu_s: float, nu_r: float, law: str, *, tau: float = 40.0,
                        eps: float = 1e-4) -> dict[str, np.ndarray]:
    """Stable and unstable manifolds of a saddle of the size-free self-dual field ``G``.

    Integrated in shape time ``tau`` (``dtau = dt / y3``, in which the (y1, y2)
    flow is autonomous) from ``eps`` along each eigenvector, forwards for the
    unstable and backwards for the stable manifold, until the curve leaves the
    triangle. Returns arrays of shape (2, n) keyed ``"stable+"``, ``"stable-"``,
    ``"unstable+"``, ``"unstable-"``.
    """
    code = law_code(law)
    w, v = np.linalg.eig(self_dual_jacobian(y1, y2, nu_s, nu_r, law))

    def rhs(_t, p):
        return self_dual_field_kernel(p[0], p[1], nu_s, nu_r, code)

    def leave(_t, p):
        # positive inside the closed triangle, with a margin from the singular y1 = 0 edge
        return min(p[0] - 1e-3, p[1] - p[0] + 1e-9, 1.0 - p[1] + 1e-9)

    leave.terminal = True
    out = {}
    for k in range(2):
        name = "unstable" if w[k].real > 0 else "stable"
        sign_t = 1.0 if name == "unstable" else -1.0
        for s, tag in ((1.0, "+"), (-1.0, "-")):
            p0 = np.array([y1, y2]) + s * eps * v[:, k].real
            sol = scipy.integrate.solve_ivp(rhs, (0.0, sign_t * tau), p0, events=leave, rtol=1e-9, atol=1e-12,
                                            max_step=0.05)
            out[name + tag] = sol.y
    return out


def fig5_friction(law: str = "friction10", target=PAPER_FIXED_POINT, *, runs: Mapping[str, xr.Dataset] | None = None,
                  n: int = 41) -> Figure:
    """Fig. 5: the self-dual flow with friction and its nontrivial fixed point at ``target``.

    Streamlines of the size-free field ``G`` (same paths as the real-time flow,
    ``dy/dt = G / y3``), trajectories of :func:`beachsim.box.flows.self_dual`, the
    fixed point(s) found by :func:`~beachsim.plots.zingg.self_dual_fixed_points`
    with their type and, for a saddle, its separatrices. With ``friction10``
    the point is a stable node (Fig. 5a), with ``friction_multi`` a saddle
    (Fig. 5b). The coefficients are computed, not the printed ones.
    """
    if runs is None:
        runs, nu_s, nu_r = friction_runs(law, target)
    else:
        first = next(iter(runs.values()))
        nu_s, nu_r, law = first.attrs["nu_s"], first.attrs["nu_r"], first.attrs["law"]
    y1, y2, inside = triangle_grid(n, eps=0.02)
    g1, g2 = self_dual_field(np.where(inside, y1, 0.5), np.where(inside, y2, 0.6), nu_s, nu_r, law)
    norm = np.hypot(g1, g2)
    norm[norm == 0] = 1.0
    fig = Figure(figsize=(6.2, 6), layout="constrained")
    ax = fig.subplots()
    ax.streamplot(y1, y2, np.ma.masked_where(~inside, g1 / norm), np.ma.masked_where(~inside, g2 / norm),
                  density=0.9, color="0.7", linewidth=0.6, arrowsize=0.7)
    draw_zingg_frame(ax, class_labels=False)
    for k, ds in enumerate(runs.values()):
        ax.plot(ds.y1, ds.y2, color="tab:blue", lw=1.3, label="self-dual trajectories" if k == 0 else None)
        ax.plot(ds.y1[0], ds.y2[0], "o", color="tab:blue", ms=4)
    fps = self_dual_fixed_points(nu_s, nu_r, law)
    for p, q, kind in fps:
        if kind == "saddle":
            for key, curve in saddle_separatrices(p, q, nu_s, nu_r, law).items():
                ax.plot(curve[0], curve[1], color="tab:purple", lw=1.2, ls="-" if key.startswith("stable") else "--",
                        gid="separatrix", label={"stable+": "stable manifold",
                                                 "unstable+": "unstable manifold"}.get(key))
    mark_fixed_points(ax, fps)
    kinds = ", ".join(k for *_, k in fps) or "no interior fixed point"
    panel = {"friction10": "5a", "friction_multi": "5b"}.get(law, "5")
    ax.set_title(f"Fig. {panel}: self-dual flow + friction ({law})\nnu_s={nu_s:.4f}, nu_r={nu_r:.4f} mm/unit time: "
                 f"{kinds}", fontsize=10)
    ax.legend(loc="lower right", fontsize=7)
    return fig
