"""The paper's stochastic multi-body process (section 4, eqs Nbody1, Nbody2) and its measures.

Modules: ``kernel`` (the compiled process), ``process`` (:func:`simulate`),
``measures`` (states at a shape time, the convergence measure),
``mean_field`` (the ``dt -> 0`` limit), ``experiments`` (the paper's
multi-body experiments).

>>> from beachsim import multibody
>>> ds = multibody.simulate([[0.3, 0.6, 10.0]] * 8, n_steps=1000, dt=1e-3, seed=1)  # doctest: +SKIP
"""
from beachsim.multibody.measures import convergence_metric, convergence_summary, pebble_states_at_tau  # noqa: F401
from beachsim.multibody.process import (  # noqa: F401
    DEFAULT_SIGMA_RULE, DRAWS, DT_MODES, LEFT_REASONS, SIGMA_RULES, TAU_EVAL, simulate,
)
from beachsim.multibody.kernel import IN_PROCESS, LEFT_OMITTED, LEFT_VANISHED  # noqa: F401
