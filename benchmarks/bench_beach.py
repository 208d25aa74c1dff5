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
    ctx, procs, state = b._build()
    for p in procs.values():
        if p.operator == "modifier":
            p.modify(procs["abrasion"])
    return ctx, procs, state


# ---------------------------------------------------------------- numba
def _time_numba(n, friction, threads, repeat):
    cfg = _scene(n, friction, threads=threads)
    ctx, procs, state = _built(cfg)
    T, A = procs["transport"], procs["abrasion"]
    old = numba.get_num_threads(), numba.get_parallel_chunksize()
    numba.set_num_threads(threads)
    numba.set_parallel_chunksize(1)  # as the driver does
    try:
        dt = cfg["time"]["dt"]
        T.step(state, 0.0, dt)
        A.step(state, 0.0, dt)
        bt = ba = np.inf
        for _ in range(repeat):
            t0 = time.perf_counter()
            T.step(state, 0.0, dt)
            t1 = time.perf_counter()
            A.step(state, 0.0, dt)
            t2 = time.perf_counter()
            bt, ba = min(bt, t1 - t0), min(ba, t2 - t1)
    finally:
        numba.set_num_threads(old[0])
        numba.set_parallel_chunksize(old[1])
    sub = A.substeps / max(A.pairs, 1)
    return bt / n * 1e9, ba / n * 1e9, sub


def _time_run(n, friction, threads, steps=20):
    """Whole Beach.run per pebble-step: driver, building the initial population, output at start and end."""
    from beachsim.beach import Beach

    cfg = _scene(n, friction, threads=threads)
    cfg["time"].update(t_end=steps * cfg["time"]["dt"], output_every=steps)
    Beach(dict(cfg, initial=dict(cfg["initial"], count=1000))).run()  # compile
    b = Beach(cfg)
    t0 = time.perf_counter()
    b.run()
    return (time.perf_counter() - t0) / (n * steps) * 1e9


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


def _time_python(n, friction, steps=2):
    from beachsim.beach.processes.abrasion import pair_and_abrade, bucket_by_cell
    from beachsim.beach.processes.transport import random_walk_step

    ctx, procs, state = _built(_scene(n, friction, n_cells=10))
    T, A = procs["transport"], procs["abrasion"]
    tk, bk, ak = _pure(random_walk_step), _pure(bucket_by_cell), _pure(pair_and_abrade)
    p = A.params
    dt = 0.01
    idx = np.zeros(state.capacity, dtype=np.int64)
    t_tr = t_ab = 0.0
    for _ in range(steps):
        t0 = time.perf_counter()
        tk(state.F, state.status, state.cell, state.n, ctx.rngs["transport"], T.law, T.p,
           T.params["diffusivity"], dt, ctx.length, ctx.n_cells, T.reflect_offshore)
        t1 = time.perf_counter()
        state.n = bk(state.status, state.cell, state.n, ctx.n_cells, A.start, idx)
        F2, slot2 = state.spare()
        ak(state.F, state.slot, idx, A.start, ctx.n_cells, ctx.rngs["pairing"], F2, slot2, state.status,
           state.cell, state.C, p["rate"] * dt, A.nu_s, A.nu_r, A.law, A.scheme, p["max_rel_change"],
           p["max_substeps"], p["sand_threshold"], False, state.sand_volume, A.stats)
        state.swap(F2, slot2)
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
    # unified_rates_any reduces to unified_rates_u on an already sorted box
    rates_sorted = _pure(unified.unified_rates_u, {"sort3": lambda a, b, c: (a, b, c), "math": _MATH_NP})
    step = _pure(unified.pair_step, {"sort3": sort3_arrays, "unified_rates_any": rates_sorted, "math": _MATH_NP})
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
        F = F[:, F[1] >= A.params["sand_threshold"]]  # pebbles ground to sand leave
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
        r = step(u1[i], u2[i], u3[i], u1[j], u2[j], u3[j], A.params["rate"] * dt, A.nu_s, A.nu_r, A.law, 0)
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
from beachsim.beach import abrasion, diagnostics, state, transport
kernels = {"transport.random_walk_step": transport.random_walk_step,
           "transport.export_seaward": transport.export_seaward,
           "abrasion.bucket_by_cell": abrasion.bucket_by_cell, "abrasion.pair_and_abrade": abrasion.pair_and_abrade,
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
def run(quick: bool = False) -> str:
    n_big = 10**5 if quick else 10**6
    n_np = 2 * 10**4 if quick else 10**5
    n_py = 300 if quick else 2000
    repeat = 3 if quick else 7
    rows = []
    # the machine is shared: alternate the configurations over rounds and keep each one's best
    configs = [(f, t) for f in (False, True) for t in (1, 2) if t <= numba.config.NUMBA_NUM_THREADS]
    best = {}
    for _ in range(1 if quick else 3):
        for cfg in configs:
            tr, ab, sub = _time_numba(n_big, cfg[0], cfg[1], repeat)
            old = best.get(cfg)
            if old is None or tr + ab < old[0] + old[1]:
                best[cfg] = (tr, ab, sub)
    for friction in (False, True):
        label = "friction10 (unified flow)" if friction else "collisional only"
        for threads in (1, 2):
            if (friction, threads) not in best:
                continue
            tr, ab, sub = best[(friction, threads)]
            rows.append((f"numba, {threads} thread{'s' * (threads > 1)}", label, n_big, tr, ab, tr + ab,
                         f"{sub:.2f}"))
        whole = _time_run(n_big, friction, 1)
        rows.append(("numba, whole `Beach.run` of 20 steps (build + 2 outputs), 1 thread", label, n_big,
                     float("nan"), float("nan"), whole, ""))
        tr, ab = _time_numpy(n_np, friction)
        rows.append(("numpy-vectorised", label, n_np, tr, ab, tr + ab, "1 (Euler, no sub-steps)"))
        tr, ab = _time_python(n_py, friction)
        rows.append(("pure-Python loop (same kernels, interpreted)", label, n_py, tr, ab, tr + ab, ""))
    comp = _compile_times()
    spec = comp[0]["signatures"]

    def f(v):
        return "-" if not np.isfinite(v) else (f"{v:.0f}" if v >= 100 else f"{v:.1f}")

    lines = ["## Beach model step (issue 4)", "",
             "ns per pebble-step; best of several steps after a warm-up (numba rows: best of 3 rounds "
             "alternating the configurations, the machine being shared). Scene: null-point transport on 200 "
             "cells, lognormal lengths (median 40 mm), dt = 0.01, Euler pair steps with sub-steps of at most 5 % "
             "change (`pair_step_substepped`). 'pairing + abrasion' includes binning by cell, the random "
             "matching and writing pairs contiguously.", "",
             "| implementation | flow | N | transport | pairing + abrasion | full step | sub-steps per pair |",
             "|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r[0]} | {r[1]} | {r[2]:,} | {f(r[3])} | {f(r[4])} | {f(r[5])} | {r[6]} |")
    one = {r[1]: r[5] for r in rows if r[0] == "numba, 1 thread"}
    lines += ["", "Target of issue 4, a full step at most 100 ns per pebble on one core at N = 10^6: " +
              "; ".join(f"{k}: {v:.0f} ns ({'met' if v <= 100 else 'not met'})" for k, v in one.items()) +
              f" (N = {n_big:,} here). Before the core's `unified_rates_any` stopped allocating a list per "
              "call (2026-12-13) the friction10 row measured 116 ns on 1 thread. Two-thread rows are only "
              "meaningful on an otherwise idle machine (both cores)."]
    cold, warm = comp
    lines += ["", "Compile time (fresh process, a 500-pebble run with every process and snapshots):", "",
              "| numba cache | import beachsim.beach, s | first run, s | second run, s |", "|---|---|---|---|",
              f"| empty (compiles) | {cold['import']:.2f} | {cold['first_run']:.2f} | {cold['second_run']:.3f} |",
              f"| filled (loads) | {warm['import']:.2f} | {warm['first_run']:.2f} | {warm['second_run']:.3f} |",
              "", "Compiled specialisations per model kernel after that run (the scalar kernels they call, e.g. "
              "`drift_velocity`, `pebble_volume`, `cell_index` and the core's `pair_step_substepped`, are compiled "
              "into them): " +
              ", ".join(f"`{k}` {v}" for k, v in spec.items()) + ".", ""]
    md = "\n".join(lines) + "\n"
    if not quick:
        from benchmarks.run_all import machine

        OUT_MD.write_text("# Performance of the beach model\n\nWritten by `python -m benchmarks.bench_beach` (also "
                          "part of `make bench`).\n\n" + machine() + "\n" + md)
    return md


if __name__ == "__main__":
    print(run(quick="--quick" in sys.argv))
