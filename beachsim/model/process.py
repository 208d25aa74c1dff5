"""The process interface: thin classes over compiled kernels, declaring what they read and write.

A scene names its processes (``processes = ["transport", "abrasion", ...]``);
the driver builds only those, so an absent process costs nothing. Every
process class declares

* ``name`` (what a scene lists), ``section`` (its configuration section),
* ``operator``: ``"transport"`` (supply, transport, export: the operator that
  moves and adds or removes pebbles), ``"abrasion"``, or ``"modifier"`` (a
  process that changes another's flow, here friction, and has no step),
* ``reads`` and ``writes``: names of :data:`beachsim.model.state.VARIABLES`
  (plus any extra :class:`~beachsim.model.state.Variable` it declares in
  ``provides``), from which the missing-input check and the documentation
  table are built.

A model is changed by adding or replacing a process class:
``Beach(cfg, processes={"transport": MyTransport})``.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from beachsim.model.state import VARIABLES, PebbleState, Variable

#: number of independent random streams of the parallel kernels; fixed, so the
#: output does not depend on the number of threads (up to 8 threads are used;
#: each stream costs compile time, since the tuple of generators is a kernel argument)
N_STREAMS = 8


@dataclass
class Context:
    """What every process may use: the domain, the random streams and the other processes.

    Attributes
    ----------
    length : float
        Domain length L, m.
    n_cells : int
    dx : float
        Cell width, m.
    rngs : dict
        ``numpy.random.Generator`` per role: ``"initial"``, ``"supply"``, and
        for the parallel kernels ``"pairing"`` and ``"transport"``, tuples of
        :data:`N_STREAMS` generators (stream ``s`` serves the ``s``-th block of
        cells or pebbles, whatever the number of threads).
    names : tuple of str
        The processes of the scene.
    """

    length: float
    n_cells: int
    dx: float
    rngs: dict
    names: tuple


def make_rngs(seed: int) -> dict:
    """Independent generators spawned from ``SeedSequence(seed)`` (one per role, fixed order)."""
    ss = np.random.SeedSequence(seed)
    init, supply, pairing, transport = ss.spawn(4)
    return {"initial": np.random.default_rng(init), "supply": np.random.default_rng(supply),
            "pairing": tuple(np.random.default_rng(s) for s in pairing.spawn(N_STREAMS)),
            "transport": tuple(np.random.default_rng(s) for s in transport.spawn(N_STREAMS))}


class Process:
    """Base class of the model's processes (see the module docstring)."""

    name: ClassVar[str] = ""
    section: ClassVar[str | None] = None
    operator: ClassVar[str] = "transport"
    reads: ClassVar[tuple[str, ...]] = ()
    writes: ClassVar[tuple[str, ...]] = ()
    provides: ClassVar[tuple[Variable, ...]] = ()
    doc: ClassVar[str] = ""

    def __init__(self, cfg: dict, ctx: Context):
        self.cfg = cfg
        self.ctx = ctx
        self.params = cfg.get(self.section, {}) if self.section else {}

    def step(self, state: PebbleState, t: float, dt: float) -> None:
        """Advance ``state`` from time ``t`` by ``dt`` (model time units)."""

    def attrs(self) -> dict:
        """Derived parameters worth recording in the output's global attributes."""
        return {}


def check_inputs(classes: list[type[Process]]) -> None:
    """Every variable a process reads must exist: in the state or provided by a process of the scene.

    Raises
    ------
    ValueError
        Naming the process, the variable, and which known processes provide it.
    """
    known = dict(VARIABLES)
    for cls in classes:
        known.update({v.name: v for v in cls.provides})
    for cls in classes:
        for name in cls.reads + cls.writes:
            if name not in known:
                raise ValueError(f"process {cls.name!r} uses variable {name!r}, which neither the pebble state "
                                 f"nor any process of this scene provides (scene: {[c.name for c in classes]})")


def process_table_markdown(classes) -> str:
    """Markdown table of processes with the variables they read and write (name and units)."""
    known = dict(VARIABLES)
    for cls in classes:
        known.update({v.name: v for v in cls.provides})

    def fmt(names):
        return ", ".join(f"`{n}` ({known[n].units})" for n in names) or "-"

    rows = ["| process | operator | section | reads | writes | what it does |", "|---|---|---|---|---|---|"]
    for cls in classes:
        rows.append(f"| `{cls.name}` | {cls.operator} | `[{cls.section}]` | {fmt(cls.reads)} | {fmt(cls.writes)} "
                    f"| {cls.doc} |")
    return "\n".join(rows) + "\n"


def variables_table_markdown(classes=()) -> str:
    """Markdown table of the state variables (and those the given process classes provide)."""
    known = dict(VARIABLES)
    for cls in classes:
        known.update({v.name: v for v in cls.provides})
    rows = ["| variable | one per | units | description |", "|---|---|---|---|"]
    rows += [f"| `{v.name}` | {v.dims} | {v.units} | {v.description} |" for v in known.values()]
    return "\n".join(rows) + "\n"
