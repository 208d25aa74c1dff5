"""What this machine gives a second thread: arithmetic, streamed memory and random reads, 1 against 2 threads (issue 27).

Issue 27 asks for two threads at least 1.8x one at N >= 10^5, "or a measured explanation of what in this
machine stops it". The beach step is a mix of three kinds of work, each timed here alone with numba on
plain arrays, on 1 and on 2 threads (the same total work split in two halves, wall time, best of the
repeats):

* **arithmetic**: numpy's normal draws inline (:mod:`beachsim.beach.engine.inline_draws`), one stream per
  half, summed: registers and the L1 cache only, so two cores give 2x unless they share one core's units
  (SMT siblings presented as two CPUs) or the host takes cycles;
* **streamed memory**: the triad ``a = b + s c`` over arrays of 64 MB each (far beyond the 32 MB L3):
  the bandwidth the walk passes and the bucket sort draw on;
* **random reads**: a gather of 64-byte records at random positions of a 640 MB array (10^7 records,
  the beach's hot records at 10^7 pebbles): the latency-bound access of the pairing pass's gather.

The speed-up of each kind bounds the speed-up of a step made of it: a step that spends a fraction ``f``
of one thread's time in work that scales by ``s`` cannot beat ``1 / ((1 - f) / 2 + f / s)``.

Run: ``python -m benchmarks.bench_machine`` (on an idle machine: another process on the second core
halves the second thread).
"""
from __future__ import annotations

import math
import sys
import time
from pathlib import Path

import numba
import numpy as np
from numba import prange

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from beachsim.beach.engine.inline_draws import standard_normal, state_view, stream_state  # noqa: E402
from beachsim.box.unified import pair_step_substepped  # noqa: E402


@numba.njit(parallel=True, cache=True)
def _normals(streams, n_each, out):
    for s in prange(streams.shape[0]):
        g = stream_state(streams, s)
        acc = 0.0
        for _ in range(n_each):
            acc += standard_normal(g)
        out[s] = acc


@numba.njit(parallel=True, cache=True)
def _wide(n_each, out):
    # eight independent divide-and-sqrt chains per half: throughput-bound (the FP units busy every cycle), so
    # two vCPUs that were SMT siblings of one core would share those units and scale well below 2x
    for p in prange(out.size):
        a, b, c, d = 1.0 + p, 2.0 + p, 3.0 + p, 4.0 + p
        e, f, g, h = 5.0 + p, 6.0 + p, 7.0 + p, 8.0 + p
        for _ in range(n_each // 8):
            a = math.sqrt(a / 1.0000001 + 0.5)
            b = math.sqrt(b / 1.0000001 + 0.5)
            c = math.sqrt(c / 1.0000001 + 0.5)
            d = math.sqrt(d / 1.0000001 + 0.5)
            e = math.sqrt(e / 1.0000001 + 0.5)
            f = math.sqrt(f / 1.0000001 + 0.5)
            g = math.sqrt(g / 1.0000001 + 0.5)
            h = math.sqrt(h / 1.0000001 + 0.5)
        out[p] = a + b + c + d + e + f + g + h


@numba.njit(parallel=True, cache=True)
def _pair_steps(P, h, nu_s, nu_r, law, scheme, max_rel, max_sub, sand, out):
    # the model's pair step (the box equations with friction, sub-stepped) on contiguous pairs, read only:
    # the pairing pass's arithmetic without its shuffle, gathers and writes
    n = P.shape[0]
    for part in prange(out.size):
        subs = 0.0
        for i in range(part * n // out.size, (part + 1) * n // out.size):
            w = pair_step_substepped(P[i, 0], P[i, 1], P[i, 2], P[i, 3], P[i, 4], P[i, 5], h, nu_s, nu_r, law, scheme,
                                     max_rel, max_sub, sand, 1.0, 1.0)
            subs += w[6]
        out[part] = subs


@numba.njit(parallel=True, cache=True)
def _triad(a, b, c, scale, parts):
    n = a.size
    for p in prange(parts):
        for i in range(p * n // parts, (p + 1) * n // parts):
            a[i] = b[i] + scale * c[i]


@numba.njit(parallel=True, cache=True)
def _gather(R, idx, parts, out):
    n = idx.size
    for p in prange(parts):
        acc = 0.0
        for k in range(p * n // parts, (p + 1) * n // parts):
            acc += R[idx[k], 0]
        out[p] = acc


def _beach_kinds(n: int) -> dict:
    """The beach step itself, for comparison: the fast path's Strang step of ``combined`` (Euler) and the
    yardstick's (:mod:`benchmarks.bench_beach`), ``n`` pebbles."""
    from beachsim.beach.fast_path import FusedStep
    from beachsim.box.unified import SCHEMES
    from benchmarks.bench_beach import _model_and_yardstick

    cfg, ctx, T, A, ab, state, ys = _model_and_yardstick(n)
    ab.scheme = SCHEMES["euler"]
    law, nu_s, nu_r = ab.inputs["friction"]
    ys.ap = (ab.params["rate"], nu_s, nu_r, law, SCHEMES["euler"], ab.params["max_rel_change"],
             ab.params["max_substeps"])
    ys.__init__(state.F[:4, :state.n][:, state.status[:state.n] == 0], ctx.n_cells, ys.tp, ys.ap)
    fused, dt = FusedStep(T[0], ab, True), cfg["time"]["dt"]
    return {f"beach step, fast path ({n:.0e} pebbles, combined, Euler)": (lambda: fused.step(state, 0.0, dt), n,
                                                                         "ns per pebble-step"),
            f"beach step, yardstick ({n:.0e} pebbles)": (lambda: ys.step(dt, False), n, "ns per pebble-step")}


#: the throughput-bound arithmetic: its speed-up in a repeat says whether the host gave the second vCPU a core of its own
WIDE = "arithmetic (8 independent divide-sqrt chains)"


def _beach_passes(n: int) -> dict:
    """The fast path's step of :func:`_beach_kinds` pass by pass (the same state each time): the first transport
    half-step, the records by cell, and the pairing pass with the second half-step."""
    from beachsim.beach.fast_path import FusedStep
    from beachsim.box.unified import SCHEMES
    from benchmarks.bench_beach import _model_and_yardstick

    cfg, ctx, T, A, ab, state, ys = _model_and_yardstick(n)
    ab.scheme = SCHEMES["euler"]
    tr, dt = T[0], cfg["time"]["dt"]
    law, nu_s, nu_r = ab.inputs["friction"]
    p = ab.params
    fused = FusedStep(tr, ab, True)
    ab.bucket(state)

    def pairing():
        fused.pairing(state, 0.0, dt)

    def in_step(part):
        # the whole step run, only one pass timed: that pass then reads what the passes before it wrote, on
        # whichever core wrote it (a pass repeated alone finds its data where it left it)
        c = time.perf_counter
        t0 = c()
        tr.step(state, 0.0, 0.5 * dt)
        t1 = c()
        ab.bucket(state)
        t2 = c()
        pairing()
        t3 = c()
        return (t1 - t0, t2 - t1, t3 - t2)[part]

    # the pairs as the pass forms them: the records of each cell, neighbours k, k + 1 (the shuffle aside)
    R = ab._records
    rows = [R[a:a + (e - a) // 2 * 2, 1:4].reshape(-1, 6) for a, e in zip(ab.start[:-1], ab.start[1:]) if e - a > 1]
    P = np.ascontiguousarray(np.concatenate(rows))
    sub = np.zeros(2)
    h = ab.box_time(0.0, dt)

    def arithmetic():
        _pair_steps(P, h, nu_s, nu_r, law, ab.scheme, p["max_rel_change"], p["max_substeps"], ab.sand_threshold, sub)

    where = f"{n:.0e} pebbles"
    return {f"pair steps alone, contiguous pairs ({where})": (arithmetic, 2 * P.shape[0], "ns per pebble"),
            f"pass: transport half-step ({where})": (lambda: tr.step(state, 0.0, 0.5 * dt), n, "ns per pebble"),
            f"pass: records by cell ({where})": (lambda: ab.bucket(state), n, "ns per pebble"),
            f"pass: pairing and second half-step ({where})": (pairing, n, "ns per pebble"),
            f"pass within the step: transport half-step ({where})": (lambda: in_step(0), n, "ns per pebble"),
            f"pass within the step: records by cell ({where})": (lambda: in_step(1), n, "ns per pebble"),
            f"pass within the step: pairing and second half-step ({where})": (lambda: in_step(2), n,
                                                                              "ns per pebble")}


def _ticks():
    """``(steal, total)`` CPU ticks of all CPUs since boot (/proc/stat; zeros where there is none)."""
    try:
        with open("/proc/stat") as fh:
            v = [int(x) for x in fh.readline().split()[1:]]
    except (OSError, ValueError):
        return 0, 0
    return (v[7] if len(v) > 7 else 0), sum(v[:8])


def _time(f):
    """Wall time of ``f()``, or the seconds it returns (a kind that times only a part of what it runs)."""
    t0 = time.perf_counter()
    got = f()
    return got if isinstance(got, float) else time.perf_counter() - t0


def measure(repeat: int = 15, quick: bool = False) -> dict:
    """``{kind: (median s on 1 thread, median s on 2, speed-ups of the repeats, figure on 1 thread, its unit)}``.

    Each repeat times 1 thread and then 2 threads back to back, so that the host's drifts (up to 1.5x within
    minutes here) fall on both; the speed-up of each repeat is the pair's ratio.
    """
    n_norm = 10**6 if quick else 2 * 10**7
    n_mem = 2 * 10**6 if quick else 8 * 10**6  # float64: 64 MB per array in the full run
    n_rec = 10**6 if quick else 10**7
    gens = [np.random.default_rng(s) for s in (1, 2)]
    views = [state_view(g) for g in gens]
    streams = np.array([v.ctypes.data for v in views], dtype=np.uint64)
    sums = np.zeros(2)
    a, b, c = np.zeros(n_mem), np.ones(n_mem), np.full(n_mem, 2.0)
    R = np.ones((n_rec, 8))
    idx = np.random.default_rng(3).integers(0, n_rec, n_rec)
    gout = np.zeros(2)
    kinds = {
        "arithmetic (normal draws)": (lambda: _normals(streams, n_norm // 2, sums), n_norm, "ns per draw"),
        WIDE: (lambda: _wide(n_norm // 2, sums), n_norm,
                                                           "ns per divide-sqrt"),
        "streamed memory (triad)": (lambda: _triad(a, b, c, 3.0, 2), 24 * n_mem, "GB/s"),
        "random reads (64-byte records)": (lambda: _gather(R, idx, 2, gout), n_rec, "ns per record"),
    }
    kinds.update(_beach_kinds(10**5 if quick else 10**6))
    kinds.update(_beach_passes(10**5 if quick else 10**6))
    old = numba.get_num_threads(), numba.get_parallel_chunksize()
    numba.set_parallel_chunksize(1)  # as the driver does
    t1 = {name: [] for name in kinds}
    t2 = {name: [] for name in kinds}
    ticks = {name: [0, 0] for name in kinds}
    try:
        for f, _, _ in kinds.values():
            f()  # compilation, first touch
        # the kinds interleaved within each repeat: the host's state (what else runs on the two vCPUs' cores)
        # changes within seconds, and the repeats' speed-ups of different kinds can then be compared
        for _ in range(repeat):
            for name, (f, size, unit) in kinds.items():
                for th, ts in ((1, t1[name]), (2, t2[name])):
                    numba.set_num_threads(th)
                    s0, a0 = _ticks()
                    ts.append(_time(f))
                    s1, a1 = _ticks()
                    if th == 2:
                        ticks[name][0] += s1 - s0
                        ticks[name][1] += a1 - a0
    finally:
        numba.set_num_threads(old[0])
        numba.set_parallel_chunksize(old[1])
    out = {}
    for name, (f, size, unit) in kinds.items():
        m1 = float(np.median(t1[name]))
        fig = size / m1 / 1e9 if unit == "GB/s" else m1 / size * 1e9
        stolen, total = ticks[name]
        out[name] = (m1, float(np.median(t2[name])), np.array(t1[name]) / np.array(t2[name]), fig, unit,
                     100.0 * stolen / total if total else float("nan"))
    return out


def run(quick: bool = False) -> str:
    from benchmarks.run_all import cpu_name

    if numba.config.NUMBA_NUM_THREADS < 2:
        return "## What a second thread gives on this machine (issue 27)\n\nOne CPU only: nothing to compare.\n"
    load0 = open("/proc/loadavg").read().split()[:3]
    res = measure(5 if quick else 15, quick)
    load1 = open("/proc/loadavg").read().split()[:3]
    rows = ["| work | 1 thread, s (median) | 2 threads, s (median) | speed-up: median (min - max) of the repeats | "
            "stolen by the host during the 2-thread runs | one thread's figure |", "|---|---|---|---|---|---|"]
    for name, (t1, t2, ratio, fig, unit, steal) in res.items():
        rows.append(f"| {name} | {t1:.3f} | {t2:.3f} | {np.median(ratio):.2f}x ({ratio.min():.2f} - "
                    f"{ratio.max():.2f}) | {'-' if steal != steal else f'{steal:.0f} %'} | {fig:.2f} {unit} |")
    wide = res[WIDE][2]
    lines = []
    for name, (_, _, ratio, _, _, _) in res.items():
        if name.startswith(("beach step", "pass")):
            good = ratio[wide >= 1.8]
            r = float(np.corrcoef(wide, ratio)[0, 1]) if np.std(wide) > 0 and np.std(ratio) > 0 else float("nan")
            lines.append(f"| {name} | {r:+.2f} | {good.size} of {ratio.size} | "
                         f"{(f'{np.median(good):.2f}x' if good.size else '-')} |")
    table2 = ("\n\nThe same repeats, each kind's speed-up against that of the throughput-bound arithmetic in the same "
              "repeat (the kinds run one after the other within each repeat, so both saw the host in the same "
              "state): the correlation over the repeats, and the median speed-up over the repeats in which that "
              "arithmetic scaled at least 1.8x (the host gave the second vCPU a core of its own).\n\n"
              "| work | correlation with the arithmetic's speed-up | repeats with the arithmetic >= 1.8x | "
              "speed-up in those |\n|---|---|---|---|\n" + "\n".join(lines))
    return ("## What a second thread gives on this machine (issue 27)\n\n"
            f"CPU: {cpu_name()}; load average before / after: {' '.join(load0)} / {' '.join(load1)}. "
            "The same work on 1 and on 2 threads, split in two halves, wall time; each of the "
            f"{5 if quick else 15} repeats times 1 and then 2 threads back to back, and the speed-up is the "
            "median of the repeats' ratios (`python -m benchmarks.bench_machine`): numpy's normal draws "
            "inline (registers and L1 only: one dependent chain, latency-bound), eight independent divide-and-sqrt "
            "chains (throughput-bound: were the two vCPUs SMT siblings of one core, they would share its units and "
            "scale well below 2x), the triad `a = b + s c` over 64 MB arrays, and a gather of "
            "64-byte records at random positions of a 640 MB array; and, for comparison, the beach step (the fast path "
            "and the yardstick, `benchmarks.bench_beach`), the model's pair step alone on the step's pairs read from "
            "contiguous memory (the pairing pass's arithmetic without its shuffle, gathers and writes), and the fast "
            "path's step pass by pass: each pass repeated alone on the same data, and each pass timed within whole steps (it then reads what the pass before it wrote, on whichever core wrote it). \"Stolen\": the share of both CPUs' time that the "
            "hypervisor gave to others while the 2-thread runs ran (the `steal` ticks of /proc/stat, 10 ms "
            "resolution): a vCPU that the host takes away is a thread that does not run.\n\n" + "\n".join(rows)
            + table2 + "\n")


if __name__ == "__main__":
    print(run(quick="--quick" in sys.argv))
