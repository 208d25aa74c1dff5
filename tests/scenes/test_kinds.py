"""Scene kinds as objects: the table, its registration rules, and every shipped scene's kind."""
from __future__ import annotations

import pytest

from beachsim import scenes
from beachsim.scenes import kinds as k
from beachsim.scenes.files import read_toml, scenario_dir, shipped_scenes

#: the shipped experiment scenes and their experiment kinds; every other shipped scene is a beach scene
EXPERIMENT_SCENES = {"paper_friction_attractor": "self_dual", "paper_friction_saddle": "self_dual",
                     "paper_sigma_sweep": "sigma_sweep", "paper_steady_state_loops": "steady_state"}


@pytest.fixture
def table():
    """The kind table, restored after the test (tests register toy kinds)."""
    saved = dict(k.SCENE_KINDS)
    yield k.SCENE_KINDS
    k.SCENE_KINDS.clear()
    k.SCENE_KINDS.update(saved)


@pytest.mark.parametrize("name", shipped_scenes())
def test_every_shipped_scene_maps_to_its_kind(name):
    family, label = ("experiment", EXPERIMENT_SCENES[name]) if name in EXPERIMENT_SCENES else ("beach", "beach")
    raw = read_toml(scenario_dir() / f"{name}.toml")
    assert k.kind_for(raw) is k.SCENE_KINDS[family]
    assert scenes.scene_kind(raw) == label
    sc = scenes.load_scene(name)
    assert sc.scene_kind is k.SCENE_KINDS[family] and sc.kind == label
    # what differs by kind comes from the object: beach scenes have a memory estimate and ensembles
    assert (sc.memory is not None) == (family == "beach") == sc.scene_kind.ensembles == sc.scene_kind.resumable


def test_the_expected_experiment_scenes_are_shipped():
    assert set(EXPERIMENT_SCENES) <= set(shipped_scenes())


def test_the_kind_keys_the_seed_and_the_title():
    beach, exp = k.SCENE_KINDS["beach"], k.SCENE_KINDS["experiment"]
    sc = scenes.load_scene("paper_sigma_sweep", seed=11)
    assert sc.config["experiment"]["seed"] == 11 and sc.overrides == ["experiment.seed=11"]
    assert exp.title({"experiment": {"title": "x"}}) == "x" and exp.title({}) is None
    assert beach.title({"title": "y"}) == "y"
    assert scenes.load_scene("combined", seed=12).config["seed"] == 12


def test_scenes_do_not_share_their_ensemble_section():
    a, b = scenes.load_scene("paper_friction_saddle"), scenes.load_scene("paper_friction_attractor")
    a.ensemble["sweep"]["x"] = [1]
    assert b.ensemble["sweep"] == {} and k.no_ensemble() == {"members": 1, "sweep": {}}


def test_a_scene_built_without_a_kind_gets_the_one_that_claims_it():
    sc = scenes.load_scene("paper_steady_state_loops")
    bare = scenes.Scene(name="s", path=None, kind=sc.kind, config=sc.config)
    assert bare.scene_kind is k.SCENE_KINDS["experiment"]


class Toy(k.SceneKind):
    name = "toy"
    section = "toy"
    seed_key = "toy.seed"

    def validate(self, raw, source, processes=None):
        from beachsim.config.keys import ConfigError

        n = raw["toy"].get("n")
        if not isinstance(n, int) or n < 1:
            raise ConfigError(source, "toy.n", f"must be an integer >= 1; got {n!r}")
        return {"toy": {"n": n, "seed": int(raw["toy"].get("seed", 0))}}, k.no_ensemble()


def test_a_registered_kind_is_recognised_validated_and_seeded(table, tmp_path):
    k.register_kind(Toy())
    assert list(table)[-1] == "toy"
    p = tmp_path / "t.toml"
    p.write_text("# a toy\n[toy]\nn = 3\n")
    sc = scenes.load_scene(p, seed=4)
    assert sc.kind == "toy" and isinstance(sc.scene_kind, Toy) and sc.config["toy"] == {"n": 3, "seed": 4}
    assert sc.memory is None and sc.ensemble == k.no_ensemble()
    p.write_text("# a toy\n[toy]\nn = 0\n")
    with pytest.raises(scenes.ScenarioError, match=r"toy\.n: must be an integer >= 1; got 0 \(line 3\)"):
        scenes.load_scene(p)
    p.write_text("# a toy\n[toy]\nn = 3\n")
    with pytest.raises(scenes.ScenarioError, match=r"with --set toy\.n=-1: toy\.n: must be an integer"):
        scenes.load_scene(p, ["toy.n=-1"])
    # a scene without the toy table is still a beach scene
    assert k.kind_for({"title": "b"}) is table["beach"]


def test_registration_rules(table):
    with pytest.raises(TypeError, match="SceneKind instance"):
        k.register_kind(Toy)
    with pytest.raises(ValueError, match="declares no name"):
        k.register_kind(k.SceneKind())

    class OtherBeach(k.SceneKind):
        name = "beach"
        section = "other"

    with pytest.raises(ValueError, match="'beach' is already registered by .*must extend it"):
        k.register_kind(OtherBeach())

    class SecondDefault(k.SceneKind):
        name = "second"

    with pytest.raises(ValueError, match="'beach' is already the default kind"):
        k.register_kind(SecondDefault())

    class Clash(k.SceneKind):
        name = "clash"
        section = "experiment"

    with pytest.raises(ValueError, match=r"'experiment' is already the kind marked by the \[experiment\] table"):
        k.register_kind(Clash())
    assert set(table) >= {"beach", "experiment"} and "second" not in table and "clash" not in table

    # a subclass of a registered kind completes it (what beachsim.cli.kinds does)
    completed = type("Completed", (type(table["beach"]),), {})()
    assert k.register_kind(completed) is table["beach"]


def test_a_kind_that_does_not_implement_the_interface_says_which_part(table, tmp_path):
    bare = k.register_kind(type("Bare", (k.SceneKind,), {"name": "bare", "section": "bare"})())
    with pytest.raises(NotImplementedError, match="'bare' .*does not implement validate"):
        scenes.load_scene({"bare": {}})
    with pytest.raises(NotImplementedError, match="'bare' .*does not implement run"):
        bare.run(None, None, stop=None, progress=None)
    with pytest.raises(ValueError, match="'bare' has no accuracy levels"):
        bare.accuracy({})


def test_accuracy_is_asked_of_the_kind():
    beach = scenes.apply_to_scene({"accuracy": "fast", "time": {"t_end": 1.0}})
    assert "dt" in beach["time"]
    with pytest.raises(ValueError, match="experiment.kind must be one of"):
        scenes.apply_to_scene({"experiment": {"kind": "nope"}, "accuracy": "fast"})
    with pytest.raises(ValueError, match="experiment.kind must be one of"):
        scenes.apply_to_scene(None)
