"""``beachsim ensemble --out`` has the output safety of ``run`` (issue 26, finding 9).

Refused before anything is started (exit 2, nothing written): a symbolic link (as the target, the work
store or a ``.zarr`` store), an existing file that is not an ensemble output (without ``--overwrite``).
The refusals are checked with a scheduler address where nothing listens: a check that came after
connecting would exit 1.
"""
from __future__ import annotations

import os

import numpy as np
import pytest
import xarray as xr

from beachsim.ensemble import store as st

#: nothing listens here: the refused cases must never get as far as connecting
NOWHERE = "tls://127.0.0.1:9"


def _ensemble(cli_run, scene, out, *more):
    return cli_run("ensemble", scene, "--members", "1", "--out", out, "--quiet", *more)


@pytest.mark.parametrize("content", [b"precious data, not netCDF\n", "netcdf"])
def test_an_unrelated_file_is_left_alone(cli_run, tiny_scene, tmp_path, content):
    out = tmp_path / "precious.nc"
    if content == "netcdf":  # a netCDF file of someone else's
        xr.Dataset({"v": ("x", np.arange(3.0))}).to_netcdf(out)
    else:
        out.write_bytes(content)
    before = out.read_bytes()
    code, _, err = _ensemble(cli_run, tiny_scene(), out, "--scheduler", NOWHERE)
    assert code == 2, err
    assert "exists and is not a beachsim ensemble output; pass --overwrite" in err and str(out) in err
    assert out.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["precious.nc", "tiny.toml"]


@pytest.mark.parametrize("which", ["target", "work store", "zarr"])
def test_a_link_is_refused_not_followed(cli_run, tiny_scene, tmp_path, which):
    precious = tmp_path / "precious"
    (precious / "inside").mkdir(parents=True)
    (tmp_path / "precious.nc").write_bytes(b"precious\n")
    out = tmp_path / ("x.zarr" if which == "zarr" else "x.nc")
    link = {"target": out, "work store": tmp_path / "x.nc.part.zarr", "zarr": out}[which]
    os.symlink(tmp_path / "precious.nc" if which == "target" else precious, link)
    code, _, err = _ensemble(cli_run, tiny_scene(), out, "--scheduler", NOWHERE, "--overwrite")
    assert code == 2, err
    assert "is a symbolic link" in err and str(link) in err
    assert (tmp_path / "precious.nc").read_bytes() == b"precious\n"
    assert [p.name for p in precious.iterdir()] == ["inside"]


@pytest.mark.parametrize("kind", ["directory.nc", "file.zarr", "device"])
def test_a_directory_file_or_device_of_the_wrong_kind_is_refused(cli_run, tiny_scene, tmp_path, kind):
    out = {"directory.nc": tmp_path / "d.nc", "file.zarr": tmp_path / "f.zarr", "device": "/dev/null"}[kind]
    if kind == "directory.nc":
        out.mkdir()
    elif kind == "file.zarr":
        out.write_text("x")
    code, _, err = _ensemble(cli_run, tiny_scene(), out, "--scheduler", NOWHERE)
    assert code == 2, err
    assert ("is a directory" if kind == "directory.nc" else "is not a directory (a zarr store is one)") in err


@pytest.mark.slow
def test_an_ensemble_output_is_replaced_by_a_new_ensemble(dask_client, cli_run, tiny_scene, tmp_path):
    """--overwrite replaces another file; a completed ensemble .nc is replaced without it; a remote
    scheduler's run prints no dashboard address (none is started here)."""
    out = tmp_path / "e.nc"
    out.write_bytes(b"old notes\n")
    scene, where = tiny_scene(), ("--scheduler", dask_client.scheduler.address)
    code, stdout, err = _ensemble(cli_run, scene, out, *where, "--overwrite", "--dashboard")
    assert code == 0, err
    assert "http" not in stdout and "none started here" in stdout
    assert st.is_ensemble_netcdf(out)
    code, stdout, err = _ensemble(cli_run, scene, out, *where, "--set", "time.t_end=0.1")
    assert code == 0, err
    assert "dashboard" not in stdout
    with xr.open_dataset(out) as ds:
        assert ds.sizes["time"] == 3 and (ds.member_status.values == st.COMPLETED).all()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["e.nc", "tiny.toml"]


@pytest.mark.parametrize("suffix", [".nc", ".zarr"])
def test_an_ensemble_to_a_target_another_run_holds_is_refused_at_once(cli_run, tiny_scene, tmp_path, suffix):
    """One writer per target (issue 26, finding 2) for ensembles too: the lock a run holds beside it."""
    from beachsim.beach.engine.output_files import OutputPaths, lock_target

    import threading

    out = tmp_path / f"e{suffix}"
    held, done = threading.Event(), threading.Event()

    def other_run():  # another thread holds it, as another process would (flock is per open file)
        with lock_target(OutputPaths(out)):
            held.set()
            done.wait(60)
    t = threading.Thread(target=other_run)
    t.start()
    held.wait(60)
    try:
        code, _, err = _ensemble(cli_run, tiny_scene(), out, "--scheduler", NOWHERE)
    finally:
        done.set()
        t.join(60)
    assert code == 2 and "is being written by another beachsim run" in err, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["tiny.toml"]  # the other run's lock went with it
