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
an empty path, a symbolic link, anything that exists and is not a regular
file (a directory, a device such as ``/dev/null``, a pipe), the scene file
itself or any input file the scene reads (even with ``overwrite``), and an
existing regular file that is not a beachsim output unless ``overwrite`` is
given. An existing beachsim output is replaced, but only by a completed run.
The same holds for the run's own files beside the target: a file named like
the partial file, checkpoint or journal that beachsim did not write is
refused, never deleted or overwritten, unless ``overwrite`` is given.

One run at a time: :func:`lock_target` takes an exclusive lock
(``combined.lock``, ``flock``) on the target and its partial, journal and
checkpoint for the life of a run or resume; a second run to the same target
is refused at once (:class:`OutputPathError`) and the first is untouched.
The lock goes with the process (a killed run leaves a lock file that is no
longer locked; the next run takes it).
"""
from __future__ import annotations

import contextlib
import errno
import fcntl
import os
import stat
import threading
import zipfile
from dataclasses import dataclass
from pathlib import Path

#: the first bytes of a run's journal (:meth:`beachsim.beach.engine.writer.NetCDFWriter.open_journal`),
#: so that a file of that name which beachsim did not write is never taken for one
JOURNAL_MAGIC = b"beachsim-journal-1\n"
_HDF5 = b"\x89HDF\r\n\x1a\n"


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

    @property
    def lock(self) -> Path:
        """The lock file a run holds (:func:`lock_target`)."""
        stem, _ = _split(self.target.name)
        return self.target.with_name(f"{stem}.lock")

    def companions(self) -> tuple:
        """``(path, what, is_ours)`` of the run's files beside the target (partial, checkpoint, journal)."""
        return ((self.partial, "the partial output", _is_partial_output),
                (self.checkpoint, "the checkpoint", _is_checkpoint),
                (self.journal, "the journal", _is_journal))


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


def _head(p: Path, n: int) -> bytes:
    with open(p, "rb") as f:
        return f.read(n)


def _is_partial_output(p: Path) -> bool:
    # a partial file killed before its header was flushed may not open; an HDF5 file of that name is taken
    # for one (what else would be called NAME.partial.nc beside NAME.nc?)
    return _is_beachsim_output(p) or _head(p, 8) == _HDF5


def _is_checkpoint(p: Path) -> bool:
    try:
        with zipfile.ZipFile(p) as z:
            return "meta.npy" in z.namelist()
    except (OSError, zipfile.BadZipFile):
        return False


def _is_journal(p: Path) -> bool:
    return _head(p, len(JOURNAL_MAGIC)) == JOURNAL_MAGIC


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
                 inputs=(), is_output=None, kind: str = "beachsim output") -> OutputPaths:
    """The :class:`OutputPaths` of ``target`` if a run may write it (module docstring); else raise.

    Parameters
    ----------
    target : path
        The output file the run should produce.
    scene_path : path, optional
        The scene file: refused as a target.
    overwrite : bool
        Allow replacing an existing regular file that is not a beachsim output
        (and files beside it named like the run's own that beachsim did not write).
    inputs : iterable of paths
        Files the scene reads (a forcing record, an initial population): refused
        as the target or any of its files, ``overwrite`` or not.
    is_output : callable, optional
        ``is_output(path) -> bool``: the existing file is an output of this
        kind, which the run may replace (default: any beachsim output).
    kind : str
        What ``is_output`` accepts, for the error message.

    Raises
    ------
    OutputPathError
    """
    if not os.fspath(target):
        raise OutputPathError("--out '': the output path is empty; give a file name such as 'run.nc'")
    paths = OutputPaths(Path(target))
    t = paths.target
    _check_one(paths.lock, "the lock file")
    _check_unlocked(paths)  # first: a run in progress explains every file beside the target
    _check_one(t, "--out")
    for p, what, _ in paths.companions():
        _check_one(p, what)
    named = [("the scene file itself", scene_path)] if scene_path is not None else []
    named += [("an input file of the scene", p) for p in inputs]
    for what, q in named:
        for p in (t, *(c for c, _, _ in paths.companions())):
            if _same_file(p, q):
                which = f"--out {str(t)!r}" if p == t else f"--out {str(t)!r}: its file {str(p)!r}"
                raise OutputPathError(f"{which} is {what} ({str(q)!r}); beachsim never writes over what a run "
                                      "reads: give another output file")
    if t.exists() and not overwrite and not (is_output or _is_beachsim_output)(t):
        raise OutputPathError(f"--out {str(t)!r} exists and is not a {kind}; pass --overwrite to "
                              "replace it (only when the run completes)")
    for p, what, ours in paths.companions():
        if p.exists() and not overwrite and not ours(p):
            raise OutputPathError(f"--out {str(t)!r}: {str(p)!r} exists and is not {what} of a beachsim run; a "
                                  "run would replace it: move it away, or pass --overwrite")
    if t.parent != Path("") and t.parent.exists() and not t.parent.is_dir():
        raise OutputPathError(f"--out {str(t)!r}: {str(t.parent)!r} is not a directory")
    return paths


def _busy(paths: OutputPaths, holder: str) -> OutputPathError:
    who = f" (process {holder})" if holder.isdigit() else ""
    return OutputPathError(f"--out {str(paths.target)!r} is being written by another beachsim run{who}, which "
                           f"holds {str(paths.lock)!r}; wait for it to end or give another output file")


def _check_unlocked(paths: OutputPaths) -> None:
    """OutputPathError if another run holds the lock of ``paths`` (a probe: the lock is not kept)."""
    try:
        fd = os.open(paths.lock, os.O_RDONLY | os.O_NOFOLLOW | os.O_CLOEXEC | os.O_NONBLOCK)
    except OSError:
        return  # no lock file (or not one we may open: taking the lock will say so)
    try:
        if (os.path.abspath(paths.lock), threading.get_ident()) in _HELD:
            return
        try:
            fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
        except OSError as e:
            if e.errno in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
                raise _busy(paths, os.pread(fd, 32, 0).decode(errors="replace").strip()) from None
    finally:
        os.close(fd)


def _same_file(a: Path, b) -> bool:
    b = Path(b)
    if Path(os.path.abspath(a)) == Path(os.path.abspath(b)):
        return True
    try:
        return os.path.samefile(a, b)
    except OSError:  # one of them does not exist
        return False


#: locks held: (lock path, thread) -> [file descriptor, depth]; a resume that runs the scene again from
#: t = 0 takes the lock its thread already holds, a run in another thread is refused like another process's
_HELD: dict[tuple, list] = {}


@contextlib.contextmanager
def lock_target(paths: OutputPaths):
    """Hold the exclusive lock of ``paths`` (module docstring) for a ``with`` block.

    Raises
    ------
    OutputPathError
        Another process holds it (naming the lock file and, when it wrote
        it, that process's id), or the lock file cannot be made.
    """
    path = os.path.abspath(paths.lock)
    key = (path, threading.get_ident())
    if key in _HELD:
        _HELD[key][1] += 1
        try:
            yield
        finally:
            _HELD[key][1] -= 1
        return
    paths.lock.parent.mkdir(parents=True, exist_ok=True)
    while True:
        try:
            fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW | os.O_CLOEXEC, 0o644)
        except OSError as e:
            raise OutputPathError(f"--out {str(paths.target)!r}: cannot make its lock file {str(paths.lock)!r}: "
                                  f"{e.strerror or e}") from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as e:
            try:
                holder = os.pread(fd, 32, 0).decode(errors="replace").strip()
            except OSError:
                holder = ""
            os.close(fd)
            if e.errno in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
                raise _busy(paths, holder) from None
            raise OutputPathError(f"--out {str(paths.target)!r}: cannot lock {str(paths.lock)!r}: "
                                  f"{e.strerror or e}") from None
        # the holder before us may have removed the file between our open and our lock: then we hold a lock
        # on a file no other run can see, and must take the one at the path instead
        try:
            same = os.path.samestat(os.fstat(fd), os.stat(path, follow_symlinks=False))
        except FileNotFoundError:
            same = False
        if same:
            break
        os.close(fd)
    try:
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
    except OSError:
        pass  # the pid is a courtesy for the message of a second run; the lock is what counts
    _HELD[key] = [fd, 1]
    try:
        yield
    finally:
        del _HELD[key]
        with contextlib.suppress(OSError):
            os.unlink(path)  # while still locked: a run waiting on this file sees it gone and retries
        os.close(fd)


def replace_target(paths: OutputPaths) -> None:
    """Rename the finished partial file over the target (atomic on one filesystem)."""
    _check_one(paths.target, "--out")  # not swapped for a link or a device while the run went
    os.replace(paths.partial, paths.target)
