"""Per-pebble cost of a step on a 2D beach (longshore axis) against the same pebbles on a 1D transect (issue 24).

At N = 10^5 and 10^6 pebbles (quick: 10^4 and 10^5), friction10, Euler and RK4 pair steps: the scene of
:mod:`benchmarks.bench_beach` in 200 cells (1D) against a 2D beach of the same 200 flat cells (20 cross-shore
x 10 longshore) running ``longshore_transport`` too (two wave classes, closed ends), so that abrasion pairs
among as many pebbles per cell in both. Each step is the transport operator as a run takes it (on the 2D
beach the walks across and along the shore in one pass, :mod:`beachsim.beach.processes.fused_walk`; the
row "two passes" runs them one after the other, as before that fusion) and the abrasion operator, timed
separately, best of the repeats after a warm-up step (compilation excluded): CPU time
(``time.process_time``) with 1 thread, wall time with 2 threads (the scaling). The goal of the issue: a 2D
step within 10 % of the 1D step at the same pebble count, threads scaling as in 1D. That table times the
general path (the processes' steps one after the other, Lie). A run of these scenes takes the fast path of
issue 27 (since session 7 on a 2D beach of the shipped processes too): the second table times its Strang
step (:func:`measure_fast_path`), the one a run takes by default.

Run: ``python -m benchmarks.bench_longshore [--quick]`` (niced on a shared machine).
"""
from __future__ import annotations

import copy
import math
import statistics
import sys
import time
from pathlib import Path

import numba
import numpy as np
from numba import prange

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from benchmarks.bench_beach import _built, _scene  # noqa: E402
from beachsim.beach.engine.inline_draws import stream_state, walk_increment  # noqa: E402
from beachsim.beach.engine.process import step_order  # noqa: E402
from beachsim.beach.engine.state import ACTIVE, X  # noqa: E402
from beachsim.beach.fast_path import FusedStep  # noqa: E402
from beachsim.beach.processes.fused_walk import fuse_walks  # noqa: E402
from beachsim.beach.processes.longshore import _wall, drift_of, flat_cell, walked_y_at  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent


def _variants(n, threads, scheme="euler"):
    one = _scene(n, True, n_cells=200, threads=threads)
    one["abrasion"] = {"scheme": scheme}
    two = copy.deepcopy(_scene(n, True, n_cells=20, threads=threads))
    two["abrasion"] = {"scheme": scheme}
    two["processes"].append("longshore_transport")
    two["domain"].update(longshore_length=1000.0, longshore_cells=10)
    two["longshore_transport"] = {"shore_normal": 36.7, "diffusivity": 100.0, "drift_speed": 500.0,
                                  "wave_directions": [225.0, 180.0], "wave_heights": [3.0, 1.0],
                                  "wave_fractions": [0.1, 0.4756]}
    two_point = copy.deepcopy(two)
    two_point["longshore_transport"]["noise"] = "two_point"
    return {"1D (200 cells)": (one, True), "2D (20 x 10 cells)": (two, True),
            "2D, two passes": (two, False), "2D, two-point longshore walk": (two_point, True)}


def _transport_steps(procs, fused):
    """The transport operator's steps as a run takes them (``fused``: the walks across and along in one pass)."""
    ops = step_order([p for p in procs.values() if p.operator == "transport"])
    return fuse_walks(ops) if fused else ops


def _one_step(procs, state, dt, clock, fused=True):
    t0 = clock()
    for p in _transport_steps(procs, fused):
        p.step(state, 0.0, dt)
    t1 = clock()
    procs["abrasion"].step(state, 0.0, dt)
    t2 = clock()
    return t1 - t0, t2 - t1


def measure(n, threads, repeat, scheme="euler"):
    """Best transport and abrasion ns per pebble and step of each variant: {name: (transport, abrasion)}."""
    built = {name: (cfg, fused) + tuple(_built(cfg)[1:])
             for name, (cfg, fused) in _variants(n, threads, scheme).items()}
    clock = time.process_time if threads == 1 else time.perf_counter
    old = numba.get_num_threads(), numba.get_parallel_chunksize()
    numba.set_num_threads(threads)
    numba.set_parallel_chunksize(1)
    best = {name: [np.inf, np.inf] for name in built}
    try:
        for cfg, fused, procs, state in built.values():  # warm-up: compile every kernel
            _one_step(procs, state, cfg["time"]["dt"], clock, fused)
        for _ in range(repeat):
            for name, (cfg, fused, procs, state) in built.items():
                tt, ta = _one_step(procs, state, cfg["time"]["dt"], clock, fused)
                best[name] = [min(best[name][0], tt), min(best[name][1], ta)]
    finally:
        numba.set_num_threads(old[0])
        numba.set_parallel_chunksize(old[1])
    return {name: (b[0] / n * 1e9, b[1] / n * 1e9) for name, b in best.items()}


class _GeneralStrang:
    """The general path's Strang step as the driver takes it: the transport operator's steps for dt / 2, abrasion
    for dt, the transport operator again."""

    def __init__(self, procs):
        self.ops, self.ab = _transport_steps(procs, True), procs["abrasion"]

    def step(self, state, t, dt):
        for p in self.ops:
            p.step(state, t, 0.5 * dt)
        self.ab.step(state, t, dt)
        for p in self.ops:
            p.step(state, t + 0.5 * dt, 0.5 * dt)


class _SeparateHalfStep(FusedStep):
    """The 2D fast path's Strang step as session 7 ran it: its last longshore half-step a pass of its own."""

    def step(self, state, t, dt):
        self.first.step(state, t, 0.5 * dt)
        self.ab.bucket(state)
        self.pairing(state, t, dt)
        self.ab.book(state, t)
        self.ls.step(state, t + 0.5 * dt, 0.5 * dt)


@numba.njit(parallel=True, cache=True)
def _walk_part(kind, F, status, cell, yr, n, streams, weights, coefs, D, dt, ly, n_y, length, n_x):
    """The longshore walk's loop (closed ends) with one part left out by ``kind`` (:data:`PARTS`)."""
    n_streams = streams.shape[0]
    sig = math.sqrt(2.0 * D * dt)
    inv_dx, inv_dy = n_x / length, n_y / ly
    for st in prange(n_streams):
        g = stream_state(streams, st)
        for i in range(st * n // n_streams, (st + 1) * n // n_streams):
            if status[i] != ACTIVE:
                continue
            if kind >= 7:  # both half-steps of a Strang step as the fast path's first pass takes them: the drift once
                v = drift_of(F, i, weights, coefs)
                for _ in range(2):
                    F[yr, i] = walked_y_at(F, i, yr, g, v, D, dt, sig, ly, False, False, kind - 7)[0]
            y = F[yr, i]
            if kind != 1 and kind < 6:
                y += drift_of(F, i, weights, coefs) * dt
            if kind != 2 and kind < 6:
                y += sig * walk_increment(g, 1 if kind == 5 else 0)
            if kind != 3 and kind < 6:
                y = _wall(y, ly, False, False)
            F[yr, i] = y
            cell[i] = cell[i] if kind == 4 or kind == 6 else flat_cell(F[X, i], y, inv_dx, n_x, inv_dy, n_y)


#: the variants of :func:`_walk_part` by kind
PARTS = {0: "the whole walk", 1: "without the drift", 2: "without the increment", 3: "without the walls",
         4: "without the flat cell", 5: "two-point increment", 6: "loads and stores only",
         7: "two half-steps", 8: "two half-steps, two-point"}


def walk_parts(n: int, repeat: int = 21) -> dict:
    """What a longshore walk's parts cost per pebble on one thread (medians of interleaved repeats, wall
    time), beside the 1D fast path's Strang step in the same repeats: {name: ns}."""
    cfg = _variants(n, 1, "euler")["2D (20 x 10 cells)"][0]
    _, procs, state = _built(cfg)
    one = _variants(n, 1, "euler")["1D (200 cells)"][0]
    one["time"]["splitting"] = "strang"
    _, p1, s1 = _built(one)
    fs = FusedStep(p1["transport"], p1["abrasion"], True)
    ls, c, dt = procs["longshore_transport"], procs["longshore_transport"].ctx, 0.5 * cfg["time"]["dt"]

    def part(k):
        _walk_part(k, state.F, state.status, state.cell, state.hot_row("y"), state.n, c.stream_states("longshore"),
                   ls.weights, ls.coefs, ls.params["diffusivity"], dt, c.longshore_length, c.n_y, c.length, c.n_x)

    runs = {name: (lambda k=k: part(k)) for k, name in PARTS.items()}
    runs["1D fast-path Strang step"] = lambda: fs.step(s1, 0.0, 2.0 * dt)
    old = numba.get_num_threads(), numba.get_parallel_chunksize()
    numba.set_num_threads(1)
    numba.set_parallel_chunksize(1)
    times = {name: [] for name in runs}
    try:
        for f in runs.values():
            f()
        for _ in range(repeat):
            for name, f in runs.items():
                t0 = time.perf_counter()
                f()
                times[name].append((time.perf_counter() - t0) / n * 1e9)
    finally:
        numba.set_num_threads(old[0])
        numba.set_parallel_chunksize(old[1])
    return {name: statistics.median(v) for name, v in times.items()}


def walk_parts_section(n: int) -> str:
    t = walk_parts(n)
    whole = t[PARTS[0]]
    part = {"the normal increment": whole - t[PARTS[2]], "the two-point increment": t[PARTS[5]] - t[PARTS[2]],
            "the drift (two wave classes)": whole - t[PARTS[1]], "the walls (closed)": whole - t[PARTS[3]],
            "the flat cell": whole - t[PARTS[4]]}
    step = t["1D fast-path Strang step"]
    least, least2 = (t[PARTS[k]] - t[PARTS[6]] for k in (7, 8))
    rows = ["| part | ns per pebble |", "|---|---|", f"| the whole walk (its loop) | {whole:.1f} |",
            f"| its loads and stores only | {t[PARTS[6]]:.1f} |",
            f"| both half-steps of a Strang step (the drift once) | {t[PARTS[7]]:.1f} |",
            f"| the same with two-point increments | {t[PARTS[8]]:.1f} |"]
    rows += [f"| {name} | {ns:.1f} |" for name, ns in part.items()]
    return (f"**The least a 2D step adds** ({n:,} pebbles, 1 thread, wall time, medians of 21 repeats, every "
            "variant interleaved with the 1D fast path's Strang step): the longshore walk's loop "
            "(`beachsim.beach.processes.longshore`'s parts, closed ends) timed with one part left out at a time; a "
            "part's cost is the whole walk's time less that variant's (the two-point increment's: that variant's "
            "less the one without an increment).\n\n" + "\n".join(rows) + "\n\n"
            f"A Strang step on a 2D beach takes two longshore half-steps. On the fast path both are in the step's "
            f"first pass, whose loads and stores the cross-shore walk makes anyway, so what they add is at least "
            f"the work of the two half-steps beyond the loads and stores (two increments, two wall checks, one "
            f"drift, the flat cell; timed as one loop, so their overlap counts): **{least:.1f} ns** with normal "
            f"increments and {least2:.1f} ns with two-point ones, against the 1D step's {step:.1f} ns in the same "
            f"repeats: **{least / step:.0%}** and {least2 / step:.0%} of it (the goal: at most 10 %).\n")


def measure_fast_path(n, threads, repeat, scheme="euler"):
    """Median ns per pebble of one Strang step of the fast path (:class:`beachsim.beach.fast_path.FusedStep`, what a
    run of these scenes takes) for the 1D beach, the 2D beach and the 2D beach with two-point longshore
    increments, and the 2D beach's Strang step on the general path (the processes one after the other, the walks
    across and along in one pass): {name: (ns, median ratio to 1D)}."""
    built = {}
    for name, variant, kind in (("1D (200 cells)",) * 2 + (FusedStep,), ("2D (20 x 10 cells)",) * 2 + (FusedStep,),
                                ("2D, two-point longshore walk",) * 2 + (FusedStep,),
                                ("2D, last half-step a pass of its own", "2D (20 x 10 cells)", _SeparateHalfStep)):
        cfg = _variants(n, threads, scheme)[variant][0]  # a new dict at each call
        cfg["time"]["splitting"] = "strang"
        _, procs, state = _built(cfg)
        fs = kind(procs["transport"], procs["abrasion"], True, procs.get("longshore_transport"))
        built[name] = (fs, state, cfg["time"]["dt"])
    cfg = _variants(n, threads, scheme)["2D (20 x 10 cells)"][0]
    _, procs, state = _built(cfg)
    built["2D, general path"] = (_GeneralStrang(procs), state, cfg["time"]["dt"])
    clock = time.process_time if threads == 1 else time.perf_counter
    old = numba.get_num_threads(), numba.get_parallel_chunksize()
    numba.set_num_threads(threads)
    numba.set_parallel_chunksize(1)
    times = {name: [] for name in built}
    try:
        for fs, state, dt in built.values():  # warm-up: compile every kernel
            fs.step(state, 0.0, dt)
        for _ in range(repeat):
            for name, (fs, state, dt) in built.items():
                t0 = clock()
                fs.step(state, 0.0, dt)
                times[name].append((clock() - t0) / n * 1e9)
    finally:
        numba.set_num_threads(old[0])
        numba.set_parallel_chunksize(old[1])
    # medians, and each variant's ratio to 1D as the median of the repeats' ratios: on this host a best-of
    # picked the repeats of a fast minute, variant by variant (ratios 0.75-2.1 in one run of session 8)
    base = times["1D (200 cells)"]
    return {name: (statistics.median(v), statistics.median(b / a for a, b in zip(base, v))) for name, v in times.items()}


CHESIL_REDUCED = ["initial.count=3000", "domain.longshore_cells=7", "domain.n_cells=1", "time.t_end=200",
                  "time.output_every=400", "output.diagnostics=['count', 'mean_length']"]


def noise_accuracy(seeds=range(8)) -> str:
    """The longshore profile of mean length of the reduced Chesil scene (the suite's, ``CHESIL_REDUCED``) with the
    longshore walk's normal and two-point increments, over independent seeds: a markdown section."""
    import warnings

    from scipy import stats

    from beachsim.beach import Beach
    from beachsim.beach.longshore_stats import is_monotone, longshore_profile
    from beachsim.scenes.load import load_scene

    def config(seed, noise):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return load_scene("chesil_longshore", CHESIL_REDUCED + [f"seed={seed}",
                                                                   f"longshore_transport.noise={noise}"]).config

    for noise in ("gaussian", "two_point"):  # warm-up: compilation out of the wall times
        Beach(config(199, noise)).run()
    prof, mono, wall = {}, {}, {}
    for noise in ("gaussian", "two_point"):
        rows, ok, w = [], 0, 0.0
        for sd in seeds:
            t0 = time.perf_counter()
            ds = Beach(config(200 + sd, noise)).run()
            w += time.perf_counter() - t0
            _, m, _ = longshore_profile(ds, t_min=100.0)
            rows.append(m)
            ok += bool(is_monotone(m))
        prof[noise], mono[noise], wall[noise] = np.array(rows), ok, w / len(seeds)
    g, t = prof["gaussian"], prof["two_point"]
    lines = ["### Accuracy of the two-point longshore walk", "",
             f"The reduced Chesil scene of the suite (`chesil_longshore` with {', '.join(CHESIL_REDUCED)}; its "
             "longshore step sd sqrt(2 D_y dt / 2) = 707 m against cells of 4 km), "
             f"{len(seeds)} seeds per noise (other seeds for each): the mean length (mm) over the stationary "
             "records (t >= 100) of each longshore cell, mean over the seeds ± 2 standard errors, and Welch's "
             "p-value of the difference per cell.", "",
             "| longshore cell | normal increments | two-point increments | difference | p |", "|---|---|---|---|---|"]
    for c in range(g.shape[1]):
        a, b = g[:, c], t[:, c]
        se = lambda v: 2.0 * v.std(ddof=1) / np.sqrt(v.size)  # noqa: E731
        diff_se = 2.0 * np.sqrt(a.var(ddof=1) / a.size + b.var(ddof=1) / b.size)
        p = stats.ttest_ind(a, b, equal_var=False).pvalue
        lines.append(f"| {c} | {a.mean():.2f} ± {se(a):.2f} | {b.mean():.2f} ± {se(b):.2f} | "
                     f"{b.mean() - a.mean():+.2f} ± {diff_se:.2f} | {p:.2f} |")
    lines += ["", f"Monotone profile: {mono['gaussian']} of {len(seeds)} seeds with normal increments, "
              f"{mono['two_point']} of {len(seeds)} with two-point ones; wall time per run {wall['gaussian']:.2f} s "
              f"and {wall['two_point']:.2f} s (compiled).", ""]
    return "\n".join(lines)


def run(quick: bool = False) -> str:
    from benchmarks.run_all import cpu_name

    sizes = (10**4, 10**5) if quick else (10**5, 10**6)
    repeat = 3 if quick else 7
    threads = [t for t in (1, 2) if t <= numba.config.NUMBA_NUM_THREADS]
    load0 = open("/proc/loadavg").read().split()[:3]
    rows = ["| N | threads | scheme | variant | transport ns/pebble-step | abrasion ns/pebble-step | "
            "step ns/pebble | 2D / 1D |", "|---|---|---|---|---|---|---|---|"]
    for n in sizes:
        for th in threads:
            for scheme in ("euler", "rk4"):
                res = measure(n, th, repeat, scheme)
                base = sum(res["1D (200 cells)"])
                for name, (tt, ta) in res.items():
                    rows.append(f"| {n:,} | {th} | {scheme} | {name} | {tt:.1f} | {ta:.1f} | {tt + ta:.1f} | "
                                f"{(tt + ta) / base:.3f} |")
    fast = ["| N | threads | scheme | variant | step ns/pebble | 2D / 1D |", "|---|---|---|---|---|---|"]
    for n in sizes:
        for th in threads:
            for scheme in ("euler", "rk4"):
                res = measure_fast_path(n, th, 5 if quick else 15, scheme)
                for name, (ns, ratio) in res.items():
                    fast.append(f"| {n:,} | {th} | {scheme} | {name} | {ns:.1f} | {ratio:.3f} |")
    load1 = open("/proc/loadavg").read().split()[:3]
    return ("## The longshore axis: a 2D step against 1D (issue 24)\n\n"
            f"CPU: {cpu_name()}; load average before / after: {' '.join(load0)} / {' '.join(load1)}. "
            f"friction10, Lie step dt = 0.01, best of {repeat} repeats, the variants interleaved; 1 thread: "
            "CPU time, 2 threads: wall time (`python -m benchmarks.bench_longshore`). On the 2D beach the "
            "transport operator walks each pebble across and then along the shore in one pass "
            "(`beachsim.beach.processes.fused_walk`, the same numbers as two passes); \"two passes\" is the "
            "cross-shore walk and then the longshore walk, as before; \"two-point longshore walk\" is the 2D beach "
            "with `longshore_transport.noise = \"two_point\"` (the simplified weak Euler scheme: the same mean and "
            "variance of the longshore step; its accuracy is in `docs/accuracy.md`), the cross-shore walk's "
            "increments normal in every variant.\n\n" + "\n".join(rows) + "\n\n" +
            "**What a run takes**: one Strang step (the scenes' default splitting) of the fast path "
            "(`beachsim.beach.fast_path.FusedStep`: on the 2D beach both half-steps walk across and along the "
            "shore, so the longshore walk is taken twice per step; since session 8 the second one waits for the "
            "next step's first pass, as in a run between outputs), the variants interleaved, medians of "
            f"{5 if quick else 15} repeats (2D / 1D: the median of the repeats' ratios); \"2D, last half-step a pass of its own\" is that step as session 7 ran it; \"2D, "
            "general path\" is the same 2D Strang step with `step_path = \"general\"`, which a 2D run took "
            "before session 7:\n\n" + "\n".join(fast) + "\n\n" + walk_parts_section(sizes[-1]) + "\n" +
            noise_accuracy(range(3) if quick else range(8)))


if __name__ == "__main__":
    print(run(quick="--quick" in sys.argv))
