"""One run per target, and a resume that never loses a result (issue 26, findings 2, 3 and 14).

* a second run to a target being written is refused at once and the first is untouched;
* ``resume`` never replaces a completed result with a shorter one, with or without a checkpoint;
* files beside the target named like the run's own, which beachsim did not write, are never deleted;
* an empty ``out`` and an ``out`` that is an input of the scene are refused.
"""
from __future__ import annotations

import os
import subprocess
import sys
import threading
from pathlib import Path

import pytest

from beachsim.beach import Beach, OutputPathError, ResumeError, resume
from beachsim.beach.engine.output_files import OutputPaths, check_target, lock_target
from testkit import DROP, TINY_BEACH, assert_same_data, scene

ROOT = Path(__file__).resolve().parents[2]
CFG = scene(TINY_BEACH, title="exclusive", seed=4, domain={"length": 6.0, "n_cells": 3},
            initial={"count": 150, "length": 50.0}, time={"t_end": 0.2},
            output={"length_bins": 4, "shape_bins": 4, "snapshot_times": DROP})


class _Meanwhile:
    """A hook that, after step ``k``, calls ``action()`` once while the run holds its target."""

    def __init__(self, k, action):
        self.k, self.action, self.result = k, action, None

    def after_step(self, driver, k, t):
        if k == self.k:
            self.result = self.action()


def test_a_second_run_to_the_same_target_is_refused_and_the_first_is_untouched(tmp_path):
    out = tmp_path / "good.nc"
    ref = Beach(CFG).run(out)
    before = out.read_bytes()
    errors = []

    def second():  # another thread: refused like another process (flock is per open file)
        try:
            Beach(CFG).run(out)
        except OutputPathError as e:
            errors.append(str(e))

    def start_second():
        t = threading.Thread(target=second)
        t.start()
        t.join(timeout=60)
        return out.read_bytes() == before and not t.is_alive()

    hook = _Meanwhile(3, start_second)
    ds = Beach(CFG).run(out, hooks=[hook])
    assert hook.result is True  # the good file was untouched while the second run was refused
    assert len(errors) == 1 and "is being written by another beachsim run" in errors[0] and "good.lock" in errors[0]
    assert_same_data(ref, ds)
    assert not OutputPaths(out).lock.exists()  # removed when the run ends
    Beach(CFG).run(out)  # and the target is free again


@pytest.mark.slow
def test_two_concurrent_command_line_runs(tmp_path):
    """The finding as reported: ``beachsim run S --out good.nc`` twice, the second while the first runs."""
    scene_file = tmp_path / "s.toml"
    from testkit import toml_text
    scene_file.write_text(toml_text(scene(CFG, time={"t_end": 0.4})))
    out = tmp_path / "good.nc"
    Beach(scene(CFG, time={"t_end": 0.4})).run(out)
    env = {**os.environ, "PYTHONPATH": str(ROOT)}

    def second():
        return subprocess.run([sys.executable, "-m", "beachsim", "run", str(scene_file), "--out", str(out), "--quiet"],
                              capture_output=True, text=True, env=env, timeout=300)

    hook = _Meanwhile(2, second)
    Beach(scene(CFG, time={"t_end": 0.4})).run(out, hooks=[hook])
    r = hook.result
    assert r.returncode == 2 and "is being written by another beachsim run" in r.stderr, r.stderr
    assert len(r.stderr.strip().splitlines()) == 1
    assert xr_status(out) == "completed"


def xr_status(path):
    import netCDF4
    with netCDF4.Dataset(path) as nc:
        return nc.run_status


def test_a_killed_runs_lock_file_does_not_block_the_next_run(tmp_path):
    out = tmp_path / "a.nc"
    OutputPaths(out).lock.write_text("12345\n")  # left by a run that was killed: nobody holds it
    Beach(CFG).run(out)
    assert out.is_file() and not OutputPaths(out).lock.exists()


def test_lock_is_reentrant_in_one_thread_only(tmp_path):
    paths = OutputPaths(tmp_path / "x.nc")
    with lock_target(paths):
        with lock_target(paths):  # a resume that runs the scene again takes its own lock
            assert paths.lock.is_file()
        assert paths.lock.is_file()
    assert not paths.lock.exists()


@pytest.mark.parametrize("checkpoint", [False, True])
def test_resume_never_replaces_a_completed_result_with_a_shorter_one(tmp_path, checkpoint):
    out = tmp_path / "run.nc"
    Beach(CFG).run(out, checkpoint_outputs=1 if checkpoint else None, checkpoint_seconds=None)
    assert OutputPaths(out).checkpoint.is_file() == checkpoint
    before = out.read_bytes()
    with pytest.raises(ResumeError, match="shorter one: give time.t_end >= 0.2"):
        resume(out, t_end=0.05)
    assert out.read_bytes() == before
    ds = resume(out)  # the same t_end: nothing to do, the result is kept
    assert ds.attrs["run_status"] == "completed" and ds.sizes["time"] == 5 and out.read_bytes() == before


def test_files_named_like_the_runs_own_are_not_deleted(tmp_path):
    out = tmp_path / "x.nc"
    paths = OutputPaths(out)
    for p in (paths.partial, paths.journal, paths.checkpoint):
        p.write_text("a user's notes\n")
        with pytest.raises(OutputPathError, match=f"{p.name}' exists and is not .* of a beachsim run"):
            Beach(CFG).run(out)
        assert p.read_text() == "a user's notes\n" and not out.exists()
        p.unlink()
    Beach(CFG).run(out, checkpoint_outputs=1)  # beachsim's own files are replaced as before
    Beach(CFG).run(out, checkpoint_outputs=1)


def test_empty_out_and_an_input_as_out_are_refused(tmp_path):
    with pytest.raises(OutputPathError, match="the output path is empty"):
        Beach(CFG).run("")
    data, part = tmp_path / "forcing.csv", tmp_path / "y.partial.nc"
    for p in (data, part):
        p.write_text("t,h\n0,1\n")
    with pytest.raises(OutputPathError, match="forcing.csv' is an input file of the scene"):
        check_target(data, inputs=[data], overwrite=True)
    with pytest.raises(OutputPathError, match="its file .*y.partial.nc' is an input file of the scene"):
        check_target(tmp_path / "y.nc", inputs=[part], overwrite=True)
    assert data.read_text() == part.read_text() == "t,h\n0,1\n"


@pytest.mark.parametrize("as_out", ["input", "partial"])
def test_a_run_never_writes_over_a_file_its_scene_reads(tmp_path, as_out):
    """``--out`` equal to ``initial.from_csv`` (or with the input as its partial file), ``--overwrite`` or not."""
    csv = tmp_path / ("field.csv" if as_out == "input" else "field.partial.csv")
    csv.write_text("long_mm,intermediate_mm,short_mm,x_m\n60,40,20,2.5\n30,24,12,4.5\n")
    before = csv.read_bytes()
    cfg = scene(CFG, processes=["transport"], initial={"count": 50, "from_csv": str(csv)})
    out = csv if as_out == "input" else tmp_path / "field.csv"
    with pytest.raises(OutputPathError, match="is an input file of the scene"):
        Beach(cfg).run(out, overwrite=True)
    assert csv.read_bytes() == before and sorted(p.name for p in tmp_path.iterdir()) == [csv.name]
