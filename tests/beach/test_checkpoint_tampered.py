"""Checkpoints are validated completely before use (issue 26, finding 6).

A crafted, damaged or foreign ``.checkpoint.npz`` must never crash the process (the kernels do not
check bounds), never resume another run, and always give a one-line :class:`ResumeError` (exit 2 on
the command line) naming the checkpoint and what can be done.
"""
from __future__ import annotations

import json

import numpy as np
import pytest

from beachsim.beach import Beach, ResumeError, resume
from beachsim.beach.engine import checkpoint as ck_mod
from beachsim.beach.engine.output_files import OutputPaths
from testkit import DROP, TINY_BEACH, assert_same_data, scene, stop_after

CFG = scene(TINY_BEACH, title="tampered", seed=6, processes=["transport", "abrasion", "supply"],
            supply={"rate": 300.0}, domain={"length": 6.0, "n_cells": 3}, initial={"count": 150},
            time={"t_end": 0.2}, output={"length_bins": 4, "shape_bins": 4, "snapshot_times": DROP})


@pytest.fixture
def stopped(tmp_path):
    """A run of CFG stopped after 7 steps: its target path, and its checkpoint's arrays and metadata."""
    out = tmp_path / "run.nc"
    Beach(CFG).run(out, stop=stop_after(7), checkpoint_seconds=None)
    ck = ck_mod.Checkpoint(OutputPaths(out).checkpoint)
    return out, dict(ck.arrays), ck.meta


def _edit_arrays(arrays, **new):
    out = dict(arrays)
    out.update(new)
    return out


def _tamper(out, arrays, meta):
    ck_mod.save(OutputPaths(out).checkpoint, arrays, meta)


def _meta(meta, path, value):
    m = json.loads(json.dumps(meta))
    d = m
    for k in path[:-1]:
        d = d[k]
    d[path[-1]] = value
    return m


TAMPERED = {
    "count larger than the arrays": lambda a, m: (a, _meta(m, ["state_numbers", "n"], 10**6)),
    "short state array": lambda a, m: (_edit_arrays(a, **{"state.slot": a["state.slot"][:10]}), m),
    "cell index out of range": lambda a, m: (_edit_arrays(a, **{"state.cell": a["state.cell"] + 1000}), m),
    "slot out of range": lambda a, m: (_edit_arrays(a, **{"state.slot": -a["state.slot"] - 5}), m),
    "short abrasion array": lambda a, m: (_edit_arrays(a, **{"process.abrasion.start": a["process.abrasion.start"][:3]}), m),
    "wrong dtype": lambda a, m: (_edit_arrays(a, **{"state.status": a["state.status"].astype(np.int64)}), m),
    "NaN size": lambda a, m: (_edit_arrays(a, **{"state.F": np.where(np.arange(a["state.F"].shape[1]) == 0,
                                                                         np.nan, a["state.F"])}), m),
    "negative step": lambda a, m: (a, _meta(m, ["step"], -5)),
    "step past the end": lambda a, m: (a, _meta(m, ["step"], 10**9)),
    "step as text": lambda a, m: (a, _meta(m, ["step"], "7")),
    "records that do not fit the step": lambda a, m: (a, _meta(m, ["writer", "n_time"], 1)),
    "missing random stream": lambda a, m: (a, _meta(m, ["rngs"], {})),
    "bad random state": lambda a, m: (a, _meta(m, ["rngs", "initial"], {"bit_generator": "MT19937"})),
    "unknown process": lambda a, m: (a, _meta(m, ["processes", "wind"], {"numbers": {}})),
    "process number of the wrong kind": lambda a, m: (a, _meta(m, ["processes", "abrasion", "numbers"],
                                                               {"pairs": "many"})),
    "metadata not a table": lambda a, m: (a, []),
}


@pytest.mark.parametrize("how", sorted(TAMPERED))
def test_a_crafted_checkpoint_is_refused_naming_it(stopped, how):
    out, arrays, meta = stopped
    _tamper(out, *TAMPERED[how](arrays, meta))
    with pytest.raises(ResumeError) as e:
        resume(out)
    msg = str(e.value)
    assert "run.checkpoint.npz" in msg and "\n" not in msg
    if how != "metadata not a table" and "step" not in how:
        assert "delete it and resume again" in msg


@pytest.mark.parametrize("damage", ["truncate", "bitflip", "empty", "text"])
def test_a_damaged_checkpoint_is_refused_and_resuming_without_it_works(stopped, damage):
    out, _, _ = stopped
    p = OutputPaths(out).checkpoint
    raw = bytearray(p.read_bytes())
    if damage == "truncate":
        raw = raw[: len(raw) // 2]
    elif damage == "bitflip":
        raw[len(raw) // 2] ^= 0x10
    elif damage == "empty":
        raw = bytearray()
    else:
        raw = bytearray(b"not a checkpoint\n")
    p.write_bytes(bytes(raw))
    with pytest.raises(ResumeError, match="run.checkpoint.npz: .*delete it and resume again"):
        resume(out)
    p.unlink()  # what the message says to do
    assert_same_data(Beach(CFG).run(), resume(out), bounds_as_coords=True)


def test_another_runs_checkpoint_beside_the_output_is_refused(tmp_path, stopped):
    out, _, _ = stopped
    other = tmp_path / "other" / "run.nc"
    other.parent.mkdir()
    Beach(scene(CFG, seed=7)).run(other, stop=stop_after(4), checkpoint_seconds=None)
    OutputPaths(out).checkpoint.write_bytes(OutputPaths(other).checkpoint.read_bytes())
    with pytest.raises(ResumeError, match="run.checkpoint.npz: it was written by run [0-9a-f]+, .* by run "):
        resume(out)
    # the same scene's checkpoint from another run is another run's too
    Beach(CFG).run(other, stop=stop_after(4), checkpoint_seconds=None)
    OutputPaths(out).checkpoint.write_bytes(OutputPaths(other).checkpoint.read_bytes())
    with pytest.raises(ResumeError, match="it was written by run"):
        resume(out)


def test_an_untampered_checkpoint_resumes(stopped):
    out, arrays, meta = stopped
    _tamper(out, arrays, meta)  # written again unchanged: still accepted
    assert_same_data(Beach(CFG).run(), resume(out), bounds_as_coords=True)
