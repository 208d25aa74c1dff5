"""One pebble's abrasion (the box equations) and the deterministic flows built on it.

Modules, from the equations up: ``collisional`` (Bloore's flow reduced to the
box, eq Bloore_ODE_u / BoxODE), ``friction`` (box limits of the friction
laws), ``unified`` (the unified flow F^u and the pair step), ``shape_time``
(the shape-time increment), ``integrate`` (compiled and scipy integrators),
``flows`` (steady-state, self-dual and two-body flows as xarray datasets),
``analysis`` (loitering, bracketing, fixed points), ``metrics``.
"""
