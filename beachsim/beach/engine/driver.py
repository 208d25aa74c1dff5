"""The time loop: operator splitting of transport and abrasion, output times, stop requests.

One step of length ``dt`` from ``t``:

* Lie: ``T(dt)`` then ``A(dt)``;
* Strang: ``T(dt/2)``, ``A(dt)``, ``T(dt/2)``;

where ``T`` runs the scene's transport-operator processes in the order their
``after`` declarations give (:func:`beachsim.beach.engine.process.step_order`;
for the shipped ones supply, transport, export), and ``A`` the
abrasion-operator processes (pairing and pairwise abrasion, with friction if
the scene has it). An absent operator is skipped. Output records are written at ``t = 0``, every
``time.output_every`` steps and at the last step; per-pebble snapshots at the
first step at or after each requested time.

The driver checks a stop request between steps (a callable returning True,
or an object with ``is_set()`` such as ``threading.Event``, or
:meth:`Driver.request_stop`); the run then ends with ``run_status =
"interrupted"``, the output holding every completed output time. A process
whose step may run long (abrasion) also asks between its kernel calls
(``Context.stop_requested``) and abandons the step
(:class:`beachsim.beach.engine.budget.StepInterrupted`, an abort: no checkpoint
of the half-done step). An output record holding NaN or infinity where its
variable may not (``can_be_nan``) ends the run with an error naming the
variable and the time (:meth:`beachsim.beach.engine.diagnostics.Diagnostics.record`):
the partial file records ``run_status = "failed: ..."``. Physics
never writes files: the driver hands plain-array records to a writer.

Hooks
-----
Objects passed as ``hooks`` are called at three points, each method
optional: ``before_step(driver, k, t)`` and ``after_step(driver, k, t)``
around step ``k`` (1-based; ``t`` its start and end time), and
``at_output(driver, k, t, record)`` after each output record is written
(``k = 0`` at t = 0). ``driver.n_steps``, ``driver.state`` and
``driver.steps_done`` are there to read; a hook observes, it does not
change the state. The command line's progress bar is such a hook.
``driver.state`` is the state at the end of the last step: on a 2D beach the
fast path defers part of a step into the next one, and reading
``driver.state`` takes that part first (the same numbers either way), so a
hook that does not need the pebbles at every step should read it only
when it does (the progress bar counts them only when it redraws).
"""
from __future__ import annotations

import datetime
import math
import sys

import numba

from beachsim.beach.engine.process import step_order
from beachsim.beach.engine.state import PebbleState, compact

HOOK_POINTS = ("before_step", "after_step", "at_output")


def _stop_requested(stop) -> bool:
    if stop is None:
        return False
    if hasattr(stop, "is_set"):
        return bool(stop.is_set())
    return bool(stop())


class ProcessExitError(RuntimeError):
    """A process's step raised SystemExit (``sys.exit``): the run fails naming the process and its file."""


def _source_of(p) -> str:
    """The file that defines a process's class (its module's name when there is no file)."""
    mod = sys.modules.get(type(p).__module__)
    return str(getattr(mod, "__file__", None) or type(p).__module__)


class Driver:
    """Owns the time loop of one run.

    Parameters
    ----------
    cfg : dict
        Validated scene.
    processes : dict
        Process instances by name (those of the scene only).
    state : PebbleState
    diagnostics : beachsim.beach.engine.diagnostics.Diagnostics
    writer : MemoryWriter or NetCDFWriter
    hooks : iterable, optional
        Objects with any of the methods of :data:`HOOK_POINTS` (module docstring).
    clock : object with ``dt(clock, t, dt)``, optional
        The scene's time forcing (``Process.forced_clock``): each process that
        declares a ``clock`` steps by ``clock.dt(p.clock, t, dt)`` and not at
        all when that is 0 (a calm sea state moves and abrades nothing).
    fused : object with ``step(state, t, dt)``, optional
        Runs a whole step in place of the processes one after the other
        (:class:`beachsim.beach.fast_path.FusedStep`, the scene's ``step_path``).
    fuse : callable, optional
        ``fuse(ops, clock)`` returns the transport operator's steps (objects with ``name``, ``clock`` and
        ``step``) to run in place of its processes in step order ``ops``: steps that do the work of
        several processes at once with the same numbers
        (:func:`beachsim.beach.processes.fused_walk.fuse_walks`).
    """

    def __init__(self, cfg, processes, state: PebbleState, diagnostics, writer, hooks=(), clock=None, fused=None,
                 fuse=None):
        self.cfg = cfg
        self.processes = processes
        self._state = state
        self.diagnostics = diagnostics
        self.writer = writer
        self.transport_ops = step_order([p for p in processes.values() if p.operator == "transport"])
        if fuse is not None:
            self.transport_ops = fuse(self.transport_ops, clock)
        self.abrasion_ops = step_order([p for p in processes.values() if p.operator == "abrasion"])
        self.clock = clock
        self.fused = fused
        hooks = list(hooks)
        for h in hooks:
            if not any(callable(getattr(h, m, None)) for m in HOOK_POINTS):
                raise TypeError(f"a hook needs at least one of the methods {HOOK_POINTS}; got {h!r}")
        self._hooks = {m: [getattr(h, m) for h in hooks if callable(getattr(h, m, None))] for m in HOOK_POINTS}
        tm = cfg["time"]
        self.dt = tm["dt"]
        self.n_steps = self.steps_of(cfg)
        self.every = tm["output_every"]
        self.strang = tm["splitting"] == "strang"
        self.snap_times = sorted(cfg["output"]["snapshot_times"])
        self._stop_flag = False
        self.steps_done = 0
        self.next_snap = 0  # snapshot times done (a checkpoint records it)

    @property
    def state(self) -> PebbleState:
        """The pebbles at the end of the last step: what outputs, hooks and checkpoints read (:meth:`settle`)."""
        self.settle()
        return self._state

    def settle(self) -> None:
        """Finish the last step where the fast path deferred part of it (its
        :meth:`~beachsim.beach.fast_path.FusedStep.settle`: the same numbers as taking it at once)."""
        if self.fused is not None:
            self.fused.settle(self._state)

    @staticmethod
    def records_through(step: int, every: int, n_steps: int) -> int:
        """Output records a run has written once step ``step`` is done (0: the t = 0 record only).

        Records are written at step 0, every ``every`` steps and at the last
        step ``n_steps``; the one rule that a resumed run's copy of the earlier
        records and the driver's own writes both follow, so a resumed file holds
        exactly the records of a run without interruption.
        """
        return 1 + step // every + (1 if step == n_steps and step % every else 0)

    @staticmethod
    def steps_of(cfg) -> int:
        """Steps of a validated scene: ``t_end / dt`` rounded up."""
        tm = cfg["time"]
        return max(1, int(math.ceil(tm["t_end"] / tm["dt"] - 1e-9)))

    def request_stop(self) -> None:
        """Ask the loop to stop after the current step (safe from a signal handler)."""
        self._stop_flag = True

    def _step(self, ops, t, dt):
        for p in ops:
            if self.clock is not None and p.clock is not None:
                dt_p = self.clock.dt(p.clock, t, dt)  # the one place a forced step is computed
                if dt_p == 0.0:
                    continue  # calm: the process neither changes the state nor draws random numbers
            else:
                dt_p = dt
            try:
                p.step(self._state, t, dt_p)
            except SystemExit as e:
                # sys.exit in a (user's) step would end the program with its code as if all were well, the
                # output left partial: it is a failure of that process, run_status "failed: ..."
                raise ProcessExitError(f"process {p.name!r} ({_source_of(p)}) called sys.exit({e.code!r}) in its "
                                       f"step at t = {t!r}; a process must not end the program") from None

    def _transport(self, t, dt):
        self._step(self.transport_ops, t, dt)

    def _abrasion(self, t, dt):
        self._step(self.abrasion_ops, t, dt)

    def _output(self, k):
        t = k * self.dt
        if not self.abrasion_ops:  # no abrasion step drops pebbles that left: compact here
            self.state.n = compact(self.state.F, self.state.slot, self.state.status, self.state.cell, self.state.n)
        record = self.diagnostics.record(self.state, t)  # refuses a NaN where the output may hold none
        self.writer.write(t, record)
        for h in self._hooks["at_output"]:
            h(self, k, t, record)

    def _snapshots(self, k, next_snap):
        """Write one snapshot if a requested time falls in ``((k-1) dt, k dt]`` (or is 0 at k = 0)."""
        t = k * self.dt
        due = next_snap
        while due < len(self.snap_times) and self.snap_times[due] <= t + 1e-9 * self.dt:
            due += 1
        if due > next_snap:
            self.writer.write_snapshot(t, self.diagnostics.snapshot(self.state))
        return due

    def run(self, stop=None, *, start: int = 0, next_snap: int = 0, checkpoint=None) -> str:
        """Run to ``t_end`` or a stop request; returns ``"completed"`` or ``"interrupted"``.

        Parameters
        ----------
        stop : callable or object with ``is_set()``, optional
            Polled between steps (module docstring).
        start, next_snap : int
            Resume after step ``start`` (the state already holds it, the
            writer the :meth:`records_through` ``start`` records) with
            ``next_snap`` snapshot times done; 0 with an empty writer is a
            fresh run (the t = 0 record is written).
        checkpoint : beachsim.beach.engine.checkpoint.Checkpointer, optional
            Called after every step (``after_step(driver, k, output)``) and
            when the loop ends (``at_end(driver, status)``, before the writer
            is closed).
        """
        old = numba.get_num_threads(), numba.get_parallel_chunksize()
        numba.set_num_threads(self.cfg["threads"])  # checked against the pool by Beach
        # hand out the random streams one at a time: cells of a graded beach differ a lot in size,
        # and each stream's work is fixed, so the schedule cannot change the result
        numba.set_parallel_chunksize(1)
        status = "interrupted"
        started = datetime.datetime.now(datetime.timezone.utc)
        # a process whose step may run long asks between its kernel calls (beachsim.beach.engine.budget)
        contexts = {id(c): c for c in (getattr(p, "ctx", None) for p in self.processes.values()) if c is not None}
        for c in contexts.values():
            c.stop_poll = lambda: self._stop_flag or _stop_requested(stop)
        self.steps_done = start
        try:
            held, due = self.writer.n_time, self.records_through(start, self.every, self.n_steps)
            if held == 0 and start == 0:  # a fresh run (a resume stopped at step 0 holds its t = 0 record)
                self._output(0)
            elif held != due:
                raise RuntimeError(f"the writer holds {held} output records; after step {start} a run holds {due}")
            next_snap = self._snapshots(0, next_snap)  # at most once: a resumed run has done its snapshot at 0
            self.next_snap = next_snap
            dt = self.dt
            for k in range(start + 1, self.n_steps + 1):
                if self._stop_flag or _stop_requested(stop):
                    break
                t0 = (k - 1) * dt
                for h in self._hooks["before_step"]:
                    h(self, k, t0)
                if self.fused is not None:
                    self.fused.step(self._state, t0, dt)  # not self.state: that would settle it
                elif self.strang:
                    self._transport(t0, 0.5 * dt)
                    self._abrasion(t0, dt)
                    self._transport(t0 + 0.5 * dt, 0.5 * dt)
                else:
                    self._transport(t0, dt)
                    self._abrasion(t0, dt)
                self.steps_done = k
                for h in self._hooks["after_step"]:
                    h(self, k, k * dt)
                output = k % self.every == 0 or k == self.n_steps
                if output:
                    self._output(k)
                next_snap = self.next_snap = self._snapshots(k, next_snap)
                if checkpoint is not None:
                    checkpoint.after_step(self, k, output)
            else:
                status = "completed"
            self.settle()  # the state a Beach hands its user
            if checkpoint is not None:
                checkpoint.at_end(self, status)
        except KeyboardInterrupt:
            status = "interrupted"
            raise
        except Exception as err:
            status = f"failed: {err}"
            raise
        finally:
            for c in contexts.values():
                c.stop_poll = None
            numba.set_num_threads(old[0])
            numba.set_parallel_chunksize(old[1])
            elapsed = (datetime.datetime.now(datetime.timezone.utc) - started).total_seconds()
            attrs = {"steps_done": self.steps_done, "t_reached": self.steps_done * self.dt,
                     "wall_seconds": elapsed}
            for p in self.processes.values():
                attrs.update(p.attrs())
            try:
                self.writer.close(status, attrs)
            except OSError:  # e.g. a full disk: the error that stopped the run is the one to report
                if status in ("completed", "interrupted"):
                    raise
        return status

