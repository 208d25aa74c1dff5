"""Ensembles on a LocalCluster of 2 worker processes (issue 14).

The scene is the shipped ``combined`` scene shrunk for speed (fewer pebbles,
cells and steps, see ``SMALL``): every check here is an exact equality of
stored arrays (bit-identical members, identical stores), which holds for any
size. Snapshots are kept on so that dropping them from the store is exercised.
"""
from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from beachsim import ensemble
from beachsim.cli.app import main
from beachsim.ensemble import store as st
from beachsim.ensemble.member import MemberTask, run_member
from beachsim.beach import Beach, open_output
from beachsim.scenes import load_scene

# slow: every test here runs members on worker processes (the shared 2-worker cluster, or its own)
pytestmark = pytest.mark.slow

SMALL = ["initial.count=400", "domain.n_cells=10", "time.t_end=0.2", "time.output_every=5",
         "output.snapshot_times=[0.0, 0.1]"]
SWEEP = {"friction.fixed_point": [[0.5, 0.8], [0.45, 0.85]]}
#: per-member variables that hold wall times and creation dates (never equal between two runs)
TIMING = ("member_wall_seconds", "member_attrs")


@pytest.fixture(scope="module")
def reference(dask_client, tmp_path_factory):
    """The 2-case x 3-member ensemble on the 2-worker cluster, as a store."""
    out = tmp_path_factory.mktemp("ens") / "ref.zarr"
    ensemble.run("combined", members=3, sweep=SWEEP, overrides=SMALL, client=dask_client, out=out)
    return out


def _data(path) -> xr.Dataset:
    with st.open_store(path) as ds:
        return ds.drop_vars(list(TIMING)).load()


def _assert_same(a: xr.Dataset, b: xr.Dataset):
    assert sorted(a.variables) == sorted(b.variables)
    for k in a.variables:
        va, vb = a[k].values, b[k].values
        if va.dtype.kind in "fiu":
            assert np.array_equal(va, vb, equal_nan=True), k
        else:
            assert va.astype(object).tolist() == vb.astype(object).tolist(), k


def test_store_complete_with_seed_coordinate(reference):
    ds = _data(reference)
    assert dict(ds.sizes)["case"] == 2 and dict(ds.sizes)["member"] == 3
    assert (ds.member_status.values == st.COMPLETED).all()
    seeds = ensemble.member_seeds(1, 3)  # combined.toml: seed = 1
    assert ds.member_seed.values.tolist() == seeds.tolist()
    assert ds.attrs["members_failed"] == 0 and ds.attrs["ensemble_status"] == "completed"
    assert "obs" not in ds.dims and "snapshot" not in ds.dims
    assert not np.isnan(ds.mean_length.values[:, :, 0]).all()


def test_member_equals_single_run(reference, tmp_path):
    ds = _data(reference)
    for case, member in ((1, 2), (0, 0)):
        seed = int(ds.member_seed.values[member])
        ov = str(ds.case_overrides.values[case])
        one = tmp_path / f"one_{case}_{member}.nc"
        args = ["run", "combined", "--seed", str(seed), "--out", str(one), "--quiet"]
        for o in SMALL + [ov]:
            args += ["--set", o]
        assert main(args) == 0
        single = open_output(one, load=True)
        m = ds.isel(case=case, member=member)
        stored = [k for k in single.data_vars if "obs" not in single[k].dims and "snapshot" not in single[k].dims]
        assert stored and all(k in m for k in stored)
        for k in stored:
            assert np.array_equal(single[k].values, m[k].values, equal_nan=True), k
        for k in ("time", "x", "length_bin"):
            assert np.array_equal(single[k].values, m[k].values), k


def test_same_store_with_one_and_two_workers(reference, tmp_path):
    out = tmp_path / "one_worker.zarr"
    ensemble.run("combined", members=3, sweep=SWEEP, overrides=SMALL, workers=1, out=out)
    _assert_same(_data(reference), _data(out))


def _kill_once_hook(marker: str):
    class KillOnce:
        """Kills its worker process in the first step of the first member it sees (marker file absent)."""

        def before_step(self, driver, k, t):
            if k == 1 and not os.path.exists(marker):
                Path(marker).write_text("killed")
                os._exit(1)

    return KillOnce()


def test_worker_killed_during_a_member(dask_client, reference, tmp_path):
    marker = tmp_path / "killed"
    out = tmp_path / "killed.zarr"
    ensemble.run("combined", members=3, sweep=SWEEP, overrides=SMALL, client=dask_client, out=out,
                 hooks=[_kill_once_hook(str(marker))])
    assert marker.exists()  # a worker did die
    _assert_same(_data(reference), _data(out))


def _record_hook(folder: str):
    class Record:
        """Leaves a file per member run (named by its seed and fixed point), to count what ran."""

        def before_step(self, driver, k, t):
            if k == 1:
                fp = driver.cfg["friction"]["fixed_point"]
                Path(folder, f"{driver.cfg['seed']}_{fp[0]}").write_text("ran")

    return Record()


def test_resume_runs_only_missing_members(dask_client, reference, tmp_path):
    out = tmp_path / "resumed.zarr"
    plan = ensemble.plan_ensemble("combined", members=3, sweep=SWEEP, overrides=SMALL)
    st.create(out, plan)
    times = st.output_times(plan.configs[0])
    finished = [(0, 1), (1, 0), (1, 2)]  # an interrupted ensemble: these were written, the rest not
    for case, member in finished:
        task = MemberTask(case, member, plan.member_config(case, member), plan.source)
        assert run_member(task, store=str(out), times=times).ok
    ran = tmp_path / "ran"
    ran.mkdir()
    seen = []
    ensemble.run("combined", members=3, sweep=SWEEP, overrides=SMALL, client=dask_client, out=out,
                 hooks=[_record_hook(str(ran))], progress=lambda d, n: seen.append((d, n)))
    missing = {(c, m) for c in range(2) for m in range(3)} - set(finished)
    expect = {f"{plan.seeds[m]}_{plan.cases[c].values['friction.fixed_point'][0]}" for c, m in missing}
    assert {p.name for p in ran.iterdir()} == expect
    assert seen[0] == (3, 6) and seen[-1] == (6, 6)
    _assert_same(_data(reference), _data(out))


def test_resume_refuses_another_ensemble(dask_client, reference, tmp_path):
    with pytest.raises(ensemble.StoreMismatch, match="different ensemble"):
        ensemble.run("combined", members=2, sweep=SWEEP, overrides=SMALL, client=dask_client, out=reference)


def test_failed_member_is_recorded_and_others_continue(dask_client, tmp_path, monkeypatch, capsys):
    """A too-large step (one sub-step allowed) fails every member of that case, with the model's message."""
    monkeypatch.setenv("DASK_SCHEDULER_ADDRESS", dask_client.scheduler.address)
    out = tmp_path / "fail.nc"
    args = ["ensemble", "combined", "--members", "2", "--sweep", "abrasion.max_substeps=1000,1", "--out", str(out),
            "--quiet"]
    for o in SMALL:
        args += ["--set", o]
    code = main(args)
    assert code == 100 + 2
    assert "2 failed" in capsys.readouterr().out
    ds = open_output(out, load=True)  # the CF file read back as the store (swept key names included)
    assert not Path(str(out) + ".part.zarr").exists()
    assert ds.member_status.values.tolist() == [[st.COMPLETED] * 2, [st.FAILED] * 2]
    assert all(str(m).startswith("StepTooLargeError: abrasion at t = 0.0") for m in ds.member_message.values[1])
    assert np.isnan(ds.mean_length.values[1]).all() and not np.isnan(ds.mean_length.values[0, :, 0]).all()
    assert ds["abrasion.max_substeps"].values.tolist() == [1000, 1]


def test_evaluate_members_in_memory(dask_client):
    res = ensemble.evaluate("combined", [(SMALL, 5), (SMALL + ["abrasion.max_substeps=1"], 5), (SMALL, 5)],
                            client=dask_client, reduce=lambda ds: float(ds.mean_length.isel(time=-1).mean()))
    assert [r.status for r in res] == ["completed", "failed", "completed"]
    assert res[0].value == res[2].value and np.isfinite(res[0].value)
    assert "max_substeps" in res[1].message


def test_evaluate_reduce_reads_the_final_pebbles(dask_client):
    """``final_pebbles=True``: the worker's reduce gets the member's final pebbles, the same bit for bit as a
    single run's ``Beach.pebbles()`` (what calibration's pebble samples compare with)."""
    res = ensemble.evaluate("combined", [(SMALL, 5), (SMALL, 6)], client=dask_client, final_pebbles=True,
                            reduce=lambda ds, p: (p["x"], p["u3"], int(ds["count"].isel(time=-1).sum())))
    assert [r.status for r in res] == ["completed", "completed"]
    for r, seed in zip(res, (5, 6)):
        b = Beach(load_scene("combined", SMALL, seed=seed).config)
        b.run()
        one = b.pebbles()
        x, u3, count = r.value
        assert np.array_equal(x, one["x"]) and np.array_equal(u3, one["u3"]) and count == x.size
    assert not np.array_equal(res[0].value[1], res[1].value[1])  # two seeds, two beaches
    with pytest.raises(ValueError, match="final_pebbles=True: give the reduce"):
        ensemble.evaluate("combined", [(SMALL, 5)], client=dask_client, final_pebbles=True)
    with pytest.raises(ValueError, match="members\\[0\\]: the overrides must be a list"):
        ensemble.evaluate("combined", [("initial.count=400", 5)], client=dask_client)


def test_evaluate_grouped_members_give_the_same_results(dask_client):
    """``members_per_task`` (several members in one dask task, what calibration uses) changes where members
    run, not their results: the same values bit for bit, in the members' order, a failed member failed alone,
    progress counted per member."""
    members = [(SMALL, 5), (SMALL + ["abrasion.max_substeps=1"], 5), (SMALL, 6), (SMALL, 7), (SMALL, 8)]
    one = ensemble.evaluate("combined", members, client=dask_client, reduce=_last_mean)
    for per_task in (2, "auto"):
        seen = []
        got = ensemble.evaluate("combined", members, client=dask_client, reduce=_last_mean, members_per_task=per_task,
                                progress=lambda d, t: seen.append((d, t)))
        assert [r.status for r in got] == ["completed", "failed", "completed", "completed", "completed"]
        assert [(r.member, r.seed) for r in got] == [(r.member, r.seed) for r in one]
        for a, b in zip(got, one):
            assert np.array_equal(a.value, b.value, equal_nan=True) if a.ok else a.message == b.message
        assert seen[0] == (0, 5) and seen[-1] == (5, 5) and len(seen) == 6
    for bad in (0, -1, 1.5, True, "three"):
        with pytest.raises(ValueError, match="members_per_task: .* is not allowed; allowed: an integer >= 1 or 'auto'"):
            ensemble.evaluate("combined", [(SMALL, 5)], client=dask_client, members_per_task=bad)


def _last_mean(ds):
    return ds.mean_length.isel(time=-1).values


def test_evaluate_resumes_from_its_directory(dask_client, tmp_path):
    """``resume=``: finished members are kept and not run again (progress starts at their count); a failed
    member, another seed or another reduction runs; kept results are the same bit for bit."""
    members = [(SMALL, 5), (SMALL + ["abrasion.max_substeps=1"], 5), (SMALL, 6)]
    seen = []
    first = ensemble.evaluate("combined", members, client=dask_client, reduce=_last_mean, resume=tmp_path / "kept",
                              progress=lambda d, t: seen.append((d, t)))
    assert [r.status for r in first] == ["completed", "failed", "completed"] and seen[0] == (0, 3)
    assert len(list((tmp_path / "kept").glob("member-*.pkl"))) == 2  # the failed member is not kept
    seen.clear()
    again = ensemble.evaluate("combined", members[::-1], client=dask_client, reduce=_last_mean, resume=tmp_path / "kept",
                              progress=lambda d, t: seen.append((d, t)))
    assert seen[0] == (2, 3)  # only the failed member ran again
    assert [r.status for r in again] == ["completed", "failed", "completed"]
    assert [r.member for r in again] == [0, 1, 2] and [r.seed for r in again] == [6, 5, 5]
    assert np.array_equal(again[0].value, first[2].value, equal_nan=True)
    assert np.array_equal(again[2].value, first[0].value, equal_nan=True)
    seen.clear()
    other = ensemble.evaluate("combined", [(SMALL, 5)], client=dask_client, resume=tmp_path / "kept",
                              reduce=lambda ds: float(ds.mean_length.isel(time=-1).mean()),
                              progress=lambda d, t: seen.append((d, t)))
    assert seen[0] == (0, 1) and other[0].ok  # another reduction: not the kept result
    assert other[0].value == pytest.approx(float(np.nanmean(first[0].value)))


def test_plot_ensemble_store(reference, tmp_path):
    assert main(["plot", str(reference), "--out", str(tmp_path)]) == 0
    names = sorted(p.name for p in tmp_path.glob("*.png"))
    assert names == ["ref_ensemble_fixed_point_distance.png", "ref_ensemble_profiles.png"]


#: a user's process in its own file (numpy only: the test is about loading it on the workers; the
#: shipped example tests/beach/user_process_wind.py is compiled by numba, whose on-disk cache names the
#: module it was compiled under, which other tests import under another name)
DRIFT = Path(__file__).resolve().parents[1] / "calibration" / "user_drift.py"


def test_user_process_from_a_file_runs_on_the_workers(dask_client, tmp_path, monkeypatch):
    """``--process FILE.py:Class``: the workers load the file again; members equal single runs."""
    monkeypatch.setenv("DASK_SCHEDULER_ADDRESS", dask_client.scheduler.address)
    spec = f"{DRIFT}:Drift"
    scene = tmp_path / "windy.toml"
    # the wind test scene of tests/beach/test_user_process.py, with this process
    scene.write_text('# a windy beach\nprocesses = ["transport", "drift"]\n[initial]\ncount = 300\n'
                     '[drift]\nspeed = 2.0\n[time]\nt_end = 0.2\n')
    out = tmp_path / "windy.zarr"
    assert main(["ensemble", str(scene), "--process", spec, "--members", "2", "--sweep", "drift.speed=1.0,3.0",
                 "--out", str(out), "--quiet"]) == 0
    ds = _data(out)
    assert (ds.member_status.values == st.COMPLETED).all()
    one = tmp_path / "one.nc"
    assert main(["run", str(scene), "--process", spec, "--set", "drift.speed=3.0", "--seed",
                 str(int(ds.member_seed.values[1])), "--out", str(one), "--quiet"]) == 0
    single = open_output(one, load=True)
    assert np.array_equal(single.mean_length.values, ds.mean_length.values[1, 1], equal_nan=True)
    assert not np.array_equal(ds.mean_length.values[0, 1], ds.mean_length.values[1, 1], equal_nan=True)
