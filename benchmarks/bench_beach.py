"""Speed of one beach-model step (transport, binning, pairing, abrasion), ns per pebble-step (issue 4).

Three implementations of the same step, in one process:

* **numba** (the model): the kernels of :mod:`beachsim.beach`, at N = 10^6
  (quick: 10^5), 1 and 2 threads, collisional only and with the friction10
  law (the paper's unified flow); transport and pairing+abrasion timed
  separately, best of several steps after a warm-up (compilation excluded);
* **pure-Python loop**: the *same kernels* executed by CPython (their
  ``py_func``, with every compiled callee replaced by its Python source), at
  small N;
* **numpy-vectorised**: the same step written with whole-array operations
  (``lexsort`` pairing, gathers, the core's own ``pair_step`` source run on
  arrays: one Euler step per pair, no sub-steps), at medium N.

Compile time is measured separately, in fresh processes with an empty numba
cache directory (cold) and again with that cache filled (warm), and the
number of compiled specialisations of every model kernel is counted.
"""
from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
import types
from pathlib import Path

import numba
import numpy as np

ROOT = Path(__file__).resolve().parent.parent
OUT_MD = ROOT / "docs" / "performance_beach.md"


def _scene(n, friction, n_cells=200, threads=1, dt=0.01):
    return {"seed": 1, "threads": threads, "processes": ["transport", "abrasion"] + (["friction"] if friction else []),
            "domain": {"length": 50.0, "n_cells": n_cells},
            "initial": {"count": n, "length": 40.0, "log_sd": 0.5},
            "transport": {"law": "null_point", "restoring_rate": 5.0, "diffusivity": 0.5},
            "time": {"dt": dt, "t_end": dt, "splitting": "lie"}}


def _built(cfg):
    from beachsim.beach import Beach

    b = Beach(cfg)
    return b._build()  # the processes linked as in a run (friction's law set on abrasion)


# ---------------------------------------------------------------- numba: the model against the yardstick
def _combined(n, threads=1):
    """The shipped ``combined`` scene with ``n`` pebbles and no output (the benchmark scene of issue 13)."""
    from beachsim.scenes import load_scene

    cfg = load_scene("combined").config
    cfg = dict(cfg, threads=threads, initial=dict(cfg["initial"], count=n),
               output=dict(cfg["output"], snapshot_times=[]))
    return cfg


def _model_and_yardstick(n):
    """The model's processes and state on the combined scene, and the yardstick on a copy of its pebbles."""
    from beachsim.beach.engine.process import step_order
    from benchmarks.yardstick import Yardstick

    cfg = _combined(n)
    ctx, procs, state = _built(cfg)
    T = step_order([p for p in procs.values() if p.operator == "transport"])
    A = step_order([p for p in procs.values() if p.operator == "abrasion"])
    ab, tr = procs["abrasion"], procs["transport"]
    tp = (tr.params["restoring_rate"], tr.p[1], tr.p[2], ctx.length, tr.p[4], tr.params["diffusivity"],
          ab.sand_threshold)
    ys = Yardstick(state.F[:4, :state.n], ctx.n_cells, tp, None)
    return cfg, ctx, T, A, ab, state, ys


def _model_step(T, A, state, dt):
    """One Strang step as the driver runs it (``Driver.run``: T(dt/2), A(dt), T(dt/2))."""
    for p in T:
        p.step(state, 0.0, 0.5 * dt)
    for p in A:
        p.step(state, 0.0, dt)
    for p in T:
        p.step(state, 0.0, 0.5 * dt)


def _compare(n, configs, repeat):
    """Interleaved medians (wall and CPU time per step) of the model and the yardstick for each configuration."""
    import statistics

    from beachsim.box.unified import SCHEMES
    from benchmarks.yardstick import primitive_floor

    from beachsim.beach.fast_path import FusedStep

    cfg, ctx, T, A, ab, state, ys = _model_and_yardstick(n)
    fused = FusedStep(T[0], ab, True)
    floors = {}
    dt = cfg["time"]["dt"]
    # every configuration starts from the initial population (sub-steps per pair, hence the work per
    # pebble, change as the population is abraded)
    names = ("F", "slot", "status", "cell", "C", "pid", "sand_volume")
    initial = {k: getattr(state, k).copy() for k in names}, state.n
    out = []
    old = numba.get_num_threads(), numba.get_parallel_chunksize()
    numba.set_parallel_chunksize(1)  # as the driver does
    try:
        for threads, scheme, tau in configs:
            numba.set_num_threads(threads)
            for k in names:
                getattr(state, k)[...] = initial[0][k]
            state.n = initial[1]
            ab.scheme, ab.track_tau = SCHEMES[scheme], tau
            law, nu_s, nu_r = ab.inputs["friction"]
            ys.ap = (ab.params["rate"], nu_s, nu_r, law, SCHEMES[scheme], ab.params["max_rel_change"],
                     ab.params["max_substeps"])
            # the yardstick starts from the model's current pebbles
            ys.__init__(state.F[:4, :state.n][:, state.status[:state.n] == 0], ctx.n_cells, ys.tp, ys.ap)
            for _ in range(2):  # warm-up (and compilation at the first configuration)
                _model_step(T, A, state, dt)
                fused.step(state, 0.0, dt)
                ys.step(dt, tau)
            if (scheme, tau) not in floors:  # the same initial population at every thread count
                floors[(scheme, tau)] = primitive_floor(ys, dt, tau)
            wm, cm, wy, cy, wg, cg = [], [], [], [], [], []
            p0, s0 = ab.pairs, ab.substeps
            ysub = ypairs = 0
            orders = ((0, 1, 2), (2, 0, 1), (1, 2, 0))
            for r in range(repeat):
                for which in orders[r % 3]:
                    w0, c0 = time.perf_counter(), time.process_time()
                    if which == 0:  # the fast path (what a scene of these processes runs)
                        m = state.n
                        fused.step(state, 0.0, dt)
                        wm.append((time.perf_counter() - w0) / m)
                        cm.append((time.process_time() - c0) / m)
                    elif which == 1:  # the general path
                        m = state.n
                        _model_step(T, A, state, dt)
                        wg.append((time.perf_counter() - w0) / m)
                        cg.append((time.process_time() - c0) / m)
                    else:
                        m = ys.n
                        ys.step(dt, tau)
                        wy.append((time.perf_counter() - w0) / m)
                        cy.append((time.process_time() - c0) / m)
                        ysub += int(ys.stats[:, 0].sum())
                        ypairs += m // 2
            med = statistics.median
            out.append(dict(n=n, threads=threads, scheme=scheme, tau=tau, model=med(wm) * 1e9, yard=med(wy) * 1e9,
                            model_cpu=med(cm) * 1e9, yard_cpu=med(cy) * 1e9, general=med(wg) * 1e9,
                            general_cpu=med(cg) * 1e9,
                            # each repeat's own ratio (its three steps run back to back, so both see the same host)
                            paired_cpu=med(a / b for a, b in zip(cm, cy)), paired=med(a / b for a, b in zip(wm, wy)),
                            model_sub=(ab.substeps - s0) / max(ab.pairs - p0, 1), yard_sub=ysub / max(ypairs, 1),
                            step_ms=med(wm) * state.n * 1e3, floor=floors[(scheme, tau)]))
    finally:
        numba.set_num_threads(old[0])
        numba.set_parallel_chunksize(old[1])
    return out


def _end_to_end(n=10**7, steps=(4, 12), noises=("gaussian", "two_point"), repeat=3):
    """Wall time of a whole in-memory ``Beach.run`` of ``combined`` with ``n`` pebbles, Euler, no snapshots.

    Runs of ``steps[0]`` and ``steps[1]`` steps (two output records each) give the cost per step (their
    difference over the extra steps) and the fixed cost (the population, the outputs); the 1000-step time
    is projected from them, on 1 and 2 threads, for each walk noise (``transport.noise``). The pair of runs
    is taken ``repeat`` times, the noises' runs interleaved so that both see the same host; the figures are
    the medians of the repeats' (a single pair moved 1.8x between the noises in one run of session 8, more
    than the noises differ). Returns {(threads, noise): figures}, ``projections`` each repeat's (s)."""
    import statistics

    from beachsim.beach import Beach

    def one(threads, z, k):
        cfg = _combined(n, threads)
        cfg["abrasion"] = dict(cfg["abrasion"], scheme="euler")
        cfg["transport"] = dict(cfg["transport"], noise=z)
        cfg["time"] = dict(cfg["time"], t_end=k * cfg["time"]["dt"], output_every=k)
        t0 = time.perf_counter()
        ds = Beach(cfg).run()
        # the driver's loop (steps and output records), the whole run, the path taken
        return float(ds.attrs["wall_seconds"]), time.perf_counter() - t0, str(ds.attrs["step_path"])

    res = {}
    for threads in (1, 2):
        for z in noises:  # warm-up: compilation, the first huge pages; not used
            one(threads, z, 2)
        got = {z: [] for z in noises}
        for _ in range(repeat):
            for z in noises:
                got[z].append((one(threads, z, steps[0]), one(threads, z, steps[1])))
        for z in noises:
            per = [(b[0] - a[0]) / (steps[1] - steps[0]) for a, b in got[z]]
            fixed = [a[1] - steps[0] * p for (a, _), p in zip(got[z], per)]
            proj = [f + 1000 * p for f, p in zip(fixed, per)]
            w = [statistics.median(a[1] for a, _ in got[z]), statistics.median(b[1] for _, b in got[z])]
            res[threads, z] = dict(walls=w, per_step=statistics.median(per), fixed=statistics.median(fixed),
                                   projected=statistics.median(proj), projections=proj,
                                   ns=statistics.median(per) / n * 1e9, path=got[z][0][0][2])
    return res


def _overhead(repeat=200):
    """Fixed cost of a model step (driver order, combined scene) at a tiny N, wall microseconds, and the step at 10^4."""
    import statistics

    res = {}
    for n in (64, 10**4):
        cfg, ctx, T, A, ab, state, ys = _model_and_yardstick(n)
        old = numba.get_num_threads()
        numba.set_num_threads(1)
        try:
            _model_step(T, A, state, cfg["time"]["dt"])
            w = []
            for _ in range(repeat if n < 1000 else repeat // 4):
                t0 = time.perf_counter()
                _model_step(T, A, state, cfg["time"]["dt"])
                w.append(time.perf_counter() - t0)
        finally:
            numba.set_num_threads(old)
        res[n] = statistics.median(w) * 1e6
    return res


_MEMORY_PROBE = """
import json, sys
from beachsim.beach import Beach
from benchmarks.bench_beach import _combined
n = int(sys.argv[1]); snap = sys.argv[2] == "1"
cfg = _combined(n)
cfg["time"] = dict(cfg["time"], t_end=2 * cfg["time"]["dt"], output_every=2)
if snap:
    cfg["output"] = dict(cfg["output"], snapshot_times=[cfg["time"]["dt"]])
Beach(dict(cfg, initial=dict(cfg["initial"], count=1000))).run()  # imports, compiled kernels, writer
def kib(field):
    return int(open("/proc/self/status").read().split(field + ":")[1].split()[0])
r0 = kib("VmRSS")
b = Beach(cfg)
b.run()
r1 = kib("VmHWM")
st = b.state
ab = b._driver.processes["abrasion"]
arrays = sum(a.nbytes for a in (st.F, st.slot, st.status, st.cell, st.C, st.pid, ab._records, ab._idx))
print(json.dumps({"peak": (r1 - r0) * 1024 / n, "state": arrays / n}))
"""


def _memory(n):
    """Peak resident memory growth per pebble of a 2-step run of ``n`` pebbles (no snapshot / one snapshot), bytes."""
    import json

    out = {}
    for snap in ("0", "1"):
        r = subprocess.run([sys.executable, "-c", _MEMORY_PROBE, str(n), snap], capture_output=True, text=True,
                           check=True, cwd=ROOT, env=dict(os.environ, PYTHONPATH=str(ROOT)))
        out[snap] = json.loads(r.stdout.strip().splitlines()[-1])
    return out


def _load():
    try:
        return open("/proc/loadavg").read().split()[:3]
    except OSError:
        return ["?"] * 3


# ---------------------------------------------------------------- pure Python: the same kernels, interpreted
_MATH_NP = types.SimpleNamespace(log=np.log, exp=np.exp, sqrt=np.sqrt, floor=np.floor, pi=np.pi, inf=np.inf,
                                 isfinite=np.isfinite)


def _pure(f, overrides=None, _memo=None):
    """A Python function running ``f``'s source with every numba dispatcher it calls replaced the same way."""
    memo = {} if _memo is None else _memo
    overrides = overrides or {}
    py = f.py_func if isinstance(f, numba.core.registry.CPUDispatcher) else f
    if py in memo:
        return memo[py]
    g = dict(py.__globals__)
    out = types.FunctionType(py.__code__, g, py.__name__, py.__defaults__, py.__closure__)
    memo[py] = out
    for name in py.__code__.co_names:
        if name in overrides:
            g[name] = overrides[name]
        elif isinstance(g.get(name), numba.core.registry.CPUDispatcher):
            g[name] = _pure(g[name], overrides, memo)
    return out


class _Gens(tuple):
    """A tuple of Generators standing in for the kernels' stream states in pure Python (``.shape[0]`` streams)."""

    @property
    def shape(self):
        return (len(self),)


def _time_python(n, friction, steps=2):
    from beachsim.beach.processes.abrasion import pair_and_abrade, record_buffer, records_by_cell, start_cursor
    from beachsim.beach.processes.transport import random_walk_step

    ctx, procs, state = _built(_scene(n, friction, n_cells=10))
    T, A = procs["transport"], procs["abrasion"]
    # in Python the kernels draw through the Generators' own methods (the inline draws are those numbers)
    draws = {"stream_state": lambda gens, s: gens[s], "standard_normal": lambda g: g.standard_normal(),
             "random": lambda g: g.random()}
    tk, bk = _pure(random_walk_step, draws), _pure(records_by_cell)
    ak = _pure(pair_and_abrade, {"prefetch": lambda a, i: None, **draws})  # a prefetch is a hint only
    p = A.params
    dt = 0.01
    idx = np.zeros(state.capacity, dtype=np.int32)
    counts = np.zeros((8, ctx.n_cells), dtype=np.int64)
    records = record_buffer(None, state.capacity, state.F.shape[0])
    ln_memo, u3_memo = np.zeros(state.capacity), np.full(state.capacity, np.nan)
    law, nu_s, nu_r = A.inputs["friction"]
    reflect = T.reflect_offshore
    no_lith, no_erod = np.zeros(0, dtype=np.int8), np.zeros(0)  # one rock
    cursor, acc = np.zeros((8, 2), dtype=np.int64), np.zeros(8)
    t_tr = t_ab = 0.0
    for _ in range(steps):
        t0 = time.perf_counter()
        tk(state.F, state.status, state.cell, state.n, _Gens(ctx.rngs["transport"]), T.law, T.p,
           T.params["diffusivity"], dt, ctx.length, ctx.n_cells, reflect, ln_memo, u3_memo, T.noise)
        t1 = time.perf_counter()
        state.n = bk(state.F, state.slot, state.status, state.cell, state.n, ctx.n_cells, A.start, counts,
                     records)
        start_cursor(cursor, ctx.n_cells)
        ak(records, idx, A.start, ctx.n_cells, _Gens(ctx.rngs["pairing"]), state.F, state.slot, state.status,
           state.cell, p["rate"] * dt, nu_s, nu_r, law, A.scheme, p["max_rel_change"],
           p["max_substeps"], A.sand_threshold, False, state.cells["sand_volume"], A.stats, no_lith, no_erod,
           A.lone, cursor, acc, 2 ** 62, no_erod, no_erod, no_erod)  # one call: the whole step; relative rates
        t2 = time.perf_counter()
        t_tr += t1 - t0
        t_ab += t2 - t1
    return t_tr / (n * steps) * 1e9, t_ab / (n * steps) * 1e9


# ---------------------------------------------------------------- numpy-vectorised
def _numpy_kernels():
    from beachsim.box import unified
    from beachsim.beach.engine.state import pebble_volume
    from beachsim.beach.processes.transport import drift_velocity

    def sort3_arrays(a, b, c):
        s = np.sort(np.stack([a, b, c]), axis=0)
        return s[0], s[1], s[2]

    # rates are taken on sorted boxes (the step sorts its result), so the slot bookkeeping of
    # unified_rates_anyq reduces to the collisional and friction rates of the sorted box
    from beachsim.box.collisional import collisional_rates_uq
    from beachsim.box.friction import friction_rates_uq

    coll, fric = _pure(collisional_rates_uq), _pure(friction_rates_uq)

    def rates_sorted(u1, u2, u3, q1, q2, q3, b, c, nu_s, nu_r, law):
        d = coll(u1, u2, u3, q1, q2, q3, b, c)
        f = fric(law, u1, u2, u3, q3, nu_s, nu_r)
        return d[0] + f[0], d[1] + f[1], d[2] + f[2]

    def amax(*a):
        out = a[0]
        for v in a[1:]:
            out = np.maximum(out, v)
        return out

    step = _pure(unified.pair_step, {"sort3": sort3_arrays, "unified_rates_anyq": rates_sorted, "max": amax,
                                     "math": _MATH_NP})
    drift = _pure(drift_velocity, {"math": _MATH_NP})
    return step, drift, pebble_volume.py_func


def _time_numpy(n, friction, steps=3):
    ctx, procs, state = _built(_scene(n, friction))
    T, A = procs["transport"], procs["abrasion"]
    step, drift, volume = _numpy_kernels()
    rng = np.random.default_rng(0)
    F = state.F[:, :state.n].copy()
    sand = np.zeros(ctx.n_cells)
    D, L, nc, dt = T.params["diffusivity"], ctx.length, ctx.n_cells, 0.01
    t_tr = t_ab = 0.0
    n_steps = 0
    for _ in range(steps):
        F = F[:, F[1] >= A.sand_threshold]  # pebbles ground to sand leave
        x, u1, u2, u3 = F[0], F[1], F[2], F[3]
        n_steps += x.size
        t0 = time.perf_counter()
        x += drift(T.law, T.p, x, u1, u2, u3) * dt + np.sqrt(2 * D * dt) * rng.standard_normal(x.size)
        x[:] = np.where(x > L, 2 * L - x, x)
        x[:] = np.abs(x)
        cell = np.minimum((x * (nc / L)).astype(np.int64), nc - 1)
        t1 = time.perf_counter()
        order = np.lexsort((rng.random(x.size), cell))  # by cell, random within
        c = cell[order]
        first = np.searchsorted(c, np.arange(nc))
        rank = np.arange(c.size) - first[c]
        size = np.bincount(c, minlength=nc)
        lead = np.flatnonzero((rank % 2 == 0) & (rank + 1 < size[c]))
        i, j = order[lead], order[lead + 1]
        v_before = volume(u1[i], u2[i], u3[i]) + volume(u1[j], u2[j], u3[j])
        r = step(u1[i], u2[i], u3[i], u1[j], u2[j], u3[j], A.params["rate"] * dt, *A.inputs["friction"][1:], A.inputs["friction"][0], 0)
        u1[i], u2[i], u3[i], u1[j], u2[j], u3[j] = r
        np.add.at(sand, c[lead], v_before - volume(u1[i], u2[i], u3[i]) - volume(u1[j], u2[j], u3[j]))
        t2 = time.perf_counter()
        t_tr += t1 - t0
        t_ab += t2 - t1
    return t_tr / n_steps * 1e9, t_ab / n_steps * 1e9


# ---------------------------------------------------------------- compile time
_PROBE = """
import time, json, sys
t0 = time.perf_counter()
from beachsim.beach import Beach
t1 = time.perf_counter()
cfg = {"initial": {"count": 500}, "processes": ["transport", "abrasion", "friction", "supply", "export"],
       "time": {"dt": 0.01, "t_end": 0.02}, "output": {"snapshot_times": [0.0]}}
Beach(cfg).run()
t2 = time.perf_counter()
Beach(cfg).run()
t3 = time.perf_counter()
Beach(dict(cfg, processes=["transport", "export"])).run()  # the compaction kernel (no abrasion step)
from beachsim.beach.engine import diagnostics, state
from beachsim.beach.processes import abrasion, export, transport
kernels = {"transport.random_walk_step": transport.random_walk_step,
           "export.export_seaward": export.export_seaward,
           "abrasion.records_by_cell": abrasion.records_by_cell, "abrasion.pair_and_abrade": abrasion.pair_and_abrade,
           "abrasion.column_totals": abrasion.column_totals,
           "diagnostics.accumulate_statistics": diagnostics.accumulate_statistics, "state.cells_of": state.cells_of,
           "state.compact": state.compact}
print(json.dumps({"import": t1 - t0, "first_run": t2 - t1, "second_run": t3 - t2,
                  "signatures": {k: len(v.signatures) for k, v in kernels.items()}}))
"""


def _compile_times():
    import json

    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        res = []
        for _ in range(2):  # cold (empty cache), then warm
            out = subprocess.run([sys.executable, "-c", _PROBE], env=env, capture_output=True, text=True, check=True,
                                 cwd=ROOT)
            res.append(json.loads(out.stdout.strip().splitlines()[-1]))
    return res


# ---------------------------------------------------------------- report
def _configs(n, quick):
    threads = [t for t in (1, 2) if t <= numba.config.NUMBA_NUM_THREADS]
    if n >= 10**7 or quick:  # the largest size: the two ends of the grid only (a step there takes seconds)
        return [(t, sc, tau) for t in threads for sc, tau in (("euler", False), ("rk4", True))]
    return [(t, sc, tau) for t in threads for sc in ("euler", "rk4") for tau in (False, True)]


def run(quick: bool = False) -> str:
    from benchmarks.run_all import cpu_name
    from benchmarks.yardstick import check_pair_step

    worst, mism, total = check_pair_step(500 if quick else 2000)
    if mism or worst > 1e-12:
        raise RuntimeError(f"yardstick pair step differs from pair_step_substepped: {mism} of {total} pairs with "
                           f"another sub-step count or status, largest relative difference {worst:.1e}")
    sizes = (10**4, 10**5) if quick else (10**4, 10**5, 10**6, 10**7)
    repeats = {10**4: 61, 10**5: 21, 10**6: 9, 10**7: 5}
    load0 = _load()
    rows = []
    for n in sizes:
        rows += _compare(n, _configs(n, quick), 5 if quick else repeats[n])
    load1 = _load()
    over = _overhead(50 if quick else 200)
    e2e = _end_to_end(10**5 if quick else 10**7)
    mem = None if quick else _memory(10**7)

    lines = ["## Beach model step against a minimal kernel (issues 13 and 27)", "",
             f"CPU: {cpu_name()}; load average before / after the table: {' '.join(load0)} / {' '.join(load1)} "
             "(the machine may be shared: absolute figures vary with load, the ratios are measured in the same "
             "process, the three steps interleaved).", "",
             "Scene: `combined` as shipped (30 cells, null-point transport, friction10, Strang splitting, dt = "
             "0.01, sub-steps of at most 5 % change) with N pebbles and no output; 'shape time' on is what a "
             "scene with snapshots runs. One Strang step as the driver calls it: the **fast path** "
             "(`beachsim.beach.fast_path.FusedStep`, what this scene runs by default), the **general path** "
             "(the processes one after the other, `step_path = \"general\"`), and `benchmarks/yardstick.py` "
             "(a hand-written fused numba step doing the same work per pebble; its pair step agrees with "
             f"`pair_step_substepped` to {worst:.0e} relative with the same sub-step counts on {total} random "
             "pairs). ns per pebble-step: median over repeated steps of the wall time and, in brackets, of the "
             "process CPU time (summed over threads); ratio = fast path / yardstick of those medians, CPU time "
             "first, wall time in brackets; paired ratio = the median over the repeats of each repeat's own "
             "ratio (a repeat runs the three steps back to back, so both see the same host, whose speed drifts "
             "by up to 2x between repeats at 10^7, where a step takes about a second). With two threads the "
             "wall time is the figure to read: Linux books the CPU time of a pool thread that never sleeps only at scheduler ticks (4 ms), so for steps of a "
             "few ms the CPU column is quantised.", "",
             "The last column is the arithmetic floor (`benchmarks.yardstick.primitive_floor`, measured in the "
             "same process on one thread, CPU time): one log and two normal draws (the transport half-steps; "
             "the log of a size is reused by the next half-step), one uniform draw (the shuffle), the pair steps "
             "of the same population's pairs read from contiguous memory (same sub-steps), and with shape time "
             "one more log, each timed alone (draws inline, as the kernels take them); in brackets the "
             "yardstick's CPU time over it (one thread only). What the yardstick spends above the floor is "
             "moving data (sort by cell, random-order gather, passes over memory).", "",
             "| N | threads | scheme | shape time | fast path ns | general path ns | yardstick ns | "
             "ratio fast / yardstick CPU (wall) | paired ratio CPU (wall) | step, ms | "
             "sub-steps per pair (model / yardstick) | floor ns (yardstick / floor) |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['n']:.0e} | {r['threads']} | {r['scheme']} | {'on' if r['tau'] else 'off'} | "
                     f"{r['model']:.1f} ({r['model_cpu']:.0f}) | {r['general']:.1f} ({r['general_cpu']:.0f}) | "
                     f"{r['yard']:.1f} ({r['yard_cpu']:.0f}) | "
                     f"{r['model_cpu'] / r['yard_cpu']:.2f} ({r['model'] / r['yard']:.2f}) | "
                     f"{r['paired_cpu']:.2f} ({r['paired']:.2f}) | {r['step_ms']:.2f} | "
                     f"{r['model_sub']:.3f} / {r['yard_sub']:.3f} | " +
                     (f"{r['floor']['floor']:.0f} ({r['yard_cpu'] / r['floor']['floor']:.2f}) |" if r["threads"] == 1
                      else " |"))
    fl = rows[0]["floor"]
    lines += ["", f"Primitives on this machine (ns per call, one thread): log {fl['log']:.1f}, normal draw "
              f"{fl['normal']:.1f}, uniform draw {fl['uniform']:.1f}."]
    # one thread: CPU time (exact for the calling thread); two threads: wall time (Linux books a pool thread's
    # CPU time only at scheduler ticks, so for steps of a few ms its CPU time is quantised)
    worst_ratio = max(r["model_cpu"] / r["yard_cpu"] if r["threads"] == 1 else r["model"] / r["yard"] for r in rows)
    worst_paired = max(r["paired_cpu"] if r["threads"] == 1 else r["paired"] for r in rows)
    lines += ["", f"Largest ratio fast path / yardstick (CPU time on one thread, wall time on two): "
              f"{worst_ratio:.2f} of the medians, {worst_paired:.2f} paired (target of issue 27: 1.15; "
              f"{'met' if worst_ratio <= 1.15 else 'not met'} by the medians, "
              f"{'met' if worst_paired <= 1.15 else 'not met'} paired). "
              f"General path / fast path: {min(r['general'] / r['model'] for r in rows):.2f}x to "
              f"{max(r['general'] / r['model'] for r in rows):.2f}x (wall)."]
    # flatness in N and thread scaling
    key = {(r["n"], r["threads"], r["scheme"], r["tau"]): r for r in rows}
    flat, scal = [], []
    for (n, t, sc, tau), r in key.items():
        if n == max(sizes) and n > 10**5 and (10**5, t, sc, tau) in key:
            span = [key[(m, t, sc, tau)] for m in sizes if m >= 10**5 and (m, t, sc, tau) in key]
            mk, yk = ("model_cpu", "yard_cpu") if t == 1 else ("model", "yard")
            flat.append(f"{t} thread(s) {sc} shape time {'on' if tau else 'off'}: "
                        f"{max(q[mk] for q in span) / min(q[mk] for q in span):.2f} (yardstick "
                        f"{max(q[yk] for q in span) / min(q[yk] for q in span):.2f})")
        if t == 2 and n >= 10**5 and (n, 1, sc, tau) in key:  # issue 27's target is for N >= 1e5
            scal.append((key[(n, 1, sc, tau)]["model"] / r["model"], key[(n, 1, sc, tau)]["yard"] / r["yard"]))
    if flat:
        lines += ["", f"Cost per pebble-step (CPU time on one thread, wall time on two), largest over smallest for "
                  f"N = 1e5 to {max(sizes):.0e} (target: within 1.15): " +
                  "; ".join(flat) + "."]
    if scal:
        lines += ["", f"Two threads against one at N >= 1e5 (wall, same N and configuration): fast path "
                  f"{min(a for a, _ in scal):.2f}x to {max(a for a, _ in scal):.2f}x, yardstick "
                  f"{min(b for _, b in scal):.2f}x to {max(b for _, b in scal):.2f}x (target 1.8x; meaningful only "
                  "when both cores are otherwise idle)."]
    lines += ["", f"Fixed cost per step (1 thread): {over[64]:.0f} us at N = 64, against {over[10**4]:.0f} us for "
              f"a whole step at N = 10^4 ({100 * over[64] / over[10**4]:.0f} %; medians of wall time): three kernel "
              "calls (numba's argument checks, the thread pool's start) and the processes' Python code. The random "
              "streams are handed to the kernels packed once (`beachsim.beach.engine.dispatch.streams`); "
              "unboxing a tuple of eight numpy Generators at every call cost about 8 us per generator, 190 us "
              "per step, on this machine."]
    n_e = 10**5 if quick else 10**7
    lines += ["", f"**End to end** (issue 27): `Beach.run` of `combined` with N = {n_e:.0e} pebbles, Euler, no "
              "snapshots, in memory (`_end_to_end`): measured on runs of "
              "4 and 12 steps (the difference gives "
              "the cost per step, the rest the fixed cost: population and two output records), then projected "
              "to 1000 steps; with the walk's normal increments (the default) and with two-point ones "
              "(`transport.noise = \"two_point\"`, the simplified weak Euler scheme; its accuracy is in "
              "`docs/accuracy.md`), the two noises' runs interleaved; each pair of runs taken three times, the "
              "medians of the three (the last column: each one's projection):", "",
              "| threads | walk noise | path | wall s (4 / 12 steps) | per step s | ns per pebble-step | fixed s | "
              "1000 steps, projected | the repeats' projections |", "|---|---|---|---|---|---|---|---|---|"]
    for (t, z), e in e2e.items():
        each = ", ".join(f"{v / 60:.1f}" for v in e["projections"])
        lines.append(f"| {t} | {z} | {e['path']} | {e['walls'][0]:.1f} / {e['walls'][1]:.1f} | "
                     f"{e['per_step']:.3f} | {e['ns']:.1f} | {e['fixed']:.1f} | **{e['projected'] / 60:.1f} min** | "
                     f"{each} min |")
    lines += ["", "Target of issue 27: under 7 minutes on two threads: " + "; ".join(
        f"{z} {'met' if e2e[2, z]['projected'] < 420 else 'not met'} ({e2e[2, z]['projected'] / 60:.1f} min)"
        for z in ("gaussian", "two_point") if (2, z) in e2e) + "."]
    if mem:
        lines += ["", f"Memory at N = 10^7: the state arrays with the pairing buffer take {mem['0']['state']:.0f} "
                  f"bytes per pebble (capacity 1.25 N); the peak resident memory of a 2-step run grows by "
                  f"{mem['0']['peak']:.0f} bytes per pebble without snapshots and {mem['1']['peak']:.0f} with "
                  "one snapshot."]
    lines.append("")
    md = "\n".join(lines) + "\n"
    print(md, file=sys.stderr, flush=True)  # the main table first: the baselines below take minutes
    if not quick:
        try:
            md += "\n" + _baselines()
        except Exception as exc:  # the main table is kept whatever happens to the baselines
            md += f"\n### Baselines (issue 4)\n\nFAILED: {type(exc).__name__}: {exc}\n"
        from benchmarks.run_all import machine

        OUT_MD.write_text("# Performance of the beach model\n\nWritten by `python -m benchmarks.bench_beach` (also "
                          "part of `make bench`).\n\n" + machine() + "\n" + md)
    return md


def _baselines() -> str:
    """Slower implementations of the same step (issue 4) and the compile time."""
    n_np, n_py = 10**5, 2000
    rows = []
    for friction in (False, True):
        label = "friction10 (unified flow)" if friction else "collisional only"
        tr, ab = _time_numpy(n_np, friction)
        rows.append(("numpy-vectorised", label, n_np, tr, ab, tr + ab, "1 (Euler, no sub-steps)"))
        tr, ab = _time_python(n_py, friction)
        rows.append(("pure-Python loop (same kernels, interpreted)", label, n_py, tr, ab, tr + ab, ""))
    comp = _compile_times()
    spec = comp[0]["signatures"]

    def f(v):
        return "-" if not np.isfinite(v) else (f"{v:.0f}" if v >= 100 else f"{v:.1f}")

    lines = ["### Baselines (issue 4)", "",
             "ns per pebble-step of slower implementations of a Lie step (200 cells, lognormal lengths, dt = "
             "0.01, Euler), for scale: the same kernels run by CPython, and the step written with numpy "
             "whole-array operations (one Euler step per pair, no sub-steps).", "",
             "| implementation | flow | N | transport | pairing + abrasion | full step | sub-steps per pair |",
             "|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r[0]} | {r[1]} | {r[2]:,} | {f(r[3])} | {f(r[4])} | {f(r[5])} | {r[6]} |")
    cold, warm = comp
    lines += ["", "Compile time (fresh process, a 500-pebble run with every process and snapshots):", "",
              "| numba cache | import beachsim.beach, s | first run, s | second run, s |", "|---|---|---|---|",
              f"| empty (compiles) | {cold['import']:.2f} | {cold['first_run']:.2f} | {cold['second_run']:.3f} |",
              f"| filled (loads) | {warm['import']:.2f} | {warm['first_run']:.2f} | {warm['second_run']:.3f} |",
              "", "Compiled specialisations per model kernel after that run (the scalar kernels they call, e.g. "
              "`drift_velocity`, `pebble_volume`, `cell_index` and the core's `pair_step_substepped`, are compiled "
              "into them): " +
              ", ".join(f"`{k}` {v}" for k, v in spec.items()) + ".", ""]
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    print(run(quick="--quick" in sys.argv))
