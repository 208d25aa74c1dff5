"""Figure of Bloore's PDE against the box equations on one pebble (``beachsim pde``)."""
from __future__ import annotations

import numpy as np
import xarray as xr
from matplotlib.figure import Figure


def pde_vs_box_figure(ds: xr.Dataset, degree: int) -> Figure:
    """The (y1, y2) paths of :func:`beachsim.pde.compare.compare_with_box`'s ``pde`` and ``box`` models.

    ``degree`` is the spherical-harmonic degree L of the PDE run (for the title).
    """
    fig = Figure(figsize=(5.5, 5), constrained_layout=True)
    ax = fig.subplots()
    for model, style in (("pde", dict(color="C0", lw=2.0)), ("box", dict(color="C3", lw=1.5, ls="--"))):
        sel = ds.sel(model=model)
        ok = np.isfinite(sel.y1.values)
        ax.plot(sel.y1.values[ok], sel.y2.values[ok], label="Bloore PDE" if model == "pde" else "box equations",
                **style)
    ax.plot([0, 1], [0, 1], color="0.6", lw=0.8)
    ax.plot([0, 1], [1, 1], color="0.6", lw=0.8)
    ax.set(xlabel="y1 = u1/u3", ylabel="y2 = u2/u3",
           title=f"PDE (L = {degree}) vs box, b = {ds.attrs['b']:g}, c = {ds.attrs['c']:g}")
    ax.legend(loc="lower right")
    return fig
