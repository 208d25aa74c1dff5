"""Run an ensemble on a dask cluster: :func:`run` (a store, a combined dataset) and :func:`evaluate` (members in memory).

``run`` is what ``beachsim ensemble`` does; ``evaluate`` is the lower-level
call for code that drives many small batches of members (calibration): a
list of ``(overrides, seed)`` members evaluated on a client, results back in
the order given. Both run each member as an ordinary
``Beach(config).run()`` (:func:`beachsim.ensemble.member.run_member`), and
both resume: ``run`` from its store, ``evaluate`` from a directory of
finished members (``resume=``).
"""
from __future__ import annotations

import contextlib
import copy
import dataclasses
import hashlib
import json
import logging
import os
import pickle
import tempfile
import uuid
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path

import xarray as xr

from beachsim.beach.engine.cf import open_output
from beachsim.beach.schema import BASE_SCHEMA
from beachsim.beach.engine.output_files import OutputPaths, lock_target
from beachsim.config.extras import require
from beachsim.config.keys import ConfigError
from beachsim.ensemble import store as st
from beachsim.ensemble.cluster import open_client
from beachsim.ensemble.member import (MemberResult, MemberTask, checked_seed, pack_processes, run_member, run_members,
                                      with_seed)
from beachsim.ensemble.plan import Plan, plan_ensemble
from beachsim.scenes import Scene, kind_for, load_scene

logger = logging.getLogger(__name__)

#: times dask reruns a member whose task raised outside the model (e.g. the store was unreachable);
#: a member whose worker died is rescheduled by the scheduler (``distributed.scheduler.allowed-failures``)
RETRIES = 2


def run(scene, *, members: int | None = None, sweep=None, overrides: Iterable[str] = (), client=None,
        out: str | os.PathLike | None = None, scheduler: str | None = None, workers: int | None = None,
        processes: dict | None = None, hooks: Sequence = (), progress: Callable | None = None,
        log: Callable[[str], None] | None = None, resume: bool = True, dashboard: bool = False,
        overwrite: bool = False) -> xr.Dataset:
    """Run an ensemble (members x swept cases) and return the combined dataset.

    Parameters
    ----------
    scene : str, path, mapping or Scene
        The beach scene (see :func:`beachsim.ensemble.plan.plan_ensemble`).
    members : int, optional
        Members per case (default: the scene's ``ensemble.members``).
    sweep : dict or iterable of str, optional
        Swept key -> values, or ``"KEY=V1,V2"`` strings; the cases are their
        Cartesian product, all with the same member seeds.
    overrides : iterable of str
        ``KEY=VALUE`` overrides common to every member.
    client : distributed.Client, optional
        Run on this client (left open). Otherwise ``scheduler`` /
        ``DASK_SCHEDULER_ADDRESS``, or an embedded ``LocalCluster`` of
        ``workers`` processes (:func:`beachsim.ensemble.open_client`).
    out : path, optional
        ``X.zarr`` (a directory): the store, kept. ``X.nc``: a store
        ``X.nc.part.zarr`` converted to netCDF at the end and removed.
        None: a temporary store, loaded into memory and removed. The store
        must be on a file system every worker can write. Links, devices and
        an existing file that is not an ensemble output are refused
        (:func:`beachsim.ensemble.store.check_out`).
    processes : dict, optional
        User process classes (name -> class), importable on the workers.
    hooks : sequence
        Driver hooks given to every member's ``Beach.run`` (picklable; they observe).
    progress : callable, optional
        ``progress(done, total)`` after each finished member.
    log : callable, optional
        Receives one-line messages (dashboard address, resume counts).
    resume : bool
        An existing store of the same ensemble is resumed: only its pending
        members run (default). False: an existing ``out`` is an error.
    dashboard : bool
        Start the embedded cluster's dashboard (on 127.0.0.1) and ``log`` its
        address; default none (:func:`beachsim.ensemble.open_client`).
    overwrite : bool
        Replace an existing ``X.nc`` that is not an ensemble output (when the
        ensemble completes).

    Returns
    -------
    xarray.Dataset
        Dimensions ``case``, ``member`` and the single run's; see
        :mod:`beachsim.ensemble.store`. Lazy (``open_zarr``) for a ``.zarr``
        output, in memory otherwise. ``attrs["members_failed"]`` counts failures.

    Raises
    ------
    ScenarioError
        Invalid scene, override, sweep or member count (nothing runs).
    beachsim.ensemble.store.StoreMismatch
        ``out`` exists and holds another ensemble (or ``resume`` is False).
    beachsim.beach.OutputPathError
        ``out`` (or its work store) is a link or not a regular file
        (directory), or an existing file that is not an ensemble output.
    """
    plan = plan_ensemble(scene, members=members, sweep=sweep, overrides=overrides, processes=processes)
    say = log or (lambda s: None)
    tmp = paths = None
    if out is None:
        tmp = tempfile.mkdtemp(prefix="beachsim_ensemble_")
        target = None
        path = Path(tmp) / "ensemble.zarr"
    else:
        target = Path(os.path.abspath(out))  # not resolved: a link is refused, not followed
        paths = st.check_out(target, overwrite=overwrite)
        path = st.work_store(target)
    # one writer per target (its lock beside it), as for a single run: a second ensemble to it exits at once
    with lock_target(OutputPaths(target)) if target is not None else contextlib.nullcontext():
        existed = path.exists()
        if existed:
            if not resume:
                raise st.StoreMismatch(f"{path}: exists; remove it, choose another --out, or resume it")
            status = st.check_resumable(path, plan)
            done = int((status != st.PENDING).sum())
            say(f"resuming {path}: {done} of {status.size} members already finished, running {status.size - done}")
        try:
            with open_client(scheduler, workers, client=client, dashboard=dashboard, log=say) as c:
                if not existed:  # only once there is a cluster: a scheduler that does not answer leaves no store
                    path.parent.mkdir(parents=True, exist_ok=True)
                    st.create(path, plan)
                    status = st.status(path)
                times = st.output_times(plan.configs[0])
                todo = [(i, k) for i in range(len(plan.cases)) for k in range(plan.members)
                        if status[i, k] == st.PENDING]
                packed = (pack_processes(dict(processes if processes is not None else plan.scene.processes)),
                          pack_processes(tuple(hooks)))
                tasks = [_task(plan, i, k, *packed) for i, k in todo]
                total = plan.members * len(plan.cases)
                _submit_and_wait(c, tasks, total, total - len(todo), progress, store=str(path), times=times)
            counts = st.finish(path)
            if paths is not None:
                if counts["pending"] == 0:
                    st.to_netcdf(path, paths)
                    st.remove(path)
                    ds = open_output(target, load=True)  # model time and string labels, as the store
                else:
                    ds = st.open_store(path).load()
            elif target is None:
                ds = st.open_store(path).load()
            else:
                ds = st.open_store(path)
        finally:
            if tmp is not None:
                st.remove(tmp)
    return ds


def _task(plan: Plan, case: int, member: int, processes: bytes, hooks: bytes) -> MemberTask:
    return MemberTask(case=case, member=member, config=plan.member_config(case, member), source=plan.source,
                      processes=processes, hooks=hooks)


def task_groups(n: int, workers: int, per_task: int | str = 1) -> list[range]:
    """Consecutive groups of the ``n`` members, each run as one dask task (:func:`_submit_and_wait`).

    ``per_task = 1``: one member per task (an ensemble: members of seconds or more, each reported, kept and
    retried on its own). ``"auto"`` (calibration: batches of short members): one task per worker, the
    members shared out in consecutive groups whose sizes differ by one at most (never more tasks than
    members). Each task costs the scheduler about 5 ms of the client's CPU on this project's 2-core
    machine, taken from the cores the members run on; a calibration's members take 10-30 ms. The
    grouping changes where a member runs, not its result.
    """
    if per_task != "auto":
        return [range(a, min(a + per_task, n)) for a in range(0, n, per_task)]
    tasks = min(n, max(1, workers))
    bounds = [round(k * n / tasks) for k in range(tasks + 1)] if tasks else [0]
    return [range(a, b) for a, b in zip(bounds[:-1], bounds[1:])]


def _submit_and_wait(client, tasks, total, done, progress, on_result=None, per_task: int | str = 1,
                     runners=None, **kw) -> list[MemberResult]:
    """Submit member tasks, report progress as they finish, and return results in the order of ``tasks``.

    ``on_result(n, result)`` is called on the driver as task ``n`` finishes; ``per_task`` groups members
    into dask tasks (:func:`task_groups`). With ``runners`` (a :class:`beachsim.ensemble.runners.RunnerPool`
    that is not broken) the groups go to its actors, one per worker, instead of the scheduler; a call that
    fails marks the pool broken and its members run again as tasks.
    """
    require("ensemble", "distributed", what="an ensemble's members on dask")
    from distributed import as_completed

    if progress is not None:
        progress(done, total)
    results: list[MemberResult | None] = [None] * len(tasks)

    def got(g, rs):
        nonlocal done
        for n, r in zip(g, rs):
            results[n] = r
            if on_result is not None:
                on_result(n, r)
            done += 1
            if progress is not None:
                progress(done, total)

    if runners is not None and not runners.broken and len(runners):
        groups = task_groups(len(tasks), len(runners), per_task)
        calls = runners.call([[tasks[n] for n in g] for g in groups], kw)
        again = []
        for g, call in zip(groups, calls):  # in order: the members are short and the groups alike
            try:
                got(g, call.result())
            except Exception as e:  # noqa: BLE001 - its worker lost: the scheduler's retries take over
                logger.warning("member runner failed (%s: %s); its members run as dask tasks", type(e).__name__, e)
                runners.broken = True
                again.extend(g)
        if not again:
            return results  # type: ignore[return-value]
        redo = _submit_and_wait(client, [tasks[n] for n in again], total, done, None, per_task=per_task, **kw)
        got(again, redo)
        return results  # type: ignore[return-value]
    batch = uuid.uuid4().hex[:12]  # unique keys: dask must not reuse another batch's result
    workers = sum(client.nthreads().values()) if per_task == "auto" else 1
    groups = task_groups(len(tasks), workers, per_task)
    futures = []
    for g in groups:
        t = tasks[g.start]
        key = f"beachsim-member-{batch}-{t.case}-{t.member}"
        if len(g) == 1:
            futures.append(client.submit(run_member, t, key=key, retries=RETRIES, pure=False, **kw))
        else:
            futures.append(client.submit(run_members, [tasks[n] for n in g], key=f"{key}-x{len(g)}", retries=RETRIES,
                                         pure=False, **kw))
    index = {f.key: k for k, f in enumerate(futures)}
    logger.debug("submitted %d member(s) in %d task(s) (batch %s)", len(tasks), len(futures), batch)
    try:
        for fut in as_completed(futures):
            g = groups[index[fut.key]]
            try:
                rs = fut.result()
                rs = [rs] if len(g) == 1 else rs
            except Exception as e:  # noqa: BLE001 - e.g. KilledWorker: the member crashed every worker it ran on
                rs = [_lost(tasks[n], e, kw.get("store")) for n in g]
            got(g, rs)
    except BaseException:
        client.cancel(futures)
        raise
    return results  # type: ignore[return-value]


def _lost(task: MemberTask, err: BaseException, store: str | None) -> MemberResult:
    """A member whose task itself failed (its worker died more often than the scheduler allows): failed."""
    msg = f"{type(err).__name__}: {' '.join(str(err).split())}"
    if store is not None:
        st.write_member(store, task.case, task.member, None, status_code=st.FAILED, message=msg)
    return MemberResult(task.case, task.member, int(task.config["seed"]), "failed", msg)


def evaluate(scene, members: Sequence[tuple[Iterable[str], int]], *, client=None, scheduler: str | None = None,
             workers: int | None = None, reduce: Callable | None = None, final_pebbles: bool = False,
             processes: dict | None = None, hooks: Sequence = (), progress: Callable | None = None,
             name: str | None = None, resume: str | os.PathLike | None = None, dashboard: bool = False,
             log: Callable[[str], None] | None = None, members_per_task: int | str = 1,
             validate: str = "client", runners=None) -> list[MemberResult]:
    """Evaluate a list of members, each ``(overrides, seed)``, on a dask client.

    Every member is validated first (``load_scene(scene, overrides,
    seed=seed)``; an invalid one raises before anything runs; ``validate="workers"``
    validates each on its worker instead), then run as
    ``beachsim run SCENE --set <overrides> --seed <seed>`` would run it, but
    in memory on a worker.

    Parameters
    ----------
    scene : str, path, mapping or Scene
        The beach scene (a Scene's own overrides come first).
    members : sequence of (iterable of str, int)
        ``KEY=VALUE`` overrides and the seed of each member.
    client, scheduler, workers
        Where to run (see :func:`run`).
    reduce : callable, optional
        ``reduce(dataset) -> object``, computed on the worker; its result is
        returned as ``value`` instead of the dataset (keep what travels back
        small). It must be picklable (a module-level function, or a
        ``functools.partial`` of one).
    final_pebbles : bool
        Call ``reduce(dataset, pebbles)`` instead, with the member's final
        pebbles ``Beach.pebbles()`` (a dict of per-pebble arrays); what
        calibration's pebble samples read.
    processes, hooks, progress
        As for :func:`run`.
    name : str, optional
        The scene's name in error messages and each member's ``source``
        when ``scene`` is a mapping (default: a Scene's name, else ``"scene"``).
    resume : path, optional
        A directory (created if needed) that keeps every completed member's
        result, one pickle file per member named by a hash of what
        determines it (its configuration with the seed, the user processes,
        ``reduce`` and ``final_pebbles``). A member found there is not run
        again: its stored result is returned (bit for bit the same), and
        ``progress`` starts at the number found. Failed members are run
        again. Only resume a directory you wrote (pickles execute code when loaded).
    dashboard, log
        As for :func:`run`.
    members_per_task : int or "auto"
        Members run one after the other in one dask task (:func:`task_groups`): 1 (the default) for
        members of seconds or more; ``"auto"`` for many short ones (a calibration's batches), one task
        per worker, which saves the scheduler's cost per task (4-5 ms of the client's CPU on this
        project's 2-core machine). Results do not depend on it; a
        task lost with its worker fails all its members.
    validate : {"client", "workers"}
        Where the members are validated. ``"client"`` (the default): all of them here, before anything
        runs. ``"workers"`` (calibration: many candidates, each 3-4 ms to validate, serial on the
        client while the workers wait): here only the scene's kind and each member's seed; each member
        on its worker, with the same ``load_scene``, so the same configuration. A member invalid there
        (a bad override key or value) fails with its ``ScenarioError`` message (status ``"failed"``);
        its ``ConfigWarning``s are not shown (validate the scene first to see the scene's own). Only for
        a scene given as a mapping (the workers may not see the client's files).
    runners : RunnerPool, optional
        Member runners of ``client``'s workers (:func:`beachsim.ensemble.runners.runner_pool`): the
        members go to them by direct calls instead of dask tasks (for many short batches: a calibration).
        The same results; without dask's retries, so a failed call runs its members again as tasks.

    Returns
    -------
    list of MemberResult
        In the order of ``members``; ``status`` ``"completed"`` (``value`` the
        dataset or ``reduce``'s result) or ``"failed"`` (``message``).

    Raises
    ------
    ScenarioError
        An invalid member (override or seed); nothing runs.
    ValueError
        ``scene`` is not a beach scene, or ``final_pebbles`` without ``reduce``.
    """
    if final_pebbles and reduce is None:
        raise ValueError("final_pebbles=True: give the reduce(dataset, pebbles) that reads them")
    if validate not in ("client", "workers"):
        raise ValueError(f"validate: {validate!r} is not allowed; allowed: 'client', 'workers'")
    if validate == "workers" and not isinstance(scene, Mapping):
        raise ValueError(f"validate='workers' needs the scene as a mapping (a configuration dict); got {scene!r}")
    if members_per_task != "auto" and (isinstance(members_per_task, bool) or not isinstance(members_per_task, int)
                                       or members_per_task < 1):
        raise ValueError(f"members_per_task: {members_per_task!r} is not allowed; allowed: an integer >= 1 or "
                         "'auto'")
    base = scene.path if isinstance(scene, Scene) and scene.path is not None else \
        (dict(scene.config) if isinstance(scene, Scene) else scene)
    common = list(scene.overrides) if isinstance(scene, Scene) and scene.path is not None else []
    procs = processes if processes is not None else (scene.processes if isinstance(scene, Scene) else None)
    if name is None and isinstance(scene, Scene) and scene.path is None:
        name = scene.name
    tasks = []
    packed, packed_hooks = pack_processes(dict(procs or {})), pack_processes(tuple(hooks))
    checked: dict[tuple, Scene] = {}  # overrides -> the scene validated with them (members differ by the seed)
    # validate="workers": the scene's kind (a mapping that is no scene raises here); one that runs no
    # ensembles is validated here in full, which refuses it
    deferred = kind_for(base) if validate == "workers" else None
    deferred = deferred if deferred is not None and deferred.ensembles else None
    source = name or "scene"  # what load_scene calls a scene given as a mapping
    for n, (ovs, seed) in enumerate(members):
        if isinstance(ovs, str):
            raise ValueError(f"members[{n}]: the overrides must be a list of KEY=VALUE strings; got the string "
                             f"{ovs!r}")
        if deferred is not None:  # validated on its worker from the scene and its overrides; the seed here
            value = checked_seed(deferred, seed, source)
            if value is not None:
                tasks.append(MemberTask(case=0, member=n, config={**base, deferred.seed_key: value}, source=source,
                                        processes=packed, hooks=packed_hooks, overrides=tuple(ovs)))
                continue
        config = with_seed(checked.get(tuple(ovs)), seed)
        if config is None:  # the first member of these overrides (or a seed to be refused): the whole validation
            sc = load_scene(base, common + list(ovs), seed=int(seed), processes=procs, name=name)
            if not sc.scene_kind.ensembles:
                raise ValueError(f"{sc.path or sc.name}: evaluate runs beach scenes; this is a {sc.kind} scene")
            checked[tuple(ovs)] = sc
            config = sc.config
        sc = checked[tuple(ovs)]
        tasks.append(MemberTask(case=0, member=n, config=config, source=str(sc.path or sc.name),
                                processes=packed, hooks=packed_hooks))
    out: list[MemberResult | None] = [None] * len(tasks)
    paths = [None] * len(tasks)
    if resume is not None:
        folder = Path(resume)
        folder.mkdir(parents=True, exist_ok=True)
        salt = _fingerprint((reduce, bool(final_pebbles)))
        for n, t in enumerate(tasks):
            paths[n] = folder / f"member-{_member_key(t, salt)}.pkl"
            kept = _read_kept(paths[n])
            if kept is not None:
                out[n] = dataclasses.replace(kept, case=t.case, member=t.member)
    todo = [n for n, r in enumerate(out) if r is None]

    def keep(i, result):
        if paths[todo[i]] is not None and result.ok:
            _write_kept(paths[todo[i]], result)

    if todo:
        with open_client(scheduler, workers, client=client, dashboard=dashboard, log=log) as c:
            got = _submit_and_wait(c, [tasks[n] for n in todo], len(tasks), len(tasks) - len(todo), progress,
                                   on_result=keep, per_task=members_per_task, reduce=reduce,
                                   final_pebbles=final_pebbles, runners=runners)
        for n, r in zip(todo, got):
            out[n] = r
    elif progress is not None:
        progress(len(tasks), len(tasks))
    return out  # type: ignore[return-value]


def _fingerprint(obj) -> str:
    import cloudpickle

    return hashlib.sha256(obj if isinstance(obj, bytes) else cloudpickle.dumps(obj)).hexdigest()


def _member_key(task: MemberTask, salt: str) -> str:
    """A hash of what determines a member's result: its configuration (seed included), user processes, reduction."""
    blob = json.dumps(task.config, sort_keys=True, default=str) + _fingerprint(task.processes) + salt
    if task.overrides:  # validated on the worker: the scene and its overrides determine the member
        blob += json.dumps(list(task.overrides))
    return hashlib.sha256(blob.encode()).hexdigest()[:32]


def _read_kept(path: Path) -> MemberResult | None:
    """A member result kept by :func:`_write_kept`, or None (absent, or unreadable: a write cut short)."""
    try:
        with open(path, "rb") as f:
            r = pickle.load(f)
    except Exception:  # noqa: BLE001 - absent, truncated or foreign: run the member again
        return None
    return r if isinstance(r, MemberResult) and r.ok else None


def _write_kept(path: Path, result: MemberResult) -> None:
    """Write ``result`` to ``path`` atomically (a file either holds a whole result or does not exist)."""
    import cloudpickle

    tmp = path.with_name(f".{path.name}.{uuid.uuid4().hex[:8]}.tmp")
    with open(tmp, "wb") as f:
        cloudpickle.dump(result, f)
    os.replace(tmp, path)
