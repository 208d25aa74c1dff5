"""Figures of a beach run's time-space output (the layout of issue 4).

Each function takes the output ``xarray.Dataset`` (open it with
``xarray.open_dataset("outputs/combined.nc")``) and returns a
:class:`matplotlib.figure.Figure` built without pyplot. Axes carry labels
with units taken from the variables' ``long_name``/``units`` attributes, so
the PNGs read without a caption. Missing variables raise a ``ValueError``
naming them.

Cross-shore coordinate x in m (x = 0 seaward), lengths in mm (length = 2 u3),
box ratios dimensionless, time in the model's time unit.
"""
from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import xarray as xr
from matplotlib.figure import Figure

from beachsim.plots._common import edges, require, time_index, time_label, var_label, wrap_title, zone_masks
from beachsim.plots.zingg import draw_zingg_frame, mark_fixed_points

HOVMOLLER_VARS = ("mean_length", "mean_y1", "mean_y2")
_CMAPS = {"mean_length": "viridis", "mean_y1": "magma", "mean_y2": "cividis"}


def hovmoller(ds: xr.Dataset, variables: Sequence[str] = HOVMOLLER_VARS) -> Figure:
    """Time-space (Hovmoller) maps of per-cell means over (x, time), one panel per variable.

    Empty cells (NaN means) are left blank.
    """
    require(ds, list(variables), "hovmoller")
    xe = edges(ds, "x")
    te = edges(ds, "time")
    fig = Figure(figsize=(4.2 * len(variables), 4.2), layout="constrained")
    axes = np.atleast_1d(fig.subplots(1, len(variables)))
    for ax, var in zip(axes, variables):
        da = ds[var].transpose("time", "x")
        m = ax.pcolormesh(xe, te, np.ma.masked_invalid(da.values), cmap=_CMAPS.get(var, "viridis"),
                          shading="flat")
        fig.colorbar(m, ax=ax, label=var_label(da, var))
        ax.set(xlabel=var_label(ds.x, "x"), ylabel=var_label(ds.time, "time"), title=f"{var} over (x, time)")
    fig.suptitle(_title(ds, "time-space maps"))
    return fig


def cross_shore_profiles(ds: xr.Dataset, times: Sequence[int | float] | None = None) -> Figure:
    """Cross-shore profiles of mean length, mean shape (y1, y2) and pebble count at chosen times.

    Parameters
    ----------
    times : sequence of int (positions) or float (time values), optional
        Default: up to five output times evenly spread from first to last.
    """
    require(ds, ["mean_length", "mean_y1", "mean_y2", "count"], "cross_shore_profiles")
    n = ds.sizes["time"]
    idx = sorted({time_index(ds, t) for t in times}) if times is not None else \
        sorted(set(np.linspace(0, n - 1, min(n, 5)).round().astype(int).tolist()))
    fig = Figure(figsize=(13, 4), layout="constrained")
    ax_l, ax_s, ax_c = fig.subplots(1, 3)
    cmap = __import__("matplotlib").colormaps["viridis"]
    x = ds.x.values
    for k, i in enumerate(idx):
        col = cmap(k / max(len(idx) - 1, 1))
        lab = time_label(ds, i)
        ax_l.plot(x, ds.mean_length.isel(time=i), "-o", ms=3, color=col, label=lab)
        ax_s.plot(x, ds.mean_y1.isel(time=i), "-", color=col, label=f"y1, {lab}")
        ax_s.plot(x, ds.mean_y2.isel(time=i), "--", color=col, label=f"y2, {lab}")
        ax_c.plot(x, ds["count"].isel(time=i), "-", color=col, label=lab)
    ax_l.set(xlabel=var_label(ds.x, "x"), ylabel=var_label(ds.mean_length), title="mean length")
    ax_s.set(xlabel=var_label(ds.x, "x"), ylabel="mean box ratio", title="mean shape: y1 (solid), y2 (dashed)",
             ylim=(0, 1))
    ax_c.set(xlabel=var_label(ds.x, "x"), ylabel=var_label(ds["count"], "count"), title="pebbles per cell")
    ax_l.legend(fontsize=7)
    ax_c.legend(fontsize=7)
    fig.suptitle(_title(ds, "cross-shore profiles"))
    return fig


def transect_map(ds: xr.Dataset, variable: str = "mean_length", *, time: int | float = -1) -> Figure:
    """The geolocated transect on a lon/lat plane, cells coloured by ``variable`` at one time.

    Needs the ``lon(x)``, ``lat(x)`` coordinates a scene with
    ``domain.origin_lon``, ``origin_lat`` and ``bearing`` writes. The aspect
    ratio is set so that a degree of longitude and of latitude have their true
    ground lengths at the transect's latitude.
    """
    require(ds, ["lon", "lat", variable], "transect_map")
    i = time_index(ds, time)
    lon, lat = ds.lon.values, ds.lat.values
    fig = Figure(figsize=(6, 5), layout="constrained")
    ax = fig.subplots()
    ax.plot(lon, lat, "-", color="0.6", lw=0.8)
    sc = ax.scatter(lon, lat, c=ds[variable].isel(time=i).values, cmap=_CMAPS.get(variable, "viridis"), s=30,
                    zorder=3, gid="transect")
    ax.annotate("x = 0 (seaward)", (lon[0], lat[0]), xytext=(8, -10), textcoords="offset points", fontsize=8)
    ax.annotate("x = L (berm)", (lon[-1], lat[-1]), xytext=(5, 5), textcoords="offset points", fontsize=8)
    ax.set_aspect(1.0 / max(np.cos(np.deg2rad(float(np.mean(lat)))), 1e-6))
    ax.set(xlabel="longitude (degrees_east)", ylabel="latitude (degrees_north)")
    from matplotlib.ticker import MaxNLocator
    for axis in (ax.xaxis, ax.yaxis):  # a beach spans ~1e-4 degrees: full values, no offset
        axis.set_major_locator(MaxNLocator(4))
        axis.get_major_formatter().set_useOffset(False)
    ax.margins(0.15)
    fig.colorbar(sc, ax=ax, label=var_label(ds[variable], variable))
    fig.suptitle(_title(ds, f"transect, {variable} at {time_label(ds, i)}", 60), fontsize=10)
    return fig


def zone_shape_density(ds: xr.Dataset, mask: np.ndarray, i: int) -> np.ndarray:
    """Pebble density over the (y1_bin, y2_bin) bins of the cells in ``mask`` at time index ``i``.

    Normalised so that it integrates to one over the (y1, y2) plane (per unit
    area of the plane); all-zero when the zone holds no pebble.
    """
    h = ds.shape_distribution.isel(time=i).transpose("x", "y1_bin", "y2_bin").values[mask].sum(axis=0)
    area = np.outer(np.diff(edges(ds, "y1_bin")), np.diff(edges(ds, "y2_bin")))
    tot = h.sum()
    return h / (tot * area) if tot > 0 else np.zeros_like(h)


def zingg_by_zone(ds: xr.Dataset, *, zones: int | Sequence[float] = 3, time: int | float = -1,
                  fixed_points: Sequence[tuple] | None = None) -> Figure:
    """Zingg-plane density of each beach zone at one output time.

    Each panel shows the density of (y1, y2) over the pebbles of the zone,
    the Zingg triangle with its class boundaries (2/3 thresholds), the sphere
    S and the fixed points of the scene's flow (default: found from the
    friction parameters stored in the file, see :func:`scene_fixed_points`).

    Parameters
    ----------
    zones : int or sequence of float
        Number of equal-width cross-shore zones, or their x edges in m.
    time : int or float
        Output position (int, negative from the end) or time value (float).
    fixed_points : sequence of (y1, y2, type), optional
    """
    require(ds, ["shape_distribution"], "zingg_by_zone")
    i = time_index(ds, time)
    fps = scene_fixed_points(ds) if fixed_points is None else list(fixed_points)
    zs = zone_masks(ds, zones)
    fig = Figure(figsize=(4.3 * len(zs), 4.6), layout="constrained")
    axes = np.atleast_1d(fig.subplots(1, len(zs)))
    e1, e2 = edges(ds, "y1_bin"), edges(ds, "y2_bin")
    dens = [zone_shape_density(ds, mask, i) for _, mask in zs]
    vmax = max((d.max() for d in dens), default=1.0) or 1.0
    for ax, (title, mask), d in zip(axes, zs, dens):
        n = int(ds["count"].isel(time=i).values[mask].sum()) if "count" in ds else int(round(d.sum()))
        m = ax.pcolormesh(e1, e2, np.ma.masked_equal(d.T, 0.0), cmap="Blues", vmin=0, vmax=vmax, shading="flat",
                          gid="shape_density")
        draw_zingg_frame(ax)
        mark_fixed_points(ax, fps)
        ax.set_title(f"{title}\n{n} pebbles", fontsize=9)
        if fps:
            ax.legend(loc="lower right", fontsize=7)
    fig.colorbar(m, ax=list(axes), label="density of (y1, y2) (per unit area of the plane)", shrink=0.8)
    fig.suptitle(_title(ds, f"Zingg-plane density by zone, {time_label(ds, i)}"))
    return fig


def size_histograms(ds: xr.Dataset, *, zones: int | Sequence[float] = 3,
                    times: Sequence[int | float] = (0, -1)) -> Figure:
    """Pebble-length histograms per zone (fraction of the zone's pebbles per length bin), log length axis."""
    require(ds, ["size_distribution"], "size_histograms")
    zs = zone_masks(ds, zones)
    le = edges(ds, "length_bin", log=True)
    idx = sorted({time_index(ds, t) for t in times})
    fig = Figure(figsize=(4.3 * len(zs), 3.8), layout="constrained")
    axes = np.atleast_1d(fig.subplots(1, len(zs), sharey=True))
    styles = ("--", "-", ":", "-.")
    for ax, (title, mask) in zip(axes, zs):
        for k, i in enumerate(idx):
            h = ds.size_distribution.isel(time=i).transpose("x", "length_bin").values[mask].sum(axis=0)
            tot = h.sum()
            frac = h / tot if tot > 0 else h
            ax.stairs(frac, le, ls=styles[k % len(styles)], lw=1.4, label=f"{time_label(ds, i)} (N={int(tot)})")
        ax.set_xscale("log")
        ax.set(xlabel=var_label(ds.length_bin, "length"), title=title)
        ax.legend(fontsize=7)
    axes[0].set_ylabel("fraction of the zone's pebbles")
    fig.suptitle(_title(ds, "size histograms by zone"))
    return fig


def snapshot_table(ds: xr.Dataset) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Per-pebble (y1, y2) over the snapshots of a beach output.

    The ragged snapshot arrays (``snapshot_count`` over ``snapshot``,
    ``pebble_*`` over ``obs``) are pivoted by the model's own
    :func:`beachsim.beach.trajectories.trajectories`.

    Returns
    -------
    times : (n_snap,) array
    ids : (n_pebbles,) array of the pebble ids seen in any snapshot, sorted
    y1, y2 : (n_snap, n_pebbles) arrays, NaN where a pebble is absent
    """
    from beachsim.beach.trajectories import trajectories

    require(ds, ["snapshot_time", "snapshot_count", "pebble_id", "pebble_u1", "pebble_u2", "pebble_u3"],
            "shape_trajectories (per-pebble snapshots: set output.snapshot_times in the scene)")
    tr = trajectories(ds)
    return tr.time.values, tr.pebble.values, tr.y1.values, tr.y2.values


def has_snapshots(ds: xr.Dataset) -> bool:
    return "pebble_id" in ds and "snapshot_count" in ds and ds.sizes.get("obs", 0) > 0


def shape_trajectories(ds: xr.Dataset, *, max_pebbles: int = 40) -> Figure:
    """Trajectories of snapshot pebbles in the (y1, y2) plane (circle: first seen, square: last seen).

    At most ``max_pebbles`` pebbles are drawn, chosen evenly among those seen
    in the most snapshots (deterministic, so the figure is reproducible).
    """
    times, ids, y1, y2 = snapshot_table(ds)
    seen = np.isfinite(y1).sum(axis=0)
    order = np.argsort(-seen, kind="stable")
    pick = order[:max_pebbles] if ids.size <= max_pebbles else \
        order[np.linspace(0, min(ids.size, 4 * max_pebbles) - 1, max_pebbles).round().astype(int)]
    fig = Figure(figsize=(5.8, 5.8), layout="constrained")
    ax = fig.subplots()
    draw_zingg_frame(ax)
    for k in pick:
        ok = np.isfinite(y1[:, k])
        (line,) = ax.plot(y1[ok, k], y2[ok, k], lw=1.0, alpha=0.8, gid="trajectory")
        ax.plot(y1[ok, k][0], y2[ok, k][0], "o", ms=3, color=line.get_color())
        ax.plot(y1[ok, k][-1], y2[ok, k][-1], "s", ms=3, color=line.get_color())
    fps = scene_fixed_points(ds)
    mark_fixed_points(ax, fps)
    if fps:
        ax.legend(loc="lower right", fontsize=7)
    ax.set_title(f"(y1, y2) of {len(pick)} tracked pebbles over {times.size} snapshots, "
                 f"t = {times[0]:.3g} .. {times[-1]:.3g}\n(circle: first seen, square: last seen)", fontsize=9)
    fig.suptitle(_title(ds, "pebble trajectories", 60), fontsize=10)
    return fig


def scene_fixed_points(ds: xr.Dataset) -> list[tuple[float, float, str]]:
    """Fixed points of the self-dual frictional flow for the friction stored in the file.

    Looks for ``law``, ``nu_s``, ``nu_r`` in the scene configuration held in
    the global attributes (see :func:`beachsim.scenes.config_from_attrs`)
    and returns :func:`~beachsim.plots.zingg.self_dual_fixed_points`; empty
    when the scene has no friction (the sphere S, drawn on every Zingg plot,
    is then the only homothetic solution).
    """
    from beachsim.plots.zingg import self_dual_fixed_points
    from beachsim.scenes import friction_of

    fr = friction_of(ds.attrs)
    if fr is None:
        return []
    law, nu_s, nu_r = fr
    try:
        return self_dual_fixed_points(nu_s, nu_r, law)
    except ValueError:
        return []


def _title(ds: xr.Dataset, what: str, width: int = 80) -> str:
    scene = ds.attrs.get("scene") or ds.attrs.get("scene_name") or ds.attrs.get("title", "")
    seed = ds.attrs.get("seed")
    bits = [str(scene)] if scene else []
    if seed is not None:
        bits.append(f"seed {seed}")
    head = ", ".join(bits)
    return wrap_title(f"{head}: {what}" if head and what else head or what, width)
