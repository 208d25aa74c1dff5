"""User processes named on the command line: ``--process MODULE:CLASS`` or ``--process FILE.py:CLASS``."""
from __future__ import annotations

import hashlib
import importlib
from pathlib import Path

from beachsim.beach.engine.process import Process
from beachsim.beach.processes import PROCESSES
from beachsim.beach.schema import build_schema
from beachsim.config.input_files import InputFileError, load_module_file


class ProcessSpecError(ValueError):
    """A ``--process`` spec that does not name a loadable Process class (exit code 2)."""


def load_process(spec: str) -> type[Process]:
    """The class named by ``spec``: ``package.module:Class`` (importable) or ``path/to/file.py:Class``.

    Raises
    ------
    ProcessSpecError
        Naming the spec when it is malformed, the module or file cannot be
        loaded, the class is missing, or it is not a :class:`beachsim.beach.Process`.
    """
    mod_name, sep, cls_name = spec.rpartition(":")
    if not sep or not mod_name or not cls_name.isidentifier():
        raise ProcessSpecError(f"--process {spec!r}: expected MODULE:CLASS or FILE.py:CLASS, e.g. my_processes.py:Wind")
    if mod_name.endswith(".py"):
        path = Path(mod_name)
        if not path.exists():  # a FIFO, a device or a directory is named by load_module_file
            raise ProcessSpecError(f"--process {spec!r}: no such file {str(path)!r}")
        # the same name in every process (str hash() is salted per process): numba's on-disk cache of
        # the module's kernels names the module, and a dask worker loads the file under this name too
        name = f"beachsim_user_{path.stem}_{hashlib.sha1(str(path.resolve()).encode()).hexdigest()[:16]}"
        try:
            module = load_module_file(path, name)
        except InputFileError as e:
            raise ProcessSpecError(f"--process {spec!r}: {e}") from None
    else:
        try:
            module = importlib.import_module(mod_name)
        except KeyboardInterrupt:
            raise
        except ImportError as e:
            raise ProcessSpecError(f"--process {spec!r}: cannot import module {mod_name!r}: {e}") from None
        except BaseException as e:  # noqa: BLE001 - SystemExit or an error of the module's top-level code
            what = f"called sys.exit({e.code!r})" if isinstance(e, SystemExit) else type(e).__name__
            raise ProcessSpecError(f"--process {spec!r}: module {mod_name!r} {what} while loading" +
                                   (f": {' '.join(str(e).split())}" if str(e) and not isinstance(e, SystemExit)
                                    else "")) from None
    cls = getattr(module, cls_name, None)
    if cls is None:
        raise ProcessSpecError(f"--process {spec!r}: {mod_name} has no {cls_name!r}")
    if not (isinstance(cls, type) and issubclass(cls, Process)):
        raise ProcessSpecError(f"--process {spec!r}: {cls_name} is not a subclass of beachsim.beach.Process")
    if not cls.name:
        raise ProcessSpecError(f"--process {spec!r}: {cls_name} declares no name")
    return cls


def user_processes(specs) -> dict[str, type[Process]]:
    """``{name: class}`` of the ``--process`` specs (empty when there are none), their declarations checked.

    Raises
    ------
    ProcessSpecError
        A spec that does not load (:func:`load_process`), or a class whose declarations are malformed
        (an unknown ``operator``, a parameter that is not a ``Key``, a section name taken twice, ...):
        the schema is built here, so the error names the ``--process`` spec, not a later scene error.
    """
    out: dict[str, type[Process]] = {}
    spec_of: dict[str, str] = {}
    for spec in specs or ():
        cls = load_process(spec)
        if cls.name in PROCESSES:
            # replacing a shipped process is for Python code (Beach(processes=...)), where the class can
            # declare every link the shipped ones set on it; from the command line a user process adds a
            # name of its own (docs/beach_model.md, "Writing your own process")
            raise ProcessSpecError(f"--process {spec!r}: {cls.__name__} is named {cls.name!r}, the name of a "
                                   f"shipped process; give it a name of its own (taken: {sorted(PROCESSES)!r}) "
                                   "and list that name in the scene's processes")
        out[cls.name] = cls
        spec_of[cls.name] = spec
    if out:
        try:
            build_schema({**PROCESSES, **out})
        except ValueError as e:
            named = [s for n, s in spec_of.items() if repr(n) in str(e)] or list(spec_of.values())
            raise ProcessSpecError(f"--process {named[0]!r}: {' '.join(str(e).split())}") from None
    return out
