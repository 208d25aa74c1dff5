"""Struct-of-arrays pebble state of the beach model, and the variables processes declare.

One array per variable (never one Python object per pebble), in two groups:

* **hot** variables, moved every abrasion step so that pairs are contiguous in
  memory: the rows ``x, u1, u2, u3, tau`` of one ``(5, capacity)`` float array
  ``F``, plus ``slot`` (int32), ``cell`` (int32) and ``status`` (int8). Shape
  time ``tau`` is hot because the abrasion step updates it (through the slot it
  was a random read-modify-write per pebble, the most expensive access of the
  step at large N);
* **cold** variables, which stay where they are and are reached through the
  pebble's ``slot``: ``pid``, and the row ``t_entry`` of ``C``. The cold
  integer array ``lith`` (one byte per slot) holds each pebble's lithology
  index (0 when the scene declares none; see :mod:`beachsim.beach.lithology`).

The first ``n`` columns of the hot arrays are the pebbles in the model, of
which those with ``status != ACTIVE`` left during the current step (their
volume is already booked as sand or exported) and are dropped by the next
abrasion step or compaction.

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

#: rows of the hot float array ``F`` and of the cold float array ``C``
HOT_ROWS = ("x", "u1", "u2", "u3", "tau")
X, U1, U2, U3, TAU = range(len(HOT_ROWS))
COLD_ROWS = ("t_entry",)
(T_ENTRY,) = range(len(COLD_ROWS))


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
    Variable("lithology", "pebble", "1", "index of the pebble's lithology in lithology.names (0 without the "
             "lithology process)"),
    Variable("slot", "pebble", "1", "column of the pebble's cold variables (pid, t_entry, lithology)"),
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
    out = np.empty(x.size, dtype=np.int32)
    for i in range(x.size):
        out[i] = cell_index(x[i], inv_dx, n_cells)
    return out


class PebbleState:
    """All pebbles of a run as arrays (hot ones with a second buffer for reordering).

    Attributes
    ----------
    F : (5, capacity) float64
        Hot rows ``HOT_ROWS``: x (m), u1 u2 u3 (mm), tau (time / mm).
    slot : (capacity,) int32
        Column of the pebble's cold variables.
    status : (capacity,) int8
    cell : (capacity,) int32
    n : int
        Pebbles held (columns ``0 .. n-1`` of the hot arrays).
    C : (1, cold_capacity) float64
        Cold rows ``COLD_ROWS``: t_entry (time).
    pid : (cold_capacity,) int64
        Pebble id of each slot.
    lith : (cold_capacity,) int8
        Lithology index of each slot (0 unless the lithology process assigns one).
    sand_volume : (n_cells,) float64, mm^3
    totals : dict of float
        Domain totals ``sand_count, exported_volume, exported_count,
        supplied_volume, supplied_count``, ``initial_volume`` and
        ``exported_sand_volume`` (sand carried offshore by process ``sand``).
    """

    def __init__(self, n_cells: int, capacity: int):
        capacity = max(int(capacity), 16)
        self.F = np.zeros((len(HOT_ROWS), capacity))
        self.slot = np.zeros(capacity, dtype=np.int32)
        self.status = np.zeros(capacity, dtype=np.int8)
        self.cell = np.zeros(capacity, dtype=np.int32)
        self.C = np.zeros((len(COLD_ROWS), capacity))
        self.pid = np.zeros(capacity, dtype=np.int64)
        self.lith = np.zeros(capacity, dtype=np.int8)
        self.n = 0
        self.n_slots = 0
        self.next_pid = 0
        self.sand_volume = np.zeros(n_cells)
        self.totals = {"sand_count": 0.0, "exported_volume": 0.0, "exported_count": 0.0,
                       "supplied_volume": 0.0, "supplied_count": 0.0, "initial_volume": 0.0,
                       "exported_sand_volume": 0.0}

    @property
    def capacity(self) -> int:
        return self.F.shape[1]

    @staticmethod
    def _grown(arr, cap, used):
        new = np.zeros(arr.shape[:-1] + (cap,), dtype=arr.dtype)
        new[..., :used] = arr[..., :used]
        return new

    def reserve(self, extra: int) -> None:
        """Make room for ``extra`` more pebbles (grows by at least 1.5x; rare, outside kernels)."""
        need = self.n + int(extra)
        if need > self.capacity:
            cap = max(need, int(self.capacity * 1.5))
            for name in ("F", "slot", "status", "cell"):
                setattr(self, name, self._grown(getattr(self, name), cap, self.n))
        if self.n_slots + int(extra) > self.pid.size and self.n_slots > 2 * self.n:
            self.compact_slots()  # most slots belong to pebbles that left: reuse them
        need = self.n_slots + int(extra)
        if need > self.pid.size:
            cap = max(need, int(self.pid.size * 1.5))
            self.C = self._grown(self.C, cap, self.n_slots)
            self.pid = self._grown(self.pid, cap, self.n_slots)
            self.lith = self._grown(self.lith, cap, self.n_slots)

    def compact_slots(self) -> None:
        """Renumber the cold slots so that only those of pebbles held remain (keeps every pid)."""
        keep = self.slot[:self.n].astype(np.int64)
        k = keep.size
        self.C[:, :k] = self.C[:, keep]
        self.pid[:k] = self.pid[keep]
        self.lith[:k] = self.lith[keep]
        self.slot[:self.n] = np.arange(k, dtype=np.int32)
        self.n_slots = k

    def append(self, x, u1, u2, u3, t, cell) -> None:
        """Add pebbles (sorted half-axes, mm) at positions ``x`` (m) entering at time ``t``."""
        k = len(x)
        if k == 0:
            return
        self.reserve(k)
        s = slice(self.n, self.n + k)
        for r, v in ((X, x), (U1, u1), (U2, u2), (U3, u3), (TAU, 0.0)):
            self.F[r, s] = v
        c = slice(self.n_slots, self.n_slots + k)
        self.slot[s] = np.arange(self.n_slots, self.n_slots + k, dtype=np.int32)
        self.C[T_ENTRY, c] = t
        self.pid[c] = np.arange(self.next_pid, self.next_pid + k)
        self.lith[c] = 0
        self.status[s] = ACTIVE
        self.cell[s] = cell
        self.n += k
        self.n_slots += k
        self.next_pid += k

    def active(self) -> dict:
        """Copies of the per-pebble variables of the active pebbles, by name."""
        ok = self.status[:self.n] == ACTIVE
        out = {name: self.F[i, :self.n][ok].copy() for i, name in enumerate(HOT_ROWS)}
        slots = self.slot[:self.n][ok]
        out.update({name: self.C[i, slots] for i, name in enumerate(COLD_ROWS)})
        out["pid"] = self.pid[slots]
        out["lithology"] = self.lith[slots].astype(np.int64)
        out["cell"] = self.cell[:self.n][ok].astype(np.int64)
        return out


@numba.njit(cache=True)
def compact(F, slot, status, cell, n):
    """Drop non-active pebbles from the hot arrays in place, keeping order; returns the new count."""
    k = 0
    nf = F.shape[0]
    for i in range(n):
        if status[i] == ACTIVE:
            if k != i:
                for r in range(nf):
                    F[r, k] = F[r, i]
                slot[k] = slot[i]
                cell[k] = cell[i]
                status[k] = ACTIVE
            k += 1
    return k
