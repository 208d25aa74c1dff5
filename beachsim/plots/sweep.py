"""The sigma-sweep experiment's file (``paper_sigma_sweep``): convergence measure against sigma."""
from __future__ import annotations

import numpy as np
import xarray as xr
from matplotlib.figure import Figure


def sigma_sweep_figure(ds: xr.Dataset) -> Figure:
    """Median and min-max over seeds of the convergence measure against sigma, with survivors.

    ``ds`` is the Dataset over ``(sigma, seed)`` written by the
    ``sigma_sweep`` experiment (:func:`beachsim.multibody.experiments.sigma_sweep`);
    ``sigma = inf`` (no omission) is drawn at the right end. The dashed line
    is the same measure for the deterministic self-dual flow.
    """
    from beachsim.plots.multibody import plot_sweep

    fig = Figure(figsize=(7, 4.6), layout="constrained")
    ax = fig.subplots()
    plot_sweep(ax, ds, label=f"{ds.attrs.get('sigma_rule', '')}, {ds.sizes['seed']} seeds")
    if "deterministic" in ds.attrs:
        ax.axhline(float(ds.attrs["deterministic"]), color="k", ls="--", lw=0.8, label="deterministic self-dual")
    tau = float(ds.attrs.get("tau", np.nan))
    target = (ds.attrs.get("target_y1", 0.5), ds.attrs.get("target_y2", 0.8))
    ax.set_xlabel("sigma (omission threshold on |log(y3_i / y3_j)|; rightmost: none)")
    ax.set_ylabel(f"mean distance to ({target[0]:g}, {target[1]:g}) at tau = {tau:g}")
    tx = ax.twinx()
    sig = ds["sigma"].values
    finite = np.isfinite(sig)
    x = np.where(finite, sig, 2.0 * np.nanmax(np.where(finite, sig, np.nan)))
    tx.plot(x, ds["n_reached"].median("seed"), color="0.5", ls=":", marker="s", ms=3, label="median survivors")
    tx.set_ylabel("pebbles reaching tau (median over seeds)", color="0.4")
    ax.legend(fontsize=7, loc="upper left")
    tx.legend(fontsize=7, loc="lower right")
    ax.set_title(f"{ds.attrs.get('title', 'sigma sweep')}\nfriction {ds.attrs.get('law', '')}: "
                 f"nu_s={float(ds.attrs.get('nu_s', np.nan)):.4g}, nu_r={float(ds.attrs.get('nu_r', np.nan)):.4g}; "
                 f"N = {int(ds.attrs.get('n', 0))}, seed {ds.attrs.get('seed', '?')}; bars: min-max over seeds",
                 fontsize=8)
    return fig
