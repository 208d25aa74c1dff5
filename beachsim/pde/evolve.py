"""``evolve``: Bloore's PDE (with optional semi-local friction) solved directly.

A convex body moves inward along its normal with speed
``v = 1 + 2 b H + c K (+ f(R, R_min, R_max))``, eqs (Bloore1), (friction1),
(friction10) / (friction_multi), solved spectrally on the unit sphere
(:mod:`beachsim.pde.sphere_grid`) in the support-function
(:mod:`beachsim.pde.support`) or radial-function
(:mod:`beachsim.pde.radial`) representation with IMEX ARS(2,2,2) steps
(:mod:`beachsim.pde.stepping`). The output Dataset has the layout of the
box-equation trajectories of :mod:`beachsim.box.flows`, so the two overlay.
"""
from __future__ import annotations

import warnings

import numpy as np
import xarray as xr

from beachsim import PAPER_REFERENCE, __version__
from beachsim.config.values import check_choice, check_in_range, check_positive
from beachsim.box.flows import VAR_ATTRS as _BOX_VAR_ATTRS
from beachsim.box.friction import friction_law, friction_law_names, law_code
from beachsim.pde.radial import RadialRep
from beachsim.pde.sphere_grid import SphereGrid
from beachsim.pde.status import ST_NONCONVEX, ST_OK
from beachsim.pde.stepping import integrate
from beachsim.pde.support import SupportRep

__all__ = ["evolve", "REPRESENTATIONS"]

REPRESENTATIONS = ("auto", "support", "radial")
MAX_DEGREE = 256

_DIAG_ATTRS = {
    "volume": ("mm3", "volume of the body"),
    "area": ("mm2", "surface area of the body"),
    "min_radius": ("mm", "smallest principal radius of curvature on the grid"),
    "tail_energy": ("1", "spectral tail sqrt(sum_{l>3L/4} E_l / sum_l E_l) of the represented function"),
    "dt": ("1", "last time step before the record (time units)"),
    "n_steps": ("1", "accepted time steps up to the record"),
    "centroid_offset": ("mm", "distance of the centroid from the origin of the radial function"),
}


def _check_semi_axes(semi_axes):
    try:
        vals = [float(v) for v in semi_axes]
    except (TypeError, ValueError):
        raise ValueError(f"semi_axes must be a sequence of 3 positive lengths (mm); got {semi_axes!r}") from None
    if len(vals) != 3:
        raise ValueError(f"semi_axes must have 3 entries (mm); got {len(vals)}: {semi_axes!r}")
    check_positive(vals, "semi_axes")
    return np.array(vals)


def _support_map(support, grid):
    if callable(support):
        hmap = np.asarray(support(grid.xyz), dtype=float)
    else:
        hmap = np.asarray(support, dtype=float)
    shape = (grid.ntheta, grid.nphi)
    if hmap.shape != shape:
        raise ValueError(f"support must be a callable h(n) of unit vectors n with shape (3, {shape[0]}, "
                         f"{shape[1]}) returning shape {shape}, or an array of that shape "
                         f"(SphereGrid({grid.lmax}).xyz); got shape {hmap.shape}")
    check_positive(hmap, "support (support function values, mm; the origin must be inside the body)")
    return hmap


def evolve(semi_axes=None, *, b: float, c: float, nu_s: float = 0.0, nu_r: float = 0.0,
           law: str | None = None, n: float | None = None, degree: int = 32,
           representation: str = "auto", t_end: float | None = None, stop_fraction: float | None = 0.02,
           record_every: int = 5, t_eval=None, dt_factor: float = 0.02,
           support=None, snapshots: bool = False, max_steps: int = 1_000_000,
           tail_warn: float = 1e-4, recentre_tol: float = 1e-3, on_failure: str = "raise") -> xr.Dataset:
    """Evolve a convex body under Bloore's PDE (optionally with friction) and read out its box.

    Parameters
    ----------
    semi_axes : (float, float, float), optional
        Semi-axes of an initial ellipsoid along x, y, z, mm (any order).
        Give either this or ``support``.
    b, c : float
        Bloore coefficients, mm and mm^2 (>= 0; eq (ibc): ``b = M / 4 pi``,
        ``c = A / 4 pi`` of the abraders, so ``b^2 >= c`` for convex ones).
    nu_s, nu_r : float
        Sliding and rolling friction coefficients, mm per unit time (>= 0).
    law : str, optional
        Friction law of the PDE: a law of :mod:`beachsim.box.friction` with a
        ``speed`` ("friction10", "friction_multi" or a registered one);
        required when a friction coefficient is positive.
    n : float, optional
        Exponent of the friction law (> 0); required with friction. The box
        equations are its ``n -> infinity`` limit; larger ``n`` needs a
        higher degree.
    degree : int
        Spherical-harmonic degree ``L`` (4 to 256; 16 to 64 is the useful range).
    representation : {"auto", "support", "radial"}
        ``"auto"``: support function for collisional flow, radial function
        (about the centroid) when friction is on. ``"support"`` refuses friction.
    t_end : float, optional
        Final time (time units); default: the smallest initial half-width,
        an upper bound on the extinction time (the speed is at least 1).
    stop_fraction : float or None
        Stop when the size ``u3`` reaches this fraction of its initial value
        (landing on it exactly); ``None``: run to ``t_end``.
    record_every : int
        Record the state every this many accepted time steps (and the first
        and last state), as the fixed-step box flows do; ignored with ``t_eval``.
    t_eval : array_like, optional
        Explicit increasing output times in ``[0, t_end]``; the steps land on
        them exactly and only they (and the last state) are recorded.
    dt_factor : float
        Time-step parameter in (0, 1]: ``dt = dt_factor * min(R_min / v)``.
        The error is second order in it; the default 0.02 gives ~1e-4 in y on
        the paper's Figure 2 cases (``docs/performance_pde.md``).
    support : callable or numpy.ndarray, optional
        Initial convex body by its support function: ``support(n)`` with
        unit vectors ``n`` of shape ``(3, ntheta, nphi)`` (the grid of
        ``SphereGrid(degree)``) returning ``h(n)`` in mm, or the grid values.
        The box is read out along the coordinate axes.
    snapshots : bool
        Also store the represented function on the grid at every record
        (variable ``surface`` over ``time, theta, phi``).
    max_steps : int
        Abort (``PDEError``) after this many steps.
    tail_warn : float
        Warn (``RuntimeWarning``) when the spectral tail energy exceeds this.
    recentre_tol : float
        Radial representation: re-expand about the centroid when it drifts by
        more than this fraction of ``R_min``.
    on_failure : {"raise", "stop"}
        When convexity or star shape is lost during the run: raise, or return
        the trajectory up to that time with ``status`` "convexity_lost" /
        "star_shape_lost" and the explanation in the ``message`` attribute.

    Returns
    -------
    xarray.Dataset
        Over ``time``: ``u1 <= u2 <= u3`` (mm), ``y1, y2, y3`` as in
        :func:`beachsim.box.flows.steady_state`, and ``volume``, ``area``,
        ``min_radius``, ``tail_energy``, ``dt``, ``n_steps``,
        ``centroid_offset``; attributes hold every parameter and ``status``
        ("stop_fraction", "t_end", or with ``on_failure="stop"``
        "convexity_lost" / "star_shape_lost").

    Raises
    ------
    ValueError
        Bad arguments, or an initial body that is not convex.
    ConvexityLostError, StarShapeLostError
        The solution lost convexity / star shape during the run (message
        says where and what to change).
    """
    # ---------------------------------------------------------------- checks
    check_positive(b, "b", allow_zero=True)
    check_positive(c, "c", allow_zero=True)
    check_positive(nu_s, "nu_s", allow_zero=True)
    check_positive(nu_r, "nu_r", allow_zero=True)
    friction = nu_s > 0.0 or nu_r > 0.0
    if law is not None:
        friction_law(law)  # ValueError naming the laws if unknown
    if friction:
        with_speed = friction_law_names(friction=True, speed=True)
        if law not in with_speed:
            raise ValueError(f"law must be one of {', '.join(map(repr, with_speed))} (a law with a PDE speed) "
                             f"when nu_s={nu_s!r} or nu_r={nu_r!r} is positive; got {law!r}")
        if n is None:
            raise ValueError("n (exponent of the friction law, > 0) is required with friction; got None "
                             "(the box equations are the n -> infinity limit; try 10 to 40)")
        check_positive(n, "n")
    code = law_code(law) if (friction and law is not None) else 0
    check_choice(representation, "representation", REPRESENTATIONS)
    if representation == "auto":
        representation = "radial" if friction else "support"
    if representation == "support" and friction:
        raise ValueError("representation='support' does not support friction (flat faces make its radii "
                         "of curvature unbounded); use representation='radial' or 'auto'")
    if isinstance(degree, bool) or not isinstance(degree, (int, np.integer)):
        raise ValueError(f"degree must be an integer in [4, {MAX_DEGREE}]; got {degree!r}")
    check_in_range(degree, "degree", 4, MAX_DEGREE)
    check_in_range(dt_factor, "dt_factor", 0.0, 1.0, lo_open=True)
    if stop_fraction is not None:
        check_in_range(stop_fraction, "stop_fraction", 0.0, 1.0, lo_open=True, hi_open=True)
    if isinstance(max_steps, bool) or not isinstance(max_steps, (int, np.integer)) or max_steps < 1:
        raise ValueError(f"max_steps must be an integer >= 1; got {max_steps!r}")
    check_positive(tail_warn, "tail_warn")
    check_positive(recentre_tol, "recentre_tol")
    check_choice(on_failure, "on_failure", ("raise", "stop"))
    if (semi_axes is None) == (support is None):
        raise ValueError("give exactly one of semi_axes (ellipsoid, mm) and support (support function); "
                         f"got semi_axes={semi_axes!r}, support={'given' if support is not None else None}")

    # ---------------------------------------------------------------- set-up
    grid = SphereGrid(int(degree))
    if representation == "support":
        rep = SupportRep(grid, b, c)
    else:
        rep = RadialRep(grid, b, c, law=code, nu_s=nu_s, nu_r=nu_r, n=n if friction else 1.0,
                        recentre_tol=recentre_tol)
    if semi_axes is not None:
        axes = _check_semi_axes(semi_axes)
        u0 = rep.initial_from_semi_axes(axes)
        shape_attrs = {"initial_shape": "ellipsoid", "semi_axes": axes.tolist()}
    else:
        u0 = rep.initial_from_support(_support_map(support, grid))
        shape_attrs = {"initial_shape": "support function"}
    _, info0 = rep.rhs(u0)
    if info0.status != ST_OK:
        where = np.round(info0.where, 3).tolist()
        if info0.status == ST_NONCONVEX:
            raise ValueError(f"the initial body ({shape_attrs['initial_shape']}) is not convex at degree {degree}: "
                             f"a principal radius of curvature is {info0.min_radius!r} mm at direction {where}; "
                             "the allowed range is (0, inf) (a higher degree may resolve a sharp but convex body)")
        raise ValueError(f"the initial body ({shape_attrs['initial_shape']}) is not star-shaped about its centroid "
                         f"at degree {degree} (direction {where}): its radial function must be positive")
    w0 = np.sort(rep.widths(u0))
    if t_end is None:
        t_end = float(w0[0])
    check_positive(t_end, "t_end")
    if t_eval is not None:
        t_out = np.asarray(t_eval, dtype=float).ravel()
        if t_out.size == 0 or not np.all(np.isfinite(t_out)) or np.any(np.diff(t_out) <= 0) \
                or t_out[0] < 0.0 or t_out[-1] > t_end:
            raise ValueError(f"t_eval must be increasing, finite and within [0, t_end={t_end}]; got {t_eval!r}")
        record_steps = None
    else:
        if isinstance(record_every, bool) or not isinstance(record_every, (int, np.integer)) or record_every < 1:
            raise ValueError(f"record_every must be an integer >= 1 (accepted steps); got {record_every!r}")
        t_out = np.array([])
        record_steps = int(record_every)
    stop_size = None if stop_fraction is None else float(stop_fraction) * float(w0[2])

    def on_record(t, u):
        w = np.sort(rep.widths(u))
        rec = {"w": w, "tail": grid.tail_energy(u), **rep.measures(u)}
        if snapshots:
            rec["surface"] = rep.surface(u)
        return rec

    def size_of(u):
        return float(np.max(rep.widths(u)))

    post = rep.recentre if representation == "radial" else None
    res = integrate(rep, u0, t_out=t_out, t_end=float(t_end), dt_factor=float(dt_factor),
                    size_of=size_of, stop_size=stop_size, max_steps=int(max_steps), post_step=post,
                    on_record=on_record, size_lower_bound=getattr(rep, "size_lower_bound", None),
                    on_failure=on_failure, friction=friction, record_steps=record_steps)

    # ---------------------------------------------------------------- output
    recs = res.states
    u = np.array([r["w"] for r in recs])
    data = {"u1": u[:, 0], "u2": u[:, 1], "u3": u[:, 2],
            "y1": u[:, 0] / u[:, 2], "y2": u[:, 1] / u[:, 2], "y3": u[:, 2]}
    variables = {k: ("time", v, {"units": _BOX_VAR_ATTRS[k][0], "long_name": _BOX_VAR_ATTRS[k][1]})
                 for k, v in data.items()}
    diag = {"volume": [r["volume"] for r in recs], "area": [r["area"] for r in recs],
            "min_radius": [r["min_radius"] for r in recs], "tail_energy": [r["tail"] for r in recs],
            "dt": res.dts, "n_steps": res.steps, "centroid_offset": [r["centroid_offset"] for r in recs]}
    for k, v in diag.items():
        variables[k] = ("time", np.asarray(v, dtype=float if k != "n_steps" else np.int64),
                        {"units": _DIAG_ATTRS[k][0], "long_name": _DIAG_ATTRS[k][1]})
    coords = {"time": ("time", np.asarray(res.times),
                       {"units": "1", "long_name": "time in units where the Eikonal speed is 1 mm per unit"})}
    if snapshots:
        variables["surface"] = (("time", "theta", "phi"), np.array([r["surface"] for r in recs]),
                                {"units": "mm", "long_name": rep.function_name})
        coords["theta"] = ("theta", grid.theta, {"units": "rad", "long_name": "colatitude (Gauss-Legendre)"})
        coords["phi"] = ("phi", grid.phi, {"units": "rad", "long_name": "longitude"})
    ds = xr.Dataset(variables, coords=coords)
    all_u = np.concatenate([u.ravel(), ds["volume"].values])
    if not np.all(np.isfinite(all_u)):
        raise FloatingPointError("pde.evolve produced a non-finite read-out; this is a bug, please report "
                                 "it with the arguments used")
    max_tail = float(np.max(ds["tail_energy"].values))
    ds.attrs.update({
        "flow": "pde", "equation": "v = 1 + 2bH + cK" + (" + f(R, Rmin, Rmax)" if friction else ""),
        "representation": rep.name, "scheme": "IMEX ARS(2,2,2), stabilised, adaptive step",
        "degree": int(degree), "ntheta": grid.ntheta, "nphi": grid.nphi,
        "b": float(b), "c": float(c), "nu_s": float(nu_s), "nu_r": float(nu_r),
        "law": law if (friction and law) else "none", "n": float(n) if friction else float("nan"),
        "dt_factor": float(dt_factor), "t_end": float(t_end),
        "record_every": int(record_steps) if record_steps is not None else 0,
        "stop_fraction": float(stop_fraction) if stop_fraction is not None else float("nan"),
        "status": res.status, "message": res.message, "n_steps_total": int(res.n_steps), "n_rejected": int(res.n_rejected),
        "n_recentre": int(getattr(rep, "n_recentre", 0)), "max_tail_energy": max_tail,
        "beachsim_version": __version__,
        "references": f"{PAPER_REFERENCE}; W. J. Bloore (1977)",
        **shape_attrs,
    })
    if max_tail > tail_warn:
        warnings.warn(f"pde.evolve: spectral tail energy reached {max_tail:.2g} > tail_warn={tail_warn:g} at "
                      f"degree {degree}; the shape is under-resolved, raise degree", RuntimeWarning, stacklevel=2)
    return ds
