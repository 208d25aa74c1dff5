"""``--set`` overrides that used to be lost without a word (corpus cases of issue 26).

* a VALUE holding a newline was parsed as a TOML document whose further
  keys and tables were dropped (``abrasion.rate=1\\n[domain]\\nn_cells=0``);
* a scene file valid only with its overrides (``friction.nu_s`` in the file,
  ``--set friction.nu_r``) was refused before they were applied.
"""
from __future__ import annotations

import pytest

import testkit
from beachsim.scenes import ScenarioError, load_scene
from beachsim.scenes.overrides import parse_override

FRICTION = testkit.tiny_toml(processes=["transport", "abrasion", "friction"], friction={"nu_s": 0.1})


@pytest.mark.parametrize("expr", ["abrasion.rate=1\n[domain]\nn_cells=0", "abrasion.rate=1\nrate = 2",
                                  "abrasion.rate=1\r\n[domain]\r\nn_cells=0"])
def test_a_value_with_more_toml_after_a_newline_is_refused(expr):
    with pytest.raises(ScenarioError, match=r"--set abrasion\.rate: VALUE .* more than one TOML value"):
        parse_override(expr)


@pytest.mark.parametrize("expr, value", [("abrasion.rate=1\n", 1), ("output.snapshot_times=[0.0,\n0.1]", [0.0, 0.1]),
                                         ('title="""a\nb"""', "a\nb")])
def test_one_value_over_several_lines_is_still_one_value(expr, value):
    assert parse_override(expr)[1] == value


def test_the_newline_injection_exits_2_from_validate(cli_run, tmp_path):
    p = tmp_path / "s.toml"
    p.write_text(testkit.tiny_toml())
    code, _, err = cli_run("validate", p, "--set", "abrasion.rate=1\n[domain]\nn_cells=0")
    assert code == 2 and err.count("\n") == 1 and "abrasion.rate" in err, err


def test_an_override_completes_a_pair_the_file_gives_half_of(tmp_path):
    p = tmp_path / "s.toml"
    p.write_text(FRICTION)
    sc = load_scene(p, ["friction.nu_r=0.2"])
    assert (sc.config["friction"]["nu_s"], sc.config["friction"]["nu_r"]) == (0.1, 0.2)


@pytest.mark.parametrize("value, why", [("nan", "must be finite"), ("-1", "below the allowed range")])
def test_a_bad_completing_override_is_named(tmp_path, value, why):
    p = tmp_path / "s.toml"
    p.write_text(FRICTION)
    with pytest.raises(ScenarioError, match=rf"with --set friction\.nu_r={value}: friction\.nu_r: .*{why}"):
        load_scene(p, [f"friction.nu_r={value}"])


def test_the_files_own_error_keeps_its_line_with_an_unrelated_override(tmp_path):
    p = tmp_path / "s.toml"
    p.write_text(FRICTION)
    with pytest.raises(ScenarioError, match=r"s\.toml: friction\.nu_s: give both .* \(line \d+\)$"):
        load_scene(p, ["abrasion.rate=2"])


def test_a_scene_with_overrides_is_validated_once(tmp_path, monkeypatch):
    """With overrides (or a seed) the scene is validated once, with them; the file alone only when that fails,
    to tell its own error from an override's (calibration validates every candidate this way: half the work)."""
    from beachsim.scenes import load as load_module

    calls = []
    real = load_module._validate
    monkeypatch.setattr(load_module, "_validate", lambda *a, **k: calls.append(a[1]) or real(*a, **k))
    p = tmp_path / "s.toml"
    p.write_text(FRICTION)
    load_scene(p, ["friction.nu_r=0.2"], seed=3)
    assert len(calls) == 1 and "with --set friction.nu_r=0.2 --set seed=3" in calls[0]
    calls.clear()
    with pytest.raises(ScenarioError, match=r"s\.toml: friction\.nu_s: give both .* \(line \d+\)$"):
        load_scene(p, ["abrasion.rate=2"])  # the file's own error: found with the override, told by the file alone
    assert len(calls) == 2 and "with --set abrasion.rate=2" in calls[0] and "--set" not in calls[1]
