"""Members that differ only by their seed are validated once, and may be validated on their worker (issue 27: the
calibration client's time)."""
from __future__ import annotations

import numpy as np
import pytest

from beachsim import ensemble
from beachsim.ensemble.member import MemberTask, member_config
from beachsim.ensemble.member import with_seed as _with_seed
from beachsim.scenes import ScenarioError, load_scene

#: a small, quick member of the shipped scene (no snapshot past its end)
SMALL_RUN = ["initial.count=300", "domain.n_cells=6", "time.t_end=0.1", "output.snapshot_times=[]"]


@pytest.mark.parametrize("name, overrides", [("combined", ["transport.restoring_rate=3.0"]), ("chesil_year", []),
                                             ("chesil_longshore", ["initial.count=100"])])
def test_a_validated_scene_with_another_seed_is_that_seeds_validated_scene(name, overrides):
    first = load_scene(name, overrides, seed=3)
    for seed in (0, 7, 2**63 - 1):
        assert _with_seed(first, seed) == load_scene(name, overrides, seed=seed).config
    assert _with_seed(None, 7) is None


@pytest.mark.parametrize("seed", [-1, 2**63])
def test_an_invalid_seed_of_a_later_member_is_refused_as_before(seed):
    first = load_scene("combined", ["initial.count=50"], seed=3)
    assert _with_seed(first, seed) is None  # the caller then validates the member in full
    with pytest.raises(ScenarioError, match="seed"):  # before any member runs: no client is needed
        ensemble.evaluate("combined", [(["initial.count=50"], 3), (["initial.count=50"], seed)], client=object())


@pytest.mark.parametrize("name, overrides", [
    ("combined", ["transport.restoring_rate=3.0"]),
    ("chesil_longshore", ["initial.count=100", "transport.restoring_rate=2.5"])])
def test_a_member_validated_on_its_worker_has_the_drivers_configuration(name, overrides):
    """``member_config`` of a task carrying the scene and its overrides (``evaluate(validate="workers")``) is
    ``load_scene(scene, overrides, seed=seed).config``, with and without the worker's cache of validated
    scenes (members of a candidate differ by the seed only); a task without overrides runs its config as is."""
    base = load_scene(name).config
    cache: dict = {}
    for seed in (0, 7, 2**63 - 1, 7):
        task = MemberTask(case=0, member=0, config={**base, "seed": seed}, overrides=tuple(overrides))
        want = load_scene(base, overrides, seed=seed).config
        assert member_config(task, {}) == want
        assert member_config(task, {}, cache) == want
    assert len(cache) == 1
    other = MemberTask(case=0, member=0, config={**base, "seed": 7}, overrides=("transport.restoring_rate=1.5",))
    assert member_config(other, {}, cache)["transport"]["restoring_rate"] == 1.5 and len(cache) == 2
    plain = MemberTask(case=0, member=0, config=want)
    assert member_config(plain, {}, cache) is want


def test_an_invalid_member_validated_on_its_worker_fails_alone_with_the_drivers_message():
    """A member whose override is invalid fails on its worker with the ``ScenarioError`` the driver would have
    raised (``run_member`` returns it as a failed member; the others run)."""
    from beachsim.ensemble.member import run_member

    base = load_scene("combined", ["initial.count=50", "time.t_end=0.05", "output.snapshot_times=[]"]).config
    bad = MemberTask(case=0, member=1, config={**base, "seed": 4}, overrides=("transport.restoring_rate=-1.0",))
    with pytest.raises(ScenarioError) as want:
        load_scene(base, ["transport.restoring_rate=-1.0"], seed=4)
    r = run_member(bad, reduce=lambda ds: 0.0)
    assert r.status == "failed" and r.seed == 4
    assert r.message == f"ScenarioError: {' '.join(str(want.value).split())}"


def test_validation_on_the_workers_gives_the_same_members_bit_for_bit(dask_client):
    """``evaluate(validate="workers")`` returns what ``validate="client"`` returns, bit for bit, member by member
    (a member invalid on its worker failed with its message, the first of a batch too, while the client still
    refuses a bad seed before anything runs); it takes the scene as a mapping only, and ``validate`` is
    checked."""
    base = load_scene("combined", SMALL_RUN).config
    members = [(["transport.restoring_rate=2.0"], 5), (["transport.restoring_rate=2.0"], 6),
               (["transport.restoring_rate=3.5"], 5), (["transport.restoring_rate=-1.0"], 6),
               (["transport.restoring_rate=3.5"], 6)]
    reduce = _last_mean
    want = ensemble.evaluate(base, [m for m in members if "-1.0" not in m[0][0]], client=dask_client, reduce=reduce)
    got = ensemble.evaluate(base, members, client=dask_client, reduce=reduce, members_per_task="auto",
                            validate="workers")
    assert [r.status for r in got] == ["completed", "completed", "completed", "failed", "completed"]
    assert "ScenarioError" in got[3].message and "transport.restoring_rate" in got[3].message
    for a, b in zip([r for r in got if r.ok], want):
        assert (a.seed, a.member >= b.member) == (b.seed, True) and np.array_equal(a.value, b.value, equal_nan=True)
    first_bad = ensemble.evaluate(base, members[3:], client=dask_client, reduce=reduce, validate="workers")
    assert [r.status for r in first_bad] == ["failed", "completed"] and first_bad[0].message == got[3].message
    assert np.array_equal(first_bad[1].value, got[4].value, equal_nan=True)
    with pytest.raises(ScenarioError, match="seed"):
        ensemble.evaluate(base, [members[0], (members[0][0], -1)], client=object(), validate="workers")
    with pytest.raises(ValueError, match="validate='workers' needs the scene as a mapping"):
        ensemble.evaluate("combined", members[:1], client=dask_client, validate="workers")
    with pytest.raises(ValueError, match="validate: 'driver' is not allowed; allowed: 'client', 'workers'"):
        ensemble.evaluate(base, members[:1], client=dask_client, validate="driver")


def _last_mean(ds):
    return ds.mean_length.isel(time=-1).values


def test_member_runners_give_the_tasks_results_bit_for_bit(dask_client):
    """``evaluate(runners=)`` (one actor per worker, no scheduler between batches) returns what dask tasks
    return, bit for bit and in order, over several batches of one pool; a failed member fails alone."""
    from beachsim.ensemble.runners import runner_pool

    base = load_scene("combined", SMALL_RUN).config
    members = [([f"transport.restoring_rate={k}"], s) for k in (2.0, 3.5, -1.0) for s in (5, 6)]
    want = ensemble.evaluate(base, members[:4], client=dask_client, reduce=_last_mean, members_per_task="auto",
                             validate="workers")
    with runner_pool(dask_client) as pool:
        assert len(pool) == len(dask_client.scheduler_info()["workers"]) and not pool.broken
        calls, call = [], pool.call
        pool.call = lambda groups, kw: calls.append([len(g) for g in groups]) or call(groups, kw)
        for _ in range(2):
            got = ensemble.evaluate(base, members, client=dask_client, reduce=_last_mean, members_per_task="auto",
                                    validate="workers", runners=pool)
            assert [r.status for r in got] == ["completed"] * 4 + ["failed"] * 2
            for a, b in zip(got, want):
                assert (a.member, a.seed) == (b.member, b.seed) and np.array_equal(a.value, b.value, equal_nan=True)
        assert not pool.broken
        assert calls == [[3, 3], [3, 3]]  # each batch went to the runners, one group per worker


class _LostCall:
    def result(self):
        raise RuntimeError("the worker holding the actor was lost")


class _LostRunner:
    def run(self, tasks, kw):
        return _LostCall()


def test_a_failed_runner_call_runs_its_members_as_tasks_and_breaks_the_pool(dask_client):
    """A runner call that fails (its worker lost) is not a failed member: its members run again as dask tasks
    (with the scheduler's retries), the results are the tasks' own, and the pool is marked broken, so later
    batches go to the scheduler."""
    from beachsim.ensemble.runners import RunnerPool

    members = [(SMALL_RUN, 5), (SMALL_RUN, 6), (SMALL_RUN, 7)]
    want = ensemble.evaluate("combined", members, client=dask_client, reduce=_last_mean)
    pool = RunnerPool([_LostRunner(), _LostRunner()])
    seen = []
    got = ensemble.evaluate("combined", members, client=dask_client, reduce=_last_mean, members_per_task="auto",
                            runners=pool, progress=lambda d, t: seen.append(d))
    assert pool.broken and [r.status for r in got] == ["completed"] * 3
    assert all(np.array_equal(a.value, b.value, equal_nan=True) for a, b in zip(got, want))
    assert seen[0] == 0 and seen[-1] == 3

