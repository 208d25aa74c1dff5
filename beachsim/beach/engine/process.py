"""The process interface: thin classes over compiled kernels that declare everything about themselves.

A scene names its processes (``processes = ["transport", "abrasion", ...]``);
the model builds only those, so an absent process costs nothing. Every
process class declares, as class attributes,

* ``name`` (what a scene lists) and ``section`` (its configuration section,
  by default the name) with ``section_doc``;
* ``parameters``: ``{key: beachsim.config.keys.Key}``, the keys of its
  section with type, unit, default, range and description. The scene
  schema, the error messages and the documentation tables are assembled
  from these (:mod:`beachsim.beach.schema`), so a user's process with its own
  section validates and is documented exactly like a shipped one;
* ``operator``: ``"transport"`` (processes that move, add or remove pebbles,
  run in the transport operator ``T``), ``"abrasion"`` (the operator ``A``),
  or ``"modifier"`` (changes other processes and has no step, e.g. friction);
* ``reads`` and ``writes``: names of :data:`beachsim.beach.engine.state.VARIABLES`
  (plus any :class:`~beachsim.beach.engine.state.Variable` it declares in
  ``provides``). The missing-input check and the documentation come from
  them, and :func:`check_writes` verifies a step changes nothing else;
* ``requires``: processes that must be in the scene with it;
* ``modifies``: processes it changes (``modify(target)`` is called on each
  present one before the run: friction adds its law to abrasion's flow,
  export makes transport's offshore boundary absorbing);
* ``after``: processes of the same operator that must step before it when
  present; the step order within an operator follows from these
  (:func:`step_order`), ties kept in the scene's order.

A process may also define ``check_config(cfg, source)`` (a classmethod) for
constraints between its keys and others, raising
:class:`beachsim.config.keys.ConfigError`, and ``time_clock()`` returning
``{"unit_seconds": s, "time_origin": date}`` when it gives model time a
physical clock (the forcing process: one unit is a second from its record's
origin); files then store ``seconds since`` that origin.

A model is changed by adding or replacing a process class:
``Beach(cfg, processes={"wind": Wind})``; see ``docs/beach_model.md``.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np

from beachsim.beach.engine.dispatch import streams as pack_streams
from beachsim.beach.engine.state import ACTIVE, COLD_ROWS, HOT_ROWS, VARIABLES, PebbleState, Variable
from beachsim.config.keys import ConfigError, Key

#: number of independent random streams of the parallel kernels; fixed, so the
#: output does not depend on the number of threads (up to 8 threads are used;
#: each stream costs compile time, since the tuple of generators is a kernel argument)
N_STREAMS = 8

OPERATORS = ("transport", "abrasion", "modifier")


@dataclass
class Context:
    """What every process may use: the domain, the random streams and what the output reads.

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
        cells or pebbles, whatever the number of threads). A user process
        asks for its own with :meth:`rng`.
    names : tuple of str
        The processes of the scene.
    output_reads : frozenset of str
        Per-pebble variables the output reads (``tau`` only with snapshots):
        a process may skip maintaining a variable nobody reads.
    seed : int
        The scene's root seed.
    """

    length: float
    n_cells: int
    dx: float
    rngs: dict
    names: tuple
    output_reads: frozenset = frozenset()
    seed: int = 0
    _extra: dict = field(default_factory=dict)
    _packed: dict = field(default_factory=dict, repr=False)

    def streams(self, role: str):
        """``rngs[role]`` (a tuple of generators) packed once for the kernels.

        See :func:`beachsim.beach.engine.dispatch.streams`: the same generator objects, so a
        kernel's draws advance them exactly as with the tuple.
        """
        packed = self._packed.get(role)
        if packed is None or packed[0] is not self.rngs[role]:
            packed = self._packed[role] = (self.rngs[role], pack_streams(self.rngs[role]))
        return packed[1]

    def rng(self, role: str) -> np.random.Generator:
        """A generator of its own for ``role`` (a user process's name), independent of every other stream.

        Spawned from ``SeedSequence(seed, spawn_key=...)`` keyed by the role's
        name, so adding a process does not change the streams of the others.
        """
        if role not in self._extra:
            key = tuple(role.encode())
            self._extra[role] = np.random.default_rng(np.random.SeedSequence(self.seed, spawn_key=(99,) + key))
        return self._extra[role]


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
    section_doc: ClassVar[str] = ""
    parameters: ClassVar[dict[str, Key]] = {}
    operator: ClassVar[str] = "transport"
    reads: ClassVar[tuple[str, ...]] = ()
    writes: ClassVar[tuple[str, ...]] = ()
    provides: ClassVar[tuple[Variable, ...]] = ()
    requires: ClassVar[tuple[str, ...]] = ()
    modifies: ClassVar[tuple[str, ...]] = ()
    after: ClassVar[tuple[str, ...]] = ()
    doc: ClassVar[str] = ""

    def __init_subclass__(cls, **kw):
        super().__init_subclass__(**kw)
        if cls.section is None and cls.parameters:
            cls.section = cls.name

    def __init__(self, cfg: dict, ctx: Context):
        self.cfg = cfg
        self.ctx = ctx
        self.params = cfg.get(self.section, {}) if self.section else {}

    @classmethod
    def check_config(cls, cfg: dict, source: str) -> None:
        """Constraints between this process's keys and others (raise ConfigError); none by default."""

    def modify(self, target: "Process") -> None:
        """Change ``target`` (one of :attr:`modifies`) before the run."""
        raise NotImplementedError(f"process {self.name!r} declares modifies={self.modifies!r} but has no modify()")

    def prepare(self, state: PebbleState) -> None:
        """Called once when the initial pebbles are in ``state``, before the t = 0 output; nothing by default.

        For per-pebble variables of the initial pebbles that only this process
        knows (e.g. their lithology); like :meth:`step` it may change only
        what the process declares in :attr:`writes`.
        """

    def step(self, state: PebbleState, t: float, dt: float) -> None:
        """Advance ``state`` from time ``t`` by ``dt`` (model time units)."""

    def attrs(self) -> dict:
        """Derived parameters worth recording in the output's global attributes."""
        return {}


def check_declarations(classes: dict[str, type[Process]]) -> None:
    """A process class must be well formed: name, operator, known variables, known relations.

    Raises
    ------
    ValueError
        Naming the process and the bad declaration.
    """
    known = dict(VARIABLES)
    for cls in classes.values():
        known.update({v.name: v for v in cls.provides})
    for name, cls in classes.items():
        if not (isinstance(cls, type) and issubclass(cls, Process)):
            raise ValueError(f"processes[{name!r}] must be a subclass of beachsim.beach.Process; got {cls!r}")
        if cls.name != name:
            raise ValueError(f"processes[{name!r}]: the class's name is {cls.name!r}; register it under its name")
        if cls.operator not in OPERATORS:
            raise ValueError(f"process {name!r}: operator must be one of {OPERATORS}; got {cls.operator!r}")
        for k, decl in cls.parameters.items():
            if not isinstance(decl, Key):
                raise ValueError(f"process {name!r}: parameters[{k!r}] must be a beachsim.config.keys.Key; "
                                 f"got {decl!r}")
        for var in cls.reads + cls.writes:
            if var not in known:
                raise ValueError(f"process {name!r} uses variable {var!r}, which neither the pebble state nor any "
                                 f"known process provides (known: {sorted(known)})")


def check_relations(names, classes: dict[str, type[Process]], source: str) -> None:
    """The processes of a scene satisfy each other's ``requires`` (ConfigError naming ``processes``)."""
    for n in names:
        for need in classes[n].requires:
            if need not in names:
                raise ConfigError(source, "processes", f"{n!r} requires {need!r}; got {list(names)!r}")


def step_order(procs: list[Process]) -> list[Process]:
    """The processes of one operator in step order: each after those it names in ``after``.

    A stable topological sort: processes with no constraint between them keep
    their order in the list (the scene's order).

    Raises
    ------
    ValueError
        If the ``after`` declarations form a cycle.
    """
    names = [p.name for p in procs]
    left = list(procs)
    out: list[Process] = []
    while left:
        done = {p.name for p in out}
        for p in left:
            if all(a in done or a not in names for a in p.after):
                out.append(p)
                left.remove(p)
                break
        else:
            raise ValueError(f"the 'after' declarations of processes {[p.name for p in left]} form a cycle")
    return out


# ---------------------------------------------------------------------------- declared writes
def _per_pebble(state: PebbleState) -> dict:
    """Every held pebble's variables keyed by pid (the hot arrays are reordered by abrasion)."""
    n = state.n
    slots = state.slot[:n]
    pids = state.pid[slots]
    cols = {name: state.F[i, :n] for i, name in enumerate(HOT_ROWS)}
    cols.update({name: state.C[i, slots] for i, name in enumerate(COLD_ROWS)})
    cols["lithology"] = state.lith[slots]
    cols["status"] = state.status[:n]
    cols["cell"] = state.cell[:n]
    return {int(p): {k: v[j].item() for k, v in cols.items()} for j, p in enumerate(pids)}


def _snapshot(state: PebbleState) -> dict:
    return {"pebbles": _per_pebble(state), "sand_volume": state.sand_volume.copy(), "totals": dict(state.totals)}


def check_writes(process: Process, state: PebbleState, t: float, dt: float) -> set[str]:
    """Run one step of ``process`` and verify it changed only the variables it declares in ``writes``.

    Pebbles are matched by ``pid``. A pebble that appears writes every
    per-pebble variable (it must declare ``pid``); an active pebble that
    disappears, or changes status, writes ``status``; a non-active pebble may
    be dropped (compaction). Returns the set of variables that changed.

    Raises
    ------
    AssertionError
        Naming the process and each changed variable it does not declare (a
        test helper: a bug in a process, not user input).
    """
    before = _snapshot(state)
    process.step(state, t, dt)
    after = _snapshot(state)
    changed: set[str] = set()
    b, a = before["pebbles"], after["pebbles"]
    for pid, old in b.items():
        new = a.get(pid)
        if new is None:
            if old["status"] == ACTIVE:
                changed.add("status")
            continue
        changed.update(k for k in old if old[k] != new[k] and not (old[k] != old[k] and new[k] != new[k]))
    if set(a) - set(b):
        changed.update(["pid", "x", "u1", "u2", "u3", "t_entry", "status", "cell"])
        if any(a[p]["lithology"] for p in set(a) - set(b)):  # a new pebble with a lithology other than 0
            changed.add("lithology")
    if not np.array_equal(before["sand_volume"], after["sand_volume"]):
        changed.add("sand_volume")
    changed.update(k for k, v in before["totals"].items() if after["totals"][k] != v)
    undeclared = changed - set(process.writes)
    if undeclared:
        raise AssertionError(f"process {process.name!r} changed {sorted(undeclared)}, which it does not declare "
                             f"in writes = {process.writes!r}")
    return changed


# ---------------------------------------------------------------------------- documentation
def _known(classes) -> dict:
    known = dict(VARIABLES)
    for cls in classes:
        known.update({v.name: v for v in cls.provides})
    return known


def process_table_markdown(classes) -> str:
    """Markdown table of processes: operator, section, relations, the variables they read and write (with units)."""
    known = _known(classes)

    def fmt(names):
        return ", ".join(f"`{n}` ({known[n].units})" for n in names) or "-"

    def rel(cls):
        parts = [f"{w} {', '.join(f'`{n}`' for n in v)}" for w, v in
                 (("requires", cls.requires), ("modifies", cls.modifies), ("after", cls.after)) if v]
        return "; ".join(parts) or "-"

    rows = ["| process | operator | section | relations | reads | writes | what it does |",
            "|---|---|---|---|---|---|---|"]
    for cls in classes:
        sec = f"`[{cls.section}]`" if cls.section else "-"
        rows.append(f"| `{cls.name}` | {cls.operator} | {sec} | {rel(cls)} | {fmt(cls.reads)} | {fmt(cls.writes)} "
                    f"| {cls.doc} |")
    return "\n".join(rows) + "\n"


def variables_table_markdown(classes=()) -> str:
    """Markdown table of the state variables (and those the given process classes provide)."""
    rows = ["| variable | one per | units | description |", "|---|---|---|---|"]
    rows += [f"| `{v.name}` | {v.dims} | {v.units} | {v.description} |" for v in _known(classes).values()]
    return "\n".join(rows) + "\n"
