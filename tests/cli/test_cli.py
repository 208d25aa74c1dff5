"""The command line: exit codes, one-line errors, outputs, clean stop on SIGINT/SIGTERM."""
from __future__ import annotations

import io
import os
import signal
import subprocess
import sys

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest
import xarray as xr

import testkit
from beachsim import cli
from beachsim.beach import open_output
from beachsim.paper import runners
from beachsim import scenes as sc

@pytest.fixture
def tiny(tiny_scene):
    """The tiny beach of the CLI tests: with friction, 400 pebbles, 8 x 8 histograms."""
    return tiny_scene(seed=5, processes=["transport", "abrasion", "friction"], initial={"count": 400},
                      friction=testkit.FRICTION10, output={"length_bins": 8, "shape_bins": 8})


def _one_line_error(err):
    lines = [s for s in err.splitlines() if s.strip()]
    assert len(lines) == 1, err
    assert "Traceback" not in err
    return lines[0]


# ------------------------------------------------------------------ list, validate, schema
def test_list_shows_every_shipped_scene(cli_run):
    code, out, _ = cli_run("list")
    assert code == 0
    for name in sc.shipped_scenes():
        line = next(s for s in out.splitlines() if s.startswith(name + " "))
        assert "[" in line and len(line.split("]", 1)[1].strip()) > 10  # kind and a description


def test_validate_ok_and_unknown_key(cli_run, tiny):
    code, out, _ = cli_run("validate", str(tiny))
    assert code == 0 and "valid beach scene" in out and "400 initial pebbles" in out
    code, _, err = cli_run("validate", str(tiny), "--set", "abrasion.sheme=euler")
    line = _one_line_error(err)
    assert code == 2 and "abrasion.sheme" in line and "'abrasion.scheme'" in line and str(tiny) in line


def test_malformed_file_reports_line(cli_run, tmp_path):
    p = tmp_path / "bad.toml"
    p.write_text('seed = 1\n[domain\nlength = 3\n')
    code, _, err = cli_run("validate", str(p))
    assert code == 2 and f"{p}:2:" in _one_line_error(err)


def test_bad_arguments_exit_2(capsys):
    assert cli.main(["run"]) == 2
    assert cli.main(["frobnicate"]) == 2
    capsys.readouterr()
    assert cli.main(["--version"]) == 0
    assert "beachsim" in capsys.readouterr().out


def test_schema_command(cli_run):
    code, out, _ = cli_run("schema")
    assert code == 0 and "`initial.count`" in out
    code, out, _ = cli_run("schema", "--experiment")
    assert code == 0 and "`sweep.sigmas`" in out


# ------------------------------------------------------------------ run
def test_invalid_scene_writes_nothing(cli_run, tiny, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, _, err = cli_run("run", str(tiny), "--set", "initial.count=-1")
    assert code == 2 and "initial.count" in _one_line_error(err)
    code, _, err = cli_run("run", "no_such_scene")
    assert code == 2
    assert not (tmp_path / "outputs").exists()


def test_run_beach_writes_file_with_seed_and_overrides(cli_run, tiny, tmp_path):
    out_a = tmp_path / "a.nc"
    code, out, _ = cli_run("run", str(tiny), "--out", str(out_a), "--seed", "9",
                        "--set", "initial.count=300", "--quiet")
    assert code == 0 and f"wrote {out_a}" in out and "300 at start" in out
    ds = open_output(out_a, load=True)
    cfg = sc.config_from_attrs(ds.attrs)
    assert ds.attrs["seed"] == 9 and cfg["seed"] == 9 and cfg["initial"]["count"] == 300
    assert int(ds["count"].isel(time=0).sum()) == 300
    # same seed: identical output; another seed: a different population
    out_b, out_c = tmp_path / "b.nc", tmp_path / "c.nc"
    assert cli.main(["run", str(tiny), "--out", str(out_b), "--seed", "9", "--set", "initial.count=300",
                     "--quiet"]) == 0
    assert cli.main(["run", str(tiny), "--out", str(out_c), "--seed", "10", "--set", "initial.count=300",
                     "--quiet"]) == 0
    b, c = open_output(out_b, load=True), open_output(out_c, load=True)
    np.testing.assert_array_equal(ds.mean_length.values, b.mean_length.values)
    assert not np.array_equal(ds.mean_length.values, c.mean_length.values)


def test_run_experiment_and_plot(cli_run, tmp_path):
    out = tmp_path / "loops.nc"
    code, text, _ = cli_run("run", "paper_steady_state_loops", "--out", str(out), "--plot",
                         "--figures", str(tmp_path / "figs"))
    assert code == 0 and "type_II" in text
    assert (tmp_path / "figs" / "loops_steady_state.png").is_file()
    with open_output(out) as ds:
        assert ds.attrs["experiment_kind"] == "steady_state" and list(ds.run.values) == ["type_I", "type_II"]


def test_default_output_goes_to_outputs(cli_run, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, out, _ = cli_run("run", "paper_friction_attractor", "--quiet")
    assert code == 0 and (tmp_path / "outputs" / "paper_friction_attractor.nc").is_file()
    assert "wrote outputs/paper_friction_attractor.nc" in out


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT])
def test_signal_stops_cleanly_and_marks_the_file(cli_run, tiny, tmp_path, monkeypatch, sig):
    # deliver the signal to ourselves from inside the run (at the 7th step); the
    # driver must stop after that step and the file hold the completed output times
    real = cli.Progress.__call__

    def hook(self, done, total, **kw):
        if done == 7:
            os.kill(os.getpid(), sig)
        return real(self, done, total, **kw)

    monkeypatch.setattr(cli.Progress, "__call__", hook)
    before = signal.getsignal(sig)
    out = tmp_path / "stopped.nc"
    code, text, err = cli_run("run", str(tiny), "--out", str(out), "--quiet")
    assert code == 1
    part = tmp_path / "stopped.partial.nc"
    assert "interrupted" in err and str(part) in err and "beachsim resume" in err and "Traceback" not in err
    assert not out.exists()  # the target appears only when a run completes
    ds = open_output(part, load=True)
    assert ds.attrs["run_status"] == "interrupted"
    np.testing.assert_allclose(ds.time.values, [0.0, 0.05])  # t = 0 and step 5; step 7 is no output time
    assert signal.getsignal(sig) is before  # the CLI's handlers are removed after the run


def test_unexpected_error_exit_1_and_debug_traceback(cli_run, monkeypatch, tmp_path):
    def boom(*a, **k):
        raise RuntimeError("something broke\nbadly")

    monkeypatch.setattr(runners, "run_experiment", boom)
    code, _, err = cli_run("run", "paper_friction_attractor", "--out", str(tmp_path / "x.nc"))
    line = _one_line_error(err)
    assert code == 1 and "something broke badly" in line and "--debug" in line
    code, _, err = cli_run("--debug", "run", "paper_friction_attractor", "--out", str(tmp_path / "x.nc"))
    assert code == 1 and "Traceback" in err and "RuntimeError" in err


# ------------------------------------------------------------------ plot, compare, paper-figures
@pytest.mark.slow  # two runs and every figure of both
def test_plot_and_compare_beach_files(cli_run, tmp_path):
    from beachsim.plots.synthetic import synthetic_beach_dataset

    a, b = tmp_path / "a.nc", tmp_path / "b.nc"
    synthetic_beach_dataset(seed=1).to_netcdf(a)
    synthetic_beach_dataset(seed=2, grading=0.0).to_netcdf(b)
    code, out, _ = cli_run("plot", str(a), "--out", str(tmp_path / "p"))
    assert code == 0 and len(list((tmp_path / "p").glob("a_*.png"))) == 5
    code, out, _ = cli_run("compare", str(a), str(b), "--labels", "graded", "mixed",
                        "--out", str(tmp_path / "c"))
    names = sorted(f.name for f in (tmp_path / "c").glob("*.png"))
    assert code == 0 and names == [f"compare_graded_vs_mixed_{k}.png" for k in ("profiles", "summary", "time",
                                                                              "zingg")]


def test_plot_and_compare_input_errors(cli_run, tmp_path):
    code, _, err = cli_run("plot", str(tmp_path / "missing.nc"))
    assert code == 2 and "no such file" in _one_line_error(err)
    junk = tmp_path / "junk.nc"
    xr.Dataset({"a": ("t", [1.0, 2.0])}).to_netcdf(junk)
    code, _, err = cli_run("plot", str(junk))
    assert code == 2 and "not a beachsim output" in _one_line_error(err)
    code, _, err = cli_run("compare", str(junk))
    assert code == 2 and "at least two" in _one_line_error(err)
    code, _, err = cli_run("compare", str(junk), str(junk))
    assert code == 2 and "mean_length" in _one_line_error(err)


def test_paper_figures_subset(cli_run, tmp_path):
    code, out, _ = cli_run("paper-figures", "--out", str(tmp_path), "--only", "fig3", "fig5b")
    assert code == 0
    files = sorted(f.name for f in tmp_path.glob("*.png"))
    assert files[0] == "fig3_bracketing_friction10.png"
    assert files[1].startswith("fig5b_self_dual_friction_multi_fp0.5-0.8_nus1.245")
    code, _, err = cli_run("paper-figures", "--out", str(tmp_path), "--only", "fig99")
    assert code == 2 and "fig99" in _one_line_error(err)


# ------------------------------------------------------------------ pieces
def test_progress_bar_text_and_quiet():
    buf = io.StringIO()
    p = cli.Progress(enabled=True, stream=buf, rate=1e9)
    p(5, 10, t=0.05, alive=123)
    p.close()
    s = buf.getvalue()
    assert "step 5/10" in s and "50.0%" in s and "t=0.05" in s and "alive=123" in s and "ETA" in s
    buf = io.StringIO()
    q = cli.Progress(enabled=False, stream=buf)
    q(5, 10)
    q.close()
    assert buf.getvalue() == ""


@pytest.mark.slow  # a fresh interpreter imports the package
def test_python_dash_m_entry_point():
    r = subprocess.run([sys.executable, "-m", "beachsim", "validate", "paper_friction_saddle"],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0 and "valid self_dual scene" in r.stdout
    r = subprocess.run([sys.executable, "-m", "beachsim", "validate", "paper_friction_saddle", "--set",
                        "friction.law=friction11"], capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and "friction.law" in r.stderr
