"""A user's process that declares a per-pebble variable, a per-cell output, a domain total and a stream.

Used by ``tests/beach/test_user_declarations.py``: nothing under ``beachsim/``
knows it, yet its variables reach the state, the netCDF file, the ensemble
store, checkpoints, ``beachsim schema`` and the generated docs.

* ``paint`` (per pebble): a number drawn once per pebble from the process's
  own stream when the pebble first meets the process (the initial pebbles in
  ``prepare``, supplied ones in the step after they arrive); ``-1`` until then;
* ``mean_paint`` (per cell, an output it computes): the cells' mean paint
  (NaN in an empty cell);
* ``painted`` (a domain total): pebbles painted so far.
"""
import numpy as np

from beachsim.beach import Output, Process, Stream, Variable
from beachsim.beach.engine.state import ACTIVE


class Tagger(Process):
    """Paints every pebble once with a uniform number from its own random stream."""

    name = "tagger"
    operator = "transport"
    after = ("supply",)
    reads = ("status", "cell")
    writes = ("paint", "painted")
    variables = (
        Variable("paint", "pebble", "1", "a number drawn once per pebble by process tagger", initial=-1.0,
                 output=True),
        Variable("painted", "domain", "1", "pebbles painted since t = 0", output=True, output_dtype="i4"),
    )
    outputs = (Output("mean_paint", ("x",), "f8", {"long_name": "mean paint of the cell's pebbles", "units": "1"},
                      can_be_nan=True),)
    streams = (Stream("tagger"),)
    doc = "paints every pebble once (a uniform draw of its own stream)"

    def _paint(self, state):
        col = state.columns["paint"]
        slots = state.slot[:state.n][state.status[:state.n] == ACTIVE]
        new = slots[col[slots] < 0.0]
        if new.size:
            col[np.sort(new)] = self.ctx.rngs["tagger"].random(new.size)
            state.totals["painted"] += new.size

    def prepare(self, state):
        self._paint(state)

    def step(self, state, t, dt):
        self._paint(state)

    def record(self, state):
        ok = state.status[:state.n] == ACTIVE
        cell = state.cell[:state.n][ok]
        paint = state.columns["paint"][state.slot[:state.n][ok]]
        n = np.bincount(cell, minlength=self.ctx.n_cells)
        s = np.bincount(cell, weights=paint, minlength=self.ctx.n_cells)
        with np.errstate(invalid="ignore", divide="ignore"):
            return {"mean_paint": np.where(n > 0, s / n, np.nan)}
