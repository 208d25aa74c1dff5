"""Bad command-line arguments found by the hostile-input corpus (issue 26): each exits 2 with one line
``beachsim: invalid input: ...`` naming the option and what is allowed, before any work, writing nothing."""
from __future__ import annotations

from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
#: a field pebble CSV the tiny scene can be calibrated against (stations inside a 30 m beach)
FIELD_CSV = REPO / "docs" / "calibration_inputs" / "synthetic_field.csv"
#: nothing listens here: a refusal that came after connecting would say so instead
NOWHERE = "tls://127.0.0.1:9"


def _one_line(err: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("beachsim: invalid input: "), err
    return lines[0]


def _listing(d: Path) -> dict:
    return {str(p.relative_to(d)): p.read_bytes() if p.is_file() else None for p in sorted(d.rglob("*"))}


@pytest.mark.parametrize("argv, names", [
    ([], ["COMMAND", "'beachsim --help' for the commands"]),
    (["frobnicate"], ["frobnicate", "choose from", "'beachsim --help'"]),
    (["run", "combined", "--colour", "red"], ["unrecognized arguments: --colour red", "'beachsim run --help'"]),
    (["run", "combined", "--seed", "abc"], ["--seed", "invalid int value: 'abc'", "'beachsim run --help'"]),
    (["pde", "--axes", "1", "2"], ["--axes", "expected 3 arguments", "'beachsim pde --help'"]),
])
def test_an_argument_error_is_one_line_without_the_usage_text(cli_run, argv, names):
    code, out, err = cli_run(*argv)
    line = _one_line(err)
    assert code == 2 and out == ""
    for n in names:
        assert n in line, line
    assert "usage:" not in err


def test_help_and_version_still_print_and_exit_0(cli_run):
    code, out, _ = cli_run("--version")
    assert code == 0 and out.startswith("beachsim ")
    code, out, _ = cli_run("export", "--help")
    assert code == 0 and "--overwrite" in out


@pytest.mark.parametrize("seed", ["-1", str(2 ** 63)])
def test_sample_refuses_a_seed_outside_the_range_naming_it(cli_run, tmp_path, seed):
    f = tmp_path / "a.nc"
    f.write_bytes(b"\x89HDF\r\n\x1a\n")  # refused before the file is read
    before = _listing(tmp_path)
    code, _, err = cli_run("sample", f, "--at", "x=1,t=0.1", "--seed", seed, "--out", tmp_path / "s.csv")
    line = _one_line(err)
    assert code == 2 and f"--seed {seed}" in line and "[0, 9223372036854775807]" in line
    assert _listing(tmp_path) == before


def test_calibrate_refuses_a_negative_seed_before_any_member_runs(cli_run, tiny_scene, tmp_path):
    scene = tiny_scene(domain={"length": 30.0})
    before = _listing(tmp_path)
    code, _, err = cli_run("calibrate", scene, "--observed", FIELD_CSV, "--fit", "abrasion.rate=0.5:2",
                           "--seed", "-1", "--scheduler", NOWHERE, "--out", tmp_path / "cal")
    line = _one_line(err)
    assert code == 2 and "--seed -1" in line and "integer in [0, " in line
    assert _listing(tmp_path) == before


def test_calibrate_refuses_an_out_that_is_a_file(cli_run, tiny_scene, tmp_path):
    scene = tiny_scene(domain={"length": 30.0})
    res = tmp_path / "res"
    res.write_text("mine\n")
    before = _listing(tmp_path)
    code, _, err = cli_run("calibrate", scene, "--observed", FIELD_CSV, "--fit", "abrasion.rate=0.5:2",
                           "--scheduler", NOWHERE, "--out", res)
    line = _one_line(err)
    assert code == 2 and f"--out {str(res)!r} exists and is not a directory" in line
    assert _listing(tmp_path) == before


@pytest.mark.parametrize("abrader, names", [
    (["nan", "1", "1"], ["--abrader[0] (y1)", "got nan", "finite"]),
    (["0.9", "0.5", "1"], ["--abrader[0] (y1) <= --abrader[1] (y2)", "allowed: --abrader[0]"]),
])
def test_pde_names_the_abrader_option_not_the_function_argument(cli_run, tmp_path, abrader, names):
    code, _, err = cli_run("pde", "--axes", "3", "2", "1", "--abrader", *abrader, "--out", tmp_path / "pde")
    line = _one_line(err)
    assert code == 2 and "z[" not in line
    for n in names:
        assert n in line, line
    assert not (tmp_path / "pde").exists()


def test_pde_names_its_other_options_too(cli_run, tmp_path):
    code, _, err = cli_run("pde", "--axes", "3", "nan", "1", "--b", "1", "--c", "1", "--out", tmp_path)
    assert code == 2 and _one_line(err).startswith("beachsim: invalid input: --axes must be finite")
    code, _, err = cli_run("pde", "--axes", "3", "2", "1", "--b", "1", "--c", "1", "--dt-factor", "-1",
                           "--out", tmp_path)
    assert code == 2 and "--dt-factor is below the allowed range" in _one_line(err)


def test_pde_refuses_an_out_that_is_a_file_before_it_computes(cli_run, tmp_path):
    f = tmp_path / "pde"
    f.write_text("mine\n")
    code, _, err = cli_run("pde", "--axes", "3", "2", "1", "--b", "1", "--c", "1", "--degree", "16", "--out", f)
    assert code == 2 and f"--out {str(f)!r} exists and is not a directory" in _one_line(err)
    assert f.read_text() == "mine\n" and sorted(p.name for p in tmp_path.iterdir()) == ["pde"]


@pytest.mark.parametrize("name", ["e.txt", "e"])
def test_ensemble_refuses_an_out_that_is_neither_zarr_nor_netcdf(cli_run, tiny_scene, tmp_path, name):
    scene = tiny_scene()
    before = _listing(tmp_path)
    code, _, err = cli_run("ensemble", scene, "--members", "1", "--scheduler", NOWHERE, "--out", tmp_path / name,
                           "--quiet")
    line = _one_line(err)
    assert code == 2 and name in line and ".zarr or .nc" in line
    assert _listing(tmp_path) == before


def test_run_plot_refuses_figures_that_is_a_file_before_the_run(cli_run, tiny_scene, tmp_path):
    scene = tiny_scene()
    figs = tmp_path / "figs"
    figs.write_text("mine\n")
    before = _listing(tmp_path)
    code, _, err = cli_run("run", scene, "--out", tmp_path / "out.nc", "--quiet", "--plot", "--figures", figs)
    line = _one_line(err)
    assert code == 2 and f"--figures {str(figs)!r} exists and is not a directory" in line
    assert _listing(tmp_path) == before  # the run did not start: no out.nc, no partial file
