"""Regenerate the multi-body figures and numbers of ``docs/multibody.md`` and ``docs/paper_reproduction.md``.

``python -m beachsim.plots.multibody_report [--out docs/figures] [--seeds 8]`` runs the
experiments of :mod:`beachsim.multibody.experiments`, saves the figures as
``markov_*.png`` and prints the Markdown tables quoted in the docs (about a
minute on one core).
"""
from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from beachsim import multibody
from beachsim.multibody import experiments as mx
from beachsim.plots import multibody as mp


def sweep_table(sweeps) -> str:
    """Markdown table: median [min, max] of the measure and median survivors, per sigma and rule."""
    rules = list(sweeps)
    first = sweeps[rules[0]]
    head = "| sigma | " + " | ".join(f"{r}: distance (median [min, max]) / survivors" for r in rules) + " |"
    lines = [head, "|---|" + "---|" * len(rules)]
    for a, s in enumerate(first["sigma"].values):
        cells = []
        for r in rules:
            m = sweeps[r]["metric"].values[a]
            k = sweeps[r]["n_reached"].values[a]
            if np.all(np.isnan(m)):
                cells.append(f"none reached / {np.median(k):g}")
            else:
                cells.append(f"{np.nanmedian(m):.3f} [{np.nanmin(m):.3f}, {np.nanmax(m):.3f}] / "
                             f"{np.median(k):g} [{np.min(k):g}-{np.max(k):g}]")
        lines.append(f"| {'none' if not np.isfinite(s) else f'{s:g}'} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def nine_body_table(seeds) -> str:
    rows = ["| seed | reach S (within 0.01) | turn back (> 0.02) | last survivor's distance to S | "
            "max deviation from the self-dual path |", "|---|---|---|---|---|"]
    for seed in seeds:
        ds = mx.nine_body_self_dual(seed=seed, record_every=20)
        refs = mx.self_dual_paths(mx.nine_body_population(9, seed=seed))
        dev = max(mx.path_deviation(ds, p, refs[p]) for p in range(9))
        alive = np.flatnonzero(ds["left_reason"].values == multibody.IN_PROCESS)
        d_last = ", ".join(f"{np.hypot(1 - ds['final_y1'].values[p], 1 - ds['final_y2'].values[p]):.3f}"
                           for p in alive)
        rows.append(f"| {seed} | {int(mx.reached_sphere(ds).sum())} / 9 | {len(mx.turn_backs(ds))} | {d_last} | "
                    f"{dev:.3f} |")
    return "\n".join(rows)


def uturn_table(seeds) -> str:
    det = mx.mean_abrader_steady_state()
    rows = [f"deterministic (mean b, c): min y1 = {float(det['y1'].min()):.4f}", "",
            "| relative dt | seed | min y1 | direction reversals of y1 | reversals outside the lambda_1 band |",
            "|---|---|---|---|---|"]
    for dt in (2e-3, 2.5e-4):
        for seed in seeds:
            ds = mx.uturn_4body(seed=seed, dt=dt)
            u = mx.soft_updates(ds)
            lo, hi = mx.loitering_band(u["y1"], u["y2"])
            band = (u["y3"] >= lo) & (u["y3"] <= hi)
            flips = np.flatnonzero(np.sign(u["dy1"][1:]) != np.sign(u["dy1"][:-1]))
            out = int(np.sum(~(band[flips] | band[flips + 1])))
            rows.append(f"| {dt:g} | {seed} | {np.nanmin(ds['y1'].values[:, 0]):.4f} | {len(flips)} | {out} |")
    return "\n".join(rows)


def splitting_table() -> str:
    rows = ["| size difference | separation when time = 25 % of the run | max separation | "
            "smaller pebble at its end (y1, y2) | larger pebble then (y1, y2) |", "|---|---|---|---|---|"]
    for rel in (1e-3, 1e-4, -1e-3):
        ds = mx.splitting_2body(rel_size=rel)
        sep = mx.split_separation(ds)
        t = ds["time"].values
        small, large = (0, 1) if rel > 0 else (1, 0)
        f1, f2 = ds["final_y1"].values, ds["final_y2"].values
        rows.append(f"| {rel:g} | {np.nanmax(sep[t < 0.25 * t[-1]]):.2g} | {np.nanmax(sep):.3f} | "
                    f"({f1[small]:.3f}, {f2[small]:.3f}) | ({f1[large]:.3f}, {f2[large]:.3f}) |")
    return "\n".join(rows)


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--out", default="docs/figures")
    p.add_argument("--seeds", type=int, default=8)
    p.add_argument("--dpi", type=int, default=80)
    a = p.parse_args(argv)
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    seeds = tuple(range(a.seeds))
    sweeps = {rule: mx.sigma_sweep(seeds=seeds, sigma_rule=rule) for rule in multibody.SIGMA_RULES}
    figs = {
        "markov_fig6a_uturn": mp.fig6a_uturn(),
        "markov_fig6b_nine_body": mp.fig6b_nine_body(),
        "markov_fig7_splitting": mp.fig7_splitting(),
        "markov_fig8_sigma_sweep": mp.fig8_sigma_sweep(sweep=sweeps[multibody.DEFAULT_SIGMA_RULE]),
        "markov_sigma_rules": mp.sigma_rule_comparison(sweeps=sweeps),
    }
    for name, fig in figs.items():
        fig.savefig(out / f"{name}.png", dpi=a.dpi)
    print("### sigma sweep\n")
    print(f"deterministic self-dual distance at tau = {multibody.TAU_EVAL}: "
          f"{sweeps[multibody.DEFAULT_SIGMA_RULE].attrs['deterministic']:.4f}\n")
    print(sweep_table(sweeps), "\n")
    print("### 9-body\n")
    print(nine_body_table(seeds), "\n")
    print("### 4-body U-turn\n")
    print(uturn_table(seeds[:4]), "\n")
    print("### splitting\n")
    print(splitting_table())


if __name__ == "__main__":
    main()
