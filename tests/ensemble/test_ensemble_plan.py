"""Ensemble planning without a cluster: the [ensemble] section, --sweep parsing, cases, store layout, statistics."""
from __future__ import annotations

import json

import numpy as np
import pytest
import xarray as xr
from hypothesis import given
from hypothesis import strategies as hs

from beachsim import ensemble
from beachsim.ensemble import store as st
from beachsim.scenes import ScenarioError, load_scene
from beachsim.scenes.ensemble_schema import parse_sweep, sweep_cases, toml_value
from beachsim.scenes.overrides import parse_override

SMALL = ["initial.count=400", "domain.n_cells=10", "time.t_end=0.2", "time.output_every=5"]


def _scene_file(tmp_path, body: str):
    p = tmp_path / "ens.toml"
    p.write_text("# a test scene\nprocesses = [\"transport\", \"abrasion\", \"friction\"]\n" + body)
    return p


def test_parse_sweep_lists_words_and_numbers():
    assert parse_sweep("friction.fixed_point=[0.5,0.8],[0.45,0.85]") == \
        ("friction.fixed_point", [[0.5, 0.8], [0.45, 0.85]])
    assert parse_sweep("abrasion.rate=0.5, 1, 2.0") == ("abrasion.rate", [0.5, 1, 2.0])
    assert parse_sweep("friction.law=friction10,friction_multi") == ("friction.law", ["friction10", "friction_multi"])
    assert parse_sweep('title="a,b","c"') == ("title", ["a,b", "c"])
    for bad in ("abrasion.rate", "abrasion.rate=1,,2", "abrasion.rate=[1,"):
        with pytest.raises(ScenarioError, match="--sweep"):
            parse_sweep(bad)


@given(hs.lists(hs.one_of(hs.integers(-10**6, 10**6), hs.floats(allow_nan=False, allow_infinity=False),
                          hs.booleans(), hs.text(max_size=8),
                          hs.lists(hs.floats(allow_nan=False, allow_infinity=False), max_size=3)),
                min_size=1, max_size=4))
def test_case_overrides_parse_back_to_the_values(values):
    """Each case's --set form parses back to exactly its value (what a single run of the case is given)."""
    for v in values:
        assert parse_override(f"k={toml_value(v)}")[1] == v


def test_cases_are_the_cartesian_product_first_key_slowest():
    cases = sweep_cases({"a.x": [1, 2], "b.y": ["p", "q", "r"]})
    assert [c.values for c in cases] == [{"a.x": a, "b.y": b} for a in (1, 2) for b in "pqr"]
    assert cases[4].overrides == ("a.x=2", 'b.y="q"')
    assert [c.overrides for c in sweep_cases({})] == [()]


def test_scene_section_is_validated_and_kept_out_of_the_config(tmp_path):
    p = _scene_file(tmp_path, "[ensemble]\nmembers = 4\n[ensemble.sweep]\nfriction.fixed_point = "
                    "[[0.5, 0.8], [0.45, 0.85]]\n\"abrasion.rate\" = [0.5, 1.0]\n")
    sc = load_scene(p)
    assert sc.ensemble == {"members": 4, "sweep": {"friction.fixed_point": [[0.5, 0.8], [0.45, 0.85]],
                                                   "abrasion.rate": [0.5, 1.0]}}
    assert "ensemble" not in sc.config
    assert load_scene(p, ["ensemble.members=2"]).ensemble["members"] == 2


@pytest.mark.parametrize("body, match", [
    ("[ensemble]\nmembers = 0\n", r"ensemble\.members: .*got 0.*integer in \[1, "),
    ("[ensemble]\nmemebrs = 3\n", r"ensemble\.memebrs: unknown key; did you mean 'ensemble\.members'"),
    ("[ensemble.sweep]\nfriction.fixed_point = [[0.5, 0.8], [0.6, 0.5]]\n",
     r"ensemble\.sweep\.friction\.fixed_point\[1\]: value \[0\.6, 0\.5\] is not allowed: .*friction\.fixed_point"),
    ("[ensemble.sweep]\nabrasion.rat = [1.0]\n", r"ensemble\.sweep\.abrasion\.rat\[0\].*unknown key"),
    ("[ensemble.sweep]\nseed = [1, 2]\n", r"ensemble\.sweep\.seed: cannot be swept"),
    ("[ensemble.sweep]\nabrasion.rate = []\n", r"non-empty list"),
    ("[ensemble.sweep]\nabrasion.rate = [1.0, 1.0]\n", r"must not repeat a value"),
])
def test_bad_ensemble_section_is_one_clear_error(tmp_path, body, match):
    with pytest.raises(ScenarioError, match=match):
        load_scene(_scene_file(tmp_path, body))


def test_plan_merges_cli_sweep_and_checks_every_case():
    plan = ensemble.plan_ensemble("combined", members=3, sweep=["abrasion.rate=0.5,1.0",
                                                                "friction.fixed_point=[0.5,0.8],[0.45,0.85]"],
                                  overrides=SMALL)
    assert len(plan.cases) == 4 and plan.members == 3
    assert plan.member_config(3, 1)["seed"] == int(plan.seeds[1])
    assert plan.member_config(3, 1)["friction"]["fixed_point"] == [0.45, 0.85]
    assert plan.member_config(3, 1)["abrasion"]["rate"] == 1.0
    with pytest.raises(ScenarioError, match="members"):
        ensemble.plan_ensemble("combined", members=0)
    with pytest.raises(ScenarioError, match="swept twice"):
        ensemble.plan_ensemble("combined", sweep=["abrasion.rate=1", "abrasion.rate=2"])
    with pytest.raises(ScenarioError, match="experiment"):
        ensemble.plan_ensemble("paper_friction_attractor")


def test_member_seeds_do_not_depend_on_the_member_count():
    for seed in (0, 1, 2**63 - 1):
        a, b = ensemble.member_seeds(seed, 3), ensemble.member_seeds(seed, 7)
        assert a.tolist() == b[:3].tolist() and len(set(b.tolist())) == 7


def test_template_coordinates_of_a_sweep():
    plan = ensemble.plan_ensemble("combined", members=2, sweep={"abrasion.rate": [0.5, 1.0],
                                                                "friction.law": ["friction10", "friction_multi"],
                                                                "friction.fixed_point": [[0.5, 0.8]]},
                                  overrides=SMALL)
    ds = st.template(plan)
    assert ds.sizes["case"] == 4 and ds.sizes["member"] == 2
    assert ds["abrasion.rate"].values.tolist() == [0.5, 0.5, 1.0, 1.0]
    assert ds["friction.law"].values.tolist() == ["friction10", "friction_multi"] * 2
    assert ds["friction.fixed_point"].dims == ("case", "friction.fixed_point_index")
    assert ds.case_overrides.values[1] == 'abrasion.rate=0.5 friction.law="friction_multi" ' \
                                          'friction.fixed_point=[0.5, 0.8]'
    assert ds.mean_length.dims == ("case", "member", "time", "x")
    assert ds.mean_length.data.chunksize[:2] == (1, 1)
    assert np.array_equal(ds.time.values, st.output_times(plan.configs[0]))
    assert [json.loads(c)["abrasion"]["rate"] for c in ds.case_config_json.values] == [0.5, 0.5, 1.0, 1.0]


def test_every_member_has_its_own_chunks(tmp_path):
    """Workers write whole chunks of their own member only: no chunk spans two members or two cases."""
    import zarr

    plan = ensemble.plan_ensemble("combined", members=3, sweep={"abrasion.rate": [0.5, 1.0]}, overrides=SMALL)
    st.create(tmp_path / "s.zarr", plan)
    g = zarr.open_group(str(tmp_path / "s.zarr"), mode="r")
    per_member = [k for k, a in g.arrays() if tuple(a.metadata.dimension_names[:2]) == ("case", "member")]
    assert {"member_status", "member_message", "member_attrs", "mean_length", "count"} <= set(per_member)
    for k in per_member:
        assert g[k].chunks[:2] == (1, 1), k
        assert g[k].chunks[2:] == g[k].shape[2:], k


def test_sweep_changing_the_output_grid_is_refused():
    plan = ensemble.plan_ensemble("combined", sweep={"domain.n_cells": [10, 20]}, overrides=SMALL)
    with pytest.raises(ValueError, match="changes the output grid"):
        st.template(plan)


def _synthetic(values: np.ndarray, status: np.ndarray) -> xr.Dataset:
    return xr.Dataset({"v": (("case", "member", "time"), values),
                       "member_status": (("case", "member"), status)})


@given(hs.integers(0, 2**32 - 1))
def test_stats_over_completed_members_only(seed):
    rng = np.random.default_rng(seed)
    vals = rng.normal(size=(2, 6, 3))
    status = np.full((2, 6), st.COMPLETED, dtype="i1")
    status[0, [1, 4]] = st.FAILED
    status[1, 5] = st.PENDING
    s = ensemble.ensemble_stats(_synthetic(vals, status), quantiles=(0.1, 0.5))
    for c in range(2):
        ok = vals[c][status[c] == st.COMPLETED]
        assert np.allclose(s.v_mean.values[c], ok.mean(axis=0), rtol=1e-12, atol=1e-14)
        assert np.allclose(s.v_std.values[c], ok.std(axis=0, ddof=1), rtol=1e-12, atol=1e-14)
        assert np.allclose(s.v_quantile.values[:, c], np.quantile(ok, [0.1, 0.5], axis=0), rtol=1e-12, atol=1e-14)
    assert s.n_members.values.tolist() == [4, 5]
    with pytest.raises(ValueError, match="quantiles"):
        ensemble.ensemble_stats(_synthetic(vals, status), quantiles=(1.5,))


def test_distance_to_point_is_the_count_weighted_mean_shape():
    ds = xr.Dataset({"count": (("case", "member", "time", "x"), np.array([[[[1, 3]]]])),
                     "mean_y1": (("case", "member", "time", "x"), np.array([[[[0.2, 0.6]]]])),
                     "mean_y2": (("case", "member", "time", "x"), np.array([[[[0.4, 0.8]]]]))})
    d = ensemble.distance_to_point(ds, [0.5, 0.7])
    assert np.isclose(float(d.squeeze()), np.hypot(0.5 - 0.5, 0.7 - 0.7), atol=1e-15)
    d = ensemble.distance_to_point(ds, [0.5, 0.8])
    assert np.isclose(float(d.squeeze()), 0.1, rtol=1e-12)


@pytest.mark.parametrize("extra, match", [
    (["--members", "0"], "ensemble.members"),
    (["--workers", "0"], "--workers 0"),
    (["--sweep", "abrasion.rate=1,-1"], "abrasion.rate"),
    (["--sweep", "friction.fixed_point"], "--sweep"),
])
def test_cli_invalid_input_exits_2_and_writes_nothing(tmp_path, monkeypatch, capsys, extra, match):
    from beachsim.cli.app import main

    monkeypatch.chdir(tmp_path)
    assert main(["ensemble", "combined"] + extra) == 2
    err = capsys.readouterr().err
    assert err.startswith("beachsim: invalid input:") and match in err and len(err.strip().splitlines()) == 1
    assert list(tmp_path.iterdir()) == []


def test_more_runs_than_the_limit_are_refused_before_any_case_is_made(monkeypatch):
    """Finding 12 of issue 26: 101 x 100 swept values (10100 cases) are refused at once, naming the sweep's
    sizes and the limit, before one case is validated or loaded (no case costs anything here)."""
    from beachsim.scenes import ensemble_schema

    made = []
    monkeypatch.setattr(ensemble.plan, "sweep_cases", lambda sweep: made.append(sweep) or [])
    a = ",".join(str(1.0 + i / 1000) for i in range(101))
    b = ",".join(str(0.1 + i / 1000) for i in range(100))
    with pytest.raises(ScenarioError) as e:
        ensemble.plan_ensemble("combined", sweep=[f"abrasion.rate={a}", f"transport.diffusivity={b}"])
    msg = str(e.value)
    assert "ensemble.sweep: 101 (abrasion.rate) x 100 (transport.diffusivity) = 10100 case(s)" in msg
    assert f"at most {ensemble_schema.MAX_RUNS} runs" in msg and "--set seed=" in msg
    assert made == []
    with pytest.raises(ScenarioError, match=r"51 \(abrasion.rate\) = 51 case\(s\) x 200 member\(s\) = 10200 runs"):
        ensemble.plan_ensemble("combined", members=200, sweep=["abrasion.rate=" + ",".join(map(str, range(1, 52)))])
    with pytest.raises(ScenarioError, match=r"ensemble.members: .*allowed: integer in \[1, 10000\]"):
        ensemble.plan_ensemble("combined", members=10 ** 6)


def test_a_sweep_of_a_million_values_is_refused_before_its_values_are_parsed(monkeypatch):
    from beachsim.scenes import ensemble_schema

    monkeypatch.setattr(ensemble_schema, "parse_override", lambda s: pytest.fail("parsed a value"))
    with pytest.raises(ScenarioError, match=r"--sweep abrasion.rate=...: 1000000 values .* at most 10000 runs"):
        parse_sweep("abrasion.rate=" + ",".join(["1"] * 10 ** 6))


def test_the_largest_ensemble_is_accepted():
    from beachsim.scenes.ensemble_schema import MAX_RUNS, check_runs

    check_runs({"abrasion.rate": [1.0, 2.0]}, MAX_RUNS // 2, "s")
    with pytest.raises(ValueError, match="ensemble.sweep"):
        check_runs({"abrasion.rate": [1.0, 2.0]}, MAX_RUNS // 2 + 1, "s")


def test_template_time_keeps_the_scene_clock():
    """A scene with time.unit_seconds gives the store's time the same unit_seconds as a single run's file (the
    figures' physical time axes); without it the time has none."""
    with_clock = st.template(ensemble.plan_ensemble("chesil_year_ensemble", members=2))
    assert with_clock.time.attrs["unit_seconds"] == 1.0
    assert "unit_seconds" not in st.template(ensemble.plan_ensemble("combined", members=2)).time.attrs


@given(hs.integers(0, 300), hs.integers(1, 8))
def test_task_groups_cover_every_member_once_in_order(n, workers):
    """``task_groups``: consecutive groups covering 0..n-1 once; ``"auto"`` makes one task per worker (one member
    per task when there are fewer members than workers), sizes within one of each other; an integer is the
    largest group size."""
    from beachsim.ensemble.run import task_groups

    auto = task_groups(n, workers, "auto")
    assert [i for g in auto for i in g] == list(range(n))
    assert all(len(g) >= 1 for g in auto)
    if n:
        sizes = [len(g) for g in auto]
        assert max(sizes) - min(sizes) <= 1
        assert len(auto) == min(n, workers)
    for per in (1, 2, 5):
        g = task_groups(n, workers, per)
        assert [i for r in g for i in r] == list(range(n)) and all(1 <= len(r) <= per for r in g)
        assert all(len(r) == per for r in g[:-1])
