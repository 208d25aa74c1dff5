"""Weak error of distribution statistics against the step and against cost (issue 7, benchmark 2).

Part 1, the multi-body process (``beachsim.markov``). Its ``dt -> 0`` limit is
deterministic: the random order of the pair updates averages out and every
pebble is abraded by the mean of the others, :func:`beachsim.accuracy.mean_field_limit`
(DOP853, rtol 1e-10). The weak error of a statistic ``f`` of the population is
``E[f(process at T)] - f(limit at T)``, estimated over seeds with its standard
error; statistics are the means of ``y1``, ``y2`` and of the length ``2 u3``
(mm) over the pebbles in the process, their number, and the 1D Wasserstein
distance ``W1`` between the pooled (over seeds) distribution of each and the
limit's. The process is run to population time ``T`` in up to four calls of
``simulate`` (restarting from the surviving pebbles with a child seed: the
process is Markov in its pebbles, so the law is unchanged), stopping within
one step of ``T``; each run is compared with the limit at the time it reached.

Part 2, the beach model (``beachsim.model``): the same statistics per run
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

from beachsim import accuracy, flows, markov
from beachsim.markov_experiments import initial_population

ROOT = Path(__file__).resolve().parent.parent
FIG_DIR = ROOT / "docs" / "figures"
STATS = ("mean_y1", "mean_y2", "mean_length", "count")


# --------------------------------------------------------------------------- multi-body process
@dataclass
class MarkovCase:
    """A population, its process parameters and the population times at which it is compared."""

    name: str
    y0: np.ndarray
    kw: dict
    horizons: tuple
    mf: dict = field(default_factory=dict)  # the mean-field keyword arguments


def markov_cases() -> list[MarkovCase]:
    ns, nr = flows.critical_friction(0.5, 0.8)
    return [
        MarkovCase("collisional, spread population (N = 64)",
                   initial_population(64, center=(0.3, 0.6), shape_spread=0.05, log_size_spread=0.1, seed=0),
                   dict(law="none"), (0.15, 0.7), dict(law="none")),
        MarkovCase("friction10 critical for (0.5, 0.8), Fig. 8 start (N = 64)", initial_population(64, seed=0),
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
        ds = markov.simulate(y, n_steps=n_steps, dt=dt, seed=child, record_every=n_steps, **kw)
        alive = ds["left_reason"].values == markov.IN_PROCESS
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
    d = np.array([[accuracy.population_statistics(a)[s] - accuracy.population_statistics(b)[s] for s in STATS]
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
    ref = accuracy.mean_field_limit(case.y0, ts[order], **case.mf)
    refs = [None] * len(runs)
    for i, k in enumerate(order):
        refs[k] = ref["u"][i]
    out = weak_errors([r[0] for r in runs], refs)
    out["wall_ms"] = 1e3 * wall / len(runs)
    out["updates"] = float(np.mean([r[2] for r in runs]))
    return out


def observed_order(dts, errs, ses, min_snr: float = 3.0) -> float:
    """Least-squares slope of ``log|err|`` against ``log dt`` over the points resolved above the noise."""
    dts, errs, ses = (np.asarray(a, dtype=float) for a in (dts, errs, ses))
    ok = np.isfinite(errs) & (np.abs(errs) > min_snr * ses)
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
    process_at(cases[0].y0, 0.01, dt=1e-3, seed=0, **cases[0].kw)
    process_at(cases[0].y0, 0.01, dt=1e-3, seed=0, scheme="rk4", **cases[0].kw)
    accuracy.mean_field_limit(cases[0].y0, [0.01], **cases[0].mf)
    results = {}
    lines = []
    panels = [(c, T) for c in cases for T in c.horizons]
    fig, axes = plt.subplots(2, len(panels), figsize=(4.2 * len(panels), 7.5))
    for col, (case, T) in enumerate(panels):
        lim = accuracy.mean_field_limit(case.y0, [T], **case.mf)
        n_lim = int(lim["alive"][0].sum())
        head = (f"**{case.name}, population time T = {T}** (limit: {n_lim} of {len(case.y0)} pebbles still in "
                f"the process at T; {len(seeds)} seeds)")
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
            ax = axes[0, col]
            ax.errorbar(dts, np.abs(e), yerr=2 * s, fmt=mk, capsize=2, label=f"{scheme} (order {order:.2f})")
            ax.loglog(dts, [r["W1_y1"] for r in rows], mk[0] + ":", alpha=0.6, label=f"{scheme}: W1 of y1")
            axes[1, col].errorbar([r["wall_ms"] for r in rows], np.abs(e), yerr=2 * s, fmt=mk, capsize=2,
                                  label=scheme)
        lines += ["", "Observed order of the weak error of mean y1 (fit over the steps where it is resolved "
                      "above 3 standard errors): " + ", ".join(
                          f"{sch} {results[(case.name, T, sch, 'order')]:.2f}" for sch in ("euler", "rk4")), ""]
        ax = axes[0, col]
        ref_line = np.array(dts) * abs(results[(case.name, T, "euler", dts[2])]["mean_y1"][0]) / dts[2]
        ax.loglog(dts, ref_line, "k:", lw=0.8, label="slope 1")
        ax.set_title(f"{case.name.split(',')[0]}\nT = {T}", fontsize=9)
        ax.set_xlabel("relative dt (time/mm)")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=6)
        axes[1, col].set_xscale("log")
        axes[1, col].set_yscale("log")
        axes[1, col].set_xlabel("wall time per run (ms)")
        axes[1, col].grid(True, which="both", alpha=0.3)
    axes[0, 0].set_ylabel("|weak error of mean y1| (± 2 SE)")
    axes[1, 0].set_ylabel("|weak error of mean y1|")
    fig.suptitle("Multi-body process: weak error against the mean-field (dt -> 0) limit")
    fig.tight_layout()
    path = FIG_DIR / "weak_error_markov.png"
    fig.savefig(path, dpi=90)
    plt.close(fig)

    # sub-step limit: only updates that would change a half-axis by more than max_rel_change are split
    mr_lines = ["**Sub-step limit `max_rel_change` at coarse steps** (Euler; first case at its first horizon, "
                "second case at its first horizon)", "",
                "| case | relative dt | max_rel_change | weak err mean y1 | mean length (mm) | pebbles | "
                "wall ms / run |", "|---|---|---|---|---|---|---|"]
    for case in cases:
        T = case.horizons[0]
        for dt in (1e-2, 3e-3):
            for mr in (0.3, 0.1, 0.03):
                r = markov_weak_error(case, T, dt, seeds, max_rel_change=mr)
                results[(case.name, T, "euler-mr", dt, mr)] = r
                mr_lines.append(f"| {case.name.split(',')[0]} | {dt:g} | {mr} | {_fmt(*r['mean_y1'])} | "
                                f"{_fmt(*r['mean_length'])} | {_fmt(*r['count'])} | {r['wall_ms']:.1f} |")
    out = ["### Multi-body process", "",
           "Weak error = mean over seeds of (statistic of the process at T) - (statistic of the mean-field limit "
           "at the same T), ± 2 standard errors; W1 = Wasserstein distance between the process's distribution "
           "pooled over seeds and the limit's. Relative dt in time/mm (`dt_mode=\"relative\"`, the default); "
           "`max_rel_change = 0.1` unless noted. Cost: pair updates and wall time per run (compiled, warm; the "
           "wall time includes the dataset of each `simulate` call, which dominates small runs).", "",
           f"![weak error, multi-body](figures/{path.name})", ""] + lines + mr_lines + [""]
    return out, results


# --------------------------------------------------------------------------- driver
def run(quick: bool = False) -> str:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    FIG_DIR.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    parts = ["## Weak error of distribution statistics (benchmarks/bench_weak_error.py)", ""]
    m_lines, _ = _markov_part(quick, plt)
    parts += m_lines
    parts.append(f"_weak-error benchmark: {time.perf_counter() - t0:.0f} s ({'quick' if quick else 'full'})._")
    return "\n".join(parts) + "\n"


if __name__ == "__main__":
    print(run(quick="--quick" in sys.argv))
