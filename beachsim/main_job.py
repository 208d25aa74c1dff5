"""The project's main job (``make run``).

Until the beach model exists this runs a deterministic-flow demo: the two
steady-state trajectories of the paper's Figure 2 (Type I and Type II) and the
self-dual frictional flow towards the attractor at (0.5, 0.8), written as a
netCDF trajectory file and a PNG in ``outputs/``.
"""
from __future__ import annotations

import os
from pathlib import Path

import numpy as np


def main(out_dir: str | os.PathLike = "outputs") -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import xarray as xr

    from beachsim import flows

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    nu_s, nu_r = flows.critical_friction(0.5, 0.8, "friction10")
    runs = {
        "type_I": flows.steady_state((0.278, 0.329, 1.0), (1.0, 1.0, 0.5)),
        "type_II": flows.steady_state((0.83, 0.91, 1.0), (1.0, 1.0, 0.1)),
        "self_dual_friction": flows.self_dual((0.3, 0.45, 1.0), nu_s=nu_s, nu_r=nu_r),
    }
    paths = []
    for name, ds in runs.items():
        p = out / f"flow_{name}.nc"
        ds.to_netcdf(p)
        paths.append(p)
    fig, ax = plt.subplots(figsize=(5.5, 5))
    t = np.linspace(0, 1, 50)
    ax.plot(t, t, "k-", lw=0.8)
    ax.plot([0, 1], [1, 1], "k-", lw=0.8)
    for name, ds in runs.items():
        ax.plot(ds.y1, ds.y2, label=name.replace("_", " "))
        ax.plot(ds.y1[0], ds.y2[0], "ko", ms=3)
    ax.plot(0.5, 0.8, "r*", ms=10, label=f"attractor (nu_s={nu_s:.3f}, nu_r={nu_r:.3f})")
    ax.plot(1, 1, "ks", ms=5)
    ax.annotate("S", (1, 1), xytext=(0.96, 0.93))
    ax.set(xlabel="y1 = u1/u3", ylabel="y2 = u2/u3", xlim=(0, 1.02), ylim=(0, 1.02),
           title="Box-equation trajectories in the Zingg triangle")
    ax.legend(loc="lower right", fontsize=8)
    p = out / "flows_demo.png"
    fig.savefig(p, dpi=120, bbox_inches="tight")
    plt.close(fig)
    paths.append(p)
    for p in paths:
        print(f"wrote {p}")
    return paths


if __name__ == "__main__":
    main()
