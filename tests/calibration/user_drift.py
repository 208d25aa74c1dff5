"""A user's process in its own file, for ``beachsim calibrate --process tests/calibration/user_drift.py:Drift``.

Every active pebble moves landward at ``drift.speed`` (m per time unit),
reflected at the berm crest: against the null-point transport of the twin
scene it shifts each size's equilibrium position by ``speed / k`` m, so a
size profile constrains the speed. Numpy only (the shipped example
``tests/beach/user_process_wind.py`` is compiled by numba, whose on-disk
cache names the module it was compiled under; a ``--process`` file is loaded
under another name).
"""
import numpy as np

from beachsim.beach import Process
from beachsim.beach.engine.state import ACTIVE, X
from beachsim.config.keys import Key


class Drift(Process):
    """Every active pebble moves landward at ``drift.speed`` (m per time unit), reflected at the berm."""

    name = "drift"
    section_doc = "A constant landward drift (a user process of the calibration tests)."
    parameters = {"speed": Key("float", 0.0, "m per time unit", "landward drift speed", lo=0.0)}
    operator = "transport"
    after = ("transport",)
    reads = ("x", "status")
    writes = ("x", "cell")
    doc = "every active pebble moves landward by speed * dt"

    def step(self, state, t, dt):
        n, length, n_cells = state.n, self.ctx.length, self.ctx.n_cells
        on = state.status[:n] == ACTIVE
        x = state.F[X, :n] + self.params["speed"] * dt
        x = np.where(x > length, 2.0 * length - x, x)
        state.F[X, :n] = np.where(on, x, state.F[X, :n])
        state.cell[:n] = np.where(on, np.clip((state.F[X, :n] * n_cells / length).astype(np.int64), 0, n_cells - 1),
                                  state.cell[:n])
