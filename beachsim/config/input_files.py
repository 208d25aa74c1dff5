"""Reading the input files a scene or a command-line option names: one reader, one set of rules.

A scene is code-like input: it names files, and ``beachsim`` reads any file
its user may read (as a shell script would), so run only scenes you trust.
What a file cannot do, whatever its name:

* **block or exhaust the process**: only a *regular* file is read (a FIFO,
  a device such as ``/dev/zero``, a socket or a directory is refused, after
  ``os.stat`` and again on the open descriptor, which is opened with
  ``O_NONBLOCK`` so a FIFO swapped in between never blocks), and only up to
  the size limit of its kind (:data:`SIZE_LIMITS`);
* **leak into a message**: errors name the file, and at most the line
  number and the column or key name, never the file's contents (a scene
  naming ``/etc/shadow`` learns only that it is not a record);
* **be misread**: text is decoded as UTF-8 (a leading byte-order mark is
  dropped), anything else is an error naming the file and the line.

Every error is an :class:`InputFileError` (a ``ValueError``); the callers
re-raise it as the error of their layer (a scene's ``ConfigError`` naming the
key, an ``ObservationError``). Paths are resolved by the scene loader
(``beachsim.scenes.load.resolve_paths``; docs/scenarios.md, "Files a scene
reads"); this module takes them as given.
"""
from __future__ import annotations

import os
import stat
import sys
import traceback
import types
from pathlib import Path

__all__ = ["InputFileError", "SIZE_LIMITS", "check_input_file", "read_input_bytes", "read_input_text",
           "input_files", "load_module_file"]

MiB = 2 ** 20

#: the largest file (bytes) of each kind read; far above any real input, far below the memory of a
#: machine (the text kinds are parsed into Python lists, about 10x their size in memory)
SIZE_LIMITS = {
    # a hand-written scene TOML is a few kB; 1 MiB leaves room for long lithology tables
    "scene": 1 * MiB,
    # a summary-target TOML is a few hundred bytes per zone
    "targets": 1 * MiB,
    # about 40 bytes a pebble: 1.6 million measured pebbles (a field campaign measures hundreds)
    "pebbles": 64 * MiB,
    # about 30 bytes a row: two million sea states (230 years hourly, four years at one a minute)
    "forcing_csv": 64 * MiB,
    # a netCDF record is read as two arrays (not parsed as text) and hashed once for the output
    "forcing_netcdf": 1024 * MiB,
    # a user process file (--process FILE.py:CLASS) is Python source: a few kB
    "process": 16 * MiB,
}


class InputFileError(ValueError):
    """An input file that is missing, not a regular file, too large or not UTF-8 (message names the file)."""


def _limit_text(n: int) -> str:
    return f"{n // MiB} MiB" if n % MiB == 0 else f"{n} bytes"


def _check_mode(st: os.stat_result, path: str, what: str) -> None:
    if stat.S_ISREG(st.st_mode):
        return
    kind = ("a directory" if stat.S_ISDIR(st.st_mode) else "a FIFO (named pipe)" if stat.S_ISFIFO(st.st_mode)
            else "a device" if stat.S_ISCHR(st.st_mode) or stat.S_ISBLK(st.st_mode)
            else "a socket" if stat.S_ISSOCK(st.st_mode) else "not a regular file")
    raise InputFileError(f"{path}: is {kind}; a {what} must be a regular file")


def _check_size(size: int, path: str, what: str, kind: str) -> None:
    limit = SIZE_LIMITS[kind]
    if size > limit:
        raise InputFileError(f"{path}: {size} bytes; a {what} may have at most {_limit_text(limit)} "
                             f"(beachsim.config.input_files.SIZE_LIMITS[{kind!r}])")


def check_input_file(path: str | os.PathLike, kind: str, what: str) -> int:
    """Check, without opening it, that ``path`` is a regular file within the size limit of ``kind``.

    For files another library opens by name (netCDF). Returns the size (bytes).

    Parameters
    ----------
    path : path
    kind : str
        A key of :data:`SIZE_LIMITS`.
    what : str
        What the file is, for messages ("forcing record").

    Raises
    ------
    InputFileError
        No such file, unreadable, not a regular file (FIFO, device, directory), or too large.
    """
    p = os.fspath(path)
    try:
        st = os.stat(p)  # follows a link: what counts is what would be read
    except FileNotFoundError:
        raise InputFileError(f"{p}: no such file (the {what})") from None
    except OSError as e:
        raise InputFileError(f"{p}: cannot read the {what} ({e.strerror or type(e).__name__})") from None
    _check_mode(st, p, what)
    _check_size(st.st_size, p, what, kind)
    return st.st_size


def read_input_bytes(path: str | os.PathLike, kind: str, what: str) -> bytes:
    """The bytes of a regular file of at most ``SIZE_LIMITS[kind]`` bytes.

    The checks of :func:`check_input_file` are made on the open descriptor
    (opened non-blocking, so a FIFO put in place after the check does not
    block), and at most one byte more than the limit is read (a file that
    grows while read is refused, not read without end).

    Raises
    ------
    InputFileError
        As :func:`check_input_file`.
    """
    p = os.fspath(path)
    check_input_file(p, kind, what)
    limit = SIZE_LIMITS[kind]
    try:
        fd = os.open(p, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0))
    except OSError as e:
        raise InputFileError(f"{p}: cannot read the {what} ({e.strerror or type(e).__name__})") from None
    try:
        _check_mode(os.fstat(fd), p, what)
        chunks, n = [], 0
        while n <= limit:
            b = os.read(fd, min(limit + 1 - n, 8 * MiB))
            if not b:
                break
            chunks.append(b)
            n += len(b)
    except OSError as e:
        raise InputFileError(f"{p}: cannot read the {what} ({e.strerror or type(e).__name__})") from None
    finally:
        os.close(fd)
    _check_size(n, p, what, kind)
    return b"".join(chunks)


def _line_of(data: bytes, offset: int) -> int:
    """The line number (from 1) of byte ``offset``."""
    return data.count(b"\n", 0, offset) + 1


def read_input_text(path: str | os.PathLike, kind: str, what: str) -> str:
    """The text of a regular UTF-8 file of at most ``SIZE_LIMITS[kind]`` bytes (a byte-order mark dropped).

    Raises
    ------
    InputFileError
        As :func:`read_input_bytes`; also for a binary file (a NUL byte) or
        bytes that are not UTF-8, naming the line (never the bytes).
    """
    p = os.fspath(path)
    data = read_input_bytes(p, kind, what)
    if data.startswith(b"\xef\xbb\xbf"):
        data = data[3:]
    nul = data.find(b"\0")
    if nul >= 0:
        raise InputFileError(f"{p}: line {_line_of(data, nul)}: a binary file (a NUL byte); a {what} "
                             "is UTF-8 text")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        raise InputFileError(f"{p}: line {_line_of(data, e.start)}: not UTF-8 text; a {what} is "
                             "UTF-8 text (save it as UTF-8)") from None


def input_files(cfg: dict, schema: dict) -> list[Path]:
    """The input files a validated scene reads: every set key of unit ``"path"``, as absolute paths.

    Parameters
    ----------
    cfg : dict
        A validated scene (``Beach.config``, ``Scene.config``): its paths are
        already resolved (relative ones from the scene file's folder).
    schema : dict
        Its schema (``beachsim.beach.schema.build_schema(classes)``; section ->
        key -> :class:`beachsim.config.keys.Key`).

    Returns
    -------
    list of Path
        Absolute (``os.path.abspath``: relative to the working directory when
        not yet absolute), in schema order, without repeats; only the sections
        the scene runs or sets are looked at, as written in ``cfg``.
    """
    out: list[Path] = []
    for sec, keys in schema.items():
        if not (isinstance(keys, dict) and isinstance(cfg.get(sec), dict)):
            continue
        for k, decl in keys.items():
            v = cfg[sec].get(k)
            if getattr(decl, "unit", None) == "path" and isinstance(v, str) and v:
                p = Path(os.path.abspath(v))
                if p not in out:
                    out.append(p)
    return out


def _line_in(e: BaseException, path: str) -> str:
    """`` at line N`` of the deepest traceback frame in ``path`` (where the file raised), or ``""``."""
    lines = [f.lineno for f in traceback.extract_tb(e.__traceback__) if os.path.abspath(f.filename) == path]
    return f" at line {lines[-1]}" if lines else ""


def load_module_file(path: str | os.PathLike, name: str) -> types.ModuleType:
    """Execute a Python file as the module ``name`` (kept in ``sys.modules``); a user process file.

    Any failure to load is an :class:`InputFileError` of one line naming the file and what went wrong:
    not a regular file or too large (checked before Python opens it, so a FIFO does not block), a
    syntax error (with its line), an exception raised by the file's top-level code (its type, line
    and message), and ``sys.exit()`` called while loading (a process file must only define). The
    module is not left in ``sys.modules`` after a failure. ``KeyboardInterrupt`` stays an interrupt.

    Raises
    ------
    InputFileError
    """
    import importlib.util

    p = os.path.abspath(os.fspath(path))
    if name in sys.modules:
        return sys.modules[name]
    check_input_file(p, "process", "process file")
    spec = importlib.util.spec_from_file_location(name, p)
    if spec is None or spec.loader is None:
        raise InputFileError(f"{p}: cannot be loaded as a Python module (a .py file)")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module  # the file's own classes may look their module up while it loads
    try:
        spec.loader.exec_module(module)
    except KeyboardInterrupt:
        sys.modules.pop(name, None)
        raise
    except SyntaxError as e:
        sys.modules.pop(name, None)
        inner = os.path.abspath(e.filename) if e.filename else p
        where = f"line {e.lineno}" if inner == p else f"{e.filename}, line {e.lineno}"
        raise InputFileError(f"{p}: SyntaxError at {where}: {e.msg}") from None
    except SystemExit as e:
        sys.modules.pop(name, None)
        raise InputFileError(f"{p}: called sys.exit({e.code!r}){_line_in(e, p)} while loading; a process "
                             "file must only define its classes") from None
    except BaseException as e:  # noqa: BLE001 - whatever user code raises while loading is a bad input file
        sys.modules.pop(name, None)
        msg = " ".join(str(e).split())
        raise InputFileError(f"{p}: {type(e).__name__}{_line_in(e, p)} while loading" +
                             (f": {msg}" if msg else "")) from None
    return module
