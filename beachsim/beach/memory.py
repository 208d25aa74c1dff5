"""What a beach scene will cost before it runs: a memory estimate and the bounds on its work.

:func:`estimate_memory` adds up the arrays a run allocates, from the keys
that size them:

* per pebble slot (``initial.count``, and the pebbles the processes add over
  the run, ``Process.added_pebbles``, e.g. ``supply.rate * time.t_end``, with
  the 1.5x growth of the arrays): the hot and cold arrays with the declared
  per-pebble columns, each process's scratch (``Process.bytes_per_pebble``:
  abrasion's records by cell and shuffle positions, transport's remembered
  logs), and at t = 0 the sampling temporaries of the initial population;
* per cell (``domain.n_cells``) and bin (``output.length_bins``,
  ``output.shape_bins``): one output record's accumulators and the record;
* with snapshots, one snapshot's per-pebble arrays;
* for a run kept in memory (no output file): every output record and
  snapshot (``time.t_end / time.dt / time.output_every`` records).

The interpreter and compiled code are not counted (they are already in use
when the check runs, so they are not in the available memory either).

:func:`check_resources` refuses (:class:`~beachsim.config.keys.ConfigError`)
a scene whose estimate exceeds the available memory (``MemAvailable`` of
``/proc/meminfo``, lowered by a cgroup memory limit and ``RLIMIT_AS``), and
scenes whose work is unbounded or whose numbers leave float64: more steps
than float64 can count exactly (``2**53``: beyond it ``k dt`` no longer
gives distinct times), a random-walk step ``sqrt(2 D dt)`` that is not
finite, and pebbles so large that their volume summed over the population
would overflow.
"""
from __future__ import annotations

import math
import os
from dataclasses import dataclass, field

import numpy as np

from beachsim.beach.declarations import scene_classes, scene_registry
from beachsim.beach.engine.diagnostics import SNAPSHOT_META, ZINGG_CLASSES
from beachsim.beach.engine.state import COLD_ROWS, HOT_ROWS
from beachsim.beach.population import check_population_volume
from beachsim.config.keys import ConfigError

#: bytes of one pebble slot: hot rows (f8) + slot (i4) + status (i1) + cell (i4)
HOT_BYTES = 8 * len(HOT_ROWS) + 4 + 1 + 4
#: cold rows (f8) + pid (i8), before the declared per-pebble columns
COLD_BYTES = 8 * len(COLD_ROWS) + 8
#: sampling one pebble: length, y1, y2 and each round's draws and mask, then x, u1, u2, u3 and the cell
SAMPLE_BYTES = 8 * 3 + (8 * 3 + 1 + 8) + 8 * 4 + 4
#: one snapshot pebble (the snapshot variables)
SNAPSHOT_BYTES = 8 * len(SNAPSHOT_META)
#: float64 steps beyond which k dt stops giving distinct times
MAX_STEPS = 2 ** 53


@dataclass
class MemoryEstimate:
    """Bytes a scene's run allocates: ``parts`` (what -> (bytes, driving keys)) and their :attr:`total`."""

    parts: dict = field(default_factory=dict)

    @property
    def total(self) -> float:
        return float(sum(b for b, _ in self.parts.values()))

    def driving_keys(self) -> list[str]:
        """Keys of the parts, largest part first."""
        out: list[str] = []
        for _, keys in sorted(self.parts.values(), key=lambda p: -p[0]):
            out += [k for k in keys if k not in out]
        return out


def fmt_bytes(b: float) -> str:
    """``"1.2 GiB"``-style text."""
    for unit, size in (("TiB", 2 ** 40), ("GiB", 2 ** 30), ("MiB", 2 ** 20), ("KiB", 2 ** 10)):
        if b >= size:
            return f"{b / size:.3g} {unit}"
    return f"{b:.0f} B"


def n_steps(cfg: dict) -> float:
    """Steps of a run (a float: may be astronomically large before :func:`check_resources`)."""
    steps = cfg["time"]["t_end"] / cfg["time"]["dt"]
    return max(1.0, math.ceil(steps - 1e-9)) if steps < 1e300 else math.inf


def estimate_memory(cfg: dict, *, in_memory: bool = False, processes: dict | None = None) -> MemoryEstimate:
    """Estimate of the memory a validated beach scene needs (module docstring), in bytes.

    ``processes``: user process classes of the scene (name -> class), as for ``Beach``.
    """
    classes = scene_classes(processes)
    scene = [classes[n] for n in cfg["processes"]]
    ini, tm, o = cfg["initial"], cfg["time"], cfg["output"]
    count = float(ini["count"])
    pebble_keys = ["initial.count"]
    slots = 1.25 * count + 16
    cold = slots
    added = sum(cls.added_pebbles(cfg, tm["t_end"]) for cls in scene)
    if added > 0:
        slots = max(slots, 1.5 * (count + added))
        cold = max(cold, 1.5 * 2 * (count + added))  # cold slots are reused only past twice the pebbles held
        more = [k for cls in scene if cls.added_pebbles(cfg, tm["t_end"]) > 0 for k in cls.adds_pebbles_by]
        more += ["time.t_end"]
        pebble_keys = more + pebble_keys if added > count else pebble_keys + more
    per_slot = HOT_BYTES + sum(cls.bytes_per_pebble(cfg) for cls in scene)
    per_cold = COLD_BYTES + sum(np.dtype(v.dtype).itemsize for v in scene_registry(cfg, classes).columns.values())
    est = MemoryEstimate()
    est.parts["pebble arrays"] = (slots * per_slot + cold * per_cold, pebble_keys)
    est.parts["initial sampling"] = (count * SAMPLE_BYTES, ["initial.count"])
    nc, nl, ns = cfg["domain"]["n_cells"], o["length_bins"], o["shape_bins"]
    # accumulators (i8 / f8) and the record built from them, per cell
    per_cell = 8 * (1 + 4 + nl + ns * ns + len(ZINGG_CLASSES))
    cell_keys = ["domain.n_cells", "output.shape_bins", "output.length_bins"]
    est.parts["output record"] = (2.0 * nc * per_cell, cell_keys)
    if o["snapshot_times"] and not in_memory:  # one snapshot's arrays, handed to the writer
        est.parts["snapshot buffer"] = (slots * SNAPSHOT_BYTES, pebble_keys + ["output.snapshot_times"])
    if in_memory:
        n_out = n_steps(cfg) / tm["output_every"] + 2
        est.parts["records kept in memory"] = (n_out * nc * per_cell, cell_keys + ["time.t_end", "time.dt",
                                                                                    "time.output_every"])
        if o["snapshot_times"]:
            est.parts["snapshots kept in memory"] = (len(o["snapshot_times"]) * slots * SNAPSHOT_BYTES,
                                                     pebble_keys + ["output.snapshot_times"])
    return est


def _read_int(path: str) -> int | None:
    try:
        with open(path) as f:
            s = f.read().split()
    except OSError:
        return None
    if not s or not s[0].isdigit():
        return None
    return int(s[0])


def available_memory() -> int | None:
    """Bytes this process can still allocate, or None if unknown (module docstring)."""
    cands = []
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    cands.append(int(line.split()[1]) * 1024)
    except OSError:
        pass
    lim, cur = _read_int("/sys/fs/cgroup/memory.max"), _read_int("/sys/fs/cgroup/memory.current")
    if lim is None:  # cgroup v1
        lim, cur = (_read_int("/sys/fs/cgroup/memory/memory.limit_in_bytes"),
                    _read_int("/sys/fs/cgroup/memory/memory.usage_in_bytes"))
    if lim is not None and cur is not None and lim < 2 ** 60:
        cands.append(max(lim - cur, 0))
    try:
        import resource

        soft, _ = resource.getrlimit(resource.RLIMIT_AS)
        if soft != resource.RLIM_INFINITY:
            with open("/proc/self/statm") as f:
                used = int(f.read().split()[0]) * os.sysconf("SC_PAGE_SIZE")
            cands.append(max(soft - used, 0))
    except (ImportError, OSError, ValueError):
        pass
    return min(cands) if cands else None


def check_resources(cfg: dict, source: str, *, in_memory: bool = False, available: int | None = None,
                    processes: dict | None = None) -> \
        MemoryEstimate:
    """Refuse a scene that cannot fit in memory or whose work or numbers are unbounded; returns the estimate.

    Parameters
    ----------
    cfg : dict
        Validated beach scene.
    source : str
        Its origin, for the message.
    in_memory : bool
        The run keeps its records in memory (no output file).
    available : int, optional
        Bytes available (default :func:`available_memory`; None there: not checked).
    processes : dict, optional
        The scene's user process classes (name -> class), as for ``Beach``.

    Raises
    ------
    ConfigError
        Naming the keys that drive the problem, the estimate and the limit.
    """
    tm = cfg["time"]
    steps = tm["t_end"] / tm["dt"]
    if not steps <= MAX_STEPS:
        raise ConfigError(source, "time.dt", f"time.t_end / time.dt = {steps:.3g} steps is more than float64 "
                          f"counts exactly (2**53 = {MAX_STEPS:.3g}); got dt={tm['dt']!r} with t_end={tm['t_end']!r}")
    check_population_volume(cfg, "initial", float(cfg["initial"]["count"]), "initial.count", source)
    classes = scene_classes(processes)
    for name in cfg["processes"]:  # each process's own bounds (a finite random-walk step, its pebbles' volume)
        classes[name].check_bounds(cfg, source)
    est = estimate_memory(cfg, in_memory=in_memory, processes=processes)
    avail = available_memory() if available is None else available
    if avail is not None and est.total > avail:
        keys = est.driving_keys()
        vals = ", ".join(f"{k}={_get(cfg, k)!r}" for k in keys[:4])
        raise ConfigError(source, keys[0], f"the run needs about {fmt_bytes(est.total)} of memory "
                          f"({_largest(est)}; {vals}) but {fmt_bytes(avail)} are available; reduce these keys")
    return est


def _largest(est: MemoryEstimate) -> str:
    name, (b, _) = max(est.parts.items(), key=lambda kv: kv[1][0])
    return f"{name} {fmt_bytes(b)}"


def _get(cfg: dict, dotted: str):
    node = cfg
    for p in dotted.split("."):
        node = node[p]
    return node
