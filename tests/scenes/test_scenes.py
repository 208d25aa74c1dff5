"""Scene files: TOML errors with lines, unknown keys with the closest key, overrides, experiments."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from hypothesis import given, settings
from hypothesis import strategies as st

from beachsim.paper import runners
from beachsim.box import flows
from beachsim import scenes as sc
from beachsim.scenes import ScenarioError

BEACH = """# a small beach
title = "t"
seed = 4
processes = ["transport", "abrasion"]

[domain]
length = 10.0
n_cells = 5

[initial]
count = 100
"""

STEADY = """# two steady-state pebbles
[experiment]
kind = "steady_state"

[pebbles]
names = ["a", "b"]
y0 = [[0.278, 0.329, 1.0], [0.83, 0.91, 1.0]]

[abrader]
z = [[1.0, 1.0, 0.5], [1.0, 1.0, 0.1]]
"""


def _write(tmp_path, text, name="scene.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


# ------------------------------------------------------------------ reading TOML
def test_malformed_toml_reports_file_and_line(tmp_path):
    p = _write(tmp_path, BEACH.replace("n_cells = 5", "n_cells = = 5"))
    with pytest.raises(ScenarioError) as e:
        sc.load_scene(p)
    msg = str(e.value)
    line = BEACH.splitlines().index("n_cells = 5") + 1
    assert msg.startswith(f"{p}:{line}:") and "malformed TOML" in msg and "n_cells" in msg


def test_unreadable_and_unknown_scenes(tmp_path):
    with pytest.raises(ScenarioError, match="neither a file nor a shipped scene.*did you mean 'combined'"):
        sc.resolve_scene("combnied")
    with pytest.raises(ScenarioError, match="is a directory; a scene file .* must be a regular file"):
        sc.read_toml(tmp_path)  # a directory


def test_unknown_key_names_file_key_closest_and_line(tmp_path):
    p = _write(tmp_path, BEACH.replace("n_cells = 5", "n_cell = 5"))
    with pytest.raises(ScenarioError) as e:
        sc.load_scene(p)
    msg = str(e.value)
    line = BEACH.splitlines().index("n_cells = 5") + 1
    assert str(p) in msg and "domain.n_cell" in msg and "'domain.n_cells'" in msg and f"(line {line})" in msg
    assert "\n" not in msg


def test_out_of_range_value_names_key_value_and_range(tmp_path):
    p = _write(tmp_path, BEACH.replace("count = 100", "count = -3"))
    with pytest.raises(ScenarioError) as e:
        sc.load_scene(p)
    msg = str(e.value)
    assert "initial.count" in msg and "-3" in msg and "[0, " in msg


def test_wrong_type_is_reported(tmp_path):
    p = _write(tmp_path, BEACH.replace("length = 10.0", 'length = "long"'))
    with pytest.raises(ScenarioError, match="domain.length.*must be a number.*'long'"):
        sc.load_scene(p)


def test_key_line_finds_dotted_keys(tmp_path):
    p = _write(tmp_path, BEACH)
    lines = BEACH.splitlines()
    assert sc.key_line(p, "domain.length") == lines.index("length = 10.0") + 1
    assert sc.key_line(p, "seed") == lines.index("seed = 4") + 1
    assert sc.key_line(p, "initial") == lines.index("[initial]") + 1
    assert sc.key_line(p, "output.complevel") is None


def test_description_is_the_first_comment(tmp_path):
    assert sc.describe(_write(tmp_path, BEACH)) == "a small beach"
    assert sc.describe(_write(tmp_path, "seed = 1\n# late", "b.toml")) == ""


# ------------------------------------------------------------------ overrides
@pytest.mark.parametrize("expr, keys, value", [
    ("abrasion.rate=2.0", ["abrasion", "rate"], 2.0),
    ("domain.n_cells = 7", ["domain", "n_cells"], 7),
    ("friction.law=friction_multi", ["friction", "law"], "friction_multi"),
    ('title="a b"', ["title"], "a b"),
    ("friction.fixed_point=[0.4, 0.7]", ["friction", "fixed_point"], [0.4, 0.7]),
    ("output.snapshot_times=[]", ["output", "snapshot_times"], []),
])
def test_parse_override(expr, keys, value):
    assert sc.parse_override(expr) == (keys, value)


@pytest.mark.parametrize("expr, match", [
    ("abrasion.rate", "KEY=VALUE"), ("=3", "KEY must be"), ("a..b=1", "KEY must be"),
    ("abrasion.rate=", "missing VALUE"), ("title=a b", "not a TOML value"),
])
def test_bad_overrides(expr, match):
    with pytest.raises(ScenarioError, match=match):
        sc.parse_override(expr)


def test_apply_override_copies_and_creates_sections():
    cfg = {"domain": {"length": 1.0}}
    out = sc.apply_override(cfg, "time.dt=0.5")
    assert out == {"domain": {"length": 1.0}, "time": {"dt": 0.5}} and cfg == {"domain": {"length": 1.0}}
    with pytest.raises(ScenarioError, match="'domain.length' is a value"):
        sc.apply_override(cfg, "domain.length.x=1")


@settings(max_examples=50, deadline=None)
@given(st.lists(st.sampled_from(["a", "b", "c"]), min_size=1, max_size=4), st.integers(-10**6, 10**6))
def test_override_sets_exactly_that_key(path, value):
    cfg = {"z": {"w": 1}}
    out = sc.apply_override(cfg, ".".join(path) + f"={value}")
    node = out
    for p in path:
        node = node[p]
    assert node == value and out["z"] == {"w": 1}


def test_overrides_are_validated_and_named(tmp_path):
    p = _write(tmp_path, BEACH)
    s = sc.load_scene(p, ["domain.n_cells=9", "abrasion.rate=2.5"], seed=11)
    assert s.config["domain"]["n_cells"] == 9 and s.config["abrasion"]["rate"] == 2.5
    assert s.config["seed"] == 11 and s.overrides[-1] == "seed=11"
    with pytest.raises(ScenarioError) as e:
        sc.load_scene(p, ["abrasion.rat=2"])
    assert "--set abrasion.rat=2" in str(e.value) and "'abrasion.rate'" in str(e.value)
    with pytest.raises(ScenarioError, match="--set abrasion.rate=-1.*abrasion.rate"):
        sc.load_scene(p, ["abrasion.rate=-1"])


def test_scene_from_a_mapping():
    s = sc.load_scene({"domain": {"n_cells": 3}}, name="mine")
    assert s.name == "mine" and s.kind == "beach" and s.path is None and s.config["domain"]["n_cells"] == 3


# ------------------------------------------------------------------ shipped scenes
@pytest.mark.parametrize("name", sc.shipped_scenes())
def test_every_shipped_scene_validates_and_is_described(name):
    s = sc.load_scene(name)
    assert s.description and s.name == name
    assert s.kind in ("beach",) + tuple(sc.EXPERIMENT_KINDS)
    assert len(sc.scale_up_hint(s.path)) > 10  # every scene says how to scale it up


def test_the_issue_s_scenes_are_shipped():
    names = set(sc.shipped_scenes())
    assert {"pure_abrasion", "pure_transport", "combined", "shape_grading", "supply_and_export"} <= names
    kinds = {k for _, k, _ in sc.list_scenes()}
    assert {"beach", "steady_state", "self_dual"} <= kinds


def test_comparison_scenes_differ_only_in_processes():
    # the README comparison is fair only if the three scenes share population, friction, time and seed
    cfgs = {n: sc.load_scene(n).config for n in ("pure_abrasion", "pure_transport", "combined")}
    for n, c in cfgs.items():
        for sec in ("initial", "time", "domain", "output"):
            assert c[sec] == cfgs["combined"][sec], (n, sec)
        assert c["seed"] == cfgs["combined"]["seed"]
    assert cfgs["pure_abrasion"]["friction"] == cfgs["combined"]["friction"]
    assert set(cfgs["combined"]["processes"]) == set(cfgs["pure_abrasion"]["processes"]) | {"transport"}
    assert cfgs["pure_transport"]["processes"] == ["transport"]


# ------------------------------------------------------------------ experiment scenes
def test_experiment_validation_errors(tmp_path):
    p = _write(tmp_path, STEADY)
    cases = [
        ("experiment.kind=steady", "experiment.kind.*did you mean 'steady_state'"),
        ("pebbles.yo=[[0.5,0.6,1]]", "pebbles.yo: unknown key; did you mean 'pebbles.y0'"),
        ("pebbles.y0=[[0.9,0.5,1.0],[0.5,0.6,1.0]]", r"pebbles.y0\[0\].*y1.*<=.*y2"),
        ("pebbles.y0=[[0.5,0.6,-1.0],[0.5,0.6,1.0]]", r"pebbles.y0\[0\]\[2\].*\(0, inf\)"),
        ("abrader.z=[[1,1,1],[1,1,1],[1,1,1]]", "abrader.z: needs 1 abrader or one per pebble"),
        ("friction.nu_s=1.0", "give both nu_s and nu_r"),
        ('friction.fixed_point=[0.5, 0.8]', "law.*'none'"),
        ("pebbles.names=['a']", "one name per pebble"),
        ("sweep.n_seeds=3", "not used by experiment kind 'steady_state'"),
        ("experiment.rtol=0.5", r"experiment.rtol: is above the allowed range; got 0.5; allowed: \(0, 0.001\]"),
    ]
    for ov, match in cases:
        with pytest.raises(ScenarioError, match=match):
            sc.load_scene(p, [ov])


def test_friction_law_needs_coefficients_or_fixed_point(tmp_path):
    p = _write(tmp_path, STEADY)
    with pytest.raises(ScenarioError, match="needs nu_s and nu_r or a fixed_point"):
        sc.load_scene(p, ["friction.law=friction10"])
    with pytest.raises(ScenarioError, match="not both"):
        sc.load_scene(p, ["friction.law=friction10", "friction.nu_s=1", "friction.nu_r=1",
                          "friction.fixed_point=[0.5,0.8]"])
    s = sc.load_scene(p, ["friction.law=friction_multi", "friction.fixed_point=[0.5,0.8]"])
    assert sc.experiment_friction(s.config) == ("friction_multi",
                                                *flows.critical_friction(0.5, 0.8, law="friction_multi"))


def test_pack_unpack_round_trip_through_netcdf(tmp_path):
    runs = {"short": flows.self_dual((0.3, 0.5, 0.5)), "long": flows.self_dual((0.3, 0.5, 5.0))}
    packed = runners.pack_runs(runs, {"scene": "x"})
    assert packed.sizes["run"] == 2 and packed.sizes["sample"] == max(r.sizes["time"] for r in runs.values())
    packed.to_netcdf(tmp_path / "p.nc")
    with xr.open_dataset(tmp_path / "p.nc") as d:
        back = runners.unpack_runs(d.load())
    for name, r in runs.items():
        for v in ("time", "y1", "y2", "y3", "u1"):
            np.testing.assert_array_equal(back[name][v].values, r[v].values)
        assert back[name].attrs["status"] == r.attrs["status"] and back[name].attrs["scene"] == "x"


def test_steady_state_experiment_matches_the_flow_and_is_reproducible(tmp_path):
    s = sc.load_scene(_write(tmp_path, STEADY))
    a = runners.run_experiment(s)
    b = runners.run_experiment(s)
    xr.testing.assert_identical(a, b)
    ref = flows.steady_state((0.83, 0.91, 1.0), (1.0, 1.0, 0.1), rtol=1e-10)
    got = runners.unpack_runs(a)["b"]
    np.testing.assert_array_equal(got.y1.values, ref.y1.values)
    cfg = json.loads(a.attrs["config"])
    assert cfg["pebbles"]["names"] == ["a", "b"] and a.attrs["seed"] == 0 and a.attrs["interrupted"] == 0


def test_stop_request_keeps_completed_trajectories(tmp_path):
    s = sc.load_scene(_write(tmp_path, STEADY))
    done = []
    ds = runners.run_experiment(s, progress=lambda k, n: done.append(k), stop=lambda: len(done) >= 1)
    assert list(ds.run.values) == ["a"] and ds.attrs["interrupted"] == 1


def test_friction_attractor_scene_converges_to_its_fixed_point():
    # Fig. 5a: every start ends at (0.5, 0.8). The shape time available before a
    # 10 mm pebble turns to sand is ~ln(10 / 1e-3) / |dy3/dt| per mm; with the
    # slow eigenvalue -6.26 this leaves distances far below 1e-2.
    ds = runners.run_experiment(sc.load_scene("paper_friction_attractor"))
    for name, r in runners.unpack_runs(ds).items():
        d0 = np.hypot(float(r.y1[0]) - 0.5, float(r.y2[0]) - 0.8)
        d1 = np.hypot(float(r.y1[-1]) - 0.5, float(r.y2[-1]) - 0.8)
        assert d1 < 1e-2 and d1 < d0 / 10, name


def test_friction_saddle_scene_splits_between_sphere_and_flat():
    # Fig. 5b: with friction_multi the fixed point is a saddle; S and y1 -> 0 attract
    ds = runners.run_experiment(sc.load_scene("paper_friction_saddle"))
    ends = [(float(r.y1[-1]), float(r.y2[-1])) for r in runners.unpack_runs(ds).values()]
    assert any(a > 0.85 for a, _ in ends) and any(a < 0.1 for a, _ in ends)
    assert all(np.hypot(a - 0.5, b - 0.8) > 0.05 for a, b in ends)  # nobody is captured by the saddle


# ------------------------------------------------------------------ configuration stored in files
def test_friction_of_reads_beach_experiment_and_flow_files():
    beach = {"config": json.dumps({"processes": ["abrasion", "friction"], "friction": {
        "law": "friction_multi", "nu_s": None, "nu_r": None, "fixed_point": [0.5, 0.8]}})}
    law, nu_s, nu_r = sc.friction_of(beach)
    assert law == "friction_multi" and (nu_s, nu_r) == flows.critical_friction(0.5, 0.8, law="friction_multi")
    no_fric = {"config": json.dumps({"processes": ["abrasion"], "friction": {"law": "friction10", "nu_s": 1.0,
                                                                            "nu_r": 1.0}})}
    assert sc.friction_of(no_fric) is None
    assert sc.friction_of({"law": "friction10", "nu_s": 1.0, "nu_r": 2.0}) == ("friction10", 1.0, 2.0)
    assert sc.friction_of({"law": "friction10", "nu_s": 0.0, "nu_r": 0.0}) is None
    assert sc.config_from_attrs({"config": "{not json"}) is None


def test_schema_markdown_lists_every_key():
    md = sc.schema_markdown(experiment=True)
    for sec, keys in sc.EXPERIMENT_SCHEMA.items():
        for k in keys:
            assert f"`{sec}.{k}`" in md
    beach_md = sc.schema_markdown()
    assert "`domain.n_cells`" in beach_md and "`friction.fixed_point`" in beach_md


def test_sweep_defaults_are_the_multi_body_experiment_s():
    from beachsim import multibody
    from beachsim.multibody import experiments as mx

    sw = sc.EXPERIMENT_SCHEMA["sweep"]
    assert sw["sigmas"].default == list(mx.SIGMAS)
    assert sw["n_pebbles"].default == mx.SEGREGATION["n"] and sw["dt"].default == mx.SEGREGATION["dt"]
    assert sw["tau"].default == multibody.TAU_EVAL
    assert set(sw["sigma_rule"].choices) == set(multibody.SIGMA_RULES)
    assert sw["sigma_rule"].default == multibody.DEFAULT_SIGMA_RULE


def test_sigma_sweep_experiment_layout_and_stop(tmp_path):
    s = sc.load_scene("paper_sigma_sweep", ["sweep.sigmas=[inf, 0.3]", "sweep.n_seeds=2", "sweep.n_pebbles=16"])
    ds = runners.run_experiment(s)
    assert ds.sizes == {"sigma": 2, "seed": 2} and np.isinf(ds.sigma.values[0])
    assert list(ds.seed.values) == [0, 1] and ds.attrs["law"] == "friction10"
    ds.to_netcdf(tmp_path / "s.nc")  # inf and the attributes survive netCDF
    assert np.isinf(xr.load_dataset(tmp_path / "s.nc").sigma.values[0])
    done = []
    part = runners.run_experiment(s, progress=lambda k, n: done.append(k), stop=lambda: bool(done))
    assert part.sizes["sigma"] == 1 and part.attrs["interrupted"] == 1
    with pytest.raises(ScenarioError, match=r"sweep.sigmas\[0\].*> 0 or inf"):
        sc.load_scene("paper_sigma_sweep", ["sweep.sigmas=[-1.0]"])
    with pytest.raises(ScenarioError, match="friction.fixed_point.*sigma_sweep"):
        sc.load_scene({"experiment": {"kind": "sigma_sweep"},
                       "friction": {"law": "friction10", "nu_s": 1.0, "nu_r": 1.0}})


def test_docs_scenarios_md_is_up_to_date():
    doc = Path(__file__).resolve().parents[2] / "docs" / "scenarios.md"
    if sc.update_doc(doc, check=True):
        import difflib

        from beachsim.scenes.docs import DOC_BLOCKS

        text = doc.read_text()
        diff = [line for name, make in DOC_BLOCKS.items() if f"<!-- generated: {name} -->" in text
                for line in difflib.unified_diff(text.split(f"<!-- generated: {name} -->")[1].split(
                    f"<!-- end generated: {name} -->")[0].strip().splitlines(), make().strip().splitlines(),
                    name, "generated", lineterm="", n=0)]
        pytest.fail("regenerate with: beachsim schema --update-doc docs/scenarios.md\n" + "\n".join(diff[:20]))


def test_update_doc_rewrites_only_the_generated_blocks(tmp_path):
    p = tmp_path / "d.md"
    blocks = "".join(f"<!-- generated: {n} -->\nSTALE_TEXT\n<!-- end generated: {n} -->\nkeep {n}\n" for n in sc.DOC_BLOCKS)
    p.write_text("intro\n" + blocks)
    assert sc.update_doc(p) and not sc.update_doc(p)
    text = p.read_text()
    assert text.startswith("intro\n") and "STALE_TEXT" not in text and all(f"keep {n}" in text for n in sc.DOC_BLOCKS)
    assert "`combined`" in text and "`initial.count`" in text and "`pebbles.y0`" in text
    p.write_text("no markers")
    with pytest.raises(ScenarioError, match="missing the markers"):
        sc.update_doc(p)
