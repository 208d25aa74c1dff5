"""The ``beachsim`` command line.

::

    beachsim run SCENE [--out FILE] [--seed N] [--set KEY=VALUE ...] [--quiet] [--plot]
    beachsim validate SCENE [--set KEY=VALUE ...]
    beachsim list
    beachsim plot FILE.nc [--out DIR]
    beachsim compare A.nc B.nc [...] [--labels ...] [--out DIR]
    beachsim paper-figures [--out DIR] [--only NAME ...] [--quick]
    beachsim schema [--experiment] [--update-doc docs/scenarios.md]

Exit codes: 0 success, 2 invalid input (scene, override, file, arguments),
1 anything else (including a run stopped by Ctrl-C or SIGTERM, which still
leaves a readable file). Errors are one line on stderr; ``--debug`` shows the
traceback. See ``docs/cli.md``.
"""
from __future__ import annotations

import argparse
import math
import os
import signal
import sys
import time
import traceback
from pathlib import Path

import numpy as np

EXIT_OK, EXIT_ERROR, EXIT_INVALID = 0, 1, 2


class InvalidInput(ValueError):
    """Bad command-line input (exit code 2)."""


class Interrupted(RuntimeError):
    """The run was stopped by a signal; partial output was written."""


# ------------------------------------------------------------------ progress and stopping
class Progress:
    """A one-line progress bar on stderr: steps, simulated time, pebbles alive, ETA.

    Silent when ``enabled`` is False (``--quiet``, or stderr is not a terminal);
    redraws at most ``rate`` times per second.
    """

    def __init__(self, enabled: bool, stream=None, rate: float = 5.0, width: int = 24):
        self.enabled = enabled
        self.stream = stream if stream is not None else sys.stderr
        self.t0 = time.monotonic()
        self.last = -math.inf
        self.rate = rate
        self.width = width
        self.drawn = False

    def __call__(self, done: int, total: int, *, t: float | None = None, alive=None,
                 force: bool = False) -> None:
        """Redraw (throttled); ``alive`` is an int or a callable evaluated only when drawing."""
        if not self.enabled:
            return
        now = time.monotonic()
        if not force and now - self.last < 1.0 / self.rate and done < total:
            return
        self.last = now
        frac = min(max(done / total, 0.0), 1.0) if total else 1.0
        fill = int(round(frac * self.width))
        el = now - self.t0
        eta = el * (1 - frac) / frac if frac > 0 else math.inf
        bits = [f"[{'#' * fill}{'.' * (self.width - fill)}] {100 * frac:5.1f}%", f"step {done}/{total}"]
        if t is not None:
            bits.append(f"t={t:.4g}")
        if alive is not None:
            bits.append(f"alive={alive() if callable(alive) else alive}")
        bits.append(f"ETA {_fmt_seconds(eta)}")
        self.stream.write("\r" + "  ".join(bits) + " \x1b[K")
        self.stream.flush()
        self.drawn = True

    def close(self) -> None:
        if self.enabled and self.drawn:
            self.stream.write("\n")
            self.stream.flush()


def _fmt_seconds(s: float) -> str:
    if not math.isfinite(s):
        return "--"
    s = int(round(s))
    return f"{s // 3600}h{s % 3600 // 60:02d}m" if s >= 3600 else f"{s // 60}m{s % 60:02d}s" if s >= 60 else f"{s}s"


class StopRequest:
    """Set by SIGINT/SIGTERM; the driver polls it between steps and stops cleanly.

    A second signal while stopping raises ``KeyboardInterrupt`` at once.
    """

    def __init__(self):
        self.signal: int | None = None
        self._old = {}

    def __call__(self) -> bool:
        return self.signal is not None

    def _handler(self, signum, _frame):
        if self.signal is not None:
            raise KeyboardInterrupt
        self.signal = signum
        sys.stderr.write(f"\nbeachsim: {signal.Signals(signum).name} received: stopping after the current step "
                         "(again to abort)\n")

    def __enter__(self):
        for s in (signal.SIGINT, signal.SIGTERM):
            try:
                self._old[s] = signal.signal(s, self._handler)
            except ValueError:  # not in the main thread: no handlers, no clean stop
                pass
        return self

    def __exit__(self, *exc):
        for s, h in self._old.items():
            signal.signal(s, h)
        return False


# ------------------------------------------------------------------ commands
def _load(args):
    from beachsim.scenarios import load_scene

    return load_scene(args.scene, args.set or [], seed=getattr(args, "seed", None))


def cmd_validate(args) -> int:
    sc = _load(args)
    where = sc.path if sc.path is not None else sc.name
    extra = f" with {len(sc.overrides)} override(s)" if sc.overrides else ""
    print(f"{where}: valid {sc.kind} scene{extra}")
    for line in _scene_summary(sc):
        print("  " + line)
    return EXIT_OK


def _scene_summary(sc) -> list[str]:
    c = sc.config
    if sc.kind == "beach":
        d, t = c["domain"], c["time"]
        n = c["initial"]["count"]
        return [f"processes: {', '.join(c['processes'])}",
                f"domain: {d['length']:g} m in {d['n_cells']} cells; {n} initial pebbles; seed {c['seed']}",
                f"time: t_end={t['t_end']:g}, dt={t['dt']:g} ({math.ceil(t['t_end'] / t['dt'] - 1e-9)} steps, "
                f"{t['splitting']} splitting), output every {t['output_every']} steps"]
    lines = [f"experiment: {sc.kind}"]
    if "pebbles" in c:
        lines.append(f"{len(c['pebbles']['y0'])} trajectories, friction law {c['friction']['law']}")
    if "sweep" in c:
        lines.append(f"sigmas {c['sweep']['sigmas']}, {c['sweep']['n_seeds']} seeds, seed {c['experiment']['seed']}")
    return lines


def _default_out(name: str) -> Path:
    return Path("outputs") / f"{name}.nc"


def cmd_run(args) -> int:
    from beachsim.scenarios import run_experiment

    sc = _load(args)  # validates: nothing is written before this succeeds
    out = Path(args.out) if args.out else _default_out(sc.name)
    if out.exists() and out.is_dir():
        raise InvalidInput(f"--out {str(out)!r} is a directory; give a file name such as {out / (sc.name + '.nc')}")
    progress = Progress(enabled=not args.quiet and sys.stderr.isatty())
    t0 = time.monotonic()
    with StopRequest() as stop:
        try:
            if sc.kind == "beach":
                ds = _run_beach(sc, out, progress, stop)
            else:
                ds = run_experiment(sc, progress=lambda d, n: progress(d, n), stop=stop)
                _write_atomic(ds, out)
        finally:
            progress.close()
    wall = time.monotonic() - t0
    print(f"wrote {out}")
    for line in run_summary(ds, sc, wall):
        print("  " + line)
    if args.plot:
        from beachsim.plots.output import plot_file

        for p in plot_file(out, args.figures):
            print(f"wrote {p}")
    if stop():
        print(f"beachsim: run interrupted by {signal.Signals(stop.signal).name}; {out} holds the output up to the "
              "last completed output time (global attribute interrupted = 1)", file=sys.stderr)
        return EXIT_ERROR
    return EXIT_OK


def _write_atomic(ds, out: Path) -> None:
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(out.name + ".part")
    ds.to_netcdf(tmp)
    os.replace(tmp, out)


class _BeachMonitor:
    """The ``stop`` callable handed to the beach driver, which calls it once before every step.

    Besides answering the stop request it draws the progress bar: the k-th
    call comes after k - 1 completed steps (the driver has no progress hook).
    """

    def __init__(self, beach, progress: Progress, stop: StopRequest):
        t = beach.config["time"]
        self.beach, self.progress, self.stop = beach, progress, stop
        self.dt = t["dt"]
        self.n_steps = max(1, int(math.ceil(t["t_end"] / self.dt - 1e-9)))
        self.calls = 0

    def _alive(self) -> int:
        from beachsim.model.state import ACTIVE

        st = self.beach.state
        return int(np.count_nonzero(st.status[:st.n] == ACTIVE))

    def __call__(self) -> bool:
        done = self.calls
        self.calls += 1
        self.progress(done, self.n_steps, t=done * self.dt, alive=self._alive if self.beach.state else None)
        return self.stop()

    def finish(self) -> None:
        self.progress(self.n_steps, self.n_steps, t=self.n_steps * self.dt,
                      alive=self._alive if self.beach.state else None, force=True)


def _run_beach(sc, out: Path, progress, stop):
    try:
        from beachsim.model import Beach
    except ImportError as e:
        raise InvalidInput(f"{sc.name}: beach scenes need the beach model (beachsim.model): {e}") from None
    beach = Beach(sc.config, source=str(sc.path or sc.name))
    out.parent.mkdir(parents=True, exist_ok=True)
    mon = _BeachMonitor(beach, progress, stop)
    ds = beach.run(out, stop=mon)
    if not stop():
        mon.finish()
    ds.attrs.setdefault("scene", sc.name)
    return ds


def run_summary(ds, sc, wall: float) -> list[str]:
    """A few lines describing a finished run (what ``beachsim run`` prints)."""
    a = ds.attrs
    stopped = int(a.get("interrupted", 0)) or a.get("run_status") == "interrupted"
    lines = [f"scene {sc.name} ({sc.kind}), seed {a.get('seed', '?')}, wall time {wall:.1f} s"
             + (", INTERRUPTED" if stopped else "")]
    if sc.kind == "beach":
        t = ds.time.values
        lines.append(f"{t.size} output times, t = {t[0]:g} .. {t[-1]:g}")
        last = ds.isel(time=-1)
        procs = str(a.get("processes", "supply export abrasion")).split()
        if "total_count" in ds:
            extra = [f"{lab} {int(last[v])}" for v, lab, proc in (("supplied_count", "supplied", "supply"),
                                                                   ("exported_count", "exported", "export"),
                                                                   ("sand_count", "ground to sand", "abrasion"))
                     if v in ds and proc in procs]
            lines.append(f"pebbles: {int(ds.total_count[0])} at start, {int(last.total_count)} at end"
                         + (f" ({', '.join(extra)})" if extra else ""))
        if "mean_length" in ds and "count" in ds:
            from beachsim.plots._common import count_weighted_mean, zone_masks

            ml = count_weighted_mean(ds, "mean_length")
            lines.append(f"domain mean length: {float(ml[0]):.3g} mm -> {float(ml[-1]):.3g} mm")
            vals = []
            for _, mask in zone_masks(ds, 3):
                w = last["count"].values[mask]
                v = last["mean_length"].values[mask]
                ok = np.isfinite(v) & (w > 0)
                vals.append(f"{np.sum(w[ok] * v[ok]) / np.sum(w[ok]):.3g}" if ok.any() else "-")
            lines.append(f"final mean length seaward / middle / landward third: {' / '.join(vals)} mm")
        procs = str(a.get("processes", "abrasion export")).split()
        vols = [f"{lab} {float(last[v]):.4g}" for v, lab, proc in (("total_volume", "pebbles", None),
                                                                    ("total_sand_volume", "sand", "abrasion"),
                                                                    ("exported_volume", "exported", "export"))
                if v in ds and (proc is None or proc in procs)]
        if vols:
            lines.append(f"volume at end (mm3): {', '.join(vols)}")
        if "volume_balance" in ds and "total_volume" in ds:
            ref = float(ds.total_volume[0]) + (float(np.abs(ds["supplied_volume"]).max()) if "supplied_volume" in ds
                                               else 0.0)
            if ref > 0:
                lines.append(f"volume balance: max |pebbles + sand + exported - initial - supplied| = "
                             f"{float(np.abs(ds.volume_balance).max()) / ref:.2g} of initial + supplied")
    else:
        if "run" in ds.dims:
            st = [str(s) for s in ds["status"].values] if "status" in ds else []
            ends = ", ".join(f"{r}: ({float(ds.y1[i, int(ds.n_samples[i]) - 1]):.3f}, "
                             f"{float(ds.y2[i, int(ds.n_samples[i]) - 1]):.3f})"
                             + (f" {st[i]}" if st else "") for i, r in enumerate(ds.run.values))
            lines.append(f"friction {a.get('law')}: nu_s={float(a.get('nu_s', 0)):.4g}, nu_r={float(a.get('nu_r', 0)):.4g}")
            lines.append(f"final (y1, y2): {ends}")
        if "sigma" in ds.dims and "metric" in ds:
            lines.append(f"friction {a.get('law')}: nu_s={float(a.get('nu_s', 0)):.4g}, "
                         f"nu_r={float(a.get('nu_r', 0)):.4g}; measure at tau = {float(a.get('tau', np.nan)):g}")
            with np.errstate(all="ignore"):
                med = np.nanmedian(ds["metric"].values, axis=1)
                surv = np.nanmedian(ds["n_reached"].values, axis=1)
            lines.append("sigma: " + ", ".join(f"{s:g}: {m:.3g} ({int(n)} left)"
                                               for s, m, n in zip(ds.sigma.values, med, surv)))
    return lines


def cmd_list(args) -> int:
    from beachsim.scenarios import list_scenes, scenario_dir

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


def cmd_plot(args) -> int:
    import matplotlib

    matplotlib.use("Agg")
    from beachsim.plots.output import plot_file

    p = _open_checked(args.file)
    try:
        written = plot_file(p, args.out)
    except (OSError, ValueError) as e:
        raise InvalidInput(f"{p}: {e}") from e
    for f in written:
        print(f"wrote {f}")
    return EXIT_OK


def cmd_compare(args) -> int:
    import matplotlib

    matplotlib.use("Agg")
    import xarray as xr

    from beachsim.plots import compare as cmp

    if len(args.files) < 2:
        raise InvalidInput(f"compare needs at least two files; got {len(args.files)}")
    paths = [_open_checked(f) for f in args.files]
    dss = []
    for p in paths:
        try:
            with xr.open_dataset(p) as d:
                dss.append(d.load())
        except (OSError, ValueError) as e:
            raise InvalidInput(f"{p}: cannot read as netCDF: {e}") from e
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


def cmd_paper_figures(args) -> int:
    import matplotlib

    matplotlib.use("Agg")
    from beachsim import paper_figures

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
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    from beachsim.pde.compare import compare_with_box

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
    clean = ds.copy()
    # netCDF attributes must be numbers or strings
    clean.attrs = {k: (v if isinstance(v, (int, float, str)) else str(v)) for k, v in ds.attrs.items()}
    _write_atomic(clean, nc)
    fig = Figure(figsize=(5.5, 5), constrained_layout=True)
    ax = fig.subplots()
    for model, style in (("pde", dict(color="C0", lw=2.0)), ("box", dict(color="C3", lw=1.5, ls="--"))):
        sel = ds.sel(model=model)
        ok = np.isfinite(sel.y1.values)
        ax.plot(sel.y1.values[ok], sel.y2.values[ok], label="Bloore PDE" if model == "pde" else "box equations",
                **style)
    ax.plot([0, 1], [0, 1], color="0.6", lw=0.8)
    ax.plot([0, 1], [1, 1], color="0.6", lw=0.8)
    ax.set(xlabel="y1 = u1/u3", ylabel="y2 = u2/u3",
           title=f"PDE (L = {args.degree}) vs box, b = {ds.attrs['b']:g}, c = {ds.attrs['c']:g}")
    ax.legend(loc="lower right")
    png = out / f"{stem}.png"
    fig.savefig(png, dpi=110)
    print(f"wrote {nc}")
    print(f"wrote {png}")
    print(f"  largest distance of the PDE path from the box path in (y1, y2): {ds.attrs['path_distance']:.3g}")
    print(f"  max |PDE - box| at equal times: y1 {ds.attrs['max_abs_d_y1']:.3g}, y2 {ds.attrs['max_abs_d_y2']:.3g}")
    return EXIT_OK


def cmd_schema(args) -> int:
    from beachsim.scenarios import schema_markdown, update_doc

    if args.update_doc:
        changed = update_doc(_open_checked(args.update_doc))
        print(f"{'updated' if changed else 'up to date'}: {args.update_doc}")
        return EXIT_OK
    sys.stdout.write(schema_markdown(experiment=args.experiment))
    return EXIT_OK


# ------------------------------------------------------------------ parser and main
def build_parser() -> argparse.ArgumentParser:
    from beachsim import __version__

    p = argparse.ArgumentParser(prog="beachsim", description="Pebble size and shape on shingle beaches "
                                "(Domokos & Gibbons box equations): run scenes, plot and compare outputs.")
    p.add_argument("--version", action="version", version=f"beachsim {__version__}")
    p.add_argument("--debug", action="store_true", help="show the traceback of an error")
    sub = p.add_subparsers(dest="command", metavar="COMMAND", required=True)

    def add_set(sp):
        sp.add_argument("--set", action="append", metavar="KEY=VALUE",
                        help="override a scene key, e.g. --set abrasion.rate=2.0 (repeatable; validated)")

    r = sub.add_parser("run", help="validate and run a scene, writing netCDF")
    r.add_argument("scene", help="shipped scene name (see 'beachsim list') or a TOML file")
    r.add_argument("--out", help="output file (default outputs/<scene>.nc)")
    r.add_argument("--seed", type=int, help="replace the scene's seed")
    add_set(r)
    r.add_argument("--quiet", action="store_true", help="no progress bar")
    r.add_argument("--plot", action="store_true", help="also write the run's figures")
    r.add_argument("--figures", help="directory of the --plot figures (default: figures/ next to the output)")
    r.set_defaults(func=cmd_run)

    v = sub.add_parser("validate", help="check a scene without running it")
    v.add_argument("scene")
    add_set(v)
    v.set_defaults(func=cmd_validate)

    ls = sub.add_parser("list", help="the shipped scenes, one line each")
    ls.set_defaults(func=cmd_list)

    pl = sub.add_parser("plot", help="figures of an output file")
    pl.add_argument("file", help="a netCDF file written by 'beachsim run'")
    pl.add_argument("--out", help="output directory (default: figures/ next to the file)")
    pl.set_defaults(func=cmd_plot)

    c = sub.add_parser("compare", help="several beach runs side by side")
    c.add_argument("files", nargs="+", metavar="FILE.nc")
    c.add_argument("--labels", nargs="+", help="one label per file (default: the file names)")
    c.add_argument("--out", help="output directory (default outputs/figures)")
    c.set_defaults(func=cmd_compare)

    pf = sub.add_parser("paper-figures", help="regenerate the paper's figures")
    pf.add_argument("--out", default=str(Path("outputs") / "figures"), help="output directory")
    pf.add_argument("--only", nargs="+", metavar="NAME", help="only these figures (e.g. fig1 fig5a)")
    pf.add_argument("--quick", action="store_true", help="smaller multi-body runs (fewer seeds and steps)")
    pf.set_defaults(func=cmd_paper_figures)

    pd = sub.add_parser("pde", help="Bloore's PDE vs the box equations on one ellipsoid")
    pd.add_argument("--axes", nargs=3, type=float, required=True, metavar=("A1", "A2", "A3"),
                    help="ellipsoid semi-axes, mm")
    pd.add_argument("--abrader", nargs=3, type=float, metavar=("Z1", "Z2", "Z3"),
                    help="abrader box: ratios z1 <= z2 <= 1 and size z3 (mm)")
    pd.add_argument("--b", type=float, help="Bloore coefficient b (mm), with --c")
    pd.add_argument("--c", type=float, help="Bloore coefficient c (mm^2), with --b")
    pd.add_argument("--nu-s", type=float, default=0.0, help="sliding friction (mm per time unit)")
    pd.add_argument("--nu-r", type=float, default=0.0, help="rolling friction (mm per time unit)")
    pd.add_argument("--law", choices=["friction10", "friction_multi"], default=None)
    pd.add_argument("--n", type=float, default=None, help="friction exponent of the PDE law")
    pd.add_argument("--degree", type=int, default=32, help="spherical-harmonic degree L (16 to 64)")
    pd.add_argument("--dt-factor", type=float, default=0.01, help="time-step parameter")
    pd.add_argument("--stop-fraction", type=float, default=0.02, help="stop at this fraction of the size")
    pd.add_argument("--out", default=str(Path("outputs") / "pde"), help="output directory")
    pd.set_defaults(func=cmd_pde)

    s = sub.add_parser("schema", help="print the scene schema as Markdown")
    s.add_argument("--experiment", action="store_true", help="the experiment-scene schema instead")
    s.add_argument("--update-doc", metavar="FILE", help="rewrite the generated blocks of FILE "
                   "(docs/scenarios.md) from the schemas and the shipped scenes")
    s.set_defaults(func=cmd_schema)
    return p


def _is_invalid_input(e: BaseException) -> bool:
    from beachsim.scenarios import ScenarioError

    return isinstance(e, (InvalidInput, ScenarioError)) or type(e).__name__ == "ConfigError"


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``beachsim`` console script; returns the exit code."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as e:  # argparse: --help/--version exit 0, bad arguments exit 2
        return int(e.code or 0)
    try:
        return args.func(args)
    except BrokenPipeError:  # output piped into e.g. head: not an error worth a message
        sys.stdout = open(os.devnull, "w")
        return EXIT_ERROR
    except KeyboardInterrupt:
        print("beachsim: aborted", file=sys.stderr)
        if args.debug:
            traceback.print_exc()
        return EXIT_ERROR
    except Exception as e:  # noqa: BLE001 - the CLI's one place that turns errors into exit codes
        code = EXIT_INVALID if _is_invalid_input(e) else EXIT_ERROR
        if args.debug:
            traceback.print_exc()
        kind = "invalid input" if code == EXIT_INVALID else "error"
        msg = " ".join(str(e).split()) or type(e).__name__
        print(f"beachsim: {kind}: {msg}" + ("" if args.debug else "  (--debug shows the traceback)"
                                            if code == EXIT_ERROR else ""), file=sys.stderr)
        return code


if __name__ == "__main__":
    sys.exit(main())
