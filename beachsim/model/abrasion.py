"""In-cell pairwise abrasion through the unified box flow, and the regroup pass that pairs pebbles.

Each abrasion step

1. **regroup** (:func:`regroup`): the active pebbles are copied, cell by cell,
   into the spare buffer, each cell's segment in uniformly random order (an
   inside-out Fisher-Yates shuffle done while scattering, one uniform draw per
   pebble); pebbles that left during the previous step (status sand or
   exported, volume already booked) are dropped. Pairs are then neighbours in
   memory: ``(s, s+1), (s+2, s+3), ...`` in the segment ``s .. e-1`` of a
   cell, a uniformly random perfect matching of the cell. With an odd count
   the last pebble of the (random) order is the odd one out: it is not abraded
   in this step (each pebble sits out with probability ~ 1/n_c in a cell of
   n_c pebbles);
2. **abrade** (:func:`_abrade_cells`): every pair is advanced by
   ``rate * dt`` of box-equation time by
   :func:`beachsim.unified.pair_step_substepped` (collisional flow plus the
   scene's friction law, each pebble the other's abrader, axes re-sorted).
   The abraded volume ``V_before - V_after`` (inscribed ellipsoids) goes to
   the cell's sand. When a pebble's smallest half-axis falls below the sand
   threshold the pair stops for the rest of the step (the kernel's VANISHED
   status), the pebble becomes sand (status ``SAND``) and its remaining volume
   goes to the cell's sand too; its partner keeps its state at that moment.

Shape time ``tau`` (integral of dt / u3 over the pebble's abrasion, box
time) is accumulated per pebble with the multi-body process's definition.
"""
from __future__ import annotations

import numba
import numpy as np
from numba import prange

from beachsim.analysis import critical_friction
from beachsim.friction import law_code
from beachsim.markov_kernel import _shape_time_increment
from beachsim.model.process import Context, Process
from beachsim.model.state import ACTIVE, SAND, TAU, U1, U2, U3, PebbleState, pebble_volume
from beachsim.unified import SCHEMES, STEP_TOO_LARGE, VANISHED, pair_step_substepped

# columns of the per-cell statistics returned by the abrasion kernel
ST_SAND, ST_FAIL, ST_SUB, ST_PAIRS = range(4)


@numba.njit(cache=True)
def regroup(F, pid, status, cell, n, Fd, pidd, n_cells, gen, start):
    """Copy active pebbles into ``(Fd, pidd)`` grouped by cell, random order within each cell.

    ``start`` (n_cells + 1) receives the segment bounds; ``status`` and
    ``cell`` are rewritten for the new order. Returns the new count.
    """
    start[:] = 0
    for i in range(n):
        if status[i] == ACTIVE:
            start[cell[i] + 1] += 1
    for c in range(n_cells):
        start[c + 1] += start[c]
    fill = start[:n_cells].copy()
    nf = F.shape[0]
    for i in range(n):
        if status[i] != ACTIVE:
            continue
        c = cell[i]
        d = fill[c]
        # inside-out shuffle: the new pebble takes a uniform slot among the m + 1 so far
        j = start[c] + int(gen.random() * (d - start[c] + 1))
        if j > d:
            j = d
        if j != d:
            for r in range(nf):
                Fd[r, d] = Fd[r, j]
            pidd[d] = pidd[j]
        for r in range(nf):
            Fd[r, j] = F[r, i]
        pidd[j] = pid[i]
        fill[c] = d + 1
    for c in range(n_cells):
        for k in range(start[c], start[c + 1]):
            cell[k] = c
            status[k] = ACTIVE
    return start[n_cells]


@numba.njit(parallel=True, cache=True)
def _abrade_cells(F, status, start, n_cells, h, nu_s, nu_r, law, scheme, max_rel, max_sub, sand,
                  sand_volume, stats):
    """Advance every neighbour pair of every cell by box time ``h``; book sand per cell."""
    for c in prange(n_cells):
        acc = 0.0
        n_sand = 0
        n_fail = 0
        n_sub = 0
        n_pairs = 0
        for i in range(start[c], start[c + 1] - 1, 2):
            j = i + 1
            a1, a2, a3 = F[U1, i], F[U2, i], F[U3, i]
            b1, b2, b3 = F[U1, j], F[U2, j], F[U3, j]
            v_before = pebble_volume(a1, a2, a3) + pebble_volume(b1, b2, b3)
            r = pair_step_substepped(a1, a2, a3, b1, b2, b3, h, nu_s, nu_r, law, scheme, max_rel, max_sub, sand)
            F[U1, i], F[U2, i], F[U3, i] = r[0], r[1], r[2]
            F[U1, j], F[U2, j], F[U3, j] = r[3], r[4], r[5]
            F[TAU, i] += _shape_time_increment(h, a3, r[2])
            F[TAU, j] += _shape_time_increment(h, b3, r[5])
            va = pebble_volume(r[0], r[1], r[2])
            vb = pebble_volume(r[3], r[4], r[5])
            acc += v_before - va - vb
            n_sub += r[6]
            n_pairs += 1
            if r[7] == STEP_TOO_LARGE:
                n_fail += 1
            elif r[7] == VANISHED:
                if r[0] < sand:
                    status[i] = SAND
                    acc += va
                    n_sand += 1
                if r[3] < sand:
                    status[j] = SAND
                    acc += vb
                    n_sand += 1
        sand_volume[c] += acc
        stats[c, ST_SAND] = n_sand
        stats[c, ST_FAIL] = n_fail
        stats[c, ST_SUB] = n_sub
        stats[c, ST_PAIRS] = n_pairs


class StepTooLargeError(ValueError):
    """A pair needed more than ``abrasion.max_substeps`` sub-steps in one time step."""


class Abrasion(Process):
    """Random in-cell pairing and mutual abrasion (module :mod:`beachsim.model.abrasion`)."""

    name = "abrasion"
    section = "abrasion"
    operator = "abrasion"
    reads = ("u1", "u2", "u3", "cell", "status", "tau")
    writes = ("u1", "u2", "u3", "status", "tau", "sand_volume", "sand_count")
    doc = ("random matching within each cell (odd one out sits out), each pair advanced by the unified "
           "flow F^u through `beachsim.unified.pair_step_substepped`; abraded volume and pebbles below the "
           "sand threshold go to the cell's sand")

    def __init__(self, cfg, ctx: Context):
        super().__init__(cfg, ctx)
        self.law, self.nu_s, self.nu_r = 0, 0.0, 0.0
        self.scheme = SCHEMES[self.params["scheme"]]
        self.stats = np.zeros((ctx.n_cells, 4), dtype=np.int64)
        self.start = np.zeros(ctx.n_cells + 1, dtype=np.int64)
        self.pairs = 0
        self.substeps = 0

    def set_friction(self, law: int, nu_s: float, nu_r: float) -> None:
        """Called by the friction process: the law code and coefficients (mm per time unit) of F^u."""
        self.law, self.nu_s, self.nu_r = law, nu_s, nu_r

    def step(self, state: PebbleState, t: float, dt: float) -> None:
        F2, pid2 = state.spare()
        state.n = regroup(state.F, state.pid, state.status, state.cell, state.n, F2, pid2, self.ctx.n_cells,
                          self.ctx.rngs["pairing"], self.start)
        state.swap(F2, pid2)
        state.cell_start = self.start
        p = self.params
        _abrade_cells(state.F, state.status, self.start, self.ctx.n_cells, p["rate"] * dt, self.nu_s, self.nu_r,
                      self.law, self.scheme, p["max_rel_change"], p["max_substeps"], p["sand_threshold"],
                      state.sand_volume, self.stats)
        tot = self.stats.sum(axis=0)
        state.totals["sand_count"] += float(tot[ST_SAND])
        self.pairs += int(tot[ST_PAIRS])
        self.substeps += int(tot[ST_SUB])
        if tot[ST_FAIL]:
            c = int(np.flatnonzero(self.stats[:, ST_FAIL])[0])
            raise StepTooLargeError(
                f"abrasion at t = {t!r}: {int(tot[ST_FAIL])} pair(s) (first in cell {c}) needed more than "
                f"abrasion.max_substeps = {p['max_substeps']} sub-steps of relative change "
                f"abrasion.max_rel_change = {p['max_rel_change']}; reduce time.dt or raise max_substeps")

    def attrs(self) -> dict:
        return {"abrasion_pairs": self.pairs,
                "abrasion_mean_substeps": self.substeps / self.pairs if self.pairs else 0.0}


class Friction(Process):
    """The friction law of the unified flow F^u; it has no step of its own."""

    name = "friction"
    section = "friction"
    operator = "modifier"
    reads = ("u1", "u2", "u3")
    writes = ("u1", "u2", "u3")
    doc = ("adds the sliding and rolling box flows of `beachsim.friction` to the abrasion's collisional flow "
           "(coefficients given, or from `critical_friction` at `fixed_point`)")

    def __init__(self, cfg, ctx: Context):
        super().__init__(cfg, ctx)
        f = self.params
        if f["nu_s"] is None:
            self.nu_s, self.nu_r = critical_friction(f["fixed_point"][0], f["fixed_point"][1], f["law"])
        else:
            self.nu_s, self.nu_r = f["nu_s"], f["nu_r"]
        self.law = law_code(f["law"])

    def modify(self, target: Process) -> None:
        target.set_friction(self.law, float(self.nu_s), float(self.nu_r))

    def attrs(self) -> dict:
        return {"friction_nu_s": float(self.nu_s), "friction_nu_r": float(self.nu_r)}
