"""Figures of the multi-body process: the paper's Fig. 6a, 6b, 7, 8 and the sigma-rule comparison.

Each function computes its runs with :mod:`beachsim.multibody.experiments`
(unless the data are passed in) and returns a :class:`matplotlib.figure.Figure`
built without pyplot; writing files is the caller's business. ``quick=True``
uses fewer seeds (for smoke tests and ``beachsim paper-figures --quick``).
"""
from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
import xarray as xr
from matplotlib.figure import Figure

from beachsim.multibody import experiments as mx
from beachsim.multibody.measures import pebble_states_at_tau
from beachsim.multibody.process import DEFAULT_SIGMA_RULE, SIGMA_RULES
from beachsim.plots.zingg import draw_zingg_frame

__all__ = ["fig6a_uturn", "fig6b_nine_body", "fig7_splitting", "fig8_sigma_sweep", "sigma_rule_comparison",
           "plot_sweep"]


def _paths(ax, ds, pebbles=None, **kw):
    pebbles = range(ds.sizes["pebble"]) if pebbles is None else pebbles
    for p in pebbles:
        if bool(ds["hard"].values[p]):
            continue
        t1, t2 = mx._track(ds, p)
        ax.plot(t1, t2, **kw)


def fig6a_uturn(quick: bool = False, seeds: Sequence[int] = (0, 1, 2)) -> Figure:
    """Fig. 6a: U-turn of a Type II trajectory, 1 soft pebble among 3 hard spherical abraders.

    Left: the stochastic paths in the Zingg plane against the deterministic
    steady-state flow with the mean abrader coefficients. Right: ``y1``
    against size ``y3`` near the turn, with the smallest and largest of the
    abraders' loitering sizes ``lambda_1`` along the path: between them the
    abraders disagree on the sign of ``dy1``, the only place a path can zig-zag.
    """
    seeds = seeds[:1] if quick else seeds
    det = mx.mean_abrader_steady_state()
    fig = Figure(figsize=(10, 4.2), layout="constrained")
    ax, bx = fig.subplots(1, 2)
    draw_zingg_frame(ax, class_labels=False)
    ax.plot(det["y1"], det["y2"], color="k", lw=1.2, ls="--", label="deterministic (mean b, c)")
    for seed in seeds:
        ds = mx.uturn_4body(seed=seed)
        ax.plot(ds["y1"].values[:, 0], ds["y2"].values[:, 0], lw=0.8, label=f"4-body, seed {seed}")
        bx.plot(ds["y3"].values[:, 0], ds["y1"].values[:, 0], lw=0.8, marker=".", ms=2, label=f"seed {seed}")
    ax.set_xlim(0.7, 1.01)
    ax.set_ylim(0.84, 1.01)
    ax.legend(fontsize=7, loc="upper left")
    ax.set_title("Type II U-turn, randomized steady state", fontsize=9)
    lo, hi = mx.loitering_band(det["y1"].values, det["y2"].values)
    bx.plot(det["y3"], det["y1"], color="k", ls="--", lw=1.2, label="deterministic (mean b, c)")
    bx.plot(lo, det["y1"], color="0.5", lw=0.8, ls=":", label="min / max lambda_1 of the abraders")
    bx.plot(hi, det["y1"], color="0.5", lw=0.8, ls=":")
    k = int(np.argmin(det["y1"].values))
    y3t, y1t = float(det["y3"][k]), float(det["y1"][k])
    bx.set_xlim(2.0 * y3t, 0.5 * y3t)
    bx.set_ylim(y1t - 0.005, y1t + 0.03)
    bx.set_xlabel("size y3 (mm), decreasing with time")
    bx.set_ylabel("y1")
    bx.set_title("near the turning point", fontsize=9)
    bx.legend(fontsize=7, loc="upper center")
    radii = ", ".join(f"{r:g}" for r in mx.UTURN_ABRADER_RADII)
    fig.suptitle(f"Fig. 6a: pebble {mx.UTURN_PEBBLE} among hard spheres r = {radii} mm, relative dt = 2e-3",
                 fontsize=9)
    return fig


def fig6b_nine_body(quick: bool = False, seed: int = 0) -> Figure:
    """Fig. 6b: 9-body collisional process from random shapes, with the deterministic self-dual paths."""
    ds = mx.nine_body_self_dual(seed=seed)
    y0 = mx.nine_body_population(9, seed=seed)
    fig = Figure(figsize=(5.2, 5.0), layout="constrained")
    ax = fig.subplots()
    draw_zingg_frame(ax, class_labels=False)
    for k, ref in enumerate(mx.self_dual_paths(y0)):
        ax.plot(ref["y1"], ref["y2"], color="0.5", ls="--", lw=0.8, label="deterministic self-dual" if k == 0 else None)
    _paths(ax, ds, lw=0.9)
    back = mx.turn_backs(ds)
    for p in back:
        t1, t2 = mx._track(ds, p)
        ax.plot(t1, t2, color="r", lw=1.6, label="turns back" if p == back[0] else None)
    n_s = int(mx.reached_sphere(ds).sum())
    ax.legend(fontsize=7, loc="lower right")
    ax.set_title(f"Fig. 6b: 9 bodies, seed {seed}: {n_s} reach S, {len(back)} turn back\n"
                 f"(relative dt = {ds.attrs['dt']:g}, collisional only)", fontsize=9)
    return fig


def fig7_splitting(quick: bool = False) -> Figure:
    """Fig. 7: two almost identical pebbles (N = 2) split under the frictional flow."""
    ds = mx.splitting_2body()
    nu_s, nu_r = mx.critical_coefficients()
    ref = mx.self_dual_paths([mx.SPLIT_START], nu_s=nu_s, nu_r=nu_r, law="friction10")[0]
    fig = Figure(figsize=(9.5, 4.2), layout="constrained")
    ax, bx = fig.subplots(1, 2)
    draw_zingg_frame(ax, class_labels=False)
    ax.plot(ref["y1"], ref["y2"], color="k", ls="--", lw=1.0, label="deterministic self-dual")
    for p, name in ((0, "pebble 0 (smaller)"), (1, "pebble 1 (larger by 0.1 %)")):
        t1, t2 = mx._track(ds, p)
        ax.plot(t1, t2, lw=1.0, label=name)
    ax.plot(*mx.TARGET, marker="*", color="m", ms=10, ls="none", label=f"fixed point {mx.TARGET}")
    ax.legend(fontsize=7, loc="upper left")
    ax.set_xlim(0.25, 1.01)
    ax.set_ylim(0.55, 1.01)
    sep = mx.split_separation(ds)
    bx.semilogy(ds["time"], sep, color="C3")
    bx.set_xlabel("time")
    bx.set_ylabel("distance between the two pebbles in (y1, y2)")
    fig.suptitle(f"Fig. 7: splitting, N = 2, friction10 at nu_s = {nu_s:.4g}, nu_r = {nu_r:.4g} "
                 f"(critical for (0.5, 0.8)), relative dt = {ds.attrs['dt']:g}", fontsize=9)
    return fig


def plot_sweep(ax, sweep: xr.Dataset, *, label: str | None = None, color=None, offset: float = 0.0) -> None:
    """Median and min-max of the convergence measure over seeds against sigma (``inf`` drawn at the right)."""
    sig = sweep["sigma"].values
    finite = np.isfinite(sig)
    x = np.where(finite, sig, 2.0 * np.nanmax(np.where(finite, sig, np.nan)))
    m = sweep["metric"].values
    with np.errstate(all="ignore"):
        med = np.nanmedian(m, axis=1)
        lo = np.nanmin(m, axis=1)
        hi = np.nanmax(m, axis=1)
    xx = x * (1.0 + offset)
    line = ax.plot(xx, med, marker="o", ms=4, label=label, color=color)[0]
    ax.vlines(xx, lo, hi, color=line.get_color(), lw=1.0)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ticks = list(x)
    ax.set_xticks(ticks, [("none" if not f else f"{v:g}") for v, f in zip(sig, finite)], fontsize=7)
    ax.minorticks_off()


def fig8_sigma_sweep(quick: bool = False, sweep: xr.Dataset | None = None) -> Figure:
    """Fig. 8: segregation. Paths for sigma = 2 and 0.3, and the convergence measure against sigma."""
    if sweep is None:
        sweep = mx.sigma_sweep(seeds=(0, 1) if quick else (0, 1, 2, 3, 4, 5, 6, 7))
    tau = float(sweep.attrs["tau"])
    fig = Figure(figsize=(13, 4.4), layout="constrained")
    axs = fig.subplots(1, 3)
    for ax, sigma in zip(axs[:2], (2.0, 0.3)):
        ds = mx.segregation_run(sigma, seed=0, record_every=8)
        draw_zingg_frame(ax, class_labels=False)
        _paths(ax, ds, lw=0.5, alpha=0.7)
        y1, y2, ok = pebble_states_at_tau(ds, tau)
        ax.plot(y1[ok], y2[ok], "k.", ms=5, label=f"state at tau = {tau:g} ({ok.sum()} pebbles)")
        ax.plot(*mx.TARGET, marker="*", color="m", ms=11, ls="none", label="fixed point")
        ax.set_xlim(0.0, 1.01)
        ax.set_ylim(0.3, 1.01)
        ax.legend(fontsize=7, loc="lower right")
        ax.set_title(f"sigma = {sigma:g}, N = {ds.attrs['n_pebbles']}, seed 0", fontsize=9)
    ax = axs[2]
    plot_sweep(ax, sweep, label=f"{sweep.attrs['sigma_rule']}, {sweep.sizes['seed']} seeds")
    ax.axhline(sweep.attrs["deterministic"], color="k", ls="--", lw=0.8, label="deterministic self-dual")
    ax.set_xlabel("sigma (omission threshold, log size)")
    ax.set_ylabel(f"mean distance to (0.5, 0.8) at tau = {tau:g}")
    tx = ax.twinx()
    sig = sweep["sigma"].values
    x = np.where(np.isfinite(sig), sig, 2.0 * np.nanmax(np.where(np.isfinite(sig), sig, np.nan)))
    tx.plot(x, sweep["n_reached"].median("seed"), color="0.5", ls=":", marker="s", ms=3, label="median survivors")
    tx.set_ylabel("pebbles reaching tau (median)", color="0.4")
    ax.legend(fontsize=7, loc="upper left")
    tx.legend(fontsize=7, loc="lower right")
    fig.suptitle(f"Fig. 8: segregation by omission, friction10 critical for (0.5, 0.8), start "
                 f"{mx.SEGREGATION_CENTER}, relative dt = {sweep.attrs['dt']:g}; bars: min-max over seeds",
                 fontsize=9)
    return fig


def sigma_rule_comparison(quick: bool = False, sweeps: Mapping[str, xr.Dataset] | None = None) -> Figure:
    """The convergence measure against sigma for each reading of the sigma rule."""
    if sweeps is None:
        seeds = (0, 1) if quick else (0, 1, 2, 3, 4, 5, 6, 7)
        sweeps = {rule: mx.sigma_sweep(seeds=seeds, sigma_rule=rule) for rule in SIGMA_RULES}
    fig = Figure(figsize=(10, 4.2), layout="constrained")
    ax, bx = fig.subplots(1, 2)
    for k, (rule, sw) in enumerate(sweeps.items()):
        plot_sweep(ax, sw, label=rule + (" (default)" if rule == DEFAULT_SIGMA_RULE else ""),
                   offset=0.04 * (k - 1.5))
        sig = sw["sigma"].values
        x = np.where(np.isfinite(sig), sig, 2.0 * np.nanmax(np.where(np.isfinite(sig), sig, np.nan)))
        bx.plot(x * (1 + 0.04 * (k - 1.5)), sw["n_reached"].median("seed"), marker="o", ms=4, label=rule)
    first = next(iter(sweeps.values()))
    ax.axhline(first.attrs["deterministic"], color="k", ls="--", lw=0.8, label="deterministic self-dual")
    ax.set_xlabel("sigma")
    ax.set_ylabel(f"distance to (0.5, 0.8) at tau = {first.attrs['tau']:g}")
    ax.legend(fontsize=7)
    bx.set_xscale("log")
    bx.set_xticks(ax.get_xticks(), [t.get_text() for t in ax.get_xticklabels()], fontsize=7)
    bx.minorticks_off()
    bx.set_xlabel("sigma")
    bx.set_ylabel(f"pebbles reaching tau = {first.attrs['tau']:g} (median over seeds)")
    bx.legend(fontsize=7)
    fig.suptitle(f"How much the reading of the sigma rule matters (N = {int(first.attrs['n'])}, "
                 f"{first.sizes['seed']} seeds, bars min-max)", fontsize=9)
    return fig
