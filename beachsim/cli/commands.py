"""The commands of the ``beachsim`` command line (one function per sub-command).

Each takes the parsed arguments and returns an exit code; invalid input
raises :class:`InvalidInput` (exit 2), see :mod:`beachsim.cli.app`.
"""
from __future__ import annotations

import json
import signal
import sys
import time
from pathlib import Path

import matplotlib

from beachsim.beach import Beach, open_output
from beachsim.beach.engine.cf import encode_dataset
from beachsim.beach.engine.checkpoint import Checkpoint, ResumeError, read_attr
from beachsim.beach.engine.output_files import OutputPathError, OutputPaths, check_target, replace_target
from beachsim.beach.memory import available_memory, fmt_bytes
from beachsim.config.keys import ConfigError
from beachsim.cli.plugins import user_processes
from beachsim.cli.progress import BeachProgress, Progress, StopRequest
from beachsim.cli.summary import run_summary, scene_summary
from beachsim.paper import runners
from beachsim.pde.compare import compare_with_box
from beachsim.plots import compare as cmp
from beachsim.plots import paper_figures
from beachsim.plots.output import output_kind, plot_file
from beachsim.plots.pde import pde_vs_box_figure
from beachsim.scenes import ScenarioError, list_scenes, load_scene, scenario_dir, schema_markdown, update_doc

matplotlib.use("Agg")  # figures are files here, never windows

EXIT_OK, EXIT_ERROR, EXIT_INVALID = 0, 1, 2
#: ``beachsim ensemble`` exits with EXIT_MEMBERS_FAILED + n when n members failed (n capped at 155)
EXIT_MEMBERS_FAILED = 100


class InvalidInput(ValueError):
    """Bad command-line input (exit code 2)."""


class Interrupted(RuntimeError):
    """The run was stopped by a signal; partial output was written."""


def _load(args):
    return load_scene(args.scene, args.set or [], seed=getattr(args, "seed", None),
                      processes=user_processes(getattr(args, "process", None)))


def cmd_validate(args) -> int:
    sc = _load(args)
    where = sc.path if sc.path is not None else sc.name
    extra = f" with {len(sc.overrides)} override(s)" if sc.overrides else ""
    print(f"{where}: valid {sc.kind} scene{extra}")
    for line in scene_summary(sc):
        print("  " + line)
    if sc.memory is not None:
        avail = available_memory()
        print(f"  memory: about {fmt_bytes(sc.memory.total)} ("
              + ", ".join(f"{k} {fmt_bytes(b)}" for k, (b, _) in sc.memory.parts.items())
              + f"); available {fmt_bytes(avail) if avail is not None else 'unknown'}")
    return EXIT_OK


def _default_out(name: str) -> Path:
    return Path("outputs") / f"{name}.nc"


def _check_title(sc) -> None:
    """With --plot: the title must be text matplotlib can draw (mathtext between $ signs), before the run."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    cfg = sc.config
    title = cfg.get("title") if sc.kind == "beach" else cfg.get("experiment", {}).get("title")
    if not isinstance(title, str):
        return
    fig = Figure()
    FigureCanvasAgg(fig)
    fig.suptitle(title)
    try:
        fig.canvas.draw()
    except ValueError as e:
        key = "title" if sc.kind == "beach" else "experiment.title"
        raise InvalidInput(f"{sc.path or sc.name}: {key}: matplotlib cannot draw {title!r} for --plot "
                           f"({' '.join(str(e).split())[:120]}); escape '$' as '\\$'") from None


def _checkpoint_kw(args) -> dict:
    secs = args.checkpoint_every
    if secs is not None and not secs >= 0:
        raise InvalidInput(f"--checkpoint-every must be >= 0 seconds (0: off); got {secs!r}")
    if args.checkpoint_outputs is not None and args.checkpoint_outputs < 0:
        raise InvalidInput(f"--checkpoint-outputs must be >= 0 (0: off); got {args.checkpoint_outputs!r}")
    return {"checkpoint_seconds": 60.0 if secs is None else secs, "checkpoint_outputs": args.checkpoint_outputs}


def cmd_run(args) -> int:
    if args.figures and not args.plot:
        raise InvalidInput(f"--figures {args.figures!r} sets where --plot writes the figures; add --plot "
                           "(or drop --figures)")
    sc = _load(args)  # validates: nothing is written before this succeeds
    out = Path(args.out) if args.out else _default_out(sc.name)
    paths = check_target(out, scene_path=sc.path, overwrite=args.overwrite)
    if args.plot:
        _check_title(sc)
    kw = _checkpoint_kw(args)
    progress = Progress(enabled=not args.quiet and sys.stderr.isatty())
    t0 = time.monotonic()
    with StopRequest() as stop:
        try:
            if sc.kind == "beach":
                beach = Beach(sc.config, source=str(sc.path or sc.name), processes=sc.processes)
                ds = _guarded(lambda: beach.run(out, stop=stop, hooks=[BeachProgress(progress)],
                                                overwrite=args.overwrite, **kw), paths)
                ds.attrs.setdefault("scene", sc.name)
            else:
                ds = runners.run_experiment(sc, progress=lambda d, n: progress(d, n), stop=stop)
                _write_experiment(ds, paths)
        finally:
            progress.close()
    return _finish(args, ds, sc, paths, stop, time.monotonic() - t0)


def _guarded(run, paths):
    """``run()``; a failure names the untouched target and the partial output left for resume."""
    try:
        return run()
    except (InvalidInput, ScenarioError, ConfigError, OutputPathError, ResumeError, KeyboardInterrupt):
        raise
    except Exception as e:
        if paths.partial.is_file():
            kept = f"{paths.target} is untouched; " if paths.target.is_file() else ""
            raise RunFailed(f"{e}; {kept}the output so far is in {paths.partial} (run_status failed); "
                            f"'beachsim resume {paths.partial}' continues from the last checkpoint") from e
        raise


class RunFailed(RuntimeError):
    """A run failed after it started writing (exit code 1); the message names the partial output."""


def _finish(args, ds, sc, paths, stop, wall) -> int:
    stopped = stop() or ds.attrs.get("run_status") == "interrupted" or int(ds.attrs.get("interrupted", 0))
    where = paths.partial if stopped else paths.target
    print(f"wrote {where}")
    for line in run_summary(ds, sc, wall):
        print("  " + line)
    if getattr(args, "plot", False) and not stopped:
        for p in plot_file(where, args.figures):
            print(f"wrote {p}")
    if stopped:
        name = signal.Signals(stop.signal).name if stop.signal else "a stop request"
        kept = f"{paths.target} is untouched; " if paths.target.is_file() else ""
        mark = 'run_status = "interrupted"' if sc.kind == "beach" else "interrupted = 1"
        hint = f"; continue with 'beachsim resume {paths.partial}'" if sc.kind == "beach" else ""
        unit = "output time" if sc.kind == "beach" else "unit of work"
        print(f"beachsim: run interrupted by {name}; {kept}{paths.partial} holds the output up to the last "
              f"completed {unit} (global attribute {mark}){hint}", file=sys.stderr)
        return EXIT_ERROR
    return EXIT_OK


def _write_experiment(ds, paths) -> None:
    """An experiment's dataset: to the partial file, renamed over the target unless it was interrupted."""
    paths.target.parent.mkdir(parents=True, exist_ok=True)
    encode_dataset(ds).to_netcdf(paths.partial)
    if not int(ds.attrs.get("interrupted", 0)):
        replace_target(paths)


def cmd_resume(args) -> int:
    paths = OutputPaths.of(args.file)
    check_target(paths.target)
    procs = user_processes(args.process)
    if args.scene:
        sc = load_scene(args.scene, args.set or [], processes=procs)
    else:
        sc = load_scene(_saved_config(paths), args.set or [], name=paths.target.stem, processes=procs)
    if sc.kind != "beach":
        raise InvalidInput(f"{args.file}: only beach runs resume; an experiment scene runs again with 'beachsim run'")
    kw = _checkpoint_kw(args)
    progress = Progress(enabled=not args.quiet and sys.stderr.isatty())
    t0 = time.monotonic()
    with StopRequest() as stop:
        try:
            beach = Beach(sc.config, source=str(sc.path or paths.checkpoint), processes=sc.processes)
            ds = _guarded(lambda: beach.resume(paths.target, force=args.force, stop=stop,
                                               hooks=[BeachProgress(progress)], **kw), paths)
        finally:
            progress.close()
    return _finish(args, ds, sc, paths, stop, time.monotonic() - t0)


def _saved_config(paths) -> dict:
    """The scene of the run to resume: its checkpoint's, else the one in its output file."""
    if paths.checkpoint.is_file():
        return Checkpoint(paths.checkpoint).config
    for p in (paths.partial, paths.target):
        if p.is_file():
            try:
                return json.loads(read_attr(p, "config_json"))
            except ResumeError:
                raise ResumeError(f"{p}: holds no scene yet (stopped before its first write) and there is no "
                                  f"checkpoint; give the scene with --scene SCENE (the run starts again)") from None
    raise ResumeError(f"{paths.target}: nothing to resume (no {paths.checkpoint.name}, {paths.partial.name} or "
                      f"{paths.target.name})")


def cmd_list(args) -> int:
    scenes = list_scenes()
    if not scenes:
        print(f"no scenes in {scenario_dir()}")
        return EXIT_OK
    w = max(len(n) for n, *_ in scenes)
    for name, kind, desc in scenes:
        print(f"{name:<{w}}  [{kind}]  {desc}")
    return EXIT_OK


def _open_checked(path: str):
    p = Path(path)
    if not p.is_file():
        raise InvalidInput(f"{path}: no such file")
    return p


def _check_netcdf(p: Path) -> None:
    """InvalidInput unless ``p`` starts like a netCDF file (netCDF-3 'CDF' or netCDF-4/HDF5 signature)."""
    with open(p, "rb") as f:
        head = f.read(8)
    if not (head[:3] == b"CDF" or head == b"\x89HDF\r\n\x1a\n"):
        raise InvalidInput(f"{p}: not a netCDF file (expected a file written by 'beachsim run' or "
                           "'beachsim pde')")


def cmd_plot(args) -> int:
    p = Path(args.file)
    if not p.is_dir():  # a directory may be an ensemble's zarr store
        p = _open_checked(args.file)
        _check_netcdf(p)
    try:
        written = plot_file(p, args.out)
    except (OSError, ValueError) as e:
        raise InvalidInput(f"{p}: {e}") from e
    for f in written:
        print(f"wrote {f}")
    return EXIT_OK


def cmd_compare(args) -> int:
    if len(args.files) < 2:
        raise InvalidInput(f"compare needs at least two files; got {len(args.files)}")
    paths = [_open_checked(f) for f in args.files]
    dss = []
    for p in paths:
        _check_netcdf(p)
        try:
            dss.append(open_output(p, load=True))
        except (OSError, ValueError) as e:
            raise InvalidInput(f"{p}: cannot read as netCDF: {e}") from e
        kind = output_kind(dss[-1])
        if kind != "beach":
            what = ("it holds no beach diagnostics (count, mean_length over time, x)" if kind == "unknown"
                    else f"this is a {kind} file; draw it with 'beachsim plot {p}'")
            raise InvalidInput(f"{p}: compare takes the files of beach runs; {what}")
    labels = args.labels if args.labels else [p.stem for p in paths]
    if len(labels) != len(paths):
        raise InvalidInput(f"--labels needs one label per file ({len(paths)}); got {len(labels)}")
    out = Path(args.out) if args.out else Path("outputs") / "figures"
    out.mkdir(parents=True, exist_ok=True)
    stem = "compare_" + "_vs_".join(labels)
    try:
        figs = {"profiles": cmp.compare_profiles(dss, labels), "time": cmp.compare_time(dss, labels)}
        if all("shape_distribution" in d for d in dss):
            figs["zingg"] = cmp.compare_zingg(dss, labels)
        figs["summary"] = cmp.compare_summary(dss, labels)
    except ValueError as e:
        raise InvalidInput(str(e)) from e
    for name, fig in figs.items():
        f = out / f"{stem}_{name}.png"
        fig.savefig(f, dpi=110)
        print(f"wrote {f}")
    return EXIT_OK


def cmd_export(args) -> int:
    """A beach run's cells at one output time as GeoJSON or CSV (:mod:`beachsim.beach.gis`)."""
    from beachsim.beach.gis import nearest_time_index, write_cells

    p = _open_checked(args.file)
    _check_netcdf(p)
    with open_output(p) as ds:
        ds.load()
    if output_kind(ds) != "beach":
        raise InvalidInput(f"{p}: export takes the files of beach runs; this is a {output_kind(ds)} file")
    try:
        i = nearest_time_index(ds, args.time)
        t = float(ds.time.values[i])
        out = Path(args.out) if args.out else p.with_name(f"{p.stem}_t{t:g}.{args.format}")
        if out.is_dir():
            raise InvalidInput(f"--out {str(out)!r} is a directory; give a file name")
        write_cells(ds, out, args.format, t)
    except ValueError as e:
        raise InvalidInput(f"{p}: {e}") from e
    print(f"wrote {out} ({ds.sizes['x']} cells at t = {t:g})")
    return EXIT_OK


def cmd_paper_figures(args) -> int:
    def show(r):
        if r.status == "ok":
            print(f"wrote {r.path} ({r.seconds:.1f} s)", flush=True)
        else:
            print(f"{r.status} {r.name}: {r.note}", flush=True)

    try:
        res = paper_figures.generate(args.out, only=args.only, quick=args.quick, log=show)
    except ValueError as e:
        raise InvalidInput(str(e)) from e
    failed = [r for r in res if r.status == "failed"]
    return EXIT_ERROR if failed else EXIT_OK


def cmd_pde(args) -> int:
    """Bloore's PDE against the steady-state box equations on one pebble (issue 6)."""
    if (args.abrader is None) == (args.b is None and args.c is None):
        raise InvalidInput("give either --abrader Z1 Z2 Z3 or both --b and --c")
    if args.abrader is None and (args.b is None or args.c is None):
        raise InvalidInput(f"--b and --c go together; got --b {args.b} --c {args.c}")
    kw = dict(nu_s=args.nu_s, nu_r=args.nu_r, law=args.law, n=args.n, degree=args.degree,
              dt_factor=args.dt_factor, stop_fraction=args.stop_fraction)
    try:
        if args.abrader is not None:
            ds = compare_with_box(tuple(args.axes), z=tuple(args.abrader), **kw)
        else:
            ds = compare_with_box(tuple(args.axes), b=args.b, c=args.c, **kw)
    except ValueError as e:
        raise InvalidInput(str(e)) from e
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    stem = "pde_vs_box_" + "_".join(f"{v:g}" for v in args.axes) + f"_b{ds.attrs['b']:g}_c{ds.attrs['c']:g}"
    nc = out / f"{stem}.nc"
    ds.attrs.setdefault("title", f"Bloore's PDE vs the box equations: semi-axes {' '.join(f'{v:g}' for v in args.axes)} mm")
    _write_experiment(ds, check_target(nc))  # the same output safety as a run (no links, no devices)
    fig = pde_vs_box_figure(ds, args.degree)
    png = out / f"{stem}.png"
    fig.savefig(png, dpi=110)
    print(f"wrote {nc}")
    print(f"wrote {png}")
    for line in pde_summary(ds.attrs):
        print("  " + line)
    return EXIT_OK


def pde_summary(a) -> list[str]:
    """What ``beachsim pde`` prints: the shape comparison first, then why equal times differ more."""
    return [
        f"largest distance of the PDE path from the box path in (y1, y2): {a['path_distance']:.3g} "
        "(the shape comparison: 0 when both trace the same path in the Zingg plane)",
        f"max |PDE - box| at equal size y3: y1 {a['max_abs_d_y1_at_size']:.3g}, y2 {a['max_abs_d_y2_at_size']:.3g}",
        f"max |PDE - box| at equal times: y1 {a['max_abs_d_y1']:.3g}, y2 {a['max_abs_d_y2']:.3g}; the size y3 differs "
        f"by up to {100 * a['max_rel_d_y3']:.3g} % at equal times (the body and the box shrink at different "
        "speeds), so equal times compare different stages of the paths",
    ]


def cmd_schema(args) -> int:
    if args.update_doc:
        changed = update_doc(_open_checked(args.update_doc))
        print(f"{'updated' if changed else 'up to date'}: {args.update_doc}")
        return EXIT_OK
    sys.stdout.write(schema_markdown(experiment=args.experiment, processes=user_processes(args.process),
                                     declarations=not args.experiment))
    return EXIT_OK
