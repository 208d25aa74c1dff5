"""Measuring beach runs for accuracy studies: shipped scenes scaled down, final pebbles, weak errors.

Used by ``benchmarks/bench_weak_error.py`` and the accuracy tests to choose
and check the levels of :mod:`beachsim.config.accuracy`.
"""
from __future__ import annotations

import time

import numpy as np
from scipy.stats import wasserstein_distance

from beachsim.beach import Beach
from beachsim.config.values import check_positive
from beachsim.scenes.files import read_toml, resolve_scene

__all__ = ["BEACH_STATS", "shipped_beach_scene", "beach_final_pebbles", "beach_statistics", "paired_weak_errors"]

#: statistics of the active pebbles compared by :func:`paired_weak_errors`
BEACH_STATS = ("mean_y1", "mean_y2", "mean_length", "count", "mean_x", "grading")


def shipped_beach_scene(name: str, *, scale: float, seed: int, settings: dict,
                        t_end: float | None = None) -> dict:
    """A shipped beach scene (raw dict) prepared for accuracy measurements.

    ``scale`` times its pebbles (initial count and supply rate: the in-cell
    pairing makes the law of a pebble independent of the count), the given
    ``seed``, numerical ``settings`` (dotted keys, e.g. ``{"time.dt": 0.005}``),
    optionally another end time (model time units), and the cheapest output
    (totals at ``t = 0`` and ``t_end`` only).
    """
    check_positive(scale, "scale")
    raw = read_toml(resolve_scene(name))
    if "experiment" in raw:
        raise ValueError(f"scene {name!r} is an experiment scene, not a beach scene")
    raw["seed"] = int(seed)
    ini = raw.setdefault("initial", {})
    ini["count"] = max(2, int(round(ini.get("count", 10000) * scale)))
    if "supply" in raw.get("processes", []):
        raw.setdefault("supply", {})["rate"] = raw["supply"].get("rate", 100.0) * scale
    raw.setdefault("output", {}).update(diagnostics=["count"], snapshot_times=[])
    tm = raw.setdefault("time", {})
    if t_end is not None:
        tm["t_end"] = float(t_end)
    tm["output_every"] = 10**6  # t = 0 and t_end only
    for dotted, v in settings.items():
        sec, key = dotted.split(".")
        raw.setdefault(sec, {})[key] = v
    return raw


def beach_final_pebbles(scene: dict) -> tuple[dict[str, np.ndarray], float]:
    """Run a beach scene; the final active pebbles and the wall time of the run (s).

    Returns ``({"y1", "y2", "length" (mm), "x" (m), "substeps"}, wall)``;
    ``substeps`` is the run's mean number of sub-steps per pair update.
    """
    b = Beach(scene)
    t0 = time.perf_counter()
    ds = b.run()
    wall = time.perf_counter() - t0
    p = b.pebbles()
    u3 = p["u3"]
    return {"y1": p["u1"] / u3, "y2": p["u2"] / u3, "length": 2.0 * u3, "x": p["x"],
            "substeps": float(ds.attrs.get("abrasion_mean_substeps", 0.0))}, wall


def beach_statistics(sample: dict) -> dict[str, float]:
    """:data:`BEACH_STATS` of a :func:`beach_final_pebbles` sample.

    Means of ``y1``, ``y2``, length (mm) and position ``x`` (m), the count, and
    the grading ``corr(x, ln length)`` (NaN with fewer than 3 pebbles or all at one x).
    """
    n = sample["x"].size
    if n == 0:
        return {**{k: float("nan") for k in BEACH_STATS}, "count": 0}
    grading = (float(np.corrcoef(sample["x"], np.log(sample["length"]))[0, 1])
               if n > 2 and np.ptp(sample["x"]) > 0 and np.ptp(sample["length"]) > 0 else float("nan"))
    return {"mean_y1": float(sample["y1"].mean()), "mean_y2": float(sample["y2"].mean()),
            "mean_length": float(sample["length"].mean()), "count": n, "mean_x": float(sample["x"].mean()),
            "grading": grading}


def paired_weak_errors(samples, refs) -> dict:
    """Weak errors of runs against references paired by seed.

    ``samples[k]`` and ``refs[k]`` are :func:`beach_final_pebbles` samples of
    the same scene and seed (hence the same initial population, whose
    sampling noise then cancels) at two numerical settings. Returns, for each
    of :data:`BEACH_STATS`, ``(mean difference, its standard error)`` over the
    pairs, and ``W1_y1``, ``W1_y2``, ``W1_length`` (mm), ``W1_x`` (m): the 1D
    Wasserstein distances between the pooled distributions.
    """
    if len(samples) != len(refs) or not samples:
        raise ValueError(f"samples and refs must be non-empty lists of equal length; got {len(samples)} "
                         f"and {len(refs)}")
    d = np.array([[beach_statistics(a)[s] - beach_statistics(b)[s] for s in BEACH_STATS]
                  for a, b in zip(samples, refs)], dtype=float)
    out: dict = {}
    for i, s in enumerate(BEACH_STATS):
        col = d[:, i][np.isfinite(d[:, i])]
        out[s] = (float(col.mean()) if col.size else float("nan"),
                  float(col.std(ddof=1) / np.sqrt(col.size)) if col.size > 1 else float("nan"))
    for v in ("y1", "y2", "length", "x"):
        a = np.concatenate([smp[v] for smp in samples])
        b = np.concatenate([smp[v] for smp in refs])
        out[f"W1_{v}"] = float(wasserstein_distance(a, b)) if a.size and b.size else float("nan")
    return out
