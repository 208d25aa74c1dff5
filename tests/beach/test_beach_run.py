"""Beach runs: conservation for every process combination, reproducibility, threads, output and CF netCDF."""
import itertools
import json
import math

import netCDF4
import numpy as np
import pytest
import xarray as xr

from beachsim.beach import Beach
from testkit import SMALL_BEACH, scene
from beachsim.beach.engine.diagnostics import ZINGG_CLASSES, zingg_class

_VOLATILE = ("history", "wall_seconds")


def _scene(processes, *, seed=3, n=300, splitting="strang", steps=20, **extra):
    """The small beach (``testkit.SMALL_BEACH``) running ``processes``, ``n`` pebbles, ``steps`` steps of 0.01."""
    cfg = scene(SMALL_BEACH, seed=seed, processes=list(processes), initial={"count": n},
                time={"t_end": steps * 0.01, "splitting": splitting})
    return scene(cfg, **extra)


def _combinations():
    abr = [(), ("abrasion",), ("abrasion", "friction")]
    tra = [(), ("transport",), ("transport", "export")]
    sup = [(), ("supply",)]
    return [a + t + s for a, t, s in itertools.product(abr, tra, sup)]


def _drop_volatile(ds):
    ds = ds.copy()
    for k in _VOLATILE:
        ds.attrs.pop(k, None)
    return ds


@pytest.mark.parametrize("splitting", ["lie", "strang"])
@pytest.mark.parametrize("processes", _combinations(), ids=lambda p: "+".join(p) or "none")
def test_volume_and_count_conservation(processes, splitting):
    """pebbles + sand + exported = initial + supplied at every output time, to round-off."""
    ds = Beach(_scene(processes, splitting=splitting)).run()
    ref = float(ds.attrs["initial_volume"]) + float(ds["supplied_volume"].max())
    assert np.all(np.abs(ds["volume_balance"].values) <= 1e-12 * ref)
    count = ds["total_count"].values
    assert np.array_equal(count, 300 + ds["supplied_count"].values - ds["sand_count"].values
                          - ds["exported_count"].values)
    assert np.array_equal(ds["count"].sum("x").values, count)
    np.testing.assert_allclose(ds["volume"].sum("x"), ds["total_volume"], rtol=1e-12)
    # an absent process leaves no trace
    if "supply" not in processes:
        assert (ds["supplied_count"] == 0).all()
    if "export" not in processes:
        assert (ds["exported_count"] == 0).all()
    if "abrasion" not in processes:
        assert (ds["total_sand_volume"] == 0).all()
    else:
        assert ds["total_sand_volume"].values[-1] > 0


def test_same_seed_same_output_different_seed_different():
    procs = ("transport", "abrasion", "friction", "supply", "export")
    a = _drop_volatile(Beach(_scene(procs)).run())
    b = _drop_volatile(Beach(_scene(procs)).run())
    xr.testing.assert_identical(a, b)
    c = Beach(_scene(procs, seed=4)).run()
    assert not np.array_equal(a["count"].values, c["count"].values)


def test_output_does_not_depend_on_thread_count():
    procs = ("transport", "abrasion", "friction", "supply")
    one = _drop_volatile(Beach(_scene(procs, n=3000, threads=1)).run())
    two = _drop_volatile(Beach(_scene(procs, n=3000, threads=2)).run())
    xr.testing.assert_equal(one, two)  # values, bitwise for the floats
    for k in ("threads", "config_json"):
        one.attrs.pop(k), two.attrs.pop(k)
    assert one.attrs == two.attrs


def test_too_many_threads_is_a_clear_error(tmp_path):
    import numba

    from beachsim.beach import ConfigError
    with pytest.raises(ConfigError, match="threads: must be <="):
        Beach(_scene(("transport",), threads=numba.config.NUMBA_NUM_THREADS + 1)).run(tmp_path / "x.nc")
    assert not (tmp_path / "x.nc").exists()


def test_netcdf_equals_memory_and_is_cf(tmp_path):
    procs = ("transport", "abrasion", "friction", "supply", "export")
    cfg = _scene(procs, output={"snapshot_times": [0.0, 0.08]},
                 domain={"origin_lon": -2.55, "origin_lat": 50.61, "bearing": 45.0})
    out = tmp_path / "beach.nc"
    from_file = Beach(cfg).run(out)
    in_memory = Beach(cfg).run()
    xr.testing.assert_equal(from_file, in_memory)
    with netCDF4.Dataset(out) as nc:
        assert nc.dimensions["time"].isunlimited()
        assert nc.Conventions.startswith("CF-")
        for att in ("title", "history", "source", "references", "config_json", "seed"):
            assert getattr(nc, att) != ""
        assert nc.run_status == "completed"
        for name, var in nc.variables.items():
            # bounds inherit the units of their parent (CF 7.1); the label coordinate is a flag variable
            if name != "zingg_class" and not name.endswith("_bounds"):
                assert "units" in var.ncattrs(), name
            else:
                assert "units" not in var.ncattrs(), name
        assert nc.variables["zingg_class"].flag_meanings == "disc equant blade rod"
        assert nc.featureType == "timeSeries"
        assert nc.variables["count"].filters()["zlib"]
        assert nc.variables["x"].bounds == "x_bounds" and "x_bounds" in nc.variables
        assert nc.variables["lat"].standard_name == "latitude"
        assert nc.variables["count"].coordinates == "lon lat cell_id"
    assert from_file.attrs["segregation_number"] == pytest.approx(2.0 * 5.0 / 0.5)  # a L / D
    assert from_file.attrs["offshore_boundary"] == "absorbing"
    cfg_back = json.loads(from_file.attrs["config_json"])
    assert cfg_back == Beach(cfg).config
    assert from_file.attrs["seed"] == 3


def test_file_alone_reproduces_the_run(tmp_path):
    out = tmp_path / "a.nc"
    ds = Beach(_scene(("transport", "abrasion", "supply"))).run(out)
    again = Beach.from_dataset(xr.open_dataset(out)).run()
    xr.testing.assert_equal(_drop_volatile(ds), _drop_volatile(again))


def test_stop_request_leaves_a_readable_interrupted_file(tmp_path):
    out = tmp_path / "stopped.nc"
    calls = {"n": 0, "seen": []}

    def stop():
        calls["n"] += 1
        if calls["n"] == 10:  # mid-run, a reader sees the records flushed so far (in the partial file)
            with xr.open_dataset(tmp_path / "stopped.partial.nc") as part:
                calls["seen"].append(part.sizes["time"])
        return calls["n"] > 14

    ds = Beach(_scene(("transport", "abrasion"), steps=40)).run(out, stop=stop)
    assert calls["seen"] == [3]  # t = 0, 4 dt, 8 dt written before step 10
    assert ds.attrs["run_status"] == "interrupted"
    np.testing.assert_allclose(ds["time"].values, [0.0, 0.04, 0.08, 0.12])
    assert ds.attrs["steps_done"] == 14
    assert not out.exists()  # only a completed run produces the target
    # request_stop (for signal handlers) does the same
    b = Beach(_scene(("transport",), steps=40))
    b.request_stop()
    assert b.run().attrs["run_status"] == "interrupted"


def test_geolocation_follows_the_bearing():
    lon0, lat0, bearing = -2.55, 50.61, 30.0
    ds = Beach(_scene(("transport",), domain={"origin_lon": lon0, "origin_lat": lat0, "bearing": bearing,
                                              "length": 2000.0})).run()
    R = 6371008.8
    p1, p2 = math.radians(lat0), np.radians(ds["lat"].values)
    dl = np.radians(ds["lon"].values - lon0)
    hav = np.sin((p2 - p1) / 2) ** 2 + math.cos(p1) * np.cos(p2) * np.sin(dl / 2) ** 2
    np.testing.assert_allclose(2 * R * np.arcsin(np.sqrt(hav)), ds["x"].values, rtol=1e-9)
    brg = np.degrees(np.arctan2(np.sin(dl) * np.cos(p2), math.cos(p1) * np.sin(p2)
                                - math.sin(p1) * np.cos(p2) * np.cos(dl)))
    np.testing.assert_allclose(brg, bearing, atol=1e-3)


def test_diagnostics_agree_with_the_pebbles():
    cfg = _scene(("transport", "abrasion"), n=2000, output={"shape_bins": 5, "length_bins": 8})
    b = Beach(cfg)
    ds = b.run()
    p = b.pebbles()
    cell = np.minimum((p["x"] / 1.0).astype(int), 4)
    last = ds.isel(time=-1)
    np.testing.assert_array_equal(last["count"].values, np.bincount(cell, minlength=5))
    lengths = 2 * p["u3"]
    np.testing.assert_allclose(last["mean_length"].values,
                               np.bincount(cell, lengths, 5) / np.bincount(cell, minlength=5), rtol=1e-12)
    np.testing.assert_array_equal(last["size_distribution"].sum("length_bin"), last["count"])
    np.testing.assert_array_equal(last["shape_distribution"].sum(("y1_bin", "y2_bin")), last["count"])
    np.testing.assert_allclose(last["zingg_fraction"].sum("zingg_class"), 1.0, rtol=1e-12)
    edges = np.geomspace(2.0, 512.0, 9)
    k = np.clip(np.searchsorted(edges, lengths, side="right") - 1, 0, 7)
    hist = np.zeros((5, 8), int)
    np.add.at(hist, (cell, k), 1)
    np.testing.assert_array_equal(last["size_distribution"].values, hist)


def test_zingg_classes():
    # (u1, u2, u3): I/L = u2/u3, S/I = u1/u2 against 2/3
    cases = {"disc": (1.0, 9.0, 10.0), "equant": (8.0, 9.0, 10.0), "blade": (1.0, 3.0, 10.0),
             "rod": (2.5, 3.0, 10.0)}
    for name, box in cases.items():
        assert ZINGG_CLASSES[zingg_class(*box)] == name


def test_only_requested_diagnostics_are_written():
    ds = Beach(_scene(("transport",), output={"diagnostics": ["count"]})).run()
    assert "count" in ds and "total_volume" in ds
    for absent in ("mean_length", "size_distribution", "shape_distribution", "zingg_fraction", "volume"):
        assert absent not in ds


def test_snapshots_hold_every_pebble_at_their_times():
    ds = Beach(_scene(("transport", "abrasion", "supply"), output={"snapshot_times": [0.0, 0.04, 0.05, 0.2]})).run()
    np.testing.assert_allclose(ds["snapshot_time"].values, [0.0, 0.04, 0.05, 0.2])
    at = ds["total_count"].sel(time=[0.0, 0.04, 0.2], method="nearest").values
    np.testing.assert_array_equal(ds["snapshot_count"].values[[0, 1, 3]], at)
    assert ds.sizes["obs"] == ds["snapshot_count"].sum()


def test_open_beach_reuses_slots_and_keeps_ids_and_entry_times():
    """Supply and export turn the population over many times: cold slots are compacted, ids stay unique,
    every pebble's entry time is the time it was supplied (at or before the snapshot)."""
    cfg = _scene(("transport", "supply", "export"), n=50, steps=400,
                 transport={"drift_speed": 20.0, "pivot_length": 500.0, "diffusivity": 0.1},
                 supply={"rate": 2000.0, "x_min": 4.0, "x_max": 5.0},
                 output={"snapshot_times": [1.0, 2.0, 4.0]})
    b = Beach(cfg)
    ds = b.run()
    assert int(ds["exported_count"][-1]) > 10 * (50 + 0)  # many times the standing population left
    assert b.state.pid.size < int(ds["supplied_count"][-1])  # slots were reused
    counts = ds["snapshot_count"].values
    ends = np.cumsum(counts)
    for k, t in enumerate(ds["snapshot_time"].values):
        sl = slice(ends[k] - counts[k], ends[k])
        pid = ds["pebble_id"].values[sl]
        assert np.unique(pid).size == pid.size
        t_in = ds["pebble_t_entry"].values[sl]
        assert np.all(t_in <= t + 1e-12)
        assert np.all(pid >= 50)  # the initial pebbles were swept out long ago
    assert int(ds["total_count"][-1]) == b.pebbles()["pid"].size


def _drift_abrasion_x(splitting, dt, t_end=0.4):
    """Final positions of two pebbles drifting by size (exact for a fixed size, D = 0) while abrading."""
    cfg = {"seed": 2, "processes": ["transport", "abrasion"], "domain": {"length": 1000.0, "n_cells": 1},
           "initial": {"count": 2, "length_distribution": "loguniform", "min_length": 30.0, "max_length": 60.0,
                       "shape_distribution": "fixed", "y1": 0.5, "y2": 0.8, "x_min": 500.0, "x_max": 500.001},
           "transport": {"law": "uniform_drift", "diffusivity": 0.0, "drift_speed": 10.0, "pivot_length": 100.0},
           "abrasion": {"scheme": "rk4", "max_rel_change": 0.01},
           "time": {"dt": dt, "t_end": t_end, "splitting": splitting, "output_every": 10**6}}
    b = Beach(cfg)
    b.run()
    p = b.pebbles()
    return p["x"][np.argsort(p["pid"])]


@pytest.mark.parametrize("splitting, order", [("lie", 1), ("strang", 2)])
def test_splitting_order(splitting, order):
    """Transport is exact for a frozen size and abrasion is RK4, so the error in x is the splitting's:
    first order for Lie (a left Riemann sum of the drift), second for Strang (the trapezoid)."""
    ref = _drift_abrasion_x("strang", 0.4 / 1024)
    err = np.array([np.abs(_drift_abrasion_x(splitting, 0.4 / n) - ref).max() for n in (8, 16, 32)])
    observed = np.log2(err[:-1] / err[1:])
    assert np.all(np.abs(observed - order) < 0.1), observed


def test_non_finite_state_is_not_written_silently():
    from beachsim.beach.engine.diagnostics import Diagnostics, Grid
    b = Beach(_scene(("transport",)))
    ctx, procs, state = b._build()
    state.F[3, 0] = np.nan  # a corrupted u3
    with pytest.raises(FloatingPointError, match="non-finite"):
        b._diagnostics(procs).record(state)
