"""How much work one step may do, so that every run stays interruptible.

The driver checks a stop request (SIGINT, SIGTERM, ``Beach.request_stop``)
between steps, and Python signal handlers run only between calls of the
compiled kernels: a kernel call that runs for minutes ignores both signals.
So no kernel call may run long:

* work the scene fixes before it runs (the sand field's sub-steps, set by
  ``sand.diffusivity``, ``sand.drift_speed``, ``time.dt``, the cell width and
  a forcing's largest intensity) is bounded at validation by
  :data:`STEP_CELL_UPDATES` (``Sand.check_bounds``: exit 2 naming the key, the
  sub-steps it needs and the largest value allowed);
* work that depends on the state (abrasion: the sub-steps a pair needs grow
  as ``abrasion.max_rel_change`` shrinks and as pebbles get small, up to
  ``abrasion.max_substeps`` per pair) is done in kernel calls of at most
  :data:`CHUNK_PAIR_SUBSTEPS` sub-steps per random stream; between calls the
  process asks :meth:`beachsim.beach.engine.process.Context.stop_requested`
  and, once the step has run for :data:`LONG_STEP_SECONDS`, abandons it with
  :class:`StepInterrupted` when asked to stop (a step of normal length
  finishes, so the driver stops after it and writes a checkpoint there).
"""
from __future__ import annotations

#: most cell updates (cells x sub-steps) the sand field may take in one step. A step of a shipped scene
#: costs 1e4-1e7 pebble updates (0.01-1 s at 10^6 pebbles); a sand cell update costs 0.5-0.8 ns (measured,
#: one core), so this budget is at most about a second per step, and a stop request is honoured within it.
#: The shipped sand scene needs 90 per step (3 sub-steps of 30 cells). Beyond the budget the explicit
#: scheme's sub-step is so short against the step that the field relaxes to its stationary profile within
#: one step many times over: a larger cell (domain.n_cells) or a shorter time.dt is the better scene.
STEP_CELL_UPDATES = 10 ** 9

#: most pair sub-steps per random stream in one call of the abrasion kernel (measured 20-60 ns each with
#: friction: 5-15 ms per call, so the checks between calls cost nothing measurable and a stop request is
#: seen within a few tens of milliseconds; one pair may exceed it by at most ``abrasion.max_substeps``
#: <= 1e7 sub-steps, under a second)
CHUNK_PAIR_SUBSTEPS = 2 ** 18


#: wall seconds after which a step that is asked to stop is abandoned rather than finished: a step of the
#: shipped scenes takes at most about 2 s at 10^7 pebbles on this project's machine (docs/performance.md),
#: so a stop during a normal step still ends with a checkpoint at the step, and one during a runaway step
#: (millions of sub-steps per pair) is honoured within this many seconds
LONG_STEP_SECONDS = 5.0


#: most steps a run may have: beyond 2**53 float64 no longer counts steps exactly (``k dt`` repeats)
MAX_STEPS = 2 ** 53


class StepInterrupted(KeyboardInterrupt):
    """A stop request arrived inside a long step: the step is abandoned (its partial work is not recorded).

    A ``KeyboardInterrupt``, so the driver and the command line treat it as an abort: the output keeps
    the output times completed before the step (``run_status = "interrupted"``), and no checkpoint is
    taken of the half-done step.
    """
