"""The fast path: one beach step with the second transport half-step fused into the pairing pass.

Chosen by the scene key ``step_path`` (``"auto"``, the default: whenever :func:`fast_path_blocker`
finds nothing against it; ``"general"``: never; ``"fused"``: always, or a ConfigError naming what
stands in the way). The general path runs the scene's processes one after the other
(:class:`beachsim.beach.engine.driver.Driver`). The fast path runs the same step, ``T(dt/2) A(dt)
T(dt/2)`` (Strang) or ``T(dt) A(dt)`` (Lie), with the same kernels' equations:

1. the transport half-step of every pebble (the transport process's own step; on a 2D beach the walk
   across and then along the shore, :class:`beachsim.beach.processes.fused_walk.WalkAcrossAndAlong`);
2. the records by cell (the abrasion process's first pass);
3. :func:`beachsim.beach.processes.fused_kernels.pair_abrade_walk`: each cell shuffled, each pair
   abraded and (Strang) walked by the second half-step, written once.

On a 2D Strang beach the second half-step's longshore walk (after the walk across, the general path's
order) is *deferred* into the next step's first pass (:meth:`FusedStep.settle`), so it costs no pass
over the state of its own. Walking along inside the pairing pass instead (tried in session 7) made the
pairing kernel take twice as long to compile (84 s against 42 s here), which every first run of a 1D
scene paid; a pass of its own after the pairing pass (session 7's step) cost 4-9 % more per 2D step
(``benchmarks/bench_longshore.py``). The deferred half-step draws from the pairing streams, pebble slice by
slice, so taking it in a pass of its own gives the same numbers bit for bit: the driver settles the state
before anything reads it (:attr:`beachsim.beach.engine.driver.Driver.state`: outputs, snapshots, hooks that
read the state, checkpoints, the end of a run), and a run's output depends neither on that nor on the
output interval.

Every draw comes from the scene's own generators, so checkpoints and resume are unchanged. The second
half-step's increments are drawn from the pairing streams (across the shore in pairing order, along it in
pebble order): each seed's output differs from the general path's, with the same distribution
(``tests/beach/test_fast_path.py``, ``tests/beach/test_longshore.py``; ``docs/performance.md``).

It applies only to the shipped processes in their plain form (``transport``, ``abrasion``, ``friction``,
and ``longshore_transport`` on a 2D beach); anything else (a user's process, a process of another kind,
lithologies, a time forcing, an absorbing seaward edge, twin abraders) keeps the general path, which
handles every case.
"""
from __future__ import annotations

import time

import numpy as np

from beachsim.beach.engine.budget import CHUNK_PAIR_SUBSTEPS
from beachsim.beach.engine.process import N_STREAMS
from beachsim.beach.engine.state import PebbleState
from beachsim.beach.processes.abrasion import Abrasion
from beachsim.beach.processes.friction import Friction
from beachsim.beach.processes.fused_kernels import pair_abrade_walk
from beachsim.beach.processes.fused_walk import WalkAcrossAndAlong
from beachsim.beach.processes.longshore import LongshoreTransport, book_exports, longshore_walk_step
from beachsim.beach.processes.transport import Transport

#: values of the scene key ``step_path``
STEP_PATHS = ("auto", "general", "fused")
#: the processes the fused step runs, by name and exact class (a subclass is a user's process)
FUSED_PROCESSES = {"transport": Transport, "abrasion": Abrasion, "friction": Friction,
                   "longshore_transport": LongshoreTransport}


def fast_path_blocker(cfg: dict, processes: dict, clock=None) -> str | None:
    """Why the scene cannot take the fast path (None: it can).

    Parameters
    ----------
    cfg : dict
        Validated scene.
    processes : dict
        The scene's process instances by name, linked (the abrasion's inputs set).
    clock : object, optional
        The scene's time forcing (the driver's ``clock``).
    """
    names = set(processes)
    if not {"transport", "abrasion"} <= names:
        return f"the fast path fuses transport and abrasion; the scene runs {sorted(names)}"
    for name, p in processes.items():
        want = FUSED_PROCESSES.get(name)
        if want is None:
            return f"process {name!r} is not one the fast path fuses ({sorted(FUSED_PROCESSES)})"
        if type(p) is not want:
            return f"process {name!r} is {type(p).__module__}.{type(p).__qualname__}, not the shipped {want.__name__}"
    if clock is not None:
        return "a time forcing scales the processes' steps"
    tr, ab = processes["transport"], processes["abrasion"]
    if not tr.reflect_offshore:
        return "the seaward edge is absorbing"
    if ab.inputs["erodibility"] is not None or ab.inputs["absolute_wear"] is not None:
        return "lithologies scale the pair rates"
    if ab.lone:
        return "abrasion.lone_abrader = 'twin'"
    ls = processes.get("longshore_transport")
    if ls is not None and not (tr.ctx.stream_states("transport").shape == ls.ctx.stream_states("longshore").shape
                               == ab.ctx.stream_states("pairing").shape):
        return "the longshore walk's streams are not laid out as the transport walk's and the pairing's"
    return None


class FusedStep:
    """One step of the fast path over the transport and abrasion processes of a scene (module docstring).

    Parameters
    ----------
    transport, abrasion : Transport, Abrasion
        The scene's (linked) processes; the step uses their parameters, scratch and statistics, so their
        ``attrs`` and the checkpoint's process numbers are those of the general path.
    strang : bool
        Strang splitting (else Lie).
    longshore : LongshoreTransport, optional
        A 2D beach's (linked) longshore process: each transport half-step walks across and then along the
        shore, as the general path's transport operator does (the first in one pass; with Strang splitting
        the second's longshore walk deferred into the next step's first pass, :meth:`settle`); its export
        totals are booked as the process's own.
    """

    def __init__(self, transport: Transport, abrasion: Abrasion, strang: bool,
                 longshore: LongshoreTransport | None = None):
        self.tr, self.ab, self.strang, self.ls = transport, abrasion, strang, longshore
        self.first = transport if longshore is None else WalkAcrossAndAlong(transport, longshore)
        self.defers = longshore is not None and strang
        self._pending = None  # (t, dt) of the deferred longshore half-step not yet taken
        self._b_counts = np.zeros((N_STREAMS, 2), dtype=np.int64)
        self._b_volumes = np.zeros((N_STREAMS, 2))

    def step(self, state: PebbleState, t: float, dt: float) -> None:
        """Advance ``state`` from ``t`` by one step ``dt`` (on a 2D Strang beach its last longshore half-step
        deferred: :meth:`settle`)."""
        if self.defers:
            self.first.step(state, t, 0.5 * dt, before=self._before())
        else:
            self.first.step(state, t, 0.5 * dt if self.strang else dt)
        self.ab.bucket(state)
        self.pairing(state, t, dt)
        self.ab.book(state, t)
        if self.defers:
            self._pending = (t + 0.5 * dt, 0.5 * dt)

    def _before(self):
        """The deferred half-step's arguments for the next first pass (None: nothing deferred), taken."""
        if self._pending is None:
            return None
        t, dt = self._pending
        self._pending = None
        self._b_counts[:] = 0
        self._b_volumes[:] = 0.0
        w, c = self.ls.climate(t, dt)
        return (self.ab.ctx.stream_states("pairing"), w, c, dt, self._b_counts, self._b_volumes)

    @property
    def pending(self) -> bool:
        """Whether a longshore half-step is deferred (the state is not yet the end of the last step)."""
        return self._pending is not None

    def settle(self, state: PebbleState) -> None:
        """Take the deferred longshore half-step, if any: ``state`` is then the end of the last step.

        On a 2D beach a Strang step ends with a longshore half-step. The fast path defers it into the next
        step's first pass (the walk across and along the shore), where it costs no pass over the state of
        its own. Its draws come from the pairing streams, pebble slice by slice as in every longshore walk,
        so taking it here in a pass of its own gives the same numbers bit for bit: the driver settles the
        state before anything reads it (outputs, snapshots, hooks, checkpoints, the end of a run), and the
        output does not depend on how often that is.
        """
        b = self._before()
        if b is None:
            return
        ls, c = self.ls, self.ls.ctx
        o0, o1 = ls.open_ends
        streams, w, coefs, dt, counts, volumes = b
        longshore_walk_step(state.F, state.status, state.cell, state.hot_row("y"), state.n, streams, w, coefs,
                            ls.params["diffusivity"], dt, c.longshore_length, c.n_y, c.length, c.n_x, o0, o1,
                            counts, volumes, ls.noise)
        book_exports(state, counts, volumes)

    def pairing(self, state: PebbleState, t: float, dt: float) -> None:
        """The step's third pass, over the records of :meth:`Abrasion.bucket`: each cell shuffled, its pairs
        abraded and (Strang) walked by the second half-step (:func:`pair_abrade_walk`); totals not booked."""
        tr, ab = self.tr, self.ab
        law, nu_s, nu_r = ab.inputs["friction"]
        p = ab.params
        cursor, acc = ab.cursor()
        streams = ab.ctx.stream_states("pairing")
        ln_memo, u3_memo = tr.memo(state)
        began = time.monotonic()
        while True:
            pair_abrade_walk(ab._records, ab._idx, ab.start, ab.ctx.n_cells, streams, state.F, state.slot,
                             state.status, state.cell, ab.box_time(t, dt), nu_s, nu_r, law, ab.scheme,
                             p["max_rel_change"], p["max_substeps"], ab.sand_threshold, ab.track_tau,
                             state.cells["sand_volume"], ab.stats, self.strang, tr.law, tr.p, tr.params["diffusivity"],
                             0.5 * dt, tr.ctx.length, ln_memo, u3_memo, tr.noise, cursor, acc, CHUNK_PAIR_SUBSTEPS)
            if ab.done():
                break
            ab.check_stop(t, began)
