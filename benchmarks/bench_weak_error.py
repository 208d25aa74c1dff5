"""Weak error of distribution statistics against the step and against cost (issue 7, benchmark 2).

Part 1, the multi-body process (``beachsim.multibody.process``). Its ``dt -> 0`` limit is
deterministic: the random order of the pair updates averages out and every
pebble is abraded by the mean of the others, :func:`beachsim.multibody.mean_field.mean_field_limit`
(DOP853, rtol 1e-10). The weak error of a statistic ``f`` of the population is
``E[f(process at T)] - f(limit at T)``, estimated over seeds with its standard
error; statistics are the means of ``y1``, ``y2`` and of the length ``2 u3``
(mm) over the pebbles in the process, their number, and the 1D Wasserstein
distance ``W1`` between the pooled (over seeds) distribution of each and the
limit's. The process is run to population time ``T`` in up to four calls of
``simulate`` (restarting from the surviving pebbles with a child seed: the
process is Markov in its pebbles, so the law is unchanged), stopping within
one step of ``T``; each run is compared with the limit at the time it reached.

Part 2, the beach model (``beachsim.beach``): the same statistics per run
against the step and the splitting scheme (Lie, Strang) on small versions of
the shipped scenes, the reference being the same scene at a much smaller step
(the model's ``dt -> 0`` limit has no closed form: transport is a diffusion).

``run(quick)`` returns the Markdown section; figures go to ``docs/figures/``.
"""
from __future__ import annotations

import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.stats import wasserstein_distance

from beachsim.config import accuracy
from beachsim.multibody import mean_field
from beachsim.scenes import measure
from beachsim.beach.schema import beach_time_step
from beachsim.paper import runners

from beachsim.box import flows

from beachsim import multibody
from beachsim.multibody.experiments import initial_population

ROOT = Path(__file__).resolve().parent.parent
FIG_DIR = ROOT / "docs" / "figures"
STATS = ("mean_y1", "mean_y2", "mean_length", "count")


# --------------------------------------------------------------------------- multi-body process
@dataclass
class MarkovCase:
    """A population, its process parameters and the population times at which it is compared."""

    name: str
    short: str
    y0: np.ndarray
    kw: dict
    horizons: tuple
    mf: dict = field(default_factory=dict)  # the mean-field keyword arguments


def markov_cases() -> list[MarkovCase]:
    ns, nr = flows.critical_friction(0.5, 0.8)
    return [
        MarkovCase("collisional, spread population (N = 64)", "collisional",
                   initial_population(64, center=(0.3, 0.6), shape_spread=0.05, log_size_spread=0.1, seed=0),
                   dict(law="none"), (0.15, 0.7), dict(law="none")),
        MarkovCase("friction10 critical for (0.5, 0.8), Fig. 8 start (N = 64)", "friction, Fig. 8 start",
                   initial_population(64, seed=0),
                   dict(nu_s=ns, nu_r=nr), (0.3, 0.7), dict(nu_s=ns, nu_r=nr)),
    ]


def process_at(y0, t_target: float, *, dt: float, seed, max_calls: int = 4, **kw):
    """The multi-body process from ``y0`` run to population time ``t_target`` (within about one step).

    Returns ``(u, t_reached, n_updates)``: ``(N, 3)`` half-axes of the pebbles
    in the process (NaN rows for those that left), the population time reached
    and the number of pair updates done. Relative steps (the default) change
    as the pebbles shrink, so the number of updates is estimated, 90 % of it
    run, and the rest estimated again; each call has its own child seed.
    """
    ss = seed if isinstance(seed, np.random.SeedSequence) else np.random.SeedSequence(seed)
    y = np.array(y0, dtype=float)
    ids = np.arange(len(y))
    t = 0.0
    updates = 0
    relative = kw.get("dt_mode", "relative") == "relative"
    for call, child in enumerate(ss.spawn(max_calls)):
        n = len(y)
        if n < 2:
            break
        g = float(np.exp(np.mean(np.log(y[:, 2])))) if relative else 1.0
        est = (t_target - t) / (2.0 * dt * g / n)  # pair updates still needed
        if est < 0.5:
            break
        n_steps = max(1, int(round(est * (0.9 if call == 0 else 1.0))))
        ds = multibody.simulate(y, n_steps=n_steps, dt=dt, seed=child, record_every=n_steps, **kw)
        alive = ds["left_reason"].values == multibody.IN_PROCESS
        t += float(ds["time"].values[-1])
        updates += int(ds.attrs["n_steps_done"])
        yy = np.column_stack([ds["final_y1"].values, ds["final_y2"].values, ds["final_y3"].values])
        ids, y = ids[alive], yy[alive]
    u = np.full((len(y0), 3), np.nan)
    u[ids] = np.column_stack([y[:, 0] * y[:, 2], y[:, 1] * y[:, 2], y[:, 2]])
    return u, t, updates


def _columns(u):
    """``(y1, y2, length)`` of the finite rows of ``u`` (mm)."""
    v = np.sort(u[np.isfinite(u).all(axis=1)], axis=1)
    return v[:, 0] / v[:, 2], v[:, 1] / v[:, 2], 2.0 * v[:, 2]


def weak_errors(samples, refs) -> dict:
    """Weak errors of :data:`STATS` (mean over runs, standard error) and pooled ``W1`` of y1, y2, length.

    ``samples`` and ``refs`` are lists of ``(N, 3)`` half-axis arrays (NaN rows
    = not in the process), run ``k`` paired with reference ``k``.
    """
    d = np.array([[mean_field.population_statistics(a)[s] - mean_field.population_statistics(b)[s] for s in STATS]
                  for a, b in zip(samples, refs)], dtype=float)
    m = len(samples)
    out = {}
    for i, s in enumerate(STATS):
        col = d[:, i]
        ok = np.isfinite(col)
        out[s] = (float(np.mean(col[ok])) if ok.any() else np.nan,
                  float(np.std(col[ok], ddof=1) / np.sqrt(ok.sum())) if ok.sum() > 1 else np.nan)
    pa = [np.concatenate(c) for c in zip(*[_columns(a) for a in samples])]
    pb = [np.concatenate(c) for c in zip(*[_columns(b) for b in refs])]
    for name, a, b in zip(("W1_y1", "W1_y2", "W1_length"), pa, pb):
        out[name] = float(wasserstein_distance(a, b)) if a.size and b.size else np.nan
    out["n_runs"] = m
    return out


def markov_weak_error(case: MarkovCase, t_target: float, dt: float, seeds, **kw) -> dict:
    """Weak errors of the process against its mean-field limit at ``t_target``, and the cost per run."""
    runs = []
    wall = 0.0
    for s in seeds:
        t0 = time.perf_counter()
        runs.append(process_at(case.y0, t_target, dt=dt, seed=s, **case.kw, **kw))
        wall += time.perf_counter() - t0
    ts = np.array([r[1] for r in runs])
    order = np.argsort(ts)
    ref = mean_field.mean_field_limit(case.y0, ts[order], **case.mf)
    refs = [None] * len(runs)
    for i, k in enumerate(order):
        refs[k] = ref["u"][i]
    out = weak_errors([r[0] for r in runs], refs)
    out["wall_ms"] = 1e3 * wall / len(runs)
    out["updates"] = float(np.mean([r[2] for r in runs]))
    return out


def observed_order(dts, errs, ses, min_snr: float = 3.0, dt_max: float = 1e-3) -> float:
    """Least-squares slope of ``log|err|`` against ``log dt`` over the points resolved above the noise.

    Only steps ``<= dt_max`` count (coarser ones are outside the asymptotic range: pebbles vanish early).
    """
    dts, errs, ses = (np.asarray(a, dtype=float) for a in (dts, errs, ses))
    ok = np.isfinite(errs) & (np.abs(errs) > min_snr * ses) & (dts <= dt_max)
    if ok.sum() < 2:
        return float("nan")
    return float(np.polyfit(np.log(dts[ok]), np.log(np.abs(errs[ok])), 1)[0])


def _fmt(v, se=None):
    if v is None or not np.isfinite(v):
        return "-"
    if se is None or not np.isfinite(se):
        return f"{v:.2e}"
    return f"{v:+.2e} ± {2 * se:.1e}"


def _markov_part(quick: bool, plt) -> tuple[list[str], dict]:
    dts = [1e-2, 3e-3, 1e-3, 3e-4, 1e-4] if quick else [1e-2, 3e-3, 1e-3, 3e-4, 1e-4, 3e-5, 1e-5]
    seeds = range(16) if quick else range(64)
    cases = markov_cases()
    # warm-up: compile the process and the mean-field kernels outside the timings
    for scheme in ("euler", "rk4"):
        process_at(cases[0].y0, 0.01, dt=1e-3, seed=0, scheme=scheme, **cases[0].kw)
    mean_field.mean_field_limit(cases[0].y0, [0.01], **cases[0].mf)
    results = {}
    lines = []
    panels = [(c, T) for c in cases for T in c.horizons]
    fig, axes = plt.subplots(3, len(panels), figsize=(4.2 * len(panels), 10.5))
    colors = {"euler": "C0", "rk4": "C3"}
    for col, (case, T) in enumerate(panels):
        lim = mean_field.mean_field_limit(case.y0, [T], **case.mf)
        n_lim = int(lim["alive"][0].sum())
        len_lim = mean_field.population_statistics(lim["u"][0])["mean_length"]
        head = (f"**{case.name}, population time T = {T}** (limit: {n_lim} of {len(case.y0)} pebbles still in "
                f"the process at T, mean length {len_lim:.2f} mm; {len(seeds)} seeds)")
        lines += [head, "", "| scheme | relative dt | weak err mean y1 | mean y2 | mean length (mm) | pebbles | "
                  "W1 y1 | W1 y2 | W1 length (mm) | pair updates / run | wall ms / run |",
                  "|---|---|---|---|---|---|---|---|---|---|---|"]
        for scheme, mk in (("euler", "o-"), ("rk4", "s--")):
            rows = []
            for dt in dts:
                r = markov_weak_error(case, T, dt, seeds, scheme=scheme)
                results[(case.name, T, scheme, dt)] = r
                rows.append(r)
                lines.append(f"| {scheme} | {dt:g} | {_fmt(*r['mean_y1'])} | {_fmt(*r['mean_y2'])} | "
                             f"{_fmt(*r['mean_length'])} | {_fmt(*r['count'])} | {_fmt(r['W1_y1'])} | "
                             f"{_fmt(r['W1_y2'])} | {_fmt(r['W1_length'])} | {r['updates']:,.0f} | "
                             f"{r['wall_ms']:.1f} |")
            e = np.array([r["mean_y1"][0] for r in rows])
            s = np.array([r["mean_y1"][1] for r in rows])
            order = observed_order(dts, e, s)
            results[(case.name, T, scheme, "order")] = order
            c = colors[scheme]
            axes[0, col].errorbar(dts, np.abs(e), yerr=2 * s, fmt=mk, color=c, capsize=2,
                                  label=f"{scheme}: mean y1 (order {order:.2f})")
            axes[0, col].plot(dts, [r["W1_y1"] for r in rows], mk[0] + ":", color=c, alpha=0.5, mfc="none",
                              label=f"{scheme}: W1 of y1")
            el = np.array([r["mean_length"][0] for r in rows]) / len_lim
            sl = np.array([r["mean_length"][1] for r in rows]) / len_lim
            ec = np.array([r["count"][0] for r in rows]) / len(case.y0)
            axes[1, col].errorbar(dts, np.abs(el), yerr=2 * sl, fmt=mk, color=c, capsize=2,
                                  label=f"{scheme}: mean length / limit")
            axes[1, col].plot(dts, np.abs(ec), mk[0] + ":", color=c, mfc="none", label=f"{scheme}: pebbles / N")
            axes[2, col].errorbar([r["updates"] for r in rows], np.abs(e), yerr=2 * s, fmt=mk, color=c,
                                  capsize=2, label=scheme)
        lines += ["", "Observed order of the weak error of mean y1 (fit over the steps <= 1e-3 where it is "
                      "resolved above 3 standard errors; nan: fewer than two such steps): " + ", ".join(
                          f"{sch} {results[(case.name, T, sch, 'order')]:.2f}" for sch in ("euler", "rk4")), ""]
        ref = abs(results[(case.name, T, "euler", dts[2])]["mean_y1"][0]) / dts[2]
        axes[0, col].plot(dts, ref * np.array(dts), "k:", lw=0.8, label="slope 1")
        axes[0, col].set_title(f"{case.short}, T = {T}\n({n_lim} of {len(case.y0)} left in the limit)", fontsize=9)
        for row, (xl, yl) in enumerate((("relative dt (time/mm)", "|weak error| (± 2 SE)"),
                                        ("relative dt (time/mm)", "|relative weak error|"),
                                        ("pair updates per run", "|weak error of mean y1|"))):
            ax = axes[row, col]
            ax.set_xscale("log")
            ax.set_yscale("log")
            ax.set_xlabel(xl)
            if col == 0:
                ax.set_ylabel(yl)
            ax.grid(True, which="both", alpha=0.3)
            ax.legend(fontsize=6)
    fig.suptitle("Multi-body process: weak error against the mean-field (dt -> 0) limit, and against cost")
    fig.tight_layout()
    path = FIG_DIR / "weak_error_markov.png"
    fig.savefig(path, dpi=85)
    plt.close(fig)

    # sub-step limit: only updates that would change a half-axis by more than max_rel_change are split
    mr_lines = ["**Sub-step limit `max_rel_change`** (Euler; split updates happen at coarse steps and, at any "
                "step, for pebbles near extinction)", "",
                "| case | T | relative dt | max_rel_change | weak err mean y1 | mean length (mm) | pebbles | "
                "wall ms / run |", "|---|---|---|---|---|---|---|---|"]
    for case in cases:
        for T, dt in ((case.horizons[0], 1e-2), (case.horizons[0], 3e-3), (case.horizons[1], 1e-4)):
            for mr in (0.3, 0.1, 0.03):
                r = markov_weak_error(case, T, dt, seeds, max_rel_change=mr)
                results[(case.name, T, "euler-mr", dt, mr)] = r
                mr_lines.append(f"| {case.short} | {T} | {dt:g} | {mr} | {_fmt(*r['mean_y1'])} | "
                                f"{_fmt(*r['mean_length'])} | {_fmt(*r['count'])} | {r['wall_ms']:.1f} |")
    out = ["### Multi-body process", "",
           "Weak error = mean over seeds of (statistic of the process at T) - (statistic of the mean-field limit "
           "at the same T), ± 2 standard errors; W1 = Wasserstein distance between the process's distribution "
           "pooled over seeds and the limit's. Relative dt in time/mm (`dt_mode=\"relative\"`, the default); "
           "`max_rel_change = 0.1` unless noted. Cost: pair updates and wall time per run (compiled, warm; the "
           "wall time includes the dataset of each `simulate` call, which dominates small runs).", "",
           f"![weak error, multi-body](figures/{path.name})", ""] + lines + mr_lines + [""]
    return out, results


# --------------------------------------------------------------------------- beach model
BEACH_SCENES = ("combined", "pure_abrasion", "pure_transport", "shape_grading", "supply_and_export")
BEACH_STATS = measure.BEACH_STATS
beach_scene = measure.shipped_beach_scene
beach_sample = measure.beach_final_pebbles
beach_statistics = measure.beach_statistics
beach_weak_errors = measure.paired_weak_errors


def _beach_part(quick: bool, plt) -> tuple[list[str], dict]:
    scenes = ("combined", "pure_transport", "supply_and_export") if quick else BEACH_SCENES
    dts = [0.04, 0.02, 0.01] if quick else [0.04, 0.02, 0.01, 0.005]
    dt_ref = 0.0025 if quick else 0.00125
    seeds = range(3) if quick else range(6)
    scale = 0.05 if quick else 0.1
    results = {}
    lines = ["### Beach model", "",
             f"Each shipped scene with {scale:g} of its pebbles (initial count and supply rate; the in-cell "
             "pairing makes the law of a pebble independent of the count) and its own end time; weak error = "
             "mean over seeds of (statistic at t_end) - (same seed at the reference step), ± 2 standard errors "
             f"(same seed = same initial population). Reference: Strang, Euler pair steps, dt = {dt_ref:g}; "
             f"its own error is about the difference to dt = {2 * dt_ref:g} (row marked ref/2). Statistics over "
             "the active pebbles: mean y1, mean y2, mean length (mm), count, mean position x (m), grading = "
             "corr(x, ln length); W1 on the pooled y1, length (mm) and x (m). `max_rel_change` is the scene's. "
             "Cost: wall seconds per run (compiled, warm), and steps. Rows with the walk noise `two_point` "
             "(`transport.noise`: increments +-1 instead of normal ones, the simplified weak Euler scheme) are "
             "against the same (normal-increment) reference.", "",
             "![weak error, beach](figures/weak_error_beach.png)", ""]
    # warm-up (compilation) outside the timings
    beach_sample(beach_scene("combined", scale=0.01, seed=0, settings={"time.dt": 0.05}, t_end=0.1))
    fig, axes = plt.subplots(2, len(scenes), figsize=(4.0 * len(scenes), 7.2), squeeze=False)
    for col, name in enumerate(scenes):
        refs, wall_ref = [], 0.0
        for sd in seeds:
            smp, w = beach_sample(beach_scene(name, scale=scale, seed=sd, settings={
                "time.dt": dt_ref, "time.splitting": "strang", "abrasion.scheme": "euler"}))
            refs.append(smp)
            wall_ref += w
        n_ref = np.mean([r["x"].size for r in refs])
        lines += [f"**{name}** (reference: {n_ref:.0f} pebbles at t_end, {wall_ref / len(seeds):.2f} s per run)", "",
                  "| splitting | scheme | dt | mean y1 | mean y2 | mean length (mm) | count | mean x (m) | grading | "
                  "W1 y1 | W1 length (mm) | W1 x (m) | wall s / run |", "|---" * 13 + "|"]
        variants = [(sp, "euler", dt, "gaussian") for sp in ("lie", "strang") for dt in dts + [2 * dt_ref]]
        variants += [("strang", "rk4", dts[-1], "gaussian"), ("strang", "rk4", dts[1], "gaussian")]
        if "transport" in beach_scene(name, scale=scale, seed=0, settings={}).get("processes", []):
            variants += [("strang", "euler", dt, "two_point") for dt in dts]
        for sp, sch, dt, noise in variants:
            smps, wall = [], 0.0
            for sd in seeds:
                smp, w = beach_sample(beach_scene(name, scale=scale, seed=sd, settings={
                    "time.dt": dt, "time.splitting": sp, "abrasion.scheme": sch, "transport.noise": noise}))
                smps.append(smp)
                wall += w
            r = beach_weak_errors(smps, refs)
            r["wall_s"] = wall / len(seeds)
            results[(name, sp, sch, dt) + (() if noise == "gaussian" else (noise,))] = r
            tag = " (ref/2)" if dt == 2 * dt_ref else ""
            tag += ", two-point walk" if noise == "two_point" else ""
            lines.append(f"| {sp} | {sch} | {dt:g}{tag} | {_fmt(*r['mean_y1'])} | {_fmt(*r['mean_y2'])} | "
                         f"{_fmt(*r['mean_length'])} | {_fmt(*r['count'])} | {_fmt(*r['mean_x'])} | "
                         f"{_fmt(*r['grading'])} | {_fmt(r['W1_y1'])} | {_fmt(r['W1_length'])} | {_fmt(r['W1_x'])} | "
                         f"{r['wall_s']:.2f} |")
        lines.append("")
        # the statistic each scene is about: shapes, survivors, grading, positions
        key, scale_by = {"pure_abrasion": ("count", n_ref), "pure_transport": ("grading", 1.0),
                         "shape_grading": ("mean_x", 1.0)}.get(name, ("mean_y1", 1.0))
        label = {"count": "count / reference count", "grading": "grading corr(x, ln length)",
                 "mean_x": "mean x (m)", "mean_y1": "mean y1"}[key]
        ds_ = np.array(dts + [2 * dt_ref])
        for k, (sp, mk, c) in enumerate((("lie", "o-", "C0"), ("strang", "s--", "C3"))):
            rr = [results[(name, sp, "euler", dt)] for dt in ds_]
            e = np.array([r[key][0] for r in rr]) / scale_by
            s_ = np.array([r[key][1] for r in rr]) / scale_by
            shift = 1.04 if k else 1 / 1.04  # side by side, so the error bars do not hide each other
            axes[0, col].errorbar(ds_ * shift, e, yerr=2 * s_, fmt=mk, color=c, capsize=2, label=sp)
            axes[1, col].errorbar([r["wall_s"] for r in rr], e, yerr=2 * s_, fmt=mk, color=c, capsize=2,
                                  label=sp)
        axes[0, col].set_title(f"{name}\nweak error of {label}", fontsize=9)
        for row, xl in enumerate(("dt (model time)", "wall s per run")):
            ax = axes[row, col]
            ax.set_xscale("log")
            ax.axhline(0.0, color="k", lw=0.6)
            ax.xaxis.set_minor_formatter(plt.NullFormatter())
            ax.set_xlabel(xl)
            ax.grid(True, which="both", alpha=0.3)
            ax.legend(fontsize=7)
        axes[0, col].set_xticks(ds_, [f"{d:g}" for d in ds_], fontsize=7)
        axes[0, col].minorticks_off()
    axes[0, 0].set_ylabel("weak error against the reference step (± 2 SE)")
    axes[1, 0].set_ylabel("weak error (± 2 SE)")
    fig.suptitle("Beach model: weak error (Euler pair steps) against the step and the splitting, and against cost")
    fig.tight_layout()
    fig.savefig(FIG_DIR / "weak_error_beach.png", dpi=85)
    plt.close(fig)

    # sub-step limit of the abrasion (only pairs that would change a half-axis by more than it are split)
    name = "combined"
    refs = [beach_sample(beach_scene(name, scale=scale, seed=sd, settings={
        "time.dt": dt_ref, "time.splitting": "strang", "abrasion.scheme": "euler"}))[0] for sd in seeds]
    lines += [f"**Sub-step limit `abrasion.max_rel_change`** ({name}, Strang; against the same reference)", "",
              "| scheme | dt | max_rel_change | sub-steps per pair | mean y1 | mean length (mm) | count | "
              "wall s / run |", "|---|---|---|---|---|---|---|---|"]
    for sch, dt in (("euler", 0.04), ("euler", 0.01), ("rk4", 0.01)):
        for mr in (0.3, 0.1, 0.05, 0.02):
            if sch == "rk4" and mr > 0.1:  # RK4 sub-steps overshoot above 0.1 (see the safety table)
                continue
            smps, wall = [], 0.0
            for sd in seeds:
                smp, w = beach_sample(beach_scene(name, scale=scale, seed=sd, settings={
                    "time.dt": dt, "time.splitting": "strang", "abrasion.scheme": sch,
                    "abrasion.max_rel_change": mr}))
                smps.append(smp)
                wall += w
            r = beach_weak_errors(smps, refs)
            r["wall_s"] = wall / len(seeds)
            sub = float(np.mean([m["substeps"] for m in smps]))
            results[(name, "mr", sch, dt, mr)] = r
            lines.append(f"| {sch} | {dt:g} | {mr} | {sub:.3f} | {_fmt(*r['mean_y1'])} | {_fmt(*r['mean_length'])} | "
                         f"{_fmt(*r['count'])} | {r['wall_s']:.2f} |")
    lines.append("")
    return lines, results


# --------------------------------------------------------------------------- levels on the shipped scenes
def _flow_scene_errors(name: str, overrides) -> tuple[float, float, float]:
    """Max over a flow scene's trajectories of |end (y1, y2)| and relative |end time| errors against DOP853
    at rtol 1e-13, and the wall time (s) of the run with ``overrides``."""
    from beachsim import scenes

    def ends(ovs):
        t0 = time.perf_counter()
        ds = runners.run_experiment(scenes.load_scene(name, overrides=ovs))
        wall = time.perf_counter() - t0
        runs = runners.unpack_runs(ds)
        return {k: (float(r["y1"][-1]), float(r["y2"][-1]), float(r["time"][-1])) for k, r in runs.items()}, wall

    ref, _ = ends(['experiment.rtol=1e-13'])
    got, wall = ends(overrides)
    e_y = max(max(abs(got[k][0] - ref[k][0]), abs(got[k][1] - ref[k][1])) for k in ref)
    e_t = max(abs(got[k][2] - ref[k][2]) / max(ref[k][2], 1e-300) for k in ref)
    return e_y, e_t, wall


def _levels_part(quick: bool) -> tuple[list[str], dict]:
    from beachsim import scenes

    res = {}
    lines = ["### Each accuracy level on the shipped scenes", "",
             "Every level's settings (`beachsim.config.accuracy.LEVELS`) replace the scene's own numerical keys. "
             "Flow scenes: max over the scene's trajectories of the error of the end state (y1, y2) and of the "
             "relative error of the end time against DOP853 at rtol 1e-13. Sigma sweep: the convergence measure "
             "at tau = 0.3 (mean over the scene's 4 seeds) for three of its sigmas. Beach scenes: weak error "
             "(paired seeds) of the level against Strang + RK4 at half the reference level's step, on a "
             "fraction of the scene's pebbles; wall time per run at that fraction, and extrapolated to the "
             "full scene (cost is linear in the pebble count).", ""]
    flow_scenes = [n for n in scenes.shipped_scenes() if n in ("paper_friction_attractor", "paper_friction_saddle",
                                                                  "paper_steady_state_loops")]
    lines += ["| flow scene | level | method, rtol | end-state error | end-time error | wall s |",
              "|---|---|---|---|---|---|"]
    for name in flow_scenes:
        for lv in accuracy.LEVEL_NAMES:
            st_ = accuracy.resolve(lv, "flow_scene")
            ovs = [f'experiment.method="{st_["experiment.method"]}"', f'experiment.rtol={st_["experiment.rtol"]}']
            e_y, e_t, wall = _flow_scene_errors(name, ovs)
            res[(name, lv)] = (e_y, e_t, wall)
            lines.append(f"| {name} | {lv} | {st_['experiment.method']}, {st_['experiment.rtol']:g} | {e_y:.1e} | "
                         f"{e_t:.1e} | {wall:.3f} |")
    lines.append("")
    # the sigma sweep (multi-body process)
    sigmas = "[inf, 2.0, 0.3]"
    n_seeds = 2 if quick else 4
    lines += [f"| scene | level | relative dt | metric sigma = inf | sigma = 2 | sigma = 0.3 | "
              f"wall s ({n_seeds} seeds x 3 "
              "sigmas) |", "|---|---|---|---|---|---|---|"]
    for lv in accuracy.LEVEL_NAMES:
        dt = accuracy.resolve(lv, "sigma_sweep")["sweep.dt"]
        sc = scenes.load_scene("paper_sigma_sweep", overrides=[f"sweep.dt={dt}", f"sweep.sigmas={sigmas}",
                                                                  f"sweep.n_seeds={n_seeds}"])
        t0 = time.perf_counter()
        ds = runners.run_experiment(sc)
        wall = time.perf_counter() - t0
        m = ds["metric"].mean("seed").values
        res[("paper_sigma_sweep", lv)] = (m, wall)
        lines.append(f"| paper_sigma_sweep | {lv} | {dt:g} | " + " | ".join(f"{v:.3f}" for v in m) + f" | {wall:.1f} |")
    # the dt -> 0 limit of the measure without omission: the mean field of the same populations
    ns, nr = flows.critical_friction(0.5, 0.8)
    t0 = time.perf_counter()
    lim = [mean_field.mean_field_convergence_metric(initial_population(64, seed=sd), nu_s=ns, nu_r=nr)
           for sd in range(n_seeds)]
    wall = time.perf_counter() - t0
    mm = [d["metric"] for d in lim]
    res[("paper_sigma_sweep", "mean_field")] = mm
    lines.append(f"| paper_sigma_sweep | dt -> 0 (mean-field limit, `mean_field.mean_field_convergence_metric`) | 0 | "
                 f"{np.mean(mm):.3f} ({min(mm):.3f}-{max(mm):.3f}; {np.mean([d['n_reached'] for d in lim]):.0f} of "
                 f"64 reach tau) | - | - | {wall:.1f} |")
    lines.append("")
    # beach scenes
    scale = 0.05 if quick else 0.2
    seeds = range(2) if quick else range(3)
    ref_lv = accuracy.LEVELS["reference"]
    ref_settings = {"time.dt": ref_lv.beach_dt / 2, "time.splitting": "strang", "abrasion.scheme": "rk4",
                    "abrasion.max_rel_change": ref_lv.beach_max_rel}
    names = ("combined", "supply_and_export") if quick else BEACH_SCENES
    lines += [f"Beach scenes at {scale:g} of their pebbles, {len(seeds)} seeds; reference: Strang, RK4, "
              f"dt = {ref_settings['time.dt']:g}.", "",
              "| scene | level | dt, splitting, scheme, max_rel | mean y1 | mean length (mm) | count | grading | "
              "W1 x (m) | wall s / run | full scene, s (extrapolated) |", "|---" * 10 + "|"]
    for name in names:
        refs = [beach_sample(beach_scene(name, scale=scale, seed=sd, settings=ref_settings))[0] for sd in seeds]
        raw0 = scenes.read_toml(scenes.resolve_scene(name))
        for lv in accuracy.LEVEL_NAMES:
            # what `accuracy = lv` gives this scene (its own numerical keys removed)
            st_ = {k: v for k, v in accuracy.resolve(lv, "beach", **{
                "time.dt": beach_time_step(lv, raw0)}).items() if "." in k}
            smps, wall = [], 0.0
            for sd in seeds:
                smp, w = beach_sample(beach_scene(name, scale=scale, seed=sd, settings=st_))
                smps.append(smp)
                wall += w
            r = beach_weak_errors(smps, refs)
            r["wall_s"] = wall / len(seeds)
            res[(name, lv)] = r
            lines.append(f"| {name} | {lv} | {st_['time.dt']:g}, {st_['time.splitting']}, {st_['abrasion.scheme']}, "
                         f"{st_['abrasion.max_rel_change']:g} | {_fmt(*r['mean_y1'])} | {_fmt(*r['mean_length'])} | "
                         f"{_fmt(*r['count'])} | {_fmt(*r['grading'])} | {_fmt(r['W1_x'])} | {r['wall_s']:.2f} | "
                         f"{r['wall_s'] / scale:.1f} |")
    lines.append("")
    return lines, res


# --------------------------------------------------------------------------- largest safe sub-step
def _stiff_pairs():
    """Pairs (half-axes, mm) at the extremes, with the friction (law, nu_s, nu_r) they are tried under."""
    ns, nr = flows.critical_friction(0.5, 0.8)
    boxes = {
        "generic": ((3.0, 6.0, 10.0), (4.0, 6.3, 9.0)),
        "flat (y1 = 1e-3)": ((0.01, 5.0, 10.0), (4.0, 7.0, 10.0)),
        "needle": ((0.01, 0.01, 10.0), (4.0, 7.0, 10.0)),
        "grain among boulders (1e-3)": ((0.4, 0.7, 1.0), (500.0, 800.0, 1000.0)),
        "boulder among grains (1e3)": ((400.0, 700.0, 1000.0), (0.5, 0.8, 1.0)),
        "within 1e-9 of the sphere": ((10 - 1e-8, 10 - 5e-9, 10.0), (10.0, 10.0, 10.0)),
        "near extinction": ((1.5e-3, 2e-3, 2.5e-3), (4.0, 7.0, 10.0)),
    }
    frictions = {"collisional": (0, 0.0, 0.0), "friction10 critical": (1, ns, nr),
                 "friction10 100": (1, 100.0, 100.0), "friction_multi 100": (2, 100.0, 100.0)}
    return boxes, frictions


def substep_safety(max_rels=(0.02, 0.05, 0.1, 0.2, 0.3, 0.5, 0.999)) -> tuple[str, dict]:
    """For each scheme and ``max_rel_change``: how many stiff pairs a huge split step drives negative.

    One call of the core's ``pair_step_substepped`` with ``dt = 1000`` (everything is abraded to sand
    or far into its life, all in sub-steps) per pair and friction; a result with a half-axis <= 0 or
    not finite is an overshoot the sub-stepping should have prevented.
    """
    from beachsim.box.unified import pair_step_substepped

    boxes, frictions = _stiff_pairs()
    res = {}
    worst = {}
    for scheme, code in (("euler", 0), ("rk4", 1)):
        for mr in max_rels:
            bad = []
            for bname, (u, v) in boxes.items():
                for fname, (law, ns, nr) in frictions.items():
                    r = pair_step_substepped(*u, *v, 1e3, ns, nr, law, code, mr, 10**7, 1e-6, 1.0, 1.0)
                    w = np.array(r[:6])
                    if not np.isfinite(w).all() or w.min() <= 0:
                        bad.append(f"{bname} / {fname}")
            res[(scheme, mr)] = bad
            worst[(scheme, mr)] = len(bad)
    n = len(boxes) * len(frictions)
    lines = ["**Largest safe sub-step limit.** One split step of `dt = 1000` (to sand, all in sub-steps) of "
             f"{n} stiff pairs (flat, needle, size ratios 1e-3 and 1e3, near sphere, near extinction; "
             "collisional, critical friction, friction 100 for both laws) through the core's "
             "`pair_step_substepped`; number of pairs left with a half-axis <= 0 (an overshoot "
             "recorded as 'vanished'):", "",
             "| scheme | " + " | ".join(f"max_rel = {m}" for m in max_rels) + " |",
             "|---|" + "---|" * len(max_rels)]
    for scheme in ("euler", "rk4"):
        lines.append(f"| {scheme} | " + " | ".join(str(worst[(scheme, m)]) for m in max_rels) + " |")
    first = next((m for m in max_rels if worst[("rk4", m)]), None)
    if first is not None:
        lines += ["", f"RK4 first overshoots at max_rel = {first}: " + "; ".join(res[("rk4", first)]) + "."]
    return "\n".join(lines) + "\n", worst


# --------------------------------------------------------------------------- driver
def run(quick: bool = False) -> str:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    FIG_DIR.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    parts = ["## Weak error of distribution statistics (benchmarks/bench_weak_error.py)", ""]
    safety, _ = substep_safety()
    parts += [safety]
    m_lines, _ = _markov_part(quick, plt)
    parts += m_lines
    b_lines, _ = _beach_part(quick, plt)
    parts += b_lines
    l_lines, _ = _levels_part(quick)
    parts += l_lines
    parts.append(f"_weak-error benchmark: {time.perf_counter() - t0:.0f} s ({'quick' if quick else 'full'})._")
    return "\n".join(parts) + "\n"


if __name__ == "__main__":
    print(run(quick="--quick" in sys.argv))
