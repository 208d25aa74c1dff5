"""The supply process: new pebbles at a Poisson rate, at a chosen place (default: the seaward cell)."""
from __future__ import annotations

from beachsim.beach.engine.process import Context, Process
from beachsim.beach.engine.state import PebbleState
from beachsim.beach.engine.variables import Stream, Variable
from beachsim.beach.population import add_population, check_population, check_population_volume, population_keys
from beachsim.config.keys import Key


class Supply(Process):
    """New pebbles at a Poisson rate, at a chosen place (default: the seaward cell)."""

    name = "supply"
    section_doc = "New pebbles entering the domain (process `supply`; x_max None: the seaward cell)."
    parameters = {
        "rate": Key("float", 100.0, "pebbles per time unit", "mean rate of new pebbles (Poisson)", lo=0.0),
        **population_keys(None, 60.0, 0.4, 20.0, 120.0, 0.6, 0.8, 0.1, "supplied"),
    }
    operator = "transport"
    reads = ()
    writes = ("x", "u1", "u2", "u3", "t_entry", "pid", "status", "cell", "supplied_volume", "supplied_count")
    # always: every file holds the same volume budget (nothing supplied without the process)
    variables = (
        Variable("supplied_volume", "domain", "mm3", "pebble volume supplied since t = 0", output=True,
                 always=True, balance=-1),
        Variable("supplied_count", "domain", "1", "pebbles supplied since t = 0", output=True, output_dtype="i4",
                 always=True),
    )
    streams = (Stream("supply", key=1),)
    adds_pebbles_by = ("supply.rate",)
    doc = ("Poisson(rate dt) new pebbles per step with the section's size and shape distributions, uniform "
           "on [x_min, x_max] (default: the seaward cell, e.g. longshore supply)")

    def __init__(self, cfg, ctx: Context):
        super().__init__(cfg, ctx)
        self.p = dict(self.params)
        if self.p["x_max"] is None:  # the seaward cell (the schema checked x_min < dx)
            self.p["x_max"] = ctx.dx
        self.sand = cfg["pebbles"]["sand_threshold"]

    @classmethod
    def added_pebbles(cls, cfg: dict, duration: float) -> float:
        return float(cfg["supply"]["rate"]) * duration

    @classmethod
    def check_bounds(cls, cfg: dict, source: str) -> None:
        check_population_volume(cfg, "supply", cls.added_pebbles(cfg, cfg["time"]["t_end"]), "supply.rate", source)

    @classmethod
    def check_config(cls, cfg: dict, source: str) -> None:
        d = cfg["domain"]
        check_population(cfg, "supply", source, d["length"] / d["n_cells"])

    def step(self, state: PebbleState, t: float, dt: float) -> None:
        rng = self.ctx.rngs["supply"]
        k = int(rng.poisson(self.p["rate"] * dt))
        if k:
            state.totals["supplied_volume"] += add_population(state, rng, k, self.p, self.sand, self.ctx, t,
                                                              "supply")
            state.totals["supplied_count"] += k
