"""Output that never destroys a good file (issue 11): partial file, rename on completion, refused targets."""
from __future__ import annotations

import errno
import os

import numpy as np
import pytest
import xarray as xr

from beachsim.beach import Beach, OutputPathError
from beachsim.beach.engine import writer as writer_mod
from beachsim.beach.engine.output_files import OutputPaths, check_target
from beachsim.beach.processes.abrasion import StepTooLargeError
from testkit import DROP, TINY_BEACH, scene


def _scene(**over):
    """The tiny beach (``testkit.TINY_BEACH``) on three cells of 2 m, 150 pebbles, 20 steps, no snapshots."""
    cfg = scene(TINY_BEACH, title="safety", seed=4, domain={"length": 6.0, "n_cells": 3},
                initial={"count": 150, "length": 50.0}, time={"t_end": 0.2},
                output={"length_bins": 4, "shape_bins": 4, "snapshot_times": DROP})
    return scene(cfg, **over)


@pytest.fixture
def good(tmp_path):
    """A completed run's file and a copy of its bytes."""
    out = tmp_path / "run.nc"
    Beach(_scene()).run(out)
    return out, out.read_bytes()


def test_completed_run_renames_the_partial_file(tmp_path):
    out = tmp_path / "a.nc"
    ds = Beach(_scene()).run(out)
    assert out.is_file() and not OutputPaths(out).partial.exists()
    assert ds.attrs["run_status"] == "completed"


def test_existing_output_survives_a_failed_run(good):
    out, before = good
    # one sub-step per pair cannot hold the relative change of a long step: the run fails at step 1
    bad = _scene(abrasion={"rate": 50.0, "max_substeps": 1}, time={"dt": 0.05})
    with pytest.raises(StepTooLargeError):
        Beach(bad).run(out)
    assert out.read_bytes() == before
    part = OutputPaths(out).partial
    with xr.open_dataset(part) as ds:
        assert ds.attrs["run_status"].startswith("failed: abrasion at t")


def test_existing_output_survives_an_interrupted_run(good):
    out, before = good
    ds = Beach(_scene()).run(out, stop=lambda: True)
    assert ds.attrs["run_status"] == "interrupted"
    assert out.read_bytes() == before
    assert OutputPaths(out).partial.is_file()


def test_existing_output_survives_a_full_disk(good, monkeypatch):
    out, before = good
    real = writer_mod.NetCDFWriter.write
    calls = {"n": 0}

    def full(self, t, record):
        calls["n"] += 1
        if calls["n"] == 3:
            raise OSError(errno.ENOSPC, "No space left on device")
        return real(self, t, record)

    monkeypatch.setattr(writer_mod.NetCDFWriter, "write", full)
    with pytest.raises(OSError, match="No space left"):
        Beach(_scene()).run(out)
    assert out.read_bytes() == before


def test_refused_targets_write_nothing(tmp_path, good):
    out, _ = good
    link = tmp_path / "link.nc"
    link.symlink_to(out)
    with pytest.raises(OutputPathError, match="symbolic link"):
        Beach(_scene()).run(link)
    with pytest.raises(OutputPathError, match="is a directory"):
        Beach(_scene()).run(tmp_path)
    if os.path.exists("/dev/null"):
        with pytest.raises(OutputPathError, match="not a regular file"):
            check_target("/dev/null")
    fifo = tmp_path / "pipe.nc"
    os.mkfifo(fifo)
    with pytest.raises(OutputPathError, match="not a regular file"):
        Beach(_scene()).run(fifo)
    scene = tmp_path / "scene.toml"
    scene.write_text("seed = 1\n")
    with pytest.raises(OutputPathError, match="scene file itself"):
        check_target(scene, scene_path=scene)
    with pytest.raises(OutputPathError, match="scene file itself"):  # not yet existing: same path
        check_target(tmp_path / "new.nc", scene_path=tmp_path / "new.nc")
    assert os.readlink(link) == str(out) and scene.read_text() == "seed = 1\n"


def test_a_file_that_is_not_a_beachsim_output_needs_overwrite(tmp_path):
    other = tmp_path / "notes.nc"
    other.write_text("my notes")
    with pytest.raises(OutputPathError, match="not a beachsim output; pass --overwrite"):
        Beach(_scene()).run(other)
    assert other.read_text() == "my notes"
    ds = Beach(_scene()).run(other, overwrite=True)
    assert ds.attrs["run_status"] == "completed"
    assert xr.load_dataset(other).sizes["time"] == ds.sizes["time"]


def test_paths_from_any_of_the_three_names(tmp_path):
    for name in ("b.nc", "b.partial.nc", "b.checkpoint.npz"):
        p = OutputPaths.of(tmp_path / name)
        assert p.target == tmp_path / "b.nc"
        assert p.partial == tmp_path / "b.partial.nc" and p.checkpoint == tmp_path / "b.checkpoint.npz"


def test_large_diffusivity_runs_in_bounded_time(tmp_path):
    # the reflection loop used to run ~ sqrt(2 D dt) / L times per pebble; now O(1)
    ds = Beach(_scene(processes=["transport"], transport={"diffusivity": 1e40})).run()
    x = ds["count"].isel(time=-1).values
    assert x.sum() == 150 and np.all(x >= 0)
