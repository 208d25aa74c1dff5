"""A user process's declarations reach every part of the model with no change under ``beachsim/`` (issue 21).

``user_process_tagger.Tagger`` declares a per-pebble variable (``paint``), a
per-cell output (``mean_paint``), a domain total (``painted``) and its own
random stream. Each must appear in the netCDF file (CF-1.11 clean), in an
ensemble store, in ``beachsim schema`` and the generated docs, and survive
SIGKILL plus ``beachsim resume`` bit for bit (the CF-1.11 check of its file is
in ``tests/cli/test_cf_compliance.py``).
"""
from __future__ import annotations

import os
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from beachsim import cli
from beachsim.beach import Beach, check_writes, open_output, variables_table_markdown
from beachsim.beach.engine.tables import output_table_markdown
from beachsim.beach.engine.output_files import OutputPaths
from beachsim.beach.engine.variables import Variable
from testkit import assert_same_data, sigkill
from user_process_tagger import Tagger

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
SPEC = f"{HERE / 'user_process_tagger.py'}:Tagger"
PROCS = {"tagger": Tagger}


def _scene(**time_keys):
    return {"seed": 11, "processes": ["transport", "abrasion", "supply", "tagger"],
            "initial": {"count": 300}, "supply": {"rate": 200.0},
            "time": {"dt": 0.01, "t_end": 0.2, "output_every": 2, **time_keys},
            "output": {"snapshot_times": [0.0, 0.1, 0.2]}}


def test_declared_variables_reach_the_state_and_the_output():
    b = Beach(_scene(), processes=PROCS)
    ds = b.run()
    assert {"mean_paint", "painted", "pebble_paint"} <= set(ds.variables)
    # every pebble held is painted once: the total counts the initial and the supplied pebbles
    supplied = int(ds.supplied_count[-1])
    assert int(ds.painted[0]) == 300 and int(ds.painted[-1]) == 300 + supplied
    paint = b.state.columns["paint"][b.state.slot[:b.state.n]]
    assert paint.min() >= 0.0 and paint.max() < 1.0
    # the per-cell output is the mean of the snapshot's paints in each cell
    last = ds.snapshot_count.values.cumsum()
    p = ds.pebble_paint.values[last[-2]:last[-1]]
    x = ds.pebble_x.values[last[-2]:last[-1]]
    cell = np.minimum((x / (30.0 / 30)).astype(int), 29)
    expect = np.bincount(cell, p, 30) / np.maximum(np.bincount(cell, None, 30), 1)
    got = ds.mean_paint.isel(time=-1).values
    ok = np.bincount(cell, None, 30) > 0
    np.testing.assert_allclose(got[ok], expect[ok], rtol=1e-12)
    assert np.isnan(got[~ok]).all()
    assert ds.mean_paint.attrs["units"] == "1" and ds.painted.dtype == np.int32


def test_the_stream_is_the_process_own_and_changes_no_other():
    with_tag = Beach(_scene(), processes=PROCS).run()
    cfg = _scene()
    cfg["processes"] = ["transport", "abrasion", "supply"]
    without = Beach(cfg).run()
    for v in without.data_vars:
        if v in ("count", "mean_length", "volume", "total_count", "supplied_volume"):
            np.testing.assert_array_equal(with_tag[v].values, without[v].values, err_msg=v)
    other_seed = _scene()
    other_seed["seed"] = 12
    assert not np.array_equal(Beach(other_seed, processes=PROCS).run().pebble_paint.values[:300],
                              with_tag.pebble_paint.values[:300])


def test_check_writes_sees_the_declared_column_and_total():
    b = Beach(_scene(), processes=PROCS)
    ctx, procs, state = b._build()
    procs["supply"].step(state, 0.0, 0.05)  # new, unpainted pebbles
    assert check_writes(procs["tagger"], state, 0.0, 0.01) == {"paint", "painted"}


def test_a_bad_declaration_is_refused_naming_it():
    with pytest.raises(ValueError, match="dims must be one of"):
        Variable("v", "slab", "1", "x")

    class Twice(Tagger):
        name = "twice"
        reads = writes = ()
        variables = (Variable("sand_volume", "cell", "mm3", "clash"),)

    with pytest.raises(ValueError, match="'sand_volume' is already declared by 'abrasion'"):
        Beach({"processes": ["abrasion", "twice"]}, processes={"twice": Twice}).run()


@pytest.mark.slow
def test_ensemble_store_holds_them(tmp_path, capsys, dask_client):
    store = tmp_path / "e.zarr"
    scene = tmp_path / "tag.toml"
    scene.write_text('seed = 11\nprocesses = ["transport", "abrasion", "tagger"]\n[initial]\ncount = 200\n'
                     '[time]\ndt = 0.01\nt_end = 0.04\noutput_every = 2\n')
    code = cli.main(["ensemble", str(scene), "--members", "2", "--scheduler", dask_client.scheduler.address,
                     "--out", str(store), "--process", SPEC, "--quiet"])
    assert code == 0, capsys.readouterr().err
    with xr.open_zarr(store) as ds:
        assert {"mean_paint", "painted"} <= set(ds.data_vars)
        assert (ds.painted.isel(time=0).values == 200).all()
        assert ds.mean_paint.dims == ("case", "member", "time", "x")


def test_schema_and_docs_list_them(capsys):
    assert cli.main(["schema", "--process", SPEC]) == 0
    out = capsys.readouterr().out
    for name in ("`paint`", "`painted`", "`mean_paint`", "`pebble_paint`", "`tagger`"):
        assert name in out, name
    assert "`paint`" in variables_table_markdown([Tagger])
    assert "`mean_paint`" in output_table_markdown([Tagger]) and "`pebble_paint`" in output_table_markdown([Tagger])


_CHILD = """
import sys
from beachsim import cli
sys.exit(cli.main(sys.argv[1:]))
"""


@pytest.mark.slow
def test_sigkill_then_cli_resume_is_bit_for_bit(tmp_path, capsys):
    scene = tmp_path / "tag.toml"
    scene.write_text('seed = 11\nprocesses = ["transport", "abrasion", "supply", "tagger"]\n[initial]\n'
                     'count = 3000\n[supply]\nrate = 200.0\n[time]\ndt = 0.01\nt_end = 3.0\noutput_every = 2\n'
                     '[output]\nsnapshot_times = [0.0, 1.0, 2.0, 3.0]\n')
    out = tmp_path / "killed.nc"
    paths = OutputPaths(out)
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT), str(HERE), os.environ.get("PYTHONPATH", "")]))
    proc = subprocess.Popen([sys.executable, "-c", _CHILD, "run", str(scene), "--out", str(out), "--quiet",
                             "--process", SPEC, "--checkpoint-outputs", "1"], env=env)
    # killed as soon as the first checkpoint is there: the run is then between two output times
    assert sigkill(proc, paths.checkpoint.exists) == -signal.SIGKILL and not out.exists()
    assert cli.main(["resume", str(out), "--process", SPEC, "--quiet"]) == 0
    capsys.readouterr()
    from beachsim.scenes import load_scene

    ref = Beach(load_scene(str(scene), processes=PROCS).config, processes=PROCS).run()
    ds = open_output(out)
    assert {"mean_paint", "painted", "pebble_paint"} <= set(ds.variables)
    assert_same_data(ref, ds, bounds_as_coords=True)
