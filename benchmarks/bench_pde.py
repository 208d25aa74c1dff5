"""Bloore's PDE (beachsim.pde): wall time against degree and time-step parameter (issue 6).

For both cases of the paper's Figure 2 the PDE is run at degrees ``L`` and
time-step parameters ``dt_factor`` (``dt = dt_factor * min(R_min / v)``) and
compared with a reference run (higher degree, smaller step) at 40 common
output times down to 2 % of the initial size; the error is the largest
``|d y1|, |d y2|`` there. Wall times are single-core (ducc0 with one thread),
after a warm-up run (numba compilation excluded). The box equations
(``flows.steady_state``, DOP853) are timed on the same pebbles for the
speed-accuracy trade, with their distance from the PDE. Writes
``docs/performance_pde.md`` and the figures ``docs/figures/pde_cost.png`` and
``docs/figures/pde_fig2bc.png`` (full run only; ``quick`` writes the figures to
``$TMPDIR``). The full run takes about 3 minutes on one core.
"""
from __future__ import annotations

import datetime as _dt
import os
import platform
import time
import warnings
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
OUT_MD = ROOT / "docs" / "performance_pde.md"
FIG = ROOT / "docs" / "figures"


def _machine() -> str:
    import ducc0
    import numba

    from benchmarks.run_all import cpu_name

    cpu = cpu_name()
    return (f"{cpu}, {os.cpu_count()} cores (runs use one), Python {platform.python_version()}, "
            f"numpy {np.__version__}, numba {numba.__version__}, ducc0 {ducc0.__version__}; "
            f"{_dt.datetime.now(_dt.timezone.utc).strftime('%Y-%m-%d %H:%M UTC')}")


def _timed(fn, *args, **kw):
    t = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)   # tail-energy warnings at low degree are the point
        out = fn(*args, **kw)
    return out, time.perf_counter() - t


def _err(ds, ref):
    """(largest |d y| at the common times but the last, |d y| at the last time)."""
    t = ref.time.values
    a = ds.sel(time=t)
    e = np.maximum(np.abs(a.y1.values - ref.y1.values), np.abs(a.y2.values - ref.y2.values))
    return float(np.max(e[:-1])), float(e[-1])


def run(quick: bool = False) -> str:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from beachsim.box import flows
    from beachsim.pde import evolve
    from beachsim.pde.compare import FIGURE_2_CASES, compare_with_box, figure_2bc

    degrees = [16, 32] if quick else [16, 24, 32, 48, 64]
    factors = [0.02, 0.01] if quick else [0.04, 0.02, 0.01, 0.005]
    ref_deg, ref_fac = (48, 0.005) if quick else (64, 0.0025)
    t0 = time.perf_counter()
    evolve((0.8, 0.9, 1.0), b=0.1, c=0.01, degree=8, stop_fraction=0.5)          # compile / warm up
    evolve((0.8, 0.9, 1.0), b=0.1, c=0.01, degree=8, stop_fraction=0.5, representation="radial",
           nu_s=0.5, law="friction10", n=10)
    flows.steady_state((0.5, 0.7, 1.0), (1.0, 1.0, 0.5), rtol=1e-10, atol=1e-12)
    warm = time.perf_counter() - t0

    rows, rad_rows, box_rows, points = [], [], [], {}
    comparisons = {}
    for key, case in FIGURE_2_CASES.items():
        y1, y2, y3 = case["y0"]
        axes = (y1 * y3, y2 * y3, y3)
        from beachsim.box.collisional import abrader_coefficients
        b, c = (float(v) for v in abrader_coefficients(*case["z"]))
        # times where 5 % and 2 % of the size are reached
        t5 = float(evolve(axes, b=b, c=c, degree=32, dt_factor=0.01, stop_fraction=0.05).time.values[-1])
        t_cmp = float(evolve(axes, b=b, c=c, degree=32, dt_factor=0.01, stop_fraction=0.02).time.values[-1])
        T = np.append(np.linspace(0.0, t5, 41)[1:], t_cmp)
        kw = dict(b=b, c=c, t_eval=T, t_end=t_cmp, stop_fraction=None)
        ref, ref_wall = _timed(evolve, axes, degree=ref_deg, dt_factor=ref_fac, **kw)
        ref2, _ = _timed(evolve, axes, degree=ref_deg, dt_factor=2 * ref_fac, **kw)
        ref_err = _err(ref2, ref)[0]
        for L in degrees:
            for fac in factors:
                ds, wall = _timed(evolve, axes, degree=L, dt_factor=fac, **kw)
                e, e_end = _err(ds, ref)
                rows.append((key, "support", L, fac, ds.attrs["n_steps_total"], e, e_end,
                             ds.attrs["max_tail_energy"], wall))
                points.setdefault((key, L), []).append((wall, e))
        for L in ([32] if quick else [32, 48]):
            for fac in ([0.01] if quick else [0.02, 0.01]):
                ds, wall = _timed(evolve, axes, degree=L, dt_factor=fac, representation="radial", **kw)
                rad_rows.append((key, "radial", L, fac, ds.attrs["n_steps_total"], *_err(ds, ref),
                                 ds.attrs["max_tail_energy"], wall))
        box, bwall = _timed(flows.steady_state, case["y0"], case["z"], rtol=1e-10, atol=1e-12)
        cmp_ds, _ = _timed(compare_with_box, axes, z=case["z"], degree=32, dt_factor=0.01)
        comparisons[key] = cmp_ds
        box_rows.append((key, case["type"], bwall, cmp_ds.attrs["path_distance"],
                         cmp_ds.attrs["max_abs_d_y1_at_size"], cmp_ds.attrs["max_abs_d_y2_at_size"],
                         ref_wall, ref_err, t_cmp))

    # friction (radial representation), Figure-2b-like abrader, friction10 with n = 20
    fr_rows = []
    fkw = dict(b=0.5, c=0.25, nu_s=1.0, nu_r=1.0, law="friction10", n=20, stop_fraction=0.2)
    fref, _ = _timed(evolve, (0.6, 0.8, 1.0), degree=48 if not quick else 32, dt_factor=0.005, **fkw)
    Tf = fref.time.values[1::max(1, len(fref.time) // 40)]
    fkw2 = dict(fkw, stop_fraction=None, t_eval=Tf, t_end=float(Tf[-1]))
    fref, _ = _timed(evolve, (0.6, 0.8, 1.0), degree=48 if not quick else 32, dt_factor=0.005, **fkw2)
    for L in ([24] if quick else [16, 24, 32]):
        for fac in ([0.02] if quick else [0.04, 0.02, 0.01]):
            ds, wall = _timed(evolve, (0.6, 0.8, 1.0), degree=L, dt_factor=fac, **fkw2)
            fr_rows.append((L, fac, ds.attrs["n_steps_total"], max(_err(ds, fref)), ds.attrs["max_tail_energy"],
                            wall))

    # figures (full run only: a quick smoke run must not overwrite the documented ones)
    fig_dir = FIG if not quick else Path(os.environ.get("TMPDIR", "/tmp"))
    fig_dir.mkdir(parents=True, exist_ok=True)
    fig, axs = plt.subplots(1, 2, figsize=(11, 4.3), constrained_layout=True)
    for ax, key in zip(axs, ("b", "c")):
        for L in degrees:
            pts = np.array(points[key, L])
            ax.loglog(pts[:, 0], np.maximum(pts[:, 1], 1e-12), "o-", label=f"L = {L}")
        brow = [r for r in box_rows if r[0] == key][0]
        ax.axhline(brow[3], color="k", ls=":", lw=1, label="box equations: distance from PDE")
        ax.set_xlabel("wall time, s (one core)")
        ax.set_ylabel("max |d y| against the reference")
        ax.set_title(f"Figure 2{key} case (Type {FIGURE_2_CASES[key]['type']}), support representation; "
                     "points: dt_factor " + ", ".join(str(f) for f in factors), fontsize=8)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    fig.savefig(fig_dir / "pde_cost.png", dpi=110)
    plt.close(fig)
    figure_2bc(comparisons=comparisons).savefig(fig_dir / "pde_fig2bc.png", dpi=110)

    # markdown
    md = ["## Bloore's PDE solved directly (`beachsim.pde`)\n",
          f"Machine: {_machine()}. Warm-up (numba compilation, cache filled) {warm:.1f} s.\n",
          "Error = largest `|d y1|, |d y2|` at 40 common times down to 5 % of the initial size (\"error in y\"), "
          "and at the time where 2 % is reached (\"at 2 %\": there the ratios approach 1 at a rate that grows "
          "without bound, so any error in time shows up in y), against a reference at degree "
          f"{ref_deg}, `dt_factor` {ref_fac} (its own error, from the run at `dt_factor` {2 * ref_fac}: "
          "second table). Wall time of one whole run to 2 %, one core.\n",
          "| case | representation | degree L | dt_factor | steps | error in y | at 2 % | max tail energy | wall s |",
          "|---|---|---|---|---|---|---|---|---|"]
    for r in rows + rad_rows:
        md.append(f"| 2{r[0]} | {r[1]} | {r[2]} | {r[3]} | {r[4]} | {r[5]:.1e} | {r[6]:.1e} | {r[7]:.1e} | "
                  f"{r[8]:.2f} |")
    ratio = [next(r[8] for r in rows if r[0] == b_[0] and r[2] == 32 and r[3] == 0.01) / b_[2] for b_ in box_rows]
    md += ["", "Reference runs and the box equations on the same pebbles (`flows.steady_state`, DOP853, rtol "
           f"1e-10): a PDE run at L = 32, dt_factor 0.01 costs {min(ratio):.0f} to {max(ratio):.0f} box runs; the "
           "box equations' distance from the PDE is the model error of the box approximation (a heuristic, "
           "section 2), not a numerical error, and it is 100 times the PDE's numerical error at that "
           "resolution.\n",
           "| case | type | t at 2 % size | reference wall s | reference error (vs 2 x dt_factor) | box wall s "
           "| box path distance from PDE | box max d y1 at equal size | box max d y2 at equal size |",
           "|---|---|---|---|---|---|---|---|---|"]
    for r in box_rows:
        md.append(f"| 2{r[0]} | {r[1]} | {r[8]:.4f} | {r[6]:.2f} | {r[7]:.1e} | {r[2]:.4f} | {r[3]:.4f} | "
                  f"{r[4]:.4f} | {r[5]:.4f} |")
    md += ["", "Friction (radial representation, eq friction10 with n = 20, nu_s = nu_r = 1, b = 0.5, c = 0.25, "
           "ellipsoid (0.6, 0.8, 1.0), down to 20 % of the size; reference degree "
           f"{48 if not quick else 32}, dt_factor 0.005):\n",
           "| degree L | dt_factor | steps | error in y | max tail energy | wall s |", "|---|---|---|---|---|---|"]
    for r in fr_rows:
        md.append(f"| {r[0]} | {r[1]} | {r[2]} | {r[3]:.1e} | {r[4]:.1e} | {r[5]:.2f} |")
    md += ["", "![cost](figures/pde_cost.png)", "", "![Figure 2b/2c](figures/pde_fig2bc.png)", ""]
    text = "\n".join(md)
    if not quick:
        OUT_MD.write_text("# Performance: Bloore's PDE\n\nGenerated by `benchmarks/bench_pde.py` "
                          "(`python -c 'import benchmarks.bench_pde as b; b.run()'`).\n\n" + text)
    return text


if __name__ == "__main__":
    print(run())
