"""The walk across and along the shore in one pass: ``transport`` and ``longshore_transport`` fused, same numbers.

On a 2D beach the transport operator runs the cross-shore walk
(:func:`beachsim.beach.processes.transport.random_walk_step`) and then the longshore walk
(:func:`beachsim.beach.processes.longshore.longshore_walk_step`), each a pass over every pebble's
64-byte record. When the two run one right after the other (nothing steps between them and no time
forcing scales them), :func:`walk_across_and_along` moves each pebble across and then along the
shore while its record is in cache. Measured (``benchmarks/bench_longshore.py``): that saves 1 to
2.5 ns per pebble-step at 10^6 pebbles, one state pass; what remains is the longshore walk's own
arithmetic (``bench_longshore``'s "The least a 2D step adds", session 8, at 10^6 on one thread: the walk's
loop 8.8 ns, of it a normal increment 3.2 ns, a two-point one 1.2, the drift 1.9, the flat cell 1.3, the
walls 0.6), the reason a 2D step costs more than the 1D one. The fast path's first pass also takes the
previous Strang step's deferred longshore half-step here (``before``), in the same pass.

The output is the general path's bit for bit: both kernels serve the ``s``-th slice of the
pebbles from stream ``s`` of their own role, so a pebble takes its cross-shore draws from the
transport stream and its longshore draws from the longshore stream in the same order as in two
passes, through the same per-pebble functions (:func:`~beachsim.beach.processes.transport.walked_x`,
:func:`~beachsim.beach.processes.longshore.walked_y`); the longshore step of a pebble reads only
its own new ``x``. :func:`fuse_walks` makes the substitution; ``tests/beach/test_fused_walk.py``
checks the identity.
"""
from __future__ import annotations

import math

import numba
from numba import prange

from beachsim.beach.engine.inline_draws import stream_state
from beachsim.beach.engine.state import ACTIVE, X, PebbleState, cell_index
from beachsim.beach.processes.longshore import LongshoreTransport, book_exit, book_exports, drift_of, flat_cell, \
    walked_y_at
from beachsim.beach.processes.transport import Transport, walked_x


@numba.njit(parallel=True, cache=True)
def walk_across_and_along(F, status, cell, n, t_streams, law, p, D, dt, length, reflect_offshore, ln_memo, u3_memo,
                          yr, l_streams, weights, coefs, D_y, ly, n_x, n_y, open_start, open_end, count_out,
                          volume_out, noise, noise_y, before, b_streams, b_weights, b_coefs, b_dt, b_count_out,
                          b_volume_out, b_same):
    """One step of every active pebble across (``x``) and then along (``y``) the shore.

    The arguments are those of :func:`beachsim.beach.processes.transport.random_walk_step` (``t_streams``
    its streams, ``D`` its diffusivity) followed by those of
    :func:`beachsim.beach.processes.longshore.longshore_walk_step` (``l_streams``, ``D_y``); ``dt`` is both
    steps', ``noise`` and ``noise_y`` the two walks' unit increments (0 normal, 1 two-point). Both stream
    sets must have the same length. Sets ``x``, ``y``, the flat cell, and ``EXPORTED`` with the per-stream
    counts of the longshore ends exactly as the two kernels one after the other.

    ``before`` (the fast path's deferred longshore half-step, :class:`beachsim.beach.fast_path.FusedStep`):
    first a longshore step by ``b_dt`` with the streams ``b_streams`` and the climate ``b_weights``,
    ``b_coefs``, its exports counted in ``b_count_out``, ``b_volume_out``: the same numbers as that
    :func:`~beachsim.beach.processes.longshore.longshore_walk_step` as a pass of its own before this one
    (a pebble it exports is not walked further and keeps its cell, as there). Else the ``b_`` arguments
    are not read. ``b_same``: its climate is this step's (the same arrays), so each pebble's drift is computed
    once for both (the same number).
    """
    n_streams = t_streams.shape[0]
    sig = math.sqrt(2.0 * D * dt)
    sig_y = math.sqrt(2.0 * D_y * dt)
    sig_b = math.sqrt(2.0 * D_y * b_dt)
    n_flat = n_x * n_y
    inv_flat = n_flat / length  # the cross-shore kernel's cell of a pebble that then leaves along the shore
    inv_dx = n_x / length
    inv_dy = n_y / ly
    for s in prange(n_streams):
        gt = stream_state(t_streams, s)
        gl = stream_state(l_streams, s)
        gb = stream_state(b_streams, s)
        for i in range(s * n // n_streams, (s + 1) * n // n_streams):
            if status[i] != ACTIVE:
                continue
            v = drift_of(F, i, weights, coefs)
            if before:
                vb = v if b_same else drift_of(F, i, b_weights, b_coefs)
                y, end = walked_y_at(F, i, yr, gb, vb, D_y, b_dt, sig_b, ly, open_start, open_end, noise_y)
                F[yr, i] = y
                if end >= 0:
                    book_exit(F, i, status, s, end, b_count_out, b_volume_out)
                    continue
            x = walked_x(F, i, gt, law, p, D, dt, sig, length, reflect_offshore, ln_memo, u3_memo, noise)
            F[X, i] = x
            y, end = walked_y_at(F, i, yr, gl, v, D_y, dt, sig_y, ly, open_start, open_end, noise_y)
            F[yr, i] = y
            if end >= 0:
                book_exit(F, i, status, s, end, count_out, volume_out)
                cell[i] = cell_index(x, inv_flat, n_flat)
            else:
                cell[i] = flat_cell(x, y, inv_dx, n_x, inv_dy, n_y)


class WalkAcrossAndAlong:
    """The transport operator's ``transport`` and ``longshore_transport`` steps as one (module docstring).

    It stands in the driver's list of transport-operator steps in their place; the two processes keep
    their parameters, scratch, totals and checkpointed numbers.
    """

    operator = "transport"
    clock = None  # fused only without a time forcing (fuse_walks)

    def __init__(self, transport: Transport, longshore: LongshoreTransport):
        self.tr, self.ls = transport, longshore
        self.name = f"{transport.name}+{longshore.name}"

    def step(self, state: PebbleState, t: float, dt: float, before=None) -> None:
        """One step by ``dt`` from ``t``; ``before``: a longshore half-step to take first in the same pass,
        ``(streams, weights, coefs, dt, counts, volumes)`` (:func:`walk_across_and_along`), booked first."""
        tr, ls = self.tr, self.ls
        ls.begin_step(state, t, dt)
        ln_memo, u3_memo = tr.memo(state)
        o0, o1 = ls.open_ends
        c = ls.ctx
        l_streams = c.stream_states("longshore")
        # without a step before, its arguments are this step's (not read; the same types: one compilation)
        b = before or (l_streams, ls.weights, ls.coefs, dt, ls._counts, ls._volumes)
        walk_across_and_along(state.F, state.status, state.cell, state.n, tr.ctx.stream_states("transport"), tr.law,
                              tr.p, tr.params["diffusivity"], dt, tr.ctx.length, tr.reflect_offshore, ln_memo,
                              u3_memo, state.hot_row("y"), l_streams, ls.weights, ls.coefs,
                              ls.params["diffusivity"], c.longshore_length, c.n_x, c.n_y, o0, o1, ls._counts,
                              ls._volumes, tr.noise, ls.noise, before is not None, *b,
                              b[1] is ls.weights and b[2] is ls.coefs)
        if before is not None:
            book_exports(state, before[4], before[5])
        ls.end_step(state)


def fuse_walks(ops: list, clock=None) -> list:
    """``ops`` (the transport operator's steps in order) with an adjacent shipped ``transport`` and
    ``longshore_transport`` pair replaced by one :class:`WalkAcrossAndAlong` (unchanged otherwise).

    Not fused: a time forcing (``clock``, it may scale or skip one of the two), a subclass (a user's
    process), or anything stepping between the two.
    """
    if clock is not None:
        return list(ops)
    out = list(ops)
    for k in range(len(out) - 1):
        a, b = out[k], out[k + 1]
        if type(a) is Transport and type(b) is LongshoreTransport and \
                a.ctx.stream_states("transport").shape == b.ctx.stream_states("longshore").shape:
            out[k:k + 2] = [WalkAcrossAndAlong(a, b)]
            break
    return out
