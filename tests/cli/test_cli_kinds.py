"""The command line asks the scene's kind object: a toy kind registered here is listed, validated and run.

Also: every kind in the table implements the interface the commands use, and
the output kinds (what ``plot``, ``compare`` and ``export`` ask a file).
"""
from __future__ import annotations

import inspect

import numpy as np
import pytest
import xarray as xr

from beachsim import cli
from beachsim.cli import kinds as cli_kinds
from beachsim.cli.commands import write_dataset
from beachsim.config.keys import ConfigError
from beachsim.plots import output
from beachsim.plots.synthetic import synthetic_beach_dataset
from beachsim.scenes import kinds as k

#: what the commands call on a kind; a kind in the table must override each (the base only raises)
INTERFACE = ("validate", "run", "plot")


def _run(capsys, *argv):
    code = cli.main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


class Toy(k.SceneKind):
    """A kind of scene only this test knows: ``[toy] n = ...`` writes ``n`` numbers."""

    name = "toy"
    section = "toy"
    seed_key = "toy.seed"
    title_key = "toy.title"
    progress_unit = "toy number"
    interrupted_mark = "toy_stopped = 1"

    def validate(self, raw, source, processes=None):
        n = raw["toy"].get("n")
        if not isinstance(n, int) or n < 1:
            raise ConfigError(source, "toy.n", f"must be an integer >= 1; got {n!r}")
        cfg = {"n": n, "seed": int(raw["toy"].get("seed", 0)), "stop": bool(raw["toy"].get("stop")),
               "title": raw["toy"].get("title")}
        return {"toy": cfg}, k.no_ensemble()

    def describe(self, scene):
        return [f"{scene.config['toy']['n']} toy numbers"]

    def run(self, scene, paths, *, stop, progress, overwrite=False, checkpoint=None):
        c = scene.config["toy"]
        values = np.random.default_rng(c["seed"]).random(c["n"])
        ds = xr.Dataset({"value": ("i", values)}, attrs={"seed": c["seed"], "toy_stopped": int(c["stop"])})
        write_dataset(ds, paths) if not c["stop"] else ds.to_netcdf(paths.partial)
        return ds

    def is_interrupted(self, ds):
        return bool(ds.attrs.get("toy_stopped"))

    def summary(self, ds, scene):
        return [f"toy sum {float(ds.value.sum()):.3f}"]

    def plot(self, path, out_dir=None):
        return []


@pytest.fixture
def toy(tmp_path, monkeypatch):
    """A scenario directory with one toy scene, the toy kind registered (the table restored afterwards)."""
    saved = dict(k.SCENE_KINDS)
    k.register_kind(Toy())
    d = tmp_path / "scenes"
    d.mkdir()
    (d / "toy.toml").write_text("# a toy scene\n[toy]\nn = 4\nseed = 2\n")
    monkeypatch.setenv("BEACHSIM_SCENARIOS", str(d))
    monkeypatch.chdir(tmp_path)
    yield d
    k.SCENE_KINDS.clear()
    k.SCENE_KINDS.update(saved)


def test_every_kind_in_the_table_implements_the_interface():
    assert isinstance(k.SCENE_KINDS["beach"], cli_kinds.BeachKind)  # the command line completed them
    assert isinstance(k.SCENE_KINDS["experiment"], cli_kinds.ExperimentKind)
    for kind in k.SCENE_KINDS.values():
        cls = type(kind)
        missing = [m for m in INTERFACE if getattr(cls, m) is getattr(k.SceneKind, m)]
        if kind.resumable and cls.resume is k.SceneKind.resume:
            missing.append("resume")
        assert not missing, f"{kind!r} does not implement {missing}"
        # the signatures the commands call with
        assert list(inspect.signature(kind.run).parameters) == ["scene", "paths", "stop", "progress", "overwrite",
                                                                 "checkpoint"]
        assert kind.progress_unit and kind.interrupted_mark and kind.seed_key and kind.title_key


def test_the_interface_check_can_fail():
    class Half(k.BeachScene):  # the scene half alone: no run, resume or plot
        pass

    cls = Half
    assert [m for m in INTERFACE if getattr(cls, m) is getattr(k.SceneKind, m)] == ["run", "plot"]
    assert cls.resume is k.SceneKind.resume


def test_a_toy_kind_is_listed_validated_and_run_by_the_cli(capsys, toy, tmp_path):
    code, out, _ = _run(capsys, "list")
    assert code == 0 and "toy  [toy]  a toy scene" in out
    code, out, _ = _run(capsys, "validate", "toy")
    assert code == 0 and "valid toy scene" in out and "  4 toy numbers" in out and "memory" not in out
    code, _, err = _run(capsys, "validate", "toy", "--set", "toy.n=0")
    assert code == 2 and "toy.n: must be an integer >= 1; got 0" in err and "--set toy.n=0" in err

    code, out, err = _run(capsys, "run", "toy", "--seed", "7")
    target = tmp_path / "outputs" / "toy.nc"
    assert code == 0 and target.is_file() and "wrote outputs/toy.nc" in out, err
    with xr.open_dataset(target) as ds:
        assert int(ds.attrs["seed"]) == 7  # --seed went to the kind's seed key
        total = float(ds.value.sum())
    assert "scene toy (toy), seed 7" in out and f"toy sum {total:.3f}" in out


def test_the_toy_kinds_words_tell_an_interrupted_run(capsys, toy, tmp_path):
    code, out, err = _run(capsys, "run", "toy", "--set", "toy.stop=true", "--out", "s.nc")
    assert code == 1 and "wrote s.partial.nc" in out and "INTERRUPTED" in out
    assert "last completed toy number (global attribute toy_stopped = 1)" in err
    assert "beachsim resume" not in err  # the toy kind does not resume


def test_kinds_that_do_not_resume_or_ensemble_are_refused(capsys, toy, tmp_path):
    code, _, err = _run(capsys, "resume", "t.nc", "--scene", "toy")
    assert code == 2 and "only beach runs resume; a toy scene runs again with 'beachsim run'" in err
    code, _, err = _run(capsys, "ensemble", "toy", "--members", "1")
    assert code == 2 and "ensembles run beach scenes" in err


def test_the_title_check_reads_the_kinds_title_key(capsys, toy):
    (toy / "bad.toml").write_text('[toy]\nn = 2\ntitle = "$\\\\frac{$"\n')
    code, _, err = _run(capsys, "run", "bad", "--plot")
    assert code == 2 and "toy.title: matplotlib cannot draw" in err


# ------------------------------------------------------------------ output kinds
def test_output_kinds_by_content(tmp_path):
    from beachsim.box import flows

    beach = synthetic_beach_dataset(snapshots=False)
    assert output.output_kind_of(beach).name == "beach" and output.output_kind_of(beach).cells
    assert not output.output_kind_of(flows.self_dual((0.3, 0.5, 1.0))).cells
    # an experiment_kind attribute decides, whatever else the file holds; an unknown one is drawn by no kind
    odd = beach.assign_attrs(experiment_kind="nonesuch")
    assert output.output_kind_of(odd) is None and output.output_kind(odd) == "nonesuch"
    with pytest.raises(ValueError, match="not a beachsim output file"):
        output.figures_for(odd)
    assert [kd.name for kd in output.OUTPUT_KINDS].count("beach") == 1


def test_a_new_output_kind_is_drawn_by_beachsim_plot(capsys, tmp_path, monkeypatch):
    from matplotlib.figure import Figure

    class Dots(output.OutputKind):
        name = "dots"

        def matches(self, ds):
            return ds.attrs.get("dots") == 1

        def figures(self, ds, *, zones=3):
            fig = Figure()
            fig.subplots().plot(ds.v.values, ".")
            return {"dots": fig}

    monkeypatch.setattr(output, "OUTPUT_KINDS", [Dots()] + output.OUTPUT_KINDS)
    f = tmp_path / "d.nc"
    xr.Dataset({"v": ("i", [1.0, 2.0])}, attrs={"dots": 1}).to_netcdf(f)
    code, out, _ = _run(capsys, "plot", str(f), "--out", str(tmp_path))
    assert code == 0 and (tmp_path / "d_dots.png").is_file()
    code, _, err = _run(capsys, "compare", str(f), str(f))
    assert code == 2 and "this is a dots file" in err  # not a kind with cells
