"""Pebble populations (initial and supplied) and the supply process.

A population is described by a section with the keys of
``beachsim.model.schema._population``: a length distribution (``length = 2 u3``,
mm), a distribution of the box ratios ``(y1, y2)`` and a uniform position range.
Pebbles whose smallest half-axis ``y1 length / 2`` would be below the sand
threshold are redrawn: the distributions are truncated there (such pebbles
would be sand on arrival).
"""
from __future__ import annotations

import numpy as np

from beachsim.model.process import Context, Process
from beachsim.model.state import PebbleState, cells_of, pebble_volume

_MAX_ROUNDS = 200


def _lengths(rng, k, p):
    if p["length_distribution"] == "lognormal":
        return np.exp(np.log(p["length"]) + p["log_sd"] * rng.standard_normal(k))
    if p["length_distribution"] == "loguniform":
        return np.exp(rng.uniform(np.log(p["min_length"]), np.log(p["max_length"]), k))
    return np.full(k, float(p["length"]))


def _ratios(rng, k, p):
    kind = p["shape_distribution"]
    if kind == "fixed":
        return np.full(k, float(p["y1"])), np.full(k, float(p["y2"]))
    if kind == "triangle":
        a, b = rng.random(k), rng.random(k)
        return 1.0 - np.maximum(a, b), 1.0 - np.minimum(a, b)  # uniform on 0 < y1 <= y2 <= 1
    return p["y1"] + p["shape_sd"] * rng.standard_normal(k), p["y2"] + p["shape_sd"] * rng.standard_normal(k)


def sample_population(rng: np.random.Generator, k: int, p: dict, sand_threshold: float, domain_length: float,
                      section: str = "population"):
    """Draw ``k`` pebbles: positions (m) and sorted half-axes (mm).

    Returns
    -------
    x, u1, u2, u3 : (k,) arrays

    Raises
    ------
    ValueError
        If the truncation at the sand threshold (or, for ``normal`` shapes, to
        the Zingg triangle) rejects almost every draw.
    """
    length = np.empty(k)
    y1 = np.empty(k)
    y2 = np.empty(k)
    todo = np.arange(k)
    for _ in range(_MAX_ROUNDS):
        if todo.size == 0:
            break
        m = todo.size
        ln, a, b = _lengths(rng, m, p), *_ratios(rng, m, p)
        ok = (a > 0) & (a <= b) & (b <= 1) & (a * ln / 2 >= sand_threshold)
        length[todo[ok]], y1[todo[ok]], y2[todo[ok]] = ln[ok], a[ok], b[ok]
        todo = todo[~ok]
    if todo.size:
        raise ValueError(f"{section}: fewer than 1 in {_MAX_ROUNDS} drawn pebbles has 0 < y1 <= y2 <= 1 and a "
                         f"smallest half-axis >= abrasion.sand_threshold = {sand_threshold} mm; check "
                         f"{section}.length, log_sd, y1, y2, shape_sd")
    x_max = domain_length if p["x_max"] is None else p["x_max"]
    x = rng.uniform(p["x_min"], x_max, k)
    u3 = length / 2.0
    return x, y1 * u3, y2 * u3, u3


def add_population(state: PebbleState, rng, k, p, sand_threshold, ctx: Context, t: float, section: str) -> float:
    """Sample ``k`` pebbles and append them to ``state``; returns their total volume (mm^3)."""
    x, u1, u2, u3 = sample_population(rng, k, p, sand_threshold, ctx.length, section)
    state.append(x, u1, u2, u3, t, cells_of(x, 1.0 / ctx.dx, ctx.n_cells))
    return float(np.sum(pebble_volume.py_func(u1, u2, u3)))


class Supply(Process):
    """New pebbles at a Poisson rate, at a chosen place (default: the seaward cell)."""

    name = "supply"
    section = "supply"
    operator = "transport"
    reads = ()
    writes = ("x", "u1", "u2", "u3", "t_entry", "pid", "status", "cell", "supplied_volume", "supplied_count")
    doc = ("Poisson(rate dt) new pebbles per step with the section's size and shape distributions, uniform "
           "on [x_min, x_max] (default: the seaward cell, e.g. longshore supply)")

    def __init__(self, cfg, ctx: Context):
        super().__init__(cfg, ctx)
        self.p = dict(self.params)
        if self.p["x_max"] is None:  # the seaward cell (the schema checked x_min < dx)
            self.p["x_max"] = ctx.dx
        self.sand = cfg["abrasion"]["sand_threshold"]

    def step(self, state: PebbleState, t: float, dt: float) -> None:
        rng = self.ctx.rngs["supply"]
        k = int(rng.poisson(self.p["rate"] * dt))
        if k:
            state.totals["supplied_volume"] += add_population(state, rng, k, self.p, self.sand, self.ctx, t,
                                                              "supply")
            state.totals["supplied_count"] += k
