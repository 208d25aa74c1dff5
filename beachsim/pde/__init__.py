"""Bloore's PDE solved directly: the accuracy end of the speed-accuracy trade.

``evolve`` moves a convex body inward along its normal with Bloore's speed
``v = 1 + 2 b H + c K`` (plus, optionally, the semi-local frictional speed of
eq friction10 / friction_multi with a finite exponent ``n``) and reads out
its box ``u1 <= u2 <= u3`` in the layout of :mod:`beachsim.box.flows`;
``compare.compare_with_box`` runs the box equations on the same pebble and
``compare.figure_2bc`` redraws the paper's Figure 2b/2c. See ``docs/pde.md``.

Modules: ``sphere_grid`` (grid, ducc0 transforms), ``points`` (point
evaluation, extrema), ``support`` and ``radial`` (the two representations),
``laws`` (friction speeds), ``stepping`` (IMEX ARS(2,2,2)), ``evolve``,
``compare``, ``status`` (errors).
"""
from beachsim.pde.evolve import REPRESENTATIONS, evolve
from beachsim.pde.sphere_grid import SphereGrid
from beachsim.pde.status import ConvexityLostError, PDEError, StarShapeLostError

__all__ = ["evolve", "REPRESENTATIONS", "SphereGrid", "PDEError", "ConvexityLostError",
           "StarShapeLostError"]
