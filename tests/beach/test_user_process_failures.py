"""A user process that misbehaves fails with one line naming it and its file (issue 26's corpus).

The processes are in ``tests/beach/user_process_misbehaving.py``.
"""
from __future__ import annotations

from pathlib import Path

import pytest

import testkit
from beachsim.beach import Beach

FILE = Path(__file__).with_name("user_process_misbehaving.py")


def _scene(tmp_path, processes):
    p = tmp_path / "s.toml"
    p.write_text(testkit.tiny_toml(processes=processes, output={"snapshot_times": testkit.DROP}))
    return p


def test_a_user_process_named_like_a_shipped_one_is_refused(cli_run, tmp_path):
    code, _, err = cli_run("validate", _scene(tmp_path, ["transport", "abrasion"]), "--process", f"{FILE}:Shadow")
    assert code == 2 and err.count("\n") == 1, err
    assert "'transport'" in err and "shipped process" in err and str(FILE) in err, err


def test_a_user_process_reading_an_undeclared_variable_is_refused(cli_run, tmp_path):
    code, _, err = cli_run("validate", _scene(tmp_path, ["transport", "abrasion", "undeclared"]),
                           "--process", f"{FILE}:Undeclared")
    assert code == 2 and err.count("\n") == 1 and "'colour'" in err and str(FILE) in err, err


def test_sys_exit_in_a_step_fails_the_run_naming_the_process_and_its_file(cli_run, tmp_path):
    out = tmp_path / "out.nc"
    code, _, err = cli_run("run", _scene(tmp_path, ["transport", "abrasion", "exits"]), "--process",
                           f"{FILE}:Exits", "--out", out, "--quiet")
    assert code == 1 and err.count("\n") == 1, err
    assert "process 'exits'" in err and str(FILE) in err and "sys.exit(0)" in err, err
    assert not out.exists()


def test_sys_exit_in_a_step_is_a_failed_run_status(tmp_path):
    import importlib.util

    from beachsim.beach.engine.driver import ProcessExitError

    spec = importlib.util.spec_from_file_location("user_process_misbehaving", FILE)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    cfg = testkit.scene(testkit.TINY_BEACH, processes=["transport", "abrasion", "exits"])
    with pytest.raises(ProcessExitError, match=r"process 'exits' \(.*\) called sys\.exit\(0\)"):
        Beach(cfg, processes={"exits": mod.Exits}).run(tmp_path / "o.nc")
    import xarray as xr

    with xr.open_dataset(tmp_path / "o.partial.nc") as ds:
        assert ds.attrs["run_status"].startswith("failed: process 'exits'")
