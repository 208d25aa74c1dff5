"""Paper claims checked with the PDE (``python -m beachsim.pde.repro [name ...]``).

Each function returns a small dict of measured numbers; ``main`` prints them
as Markdown. ``docs/paper_reproduction.md`` records the results and the commands.

* ``bloore``: eq (Bloore2), a sphere of radius ``R`` abraded by spheres of
  radius ``r`` is stable iff ``R / r < 3``. Linearising ``dh/dt = -v`` about
  the sphere, a perturbation of degree ``l`` relative to the size grows iff
  ``1 - (l(l+1) - 4) b/R - (l(l+1) - 3) c/R^2 > 0``; with ``b = r, c = r^2``
  the threshold is ``R/r = 3`` for ``l = 2`` (the box equations' ``lambda(S) =
  b + sqrt(b^2 + 3c)``), 9 for ``l = 3``, 17 for ``l = 4``. Measured here from
  the PDE's right-hand side by bisection on ``R/r``.
* ``fig2b`` / ``fig2c``: Figure 2b/2c, PDE against the steady-state box flow.
* ``friction``: eqs (friction10)/(friction_multi) with n = 20 against the box
  limit (directions and magnitudes of the frictional displacement).
* ``dimple``: sliding friction with weak collisions makes the PDE lose convexity.
"""
from __future__ import annotations

import sys
import warnings

import numpy as np

from beachsim.box import flows
from beachsim.pde.compare import FIGURE_2_CASES, compare_with_box
from beachsim.pde.evolve import evolve
from beachsim.pde.sphere_grid import SphereGrid
from beachsim.pde.support import SupportRep


def _relative_growth(q: float, l: int, eps: float, degree: int) -> float:
    """d/dt (h_l / h_0) at t = 0 for h = 1 + eps P_l(cos theta), abraders of radius 1/q."""
    g = SphereGrid(degree)
    r = 1.0 / q
    rep = SupportRep(g, r, r * r)
    from numpy.polynomial import legendre
    coef = np.zeros(l + 1)
    coef[l] = 1.0
    alm = g.from_function(lambda x: 1.0 + eps * legendre.legval(x[2], coef))
    dalm, _ = rep.rhs(alm)
    i0 = int(np.flatnonzero((g.l == 0) & (g.m == 0))[0])
    il = int(np.flatnonzero((g.l == l) & (g.m == 0))[0])
    a0, al, d0, dl = alm[i0].real, alm[il].real, dalm[i0].real, dalm[il].real
    return (dl * a0 - al * d0) / a0 ** 2


def bloore(l: int = 2, eps: float = 1e-4, degree: int = 12) -> dict:
    """Critical ``R/r`` for a degree-``l`` perturbation of a sphere (bisection, to 1e-6)."""
    lo, hi = 1.5, 40.0
    if not (_relative_growth(lo, l, eps, degree) < 0 < _relative_growth(hi, l, eps, degree)):
        raise RuntimeError("no sign change of the perturbation growth in R/r in [1.5, 40]")
    while hi - lo > 1e-6:
        mid = 0.5 * (lo + hi)
        if _relative_growth(mid, l, eps, degree) < 0:
            lo = mid
        else:
            hi = mid
    lam = l * (l + 1)
    exact = 0.5 * ((lam - 4) + np.sqrt((lam - 4) ** 2 + 4 * (lam - 3)))
    return {"l": l, "critical_R_over_r": 0.5 * (lo + hi), "linear_theory": float(exact)}


def figure2(key: str, degree: int = 32, dt_factor: float = 0.01) -> dict:
    """Figure 2b ("b") or 2c ("c"): PDE and box trajectories, their type and differences."""
    case = FIGURE_2_CASES[key]
    y1, y2, y3 = case["y0"]
    ds = compare_with_box((y1 * y3, y2 * y3, y3), z=case["z"], degree=degree, dt_factor=dt_factor)
    out = {"case": key, "degree": degree, "dt_factor": dt_factor}
    for model in ("pde", "box"):
        sel = ds.sel(model=model)
        ok = np.isfinite(sel.y1.values)
        y = sel.y1.values[ok]
        d = np.diff(y)
        s = np.sign(d[np.abs(d) > 1e-9])
        turns = int(np.sum(s[1:] != s[:-1]))
        out[f"type_{model}"] = "I" if turns == 0 else ("II" if turns == 1 else f"{turns} turns")
    for k in ("path_distance", "max_abs_d_y1_at_size", "max_abs_d_y2_at_size", "min_y1_pde", "min_y1_box",
              "t_min_y1_pde", "t_min_y1_box", "max_abs_d_y1", "max_abs_d_y2"):
        out[k] = ds.attrs[k]
    out["t_end_pde"] = float(ds.time.values[-1])
    out["final_y1_pde"] = float(ds.sel(model="pde").y1.values[-1])
    return out


def friction(n: float = 20.0, degree: int = 24) -> list[dict]:
    """Frictional displacement (friction minus collisional run) of PDE and box, (0.6, 0.8, 1.0), r = 0.5."""
    ell, z, b, c = (0.6, 0.8, 1.0), (1.0, 1.0, 0.5), 0.5, 0.25
    T = np.linspace(0.005, 0.04, 8)
    kw = dict(t_eval=T, rtol=1e-11, atol=1e-13)
    box0 = flows.steady_state(ell, z, **kw).sel(time=T)
    pde0 = evolve(ell, b=b, c=c, degree=degree, t_eval=T, t_end=T[-1], stop_fraction=None,
                  representation="radial", dt_factor=0.02)
    rows = []
    for law in ("friction10", "friction_multi"):
        for kind, (nu_s, nu_r) in (("sliding", (1.0, 0.0)), ("rolling", (0.0, 1.0))):
            box = flows.steady_state(ell, z, nu_s=nu_s, nu_r=nu_r, law=law, **kw).sel(time=T)
            pde = evolve(ell, b=b, c=c, nu_s=nu_s, nu_r=nu_r, law=law, n=n, degree=degree, t_eval=T,
                         t_end=T[-1], stop_fraction=None, dt_factor=0.02)
            db = (box.y1 - box0.y1).values + 1j * (box.y2 - box0.y2).values
            dp = (pde.y1 - pde0.y1).sel(time=T).values + 1j * (pde.y2 - pde0.y2).sel(time=T).values
            ang = np.degrees(np.abs(np.angle(dp / db)))
            ratio = np.abs(dp) / np.abs(db)
            rows.append({"law": law, "kind": kind, "n": n, "max_angle_deg": float(ang.max()),
                         "ratio_t0.005": float(ratio[0]), "ratio_t0.04": float(ratio[-1]),
                         "box_d_t0.04": (float(db[-1].real), float(db[-1].imag)),
                         "pde_d_t0.04": (float(dp[-1].real), float(dp[-1].imag))})
    return rows


def dimple(n: float = 20.0, b: float = 0.1, c: float = 0.01, degree: int = 24) -> dict:
    """Time at which sliding friction (nu_s = 1, friction10) makes the PDE non-convex."""
    ds = evolve((0.6, 0.8, 1.0), b=b, c=c, nu_s=1.0, law="friction10", n=n, degree=degree, t_end=0.3,
                stop_fraction=None, on_failure="stop")
    return {"n": n, "b": b, "c": c, "degree": degree, "status": ds.attrs["status"],
            "t_lost": float(ds.time.values[-1]), "y1_at_loss": float(ds.y1.values[-1])}


def main(argv=None) -> int:
    names = list(argv if argv is not None else sys.argv[1:]) or ["bloore", "fig2b", "fig2c", "friction", "dimple"]
    warnings.simplefilter("ignore", RuntimeWarning)
    for name in names:
        if name == "bloore":
            res = [bloore(l) for l in (2, 3, 4)]
        elif name in ("fig2b", "fig2c"):
            res = [figure2(name[-1])]
        elif name == "friction":
            res = friction()
        elif name == "dimple":
            res = [dimple(n) for n in (10.0, 20.0, 40.0)]
        else:
            raise SystemExit(f"unknown check {name!r}; choose from bloore, fig2b, fig2c, friction, dimple")
        print(f"## {name}")
        for r in res:
            print("- " + ", ".join(f"{k}={v:.6g}" if isinstance(v, float) else f"{k}={v}" for k, v in r.items()))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
