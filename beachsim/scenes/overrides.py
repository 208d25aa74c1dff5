"""Command-line overrides ``KEY=VALUE`` of a scene, parsed as TOML values.

A bare word that is not valid TOML is taken as a string, so
``friction.law=friction_multi`` works without quotes. A table value merges
into the section it names (``--set 'domain={length=5.0}'`` changes only
``domain.length``); the other keys keep the scene's values.
"""
from __future__ import annotations

import copy
import re
import tomllib
from collections.abc import Mapping
from typing import Any

from beachsim.config.values import short_repr
from beachsim.scenes.files import MAX_DEPTH, ScenarioError, check_depth, too_many_digits


def parse_override(expr: str) -> tuple[list[str], Any]:
    """Split ``"section.key=VALUE"`` into the key path and the TOML-parsed value.

    Raises
    ------
    ScenarioError
        If there is no ``=`` or the key is empty or malformed.
    """
    if "=" not in expr:
        raise ScenarioError(f"--set {expr!r}: expected KEY=VALUE, e.g. abrasion.nu_s=2.0")
    key, raw = expr.split("=", 1)
    key = key.strip()
    parts = key.split(".")
    if not key or any(not re.fullmatch(r"[A-Za-z0-9_\-]+", p) for p in parts):
        raise ScenarioError(f"--set {expr!r}: KEY must be dotted names like abrasion.nu_s; got {key!r}")
    raw = raw.strip()
    if raw == "":
        raise ScenarioError(f"--set {expr!r}: missing VALUE after '='")
    try:
        doc = tomllib.loads(f"v = {raw}")
        value = check_depth(doc["v"], f"--set {key}")
    except RecursionError:
        raise ScenarioError(f"--set {key}: VALUE nested more than {MAX_DEPTH} levels deep") from None
    except tomllib.TOMLDecodeError:
        if re.fullmatch(r"[A-Za-z_][A-Za-z0-9_\-]*", raw):
            value = raw  # a bare word: a string choice such as a law name
        else:
            raise ScenarioError(f"--set {short_repr(expr)}: VALUE {short_repr(raw)} is not a TOML value (numbers, "
                                f"true/false, \"strings\", [arrays]){_quote_hint(key, raw)}") from None
    except ValueError:  # tomllib's int() of more digits than Python converts (not a TOMLDecodeError)
        raise ScenarioError(f"--set {key}: VALUE is {too_many_digits()}") from None
    else:
        # VALUE is parsed as the document "v = VALUE": a newline in it can start more keys or tables
        # ("1\n[domain]\nn_cells=0"), which would be dropped unseen; VALUE must be one value only
        extra = sorted(k for k in doc if k != "v")
        if extra:
            raise ScenarioError(f"--set {key}: VALUE {short_repr(raw)} holds more than one TOML value (a "
                                f"newline starts {extra[0]!r}); give one value per --set")
    return parts, value


def _quote_hint(key: str, raw: str) -> str:
    """A hint for an array of bare words: TOML needs the words quoted (and the shell needs the argument quoted)."""
    m = re.fullmatch(r"\[(.*)\]", raw, flags=re.S)
    if not m:
        return ""
    words = [w.strip() for w in m.group(1).split(",") if w.strip()]
    if not words or not all(re.fullmatch(r"[A-Za-z_][A-Za-z0-9_\-]*", w) for w in words):
        return ""
    quoted = ", ".join(f'"{w}"' for w in words)
    return f"; words in an array need quotes: --set '{key}=[{quoted}]'"


def apply_override(cfg: Mapping, expr: str) -> dict:
    """A deep copy of ``cfg`` with one ``KEY=VALUE`` override applied (sections created as needed)."""
    parts, value = parse_override(expr)
    out = copy.deepcopy(dict(cfg))
    node = out
    for k, p in enumerate(parts[:-1]):
        nxt = node.get(p)
        if nxt is None:
            nxt = node[p] = {}
        elif not isinstance(nxt, dict):
            raise ScenarioError(f"--set {expr!r}: {'.'.join(parts[:k + 1])!r} is a value, not a section")
        node = nxt
    old = node.get(parts[-1])
    if isinstance(value, dict) and isinstance(old, dict):
        _merge(old, value)  # a table merges into the section: keys it does not name keep their values
    elif isinstance(value, dict) and old is not None:
        raise ScenarioError(f"--set {expr!r}: {'.'.join(parts)!r} is a value, not a section")
    else:
        node[parts[-1]] = value
    return out


def _merge(into: dict, new: dict) -> None:
    for k, v in new.items():
        if isinstance(v, dict) and isinstance(into.get(k), dict):
            _merge(into[k], v)
        else:
            into[k] = v
