"""Work-precision of the deterministic box flows (issue 7, benchmark 1).

For each case: error of the end state (max over y1, y2 and y3/y3(0)) against a DOP853 reference at
rtol 1e-13 (itself checked against rtol 5e-14), for Euler and RK4 over a range of steps and for the
adaptive scipy methods over a range of tolerances, with wall time per trajectory (best of 3, after a
warm-up call so JIT compilation is excluded; compile time is reported separately).
"""
from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from beachsim.box import flows
from beachsim.box.integrate import StepTooLargeError

FIG = Path(__file__).resolve().parent.parent / "docs" / "figures" / "work_precision_flows.png"


def _cases():
    ns, nr = flows.critical_friction(0.5, 0.8)
    return {
        # name: (function, positional args, keyword args, t_end)
        "steady, collisional (Fig 2c loop)": (flows.steady_state, ((0.83, 0.91, 1.0), (1, 1, 0.1)), {}, 0.4),
        "steady, friction": (flows.steady_state, ((0.4, 0.7, 1.0), (0.6, 0.8, 0.5)),
                             dict(nu_s=0.3, nu_r=0.4), 0.05),
        "self-dual, friction (to attractor)": (flows.self_dual, ((0.3, 0.45, 1.0),), dict(nu_s=ns, nu_r=nr), 0.1),
        "two-body, friction": (flows.two_body, ((0.4, 0.7, 1.0), (0.5, 0.9, 0.8)), dict(nu_s=0.3, nu_r=0.4), 0.05),
        "stiff: near extinction": (flows.steady_state, ((0.5, 0.7, 1.0), (1, 1, 0.5)), dict(sand_size=1e-4),
                                   0.1068),
        "very flat start (y1 = 0.01)": (flows.steady_state, ((0.01, 0.5, 1.0), (1, 1, 0.2)), dict(sand_size=1e-4),
                                        0.001),
    }


def _end(ds, y30):
    return np.array([float(ds.y1[-1]), float(ds.y2[-1]), float(ds.y3[-1]) / y30])


def _timed(fn, *args, repeat=3, **kw):
    best = np.inf
    out = None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn(*args, **kw)
        best = min(best, time.perf_counter() - t0)
    return out, best


def run(quick: bool = False) -> str:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t0 = time.perf_counter()
    flows.steady_state((0.5, 0.7, 1.0), (1, 1, 0.5), method="rk4", dt=1e-3, t_end=0.01)
    flows.two_body((0.5, 0.7, 1.0), (0.5, 0.7, 1.0), method="DOP853", t_end=0.01)
    compile_s = time.perf_counter() - t0

    steps = [10, 30, 100, 300, 1000, 3000] if quick else [10, 30, 100, 300, 1000, 3000, 10000, 30000]
    tols = [1e-4, 1e-6, 1e-8, 1e-10]
    rows = []
    cases = _cases()
    fig, axes = plt.subplots(2, 3, figsize=(13, 7.5), sharey=True)
    for ax, (name, (fn, args, kw, t_end)) in zip(axes.ravel(), cases.items()):
        y30 = args[0][2]
        ref = _end(fn(*args, method="DOP853", rtol=1e-13, atol=1e-15, t_end=t_end, **kw), y30)
        ref2 = _end(fn(*args, method="DOP853", rtol=5e-14, atol=1e-15, t_end=t_end, **kw), y30)
        ref_err = np.abs(ref - ref2).max()
        for method in ("euler", "rk4"):
            pts = []
            for n in steps:
                try:
                    ds, wall = _timed(fn, *args, method=method, dt=t_end / n, t_end=t_end, **kw)
                    err = np.abs(_end(ds, y30) - ref).max()
                    pts.append((wall, err))
                    rows.append((name, method, f"dt = T/{n}", f"{err:.2e}", f"{wall * 1e3:.2f}"))
                except StepTooLargeError:
                    rows.append((name, method, f"dt = T/{n}", "step guard: too large", "-"))
            if pts:
                w, e = zip(*pts)
                ax.loglog(w, np.maximum(e, 1e-16), "o-", label=method)
        for method in ("DOP853", "RK45", "Radau", "LSODA"):
            pts = []
            for tol in tols:
                ds, wall = _timed(fn, *args, method=method, rtol=tol, atol=tol * 1e-3, t_end=t_end, **kw)
                err = np.abs(_end(ds, y30) - ref).max()
                pts.append((wall, err))
                rows.append((name, method, f"rtol = {tol:.0e}", f"{err:.2e}", f"{wall * 1e3:.2f}"))
            w, e = zip(*pts)
            ax.loglog(w, np.maximum(e, 1e-16), "s--", label=method)
        ax.set_title(f"{name}\n(reference self-check {ref_err:.1e})", fontsize=9)
        ax.set_xlabel("wall time per trajectory (s)")
        ax.grid(True, which="both", alpha=0.3)
    axes[0, 0].set_ylabel("end-state error")
    axes[1, 0].set_ylabel("end-state error")
    axes[0, 0].legend(fontsize=7)
    fig.suptitle("Work-precision of the box flows (error vs reference DOP853 rtol 1e-13)")
    fig.tight_layout()
    FIG.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(FIG, dpi=90)
    plt.close(fig)

    lines = ["## Deterministic flows: work-precision (benchmarks/bench_flows.py)", "",
             f"JIT compile time of the flow kernels (first calls, excluded below): {compile_s:.1f} s.", "",
             "Error: max over (y1, y2, y3/y3(0)) of the end state at the fixed end time T, against DOP853 at "
             "rtol 1e-13 (its distance to rtol 5e-14 is in each panel title). 'step guard' means the fixed "
             "step was refused as unstable (StepTooLargeError) instead of returning garbage.", "",
             f"![work-precision](figures/{FIG.name})", "",
             "| case | method | step / tolerance | error | wall (ms) |", "|---|---|---|---|---|"]
    lines += [f"| {a} | {b} | {c} | {d} | {e} |" for a, b, c, d, e in rows]
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    print(run(quick=True))
