"""A small synthetic beach dataset with the beach model's output layout, for examples and tests.

It is *not* a simulation: pebbles are drawn per cell and time from simple
distributions (sizes graded up-beach and shrinking in time, shapes drifting
towards a chosen point) and binned exactly as the model's diagnostics are, so
that every plot can be exercised without running the model. Layout (issue 4):
dims ``time``, ``x`` (cell centres, m, with ``x_bounds``), ``length_bin``
(log-spaced, mm), ``y1_bin``, ``y2_bin``, ``zingg_class``; variables
``count``, ``volume``, ``sand_volume``, ``mean_length``, ``mean_y1``,
``mean_y2`` over (time, x), ``size_distribution`` (time, x, length_bin),
``shape_distribution`` (time, x, y1_bin, y2_bin), ``zingg_fraction`` (time,
x, zingg_class), domain totals over time and optional per-pebble snapshots as a
CF contiguous ragged array (``snapshot_time``, ``snapshot_count`` over
``snapshot``; ``pebble_id``, ``pebble_u1..u3``, ``pebble_x``, ``pebble_tau`` over ``obs``).
"""
from __future__ import annotations

import numpy as np
import xarray as xr

from beachsim.plots.zingg import zingg_class
from beachsim.config.options import PAPER_FIXED_POINT

ZINGG_CLASSES = ("disc", "equant", "blade", "rod")


def synthetic_beach_dataset(*, n_x: int = 16, n_time: int = 5, per_cell: int = 300, grading: float = 1.0,
                            target=PAPER_FIXED_POINT, snapshots: bool = True, seed: int = 0,
                            length: float = 40.0) -> xr.Dataset:
    """Synthetic output of a beach run (see the module docstring).

    Parameters
    ----------
    n_x, n_time : int
        Number of cells and of output times.
    per_cell : int
        Pebbles drawn per cell at the first time (fewer later: some turn to sand).
    grading : float
        Strength of the up-beach coarsening (0: no cross-shore grading).
    target : (float, float)
        Shape point the mean shape drifts towards over time.
    snapshots : bool
        Add per-pebble snapshots of 12 pebbles at every output time.
    seed : int
        Seed of the numpy ``Generator``.
    length : float
        Beach width L, m.
    """
    rng = np.random.default_rng(seed)
    xe = np.linspace(0.0, length, n_x + 1)
    x = 0.5 * (xe[1:] + xe[:-1])
    t = np.linspace(0.0, 20.0, n_time)
    le = np.geomspace(1.0, 256.0, 25)
    ye = np.linspace(0.0, 1.0, 21)
    shape3 = (n_time, n_x)
    cnt = np.zeros(shape3)
    vol = np.zeros(shape3)
    mlen = np.full(shape3, np.nan)
    my1 = np.full(shape3, np.nan)
    my2 = np.full(shape3, np.nan)
    sdist = np.zeros(shape3 + (len(le) - 1,))
    hdist = np.zeros(shape3 + (len(ye) - 1, len(ye) - 1))
    zfrac = np.full(shape3 + (4,), np.nan)
    for it, ti in enumerate(t):
        frac = ti / t[-1] if t[-1] > 0 else 0.0
        for ix, xi in enumerate(x):
            n = max(int(per_cell * (1.0 - 0.3 * frac)), 0)
            if ix == n_x - 1 and it == n_time - 1:
                n = 0  # one empty cell: plots must cope with NaN means
            u3 = np.exp(rng.normal(np.log(20.0) + grading * (xi / length - 0.5), 0.3, n)) * (1.0 - 0.4 * frac)
            a = np.clip(rng.normal(0.35 + (target[0] - 0.35) * frac, 0.12, n), 0.02, 1.0)
            b = np.clip(rng.normal(0.6 + (target[1] - 0.6) * frac, 0.12, n), 0.02, 1.0)
            y1, y2 = np.minimum(a, b), np.maximum(a, b)
            cnt[it, ix] = n
            if n == 0:
                continue
            vol[it, ix] = np.sum(4.0 / 3.0 * np.pi * y1 * y2 * u3 ** 3)
            mlen[it, ix] = np.mean(2.0 * u3)
            my1[it, ix], my2[it, ix] = y1.mean(), y2.mean()
            sdist[it, ix] = np.histogram(2.0 * u3, le)[0]
            hdist[it, ix] = np.histogram2d(y1, y2, [ye, ye])[0]
            cls = zingg_class(y1, y2)
            zfrac[it, ix] = [np.mean(cls == c) for c in ZINGG_CLASSES]
    sand = np.cumsum(np.full(shape3, 50.0), axis=0) - 50.0
    ds = xr.Dataset(
        {
            "count": (("time", "x"), cnt, {"units": "1", "long_name": "number of pebbles"}),
            "volume": (("time", "x"), vol, {"units": "mm3", "long_name": "pebble volume"}),
            "sand_volume": (("time", "x"), sand, {"units": "mm3", "long_name": "sand volume"}),
            "mean_length": (("time", "x"), mlen, {"units": "mm", "long_name": "mean pebble length 2 u3"}),
            "mean_y1": (("time", "x"), my1, {"units": "1", "long_name": "mean box ratio y1 = u1/u3"}),
            "mean_y2": (("time", "x"), my2, {"units": "1", "long_name": "mean box ratio y2 = u2/u3"}),
            "size_distribution": (("time", "x", "length_bin"), sdist,
                                  {"units": "1", "long_name": "pebble count per length bin"}),
            "shape_distribution": (("time", "x", "y1_bin", "y2_bin"), hdist,
                                   {"units": "1", "long_name": "pebble count per (y1, y2) bin"}),
            "zingg_fraction": (("time", "x", "zingg_class"), zfrac,
                               {"units": "1", "long_name": "fraction of pebbles per Zingg class"}),
            "x_bounds": (("x", "nv"), np.stack([xe[:-1], xe[1:]], 1)),
            "length_bin_bounds": (("length_bin", "nv"), np.stack([le[:-1], le[1:]], 1)),
            "y1_bin_bounds": (("y1_bin", "nv"), np.stack([ye[:-1], ye[1:]], 1)),
            "y2_bin_bounds": (("y2_bin", "nv"), np.stack([ye[:-1], ye[1:]], 1)),
            "total_count": ("time", cnt.sum(1), {"units": "1", "long_name": "pebbles in the domain"}),
            "total_volume": ("time", vol.sum(1), {"units": "mm3", "long_name": "pebble volume in the domain"}),
            "total_sand_volume": ("time", sand.sum(1), {"units": "mm3", "long_name": "sand volume in the domain"}),
        },
        coords={
            "time": ("time", t, {"units": "1", "long_name": "time (Eikonal units)"}),
            "x": ("x", x, {"units": "m", "long_name": "cross-shore distance from the seaward edge",
                           "bounds": "x_bounds"}),
            "length_bin": ("length_bin", np.sqrt(le[1:] * le[:-1]),
                           {"units": "mm", "long_name": "pebble length 2 u3", "bounds": "length_bin_bounds"}),
            "y1_bin": ("y1_bin", 0.5 * (ye[1:] + ye[:-1]), {"units": "1", "bounds": "y1_bin_bounds"}),
            "y2_bin": ("y2_bin", 0.5 * (ye[1:] + ye[:-1]), {"units": "1", "bounds": "y2_bin_bounds"}),
            "zingg_class": ("zingg_class", list(ZINGG_CLASSES)),
        },
        attrs={"title": "synthetic beach dataset (not a simulation)", "seed": seed, "scene": "synthetic"},
    )
    if snapshots:
        # CF contiguous ragged array over obs, as the model's writer stores snapshots
        n_p = 12
        a = rng.uniform(0.15, 0.95, n_p)
        b = rng.uniform(0.15, 0.95, n_p)
        y1s, y2s = np.minimum(a, b), np.maximum(a, b)
        u3s = rng.uniform(5, 20, n_p)
        ids, u1, u2, u3, counts = [], [], [], [], []
        for k in range(n_time):
            w = (k / max(n_time - 1, 1)) ** 0.7
            alive = np.arange(n_p - k)  # one pebble fewer per snapshot: ground to sand
            p1 = y1s + (target[0] - y1s) * w
            p2 = np.maximum(y2s + (target[1] - y2s) * w, p1)
            size = u3s * (1.0 - 0.5 * w)
            ids.append(alive + 100)
            u3.append(size[alive])
            u1.append((p1 * size)[alive])
            u2.append((p2 * size)[alive])
            counts.append(alive.size)
        n_obs = sum(counts)
        obs = {"pebble_id": (np.concatenate(ids), "1"), "pebble_u1": (np.concatenate(u1), "mm"),
               "pebble_u2": (np.concatenate(u2), "mm"), "pebble_u3": (np.concatenate(u3), "mm"),
               "pebble_x": (rng.uniform(0.0, length, n_obs), "m"),
               "pebble_tau": (np.concatenate([np.full(c, 0.01 * k) for k, c in enumerate(counts)]), "mm-1")}
        for k, (v, units) in obs.items():
            ds[k] = ("obs", v, {"units": units})
        ds["snapshot_time"] = ("snapshot", t, {"units": "1", "long_name": "model time"})
        ds["snapshot_count"] = ("snapshot", np.array(counts), {"sample_dimension": "obs", "units": "1"})
    return ds
