"""Beach-model experiments behind the sigma-limit checks (tests and ``docs/paper_reproduction.md``).

The paper replaces transport by omitting pebbles whose size differs from all
others by more than ``e^sigma`` (section 5, Fig. 8). Here the same pebbles
(sizes spread over a factor ``e^2``, shapes starting near (0.3, 0.6) like the
multi-body experiments of :mod:`beachsim.multibody.experiments`, friction10 at
the critical coefficients of the fixed point (0.5, 0.8)) live on a beach
that either sorts them (null-point transport, segregation number
``Pe = k L^2 / D``) or does not (no transport: every cell holds a mix of
sizes). The measure is the multi-body process's own
(:func:`beachsim.multibody.measures.convergence_summary`: each pebble's distance to the
fixed point when its own shape time reaches ``tau``), applied to the beach's
snapshot trajectories (:func:`beachsim.beach.trajectories.trajectories`).

Run ``python -m beachsim.paper.beach_sigma`` for the tables of the docs.
"""
from __future__ import annotations

import sys

import numpy as np

from beachsim import multibody
from beachsim.box.flows import critical_friction
from beachsim.multibody.experiments import SEGREGATION_CENTER, TARGET, deterministic_distance
from beachsim.beach.model import Beach
from beachsim.beach.trajectories import trajectories

#: domain length (m) and cells of the experiments
LENGTH, N_CELLS = 10.0, 100


def sigma_scene(sort: bool, seed: int, *, n: int = 2000, t_end: float = 8.0, restoring_rate: float = 50.0,
                segregation_number: float = 1e5, shape_drift: float = 0.0, size_factor: float = np.exp(2.0),
                center=SEGREGATION_CENTER) -> dict:
    """The scene of the sigma-limit experiment.

    ``sort=True``: null-point transport with rate ``restoring_rate`` (1/time)
    and diffusivity ``k L^2 / segregation_number`` (a size's positional spread
    is ``L / sqrt(Pe)``); fine and coarse lengths 0.01 and 200 mm span the
    domain, so every size of the run has its null point inside it.
    ``sort=False``: the same pebbles without transport, uniform over the cells.
    Lengths are log-uniform on [20, 20 size_factor] mm, ratios normal around
    ``center`` with sd 0.01, the sand threshold 1e-3 mm (as the multi-body
    runs), snapshots every 0.02 time units.
    """
    procs = ["transport", "abrasion", "friction"] if sort else ["abrasion", "friction"]
    return {"seed": seed, "processes": procs, "domain": {"length": LENGTH, "n_cells": N_CELLS},
            "initial": {"count": n, "length_distribution": "loguniform", "min_length": 20.0,
                        "max_length": 20.0 * float(size_factor), "shape_distribution": "normal",
                        "y1": center[0], "y2": center[1], "shape_sd": 0.01},
            "transport": {"law": "null_point", "restoring_rate": restoring_rate,
                          "diffusivity": restoring_rate * LENGTH ** 2 / segregation_number,
                          "fine_length": 0.01, "coarse_length": 200.0, "shape_drift": shape_drift},
            "pebbles": {"sand_threshold": 1e-3},
            "friction": {"law": "friction10", "fixed_point": list(TARGET)},
            "time": {"dt": 0.005, "t_end": t_end, "output_every": 10**6, "splitting": "strang"},
            "output": {"snapshot_times": [float(t) for t in np.arange(0.0, t_end + 1e-9, 0.02)],
                       "diagnostics": ["count"]}}


def convergence(cfg: dict, taus=(multibody.TAU_EVAL,)) -> list[dict]:
    """Run a scene; the multi-body convergence summary at each shape time in ``taus``."""
    tr = trajectories(Beach(cfg).run())
    return [multibody.convergence_summary(tr, TARGET, float(t)) for t in taus]


def initial_pebbles(cfg: dict) -> np.ndarray:
    """The t = 0 pebbles of a scene as multi-body rows ``(y1, y2, y3)`` (the same draw as the beach run)."""
    c = dict(cfg, processes=[], time=dict(cfg["time"], t_end=cfg["time"]["dt"]),
             output=dict(cfg["output"], snapshot_times=[0.0]))
    ds = Beach(c).run()
    u1, u2, u3 = (ds[f"pebble_u{i}"].values for i in (1, 2, 3))
    return np.stack([u1 / u3, u2 / u3, u3], axis=1)


def markov_reference(sigma, seed: int, tau: float = multibody.TAU_EVAL, dt: float = 1e-3) -> dict:
    """The multi-body process with omission ``sigma`` (None: none) from the sigma scene's pebbles."""
    cfg = sigma_scene(True, seed)
    y0 = initial_pebbles(cfg)
    nu_s, nu_r = critical_friction(*TARGET, "friction10")
    n = y0.shape[0]
    ds = multibody.simulate(y0, n_steps=int(3 * n * tau / dt) + 10 * n, dt=dt, nu_s=nu_s, nu_r=nu_r,
                         law="friction10", draw="sigma" if sigma else "uncorrelated", sigma=sigma, seed=seed,
                         record_every=max(1, n // 2), sand_size=1e-3, tau_end=1.05 * tau, target=TARGET)
    return multibody.convergence_summary(ds, TARGET, tau)


def _row(label, summaries, tau):
    m = np.array([s["metric"] for s in summaries])
    r = [s["n_reached"] / s["n_pebbles"] for s in summaries]
    o = [s["n_omitted_before"] / s["n_pebbles"] for s in summaries]
    val = "no pebble reached tau" if np.all(np.isnan(m)) else \
        f"{np.nanmean(m):.4f} ({np.nanmin(m):.4f} - {np.nanmax(m):.4f})"
    return f"| {label} | {tau:g} | {val} | {np.mean(r):.3f} | {np.mean(o):.3f} |"


_HEAD = "| beach | tau | convergence metric, mean (min - max) over seeds | fraction reaching tau | fraction omitted |"


def tables(seeds=(1, 2, 3)) -> str:
    """The Markdown tables of ``docs/paper_reproduction.md`` (sorting vs mixed, Pe and rate sweeps, shape drift)."""
    tau = multibody.TAU_EVAL
    out = [f"Deterministic self-dual flow from {SEGREGATION_CENTER}: distance {deterministic_distance(SEGREGATION_CENTER, tau):.4f} "
           f"at tau = {tau:g}, {deterministic_distance(SEGREGATION_CENTER, tau / 3):.4f} at tau = {tau / 3:g}.", "",
           _HEAD, "|---|---|---|---|---|"]
    for sort, label in ((True, "sorting, Pe = 1e5, k = 50"), (False, "mixed (no transport)")):
        res = [convergence(sigma_scene(sort, s), (tau / 3, tau)) for s in seeds]
        out.append(_row(label, [r[0] for r in res], tau / 3))
        out.append(_row(label, [r[1] for r in res], tau))
    out += ["", "Segregation number (k = 50) and transport rate (Pe = 1e5):", "",
            _HEAD, "|---|---|---|---|---|"]
    for pe in (1e2, 1e3, 1e4):
        res = [convergence(sigma_scene(True, s, segregation_number=pe), (tau,))[0] for s in seeds]
        out.append(_row(f"sorting, Pe = {pe:g}, k = 50", res, tau))
    for k in (0.5, 5.0):
        res = [convergence(sigma_scene(True, s, restoring_rate=k), (tau,))[0] for s in seeds]
        out.append(_row(f"sorting, Pe = 1e5, k = {k:g}", res, tau))
    for sd in (0.0, 200.0):
        res = [convergence(sigma_scene(True, s, segregation_number=1e3, shape_drift=sd), (tau,))[0] for s in seeds]
        out.append(_row(f"sorting, Pe = 1e3, k = 50, shape drift {sd:g} m/time", res, tau))
    out += ["", "The multi-body process (`beachsim.multibody.process.simulate`, relative step 1e-3, sigma rule "
            f"`{multibody.DEFAULT_SIGMA_RULE}`) from the same pebbles:", "",
            _HEAD.replace("beach", "process"), "|---|---|---|---|---|"]
    for sig in (None, 2.0, 0.5, 0.1):
        res = [markov_reference(sig, s, tau) for s in seeds]
        out.append(_row(f"multi-body, sigma = {sig}" if sig else "multi-body, no omission", res, tau))
    return "\n".join(out) + "\n"


if __name__ == "__main__":
    sys.stdout.write(tables())
