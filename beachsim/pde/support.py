"""Support-function representation of a convex body (collisional flow).

The body is ``K = {x : x . n <= h(n) for all unit n}``. Its principal radii
of curvature at the point with outer normal ``n`` are the eigenvalues of
``W = Hess_S h + h I`` (covariant Hessian on the unit sphere), so with
``T = Lap h + 2 h`` and the trace-free Hessian ``(q, u) = (H_tt - H_pp, 2 H_tp)``

    R_1,2 = T / 2 -+ sqrt(q^2 + u^2) / 2.

A surface moving inward along the normal with speed ``v`` has
``dh/dt = -v(n)``; here ``v`` is Bloore's speed ``1 + 2 b H + c K`` with
``H = (1/R1 + 1/R2) / 2`` and ``K = 1 / (R1 R2)``, evaluated by
:func:`beachsim.box.collisional.bloore_speed`. The box half-axes are read out exactly as
``u_i = (h(e_i) + h(-e_i)) / 2``, the volume as ``(1/3) int h R1 R2 dOmega``.
Degree 1 of ``h`` is a translation (``W`` ignores it) and is kept at zero:
the body stays centred on its Steiner point.

Friction is not offered here: sliding flattens faces, where ``R1, R2`` grow
without bound and the expansion of ``h`` converges only algebraically; the
radial representation (:mod:`beachsim.pde.radial`) handles it.
"""
from __future__ import annotations

import math

import numba
import numpy as np

from beachsim.box.collisional import bloore_speed
from beachsim.pde.points import sh_eval
from beachsim.pde.sphere_grid import SphereGrid
from beachsim.pde.status import RhsInfo, ST_NONCONVEX, ST_OK

_jit = numba.njit(cache=True)


@_jit
def support_speed_kernel(h, lap, q, u, b, c, v, r1_out, r2_out):
    """Bloore speed on the grid from the support function and its Hessian parts.

    Fills ``v`` (mm per unit time) and the radii ``r1_out <= r2_out`` (mm).
    Returns ``(status, i_worst, j_worst, min_radius, d_max, t_scale)``:
    ``ST_NONCONVEX`` if a radius is not positive (or not finite), the grid
    point of the smallest radius, that radius (mm), the largest linearised
    diffusivity ``(b + c k2) k1^2`` (mm^2 per unit time, ``k = 1/R``) and the
    smallest ``R1 / v`` (time).
    """
    nt, nph = h.shape
    status = ST_OK
    rmin = np.inf
    iw, jw = 0, 0
    dmax = 0.0
    tmin = np.inf
    for i in range(nt):
        for j in range(nph):
            tr = lap[i, j] + 2.0 * h[i, j]
            s = 0.5 * math.sqrt(q[i, j] * q[i, j] + u[i, j] * u[i, j])
            ra = 0.5 * tr - s
            r1_out[i, j] = ra
            r2_out[i, j] = 0.5 * tr + s
            if not math.isfinite(ra):
                return ST_NONCONVEX, i, j, np.nan, 0.0, 0.0
            if ra < rmin:
                rmin, iw, jw = ra, i, j
    if not (rmin > 0.0):
        return ST_NONCONVEX, iw, jw, rmin, 0.0, 0.0
    for i in range(nt):
        for j in range(nph):
            k1 = 1.0 / r1_out[i, j]
            k2 = 1.0 / r2_out[i, j]
            vv = bloore_speed(0.5 * (k1 + k2), k1 * k2, b, c)
            v[i, j] = vv
            d = (b + c * k2) * k1 * k1
            if d > dmax:
                dmax = d
            t = r1_out[i, j] / vv
            if t < tmin:
                tmin = t
    return status, iw, jw, rmin, dmax, tmin


@_jit
def axis_widths(alm, lmax):
    """``(h(e_i) + h(-e_i)) / 2`` for the three coordinate axes, mm."""
    out = np.empty(3)
    for k in range(3):
        e = [0.0, 0.0, 0.0]
        e[k] = 1.0
        out[k] = 0.5 * (sh_eval(alm, lmax, e[0], e[1], e[2]) + sh_eval(alm, lmax, -e[0], -e[1], -e[2]))
    return out


class SupportRep:
    """Collisional flow of a convex body in its support function ``h`` (mm).

    Parameters
    ----------
    grid : SphereGrid
        Transforms and grid.
    b, c : float
        Bloore coefficients (mm, mm^2).
    """

    name = "support"
    function_name = "support function h(n), mm"

    def __init__(self, grid: SphereGrid, b: float, c: float):
        self.grid = grid
        self.b, self.c = float(b), float(c)
        shape = (grid.ntheta, grid.nphi)
        self._v = np.empty(shape)
        self._r1 = np.empty(shape)
        self._r2 = np.empty(shape)

    # ---------------------------------------------------------------- state
    def initial_from_semi_axes(self, a) -> np.ndarray:
        """Coefficients of ``h(n) = sqrt(sum a_i^2 n_i^2)`` (ellipsoid, semi-axes ``a`` in mm)."""
        a = np.asarray(a, dtype=float)
        return self.grid.from_function(
            lambda x: np.sqrt((a[0] * x[0]) ** 2 + (a[1] * x[1]) ** 2 + (a[2] * x[2]) ** 2))

    def initial_from_support(self, hmap: np.ndarray) -> np.ndarray:
        """Coefficients of a support function given by its grid values (degree 1 removed)."""
        return self.grid.zero_degree_one(self.grid.analysis(hmap))

    def surface(self, alm: np.ndarray) -> np.ndarray:
        """Grid values of ``h``, mm."""
        return self.grid.synthesis(alm)

    # ---------------------------------------------------------------- flow
    def rhs(self, alm: np.ndarray) -> tuple[np.ndarray, RhsInfo]:
        """``dh_lm/dt`` (degree 1 zero) and the stiffness / step / convexity information."""
        g = self.grid
        h = g.synthesis(alm)
        lap, q, u = g.hessian(alm)
        st, iw, jw, rmin, dmax, tmin = support_speed_kernel(h, lap, q, u, self.b, self.c,
                                                            self._v, self._r1, self._r2)
        info = RhsInfo(st, rmin, dmax, tmin, g.xyz[:, iw, jw].copy())
        if st != ST_OK:
            return None, info
        dalm = -g.analysis(self._v)
        dalm[g.l == 1] = 0.0
        return dalm, info

    # ---------------------------------------------------------------- read-out
    def widths(self, alm: np.ndarray) -> np.ndarray:
        """Half-widths of the body along the coordinate axes (x, y, z), mm."""
        return axis_widths(alm, self.grid.lmax)

    def curvatures(self, alm: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Mean and Gauss curvature on the grid (1/mm, 1/mm^2) at the points with normals ``grid.xyz``."""
        g = self.grid
        h = g.synthesis(alm)
        lap, q, u = g.hessian(alm)
        support_speed_kernel(h, lap, q, u, self.b, self.c, self._v, self._r1, self._r2)
        k1, k2 = 1.0 / self._r1, 1.0 / self._r2
        return 0.5 * (k1 + k2), k1 * k2

    def measures(self, alm: np.ndarray) -> dict:
        """Volume (mm^3), area (mm^2), smallest radius of curvature (mm) of the body."""
        g = self.grid
        h = g.synthesis(alm)
        lap, q, u = g.hessian(alm)
        st, _, _, rmin, _, _ = support_speed_kernel(h, lap, q, u, self.b, self.c, self._v, self._r1, self._r2)
        dA = self._r1 * self._r2
        return {"volume": g.integrate(h * dA) / 3.0, "area": g.integrate(dA), "min_radius": rmin,
                "centroid_offset": 0.0}
