"""A user's process, defined outside beachsim: a constant landward drift with its own ``[wind]`` section.

Used by ``tests/beach/test_user_process.py`` (through ``Beach`` and through
``beachsim run --process tests/beach/user_process_wind.py:Wind``) and shown in
``docs/beach_model.md``.
"""
import numba

from beachsim.beach import Process
from beachsim.beach.engine.state import ACTIVE, X, cell_index
from beachsim.config.keys import Key


@numba.njit(cache=True)
def drift_landward(F, status, cell, n, shift, length, n_cells):
    """Move every active pebble landward by ``shift`` m, reflecting at the berm crest ``x = length``."""
    inv_dx = n_cells / length
    for i in range(n):
        if status[i] == ACTIVE:
            x = F[X, i] + shift
            if x > length:
                x = 2.0 * length - x  # the berm crest reflects
            F[X, i] = x
            cell[i] = cell_index(x, inv_dx, n_cells)


class Wind(Process):
    """Every active pebble moves landward at ``wind.speed`` (m per time unit)."""

    name = "wind"
    section_doc = "A constant landward drift (process `wind`)."
    parameters = {"speed": Key("float", 0.0, "m per time unit", "landward drift speed", lo=0.0)}
    operator = "transport"
    after = ("transport",)
    reads = ("x", "status")
    writes = ("x", "cell")
    doc = "every active pebble moves landward by speed * dt"

    def step(self, state, t, dt):
        drift_landward(state.F, state.status, state.cell, state.n, self.params["speed"] * dt,
                       self.ctx.length, self.ctx.n_cells)

    def attrs(self):
        return {"wind_speed": self.params["speed"]}


class Leaky(Process):
    """A faulty process: it changes ``u1`` without declaring it (for the writes check)."""

    name = "leaky"
    operator = "transport"
    reads = ("u1",)
    writes = ()

    def step(self, state, t, dt):
        state.F[1, :state.n] *= 0.999
