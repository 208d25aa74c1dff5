"""Friction: the sliding and rolling box flows added to abrasion's collisional flow (the unified flow F^u).

Friction has no step of its own: it sets the abrasion process's input
``friction`` (a declared link) to its law code and coefficients.
"""
from __future__ import annotations

from functools import partial

from beachsim.beach.engine.process import Context, Process
from beachsim.box.analysis import critical_friction
from beachsim.box.friction import friction_law_names, law_code
from beachsim.config.keys import ConfigError, Key
from beachsim.config.options import PAPER_FIXED_POINT


class Friction(Process):
    """The friction law of the unified flow F^u; it has no step of its own."""

    name = "friction"
    section_doc = "The friction law added to the collisional flow F^u (process `friction`)."
    parameters = {
        "law": Key("str", "friction10", "-", "friction law (box limit) of beachsim.box.friction",
                   choices=partial(friction_law_names, friction=True)),
        "nu_s": Key("float", None, "mm per time unit", "sliding coefficient (None: from fixed_point)",
                    lo=0.0, nullable=True),
        "nu_r": Key("float", None, "mm per time unit", "rolling coefficient (None: from fixed_point)",
                    lo=0.0, nullable=True),
        "fixed_point": Key("float_list", list(PAPER_FIXED_POINT), "1", "(y1, y2) of the self-dual fixed point; used "
                           "when nu_s and nu_r are None (beachsim.box.flows.critical_friction)",
                           lo=0.0, hi=1.0, lo_open=True, hi_open=True, length=2),
    }
    operator = "modifier"
    requires = ("abrasion",)
    sets = {"abrasion": ("friction",)}
    reads = ("u1", "u2", "u3")
    writes = ("u1", "u2", "u3")
    doc = ("adds the sliding and rolling box flows of `beachsim.box.friction` to the abrasion's collisional flow "
           "(coefficients given, or from `critical_friction` at `fixed_point`)")

    def __init__(self, cfg, ctx: Context):
        super().__init__(cfg, ctx)
        f = self.params
        if f["nu_s"] is None:
            # positive everywhere in the open Zingg triangle for both laws (eq neccond1)
            self.nu_s, self.nu_r = critical_friction(f["fixed_point"][0], f["fixed_point"][1], f["law"])
        else:
            self.nu_s, self.nu_r = f["nu_s"], f["nu_r"]
        self.law = law_code(f["law"])

    @classmethod
    def check_config(cls, cfg: dict, source: str) -> None:
        f = cfg["friction"]
        if (f["nu_s"] is None) != (f["nu_r"] is None):
            raise ConfigError(source, "friction.nu_s", f"give both nu_s and nu_r, or neither (then fixed_point "
                              f"is used); got nu_s={f['nu_s']!r}, nu_r={f['nu_r']!r}")
        y1, y2 = f["fixed_point"]
        if f["nu_s"] is None and not y1 < y2:
            raise ConfigError(source, "friction.fixed_point", f"needs y1 < y2 (open Zingg triangle); got "
                              f"{[y1, y2]!r}")

    def values_for(self, target: str) -> dict:
        return {"friction": (self.law, float(self.nu_s), float(self.nu_r))}

    def attrs(self) -> dict:
        return {"friction_nu_s": float(self.nu_s), "friction_nu_r": float(self.nu_r)}
