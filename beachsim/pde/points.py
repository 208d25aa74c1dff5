"""Point evaluation of spherical-harmonic expansions and extrema on the surface.

Compiled kernels that evaluate a real field given by ducc0-ordered ``a_lm``
(see :mod:`beachsim.pde.sphere_grid`) at arbitrary unit vectors, by the
standard stable recursion for orthonormal associated Legendre functions
(Condon-Shortley phase, the convention of ducc0), and that refine extrema of
surface quantities beyond the grid:

* ``R_min``, ``R_max``: extreme distances of the surface from the centroid
  (the friction laws depend on them, and ``r1^-n`` with a large ``n`` is
  sensitive to a grid-sized error in ``R_min``);
* the support value ``h(e) = max_x x . e`` of a body given by its radial
  function (the exact box read-out ``u_i = (h(e_i) + h(-e_i)) / 2``);
* the radial function of a body given by its support function,
  ``r(e) = min_{n . e > 0} h(n) / (n . e)``;
* re-centring a radial function about a new origin.

Each extremum starts from the best grid point (and, for the symmetric pairs
of a centred body, from the best grid point in the opposite hemisphere) and
is refined by Newton's method in a tangent plane with a 9-point
finite-difference stencil of step ``1e-4`` rad on the spectral interpolant:
the value at a smooth extremum is then accurate to about 1e-12 relative
(second order in the position error), far below the truncation error of the
expansion. Only spin-0 evaluations are needed, so the coordinate poles are
not special.
"""
from __future__ import annotations

import math

import numba
import numpy as np

_jit = numba.njit(cache=True)

_INV_SQRT_4PI = 1.0 / math.sqrt(4.0 * math.pi)
_FD = 1e-4          # finite-difference step of the Newton stencil, rad
_MAX_STEP = 0.25    # largest Newton step, rad
_N_NEWTON = 8

# objective codes of :func:`objective` (passed as np.int64(...) inside kernels: a bare constant
# would be typed as a literal and compile one specialisation per code)
OBJ_DIST = 0        # sign * |r(w) w - c|           (R_min with sign +1, R_max with -1)
OBJ_SUPPORT = 1     # -(r(w) w . e)                 (support value of a radial body)
OBJ_RADIAL = 2      # h(w) / (w . e)                (radial function of a support body)


@_jit
def sh_eval(alm, lmax, x, y, z):
    """Value at the unit vector ``(x, y, z)`` of the real field with coefficients ``alm``."""
    st = math.sqrt(x * x + y * y)
    ct = z
    phi = math.atan2(y, x)
    eim = complex(math.cos(phi), math.sin(phi))
    em = complex(1.0, 0.0)
    pmm = _INV_SQRT_4PI
    total = 0.0
    for m in range(lmax + 1):
        if m > 0:
            pmm = -pmm * math.sqrt((2.0 * m + 1.0) / (2.0 * m)) * st
            em = em * eim
        base = m * (2 * lmax + 1 - m) // 2
        acc = alm[base + m] * pmm
        if m < lmax:
            p_prev = pmm
            p_cur = math.sqrt(2.0 * m + 3.0) * ct * pmm
            acc += alm[base + m + 1] * p_cur
            for ll in range(m + 2, lmax + 1):
                a = math.sqrt((4.0 * ll * ll - 1.0) / (ll * ll - m * m))
                bb = math.sqrt(((ll - 1.0) ** 2 - m * m) / (4.0 * (ll - 1.0) ** 2 - 1.0))
                p_new = a * (ct * p_cur - bb * p_prev)
                acc += alm[base + ll] * p_new
                p_prev, p_cur = p_cur, p_new
        if m == 0:
            total += acc.real
        else:
            total += 2.0 * (acc * em).real
    return total


@_jit
def sh_eval_points(alm, lmax, pts):
    """Values at the unit vectors ``pts`` (shape (n, 3))."""
    out = np.empty(pts.shape[0])
    for i in range(pts.shape[0]):
        out[i] = sh_eval(alm, lmax, pts[i, 0], pts[i, 1], pts[i, 2])
    return out


@_jit
def objective(code, alm, lmax, x, y, z, p):
    """Objective ``code`` (``OBJ_*``) at the unit vector ``(x, y, z)``; parameters ``p`` (4,)."""
    f = sh_eval(alm, lmax, x, y, z)
    if code == OBJ_DIST:
        dx, dy, dz = f * x - p[0], f * y - p[1], f * z - p[2]
        return p[3] * math.sqrt(dx * dx + dy * dy + dz * dz)
    if code == OBJ_SUPPORT:
        return -f * (x * p[0] + y * p[1] + z * p[2])
    proj = x * p[0] + y * p[1] + z * p[2]
    if proj <= 1e-12:
        return np.inf
    return f / proj


@_jit
def _normalise(x, y, z):
    n = math.sqrt(x * x + y * y + z * z)
    return x / n, y / n, z / n


@_jit
def _frame(x, y, z):
    """Two unit tangent vectors at the unit vector ``(x, y, z)``."""
    if abs(x) <= abs(y) and abs(x) <= abs(z):
        ax, ay, az = 1.0, 0.0, 0.0
    elif abs(y) <= abs(z):
        ax, ay, az = 0.0, 1.0, 0.0
    else:
        ax, ay, az = 0.0, 0.0, 1.0
    t1x, t1y, t1z = _normalise(y * az - z * ay, z * ax - x * az, x * ay - y * ax)
    t2x, t2y, t2z = y * t1z - z * t1y, z * t1x - x * t1z, x * t1y - y * t1x
    return t1x, t1y, t1z, t2x, t2y, t2z


@_jit
def _at(code, alm, lmax, w, t1, t2, s1, s2, p):
    x, y, z = _normalise(w[0] + s1 * t1[0] + s2 * t2[0], w[1] + s1 * t1[1] + s2 * t2[1],
                         w[2] + s1 * t1[2] + s2 * t2[2])
    return objective(code, alm, lmax, x, y, z, p)


@_jit
def refine_min(code, alm, lmax, w0, p):
    """Local minimum of objective ``code`` near the unit vector ``w0``.

    Returns ``(value, w)``: the minimum and its location (unit 3-vector).
    """
    w = np.empty(3)
    w[0], w[1], w[2] = _normalise(w0[0], w0[1], w0[2])
    t1 = np.empty(3)
    t2 = np.empty(3)
    e = _FD
    g0 = objective(code, alm, lmax, w[0], w[1], w[2], p)
    for _ in range(_N_NEWTON):
        t1[0], t1[1], t1[2], t2[0], t2[1], t2[2] = _frame(w[0], w[1], w[2])
        gp0 = _at(code, alm, lmax, w, t1, t2, e, 0.0, p)
        gm0 = _at(code, alm, lmax, w, t1, t2, -e, 0.0, p)
        g0p = _at(code, alm, lmax, w, t1, t2, 0.0, e, p)
        g0m = _at(code, alm, lmax, w, t1, t2, 0.0, -e, p)
        gpp = _at(code, alm, lmax, w, t1, t2, e, e, p)
        gpm = _at(code, alm, lmax, w, t1, t2, e, -e, p)
        gmp = _at(code, alm, lmax, w, t1, t2, -e, e, p)
        gmm = _at(code, alm, lmax, w, t1, t2, -e, -e, p)
        d1 = (gp0 - gm0) / (2.0 * e)
        d2 = (g0p - g0m) / (2.0 * e)
        h11 = (gp0 - 2.0 * g0 + gm0) / (e * e)
        h22 = (g0p - 2.0 * g0 + g0m) / (e * e)
        h12 = (gpp - gpm - gmp + gmm) / (4.0 * e * e)
        det = h11 * h22 - h12 * h12
        if not (math.isfinite(d1) and math.isfinite(d2)):
            break
        if h11 > 0.0 and det > 0.0:
            s1 = -(h22 * d1 - h12 * d2) / det
            s2 = -(h11 * d2 - h12 * d1) / det
        else:
            # not locally convex: a bounded gradient step
            gn = math.sqrt(d1 * d1 + d2 * d2)
            if gn == 0.0:
                break
            s1, s2 = -_FD * 10.0 * d1 / gn, -_FD * 10.0 * d2 / gn
        step = math.sqrt(s1 * s1 + s2 * s2)
        if step > _MAX_STEP:
            s1 *= _MAX_STEP / step
            s2 *= _MAX_STEP / step
        g_new = _at(code, alm, lmax, w, t1, t2, s1, s2, p)
        if not g_new <= g0:
            break        # no further decrease: converged (or the quadratic model failed)
        w[0], w[1], w[2] = _normalise(w[0] + s1 * t1[0] + s2 * t2[0], w[1] + s1 * t1[1] + s2 * t2[1],
                                      w[2] + s1 * t1[2] + s2 * t2[2])
        g0 = g_new
        if step < 1e-9:
            break
    return g0, w


@_jit
def _best_two(vals, xyz):
    """Grid points of the smallest value and of the smallest value in the hemisphere opposite it."""
    nt, nph = vals.shape
    bi, bj, best = 0, 0, np.inf
    for i in range(nt):
        for j in range(nph):
            if vals[i, j] < best:
                best, bi, bj = vals[i, j], i, j
    w1 = np.array([xyz[0, bi, bj], xyz[1, bi, bj], xyz[2, bi, bj]])
    ci, cj, best2 = bi, bj, np.inf
    for i in range(nt):
        for j in range(nph):
            if xyz[0, i, j] * w1[0] + xyz[1, i, j] * w1[1] + xyz[2, i, j] * w1[2] < 0.0:
                if vals[i, j] < best2:
                    best2, ci, cj = vals[i, j], i, j
    w2 = np.array([xyz[0, ci, cj], xyz[1, ci, cj], xyz[2, ci, cj]])
    return w1, w2


@_jit
def _grid_objective(code, rmap, xyz, p):
    nt, nph = rmap.shape
    vals = np.empty((nt, nph))
    for i in range(nt):
        for j in range(nph):
            f = rmap[i, j]
            x, y, z = xyz[0, i, j], xyz[1, i, j], xyz[2, i, j]
            if code == OBJ_DIST:
                dx, dy, dz = f * x - p[0], f * y - p[1], f * z - p[2]
                vals[i, j] = p[3] * math.sqrt(dx * dx + dy * dy + dz * dz)
            else:
                vals[i, j] = -f * (x * p[0] + y * p[1] + z * p[2])
    return vals


@_jit
def _global_min(code, alm, lmax, rmap, xyz, p):
    vals = _grid_objective(code, rmap, xyz, p)
    w1, w2 = _best_two(vals, xyz)
    g1, _ = refine_min(code, alm, lmax, w1, p)
    g2, _ = refine_min(code, alm, lmax, w2, p)
    return min(g1, g2)


@_jit
def distance_extrema(alm, lmax, rmap, xyz, cx, cy, cz):
    """``(R_min, R_max)``: extreme distances from ``c`` of the surface ``x = r(w) w``.

    ``alm`` are the coefficients of ``r`` and ``rmap`` its grid values.
    """
    p = np.array([cx, cy, cz, 1.0])
    rmin = _global_min(np.int64(OBJ_DIST), alm, lmax, rmap, xyz, p)
    p[3] = -1.0
    rmax = -_global_min(np.int64(OBJ_DIST), alm, lmax, rmap, xyz, p)
    return rmin, rmax


@_jit
def radial_support(alm, lmax, rmap, xyz, ex, ey, ez):
    """Support value ``h(e) = max_w r(w) w . e`` of the body with radial function ``r``."""
    p = np.array([ex, ey, ez, 0.0])
    return -_global_min(np.int64(OBJ_SUPPORT), alm, lmax, rmap, xyz, p)


@_jit
def radial_from_support(h_alm, lmax, hmap, xyz):
    """Radial function on the grid of the body with support function ``h`` (origin inside).

    ``r(e) = min_{n . e > 0} h(n) / (n . e)``: a brute-force search over the
    grid normals (every ``max(1, lmax // 16)``-th in each direction, so the
    cost stays ~(16 / lmax)^2 N^2), then Newton refinement on the interpolant.
    """
    nt, nph = hmap.shape
    stride = max(1, lmax // 16)
    out = np.empty((nt, nph))
    p = np.zeros(4)
    for i in range(nt):
        for j in range(nph):
            ex, ey, ez = xyz[0, i, j], xyz[1, i, j], xyz[2, i, j]
            best = np.inf
            bi, bj = i, j
            for k in range(0, nt, stride):
                for q in range(0, nph, stride):
                    proj = xyz[0, k, q] * ex + xyz[1, k, q] * ey + xyz[2, k, q] * ez
                    if proj > 1e-12:
                        v = hmap[k, q] / proj
                        if v < best:
                            best, bi, bj = v, k, q
            p[0], p[1], p[2] = ex, ey, ez
            w0 = np.array([xyz[0, bi, bj], xyz[1, bi, bj], xyz[2, bi, bj]])
            g, _ = refine_min(np.int64(OBJ_RADIAL), h_alm, lmax, w0, p)
            out[i, j] = min(g, best)
    return out


@_jit
def recentre_radial(alm, lmax, rmap, xyz, cx, cy, cz):
    """Radial function on the grid about the point ``c`` of the body with radial function ``r``.

    For every grid direction ``w`` solves ``|c + s w| = r(dir(c + s w))`` for
    ``s`` by the secant method (``c`` must be well inside the body).
    """
    nt, nph = rmap.shape
    out = np.empty((nt, nph))
    for i in range(nt):
        for j in range(nph):
            wx, wy, wz = xyz[0, i, j], xyz[1, i, j], xyz[2, i, j]
            s0 = rmap[i, j]
            s1 = s0 * 1.001
            f0 = 0.0
            f1 = 0.0
            for it in range(40):
                if it == 0:
                    px, py, pz = cx + s0 * wx, cy + s0 * wy, cz + s0 * wz
                    nrm = math.sqrt(px * px + py * py + pz * pz)
                    f0 = nrm - sh_eval(alm, lmax, px / nrm, py / nrm, pz / nrm)
                px, py, pz = cx + s1 * wx, cy + s1 * wy, cz + s1 * wz
                nrm = math.sqrt(px * px + py * py + pz * pz)
                f1 = nrm - sh_eval(alm, lmax, px / nrm, py / nrm, pz / nrm)
                if f1 == f0:
                    break
                s2 = s1 - f1 * (s1 - s0) / (f1 - f0)
                s0, f0 = s1, f1
                s1 = s2
                if abs(s1 - s0) < 1e-14 * abs(s1):
                    break
            out[i, j] = s1
    return out
