"""Frictional normal speeds of the semi-local PDE with a finite exponent ``n``.

The paper's eq (friction1) moves the surface inward along the normal with a
speed ``f(R, R_min, R_max)`` that depends on the distance ``R`` of the surface
point from the centroid and on its global extremes, through
``r1 = R / R_min >= 1`` and ``r2 = R / R_max <= 1``:

* eq (friction10): ``f = nu_s r2 r1^-n + nu_r r2 (1 - r2^n)``;
* eq (friction_multi): ``f = nu_s (1 - r2) / r2 r1^-n + nu_r (r1 - r2) (1 - r2^n)``
  (the printed ``nu_r r1 (r1 - r2) / r1 (1 - r2^n)``, simplified).

``nu_s, nu_r`` are in mm per unit time, ``f`` likewise. These are the PDE's
laws; their ``n -> infinity`` *box limits* are the components of the same
records in :mod:`beachsim.box.friction`: evaluated at the vertices of an ellipsoid (``R = u_i``, ``R_min = u1``,
``R_max = u3``) the speeds above tend to the box speeds there, e.g. for
friction10 ``(nu_s + nu_r) y1``, ``nu_r y2`` and ``0`` on the three axes,
with corrections ``O(y1^n)``, ``O((y1/y2)^n)``, ``O(y2^n)``
(``tests/pde/test_pde_friction.py`` checks this limit against
``beachsim.box.friction.friction_rates_u``). Both forms of every law are one
record of the table of :mod:`beachsim.box.friction` (which holds the speed
functions and their dispatch on the integer law code); this module clips the
ratios and evaluates the speed.
"""
from __future__ import annotations

import numba

from beachsim.box.friction import friction10_speed, friction_multi_speed, friction_normal_speed

__all__ = ["friction10_speed", "friction_multi_speed", "friction_speed"]

_jit = numba.njit(cache=True)


@_jit
def friction_speed(law, R, r_min, r_max, nu_s, nu_r, n):
    """Normal speed of the law with code ``law`` at distance ``R`` (mm), mm per unit time.

    ValueError for a code that is not registered or has no PDE speed.
    """
    if law == 0:
        return 0.0
    # clip: R is a grid value, R_min / R_max refined extrema, so r1 >= 1 and r2 <= 1 up to round-off
    r1 = max(R / r_min, 1.0)
    r2 = min(R / r_max, 1.0)
    return friction_normal_speed(law, r1, r2, nu_s, nu_r, n)
