"""The scene-level ``accuracy`` key: levels fill numerical keys, explicit keys win, bad levels are errors."""
import json

import pytest

from beachsim.config.accuracy import LEVELS
from beachsim.cli import main
from beachsim.beach import Beach, ConfigError, validate_config


@pytest.mark.parametrize("level", sorted(LEVELS))
def test_level_fills_the_numerical_keys(level):
    c = validate_config({"accuracy": level})
    lv = LEVELS[level]
    assert c["abrasion"]["scheme"] == lv.beach_scheme
    assert c["abrasion"]["max_rel_change"] == lv.beach_max_rel
    assert c["time"]["splitting"] == lv.beach_splitting
    assert 0 < c["time"]["dt"] <= lv.beach_dt


def test_explicit_keys_win_over_the_level():
    c = validate_config({"accuracy": "reference", "time": {"dt": 0.05}, "abrasion": {"scheme": "euler"}})
    assert c["time"]["dt"] == 0.05 and c["abrasion"]["scheme"] == "euler"
    assert c["abrasion"]["max_rel_change"] == LEVELS["reference"].beach_max_rel


def test_no_level_keeps_the_schema_defaults():
    assert validate_config({}) == validate_config({"accuracy": None})


def test_unknown_level_names_key_value_and_choices():
    with pytest.raises(ConfigError, match=r"scene\.toml: accuracy: .*'ultra'.*'fast', 'balanced', 'reference'"):
        validate_config({"accuracy": "ultra"}, "scene.toml")


def test_level_is_recorded_and_the_run_reproduces(tmp_path):
    scene = {"accuracy": "fast", "initial": {"count": 300}, "time": {"t_end": 0.1}}
    ds = Beach(scene).run(tmp_path / "a.nc")
    cfg = json.loads(ds.attrs["config_json"])
    assert cfg["accuracy"] == "fast" and cfg["time"]["dt"] == validate_config(scene)["time"]["dt"]
    again = Beach.from_dataset(ds).run()
    assert (again["count"].values == ds["count"].values).all()


def test_cli_override_sets_the_level(tmp_path, capsys):
    rc = main(["validate", "combined", "--set", "accuracy=fast"])
    assert rc == 0
    rc = main(["validate", "combined", "--set", "accuracy=best"])
    assert rc == 2 and "accuracy" in capsys.readouterr().err


@pytest.mark.parametrize("level", sorted(LEVELS))
def test_experiment_scenes_take_the_level(level):
    from beachsim.scenes import load_scene

    sc = load_scene("paper_friction_attractor", [f"accuracy={level}"])
    assert sc.config["experiment"]["method"] == LEVELS[level].flow_method
    assert sc.config["experiment"]["rtol"] == LEVELS[level].flow_rtol
    # explicit keys win: the shipped sigma sweep sets its own step
    sw = load_scene("paper_sigma_sweep", [f"accuracy={level}"])
    assert sw.config["sweep"]["dt"] == load_scene("paper_sigma_sweep").config["sweep"]["dt"]


def test_experiment_scene_rejects_an_unknown_level():
    from beachsim.scenes import ScenarioError, load_scene

    with pytest.raises(ScenarioError, match=r"accuracy: .*'best'.*'fast', 'balanced', 'reference'"):
        load_scene("paper_sigma_sweep", ["accuracy=best"])
