"""The pair-abrasion rule between rock types: each pebble's rate factor from the two erodibilities.

A scene that runs the ``lithology`` process declares a list of rock types,
each with a relative erodibility ``e`` (dimensionless) and a density
(kg m^-3); every pebble carries the index of its rock type in the per-pebble
column ``lithology`` that process declares, and the abrasion kernel scales
each pebble's rates by :func:`pair_rate_factors`.

The pair rule (derived in ``docs/beach_model.md``, "Lithologies")
-----------------------------------------------------------------
In a colliding pair (P, Q) each pebble is the other's abrader. The box
equations give each pebble's half-axis rates for an abrader of given size
and shape; the rock types enter as one factor on each pebble's rates:

    du_P/dt = (e_P / e_Q) F^u(u_P; u_Q),    du_Q/dt = (e_Q / e_P) F^u(u_Q; u_P).

Wear of a surface is inversely proportional to its own resistance and grows
with the hardness of the body that wears it (Archard's law with a wear
coefficient linear in the abrader-to-surface hardness ratio; in impact
erosion, the impactor's properties enter the erodibility, Turowski et al.
2023). With erodibility the inverse of that resistance, the factor of P is
``e_P / e_Q``: the softer pebble of a pair loses more, by the ratio of the
erodibilities, and the harder less. The factor is 1 when both pebbles have
the same erodibility, so a scene whose lithologies are all equally erodible
is exactly today's one-rock flow (same numbers, same random draws), and only
ratios of erodibilities matter (``abrasion.rate`` keeps the absolute scale of
a same-rock pair). In one cell, the mean factor of a pebble of lithology ``l``
is ``e_l`` times the cell's mean ``1 / e_Q`` over partners, so two
lithologies' mean volume loss rates (same sizes and shapes) are in the ratio
of their erodibilities whatever the mix.
"""
from __future__ import annotations

import numba


@numba.njit(cache=True)
def pair_rate_factors(e_p, e_q):
    """Rate factors ``(e_p / e_q, e_q / e_p)`` of two pebbles abrading each other (erodibilities, 1).

    The one place the pair rule lives (module docstring). Equal erodibilities
    give exactly ``(1.0, 1.0)`` (IEEE division of equal finite numbers).
    """
    return e_p / e_q, e_q / e_p
