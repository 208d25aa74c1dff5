"""Struct-of-arrays pebble state of the beach model, and the variables processes declare.

One array per variable (never one Python object per pebble). The float
variables are the rows of one ``(n_float, capacity)`` array so that the
abrasion step (:mod:`beachsim.model.abrasion`), which writes pairs
contiguously into a spare buffer, moves a pebble with one loop;
the first ``n`` columns are the pebbles in the model, of which those with
``status != ACTIVE`` left during the current step (their volume is already
booked as sand or exported) and are dropped by the next abrasion step or compaction.

Status codes
------------
``ACTIVE = 0`` in the model; ``SAND = 1`` ground to sand (smallest half-axis
below the sand threshold; volume booked to its cell's sand);
``EXPORTED = 2`` left through the offshore boundary (volume booked to the
exported total).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

ACTIVE, SAND, EXPORTED = 0, 1, 2
STATUS_NAMES = {ACTIVE: "active", SAND: "ground_to_sand", EXPORTED: "exported"}

#: rows of the float array
FLOAT_ROWS = ("x", "u1", "u2", "u3", "t_entry", "tau")
X, U1, U2, U3, T_ENTRY, TAU = range(len(FLOAT_ROWS))


@dataclass(frozen=True)
class Variable:
    """A model variable a process reads or writes.

    ``dims`` is ``"pebble"`` (one value per pebble), ``"cell"`` or ``"domain"``.
    """

    name: str
    dims: str
    units: str
    description: str


#: every variable of the model state, by name (processes refer to these names)
VARIABLES = {v.name: v for v in (
    Variable("x", "pebble", "m", "cross-shore position, 0 seaward edge, L berm crest"),
    Variable("u1", "pebble", "mm", "smallest half-axis of the pebble box"),
    Variable("u2", "pebble", "mm", "middle half-axis"),
    Variable("u3", "pebble", "mm", "largest half-axis (length = 2 u3)"),
    Variable("t_entry", "pebble", "time unit", "time the pebble entered the model"),
    Variable("tau", "pebble", "time unit / mm", "shape time: integral of dt / u3 over the pebble's "
             "abrasion (box-equation time), the clock of the size-free (y1, y2) flow"),
    Variable("pid", "pebble", "1", "pebble id, unique within a run"),
    Variable("status", "pebble", "1", "0 active, 1 ground to sand, 2 exported"),
    Variable("cell", "pebble", "1", "index of the cell holding the pebble"),
    Variable("sand_volume", "cell", "mm^3", "sand made in the cell (abraded volume plus pebbles ground to sand)"),
    Variable("sand_count", "domain", "1", "pebbles ground to sand"),
    Variable("exported_volume", "domain", "mm^3", "pebble volume exported through the offshore boundary"),
    Variable("exported_count", "domain", "1", "pebbles exported"),
    Variable("supplied_volume", "domain", "mm^3", "pebble volume supplied"),
    Variable("supplied_count", "domain", "1", "pebbles supplied"),
)}


@numba.njit(cache=True)
def pebble_volume(u1, u2, u3):
    """Volume of the inscribed ellipsoid ``4/3 pi u1 u2 u3`` (mm^3): the model's pebble volume."""
    return 4.0 / 3.0 * math.pi * u1 * u2 * u3


@numba.njit(cache=True)
def cell_index(x, inv_dx, n_cells):
    """Cell holding position ``x`` (m) for cells of width ``1 / inv_dx``; ``x = L`` is in the last cell."""
    c = int(x * inv_dx)
    if c >= n_cells:
        return n_cells - 1
    if c < 0:
        return 0
    return c


@numba.njit(cache=True)
def cells_of(x, inv_dx, n_cells):
    """:func:`cell_index` of every entry of ``x``."""
    out = np.empty(x.size, dtype=np.int64)
    for i in range(x.size):
        out[i] = cell_index(x[i], inv_dx, n_cells)
    return out


class PebbleState:
    """All pebbles of a run as arrays, with a second buffer for reordering.

    Attributes
    ----------
    F : (n_float, capacity) float64
        Rows ``FLOAT_ROWS`` (x m, u1 u2 u3 mm, t_entry time, tau time/mm).
    pid : (capacity,) int64
    status : (capacity,) int8
    cell : (capacity,) int64
    n : int
        Pebbles held (columns ``0 .. n-1``).
    sand_volume : (n_cells,) float64, mm^3
    totals : dict of float
        Domain totals ``sand_count, exported_volume, exported_count,
        supplied_volume, supplied_count`` and ``initial_volume``.
    cell_start : (n_cells + 1,) int64 or None
        Segment of each cell after an abrasion step (pebbles ``cell_start[c] ..
        cell_start[c+1]-1`` are in cell ``c``); None when the order is not by cell.
    """

    def __init__(self, n_cells: int, capacity: int):
        capacity = max(int(capacity), 16)
        self.F = np.zeros((len(FLOAT_ROWS), capacity))
        self.pid = np.zeros(capacity, dtype=np.int64)
        self.status = np.zeros(capacity, dtype=np.int8)
        self.cell = np.zeros(capacity, dtype=np.int64)
        self._spare = None  # second buffer, allocated on first use
        self.n = 0
        self.next_pid = 0
        self.sand_volume = np.zeros(n_cells)
        self.totals = {"sand_count": 0.0, "exported_volume": 0.0, "exported_count": 0.0,
                       "supplied_volume": 0.0, "supplied_count": 0.0, "initial_volume": 0.0}
        self.cell_start = None

    @property
    def capacity(self) -> int:
        return self.F.shape[1]

    def row(self, name: str) -> np.ndarray:
        """The full-capacity array of a float variable (a view)."""
        return self.F[FLOAT_ROWS.index(name)]

    def spare(self):
        """The second buffer ``(F, pid)`` of the same capacity (for out-of-place reordering)."""
        if self._spare is None or self._spare[0].shape != self.F.shape:
            self._spare = (np.empty_like(self.F), np.empty_like(self.pid))
        return self._spare

    def swap(self, F, pid) -> None:
        """Make ``(F, pid)`` the current arrays (the old ones become the spare buffer)."""
        self._spare = (self.F, self.pid)
        self.F, self.pid = F, pid

    def reserve(self, extra: int) -> None:
        """Make room for ``extra`` more pebbles (grows by at least 1.5x; rare, outside kernels)."""
        need = self.n + int(extra)
        if need <= self.capacity:
            return
        cap = max(need, int(self.capacity * 1.5))
        F = np.zeros((self.F.shape[0], cap))
        F[:, :self.n] = self.F[:, :self.n]
        self.F = F
        for name in ("pid", "status", "cell"):
            old = getattr(self, name)
            new = np.zeros(cap, dtype=old.dtype)
            new[:self.n] = old[:self.n]
            setattr(self, name, new)
        self._spare = None
        self.cell_start = None

    def append(self, x, u1, u2, u3, t, cell) -> None:
        """Add pebbles (sorted half-axes, mm) at positions ``x`` (m) entering at time ``t``."""
        k = len(x)
        if k == 0:
            return
        self.reserve(k)
        s = slice(self.n, self.n + k)
        for r, v in ((X, x), (U1, u1), (U2, u2), (U3, u3), (T_ENTRY, t), (TAU, 0.0)):
            self.F[r, s] = v
        self.pid[s] = np.arange(self.next_pid, self.next_pid + k)
        self.status[s] = ACTIVE
        self.cell[s] = cell
        self.n += k
        self.next_pid += k
        self.cell_start = None

    def active(self) -> dict:
        """Copies of the per-pebble variables of the active pebbles, by name."""
        ok = self.status[:self.n] == ACTIVE
        out = {name: self.F[i, :self.n][ok].copy() for i, name in enumerate(FLOAT_ROWS)}
        out["pid"] = self.pid[:self.n][ok].copy()
        out["cell"] = self.cell[:self.n][ok].copy()
        return out

    def pebble_volume_total(self) -> float:
        """Summed volume of the active pebbles, mm^3."""
        return float(_active_volume(self.F, self.status, self.n))


@numba.njit(cache=True)
def _active_volume(F, status, n):
    s = 0.0
    for i in range(n):
        if status[i] == ACTIVE:
            s += pebble_volume(F[U1, i], F[U2, i], F[U3, i])
    return s


@numba.njit(cache=True)
def compact(F, pid, status, cell, n):
    """Drop non-active pebbles in place, keeping order; returns the new count."""
    k = 0
    nf = F.shape[0]
    for i in range(n):
        if status[i] == ACTIVE:
            if k != i:
                for r in range(nf):
                    F[r, k] = F[r, i]
                pid[k] = pid[i]
                cell[k] = cell[i]
                status[k] = ACTIVE
            k += 1
    return k
