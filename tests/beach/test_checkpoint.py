"""Checkpoints and resume: a continued run equals an uninterrupted one, bit for bit (issue 11)."""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from beachsim.beach import Beach, ResumeError, resume
from beachsim.beach.engine import checkpoint as ck_mod
from beachsim.beach.engine.output_files import OutputPaths
from beachsim.beach.engine.state import PebbleState
from testkit import FRICTION10, TINY_BEACH, assert_same_data, scene, sigkill, stop_after

ROOT = Path(__file__).resolve().parents[2]


def _scene(procs=("transport", "abrasion", "friction", "supply", "export"), **over):
    """The tiny beach (``testkit.TINY_BEACH``) with supply, 300 pebbles and 37 steps (not a whole number of
    output intervals), friction10 when ``procs`` has friction."""
    cfg = scene(TINY_BEACH, title="ckpt", seed=11, processes=list(procs), initial={"count": 300},
                supply={"rate": 400.0}, time={"t_end": 0.37}, output={"snapshot_times": [0.0, 0.1, 0.2, 0.3]})
    if "friction" in procs:
        cfg = scene(cfg, friction=FRICTION10)
    return scene(cfg, **over)


@pytest.mark.parametrize("procs, over, stop_at", [
    (("transport", "abrasion", "friction", "supply", "export"), {}, 17),
    (("transport", "abrasion", "friction", "supply", "export"), {}, 5),  # at an output time
    (("transport", "supply"), {"time": {"splitting": "lie"}}, 12),  # no abrasion: compaction at outputs
    (("transport", "abrasion"), {"seed": 5, "output": {"snapshot_times": []}}, 30),
])
def test_stopped_run_resumes_to_the_same_data(tmp_path, procs, over, stop_at):
    cfg = _scene(procs, **over)
    ref = Beach(cfg).run(tmp_path / "ref.nc")
    out = tmp_path / "run.nc"
    part = Beach(cfg).run(out, stop=stop_after(stop_at), checkpoint_seconds=None)
    assert part.attrs["run_status"] == "interrupted" and not out.exists()
    assert OutputPaths(out).checkpoint.is_file()  # written when stopped, whatever the interval
    ds = resume(out)
    assert ds.attrs["run_status"] == "completed" and out.is_file() and not OutputPaths(out).partial.exists()
    assert_same_data(ref, ds)
    assert ds.attrs["abrasion_pairs" if "abrasion" in procs else "initial_count"] == \
        ref.attrs["abrasion_pairs" if "abrasion" in procs else "initial_count"]


def test_resume_twice_and_from_periodic_checkpoints(tmp_path):
    cfg = _scene()
    ref = Beach(cfg).run()
    out = tmp_path / "run.nc"
    Beach(cfg).run(out, stop=stop_after(8), checkpoint_outputs=1)
    b = Beach(cfg)
    b.resume(out, stop=stop_after(9), checkpoint_outputs=1)
    assert b.checkpoints.written >= 1
    assert_same_data(ref, resume(out))


def test_completed_run_extends_with_a_later_t_end(tmp_path):
    cfg = _scene()
    longer = _scene(time={"t_end": 0.6})
    ref = Beach(longer).run()
    out = tmp_path / "run.nc"
    Beach(cfg).run(out, checkpoint_outputs=2)  # 0.37 is not a whole number of output intervals
    ext = resume(out, t_end=0.6)
    assert_same_data(ref, ext)
    assert json.loads(ext.attrs["config_json"])["time"]["t_end"] == 0.6
    again = resume(out, t_end=0.6)  # nothing left to do
    assert_same_data(ref, again)


def test_short_run_without_checkpoint_extends_by_running_again(tmp_path):
    out = tmp_path / "run.nc"
    Beach(_scene()).run(out, checkpoint_seconds=None)
    assert not OutputPaths(out).checkpoint.exists()
    assert_same_data(Beach(_scene(time={"t_end": 0.5})).run(), resume(out, t_end=0.5))


def test_resume_refuses_another_scene_code_or_an_earlier_end(tmp_path, monkeypatch):
    cfg = _scene()
    out = tmp_path / "run.nc"
    Beach(cfg).run(out, stop=stop_after(12))
    with pytest.raises(ResumeError, match=r"abrasion.rate: the scene differs .*--force"):
        Beach(_scene(abrasion={"rate": 2.0})).resume(out)
    with pytest.raises(ResumeError, match="after time.t_end"):
        resume(out, t_end=0.05)
    monkeypatch.setattr(ck_mod, "code_digest", lambda: "0123456789abcdef")
    with pytest.raises(ResumeError, match="other code may not continue"):
        resume(out)
    ds = resume(out, force=True)
    assert ds.attrs["run_status"] == "completed"


def test_resume_with_nothing_to_resume(tmp_path):
    with pytest.raises(ResumeError, match="nothing to resume"):
        resume(tmp_path / "none.nc")


def test_every_state_array_and_user_stream_is_saved(tmp_path):
    """A new per-pebble array or a user process's stream is covered without changing the checkpoint code."""
    from beachsim.beach.engine.process import Context, make_rngs
    from beachsim.beach.engine.variables import Registry, Stream, Variable

    reg = Registry(columns={"age": Variable("age", "pebble", "1", "a declared column", dtype="i2")},
                   cells={"mud": Variable("mud", "cell", "mm3", "a declared cell variable")})
    streams = [Stream("transport", key=3, parallel=True)]
    st = PebbleState(3, 32, registry=reg)
    st.append(np.ones(4), np.ones(4), np.ones(4) * 2, np.ones(4) * 3, 0.0, np.zeros(4, dtype=np.int32))
    st.lithology = np.arange(32, dtype=np.int16)  # an array a later issue adds
    st.columns["age"][:4] = [5, 6, 7, 8]
    st.cells["mud"][:] = [0.5, 1.5, 2.5]
    ctx = Context(length=1.0, n_cells=3, dx=1 / 3, rngs=make_rngs(1, streams), names=(), seed=1)
    ctx.rng("wind").random(3)

    class Drv:
        state, processes, steps_done, n_steps, next_snap = st, {}, 7, 10, 0

        class writer:
            n_time, n_snap, n_obs = 2, 0, 0

    arrays, meta = ck_mod.capture(Drv, ctx, {"config_json": "{}", "attrs": {}})
    p = tmp_path / "c.checkpoint.npz"
    ck_mod.save(p, arrays, meta)
    back = ck_mod.Checkpoint(p)
    st2 = PebbleState(3, 16, registry=reg)
    st2.lithology = np.zeros(16, dtype=np.int16)  # as the state's constructor would make it
    ctx2 = Context(length=1.0, n_cells=3, dx=1 / 3, rngs=make_rngs(99, streams), names=(), seed=99)
    back.restore(st2, ctx2, {})
    assert np.array_equal(st2.lithology, st.lithology) and st2.lithology.dtype == np.int16
    assert np.array_equal(st2.columns["age"], st.columns["age"]) and st2.columns["age"].dtype == np.int16
    assert np.array_equal(st2.cells["mud"], st.cells["mud"])
    assert st2.n == 4 and np.array_equal(st2.F, st.F) and st2.totals == st.totals
    assert ctx2.rng("wind").random() == ctx.rng("wind").random()
    for a, b in zip(ctx2.rngs["transport"], ctx.rngs["transport"]):
        assert a.random() == b.random()
    st.extra = [1, 2]  # state the checkpoint cannot hold is an error, not silently dropped
    with pytest.raises(TypeError, match="PebbleState.extra"):
        ck_mod.capture(Drv, ctx, {})


def test_checkpoint_write_is_atomic(tmp_path, monkeypatch):
    p = tmp_path / "c.checkpoint.npz"
    ck_mod.save(p, {"a": np.arange(3)}, {"format": ck_mod.FORMAT})
    before = p.read_bytes()

    def broken(*a, **k):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(np, "savez", broken)
    with pytest.raises(OSError):
        ck_mod.save(p, {"a": np.arange(5)}, {"format": ck_mod.FORMAT})
    assert p.read_bytes() == before and not (tmp_path / "c.checkpoint.npz.tmp").exists()


_CHILD = """
import sys
from beachsim.beach import Beach
from beachsim.beach.engine.checkpoint import Checkpointer
cfg = {cfg!r}
real = Checkpointer.write
def write(self, driver, status):
    real(self, driver, status)
    if self.written == 3:
        print("checkpointed", flush=True)
Checkpointer.write = write
Beach(cfg).run(sys.argv[1], checkpoint_outputs=1, checkpoint_seconds=None,
               hooks=[type("Slow", (), {{"after_step": lambda self, d, k, t: __import__("time").sleep(0.05)}})()])
"""


@pytest.mark.slow  # a child interpreter killed mid-run
def test_sigkill_then_resume_gives_the_same_data(tmp_path):
    cfg = _scene(time={"t_end": 0.6})
    out = tmp_path / "killed.nc"
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    proc = subprocess.Popen([sys.executable, "-c", _CHILD.format(cfg=cfg), str(out)], stdout=subprocess.PIPE,
                            env=env, text=True)

    def ready():
        assert proc.stdout.readline().strip() == "checkpointed"
        time.sleep(0.12)  # a couple of steps past the checkpoint
        return True

    assert sigkill(proc, ready) == -signal.SIGKILL and not out.exists()
    with xr.open_dataset(OutputPaths(out).partial) as part:
        assert part.attrs["run_status"] == "running"
    ds = resume(out)
    assert_same_data(Beach(cfg).run(), ds)


def test_damaged_records_are_detected_and_the_run_starts_again(tmp_path):
    import netCDF4

    cfg = _scene()
    ref = Beach(cfg).run()
    out = tmp_path / "run.nc"
    paths = OutputPaths(out)
    Beach(cfg).run(out, stop=stop_after(17))
    with netCDF4.Dataset(paths.partial, "a") as nc:  # what a kill mid-write can leave in an HDF5 file
        nc.variables["pebble_id"][3] = -7
    b = Beach(cfg)
    ds = b.resume(out)  # the records come from the journal, which a kill cannot damage
    assert b.resumed_from == 17 and not paths.journal.exists()
    assert_same_data(ref, ds)

    Beach(cfg).run(out, stop=stop_after(17))
    raw = bytearray(paths.journal.read_bytes())
    raw[len(raw) // 2] ^= 0xFF  # a damaged journal too: detected by the digests, the run starts again
    paths.journal.write_bytes(bytes(raw))
    b = Beach(cfg)
    with pytest.warns(RuntimeWarning, match="running the scene again from t = 0"):
        ds = b.resume(out)
    assert b.resumed_from == 0
    assert_same_data(ref, ds)


def test_clean_resume_starts_at_the_checkpoint(tmp_path):
    cfg = _scene()
    out = tmp_path / "run.nc"
    Beach(cfg).run(out, stop=stop_after(17))
    b = Beach(cfg)
    b.resume(out)
    assert b.resumed_from == 17


def test_forced_resume_uses_the_new_coefficients_and_keeps_the_counters(tmp_path):
    cfg = _scene()
    out = tmp_path / "run.nc"
    Beach(cfg).run(out, stop=stop_after(17))
    other = _scene(friction={"law": "friction10", "fixed_point": [0.45, 0.75]})
    b = Beach(other)
    ds = b.resume(out, force=True)
    fresh = Beach(other)
    fresh.run(tmp_path / "fresh.nc", stop=lambda: True)
    got, want = b._driver.processes["abrasion"], fresh._driver.processes["abrasion"]
    assert got.inputs["friction"] == want.inputs["friction"] and want.inputs["friction"][1:] != (0.0, 0.0)
    assert ds.attrs["abrasion_pairs"] > Beach(cfg).run(tmp_path / "short.nc", stop=stop_after(17)).attrs[
        "abrasion_pairs"]


@pytest.mark.parametrize("extra", ["lithology", "sand", "forcing"])
def test_issue16_processes_resume_to_the_same_data(tmp_path, extra):
    """Lithologies (drawn once, never again on resume), the sand field and a forcing record's clock
    survive a checkpoint: the resumed run equals the uninterrupted one bit for bit."""
    procs = ("transport", "abrasion", "friction", "supply", "export", extra)
    over = {}
    if extra == "lithology":
        # erodibilities 1 and 3: the flint/sandstone contrast of the shipped lithology_mix scene
        over["lithology"] = {"names": ["flint", "sandstone"], "erodibility": [1.0, 3.0], "density": [2600.0, 2400.0],
                             "initial_fractions": [0.7, 0.3], "supply_fractions": [0.7, 0.3]}
    elif extra == "sand":
        over["sand"] = {"diffusivity": 0.5, "drift_speed": 2.0}
    else:
        rec = tmp_path / "waves.csv"  # calm, then a sea state at the reference height, then half of it
        rec.write_text("time,hs\n0,0.0\n0.1,1.0\n0.25,0.5\n1.0,0.5\n")
        over["forcing"] = {"file": str(rec)}
    cfg = _scene(procs, **over)
    ref = Beach(cfg).run(tmp_path / "ref.nc")
    out = tmp_path / "run.nc"
    part = Beach(cfg).run(out, stop=stop_after(17), checkpoint_seconds=None)
    assert part.attrs["run_status"] == "interrupted"
    assert_same_data(ref, resume(out))
