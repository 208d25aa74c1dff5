"""Output that cannot be written (issue 26, finding 13): a read-only folder exits 2 before the run; a full disk
or a file-size limit is one line naming the file and the reason (it was Python's or HDF5's bare message)."""
from __future__ import annotations

import os
import resource
import signal
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def test_a_read_only_output_folder_exits_2_before_the_run(tiny_scene, tmp_path, cli_run, monkeypatch):
    ro = tmp_path / "ro"
    ro.mkdir()
    if os.geteuid() == 0:  # root writes anywhere its permissions say no: deny the folder the way access() would
        from beachsim.cli import commands

        real = os.access
        monkeypatch.setattr(commands.os, "access", lambda p, m: False if Path(p) == ro else real(p, m))
    else:
        ro.chmod(0o555)
    code, _, err = cli_run("run", tiny_scene(), "--out", ro / "sub" / "x.nc", "--quiet")
    lines = err.strip().splitlines()
    assert code == 2 and len(lines) == 1 and "is not writable" in lines[0] and str(ro) in lines[0]
    assert not list(ro.iterdir())


def _limit_file_size(size):
    def apply():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # a write beyond the limit fails with EFBIG
        resource.setrlimit(resource.RLIMIT_FSIZE, (size, size))
    return apply


@pytest.mark.parametrize("limit", [20_000, 200_000])
def test_a_write_beyond_the_file_size_limit_is_one_line_naming_the_file(tiny_scene, tmp_path, limit):
    """A real failing write: RLIMIT_FSIZE (what a full disk does to the writes, without filling a disk)."""
    scene = tiny_scene(initial={"count": 20000}, output={"snapshot_times": [0.0, 0.1, 0.2, 0.3]})
    out = tmp_path / "x.nc"
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    r = subprocess.run([sys.executable, "-m", "beachsim", "run", str(scene), "--out", str(out), "--quiet"],
                       preexec_fn=_limit_file_size(limit), capture_output=True, text=True, timeout=300, env=env,
                       cwd=tmp_path)
    lines = [ln for ln in r.stderr.strip().splitlines() if not ln.startswith("beachsim: warning:")]
    assert r.returncode == 1 and len(lines) == 1, r.stderr
    # HDF5 says "NetCDF: HDF error" for the netCDF file, the OS "File too large" for the journal
    assert f"cannot write {tmp_path}" in lines[0] and ("HDF error" in lines[0] or "File too large" in lines[0])
