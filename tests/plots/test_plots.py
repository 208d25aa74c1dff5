"""Figures: produced with the expected axes, labels and artists; their derived content checked.

No pixel hashes and no timing: each test inspects the Figure's artists and,
where a figure encodes a derived quantity (zone densities, fixed points,
turning points), checks that quantity against its definition.
"""
from __future__ import annotations

import json

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest
import xarray as xr
from hypothesis import given, settings
from hypothesis import strategies as st
from matplotlib.collections import QuadMesh

from beachsim.box import flows
from beachsim.box.analysis import loitering_sizes, self_dual_field_kernel
from beachsim.box.friction import law_code
from beachsim.plots import beach, compare, paper_flows, zingg
from beachsim.plots._common import count_weighted_mean, edges, zone_masks
from beachsim.plots.output import figures_for, output_kind, plot_file
from beachsim.plots.synthetic import synthetic_beach_dataset

FRICTION_CFG = json.dumps({"processes": ["transport", "abrasion", "friction"],
                           "friction": {"law": "friction10", "nu_s": None, "nu_r": None, "fixed_point": [0.5, 0.8]}})


@pytest.fixture(scope="module")
def ds():
    d = synthetic_beach_dataset(seed=3)
    d.attrs["config"] = FRICTION_CFG
    return d


def _gids(fig, gid):
    return [a for ax in fig.axes for a in ax.get_children() if getattr(a, "get_gid", lambda: None)() == gid]


def _gids_in(ax, gid):
    return [a for a in ax.get_children() if getattr(a, "get_gid", lambda: None)() == gid]


def _meshes(ax):
    return [c for c in ax.collections if isinstance(c, QuadMesh)]


def _panels(fig):
    """Data panels holding a mesh (colour bars also hold one: excluded)."""
    return [ax for ax in fig.axes if _meshes(ax) and ax.get_label() != "<colorbar>"]


# ------------------------------------------------------------------ Zingg plane helpers
@settings(max_examples=200, deadline=None)
@given(st.floats(1e-3, 1.0), st.floats(1e-3, 1.0))
def test_zingg_class_matches_zinggs_ratios(a, b):
    y1, y2 = min(a, b), max(a, b)
    il, si = y2, y1 / y2  # Zingg's I/L and S/I, thresholds 2/3
    if abs(si - 2 / 3) < 1e-12:  # on the ray y1 = (2/3) y2 the two forms may round differently
        return
    expect = {(True, False): "disc", (True, True): "equant", (False, False): "blade",
              (False, True): "rod"}[(il >= 2 / 3, si >= 2 / 3)]
    assert zingg.zingg_class(y1, y2)[()] == expect


@pytest.mark.parametrize("law", ["friction10", "friction_multi"])
@pytest.mark.parametrize("target", [(0.5, 0.8), (0.3, 0.6), (0.7, 0.9)])
def test_fixed_point_finder_recovers_the_critical_friction_point(law, target):
    nu_s, nu_r = flows.critical_friction(*target, law=law)
    pts = zingg.self_dual_fixed_points(nu_s, nu_r, law)
    assert any(np.hypot(p - target[0], q - target[1]) < 1e-7 for p, q, _ in pts)
    code = law_code(law)
    for p, q, kind in pts:  # every reported point is a genuine root in the open triangle
        assert 0 < p < q < 1
        assert np.max(np.abs(self_dual_field_kernel(p, q, nu_s, nu_r, code))) < 1e-9
        assert kind in ("stable node", "stable focus", "saddle", "unstable node", "unstable focus", "centre")


def test_fixed_point_types_at_the_paper_point():
    # section 4.4 / Fig. 5: friction10 gives a stable attractor, friction_multi a saddle
    for law, kind in (("friction10", "stable"), ("friction_multi", "saddle")):
        nu_s, nu_r = flows.critical_friction(0.5, 0.8, law=law)
        kinds = [k for p, q, k in zingg.self_dual_fixed_points(nu_s, nu_r, law) if abs(p - 0.5) + abs(q - 0.8) < 1e-7]
        assert len(kinds) == 1 and kinds[0].startswith(kind)


def test_collisional_flow_has_no_interior_fixed_point():
    assert zingg.self_dual_fixed_points(0.0, 0.0, "friction10") == []
    assert zingg.self_dual_fixed_points(1.0, 1.0, "none") == []


def test_fixed_point_finder_rejects_bad_input():
    with pytest.raises(ValueError, match="nu_s"):
        zingg.self_dual_fixed_points(-1.0, 1.0)
    with pytest.raises(ValueError, match="law"):
        zingg.self_dual_fixed_points(1.0, 1.0, "friction11")


# ------------------------------------------------------------------ paper figures (deterministic flows)
def test_fig1_has_three_component_panels():
    fig = paper_flows.fig1_component_flows(n=21)
    titles = [ax.get_title() for ax in fig.axes]
    assert len(fig.axes) == 3
    assert any("Eikonal" in t for t in titles) and any("Mean curvature" in t for t in titles)
    assert any("Gaussian" in t for t in titles)
    assert all(ax.get_xlabel().startswith("y1") and ax.get_ylabel().startswith("y2") for ax in fig.axes)
    assert len(_gids(fig, "sphere_S")) == 3


def test_fig3_reports_bracketing_everywhere_in_the_interior():
    # eqs (bracket1) and (neccond1): both conditions hold on the whole open triangle
    fig = paper_flows.fig3_bracketing(n=31)
    a, b = fig.axes[:2]
    assert "100.0%" in a.get_title() and "100.0%" in b.get_title()
    assert len(_gids(fig, "bracketing_sign")) == 2
    labels = [t.get_text() for t in a.get_legend().get_texts()]
    assert any("y'E" in s for s in labels) and any("y'G" in s for s in labels)


def test_turning_points_are_where_the_size_crosses_the_loitering_surface():
    # section 3.1: y_i decreases while y3 > lambda_i and increases below it, so at an
    # interior minimum of y_i the trajectory crosses y3 = lambda_i between the neighbouring samples
    runs = paper_flows.steady_state_runs()
    pts = paper_flows.turning_points(runs["type_II"])
    assert {p["axis"] for p in pts} == {1, 2} and all(p["kind"] == "min" for p in pts)
    ds = runs["type_II"]
    b, c = ds.attrs["b0"], ds.attrs["c0"]
    for p in pts:
        i = int(np.argmin(np.abs(ds.time.values - p["time"])))
        before = ds.isel(time=i - 1)
        after = ds.isel(time=i + 1)
        lam_b = loitering_sizes(float(before.y1), float(before.y2), b, c)[p["axis"] - 1]
        lam_a = loitering_sizes(float(after.y1), float(after.y2), b, c)[p["axis"] - 1]
        assert float(before.y3) > lam_b and float(after.y3) < lam_a
    # Type I (y3/z3 = 2 < 3 for a spherical abrader, below Bloore's bound): monotone, no turning point
    assert paper_flows.turning_points(runs["type_I"]) == []


def test_fig2a_marks_the_loitering_points():
    fig = paper_flows.fig2a_steady_state()
    ax = fig.axes[0]
    assert len(_gids(fig, "loitering_point")) == 2
    texts = [t.get_text() for t in ax.texts]
    assert any(t.startswith("L1") for t in texts) and any(t.startswith("L2") for t in texts)
    legend = " ".join(t.get_text() for t in ax.get_legend().get_texts())
    assert "0.278" in legend and "0.83" in legend and "0.5 mm" in legend and "0.1 mm" in legend


@pytest.mark.parametrize("law, kind", [("friction10", "stable node"), ("friction_multi", "saddle")])
def test_fig5_shows_fixed_point_type_and_coefficients(law, kind):
    runs, nu_s, nu_r = paper_flows.friction_runs(law, starts=((0.2, 0.3), (0.8, 0.95)), y3=5.0)
    fig = paper_flows.fig5_friction(law, runs=runs, n=21)
    title = fig.axes[0].get_title()
    assert kind in title and f"{nu_s:.4f}" in title and f"{nu_r:.4f}" in title
    assert len(_gids(fig, "fixed_point")) == 1
    assert (len(_gids(fig, "separatrix")) == 4) == (kind == "saddle")


def test_saddle_separatrices_leave_along_eigenvectors():
    nu_s, nu_r = flows.critical_friction(0.5, 0.8, law="friction_multi")
    curves = paper_flows.saddle_separatrices(0.5, 0.8, nu_s, nu_r, "friction_multi")
    assert set(curves) == {"stable+", "stable-", "unstable+", "unstable-"}
    for key, c in curves.items():
        d = np.hypot(c[0] - 0.5, c[1] - 0.8)
        assert d[0] < 1e-3 and d[-1] > 0.05, key  # starts at the saddle and moves away from it
    # the unstable manifold connects the saddle to the two attractors: S and the flat edge y1 -> 0
    ends = sorted(float(curves[k][0, -1]) for k in ("unstable+", "unstable-"))
    assert ends[0] < 0.05 and ends[1] > 0.9


# ------------------------------------------------------------------ beach output figures
def test_hovmoller_panels_and_colourbars(ds):
    fig = beach.hovmoller(ds)
    panels = _panels(fig)
    assert len(panels) == 3
    for ax, var in zip(panels, beach.HOVMOLLER_VARS):
        assert var in ax.get_title()
        assert "(m)" in ax.get_xlabel()
        mesh = _meshes(ax)[0]
        # one face per (time, x) cell, NaN means left blank (masked)
        assert mesh.get_array().shape == (ds.sizes["time"], ds.sizes["x"])
        assert np.ma.count_masked(mesh.get_array()) == int(np.isnan(ds[var].values).sum())
    assert len(fig.axes) == 6  # three panels, three colour bars


def test_cross_shore_profiles_at_chosen_times(ds):
    fig = beach.cross_shore_profiles(ds, times=[0, -1])
    ax_l = fig.axes[0]
    assert len(ax_l.get_lines()) == 2
    np.testing.assert_allclose(ax_l.get_lines()[1].get_ydata(), ds.mean_length.isel(time=-1).values)
    assert "mm" in ax_l.get_ylabel()
    assert len(fig.axes[1].get_lines()) == 4  # y1 and y2 at both times


def test_zone_masks_partition_the_cells(ds):
    for zones in (1, 2, 3, 5, [0.0, 7.5, 40.0]):
        masks = [m for _, m in zone_masks(ds, zones)]
        np.testing.assert_array_equal(np.sum(masks, axis=0), np.ones(ds.sizes["x"]))
    with pytest.raises(ValueError, match="zones"):
        zone_masks(ds, [5.0, 1.0])


def test_zone_shape_density_integrates_to_one(ds):
    area = np.outer(np.diff(edges(ds, "y1_bin")), np.diff(edges(ds, "y2_bin")))
    for _, mask in zone_masks(ds, 3):
        d = beach.zone_shape_density(ds, mask, 0)
        assert np.sum(d * area) == pytest.approx(1.0, rel=1e-12)


def test_zingg_by_zone_marks_sphere_classes_and_fixed_point(ds):
    fig = beach.zingg_by_zone(ds, zones=3)
    panels = _panels(fig)
    assert len(panels) == 3
    assert len(_gids(fig, "sphere_S")) == 3
    assert len(_gids(fig, "zingg_boundary")) == 6  # two boundaries per panel
    fps = _gids(fig, "fixed_point")
    assert len(fps) == 3
    x, y = fps[0].get_data()
    assert (x[0], y[0]) == pytest.approx((0.5, 0.8), abs=1e-7)
    assert "seaward" in panels[0].get_title() and "landward" in panels[-1].get_title()
    n_last = int(ds["count"].isel(time=-1).sum())
    assert sum(int(ax.get_title().split("\n")[1].split()[2]) for ax in panels) == n_last
    # each zone on its own scale: the mesh holds % of the zone's pebbles (sums to 100), its colour bar tops
    # at the zone's own largest bin, and the title gives the zone's Zingg-class fractions
    bars = [ax for ax in fig.axes if ax.get_label() == "<colorbar>"]
    assert len(bars) == 3
    for ax in panels:
        m = _gids_in(ax, "shape_density")[0]
        pct = m.get_array()
        assert float(pct.sum()) == pytest.approx(100.0, rel=1e-9)
        assert m.norm.vmax == pytest.approx(float(pct.max()))
        assert "disc" in ax.get_title() and "%" in ax.get_title()


def test_no_fixed_point_without_friction(ds):
    d = ds.copy()
    d.attrs["config"] = json.dumps({"processes": ["transport", "abrasion"], "friction": {"law": "friction10"}})
    assert beach.scene_fixed_points(d) == []
    fig = beach.zingg_by_zone(d)
    assert _gids(fig, "fixed_point") == [] and len(_gids(fig, "sphere_S")) == 3


def test_size_histograms_are_fractions(ds):
    fig = beach.size_histograms(ds, zones=2, times=(0, -1))
    assert len(fig.axes) == 2
    for ax in fig.axes:
        assert ax.get_xscale() == "log"
        for patch in ax.patches:  # stairs
            vals = patch.get_data().values
            assert vals.sum() == pytest.approx(1.0) or vals.sum() == 0.0


def test_shape_trajectories_follow_the_snapshots(ds):
    times, ids, y1, y2 = beach.snapshot_table(ds)
    assert times.size == ds.sizes["snapshot"] and ids.size == 12
    # pebble 100 + k is present in snapshots 0 .. n_p - 1 - k: absent ones are NaN
    assert np.isnan(y1[-1, -1]) and np.isfinite(y1[0, -1])
    fig = beach.shape_trajectories(ds, max_pebbles=5)
    assert len(_gids(fig, "trajectory")) == 5
    assert len(_gids(fig, "fixed_point")) == 1


def test_transect_map_of_a_geolocated_run(ds):
    d = ds.assign_coords(lon=("x", np.linspace(-2.50, -2.49, ds.sizes["x"])),
                         lat=("x", np.linspace(50.60, 50.61, ds.sizes["x"])))
    fig = beach.transect_map(d)
    pts = _gids(fig, "transect")[0]
    ok = np.isfinite(d.mean_length.isel(time=-1).values)  # empty cells are drawn hollow, uncoloured
    np.testing.assert_allclose(pts.get_offsets()[:, 0], d.lon.values[ok])
    np.testing.assert_allclose(pts.get_array(), d.mean_length.isel(time=-1).values[ok])
    assert fig.axes[0].get_aspect() == pytest.approx(1 / np.cos(np.deg2rad(50.605)))
    assert "transect_map" in figures_for(d) and "transect_map" not in figures_for(ds)


def test_missing_variables_are_named(ds):
    with pytest.raises(ValueError, match="mean_y2"):
        beach.hovmoller(ds.drop_vars("mean_y2"))
    with pytest.raises(ValueError, match="snapshot"):
        beach.shape_trajectories(synthetic_beach_dataset(snapshots=False))


# ------------------------------------------------------------------ comparison
def test_count_weighted_mean_matches_direct_computation(ds):
    m = count_weighted_mean(ds, "mean_length").values
    c = ds["count"].values
    v = np.nan_to_num(ds.mean_length.values)
    np.testing.assert_allclose(m, (c * v).sum(1) / c.sum(1), rtol=1e-12)


def test_compare_figures(ds):
    other = synthetic_beach_dataset(seed=4, grading=0.0, n_x=10)
    fig = compare.compare_profiles([ds, other], ["graded", "mixed"])
    assert len(fig.axes[0].get_lines()) == 4  # first and chosen time per run
    assert "graded" in fig.axes[0].get_legend().get_texts()[0].get_text()
    fig = compare.compare_zingg([ds, other], ["graded", "mixed"], zones=2)
    assert len(_panels(fig)) == 4
    assert len([ax for ax in fig.axes if ax.get_label() == "<colorbar>"]) == 4  # one per panel
    assert all("N = " in ax.get_title() for ax in _panels(fig))
    fig = compare.compare_time([ds, other], ["graded", "mixed"])
    np.testing.assert_allclose(fig.axes[0].get_lines()[0].get_ydata(), ds["count"].sum("x").values)
    fig = compare.compare_summary([ds, other, ds])
    assert len([ax for ax in fig.axes if ax.get_label() != "<colorbar>"]) == 12
    assert len([ax for ax in fig.axes if ax.get_label() == "<colorbar>"]) == 6
    assert compare.run_labels([ds, ds]) == ["synthetic", "synthetic (2)"]
    with pytest.raises(ValueError, match="labels"):
        compare.compare_profiles([ds, other], ["one"])


# ------------------------------------------------------------------ a whole file
@pytest.mark.slow  # every figure of a file
def test_plot_file_writes_every_applicable_figure(ds, tmp_path):
    p = tmp_path / "beach.nc"
    ds.to_netcdf(p)
    written = plot_file(p, tmp_path / "figs")
    assert sorted(f.name for f in written) == sorted(
        f"beach_{n}.png" for n in ("hovmoller", "profiles", "zingg_zones", "size_histograms", "trajectories"))
    assert all(f.stat().st_size > 1000 for f in written)


def test_output_kind_and_unknown_file():
    import xarray as xr

    assert output_kind(synthetic_beach_dataset(snapshots=False)) == "beach"
    assert output_kind(flows.self_dual((0.3, 0.5, 1.0))) == "flow"
    with pytest.raises(ValueError, match="not a beachsim output"):
        figures_for(xr.Dataset({"a": ("t", [1.0])}))


# ------------------------------------------------------------------ read at a glance (issue 12)
def _texts(ax):
    return [t.get_text() for t in ax.texts]


def test_every_cross_shore_axis_names_sea_and_berm(ds):
    other = synthetic_beach_dataset(seed=4, grading=0.0, n_x=10)
    figs = [beach.hovmoller(ds), beach.cross_shore_profiles(ds), compare.compare_profiles([ds, other]),
            compare.compare_summary([ds, other])]
    n = 0
    for fig in figs:
        for ax in fig.axes:
            if ax.get_xlabel().startswith("cross-shore distance"):
                n += 1
                assert any("sea" in t for t in _texts(ax)) and any("berm" in t for t in _texts(ax)), ax.get_title()
    assert n == 3 + 3 + 3 + 4


def test_hovmoller_shows_empty_cells_as_hatched_with_a_legend(ds):
    d = ds.copy(deep=True)
    d["mean_length"][1, 0] = np.nan  # one empty cell
    fig = beach.hovmoller(d)
    ax = fig.axes[0]
    hatched = [p for p in ax.patches if p.get_hatch()]
    assert hatched and hatched[0].get_zorder() < _meshes(ax)[0].get_zorder()
    assert [t.get_text() for t in fig.legends[0].get_texts()] == ["no pebbles (no mean)"]


def test_time_axis_in_physical_units_when_the_scene_gives_a_scale(ds):
    from beachsim.plots._common import time_axis_label, time_label, time_values

    assert time_axis_label(ds) == "time (model time units)"
    d = ds.assign_coords(time=("time", ds.time.values, {**ds.time.attrs, "unit_seconds": 44712.0}))
    t_end_h = float(ds.time[-1]) * 44712.0 / 3600.0
    unit = "h" if t_end_h < 48 else "days"
    scale = 3600.0 if unit == "h" else 86400.0
    assert time_axis_label(d).startswith(f"time ({unit}; 1 model time unit = 4.471e+04 s")
    np.testing.assert_allclose(time_values(d), ds.time.values * 44712.0 / scale)
    assert f" {unit})" in time_label(d, -1)
    fig = beach.hovmoller(d)
    assert fig.axes[0].get_ylabel() == time_axis_label(d)
    assert fig.axes[0].get_ylim()[1] == pytest.approx(time_values(d, beach.edges(d, "time"))[-1])
    fig = compare.compare_time([d])
    np.testing.assert_allclose(fig.axes[0].get_lines()[0].get_xdata(), time_values(d))


@pytest.mark.parametrize("seconds, unit", [(1.0, "s"), (600.0, "min"), (44712.0, "h"), (86400.0 * 3, "days")])
def test_time_scale_picks_a_readable_unit(seconds, unit):
    from beachsim.plots._common import time_scale

    ds = xr.Dataset(coords={"time": ("time", [0.0, 1.0], {"units": "1", "unit_seconds": seconds})})
    factor, name = time_scale(ds)
    assert name == unit
    per = {"s": 1.0, "min": 60.0, "h": 3600.0, "days": 86400.0}[unit]
    assert factor == pytest.approx(seconds / per)
