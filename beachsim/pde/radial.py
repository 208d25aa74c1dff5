"""Radial-function representation of a star-shaped convex body (collisional + frictional flow).

The surface is ``x(w) = r(w) w`` over the unit sphere, with ``w`` measured
from the origin, which is kept at the centroid. With the surface gradient
``(r_t, r_p)`` and covariant Hessian ``r_ij`` of ``r`` in the orthonormal
frame ``(e_theta, e_phi)``, ``W = sqrt(r^2 + |grad r|^2)``, the metric and
second fundamental form of the surface are

    g_ij = r^2 d_ij + r_i r_j,     b_ij = (r^2 d_ij + 2 r_i r_j - r r_ij) / W,

so ``K = det b / det g`` (``det g = r^2 W^2``) and ``2 H = tr(g^-1 b)``. A
surface moving inward along its normal with speed ``V`` has
``dr/dt = -V W / r`` (the ray from the centroid meets the normal at the
angle whose cosine is ``r / W``). Here
``V = 1 + 2 b H + c K + f(R, R_min, R_max)``: Bloore's speed through
:func:`beachsim.box.collisional.bloore_speed` plus a friction law of
:mod:`beachsim.pde.laws`, with ``R = |x - centroid|``.

Sliding friction flattens faces; a flat face ``r = d / cos(angle)`` is
smooth, so the expansion of ``r`` keeps converging spectrally where that of
the support function would not.

The box half-axes are the support values ``u_i = (h(e_i) + h(-e_i)) / 2``
with ``h(e) = max_w r(w) w . e`` (refined off the grid,
:func:`beachsim.pde.points.radial_support`); the volume is
``(1/3) int r^3 dOmega`` and the centroid ``(1/4V) int r^4 w dOmega``.
"""
from __future__ import annotations

import math

import numba
import numpy as np

from beachsim.box.collisional import bloore_speed
from beachsim.box.friction import check_law_code
from beachsim.pde.laws import friction_speed
from beachsim.pde.points import distance_extrema, radial_from_support, radial_support, recentre_radial
from beachsim.pde.sphere_grid import SphereGrid
from beachsim.pde.status import RhsInfo, ST_NONCONVEX, ST_NOT_STAR, ST_OK

_jit = numba.njit(cache=True)

#: smallest allowed cosine between the ray from the centroid and the normal
STAR_COS_MIN = 1e-3


@_jit
def radial_curvatures(r, gt, gp, lap, q, u):
    """Mean and Gauss curvature (1/mm, 1/mm^2) and ``W = sqrt(r^2 + |grad r|^2)`` at one point."""
    htt = 0.5 * (lap + q)
    hpp = 0.5 * (lap - q)
    htp = 0.5 * u
    w = math.sqrt(r * r + gt * gt + gp * gp)
    b11 = (r * r + 2.0 * gt * gt - r * htt) / w
    b22 = (r * r + 2.0 * gp * gp - r * hpp) / w
    b12 = (2.0 * gt * gp - r * htp) / w
    g11 = r * r + gt * gt
    g22 = r * r + gp * gp
    g12 = gt * gp
    detg = r * r * w * w
    k = (b11 * b22 - b12 * b12) / detg
    hm = 0.5 * (g22 * b11 - 2.0 * g12 * b12 + g11 * b22) / detg
    return hm, k, w


@_jit
def radial_speed_kernel(r, gt, gp, lap, q, u, xyz, b, c, law, nu_s, nu_r, n,
                        cx, cy, cz, r_min, r_max, drdt, wmap):
    """``dr/dt`` on the grid (mm per unit time) and the shape information.

    Returns ``(status, i_worst, j_worst, min_radius, d_max, t_scale)`` as
    :func:`beachsim.pde.support.support_speed_kernel`; ``ST_NOT_STAR`` when
    ``r <= 0`` or the cosine ``r / W`` between ray and normal drops below
    ``STAR_COS_MIN``. ``d_max = max (b + c k1) / r^2`` is the linearised
    diffusivity of ``dr/dt`` (``k1`` the larger principal curvature).
    """
    nt, nph = r.shape
    rmin = np.inf
    iw, jw = 0, 0
    dmax = 0.0
    tmin = np.inf
    for i in range(nt):
        for j in range(nph):
            rr = r[i, j]
            if not (rr > 0.0) or not math.isfinite(rr):
                return ST_NOT_STAR, i, j, np.nan, 0.0, 0.0
            hm, k, w = radial_curvatures(rr, gt[i, j], gp[i, j], lap[i, j], q[i, j], u[i, j])
            wmap[i, j] = w
            if not (rr / w >= STAR_COS_MIN):
                return ST_NOT_STAR, i, j, np.nan, 0.0, 0.0
            disc = hm * hm - k
            sq = math.sqrt(disc) if disc > 0.0 else 0.0
            k1 = hm + sq
            k2 = hm - sq
            if not (k2 > 0.0) or not math.isfinite(k1):
                return ST_NONCONVEX, i, j, (1.0 / k2 if k2 != 0.0 else -np.inf), 0.0, 0.0
            rad = 1.0 / k1
            if rad < rmin:
                rmin, iw, jw = rad, i, j
            v = bloore_speed(hm, k, b, c)
            if law != 0:
                x = rr * xyz[0, i, j] - cx
                y = rr * xyz[1, i, j] - cy
                z = rr * xyz[2, i, j] - cz
                v += friction_speed(law, math.sqrt(x * x + y * y + z * z), r_min, r_max, nu_s, nu_r, n)
            drdt[i, j] = -v * w / rr
            d = (b + c * k1) / (rr * rr)
            if d > dmax:
                dmax = d
            t = rad / v
            if t < tmin:
                tmin = t
    return ST_OK, iw, jw, rmin, dmax, tmin


@_jit
def curvature_maps(r, gt, gp, lap, q, u):
    """Mean and Gauss curvature maps (1/mm, 1/mm^2) of the radial surface."""
    hm = np.empty(r.shape)
    k = np.empty(r.shape)
    for i in range(r.shape[0]):
        for j in range(r.shape[1]):
            hm[i, j], k[i, j], _ = radial_curvatures(r[i, j], gt[i, j], gp[i, j], lap[i, j], q[i, j], u[i, j])
    return hm, k


@_jit
def centroid_kernel(r, xyz, weights):
    """Volume (mm^3) and centroid (mm) of the body ``r`` by grid quadrature."""
    nt, nph = r.shape
    vol = 0.0
    mx = 0.0
    my = 0.0
    mz = 0.0
    for i in range(nt):
        for j in range(nph):
            r3 = r[i, j] ** 3 * weights[i, j]
            vol += r3
            r4 = 0.25 * r3 * r[i, j]
            mx += r4 * xyz[0, i, j]
            my += r4 * xyz[1, i, j]
            mz += r4 * xyz[2, i, j]
    vol /= 3.0
    return vol, mx / vol, my / vol, mz / vol


class RadialRep:
    """Collisional and frictional flow of a body in its radial function ``r`` (mm) about the centroid.

    Parameters
    ----------
    grid : SphereGrid
        Transforms and grid.
    b, c : float
        Bloore coefficients (mm, mm^2).
    law : int
        Friction law code (0 none, 1 friction10, 2 friction_multi).
    nu_s, nu_r : float
        Friction coefficients, mm per unit time.
    n : float
        Exponent of the friction law (ignored without friction).
    recentre_tol : float
        Re-expand ``r`` about the centroid when the centroid has moved by more
        than this fraction of the smallest distance ``R_min``.
    """

    name = "radial"
    function_name = "radial function r(w) about the centroid, mm"

    def __init__(self, grid: SphereGrid, b: float, c: float, law: int = 0, nu_s: float = 0.0,
                 nu_r: float = 0.0, n: float = 1.0, recentre_tol: float = 1e-3):
        self.grid = grid
        self.b, self.c = float(b), float(c)
        self.law = check_law_code(law) if (nu_s > 0.0 or nu_r > 0.0) else 0
        self.nu_s, self.nu_r, self.n = float(nu_s), float(nu_r), float(n)
        self.recentre_tol = float(recentre_tol)
        shape = (grid.ntheta, grid.nphi)
        self._drdt = np.empty(shape)
        self._w = np.empty(shape)
        self.n_recentre = 0

    # ---------------------------------------------------------------- state
    def initial_from_semi_axes(self, a) -> np.ndarray:
        """Coefficients of ``r(w) = (sum w_i^2 / a_i^2)^(-1/2)`` (ellipsoid, semi-axes ``a`` in mm)."""
        a = np.asarray(a, dtype=float)
        return self.grid.from_function(
            lambda x: 1.0 / np.sqrt((x[0] / a[0]) ** 2 + (x[1] / a[1]) ** 2 + (x[2] / a[2]) ** 2))

    def initial_from_support(self, hmap: np.ndarray) -> np.ndarray:
        """Radial function about the centroid of the body with support values ``hmap`` on the grid.

        The origin must lie inside the body (``h > 0``); the result is
        re-centred on the centroid.
        """
        g = self.grid
        h_alm = g.analysis(hmap)
        rmap = radial_from_support(h_alm, g.lmax, g.synthesis(h_alm), g.xyz)
        return self.recentre(g.analysis(rmap), force=True)

    def surface(self, alm: np.ndarray) -> np.ndarray:
        """Grid values of ``r``, mm."""
        return self.grid.synthesis(alm)

    def centroid(self, alm: np.ndarray) -> tuple[float, np.ndarray]:
        """Volume (mm^3) and centroid (mm, relative to the origin of ``r``)."""
        g = self.grid
        vol, cx, cy, cz = centroid_kernel(g.synthesis(alm), g.xyz, g.weights)
        return vol, np.array([cx, cy, cz])

    def recentre(self, alm: np.ndarray, force: bool = False) -> np.ndarray:
        """Re-expand about the centroid if it moved by more than ``recentre_tol R_min`` (or if ``force``)."""
        g = self.grid
        for _ in range(4):
            rmap = g.synthesis(alm)
            _, cen = self.centroid(alm)
            off = float(np.linalg.norm(cen))
            if off <= self.recentre_tol * float(rmap.min()) and not force:
                return alm
            if off <= 1e-13 * float(rmap.max()):
                return alm
            alm = g.analysis(recentre_radial(alm, g.lmax, rmap, g.xyz, cen[0], cen[1], cen[2]))
            self.n_recentre += 1
            force = False
        return alm

    # ---------------------------------------------------------------- flow
    def rhs(self, alm: np.ndarray) -> tuple[np.ndarray, RhsInfo]:
        """``dr_lm/dt`` and the stiffness / step / convexity / star-shape information."""
        g = self.grid
        r = g.synthesis(alm)
        grad = g.gradient(alm)
        lap, q, u = g.hessian(alm)
        if self.law != 0:
            _, cx, cy, cz = centroid_kernel(r, g.xyz, g.weights)
            r_min, r_max = distance_extrema(alm, g.lmax, r, g.xyz, cx, cy, cz)
        else:
            cx = cy = cz = 0.0
            r_min = r_max = 1.0
        st, iw, jw, rmin, dmax, tmin = radial_speed_kernel(
            r, grad[0], grad[1], lap, q, u, g.xyz, self.b, self.c, self.law, self.nu_s, self.nu_r,
            self.n, cx, cy, cz, r_min, r_max, self._drdt, self._w)
        info = RhsInfo(st, rmin, dmax, tmin, g.xyz[:, iw, jw].copy())
        if st != ST_OK:
            return None, info
        return g.analysis(self._drdt), info

    # ---------------------------------------------------------------- read-out
    def widths(self, alm: np.ndarray) -> np.ndarray:
        """Half-widths ``(h(e) + h(-e)) / 2`` along the coordinate axes (x, y, z), mm."""
        g = self.grid
        r = g.synthesis(alm)
        out = np.empty(3)
        for k in range(3):
            e = np.zeros(3)
            e[k] = 1.0
            out[k] = 0.5 * (radial_support(alm, g.lmax, r, g.xyz, e[0], e[1], e[2])
                            + radial_support(alm, g.lmax, r, g.xyz, -e[0], -e[1], -e[2]))
        return out

    def curvatures(self, alm: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Mean and Gauss curvature on the grid (1/mm, 1/mm^2) at the surface points ``r(w) w``."""
        g = self.grid
        grad = g.gradient(alm)
        lap, q, u = g.hessian(alm)
        return curvature_maps(g.synthesis(alm), grad[0], grad[1], lap, q, u)

    def size_lower_bound(self, alm: np.ndarray) -> float:
        """Largest half-width along the axes from the grid points alone (never above the exact one), mm."""
        g = self.grid
        x = g.synthesis(alm) * g.xyz
        return float(np.max(0.5 * (x.max(axis=(1, 2)) - x.min(axis=(1, 2)))))

    def measures(self, alm: np.ndarray) -> dict:
        """Volume (mm^3), area (mm^2), smallest radius of curvature (mm), centroid offset (mm)."""
        g = self.grid
        r = g.synthesis(alm)
        vol, cx, cy, cz = centroid_kernel(r, g.xyz, g.weights)
        _, info = self._collisional_info(alm)
        return {"volume": vol, "area": g.integrate(r * self._w), "min_radius": info.min_radius,
                "centroid_offset": math.sqrt(cx * cx + cy * cy + cz * cz)}

    def _collisional_info(self, alm):
        law = self.law
        self.law = 0
        try:
            return self.rhs(alm)
        finally:
            self.law = law
