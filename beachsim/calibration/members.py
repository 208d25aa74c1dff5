"""Calibration's members, run by the ensemble's one member runner: candidates become ensemble members.

A candidate (fitted keys -> values) is evaluated as ``members`` ordinary
beach runs, one per common seed, through :func:`beachsim.ensemble.evaluate`
(so calibration shares the ensemble's retries, user processes and member
runner :func:`beachsim.ensemble.member.run_member`). Each member is the
scene :func:`member_scene` (output only at t = 0 and t_end: outputs observe,
they do not change the run) with the candidate's values as ``--set``
overrides (:func:`candidate_overrides`, exact: ``repr`` of a float reads
back bit for bit) and its seed, validated on its worker (``evaluate(validate="workers")``;
:func:`beachsim.calibration.calibrate` validated the scene and the fitted keys first). On the
worker :func:`reduce_run` reduces the member to the model's counterpart of each observation
(:class:`Plan`), reading its final pebbles.
"""
from __future__ import annotations

import copy
from dataclasses import dataclass, field
from functools import partial

import numpy as np

from beachsim.beach.grain_stats import field_measures
from beachsim.box.field_shape import SNEED_FOLK_CLASSES
from beachsim.calibration.parameters import CalibrationError
from beachsim.ensemble import evaluate


@dataclass
class Plan:
    """Where the observations sit on the scene's grid (cells of stations and zones).

    Attributes
    ----------
    profile_cells : (n,) int array or None
        Cell of each size-profile station.
    ratio_zones, zingg_zones : list of (n_cells,) bool arrays
        Cells whose centres lie in each zone.
    sample_cells : (m,) int array or None
        Cell of each pebble-sample station (one entry, -1, for a sample
        without positions: the whole beach).
    grain_zones : list of ((n_cells,) bool array, tuple of str, str)
        Per ``[[grain_size]]`` target: its cells, the measures it gives
        (:data:`beachsim.observations.GRAIN_MEASURES`) and its weighting.
    sneed_folk_zones : list of (n_cells,) bool arrays
        Cells of each ``[[sneed_folk]]`` target.
    """

    profile_cells: np.ndarray | None = None
    ratio_zones: list = field(default_factory=list)
    zingg_zones: list = field(default_factory=list)
    sample_cells: np.ndarray | None = None
    grain_zones: list = field(default_factory=list)
    sneed_folk_zones: list = field(default_factory=list)


def cell_of(x, length: float, n_cells: int) -> np.ndarray:
    """Cell index of positions ``x`` (m) on a domain of ``length`` m cut into ``n_cells`` cells."""
    return np.clip((np.asarray(x, dtype=float) * n_cells / length).astype(np.int64), 0, n_cells - 1)


def member_scene(config: dict) -> dict:
    """A deep copy of the scene ``config`` with outputs at t = 0 and t_end only (no snapshot)."""
    cfg = copy.deepcopy(config)
    cfg.setdefault("output", {})["snapshot_times"] = []
    cfg.setdefault("time", {})["output_every"] = 10**9
    return cfg


def candidate_overrides(values: dict) -> list[str]:
    """``{"section.key": value}`` -> ``["section.key=<repr(float(value))>", ...]`` (reads back exactly)."""
    return [f"{k}={float(v)!r}" for k, v in values.items()]


def reduce_run(ds, pebbles: dict, plan: Plan) -> dict:
    """The model's counterparts of the observations at the final time of a run.

    Parameters
    ----------
    ds : xarray.Dataset
        The member's output.
    pebbles : dict
        Its final pebbles (``Beach.pebbles()``).
    plan : Plan
        The cells of the observations.

    Returns
    -------
    dict
        ``profile``: mean long axis ``2 u3`` (mm) of the station cells (the
        ``mean_length`` diagnostic), ``profile_var`` its variance over the
        cell's pebbles (mm^2) and ``profile_n`` their number; ``ratio``: per zone the count-weighted
        mean ``(y1, y2)`` of its cells; ``zingg``: per zone the
        count-weighted Zingg fractions; ``sample``: per station the final
        pebbles of its cell as columns ``(ln length, y1, y2)``; ``grain_size``:
        per zone the measures its target gives, of the zone's final pebbles
        with the target's weighting (:func:`beachsim.beach.grain_stats.field_measures`,
        b-axis ``2 u2``); ``sneed_folk``: per zone the Sneed & Folk class
        fractions. An empty cell or zone gives NaN.
    """
    out = {}
    last = ds.isel(time=-1)
    count = last["count"].values.astype(float)
    if plan.profile_cells is not None:
        out["profile"] = last["mean_length"].values.reshape(-1)[plan.profile_cells]  # a 2D beach: flat cells
        # the variance of the long axis in each station's cell: the model's sampling variance of a station
        # mean of n pebbles is this over n (the misfit's weight when the profile gives its counts)
        length = 2.0 * pebbles["u3"]
        n = np.array([np.count_nonzero(pebbles["cell"] == c) for c in plan.profile_cells])
        out["profile_var"] = np.array([np.var(length[pebbles["cell"] == c], ddof=1) if k > 1 else np.nan
                                       for c, k in zip(plan.profile_cells, n)])
        out["profile_n"] = n.astype(float)
    if plan.ratio_zones:
        y1, y2 = np.nan_to_num(last["mean_y1"].values), np.nan_to_num(last["mean_y2"].values)
        r = []
        for z in plan.ratio_zones:
            n = count[z].sum()
            r.append([(count[z] * y1[z]).sum() / n, (count[z] * y2[z]).sum() / n] if n else [np.nan, np.nan])
        out["ratio"] = np.array(r)
    if plan.zingg_zones:
        zf = np.nan_to_num(last["zingg_fraction"].values)
        r = []
        for z in plan.zingg_zones:
            n = count[z].sum()
            r.append((count[z, None] * zf[z]).sum(axis=0) / n if n else np.full(zf.shape[1], np.nan))
        out["zingg"] = np.array(r)
    for key, zones in (("grain_size", plan.grain_zones), ("sneed_folk", plan.sneed_folk_zones)):
        if not zones:
            continue
        r = []
        for z in zones:
            mask, names, weighting = z if key == "grain_size" else (z, SNEED_FOLK_CLASSES, "count")
            sel = mask[pebbles["cell"]]
            m = field_measures(pebbles["u1"][sel], pebbles["u2"][sel], pebbles["u3"][sel], weighting)
            if not m["n"]:
                r.append(np.full(len(names), np.nan))
            else:
                r.append(np.array([m["sneed_folk"][n] if key == "sneed_folk" else m[n] for n in names]))
        out[key] = np.concatenate(r)
    if plan.sample_cells is not None:
        cols = np.stack([np.log(2.0 * pebbles["u3"]), pebbles["u1"] / pebbles["u3"], pebbles["u2"] / pebbles["u3"]],
                        axis=1)
        out["sample"] = [cols if c < 0 else cols[pebbles["cell"] == c] for c in plan.sample_cells]
    return out


def evaluate_candidates(client, config: dict, candidates: list[dict], seeds, plan: Plan, *,
                        processes: dict | None = None, source: str = "scene", resume=None,
                        runners=None) -> list[list[dict]]:
    """Run every candidate's members at once with :func:`beachsim.ensemble.evaluate` and reduce them.

    Parameters
    ----------
    client : distributed.Client
        Where the members run.
    config : dict
        The validated scene (:func:`member_scene` is applied here).
    candidates : list of dict
        Fitted key -> value of each candidate.
    seeds : sequence of int
        The common member seeds (every candidate runs all of them).
    plan : Plan
        The cells of the observations (:func:`reduce_run`).
    processes : dict, optional
        User process classes (name -> class) the scene lists.
    source : str
        The scene's name in error messages.
    resume : path, optional
        A directory of finished members (``evaluate(..., resume=)``): those
        found there are not run again.
    runners : RunnerPool, optional
        The client's member runners (``evaluate(..., runners=)``): the batch
        goes to them instead of the scheduler.

    Returns
    -------
    list of list of dict
        Per candidate, per seed (in the order given), :func:`reduce_run`'s result.

    Raises
    ------
    CalibrationError
        A member failed (naming the candidate's values, the seed and the message).
    """
    seeds = [int(s) for s in seeds]
    members = [(candidate_overrides(v), s) for v in candidates for s in seeds]
    res = evaluate(member_scene(config), members, client=client, reduce=partial(reduce_run, plan=plan),
                   final_pebbles=True, processes=processes, name=source, resume=resume, members_per_task="auto",
                   validate="workers", runners=runners)
    m = len(seeds)
    out = []
    for i, values in enumerate(candidates):
        got = res[i * m:(i + 1) * m]
        for r in got:
            if not r.ok:
                where = ", ".join(f"{k} = {v!r}" for k, v in values.items())
                raise CalibrationError(f"{source}: the member with seed {r.seed} at {where} failed: {r.message}")
        out.append([r.value for r in got])
    return out
