"""The ``[ensemble]`` section of a beach scene: members and a sweep, checked against the beach schema.

::

    [ensemble]
    members = 8                  # members per swept case
    [ensemble.sweep]             # scene key -> values; the ensemble runs their Cartesian product
    friction.fixed_point = [[0.5, 0.8], [0.45, 0.85]]
    "abrasion.rate" = [0.5, 1.0]

The section is declared once, in :data:`ENSEMBLE_SCHEMA`, with the same
:class:`beachsim.config.keys.Key` checker as every other key; each swept
value is checked by validating the scene with that value set, so a bad value
is refused with the beach schema's own message before anything runs. The
section configures how many runs ``beachsim ensemble`` makes; it is not part
of the beach configuration (``beachsim run`` of the same scene runs one
member's configuration with the scene's own seed and values).
"""
from __future__ import annotations

import copy
import itertools
import json
import math
from dataclasses import dataclass

from beachsim.config.keys import ConfigError, Key, keys_table_markdown, validate_sections
from beachsim.scenes.files import ScenarioError
from beachsim.scenes.overrides import parse_override

#: most runs (swept cases x members) of one ensemble. Before its first member runs, an ensemble validates
#: and loads every case (about 4 ms each, measured) and writes its store's template: per-member status,
#: message and attribute chunks, a dask task per member and variable (about 10 ms and 60 KB per run,
#: measured at 2000 members): 10^4 runs cost about two minutes and 0.6 GB up front, 10^6 would cost hours
#: and tens of GB before anything runs. Larger studies: split the sweep over several ensembles (each its own
#: store; ``xarray.concat(stores, "case")`` joins them) or the members over several root seeds (``--set
#: seed=...``: independent member seeds).
MAX_RUNS = 10 ** 4

#: the ensemble section (section -> key -> Key)
ENSEMBLE_SCHEMA: dict[str, dict[str, Key]] = {
    "ensemble": {
        "members": Key("int", 1, "1", "members per swept case; member k has seed "
                       "beachsim.ensemble.member_seeds(seed, members)[k]; cases x members at most MAX_RUNS",
                       lo=1, hi=MAX_RUNS),
        "sweep": Key("table", {}, "-", "scene key -> list of values; every combination (Cartesian product, "
                     "in the order given) is a case run with the same member seeds"),
    },
}

#: keys a sweep may not set: the members own the seed; the section cannot sweep itself
_NOT_SWEPT = {"seed": "the members' seeds are spawned from it (use ensemble.members)"}


@dataclass(frozen=True)
class Case:
    """One combination of swept values.

    Attributes
    ----------
    index : int
        Position along the ``case`` dimension.
    values : dict
        Swept key -> value of this case.
    overrides : tuple of str
        The same as ``KEY=VALUE`` overrides (``beachsim run SCENE --set ...``).
    """

    index: int
    values: dict
    overrides: tuple[str, ...]


def toml_value(v) -> str:
    """``v`` (number, bool, string, list) written as a TOML value, so that it parses back to ``v``."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return repr(v) if math.isfinite(v) else ("nan" if math.isnan(v) else ("inf" if v > 0 else "-inf"))
    if isinstance(v, str):  # a TOML basic string: control characters as \uXXXX, the rest literal
        return '"' + "".join("\\" + c if c in '"\\' else f"\\u{ord(c):04x}" if ord(c) < 0x20 or ord(c) == 0x7f
                             else c for c in v) + '"'
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    raise TypeError(f"a swept value must be a number, boolean, string or list; got {v!r}")


def parse_sweep(expr: str) -> tuple[str, list]:
    """Split ``"KEY=V1,V2,..."`` (a ``--sweep`` argument) into the key and its values.

    Values are separated by commas outside brackets and quotes, each parsed as
    a ``--set`` value (TOML, or a bare word): ``friction.fixed_point=[0.5,0.8],[0.45,0.85]``.

    Raises
    ------
    ScenarioError
        Naming the argument when it has no ``=``, no value, or a malformed value.
    """
    if "=" not in expr:
        raise ScenarioError(f"--sweep {expr!r}: expected KEY=V1,V2,..., e.g. abrasion.rate=0.5,1.0")
    key, raw = (s.strip() for s in expr.split("=", 1))
    items, depth, quote, cur = [], 0, None, ""
    for ch in raw:
        if quote:
            quote = None if ch == quote else quote
        elif ch in "\"'":
            quote = ch
        elif ch == "[":
            depth += 1
        elif ch == "]":
            depth -= 1
        elif ch == "," and depth == 0:
            items.append(cur)
            cur = ""
            continue
        cur += ch
    items.append(cur)
    if len(items) > MAX_RUNS:  # before parsing each: a sweep of a million values is refused at once
        raise ScenarioError(f"--sweep {key}=...: {len(items)} values is more than an ensemble runs; allowed: at "
                            f"most {MAX_RUNS} runs (swept cases x members) per ensemble ({_BEYOND})")
    if any(not s.strip() for s in items):
        raise ScenarioError(f"--sweep {expr!r}: empty value in the list (values are separated by commas)")
    values = []
    for s in items:
        try:
            values.append(parse_override(f"{key}={s}")[1])
        except ScenarioError as e:
            raise ScenarioError(str(e).replace("--set", "--sweep", 1)) from None
    return key, values


def split_ensemble(raw: dict) -> tuple[dict, dict | None]:
    """A raw scene without its ``ensemble`` section, and that section (None when absent)."""
    if "ensemble" not in raw:
        return raw, None
    rest = dict(raw)
    return rest, rest.pop("ensemble")


def validate_ensemble(section, raw: dict, source: str, validate) -> dict:
    """Check an ``[ensemble]`` section; returns ``{"members": int, "sweep": {key: [values]}}``.

    Parameters
    ----------
    section : dict or None
        The section as given (None: the defaults, one member, no sweep).
    raw : dict
        The rest of the scene (overrides applied), which each swept value is set in.
    source : str
        Where the scene came from; starts every message.
    validate : callable or None
        ``validate(raw_scene)`` raising ``ValueError`` for an invalid scene
        (the beach schema's checker with the scene's processes); None: the
        values are not checked here (the caller validates every case).

    Raises
    ------
    ConfigError
        Naming ``ensemble.<key>``, the value and the allowed range; for a swept
        value, the beach schema's message for that key.
    """
    out = validate_sections({"ensemble": {} if section is None else section}, ENSEMBLE_SCHEMA, source)["ensemble"]
    sweep = out["sweep"]
    check_runs(sweep, out["members"], source)  # before any value is validated or case made
    for key, values in sweep.items():
        where = f"ensemble.sweep.{key}"
        if key in _NOT_SWEPT or key.split(".", 1)[0] == "ensemble":
            raise ConfigError(source, where, f"cannot be swept: {_NOT_SWEPT.get(key, 'the ensemble section')}")
        for i, v in enumerate(values if validate is not None else ()):
            try:
                validate(set_dotted(raw, key, v))
            except ValueError as e:
                inner = " ".join(str(e).split())
                raise ConfigError(source, f"{where}[{i}]", f"value {v!r} is not allowed: {inner}") from e
        if len({json.dumps(v, sort_keys=True) for v in values}) != len(values):
            raise ConfigError(source, where, f"must not repeat a value; got {values!r}")
    return out


_BEYOND = ("split the sweep over several ensembles, or the members over several root seeds with --set seed=...; "
           "docs/ensembles.md")


def check_runs(sweep: dict, members: int, source: str) -> None:
    """Refuse an ensemble of more than :data:`MAX_RUNS` runs (swept cases x members), naming the sweep's sizes.

    Raises
    ------
    ConfigError
        Naming ``ensemble.sweep`` (or ``ensemble.members`` without a sweep), the counts and the limit.
    """
    sizes = [len(v) if isinstance(v, (list, tuple)) else 1 for v in sweep.values()]
    cases = math.prod(sizes)
    if cases * members <= MAX_RUNS:
        return
    shape = " x ".join(f"{n} ({k})" for k, n in zip(sweep, sizes))
    key = "ensemble.sweep" if cases > 1 else "ensemble.members"
    what = f"{shape} = {cases} case(s) x {members} member(s)" if sweep else f"{members} members"
    raise ConfigError(source, key, f"{what} = {cases * members} runs (the scene's and the command line's "
                      f"--sweep and --members); allowed: at most {MAX_RUNS} runs per ensemble ({_BEYOND})")


def set_dotted(raw: dict, key: str, value) -> dict:
    """A deep copy of ``raw`` with the dotted ``key`` set to ``value`` (sections created as needed)."""
    out = copy.deepcopy(raw)
    node = out
    parts = key.split(".")
    for p in parts[:-1]:
        nxt = node.get(p)
        if not isinstance(nxt, dict):
            nxt = node[p] = {}
        node = nxt
    node[parts[-1]] = copy.deepcopy(value)
    return out


def sweep_cases(sweep: dict) -> list[Case]:
    """The cases of a sweep: the Cartesian product of its values, the first key varying slowest.

    An empty sweep has one case with no overrides.
    """
    keys = list(sweep)
    out = []
    for i, combo in enumerate(itertools.product(*(sweep[k] for k in keys))):
        values = dict(zip(keys, combo))
        out.append(Case(i, values, tuple(f"{k}={toml_value(v)}" for k, v in values.items())))
    return out


def ensemble_schema_markdown(heading_level: int = 3) -> str:
    """The ``[ensemble]`` section as a Markdown table (the generated block of docs/scenarios.md)."""
    head = "#" * heading_level
    return (f"{head} [ensemble]\n\nMembers and sweeps of `beachsim ensemble` (docs/ensembles.md); not part "
            f"of a single run's configuration.\n\n"
            + keys_table_markdown(ENSEMBLE_SCHEMA["ensemble"].items(), "ensemble.") + "\n")


__all__ = ["ENSEMBLE_SCHEMA", "MAX_RUNS", "check_runs", "Case", "toml_value", "parse_sweep", "split_ensemble",
           "validate_ensemble", "set_dotted", "sweep_cases", "ensemble_schema_markdown"]
