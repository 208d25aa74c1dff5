"""Member runners that stay on their workers: batches of short members without the scheduler (issue 27).

A calibration sends a few dozen batches of 2-12 members of 10-30 ms each.
Through dask tasks, each batch pays the scheduler: on this project's 2-core
machine a round of two trivial tasks takes 13-18 ms, and each task about 5 ms
of the client's CPU, taken from the cores the members run on. A dask
*actor* on each worker (:class:`MemberRunner`) takes a batch's share of
members by a direct call from the client to that worker: 2.0-4.5 ms for the
same round (``bench_calibration``), no scheduler work. :func:`runner_pool` opens one per worker for the
length of a ``with`` block; :func:`beachsim.ensemble.evaluate` uses it when
given as ``runners=``.

What a member computes does not depend on where it runs, so the results are
the ones the tasks give, bit for bit. What the actors lose is dask's retries:
a call that fails (its worker lost) is run again as ordinary tasks, and the
pool is not used again (:attr:`RunnerPool.broken`).
"""
from __future__ import annotations

import contextlib
import logging

from beachsim.ensemble.member import MemberResult, MemberTask, run_members

logger = logging.getLogger(__name__)


class MemberRunner:
    """The actor on one worker: runs the members it is handed, one after the other (:func:`run_members`)."""

    def run(self, tasks: list[MemberTask], kw: dict) -> list[MemberResult]:
        """:func:`run_members` ``(tasks, **kw)`` on this worker."""
        return run_members(tasks, **kw)


class RunnerPool:
    """One :class:`MemberRunner` per worker of a client (:func:`runner_pool`).

    Attributes
    ----------
    actors : list
        The runners' handles (``distributed.Actor``), one per worker at the time the pool opened.
    broken : bool
        A call failed (a worker lost): :func:`beachsim.ensemble.evaluate` then sends ordinary tasks.
    """

    def __init__(self, actors: list):
        self.actors = list(actors)
        self.broken = False

    def __len__(self) -> int:
        return len(self.actors)

    def call(self, groups: list[list[MemberTask]], kw: dict) -> list:
        """Start group ``k`` on runner ``k % len(self)``; returns the calls' futures (``.result()``)."""
        return [self.actors[k % len(self.actors)].run(g, kw) for k, g in enumerate(groups)]


@contextlib.contextmanager
def runner_pool(client):
    """A :class:`RunnerPool` on ``client``'s workers for the duration of a ``with`` block.

    Parameters
    ----------
    client : distributed.Client
        Where the runners live: one actor on each worker it has when the block starts.

    Yields
    ------
    RunnerPool
        Pass it to :func:`beachsim.ensemble.evaluate` as ``runners=``. Its actors are released when the
        block ends.
    """
    workers = sorted(client.scheduler_info()["workers"])
    futures = [client.submit(MemberRunner, actor=True, workers=[w], allow_other_workers=False, pure=False)
               for w in workers]
    try:
        with client.as_current():  # a handle talks through the client current when it is made: this one
            pool = RunnerPool([f.result() for f in futures])
        logger.debug("member runners on %d worker(s)", len(pool))
        yield pool
    finally:
        client.cancel(futures)
