"""The memory floor of the fast path's step: its loads and stores without its arithmetic (issue 27).

At 10^7 pebbles the fast path's Strang step of ``combined`` streams the state three times (the first
transport half-step, the records by cell, the pairing pass with the second half-step), and the two-point
walk increments of session 7 showed that draws are not what it waits on there. This benchmark times a
*skeleton* of the step that makes the same memory accesses, on the same state, with the arithmetic taken
out, beside the real step (the two interleaved in each repeat):

1. :func:`walk_skeleton`: per active pebble the status, its 64-byte record (``x``, ``u1``, ``u2``, ``u3``), the
   remembered log and size read, ``x`` written back unchanged and the cell written (the transport kernel's
   accesses, :func:`beachsim.beach.processes.transport.random_walk_step`, without the drift, the draw and the
   reflection);
2. the records by cell: the model's own pass (:meth:`beachsim.beach.processes.abrasion.Abrasion.bucket`), which
   is data movement only;
3. :func:`pairing_skeleton`: per cell the Fisher-Yates shuffle of the positions (the model's
   ``shuffle_cell``, one uniform draw per pebble, from generators of its own), the records gathered in that
   order with the same prefetch, and per pebble the record, slot, status, cell and remembered log and size
   written in pairing order (the accesses of
   :func:`beachsim.beach.processes.fused_kernels.pair_abrade_walk`, without the pair steps and the walk).

The skeleton runs on a state of its own (the same scene and seed), which it leaves a valid one (the pebbles
reordered within their cells, nothing else changed; its remembered logs go to arrays of its own). What it costs is
the least time a step of this design can take on this machine, whatever its arithmetic; the real step's time
over it is what the arithmetic adds where it does not overlap the memory traffic.

Run: ``python -m benchmarks.bench_memory_floor [--quick]``.
"""
from __future__ import annotations

import statistics
import sys
import time
from pathlib import Path

import numba
import numpy as np
from numba import prange

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from beachsim.beach.engine.inline_draws import addresses, stream_state  # noqa: E402
from beachsim.beach.engine.prefetch import PREFETCH_DISTANCE, prefetch  # noqa: E402
from beachsim.beach.engine.process import N_STREAMS  # noqa: E402
from beachsim.beach.engine.state import ACTIVE, U1, U2, U3, X, cell_index  # noqa: E402
from beachsim.beach.engine import huge_pages  # noqa: E402
from beachsim.beach.processes.abrasion_kernels import records_by_cell, shuffle_cell  # noqa: E402


@numba.njit(parallel=True, cache=True)
def walk_skeleton(F, status, cell, n, n_streams, ln_memo, u3_memo, inv_dx, n_cells):
    """The first half-step's loads and stores (module docstring, 1.); ``x`` is written back unchanged."""
    for s in prange(n_streams):
        for i in range(s * n // n_streams, (s + 1) * n // n_streams):
            if status[i] != ACTIVE:
                continue
            u3 = F[U3, i]
            lnl = ln_memo[i] if u3_memo[i] == u3 else 0.0
            x = F[X, i]
            touched = F[U1, i] + F[U2, i] + lnl  # the loads the drift law makes, kept alive
            F[X, i] = x if touched == touched else 0.0
            cell[i] = cell_index(x, inv_dx, n_cells)


@numba.njit(parallel=True, cache=True)
def pairing_skeleton(R, idx, start, n_cells, streams, F, slot, status, cell, ln_out, u3_out, ahead=PREFETCH_DISTANCE):
    """The pairing pass's loads and stores (module docstring, 3.): stream ``s`` serves the ``s``-th block of cells."""
    n_streams = streams.shape[0]
    nf = F.shape[0]
    width = R.shape[1]
    for s in prange(n_streams):
        g = stream_state(streams, s)
        for c in range(s * n_cells // n_streams, (s + 1) * n_cells // n_streams):
            a, e = start[c], start[c + 1]
            shuffle_cell(idx, a, e, g)
            for k in range(a, min(a + ahead, e)):
                prefetch(R, idx[k] * width)
            for k in range(a, e):
                if k + ahead < e:
                    prefetch(R, idx[k + ahead] * width)
                i = idx[k]
                for r in range(nf):
                    F[r, k] = R[i, r]
                slot[k] = np.int32(R[i, nf])
                status[k] = ACTIVE
                cell[k] = c
                ln_out[k] = R[i, U3]
                u3_out[k] = R[i, U3]


class Skeleton:
    """The step's skeleton (module docstring) over the state and processes of a fast-path step."""

    def __init__(self, fused, state):
        self.fs, self.state = fused, state
        self.gens = tuple(np.random.default_rng(1000 + s) for s in range(N_STREAMS))
        self.addrs = addresses(self.gens)  # the skeleton's own streams: the model's are left alone
        cap = state.capacity
        self.ln_out, self.u3_out = np.zeros(cap), np.zeros(cap)

    def passes(self):
        """The three passes' wall times (s)."""
        st, tr, ab = self.state, self.fs.tr, self.fs.ab
        ln_memo, u3_memo = tr.memo(st)
        ctx = tr.ctx
        c = time.perf_counter
        t0 = c()
        walk_skeleton(st.F, st.status, st.cell, st.n, N_STREAMS, ln_memo, u3_memo, ctx.n_cells / ctx.length, ctx.n_cells)
        t1 = c()
        ab.bucket(st)
        t2 = c()
        pairing_skeleton(ab._records, ab._idx, ab.start, ab.ctx.n_cells, self.addrs, st.F, st.slot, st.status,
                         st.cell, self.ln_out, self.u3_out)
        return t1 - t0, t2 - t1, c() - t2


class SinglePrecisionSkeleton(Skeleton):
    """The same skeleton over float32 copies of the state and records: 32-byte records instead of 64.

    What a single-precision layout (issue 27: "single precision where the accuracy tables show it is
    harmless") would save at best in memory traffic, whatever its arithmetic: the same three passes, the
    same kernels compiled for float32 (the records by cell are the model's counting sort, on these arrays).
    """

    def __init__(self, fused, state):
        self.fs = fused
        self.gens = tuple(np.random.default_rng(1000 + s) for s in range(N_STREAMS))  # the float64 skeleton's seeds
        self.addrs = addresses(self.gens)
        cap, rows = state.capacity, state.F.shape[0]
        width = self.fs.ab._records.shape[1] if self.fs.ab._records is not None else 8
        self.F = huge_pages.zeros((cap, 8), dtype=np.float32).T[:rows]
        self.F[:, :state.n] = state.F[:, :state.n]
        self.R = huge_pages.zeros((cap, max(8, width)), dtype=np.float32)
        self.slot, self.status, self.cell = state.slot.copy(), state.status.copy(), state.cell.copy()
        self.idx = np.zeros(cap, dtype=np.int32)
        self.start = np.zeros(self.fs.ab.ctx.n_cells + 1, dtype=np.int64)
        self.counts = np.zeros_like(self.fs.ab._counts)
        self.ln_memo, self.u3_memo = np.zeros(cap, np.float32), np.zeros(cap, np.float32)
        self.ln_out, self.u3_out = np.zeros(cap, np.float32), np.zeros(cap, np.float32)
        self.n = state.n

    def passes(self):
        ctx, nc = self.fs.tr.ctx, self.fs.ab.ctx.n_cells
        c = time.perf_counter
        t0 = c()
        walk_skeleton(self.F, self.status, self.cell, self.n, N_STREAMS, self.ln_memo, self.u3_memo,
                      np.float32(ctx.n_cells / ctx.length), ctx.n_cells)
        t1 = c()
        self.n = records_by_cell(self.F, self.slot, self.status, self.cell, self.n, nc, self.start, self.counts,
                                 self.R)
        t2 = c()
        pairing_skeleton(self.R, self.idx, self.start, nc, self.addrs, self.F, self.slot, self.status, self.cell,
                         self.ln_out, self.u3_out)
        return t1 - t0, t2 - t1, c() - t2


def step_passes(fused, state, dt):
    """The real step's three passes' wall times (s): :meth:`beachsim.beach.fast_path.FusedStep.step` pass by pass."""
    c = time.perf_counter
    t0 = c()
    fused.first.step(state, 0.0, 0.5 * dt)
    t1 = c()
    fused.ab.bucket(state)
    t2 = c()
    fused.pairing(state, 0.0, dt)
    fused.ab.book(state, 0.0)
    return t1 - t0, t2 - t1, c() - t2


PASSES = ("first half-step", "records by cell", "pairing pass")


def measure(n: int, repeat: int) -> dict:
    """Medians of the skeleton's and the real step's ns per pebble-step on 1 and 2 threads (wall), interleaved,
    in all and pass by pass: {threads: {"skeleton": ns, "step": ns, "ratio": median ratio, "passes": {pass:
    (skeleton ns, step ns)}}}."""
    from beachsim.beach.fast_path import FusedStep
    from benchmarks.bench_beach import _built, _combined

    cfg = _combined(n)
    cfg["abrasion"] = dict(cfg["abrasion"], scheme="euler")
    _, procs, state = _built(cfg)
    fused = FusedStep(procs["transport"], procs["abrasion"], True)
    # the skeleton on a state of its own (the same scene and seed): on the step's state it would leave the
    # remembered logs belonging to other pebbles, and the step would pay a log per pebble it does not pay in a run
    _, sk_procs, sk_state = _built(cfg)
    sk = Skeleton(FusedStep(sk_procs["transport"], sk_procs["abrasion"], True), sk_state)
    _, s32_procs, s32_state = _built(cfg)
    s32_fused = FusedStep(s32_procs["transport"], s32_procs["abrasion"], True)
    s32_fused.ab.bucket(s32_state)  # its records' width
    sk32 = SinglePrecisionSkeleton(s32_fused, s32_state)
    del s32_state  # the float32 copies are all it reads
    dt = cfg["time"]["dt"]
    old = numba.get_num_threads(), numba.get_parallel_chunksize()
    numba.set_parallel_chunksize(1)
    out = {}
    try:
        for th in (1, 2):
            numba.set_num_threads(th)
            step_passes(fused, state, dt)  # warm-up: compilation, the first touch of every buffer
            sk.passes()
            sk32.passes()
            times = {"skeleton": [], "step": [], "single": []}
            for _ in range(repeat):
                times["skeleton"].append(np.array(sk.passes()) / n * 1e9)
                times["step"].append(np.array(step_passes(fused, state, dt)) / n * 1e9)
                times["single"].append(np.array(sk32.passes()) / n * 1e9)
            tot = {k: [float(v.sum()) for v in vs] for k, vs in times.items()}
            out[th] = {k: statistics.median(v) for k, v in tot.items()}
            out[th]["ratio"] = statistics.median(b / a for a, b in zip(tot["skeleton"], tot["step"]))
            out[th]["passes"] = {p: (float(np.median([v[j] for v in times["skeleton"]])),
                                     float(np.median([v[j] for v in times["step"]])),
                                     float(np.median([v[j] for v in times["single"]]))) for j, p in enumerate(PASSES)}
    finally:
        numba.set_num_threads(old[0])
        numba.set_parallel_chunksize(old[1])
    return out


def run(quick: bool = False) -> str:
    from benchmarks.run_all import cpu_name

    sizes = (10**5,) if quick else (10**6, 10**7)
    repeats = {10**5: 7, 10**6: 15, 10**7: 7}
    load0 = open("/proc/loadavg").read().split()[:3]
    rows = ["| N | threads | skeleton ns per pebble-step | step ns per pebble-step | step / skeleton (median of "
            "the repeats) | skeleton, 1000 steps at this N | single-precision skeleton ns | the step with it, "
            "1000 steps |", "|---|---|---|---|---|---|---|---|"]
    passes = ["| N | threads | pass | skeleton ns per pebble | step ns per pebble | step - skeleton | "
              "single-precision skeleton ns |", "|---|---|---|---|---|---|---|"]
    for n in sizes:
        res = measure(n, repeats[n])
        for th, r in res.items():
            with32 = r["step"] - r["skeleton"] + r["single"]
            rows.append(f"| {n:.0e} | {th} | {r['skeleton']:.1f} | {r['step']:.1f} | {r['ratio']:.2f} | "
                        f"{r['skeleton'] * n * 1000 / 1e9 / 60:.1f} min | {r['single']:.1f} | "
                        f"{with32 * n * 1000 / 1e9 / 60:.1f} min |")
            for p, (a, b, c) in r["passes"].items():
                passes.append(f"| {n:.0e} | {th} | {p} | {a:.1f} | {b:.1f} | {b - a:+.1f} | {c:.1f} |")
    load1 = open("/proc/loadavg").read().split()[:3]
    return ("## The memory floor of the fast path's step (issue 27)\n\n"
            f"CPU: {cpu_name()}; load average before / after: {' '.join(load0)} / {' '.join(load1)}. "
            "`combined` with N pebbles, the fast path's Strang step (Euler) and its skeleton: the same loads and "
            "stores without the arithmetic (`benchmarks/bench_memory_floor.py`: the first half-step's record, "
            "memo and cell traffic, the model's own records by cell, and the pairing pass's shuffle, prefetched "
            "gather and writes), the two interleaved in each repeat, each on a state of its own; wall time, medians. The "
            "skeleton's time is the least a step of this design takes on this machine; the target of issue 27 "
            "(10^7 pebbles, 1000 steps in 7 min on 2 threads) is 42 ns per pebble-step. The single-precision skeleton "
            "makes the same passes over float32 copies of the state and records (32-byte records, "
            "`SinglePrecisionSkeleton`): what single precision would save at best in memory traffic. \"The step "
            "with it\" is the step with its skeleton's time replaced by that one, its arithmetic unchanged: the "
            "most a single-precision layout could give unless its arithmetic overlapped the traffic better.\n\n" + "\n".join(rows)
            + "\n\nPass by pass (medians of the same repeats; the step's first half-step is the transport "
            "process's own, its pairing pass includes the booking of the totals):\n\n" + "\n".join(passes) + "\n")


if __name__ == "__main__":
    print(run(quick="--quick" in sys.argv))
