"""Frictional normal speeds of the semi-local PDE with a finite exponent ``n``.

The paper's eq (friction1) moves the surface inward along the normal with a
speed ``f(R, R_min, R_max)`` that depends on the distance ``R`` of the surface
point from the centroid and on its global extremes, through
``r1 = R / R_min >= 1`` and ``r2 = R / R_max <= 1``:

* eq (friction10): ``f = nu_s r2 r1^-n + nu_r r2 (1 - r2^n)``;
* eq (friction_multi): ``f = nu_s (1 - r2) / r2 r1^-n + nu_r (r1 - r2) (1 - r2^n)``
  (the printed ``nu_r r1 (r1 - r2) / r1 (1 - r2^n)``, simplified).

``nu_s, nu_r`` are in mm per unit time, ``f`` likewise. These are the PDE's
laws. :mod:`beachsim.box.friction` holds their ``n -> infinity`` *box limits*:
evaluated at the vertices of an ellipsoid (``R = u_i``, ``R_min = u1``,
``R_max = u3``) the speeds above tend to the box speeds there, e.g. for
friction10 ``(nu_s + nu_r) y1``, ``nu_r y2`` and ``0`` on the three axes,
with corrections ``O(y1^n)``, ``O((y1/y2)^n)``, ``O(y2^n)``
(``tests/pde/test_pde_friction.py`` checks this limit against
``beachsim.box.friction.friction_rates_u``). One small function per law; the
integer law codes are those of ``beachsim.box.friction.FRICTION_LAWS``.
"""
from __future__ import annotations

import numba

_jit = numba.njit(cache=True)


@_jit
def friction10_speed(r1, r2, nu_s, nu_r, n):
    """Eq (friction10): ``nu_s r2 r1^-n + nu_r r2 (1 - r2^n)``, mm per unit time."""
    return nu_s * r2 * r1 ** (-n) + nu_r * r2 * (1.0 - r2 ** n)


@_jit
def friction_multi_speed(r1, r2, nu_s, nu_r, n):
    """Eq (friction_multi): ``nu_s (1 - r2) / r2 r1^-n + nu_r (r1 - r2)(1 - r2^n)``, mm per unit time."""
    return nu_s * (1.0 - r2) / r2 * r1 ** (-n) + nu_r * (r1 - r2) * (1.0 - r2 ** n)


@_jit
def friction_speed(law, R, r_min, r_max, nu_s, nu_r, n):
    """Dispatch on the law code (0 none, 1 friction10, 2 friction_multi) at distance ``R``, mm."""
    if law == 0:
        return 0.0
    # clip: R is a grid value, R_min / R_max refined extrema, so r1 >= 1 and r2 <= 1 up to round-off
    r1 = max(R / r_min, 1.0)
    r2 = min(R / r_max, 1.0)
    if law == 1:
        return friction10_speed(r1, r2, nu_s, nu_r, n)
    return friction_multi_speed(r1, r2, nu_s, nu_r, n)
