"""Where a run writes: the target, its partial file and its checkpoint, and which targets are refused.

A run to ``combined.nc`` writes ``combined.partial.nc`` beside it and renames
that over ``combined.nc`` only when the run has completed; a failed or
interrupted run leaves the partial file (its ``run_status`` says why) and the
earlier ``combined.nc`` untouched. The checkpoint (``combined.checkpoint.npz``,
:mod:`beachsim.beach.engine.checkpoint`) sits beside both, with the journal
(``combined.journal``: the raw bytes of every record, append-only, which a
resume copies because a killed HDF5 file may be damaged; removed when the
run completes).

Refused targets (:class:`OutputPathError`, exit code 2 on the command line):
a symbolic link, anything that exists and is not a regular file (a
directory, a device such as ``/dev/null``, a pipe), the scene file itself,
and an existing regular file that is not a beachsim output unless
``overwrite`` is given. An existing beachsim output is replaced, but only by
a completed run.
"""
from __future__ import annotations

import os
import stat
from dataclasses import dataclass
from pathlib import Path


class OutputPathError(ValueError):
    """A target the run must not write (one line naming the path and why; exit code 2)."""


@dataclass(frozen=True)
class OutputPaths:
    """The files of one run's target ``target``: ``partial`` (written while running) and ``checkpoint``."""

    target: Path

    @classmethod
    def of(cls, path: str | os.PathLike) -> "OutputPaths":
        """The paths of a target, given the target, its partial file or its checkpoint."""
        p = Path(path)
        stem, suffix = _split(p.name)
        if p.name.endswith(".checkpoint.npz"):
            return cls(p.with_name(p.name[:-len(".checkpoint.npz")] + ".nc"))
        if stem.endswith(".partial"):
            return cls(p.with_name(stem[:-len(".partial")] + suffix))
        return cls(p)

    @property
    def partial(self) -> Path:
        stem, suffix = _split(self.target.name)
        return self.target.with_name(f"{stem}.partial{suffix}")

    @property
    def journal(self) -> Path:
        """Raw copy of every record written, appended while running (what a resume copies; removed at the end)."""
        stem, _ = _split(self.target.name)
        return self.target.with_name(f"{stem}.journal")

    @property
    def checkpoint(self) -> Path:
        stem, _ = _split(self.target.name)
        return self.target.with_name(f"{stem}.checkpoint.npz")


def _split(name: str) -> tuple[str, str]:
    i = name.rfind(".")
    return (name[:i], name[i:]) if i > 0 else (name, "")


def _is_beachsim_output(p: Path) -> bool:
    try:
        import netCDF4

        with netCDF4.Dataset(p) as nc:
            return "beachsim_version" in nc.ncattrs()
    except (OSError, RuntimeError, ValueError):
        return False


def _check_one(p: Path, what: str) -> None:
    try:
        st = os.lstat(p)
    except FileNotFoundError:
        return
    except OSError as e:
        raise OutputPathError(f"{what} {str(p)!r}: cannot inspect it: {e.strerror or e}") from None
    if stat.S_ISLNK(st.st_mode):
        raise OutputPathError(f"{what} {str(p)!r} is a symbolic link (to {os.readlink(p)!r}); beachsim does not "
                              "write through links: give the real path")
    if stat.S_ISDIR(st.st_mode):
        raise OutputPathError(f"{what} {str(p)!r} is a directory; give a file name such as "
                              f"{str(p / 'run.nc')!r}")
    if not stat.S_ISREG(st.st_mode):
        raise OutputPathError(f"{what} {str(p)!r} exists and is not a regular file (a device, pipe or socket); "
                              "beachsim writes only regular files")


def check_target(target: str | os.PathLike, *, scene_path=None, overwrite: bool = False,
                 is_output=None, kind: str = "beachsim output") -> OutputPaths:
    """The :class:`OutputPaths` of ``target`` if a run may write it (module docstring); else raise.

    Parameters
    ----------
    target : path
        The output file the run should produce.
    scene_path : path, optional
        The scene file: refused as a target.
    overwrite : bool
        Allow replacing an existing regular file that is not a beachsim output.
    is_output : callable, optional
        ``is_output(path) -> bool``: the existing file is an output of this
        kind, which the run may replace (default: any beachsim output).
    kind : str
        What ``is_output`` accepts, for the error message.

    Raises
    ------
    OutputPathError
    """
    paths = OutputPaths(Path(target))
    t = paths.target
    _check_one(t, "--out")
    for p, what in ((paths.partial, "the partial output"), (paths.checkpoint, "the checkpoint"),
                    (paths.journal, "the journal")):
        _check_one(p, what)
    if scene_path is not None and t.exists() and os.path.samefile(t, scene_path):
        raise OutputPathError(f"--out {str(t)!r} is the scene file itself; give another output file")
    if scene_path is not None and Path(os.path.abspath(t)) == Path(os.path.abspath(scene_path)):
        raise OutputPathError(f"--out {str(t)!r} is the scene file itself; give another output file")
    if t.exists() and not overwrite and not (is_output or _is_beachsim_output)(t):
        raise OutputPathError(f"--out {str(t)!r} exists and is not a {kind}; pass --overwrite to "
                              "replace it (only when the run completes)")
    if t.parent != Path("") and t.parent.exists() and not t.parent.is_dir():
        raise OutputPathError(f"--out {str(t)!r}: {str(t.parent)!r} is not a directory")
    return paths


def replace_target(paths: OutputPaths) -> None:
    """Rename the finished partial file over the target (atomic on one filesystem)."""
    _check_one(paths.target, "--out")  # not swapped for a link or a device while the run went
    os.replace(paths.partial, paths.target)
