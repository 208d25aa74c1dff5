"""The option lists of beachsim, each written once; the layers above import them from here.

They live at the bottom layer because the configuration (scene keys,
accuracy levels) must validate them without importing the numerics; the
numerics map each name to the code their compiled kernels take
(``beachsim.box.unified.SCHEMES``). The friction laws are not here: they are
a table that a user may extend (``beachsim.box.friction.register_friction_law``),
and the scene keys read its names through a callable (``Key.choices``).
"""

#: fixed-step pair integrators of the compiled core (code = index)
PAIR_SCHEMES = ("euler", "rk4")
#: adaptive integrators of the deterministic flows (scipy.integrate.solve_ivp methods)
ADAPTIVE_METHODS = ("DOP853", "RK45", "RK23", "Radau", "BDF", "LSODA")
#: every integrator of the deterministic flows (``beachsim.box.flows``, ``method``)
FLOW_METHODS = PAIR_SCHEMES + ADAPTIVE_METHODS
#: operator splittings of the beach model's transport and abrasion
SPLITTINGS = ("lie", "strang")
#: the (y1, y2) fixed point of the self-dual flow the paper's friction experiments put the
#: attractor at (section 3, Fig. 5 and Fig. 8; the shipped scenes use it too)
PAPER_FIXED_POINT = (0.5, 0.8)
