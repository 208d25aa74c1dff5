"""The absorbing offshore boundary: pebbles that crossed x = 0 leave the model (status exported).

Transport detects the crossings (including those within a step, by the
Brownian-bridge probability, see :mod:`beachsim.beach.processes.transport`);
this process makes transport's seaward edge absorbing (and the sand field's,
when the scene has ``sand``) through their declared input
``offshore_boundary``, flags the pebbles outside and books their volume to
the exported total.
"""
from __future__ import annotations

import numba

from beachsim.beach.engine.process import Process
from beachsim.beach.engine.state import ACTIVE, EXPORTED, U1, U2, U3, X, PebbleState, pebble_volume
from beachsim.beach.engine.variables import Variable
from beachsim.config.keys import Key


@numba.njit(cache=True)
def export_seaward(F, status, n):
    """Flag active pebbles with ``x < 0`` as exported; returns their number and volume (mm^3)."""
    k = 0
    vol = 0.0
    for i in range(n):
        if status[i] == ACTIVE and F[X, i] < 0.0:
            status[i] = EXPORTED
            k += 1
            vol += pebble_volume(F[U1, i], F[U2, i], F[U3, i])
    return k, vol


class Export(Process):
    """Absorbing offshore boundary: pebbles with x < 0 after transport leave the model."""

    name = "export"
    section_doc = "Absorbing offshore boundary (process `export`; without it x = 0 reflects)."
    parameters = {
        "boundary": Key("str", "offshore", "-", "the absorbing boundary (x = 0); pebbles crossing it leave",
                        choices=("offshore",)),
    }
    operator = "transport"
    requires = ("transport",)
    sets = {"transport": ("offshore_boundary",), "sand": ("offshore_boundary",)}
    after = ("transport",)  # flags what transport moved past x = 0
    reads = ("x", "u1", "u2", "u3", "status")
    writes = ("status", "exported_volume", "exported_count")
    # always: every file holds the same volume budget (nothing exported without the process)
    variables = (
        Variable("exported_volume", "domain", "mm3", "pebble volume exported offshore since t = 0", output=True,
                 always=True, balance=+1),
        Variable("exported_count", "domain", "1", "pebbles exported offshore since t = 0", output=True,
                 output_dtype="i4", always=True),
    )
    doc = "pebbles that crossed x = 0 leave (status exported, volume booked to the exported total)"

    def values_for(self, target: str) -> dict:
        return {"offshore_boundary": "absorbing"}

    def step(self, state: PebbleState, t: float, dt: float) -> None:
        k, vol = export_seaward(state.F, state.status, state.n)
        state.totals["exported_count"] += k
        state.totals["exported_volume"] += vol
