"""``Beach``: build a scene's processes, state and writer, and run it."""
from __future__ import annotations

import datetime
import json
import os
import uuid
import warnings

import numba
import xarray as xr

from beachsim import PAPER_REFERENCE, __version__
from beachsim.beach.fast_path import FusedStep, fast_path_blocker
from beachsim.beach.processes.fused_walk import fuse_walks
from beachsim.beach.engine.cf import CONVENTIONS, open_output
from beachsim.beach.declarations import scene_classes, scene_diagnostics, scene_registry
from beachsim.beach.engine.diagnostics import SNAPSHOT_READS
from beachsim.beach.engine.driver import Driver
from beachsim.beach.engine.process import Context, link, make_rngs
from beachsim.beach.engine.state import PebbleState
from beachsim.beach.engine.checkpoint import Checkpoint, CheckpointDamaged, Checkpointer, ResumeError, \
    check_same_code, check_same_scene, code_digest, process_numbers, read_attr
from beachsim.beach.engine.output_files import OutputPaths, check_target, lock_target, replace_target
from beachsim.beach.engine.writer import MemoryWriter, NetCDFWriter, RecordsDamaged
from beachsim.beach.memory import check_disk, check_resources
from beachsim.beach.population import add_population
from beachsim.beach.schema import build_schema, validate_config
from beachsim.config.input_files import input_files
from beachsim.config.keys import ConfigError

REFERENCES = PAPER_REFERENCE


class Beach:
    """The agent-based cross-shore beach model for one scene.

    Parameters
    ----------
    config : dict
        Scene configuration (see ``docs/beach_model.md`` and
        :func:`beachsim.beach.schema.schema_markdown`); validated here, with
        defaults filled (``self.config``).
    source : str
        Name of the configuration's origin (a file name) for error messages.
    processes : dict, optional
        Process classes replacing built-in ones or adding new names
        (``{"transport": MyTransport}``); a scene still runs only the names
        it lists.
    name : str, optional
        The scene's name (``beachsim run NAME``), written as the global
        attribute ``scene`` so that a resume names it.

    Raises
    ------
    beachsim.beach.schema.ConfigError
        If the configuration is invalid (nothing is run or written).

    Examples
    --------
    >>> from beachsim.beach import Beach
    >>> ds = Beach({"initial": {"count": 2000}, "time": {"t_end": 0.5}}).run()   # doctest: +SKIP
    >>> ds.mean_length.isel(time=-1)                                              # doctest: +SKIP
    """

    def __init__(self, config: dict, *, source: str = "<config>", processes: dict | None = None,
                 name: str | None = None):
        extra = dict(processes or {})
        self.config = validate_config(config, source, processes=extra)  # checks the declarations too
        self.classes = scene_classes(extra)
        self.source = source
        self.name = name
        if self.config["threads"] > numba.config.NUMBA_NUM_THREADS:
            raise ConfigError(source, "threads", f"must be <= {numba.config.NUMBA_NUM_THREADS} (numba's thread "
                              f"pool on this machine); got {self.config['threads']}")
        self.state: PebbleState | None = None
        self.registry = None  # the scene's declarations (beachsim.beach.engine.variables.Registry), when built
        self.clock = None  # the scene's time forcing (Process.forced_clock), when built
        self.fused = None  # the fast path's step (beachsim.beach.fast_path), when built and the scene takes it
        self._driver: Driver | None = None
        self.output_paths: OutputPaths | None = None  # the files of the last run to a file
        self.checkpoints: Checkpointer | None = None  # its checkpoint hook (counts, bytes, seconds)
        self.resumed_from: int | None = None  # the step the last resume started from
        self._stop_early = False

    @classmethod
    def from_dataset(cls, ds: xr.Dataset, *, processes: dict | None = None) -> "Beach":
        """The scene that produced ``ds`` (a dataset or netCDF file written by :meth:`run`).

        A run with user processes needs the same ``processes`` again (the file
        names them in its ``processes`` attribute, not their code).
        """
        return cls(json.loads(ds.attrs["config_json"]), source=ds.attrs.get("title", "<dataset>"),
                   processes=processes)

    def input_files(self) -> list:
        """The files the scene reads (absolute paths): a run never writes over one of them."""
        return input_files(self.config, build_schema(self.classes))

    def request_stop(self) -> None:
        """Stop the running (or next) run after its current step; safe from a signal handler."""
        self._stop_early = True
        if self._driver is not None:
            self._driver.request_stop()

    def _build_processes(self):
        cfg = self.config
        d = cfg["domain"]
        reads = SNAPSHOT_READS if cfg["output"]["snapshot_times"] else frozenset()
        self.registry = scene_registry(cfg, self.classes)
        ny = d.get("longshore_cells") or 1  # a 2D beach: flat cells iy * n_cells + ix (1D: as before)
        ctx = Context(length=d["length"], n_cells=d["n_cells"] * ny, dx=d["length"] / d["n_cells"],
                      rngs=make_rngs(cfg["seed"], self.registry.streams.values()), names=tuple(cfg["processes"]),
                      output_reads=reads, seed=cfg["seed"], n_x=d["n_cells"], n_y=ny,
                      longshore_length=float(d.get("longshore_length") or 0.0))
        procs = {n: self.classes[n](cfg, ctx) for n in cfg["processes"]}
        link(procs)  # declared links: friction sets abrasion's law, export transport's boundary, ...
        clocks = [p for p in procs.values() if p.forced_clock() is not None]
        if len(clocks) > 1:
            raise ConfigError(self.source, "processes", f"{[p.name for p in clocks]} each force the clocks; a "
                              "scene may run one time forcing")
        self.clock = clocks[0].forced_clock() if clocks else None
        self.fused = self._fused_step(procs)
        return ctx, procs

    def _fused_step(self, procs):
        """The fast path's step (:mod:`beachsim.beach.fast_path`) if the scene's ``step_path`` takes it, else None."""
        want = self.config.get("step_path", "auto")
        if want == "general":
            return None
        why = fast_path_blocker(self.config, procs, self.clock)
        if why is not None:
            if want == "fused":
                raise ConfigError(self.source, "step_path", f"'fused' cannot run this scene: {why}; allowed: "
                                  "'auto' or 'general'")
            return None
        return FusedStep(procs["transport"], procs["abrasion"], self.config["time"]["splitting"] == "strang",
                         procs.get("longshore_transport"))

    def _build(self):
        cfg = self.config
        ctx, procs = self._build_processes()
        ini = cfg["initial"]
        # room for the initial pebbles and what the processes add over 20 steps; the arrays grow (x1.5)
        # and reuse slots when needed
        extra = sum(self.classes[n].added_pebbles(cfg, 20 * cfg["time"]["dt"]) for n in cfg["processes"])
        state = PebbleState(ctx.n_cells, capacity=int(1.25 * ini["count"] + extra) + 16, registry=self.registry)
        state.totals["initial_volume"] = add_population(
            state, ctx.rngs["initial"], ini["count"], ini, cfg["pebbles"]["sand_threshold"], ctx, 0.0, "initial")
        for p in procs.values():  # per-pebble variables of the initial pebbles owned by a process
            p.prepare(state)
        return ctx, procs, state

    def _attrs(self, procs, state) -> dict:
        cfg = self.config
        now = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")
        attrs = {
            "Conventions": CONVENTIONS,
            "title": cfg["title"],
            "source": f"beachsim {__version__}: agent-based cross-shore beach model (beachsim.beach.Beach)",
            "history": f"{now} created by beachsim {__version__} beachsim.beach.Beach.run",
            "references": REFERENCES,
            "comment": "Pebbles are boxes with half-axes u1 <= u2 <= u3 (mm); volume is the inscribed "
                       "ellipsoid; the full scene is in config_json (Beach.from_dataset reproduces the run).",
            "beachsim_version": __version__,
            "seed": cfg["seed"],
            "threads": cfg["threads"],
            "config_json": json.dumps(cfg, sort_keys=True),
            "processes": " ".join(cfg["processes"]),
            "step_path": "general" if self.fused is None else "fused",
            "initial_count": state.n,
            "initial_volume": state.totals["initial_volume"],
        }
        if self.name:
            attrs["scene"] = self.name
        attrs.update(self._diagnostics(procs).grid.global_attrs)
        for p in procs.values():
            attrs.update(p.attrs())
        return attrs

    def _diagnostics(self, procs):
        diag = scene_diagnostics(self.config, self.classes, procs.values())
        # a process may give the model time a clock (forcing: seconds since its record's origin)
        for p in procs.values():
            clock = p.time_clock()
            if clock is not None:
                diag.grid.set_clock(**clock)
        return diag

    def run(self, out: str | os.PathLike | None = None, *, stop=None, load: bool = True, hooks=(),
            overwrite: bool = False, checkpoint_seconds: float | None = 60.0,
            checkpoint_outputs: int | None = None) -> xr.Dataset:
        """Run the scene from t = 0.

        Parameters
        ----------
        out : path, optional
            netCDF4 file to produce. The run writes ``NAME.partial.nc`` beside
            it (flushed at every output time) and renames it to ``out`` only
            when the run completes: a failed or interrupted run leaves an
            existing ``out`` untouched and its output in the partial file.
            Without ``out`` the records stay in memory.
        stop : callable or object with ``is_set()``, optional
            Checked between steps; when true the run stops and the output is
            marked ``run_status = "interrupted"`` (also :meth:`request_stop`).
        load : bool
            With ``out``: read the file back into memory (default) or open it
            lazily (``xarray.open_dataset``; close it when done).
        hooks : iterable
            Objects called by the driver (``before_step``, ``after_step``,
            ``at_output``; see :class:`beachsim.beach.engine.driver.Driver`), e.g. a
            progress bar. Hooks observe; they must not change the state.
        overwrite : bool
            Allow ``out`` to be an existing file that is not a beachsim output
            (:func:`beachsim.beach.engine.output_files.check_target`).
        checkpoint_seconds, checkpoint_outputs : float or int, optional
            With ``out``: write ``NAME.checkpoint.npz`` every so many wall
            seconds and/or output times (None or 0: not by that measure; both
            off: only when stopped), so that :meth:`resume` can continue the
            run (:mod:`beachsim.beach.engine.checkpoint`).

        Returns
        -------
        xarray.Dataset
            Dimensions ``time``, ``x`` (cell centres, ``x_bounds``),
            ``length_bin``, ``y1_bin``, ``y2_bin``, ``zingg_class`` (and ``snapshot``,
            ``obs`` with snapshots); variables as listed in ``docs/beach_model.md``.
            Read back from ``out`` (or from the partial file if the run did
            not complete) when given. The final pebble state is in
            :attr:`state` (:meth:`pebbles` for copies of the active pebbles).

        Raises
        ------
        beachsim.beach.engine.output_files.OutputPathError
            If ``out`` is a link, not a regular file, or an existing file that
            is not a beachsim output (without ``overwrite``), or if its folder
            has not the free space the run writes (partial file, journal,
            checkpoint: :func:`beachsim.beach.memory.check_disk`); nothing is written.
        beachsim.config.keys.ConfigError
            If the scene needs more memory than is available.
        """
        cfg = self.config
        check_resources(cfg, self.source, in_memory=out is None, processes=self.classes, load=load)
        if out is None:
            ctx, procs, state = self._build()
            diag = self._diagnostics(procs)
            writer = MemoryWriter(diag.grid, diag.outputs, self._attrs(procs, state),
                                  bool(cfg["output"]["snapshot_times"]), diag.snapshots)
            self._drive(procs, state, diag, writer, hooks, stop)
            return writer.dataset()
        reads = self.input_files()
        paths = check_target(out, overwrite=overwrite, inputs=reads)
        check_disk(cfg, paths.target.parent, processes=self.classes)  # partial file, journal, checkpoint
        with lock_target(paths):  # one run per target: a second exits at once, before touching any file
            paths = check_target(out, overwrite=overwrite, inputs=reads)  # as found once the lock is held
            paths.target.parent.mkdir(parents=True, exist_ok=True)
            paths.checkpoint.unlink(missing_ok=True)  # an earlier run's: this run starts the partial file again
            paths.journal.unlink(missing_ok=True)
            ctx, procs, state = self._build()
            attrs = self._attrs(procs, state)
            # which run wrote a file: a resume continues a file only with that run's checkpoint
            attrs["run_id"] = uuid.uuid4().hex
            ckpt = self._checkpointer(paths, ctx, attrs, checkpoint_seconds, checkpoint_outputs,
                                      process_numbers(procs))
            return self._run_to_file(paths, procs, state, attrs, hooks, stop, load, ckpt)

    def _checkpointer(self, paths, ctx, attrs, seconds, outputs, baseline, final=False):
        meta = {"config_json": json.dumps(self.config, sort_keys=True), "attrs": attrs,
                "beachsim_version": __version__, "code_digest": code_digest(),
                "processes": {n: f"{c.__module__}.{c.__qualname__}" for n, c in self.classes.items()
                              if n in self.config["processes"]}}
        ck = Checkpointer(paths.checkpoint, meta, ctx, seconds=seconds, outputs=outputs, baseline=baseline)
        if final:
            ck.written = max(ck.written, 1)  # a resumed run keeps a checkpoint at its end
        return ck

    def _drive(self, procs, state, diag, writer, hooks, stop, **kw):
        self.state = state
        self._driver = Driver(self.config, procs, state, diag, writer, hooks=hooks, clock=self.clock,
                              fused=self.fused, fuse=fuse_walks)
        if self._stop_early:
            self._driver.request_stop()
        try:
            return self._driver.run(stop=stop, **kw)
        finally:
            self._stop_early = False

    def _run_to_file(self, paths, procs, state, attrs, hooks, stop, load, ckpt, copy=None, start=0, next_snap=0):
        cfg = self.config
        diag = self._diagnostics(procs)
        grid = diag.grid
        snaps = bool(cfg["output"]["snapshot_times"])
        self.output_paths = paths
        if copy is None:
            writer = NetCDFWriter(paths.partial, grid, diag.outputs, attrs, snaps, diag.snapshots,
                                  cfg["output"]["complevel"])
            writer.open_journal(paths.journal)
        else:  # a resumed run: the earlier records first, then replace partial file and journal by renames
            tmp = paths.partial.with_name(paths.partial.name + ".tmp")
            tmp_j = paths.journal.with_name(paths.journal.name + ".tmp")
            writer = NetCDFWriter(tmp, grid, diag.outputs, attrs, snaps, diag.snapshots, cfg["output"]["complevel"])
            writer.open_journal(tmp_j)
            try:
                writer.copy_records(*copy)
                writer.sync_journal()
            except BaseException:
                writer.close("failed: could not copy the earlier records", {})
                writer.close_journal(remove=True)
                tmp.unlink(missing_ok=True)
                raise
            os.replace(tmp, paths.partial)
            os.replace(tmp_j, paths.journal)
            writer.path, writer.journal_path = os.fspath(paths.partial), os.fspath(paths.journal)
        try:
            status = self._drive(procs, state, diag, writer, hooks, stop, start=start, next_snap=next_snap,
                                 checkpoint=ckpt)
        finally:
            writer.close_journal(remove=False)
        self.checkpoints = ckpt
        done = paths.partial
        if status == "completed":
            replace_target(paths)
            paths.journal.unlink(missing_ok=True)  # a completed file is closed cleanly: extending reads it
            done = paths.target
        return open_output(done, load=load, decode_coords="all")

    def resume(self, out: str | os.PathLike, *, force: bool = False, stop=None, load: bool = True, hooks=(),
               checkpoint_seconds: float | None = 60.0, checkpoint_outputs: int | None = None) -> xr.Dataset:
        """Continue the run of this scene to ``out`` from its last checkpoint (or from t = 0 without one).

        ``out`` is the target (or its partial file or checkpoint); the run
        picks up at the checkpoint's step with every array, random stream
        and counter as they were, copies the records written up to there, and
        the finished file's data equal those of a run without interruption.
        A scene equal to the checkpoint's but for a later ``time.t_end``
        extends a completed run. Other arguments as in :meth:`run`.

        Raises
        ------
        beachsim.beach.engine.checkpoint.ResumeError
            If the checkpoint's scene or code differ from this one's (unless
            ``force``), its time is past ``time.t_end``, or the output it
            continues is missing.
        """
        cfg = self.config
        paths = OutputPaths.of(out)
        check_target(paths.target, inputs=self.input_files())
        check_resources(cfg, self.source, processes=self.classes)
        # a resume writes a new partial file and journal beside the old ones before it renames them
        check_disk(cfg, paths.target.parent, processes=self.classes)
        kw = dict(stop=stop, load=load, hooks=hooks, checkpoint_seconds=checkpoint_seconds,
                  checkpoint_outputs=checkpoint_outputs)
        with lock_target(paths):  # one run per target (the run it may start again takes the same lock)
            return self._resume(paths, force, kw)

    def _refuse_shorter(self, paths) -> None:
        """A completed result at the target is never replaced by a shorter run (ResumeError)."""
        t = paths.target
        if not t.is_file():
            return
        try:
            status, steps = read_attr(t, "run_status"), int(read_attr(t, "steps_done"))
        except (ResumeError, ValueError, TypeError):
            return  # not a completed beachsim output: nothing to keep
        n_new = Driver.steps_of(self.config)
        if status == "completed" and steps > n_new:
            dt = self.config["time"]["dt"]
            raise ResumeError(f"{t}: holds a completed run to t = {steps * dt:g} ({steps} steps); resuming to "
                              f"time.t_end = {self.config['time']['t_end']!r} would replace it with a shorter "
                              f"one: give time.t_end >= {steps * dt:g}, or run the shorter scene to another "
                              "file with 'beachsim run --out'")

    def _resume(self, paths, force, kw):
        cfg = self.config
        self._refuse_shorter(paths)
        if not paths.checkpoint.is_file():
            src = paths.partial if paths.partial.is_file() else paths.target
            if not src.is_file():
                raise ResumeError(f"{paths.target}: nothing to resume (no {paths.checkpoint.name}, "
                                  f"{paths.partial.name} or {paths.target.name})")
            try:
                text = read_attr(src, "config_json")
            except ResumeError:  # killed before the file's header was flushed: this scene is all there is
                saved = cfg
            else:
                saved = saved_scene(src, text)
            check_same_scene(saved, cfg, str(src), force)
            if src == paths.target and read_attr(src, "run_status") == "completed" and \
                    int(read_attr(src, "steps_done")) == Driver.steps_of(cfg):
                self.resumed_from = Driver.steps_of(cfg)
                return open_output(paths.target, load=kw["load"], decode_coords="all")  # nothing left to do
            self.resumed_from = 0
            # no checkpoint (a short run, or killed before the first): the run is deterministic, start again
            return self.run(paths.target, overwrite=True, **kw)
        ck = Checkpoint(paths.checkpoint)
        check_same_scene(ck.config, cfg, str(paths.checkpoint), force)
        check_same_code(ck.meta, str(paths.checkpoint), force)
        try:
            saved_cfg = validate_config(ck.config, str(paths.checkpoint), processes=self.classes)
        except ConfigError as e:
            raise CheckpointDamaged(paths.checkpoint, f"its scene does not validate ({e})") from None
        ck.check(Driver.steps_of(saved_cfg), saved_cfg["time"]["output_every"],
                 len(saved_cfg["output"]["snapshot_times"]), Driver.records_through)
        self.resumed_from = step = ck.meta["step"]
        every = cfg["time"]["output_every"]
        n_new = Driver.steps_of(cfg)
        if step > n_new:
            raise ResumeError(f"{paths.checkpoint}: the checkpoint is at step {step} (t = {step * cfg['time']['dt']!r})"
                              f", after time.t_end = {cfg['time']['t_end']!r}; give a later time.t_end")
        src = paths.partial if paths.partial.is_file() else paths.target
        if not src.is_file():
            raise ResumeError(f"{paths.checkpoint}: the output it continues ({paths.partial.name} or "
                              f"{paths.target.name}) is missing")
        self._check_same_run(ck, src, force)
        if step == n_new:  # complete already (killed between the last checkpoint and the rename?)
            if src == paths.partial and read_attr(src, "run_status") == "completed":
                replace_target(paths)
            return open_output(paths.target, load=kw["load"], decode_coords="all")
        ctx, procs = self._build_processes()
        baseline = process_numbers(procs)
        state = PebbleState(ctx.n_cells, capacity=16, registry=self.registry)
        ck.restore(state, ctx, procs)
        attrs = dict(ck.meta["attrs"])
        attrs["config_json"] = json.dumps(cfg, sort_keys=True)
        attrs["history"] = f"{attrs.get('history', '')}; resumed at step {step} by beachsim {__version__}"
        w = ck.meta["writer"]
        # the records through the checkpoint's step in the resumed scene (an extended run drops a completed
        # run's last record when it is off the output grid): the rule the driver writes by
        n_time = Driver.records_through(step, every, n_new)
        digests = dict(w.get("digests") or {})
        if n_time != w["n_time"]:
            digests = {k: v for k, v in digests.items() if k not in ("time", *self._diagnostics(procs).names)}
        journal = None
        if w.get("journal_bytes") and n_time == w["n_time"] and paths.journal.is_file():
            journal = (paths.journal, w["journal_bytes"])
        copy = (src, n_time, w["n_snap"], w["n_obs"], digests, journal)
        ckpt = self._checkpointer(paths, ctx, attrs, kw["checkpoint_seconds"], kw["checkpoint_outputs"], baseline,
                                  final=True)
        try:
            return self._run_to_file(paths, procs, state, attrs, kw["hooks"], kw["stop"], kw["load"], ckpt,
                                     copy=copy, start=step, next_snap=ck.meta["next_snap"])
        except RecordsDamaged as e:  # HDF5 files are not crash-safe: the run is deterministic, so start again
            warnings.warn(f"{e}; running the scene again from t = 0 (same result, more time)", RuntimeWarning,
                          stacklevel=3)
            self.resumed_from = 0
            return self.run(paths.target, overwrite=True, **kw)

    @staticmethod
    def _check_same_run(ck, src, force: bool) -> None:
        """The checkpoint must be the one of the run that wrote ``src`` (its ``run_id``), unless ``force``."""
        mine = ck.meta["attrs"].get("run_id")
        try:
            theirs = read_attr(src, "run_id")
        except ResumeError:
            return  # a file killed before its header reached the disk: its records are copied from the journal
        if mine != theirs and not force:
            raise CheckpointDamaged(ck.path, f"it was written by run {mine}, {src} by run {theirs}")

    def pebbles(self) -> dict:
        """Copies of the per-pebble variables of the active pebbles after :meth:`run` (by name)."""
        if self.state is None:
            raise ValueError("Beach.pebbles() needs a completed run(); call run() first")
        return self.state.active()


def saved_scene(path, text: str) -> dict:
    """The scene a run saved in its output ``path`` (``text``: its ``config_json`` attribute), or ResumeError
    naming the file when that is not a JSON table (a damaged or foreign file; its content is not echoed)."""
    try:
        cfg = json.loads(text)
    except (TypeError, ValueError):
        cfg = None
    if not isinstance(cfg, dict):
        raise ResumeError(f"{path}: its scene (global attribute config_json) is not a JSON table: the file is "
                          "damaged or not a beachsim output, and cannot be resumed: run the scene again")
    return cfg


def resume(path: str | os.PathLike, *, t_end: float | None = None, force: bool = False,
           processes: dict | None = None, **run_kw) -> xr.Dataset:
    """Continue the run whose target, partial file or checkpoint is ``path`` (:meth:`Beach.resume`).

    The scene is the checkpoint's (or, without one, the one in the output's
    ``config_json``); ``t_end`` replaces its ``time.t_end`` (a later one
    extends a completed run). A run with user processes needs the same
    ``processes`` again. Other keywords go to :meth:`Beach.resume`.
    """
    paths = OutputPaths.of(path)
    if paths.checkpoint.is_file():
        cfg, source = Checkpoint(paths.checkpoint).config, str(paths.checkpoint)
    else:
        src = paths.partial if paths.partial.is_file() else paths.target
        if not src.is_file():
            raise ResumeError(f"{paths.target}: nothing to resume (no {paths.checkpoint.name}, "
                              f"{paths.partial.name} or {paths.target.name})")
        cfg, source = saved_scene(src, read_attr(src, "config_json")), str(src)
    if t_end is not None:
        cfg["time"]["t_end"] = t_end
    return Beach(cfg, source=source, processes=processes).resume(paths.target, force=force, **run_kw)
