"""Per-pebble trajectories from a beach run's snapshots, in the layout of the multi-body process.

:func:`trajectories` pivots the ragged snapshot arrays (``obs``) of a
:meth:`beachsim.beach.Beach.run` dataset into ``(time, pebble)`` arrays with
the variables :func:`beachsim.multibody.process.simulate` returns (``y1, y2, y3, tau``,
``final_*``, ``hard``, ``left_reason``), so the multi-body process's own
convergence measure (:func:`beachsim.multibody.measures.convergence_metric`, each pebble
evaluated when its shape time reaches a given value) applies to the beach
unchanged. A pebble missing from a later snapshot left the beach (ground to
sand or exported) after its last snapshot; its ``final_*`` values are those of
that snapshot, so snapshots should be dense enough in shape time.
"""
from __future__ import annotations

import numpy as np
import xarray as xr


def trajectories(ds: xr.Dataset) -> xr.Dataset:
    """``(time, pebble)`` trajectories of every pebble seen in the snapshots of ``ds``.

    Raises
    ------
    ValueError
        If ``ds`` has no snapshots (``output.snapshot_times`` was empty).
    """
    if "snapshot_count" not in ds:
        raise ValueError("the dataset has no per-pebble snapshots; set output.snapshot_times in the scene")
    counts = ds["snapshot_count"].values.astype(np.int64)
    pid_all = ds["pebble_id"].values
    pids = np.unique(pid_all)
    col = np.searchsorted(pids, pid_all)
    row = np.repeat(np.arange(counts.size), counts)
    n_t, n_p = counts.size, pids.size
    out = {}
    for name in ("u1", "u2", "u3", "tau", "x"):
        a = np.full((n_t, n_p), np.nan)
        a[row, col] = ds[f"pebble_{name}"].values
        out[name] = a
    last = np.full(n_p, -1)
    np.maximum.at(last, col, row)
    final = {k: out[k][last, np.arange(n_p)] for k in out}
    tp = ("time", "pebble")
    y3 = out["u3"]
    data = {
        "y1": (tp, out["u1"] / y3, {"units": "1"}),
        "y2": (tp, out["u2"] / y3, {"units": "1"}),
        "y3": (tp, y3, {"units": "mm"}),
        "tau": (tp, out["tau"], {"units": "time/mm"}),
        "x": (tp, out["x"], {"units": "m"}),
        "final_y1": ("pebble", final["u1"] / final["u3"], {"units": "1"}),
        "final_y2": ("pebble", final["u2"] / final["u3"], {"units": "1"}),
        "final_y3": ("pebble", final["u3"], {"units": "mm"}),
        "final_tau": ("pebble", final["tau"], {"units": "time/mm"}),
        "hard": ("pebble", np.zeros(n_p, dtype=bool), {}),
        # 0 still on the beach at the last snapshot, 1 left (sand or exported) after its last snapshot
        "left_reason": ("pebble", (last < n_t - 1).astype(np.int8), {}),
    }
    return xr.Dataset(data, coords={"time": ("time", ds["snapshot_time"].values), "pebble": ("pebble", pids)},
                      attrs=dict(ds.attrs))
