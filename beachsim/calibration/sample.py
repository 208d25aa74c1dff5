"""The pebble sample a field campaign would collect from the model: ``beachsim sample``.

At a station ``x`` (m) and time ``t`` the sample is drawn from the pebbles
of the cell containing ``x``:

* **per-pebble** (the file has a snapshot at ``t``, ``output.snapshot_times``):
  ``n`` of that cell's pebbles drawn uniformly without replacement (all of
  them if the cell holds fewer) - exactly what a campaign picking pebbles at
  random would measure;
* **from the distributions** (no snapshot at ``t``; ``t`` must be an output
  time): lengths from the cell's ``size_distribution`` (bin by its count,
  log-uniform within the bin; the first and last bins, which also count the
  lengths outside them, are treated as their own range) and ``(y1, y2)``
  from its ``shape_distribution`` (bin by count, uniform within the bin,
  reflected into ``y1 <= y2``), drawn independently: the joint
  size-shape dependence and anything finer than the bins is lost.

Axes are full lengths (``long = 2 u3``, ``intermediate = y2 long``,
``short = y1 long``); the ``time`` column holds the model time and
``lithology`` is empty (the model's pebbles carry none).
"""
from __future__ import annotations

import numpy as np

from beachsim.calibration.members import cell_of
from beachsim.calibration.parameters import CalibrationError
from beachsim.observations import PebbleSample


#: most pebbles ``beachsim sample`` draws per station. A field campaign measures 10^2-10^3 pebbles per
#: station; at 10^6 the draw takes about a second and ~100 MB (the five axis columns, the draw's
#: temporaries) and the CSV about 60 MB per station. Beyond, sample several files or seeds.
MAX_PER_STATION = 10 ** 6


def check_n(n) -> None:
    """Refuse a ``--n`` (pebbles per station) that is not an integer in ``[1, MAX_PER_STATION]``.

    Raises
    ------
    CalibrationError
        Naming ``--n``, the value and the allowed range.
    """
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or not 1 <= n <= MAX_PER_STATION:
        raise CalibrationError(f"--n: {n!r} is not allowed; allowed: an integer in [1, {MAX_PER_STATION}] "
                               f"(pebbles per station; a field campaign measures 10^2-10^3)")


def _times_match(a, t):
    return np.abs(np.asarray(a, dtype=float) - t) <= 1e-9 * max(1.0, abs(t))


def sample_pebbles(x, u1, u2, u3, cells, station: float, t: float, n: int, rng, length: float, n_cells: int):
    """``n`` pebbles (without replacement) of the cell containing ``station`` from per-pebble arrays."""
    c = int(cell_of(station, length, n_cells))
    idx = np.flatnonzero(cells == c)
    pick = idx if idx.size <= n else np.sort(rng.choice(idx, n, replace=False))
    long = 2.0 * u3[pick]
    k = pick.size
    return PebbleSample(long, 2.0 * u2[pick], 2.0 * u1[pick], np.full(k, float(station)), np.full(k, float(t)),
                        [""] * k, "<model>")


def _from_distributions(ds, it, c, station, t, n, rng):
    sd = ds["size_distribution"].values[it, c].astype(float)
    sh = ds["shape_distribution"].values[it, c].astype(float)
    if sd.sum() == 0:
        return PebbleSample(*(np.zeros(0),) * 5, [], "<model>")
    le = ds["length_bin_bounds"].values
    b = rng.choice(sd.size, n, p=sd / sd.sum())
    long = np.exp(rng.uniform(np.log(le[b, 0]), np.log(le[b, 1])))
    e1, e2 = ds["y1_bin_bounds"].values, ds["y2_bin_bounds"].values
    flat = rng.choice(sh.size, n, p=(sh / sh.sum()).ravel())
    i1, i2 = np.unravel_index(flat, sh.shape)
    y1 = rng.uniform(e1[i1, 0], e1[i1, 1])
    y2 = rng.uniform(e2[i2, 0], e2[i2, 1])
    y1, y2 = np.minimum(y1, y2), np.maximum(y1, y2)
    return PebbleSample(long, y2 * long, y1 * long, np.full(n, float(station)), np.full(n, float(t)), [""] * n,
                        "<model>")


def sample_output(ds, at, n: int, seed: int = 0) -> tuple[PebbleSample, list[str]]:
    """Sample a beach output at stations ``at = [(x, t), ...]`` (module docstring).

    Parameters
    ----------
    ds : xarray.Dataset
        Written by ``beachsim run`` (``Beach.run``).
    at : list of (float, float)
        Station position (m) and time (model time) of each station.
    n : int
        Pebbles per station, in ``[1, MAX_PER_STATION]``.
    seed : int
        Seed of the draw.

    Returns
    -------
    (PebbleSample, list of str)
        The pebbles of every station, and one line per station saying how it was drawn.

    Raises
    ------
    CalibrationError
        A station outside the domain, a time that is neither a snapshot nor
        an output time, or ``n`` outside ``[1, MAX_PER_STATION]`` (:func:`check_n`).
    """
    check_n(n)
    rng = np.random.default_rng(seed)
    bounds = ds["x_bounds"].values
    length, n_cells = float(bounds[-1, 1]), bounds.shape[0]
    parts, how = [], []
    for x, t in at:
        if not 0.0 <= x <= length:
            raise CalibrationError(f"--at x={x}: outside the domain [0, {length}] m")
        snap = np.flatnonzero(_times_match(ds["snapshot_time"].values, t)) if "snapshot_time" in ds else []
        if len(snap):
            s = int(snap[0])
            counts = ds["snapshot_count"].values.astype(np.int64)
            sl = slice(int(counts[:s].sum()), int(counts[:s + 1].sum()))
            px = ds["pebble_x"].values[sl]
            part = sample_pebbles(px, ds["pebble_u1"].values[sl], ds["pebble_u2"].values[sl],
                                  ds["pebble_u3"].values[sl], cell_of(px, length, n_cells), x, t, n, rng, length,
                                  n_cells)
            how.append(f"x={x:g} m, t={t:g}: {len(part)} pebbles from the per-pebble snapshot")
        else:
            it = np.flatnonzero(_times_match(ds["time"].values, t))
            if not len(it):
                snaps = list(ds["snapshot_time"].values) if "snapshot_time" in ds else []
                raise CalibrationError(f"--at t={t}: not an output time ({', '.join(f'{v:g}' for v in ds.time.values)})"
                                       f" nor a snapshot time ({', '.join(f'{v:g}' for v in snaps) or 'none'})")
            missing = [v for v in ("size_distribution", "shape_distribution") if v not in ds]
            if missing:
                raise CalibrationError(f"--at t={t}: no snapshot at t, and the file has no {' or '.join(missing)} "
                                       f"(output.diagnostics) to draw from")
            part = _from_distributions(ds, int(it[0]), int(cell_of(x, length, n_cells)), x, t, n, rng)
            how.append(f"x={x:g} m, t={t:g}: {len(part)} pebbles from the cell's size and shape distributions "
                       f"(no snapshot at t; size and shape drawn independently, within bins)")
        parts.append(part)
    cat = {k: np.concatenate([getattr(p, k) for p in parts]) for k in ("long", "intermediate", "short", "x", "time")}
    return PebbleSample(**cat, lithology=sum((p.lithology for p in parts), []), source="<model>"), how
