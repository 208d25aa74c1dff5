"""One member on a worker: an ordinary ``Beach(config).run()``, its result written to the store or returned."""
from __future__ import annotations

import copy
import importlib.machinery
import json
import os
import sys
import time
import warnings
from dataclasses import dataclass, field

import numpy as np

from beachsim.beach import Beach
from beachsim.beach.schema import BASE_SCHEMA
from beachsim.config.input_files import InputFileError, load_module_file
from beachsim.config.keys import ConfigError
from beachsim.config.values import ConfigWarning
from beachsim.ensemble import store as st
from beachsim.scenes import Scene, load_scene


@dataclass(frozen=True)
class MemberTask:
    """What a worker needs to run one member (small and picklable).

    Attributes
    ----------
    case, member : int
        Position in the ensemble (``case`` 0 and ``member`` = index for :func:`evaluate`).
    config : dict
        The member's validated configuration (its seed included); with
        ``overrides``, the scene they apply to (its ``seed`` the member's).
    source : str
        The scene's file or name (the ``source`` of ``Beach``).
    processes : dict or bytes
        User process classes (name -> class), or that dict pickled with
        cloudpickle (what :func:`pack_processes` makes: the worker unpacks it
        inside the member, so a class it cannot load fails that member, not
        the worker).
    hooks : tuple or bytes
        Driver hooks passed to ``Beach.run`` (they observe; they must not
        change the state), or the tuple packed by :func:`pack_processes`.
    overrides : tuple of str
        ``KEY=VALUE`` overrides the worker applies to ``config`` and validates
        (``load_scene``) before the run: ``evaluate(validate="workers")``, which
        takes that cost off the driver (:func:`member_config`). Empty: ``config``
        is the member's, validated by the driver.
    """

    case: int
    member: int
    config: dict
    source: str = "<config>"
    processes: dict | bytes = field(default_factory=dict)
    hooks: tuple | bytes = ()
    overrides: tuple = ()


@dataclass(frozen=True)
class FileClass:
    """A class of a module loaded from a file path (``--process FILE.py:Class``), loaded again on the worker.

    Such a module cannot be imported by name on a worker; the worker loads
    the same file under the same module name (the file must be readable
    there: on one machine it is, on a cluster put it on a shared disk).
    """

    module: str
    path: str
    name: str

    def load(self) -> type:
        """The class, its file loaded as on the command line (any failure, ``sys.exit()`` included, is an
        ``InputFileError`` naming the file: the member fails with it, the worker goes on)."""
        mod = load_module_file(self.path, self.module)
        cls = getattr(mod, self.name, None)
        if cls is None:
            raise InputFileError(f"{self.path}: has no {self.name!r} (on this worker)")
        return cls


def _portable(cls):
    """``cls``, or a :class:`FileClass` when its module was loaded from a file and is not importable by name."""
    mod = sys.modules.get(getattr(cls, "__module__", ""))
    origin = getattr(getattr(mod, "__spec__", None), "origin", None)
    top = cls.__module__.split(".")[0]
    if origin and os.path.isfile(origin) and top != "__main__" and \
            importlib.machinery.PathFinder.find_spec(top) is None:
        return FileClass(cls.__module__, origin, cls.__qualname__)
    return cls


def pack_processes(objects) -> bytes:
    """User process classes (a dict) or hooks (a tuple) pickled for the workers with cloudpickle.

    Classes of modules loaded from a file become :class:`FileClass` (loaded
    again from the file on the worker), classes of ``__main__`` travel by
    value, importable ones by reference (install them on the workers). The
    worker unpickles inside the member, so one it cannot load fails that
    member with the message, not the worker.
    """
    import cloudpickle

    if isinstance(objects, dict):
        objects = {k: _portable(v) for k, v in objects.items()}
    return cloudpickle.dumps(objects)


def _unpack(obj, kind):
    if isinstance(obj, bytes):
        import cloudpickle

        obj = cloudpickle.loads(obj)
    if isinstance(obj, dict):
        obj = {k: (v.load() if isinstance(v, FileClass) else v) for k, v in obj.items()}
    return kind(obj or ())


def with_seed(sc: Scene | None, seed) -> dict | None:
    """A copy of the validated ``sc.config`` with its seed replaced by ``seed`` (checked as the schema checks it),
    or None when there is no such scene yet or ``seed`` is not a valid seed (then the caller validates the
    member in full, which raises the usual error). A calibration runs every candidate with the same seeds:
    validating each candidate once and not each of its members took half the client's time (9 ms a member).
    Validation does not depend on the seed beyond this check (the seed is drawn from only when the run starts).
    """
    if sc is None:
        return None
    value = checked_seed(sc.scene_kind, seed, str(sc.path or sc.name))
    if value is None:
        return None
    config = copy.deepcopy(sc.config)
    config[sc.scene_kind.seed_key] = value
    return config


def checked_seed(kind, seed, source: str) -> int | None:
    """``seed`` as the schema checks the seed key of the scene kind ``kind``, or None (a seed it refuses)."""
    key = kind.seed_key
    try:
        return BASE_SCHEMA[key].check(int(seed), key, source)
    except (ConfigError, KeyError, TypeError, ValueError):
        return None


def member_config(task: MemberTask, processes: dict, cache: dict | None = None) -> dict:
    """The validated configuration ``task`` runs: ``task.config``, or with ``task.overrides`` that scene
    overridden and validated here, on the worker, as the driver would (``load_scene``; an invalid member
    raises ``ScenarioError``, which fails it).

    ``cache`` (a dict kept by the caller across tasks) holds each scene validated so far, by its overrides
    and its configuration without the seed: the members of a candidate differ only by the seed, and are
    validated once (:func:`with_seed`).
    """
    if not task.overrides:
        return task.config
    seed = task.config["seed"]
    key = None
    if cache is not None:
        key = (task.overrides, json.dumps({k: v for k, v in task.config.items() if k != "seed"}, sort_keys=True,
                                          default=str))
        config = with_seed(cache.get(key), seed)
        if config is not None:
            return config
    # a worker's warnings reach no user: the caller shows the scene's (calibrate validates it before its
    # first batch), and an error fails the member with its message
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConfigWarning)
        sc = load_scene(task.config, list(task.overrides), processes=processes, name=task.source)
    if key is not None:
        cache[key] = sc
    return sc.config


@dataclass
class MemberResult:
    """The outcome of one member.

    Attributes
    ----------
    case, member, seed : int
    status : str
        ``"completed"`` or ``"failed"``.
    message : str
        ``"<ExceptionType>: <message>"`` of a failed member, else empty.
    seconds : float
        Wall time of the run on the worker (s).
    value : object
        The member's dataset, or what ``reduce`` made of it, or None (written
        to a store, or failed).
    """

    case: int
    member: int
    seed: int
    status: str
    message: str = ""
    seconds: float = float("nan")
    value: object = None

    @property
    def ok(self) -> bool:
        return self.status == "completed"


def run_member(task: MemberTask, *, store: str | None = None, times=None, reduce=None,
               final_pebbles: bool = False, cache: dict | None = None) -> MemberResult:
    """Run one member (on a worker); a scientific failure is returned, not raised.

    Parameters
    ----------
    task : MemberTask
    store : str, optional
        Path of the ensemble's zarr store: the member's data and status are
        region-written there and ``value`` is None.
    times : array, optional
        The store's output times; a member whose times differ is recorded as failed.
    reduce : callable, optional
        Without ``store``: ``reduce(dataset)`` is computed on the worker and
        returned as ``value`` instead of the dataset (e.g. a misfit).
    final_pebbles : bool
        Call ``reduce(dataset, pebbles)`` instead, with ``pebbles`` the final
        per-pebble state ``Beach.pebbles()`` (a dict of arrays: ``x``,
        ``u1``, ``u2``, ``u3``, ``cell``, ...), for a reduction that needs
        more than the output (calibration's pebble samples).
    cache : dict, optional
        Scenes validated on this worker (:func:`member_config`), shared by the members of one task.

    Returns
    -------
    MemberResult
        ``status = "failed"`` with the message for any ``Exception`` the run
        raises (a too-large step, a user process error, a member invalid on the worker); the other
        members go on.
    """
    if final_pebbles and reduce is None:
        raise ValueError("final_pebbles=True: give the reduce(dataset, pebbles) that reads them")
    seed = int(task.config["seed"])
    t0 = time.perf_counter()
    try:
        processes = _unpack(task.processes, dict)
        config = member_config(task, processes, cache)
        with warnings.catch_warnings():  # the driver validated this config and showed its warnings once
            warnings.simplefilter("ignore", ConfigWarning)
            beach = Beach(config, source=task.source, processes=processes)
        ds = beach.run(hooks=_unpack(task.hooks, tuple))
        if ds.attrs.get("run_status") != "completed":
            raise RuntimeError(f"run ended with run_status = {ds.attrs.get('run_status')!r}")
        if times is not None and not np.array_equal(ds.time.values, np.asarray(times)):
            raise RuntimeError("the member's output times differ from the ensemble store's")
        if reduce is None:
            value = ds
        else:
            value = reduce(ds, beach.pebbles()) if final_pebbles else reduce(ds)
        seconds = time.perf_counter() - t0
    except (Exception, SystemExit) as e:  # noqa: BLE001 - a failed member is data, not a crash of the ensemble
        # (SystemExit too: user code calling sys.exit() must fail its member, not end the worker's task)
        msg = f"{type(e).__name__}: {' '.join(str(e).split())}"
        seconds = time.perf_counter() - t0
        if store is not None:
            st.write_member(store, task.case, task.member, None, status_code=st.FAILED, message=msg,
                            seconds=seconds)
        return MemberResult(task.case, task.member, seed, "failed", msg, seconds)
    if store is not None:
        st.write_member(store, task.case, task.member, ds, status_code=st.COMPLETED, attrs=dict(ds.attrs),
                        seconds=seconds)
        value = None
    return MemberResult(task.case, task.member, seed, "completed", "", seconds, value)


def run_members(tasks: list[MemberTask], **kw) -> list[MemberResult]:
    """:func:`run_member` of each of ``tasks`` in turn, on one worker (keyword arguments as for it).

    Several short members in one dask task pay the scheduler's cost per task once: on this project's
    2-core machine that cost is 4-5 ms of the client process's CPU per task, taken from the cores the
    members run on (``docs/performance.md``, calibration).
    """
    cache: dict = {}  # scenes validated here (evaluate(validate="workers")): once per candidate, not per member
    return [run_member(t, cache=cache, **kw) for t in tasks]
