"""Scene files: where the shipped scenes are, reading TOML with line-numbered errors, comments, key lines."""
from __future__ import annotations

import difflib
import importlib.resources
import os
import re
import sys
import tomllib
from pathlib import Path

from beachsim.config.input_files import InputFileError, read_input_text

#: where a wheel or sdist build copies the top-level ``scenarios/*.toml`` (``setup.py``); the
#: repository's ``scenarios/`` stays the only source: this folder exists only in an installed package
PACKAGED_SCENES = "shipped"


def _shipped_scene_dir() -> Path:
    """The shipped scenes: the package data of an installed wheel, else the repository's ``scenarios/``.

    An editable install or a source checkout on ``PYTHONPATH`` has no package data and reads the
    repository folder, so editing ``scenarios/*.toml`` takes effect without reinstalling.
    """
    packaged = importlib.resources.files(__package__) / PACKAGED_SCENES
    if packaged.is_dir():
        return Path(str(packaged))
    return Path(__file__).resolve().parents[2] / "scenarios"


#: the directory of the shipped scenes (package data, or the repository's ``scenarios/`` in a
#: source checkout); ``BEACHSIM_SCENARIOS`` overrides it
SCENARIO_DIR = _shipped_scene_dir()


class ScenarioError(ValueError):
    """An invalid scene: unreadable or malformed file, bad key or value, bad override."""


def scenario_dir() -> Path:
    """Directory of the shipped scenes (``$BEACHSIM_SCENARIOS`` if set)."""
    env = os.environ.get("BEACHSIM_SCENARIOS")
    return Path(env) if env else SCENARIO_DIR


def shipped_scenes() -> list[str]:
    """Names of the shipped scenes, sorted."""
    d = scenario_dir()
    return sorted(p.stem for p in d.glob("*.toml")) if d.is_dir() else []


def resolve_scene(scene: str | os.PathLike) -> Path:
    """Path of a scene given as a file path or as the name of a shipped scene.

    Raises
    ------
    ScenarioError
        Naming the closest shipped scene when neither exists.
    """
    p = Path(scene)
    if p.is_file():
        return p
    if p.suffix == "" and p.parent == Path("."):
        cand = scenario_dir() / f"{p.name}.toml"
        if cand.is_file():
            try:  # shorter messages: relative to the working directory when inside it
                return cand.relative_to(Path.cwd())
            except ValueError:
                return cand
    names = shipped_scenes()
    close = difflib.get_close_matches(p.stem, names, n=1)
    hint = f"; did you mean {close[0]!r}?" if close else ""
    raise ScenarioError(f"scene {str(scene)!r} is neither a file nor a shipped scene (shipped: "
                        f"{', '.join(names) or 'none'}){hint}")


def read_toml(path: str | os.PathLike) -> dict:
    """Parse a TOML file; a malformed file raises :class:`ScenarioError` with ``file:line:column``."""
    p = Path(path)
    try:  # a regular UTF-8 file within the scene size limit; messages never show its text
        text = read_input_text(p, "scene", "scene file (UTF-8 TOML text)")
    except InputFileError as e:
        raise ScenarioError(str(e)) from None
    if not text.strip() or all(not ln.strip() or ln.lstrip().startswith("#") for ln in text.splitlines()):
        raise ScenarioError(f"{p}: the scene file is empty (no keys); 'beachsim list' lists the shipped scenes, "
                            "'beachsim schema' the keys a scene may set")
    try:
        return check_depth(tomllib.loads(text), str(p))
    except RecursionError:
        raise ScenarioError(f"{p}: nesting too deep for a scene (at most {MAX_DEPTH} levels of tables and "
                            "arrays)") from None
    except tomllib.TOMLDecodeError as e:
        _malformed(p, text, e)
    except ValueError as e:  # an integer beyond Python's int-string conversion limit (not a TOMLDecodeError)
        raise ScenarioError(f"{p}: {_long_integer_key(text)}{too_many_digits()}") from None


def _long_integer_key(text: str) -> str:
    """``"line N: section.key: "`` of the first key whose value holds a run of digits beyond the
    int-string limit ("" if none is found: the message then names the file only). Only the names
    are shown, never the value."""
    limit = sys.get_int_max_str_digits()
    section = ""
    for n, line in enumerate(text.splitlines(), 1):
        head = re.match(r"\s*\[+\s*([^\]]*?)\s*\]", line)
        if head:
            section = head.group(1).strip().strip('"') + "."
            continue
        m = re.match(r"\s*([A-Za-z0-9_.\"-]+)\s*=", line)
        if m and re.search(r"\d{%d,}" % (limit + 1), line.replace("_", "")):
            return f"line {n}: {section}{m.group(1).strip(chr(34))}: "
    return ""


def too_many_digits() -> str:
    """The message for a TOML integer beyond Python's int-string conversion limit (``ValueError``, not a
    ``TOMLDecodeError``, from :mod:`tomllib`)."""
    return (f"an integer of more than {sys.get_int_max_str_digits()} digits (Python's int-string conversion "
            "limit); no scene key takes such a number")


def _malformed(p: Path, text: str, e: tomllib.TOMLDecodeError):
    """Raise the ScenarioError of a malformed scene: ``file:line:column`` and the parser's message (never the line)."""
    msg = str(e)
    m = re.search(r"\(at line (\d+), column (\d+)\)", msg)
    if m:
        line, col = int(m.group(1)), int(m.group(2))
        what = msg[:m.start()].strip()
        # line, column and at most the key's name (a lower-case identifier, as every scene key is): the
        # file may not be a scene at all, and its text is not ours to print
        src = text.splitlines()[line - 1] if 0 < line <= len(text.splitlines()) else ""
        key = re.match(r"\s*([a-z_][a-z0-9_]{0,31})\s*=", src)
        raise ScenarioError(f"{p}:{line}:{col}: malformed TOML: {what}" +
                            (f" (in the value of {key.group(1)!r})" if key else "")) from None
    raise ScenarioError(f"{p}: malformed TOML: {msg}") from None


#: deepest nesting of tables and arrays a scene may have (sections hold lists of lists at most)
MAX_DEPTH = 8


def check_depth(value, where: str):
    """``value`` unchanged if its tables and arrays nest at most :data:`MAX_DEPTH` deep; else ScenarioError."""
    todo = [(value, 0, "")]
    while todo:  # iterative: a deep value must not exhaust the recursion limit here
        v, d, key = todo.pop()
        if d > MAX_DEPTH:
            raise ScenarioError(f"{where}: {key.lstrip('.') or 'value'}: nested more than {MAX_DEPTH} levels deep; "
                                "no scene key takes such a value")
        if isinstance(v, dict):
            todo += [(x, d + 1, f"{key}.{k}") for k, x in v.items()]
        elif isinstance(v, list):
            todo += [(x, d + 1, f"{key}[{i}]") for i, x in enumerate(v)]
    return value


def describe(path: str | os.PathLike) -> str:
    """The one-line description of a scene: its first comment line (without ``#``)."""
    try:
        for line in read_input_text(path, "scene", "scene file").splitlines():
            s = line.strip()
            if s.startswith("#"):
                return s.lstrip("#").strip()
            if s:
                break
    except (OSError, ValueError):  # unreadable: read_toml reports it
        pass
    return ""


def key_line(path: str | os.PathLike, dotted: str) -> int | None:
    """Line number where ``dotted`` (``section.key``) is set in a simple TOML file, if found."""
    try:
        lines = read_input_text(path, "scene", "scene file").splitlines()
    except (OSError, ValueError):
        return None
    parts = dotted.split(".")
    table: list[str] = []
    for n, line in enumerate(lines, 1):
        s = line.split("#", 1)[0].strip()
        h = re.fullmatch(r"\[\[?\s*([^\]]+?)\s*\]\]?", s)
        if h:
            table = [t.strip().strip('"') for t in h.group(1).split(".")]
            if table == parts:
                return n
            continue
        m = re.match(r'("?[A-Za-z0-9_\-.]+"?)\s*=', s)
        if m:
            full = table + [t.strip().strip('"') for t in m.group(1).split(".")]
            if full == parts:
                return n
    return None
