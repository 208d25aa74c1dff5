"""Geometry of the box flows: loitering, bracketing, attractivity, critical friction.

All of it is built from the kernels in :mod:`beachsim.box.collisional` and
:mod:`beachsim.box.friction`; the only new algebra is solving for the roots,
slopes and linear systems the paper defines. The size-free self-dual field
``G(y1, y2) = y3 * dy/dt`` used below is the self-dual flow at ``y3 = 1``:
the flow is homogeneous (``b = y3 f^b``, ``c = y3^2 f^c``, friction speed
``/ y3``), so ``dy/dt = G(y1, y2) / y3`` and in the shape time
``tau = integral dt / y3`` the (y1, y2) flow is autonomous.
"""
from __future__ import annotations

import math

import numba
import numpy as np

from beachsim.config.values import check_choice, check_positive, check_ratios
from beachsim.box.collisional import (
    abrader_coefficients_kernel, collisional_rates_y, components, reduced_components, y_rates_from_u_rates,
)
from beachsim.box.friction import friction_directions_y, friction_law, friction_law_names, law_code
from beachsim.box.unified import unified_rates_any

_jit = numba.njit(cache=True)

FIXED_POINT_TYPES = ("stable node", "stable focus", "saddle", "unstable node", "unstable focus", "centre")


def _ufunc(kernel, nin, nout):
    """Element-wise numpy wrapper around a scalar kernel (broadcasts, returns float arrays)."""
    uf = np.frompyfunc(kernel, nin, nout)

    def call(*args):
        out = uf(*args)
        if nout == 1:
            return np.asarray(out, dtype=float)[()]
        return tuple(np.asarray(o, dtype=float)[()] for o in out)

    return call


# ---------------------------------------------------------------- the flow itself
@_jit
def _unified_y_kernel(y1, y2, y3, z1, z2, z3, nu_s, nu_r, law):
    b, c = abrader_coefficients_kernel(z1, z2, z3)
    u1, u2, u3 = y1 * y3, y2 * y3, y3
    d1, d2, d3 = unified_rates_any(u1, u2, u3, b, c, nu_s, nu_r, law)
    return y_rates_from_u_rates(u1, u2, u3, d1, d2, d3)


def unified_rates(y, z, nu_s=0.0, nu_r=0.0, law="friction10"):
    """The unified flow F^u(y, z) in the paper's variables, eq (yf_box3D), vectorised.

    Parameters
    ----------
    y, z : sequence of three array_like
        ``(y1, y2, y3)`` of the pebble and ``(z1, z2, z3)`` of its abrader (ratios, size in mm).
    nu_s, nu_r : float
        Friction coefficients, mm per unit time.
    law : str
        Friction law name.

    Returns
    -------
    (dy1, dy2, dy3) : arrays
        Rates per unit time (``dy3`` in mm per unit time).
    """
    code = law_code(law)
    check_ratios(y[0], y[1], ("y1", "y2"))
    check_ratios(z[0], z[1], ("z1", "z2"))
    check_positive(y[2], "y3")
    check_positive(z[2], "z3")
    return _ufunc(lambda *a: _unified_y_kernel(*a, nu_s, nu_r, code), 6, 3)(*y, *z)


# ---------------------------------------------------------------- loitering
@_jit
def loitering_sizes_kernel(y1, y2, b, c):
    """Positive roots ``lambda_i`` of eq (quadratic), mm.

    Dividing ``y3^2 F^E_i + 2 b y3 F^M_i + c F^G_i = 0`` by ``-(1 - y_i)``
    gives ``y3^2 - 2 b m_i y3 - c g_i = 0`` (reduced components), whose
    positive root ``b m_i + sqrt(b^2 m_i^2 + c g_i)`` is exact at the sphere,
    where it equals ``b + sqrt(b^2 + 3 c)``.
    """
    m1, g1 = reduced_components(y1, y2)
    m2, g2 = reduced_components(y2, y1)
    l1 = b * m1 + math.sqrt(b * b * m1 * m1 + c * g1)
    l2 = b * m2 + math.sqrt(b * b * m2 * m2 + c * g2)
    return l1, l2


_loitering = _ufunc(loitering_sizes_kernel, 4, 2)


def loitering_sizes(y1, y2, b, c):
    """Loitering surfaces ``(lambda_1, lambda_2)`` of the steady-state flow, mm.

    Above ``lambda_i`` (``y3 > lambda_i``) the ratio ``y_i`` decreases (flow
    away from the sphere S), below it increases. Broadcasts over arrays.

    Parameters
    ----------
    y1, y2 : array_like
        Box ratios, 0 < y1 <= y2 <= 1.
    b, c : array_like
        Abrader coefficients, mm and mm^2 (``b, c >= 0``).
    """
    check_ratios(y1, y2, ("y1", "y2"))
    check_positive(b, "b", allow_zero=True)
    check_positive(c, "c", allow_zero=True)
    return _loitering(y1, y2, b, c)


def sphere_loitering_size(b, c):
    """``lambda_i(S) = b + sqrt(b^2 + 3c)``, the global minimum of both surfaces, mm."""
    return b + np.sqrt(np.asarray(b) ** 2 + 3.0 * np.asarray(c))


def sphere_attractive(y3, z):
    """Exact global criterion (derived) for the steady-state flow to approach S.

    ``y3 < b(z) + sqrt(b(z)^2 + 3 c(z))``: since both loitering surfaces have
    their global minimum at S, below it ``dy_i/dt > 0`` for every shape. See
    :func:`paper_attractivity_criterion` for the printed eq (loiterglobal).
    """
    b, c = abrader_coefficients_kernel(*z)
    return bool(y3 < b + math.sqrt(b * b + 3.0 * c))


def paper_attractivity_criterion(y3, z):
    """Eq (loiterglobal) as printed: ``y3 / z3 < z1 + z2 + 1``.

    Because ``c <= b^2`` (Minkowski), ``b + sqrt(b^2 + 3c) <= 3b = z3 (z1+z2+1)``,
    so the printed condition is *necessary*, not sufficient; the two coincide
    exactly for equant abraders (z1 = z2 = 1), which is Bloore's R/r < 3.
    """
    return bool(y3 / z[2] < z[0] + z[1] + 1.0)


# ---------------------------------------------------------------- slopes
@_jit
def component_slopes_kernel(y1, y2):
    """Slopes dy2/dy1 of the Eikonal, mean-curvature and Gauss flows, eq (component_flows).

    The paper prints ``F^M_2 / F^E_1`` for the mean-curvature slope; its own
    closed form is ``F^M_2 / F^M_1``, which is what is computed.
    """
    e1, m1, g1 = components(y1, y2)
    e2, m2, g2 = components(y2, y1)
    return e2 / e1, m2 / m1, g2 / g1


component_slopes = _ufunc(component_slopes_kernel, 2, 3)


@_jit
def self_dual_field_kernel(y1, y2, nu_s, nu_r, law):
    """Size-free self-dual unified field ``(G_1, G_2)`` (``y3 * dy_i/dt``), eq (yf_self)."""
    b, c = abrader_coefficients_kernel(y1, y2, 1.0)
    d1, d2, _ = collisional_rates_y(y1, y2, 1.0, b, c)
    s1, s2, r1, r2 = friction_directions_y(law, y1, y2)
    return d1 + nu_s * s1 + nu_r * r1, d2 + nu_s * s2 + nu_r * r2


def self_dual_field(y1, y2, nu_s=0.0, nu_r=0.0, law="friction10"):
    """Vectorised :func:`self_dual_field_kernel` (for direction-field plots)."""
    code = law_code(law)
    return _ufunc(lambda a, b_: self_dual_field_kernel(a, b_, nu_s, nu_r, code), 2, 2)(y1, y2)


@_jit
def self_dual_slope_kernel(y1, y2):
    """Collisional self-dual slope ``y'^C_2``, eq (selfdual_direction)."""
    g1, g2 = self_dual_field_kernel(y1, y2, 0.0, 0.0, 0)
    return g2 / g1


self_dual_slope = _ufunc(self_dual_slope_kernel, 2, 1)


def bracketing_collisional(y1, y2):
    """Left side of eq (neccond_collision): ``(y'E - y'G)(y'E - y'M)``; < 0 means bracketed."""
    e, m, g = component_slopes(y1, y2)
    return (e - g) * (e - m)


def friction_slopes(y1, y2, law="friction10"):
    """Slopes ``(y'^S_2, y'^R_2)`` of the sliding and rolling box flows, eq (friction_direction)."""
    code = law_code(law)

    def k(a, b_):
        s1, s2, r1, r2 = friction_directions_y(code, a, b_)
        return s2 / s1, r2 / r1

    return _ufunc(k, 2, 2)(y1, y2)


def bracketing_friction(y1, y2, law="friction10"):
    """Left side of eq (neccond): ``(y'C - y'S)(y'C - y'R)``; < 0 means bracketed."""
    sc = self_dual_slope(y1, y2)
    ss, sr = friction_slopes(y1, y2, law)
    return (sc - ss) * (sc - sr)


# ---------------------------------------------------------------- critical friction
@_jit
def critical_friction_kernel(y1, y2, law):
    """Solve ``G_1 = G_2 = 0`` for ``(nu_s, nu_r)`` at ``(y1, y2)`` by Cramer's rule.

    Eq (cr) prints the two numerators swapped (its ``nu_s`` is the solution
    for ``nu_r`` and vice versa); this is the solution of the 2x2 system.
    """
    p1, p2 = self_dual_field_kernel(y1, y2, 0.0, 0.0, 0)
    s1, s2, r1, r2 = friction_directions_y(law, y1, y2)
    det = s1 * r2 - s2 * r1
    nu_s = (p2 * r1 - p1 * r2) / det
    nu_r = (p1 * s2 - p2 * s1) / det
    return nu_s, nu_r


def critical_friction(y1: float, y2: float, law: str = "friction10") -> tuple[float, float]:
    """Friction coefficients that put a fixed point of the self-dual flow at ``(y1, y2)``.

    Parameters
    ----------
    y1, y2 : float
        Target box ratios, 0 < y1 < y2 < 1 (the system is singular on the
        boundary of the Zingg triangle).
    law : str
        A law of :mod:`beachsim.box.friction` with ``critical=True`` (shipped:
        "friction10", "friction_multi"; registered ones too).

    Returns
    -------
    (nu_s, nu_r) : tuple of float
        Sliding and rolling coefficients, mm per unit time. Both positive in
        the interior (eq neccond1); physically meaningful only then.
    """
    code = _check_law_friction(law)
    y1, y2 = _check_interior(y1, y2)
    return tuple(float(v) for v in critical_friction_kernel(y1, y2, code))


def _check_law_friction(law):
    """Code of ``law`` if :func:`critical_friction` is defined for it (``FrictionLaw.critical``)."""
    friction_law(law)  # an unknown name: the error lists every law
    check_choice(law, "law", friction_law_names(critical=True))
    return law_code(law)


def _check_interior(y1, y2):
    y1, y2 = float(y1), float(y2)
    check_ratios(y1, y2, ("y1", "y2"))
    if not (y1 < y2 < 1.0):
        raise ValueError(f"(y1, y2) must be in the open Zingg triangle 0 < y1 < y2 < 1; got ({y1}, {y2})")
    return y1, y2


def self_dual_jacobian(y1, y2, nu_s, nu_r, law="friction10", h=1e-6):
    """Jacobian of the size-free self-dual field at ``(y1, y2)`` (central differences).

    The truncation error is O(h^2) ~ 1e-12 and the round-off O(eps / h) ~ 1e-10,
    far below the eigenvalue gaps the classification relies on.
    """
    code = law_code(law)
    j = np.empty((2, 2))
    for k, (dx, dy) in enumerate(((h, 0.0), (0.0, h))):
        gp = self_dual_field_kernel(y1 + dx, y2 + dy, nu_s, nu_r, code)
        gm = self_dual_field_kernel(y1 - dx, y2 - dy, nu_s, nu_r, code)
        j[0, k] = (gp[0] - gm[0]) / (2 * h)
        j[1, k] = (gp[1] - gm[1]) / (2 * h)
    return j


def pair_separation_jacobian(y1, y2, nu_s=0.0, nu_r=0.0, law="friction10", h=1e-6):
    """Jacobian of the separation of two nearby pebbles that abrade each other (two-body flow).

    Two pebbles of the same shape ``(y1, y2)`` and sizes ``y3 e^{-l/2}`` and
    ``y3 e^{l/2}`` differ by ``D = (d1, d2, l)`` (shape ratios of the larger
    minus those of the smaller, and ``l = ln(z3 / y3)``). To first order
    ``dD/dtau = J D`` in the shape time ``tau = integral dt / y3``; the flow is
    homogeneous in size, so ``J`` depends on the shape only. ``J[2, 2]`` is
    the rate of a pure size difference at equal shapes,
    ``2 (A + 2B) + 1 + A + B`` with ``A = f^b (y1^2 + y2^2) / (y1^2 y2^2)``,
    ``B = f^c / (y1^2 y2^2)`` (eq y3_box3D); the size difference drags the
    shapes apart, which feeds back on the sizes, so the rate at which a
    separation grows is the largest real part of ``J``'s eigenvalues, not
    ``J[2, 2]`` (``docs/markov.md``, "Sizes repel each other"). Central
    differences of the unified kernel, error O(h^2).

    Parameters
    ----------
    y1, y2 : float
        Common shape, 0 < y1 <= y2 <= 1.
    nu_s, nu_r : float
        Friction coefficients, mm per unit time (>= 0).
    law : str
        Friction law name.
    h : float
        Difference step of the components of ``D``.

    Returns
    -------
    numpy.ndarray
        ``J``, shape (3, 3), per unit shape time (1 / (time per mm)).
    """
    code = law_code(law)
    check_ratios(y1, y2, ("y1", "y2"))
    check_positive(nu_s, "nu_s", allow_zero=True)
    check_positive(nu_r, "nu_r", allow_zero=True)

    def rates(a, b):  # d(y1, y2, ln y3)/dt of pebble a abraded by b, a and b as (y1, y2, ln y3)
        d1, d2, d3 = _unified_y_kernel(a[0], a[1], math.exp(a[2]), b[0], b[1], math.exp(b[2]),
                                       float(nu_s), float(nu_r), code)
        return np.array([d1, d2, d3 / math.exp(a[2])])

    x0 = np.array([float(y1), float(y2), 0.0])  # size 1: tau and t coincide there

    def sep(d):  # d/dtau of (larger - smaller)
        big, small = x0 + d / 2, x0 - d / 2
        return rates(big, small) - rates(small, big)

    j = np.empty((3, 3))
    for k in range(3):
        e = np.zeros(3)
        e[k] = h
        j[:, k] = (sep(e) - sep(-e)) / (2 * h)
    return j


def classify_fixed_point(y1: float, y2: float, nu_s: float, nu_r: float, law: str = "friction10") -> str:
    """Stability type of the self-dual fixed point at ``(y1, y2)``.

    Classified from the trace ``T`` and determinant ``D`` of the Jacobian of
    the size-free field (the real-time flow is this field divided by
    ``y3 > 0``, which rescales time and does not change the type). ``D < 0``:
    saddle; ``T^2 < 4D``: focus (``|T|`` below 1e-8 of the Jacobian's norm:
    centre); otherwise node. Stable when ``T < 0``.

    Raises
    ------
    ValueError
        If ``(y1, y2)`` is outside the open triangle or is not a fixed point
        for these coefficients (``|G| > 1e-8``).
    """
    code = _check_law_friction(law)
    y1, y2 = _check_interior(y1, y2)
    g = self_dual_field_kernel(y1, y2, float(nu_s), float(nu_r), code)
    if max(abs(g[0]), abs(g[1])) > 1e-8:
        raise ValueError(f"(y1, y2) = ({y1}, {y2}) is not a fixed point for nu_s={nu_s}, nu_r={nu_r}, "
                         f"law={law!r} (field = {g}); use critical_friction(y1, y2, law)")
    j = self_dual_jacobian(y1, y2, nu_s, nu_r, law)
    tr, det = np.trace(j), np.linalg.det(j)
    if det < 0:
        return "saddle"
    if tr * tr < 4 * det:
        if abs(tr) <= 1e-8 * np.abs(j).max():
            return "centre"
        return "stable focus" if tr < 0 else "unstable focus"
    return "stable node" if tr < 0 else "unstable node"
