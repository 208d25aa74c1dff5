"""The fused pairing pass of the fast path: shuffle, gather, abrade a pair and walk both pebbles, in one pass.

The general path (:mod:`beachsim.beach.processes.abrasion_kernels` then
:func:`beachsim.beach.processes.transport.random_walk_step`) writes each cell's pebbles into the state
in pairing order, abrades the pairs from there, and the second transport half-step then reads the
whole state again. Here a pair's two records are read once (prefetched a few pairs ahead), abraded by
the same pair step (:func:`beachsim.box.unified.pair_step_substepped`), moved by the same half-step of
the drift law and the walk (:func:`beachsim.beach.processes.transport.drift_velocity_ln`,
:func:`~beachsim.beach.processes.transport.reflect`) and written to the state once: the state is
streamed once per step less, and nothing is re-read from memory between the two.

What changes against the general path is only *which* random numbers a draw takes: the second
half-step's increment of a pebble comes from its cell block's pairing stream (after that block's shuffle
uniforms, in pairing order) instead of from its position block's transport stream. Each stream's work
is fixed, so the output does not depend on the thread count; it is statistically the same Markov
chain (``tests/beach/test_fast_path.py``, ``docs/performance.md``). On a 2D beach this pass walks across the
shore only (its cells are then the cross-shore kernel's); the longshore half-step follows in the next
step's first pass (:meth:`beachsim.beach.fast_path.FusedStep.settle`).
:mod:`beachsim.beach.fast_path`
decides when this kernel is used (the shipped transport and abrasion only).
"""
from __future__ import annotations

import math

import numba
import numpy as np
from numba import prange

from beachsim.beach.engine.inline_draws import stream_state
from beachsim.beach.engine.prefetch import PREFETCH_DISTANCE, prefetch
from beachsim.beach.engine.state import ACTIVE, SAND, TAU, U1, U2, U3, X, cell_index, pebble_volume
from beachsim.beach.processes.abrasion_kernels import ST_FAIL, ST_PAIRS, ST_SAND, ST_SUB, shuffle_cell
from beachsim.beach.processes.transport import drift_velocity_ln, ln_length, reflect, walked
from beachsim.box.shape_time import shape_time_increment
from beachsim.box.unified import STEP_TOO_LARGE, VANISHED, pair_step_substepped


@numba.njit(inline="always")
def _walked(x, u1, u2, u3, g, walk, law, p, dt, sig, length, ln_memo, u3_memo, k, noise):
    """``x`` after the half-step of the drift law and the walk (the transport kernel's update), its log memo at ``k``."""
    if not walk:
        return x
    lnl = ln_length(u3)
    ln_memo[k] = lnl  # the next step's first half-step reads position k with this size: no log there
    u3_memo[k] = u3
    x = walked(x, drift_velocity_ln(law, p, x, u1, u2, u3, lnl), dt, sig, g, noise)
    return reflect(x, length, True)


@numba.njit(parallel=True, cache=True)
def pair_abrade_walk(R, idx, start, n_cells, streams, F, slot, status, cell, h, nu_s, nu_r, law, scheme, max_rel,
                     max_sub, sand, track_tau, sand_volume, stats, walk, tlaw, tp, D, dt_walk, length, ln_memo,
                     u3_memo, noise, cursor, acc, quota, ahead=PREFETCH_DISTANCE):
    """One fused pass over the cells: each cell shuffled, its pairs abraded and walked, written once.

    Stream ``s`` of ``streams`` serves the ``s``-th block of cells. Per cell ``c`` (records
    ``R[start[c]:start[c+1]]`` of :func:`beachsim.beach.processes.abrasion_kernels.records_by_cell`):

    1. Fisher-Yates on the record positions (one uniform draw per pebble, as the general path);
    2. for each pair ``(k, k+1)`` of that order: its records are read (the records ``ahead`` pebbles further
       are asked for), the pair is advanced by ``h`` of box time, its volume loss and any
       pebble ground to sand go to the cell's sand, shape time grows (``track_tau``), and with ``walk``
       each pebble still active takes the transport half-step ``dt_walk`` (one unit increment); the two are
       written to the state's columns ``k, k+1``;
    3. an odd one out is copied and walked.

    A call does at most about ``quota`` pair sub-steps per stream (plus one pair's) and leaves each
    stream's place in ``cursor`` (``(n_streams, 2)``: its cell and next pair, -1 before the cell's
    shuffle; :func:`beachsim.beach.processes.abrasion_kernels.start_cursor`) and the sand of its current
    cell in ``acc``, so that the caller can look for a stop request between calls. The split changes no
    number.

    Parameters
    ----------
    R, idx, start, n_cells, streams, F, slot, status, cell, h, nu_s, nu_r, law, scheme, max_rel, max_sub, sand,
    track_tau, sand_volume, stats
        As :func:`beachsim.beach.processes.abrasion_kernels.pair_and_abrade` (``streams``: the pairing streams).
    walk : bool
        Take the transport half-step after the pair step (Strang splitting's second half).
    tlaw, tp, D, dt_walk, length
        Drift law code and parameters (:func:`beachsim.beach.processes.transport.law_parameters`),
        diffusivity (m^2 per time unit), half-step (time units) and domain length (m).
    ln_memo, u3_memo : (capacity,) float64
        The transport process's remembered logs of sizes by position (written for the next step).
    noise : int
        The walk's unit increment (:data:`beachsim.beach.engine.inline_draws.NOISES`: 0 normal, 1 two-point).
    cursor, acc, quota
        As :func:`beachsim.beach.processes.abrasion_kernels.pair_and_abrade`.
    """
    n_streams = streams.shape[0]
    nf = F.shape[0]
    width = R.shape[1]
    sig = math.sqrt(2.0 * D * dt_walk)
    inv_dx = n_cells / length
    for s in prange(n_streams):
        g = stream_state(streams, s)
        c_end = (s + 1) * n_cells // n_streams
        used = 0
        while cursor[s, 0] < c_end and used < quota:
            c = cursor[s, 0]
            a, e = start[c], start[c + 1]
            k = cursor[s, 1]
            if k < 0:  # the cell's first call: shuffle, then its pairs from the first
                # in a loop of its own: a cell's idx outgrows the L2 cache at 10^7 pebbles, and run inside the
                # pair loop each random read of it stalled the pairs
                shuffle_cell(idx, a, e, g)
                for i in range(a, min(a + ahead, e)):
                    prefetch(R, idx[i] * width)
                stats[c, :] = 0
                acc[s] = 0.0
                k = a
            made = 0.0
            n_sand = n_fail = n_sub = n_pairs = 0
            while k < e - 1 and used + n_sub < quota:
                if k + ahead + 1 < e:  # a large cell's records are out of cache: ask ahead
                    prefetch(R, idx[k + ahead] * width)
                    prefetch(R, idx[k + ahead + 1] * width)
                i, j = idx[k], idx[k + 1]
                a1, a2, a3 = R[i, U1], R[i, U2], R[i, U3]
                b1, b2, b3 = R[j, U1], R[j, U2], R[j, U3]
                w = pair_step_substepped(a1, a2, a3, b1, b2, b3, h, nu_s, nu_r, law, scheme, max_rel, max_sub, sand,
                                         1.0, 1.0)
                va = pebble_volume(w[0], w[1], w[2])
                vb = pebble_volume(w[3], w[4], w[5])
                made += pebble_volume(a1, a2, a3) + pebble_volume(b1, b2, b3) - va - vb
                n_sub += w[6]
                n_pairs += 1
                sa = sb = ACTIVE
                if w[7] == STEP_TOO_LARGE:
                    n_fail += 1
                elif w[7] == VANISHED:
                    if w[0] < sand:
                        sa = SAND
                        made += va
                        n_sand += 1
                    if w[3] < sand:
                        sb = SAND
                        made += vb
                        n_sand += 1
                ta, tb = R[i, TAU], R[j, TAU]
                if track_tau:
                    ta += shape_time_increment(h, a3, w[2])
                    tb += shape_time_increment(h, b3, w[5])
                xa, xb = R[i, X], R[j, X]
                if sa == ACTIVE:
                    xa = _walked(xa, w[0], w[1], w[2], g, walk, tlaw, tp, dt_walk, sig, length, ln_memo, u3_memo, k,
                                 noise)
                if sb == ACTIVE:
                    xb = _walked(xb, w[3], w[4], w[5], g, walk, tlaw, tp, dt_walk, sig, length, ln_memo, u3_memo,
                                 k + 1, noise)
                F[X, k], F[U1, k], F[U2, k], F[U3, k], F[TAU, k] = xa, w[0], w[1], w[2], ta
                F[X, k + 1], F[U1, k + 1], F[U2, k + 1], F[U3, k + 1], F[TAU, k + 1] = xb, w[3], w[4], w[5], tb
                for r in range(TAU + 1, nf):  # hot rows a scene may add after the engine's
                    F[r, k], F[r, k + 1] = R[i, r], R[j, r]
                slot[k], slot[k + 1] = np.int32(R[i, nf]), np.int32(R[j, nf])
                status[k], status[k + 1] = sa, sb
                # a pebble not walked stays in cell c (the general path's cell[a:e] = c; on a 1D beach the same
                # number as cell_index of its x, on a 2D one the flat cell, which the longshore step keeps)
                cell[k] = cell_index(xa, inv_dx, n_cells) if walk and sa == ACTIVE else c
                cell[k + 1] = cell_index(xb, inv_dx, n_cells) if walk and sb == ACTIVE else c
                k += 2
            acc[s] += made
            stats[c, ST_SAND] += n_sand
            stats[c, ST_FAIL] += n_fail
            stats[c, ST_SUB] += n_sub
            stats[c, ST_PAIRS] += n_pairs
            used += n_sub
            if k < e - 1:  # the quota is spent inside the cell: the next call goes on from pair k
                cursor[s, 1] = k
                break
            if (e - a) % 2 == 1:  # the odd one out: copied, then walked
                k = e - 1
                i = idx[k]
                for r in range(nf):
                    F[r, k] = R[i, r]
                x = _walked(R[i, X], R[i, U1], R[i, U2], R[i, U3], g, walk, tlaw, tp, dt_walk, sig, length, ln_memo,
                            u3_memo, k, noise)
                F[X, k] = x
                slot[k] = np.int32(R[i, nf])
                status[k] = ACTIVE
                cell[k] = cell_index(x, inv_dx, n_cells) if walk else c
            sand_volume[c] += acc[s]
            cursor[s, 0] = c + 1
            cursor[s, 1] = -1
