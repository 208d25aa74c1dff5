"""Wave forcing (process ``forcing``): calm leaves the state unchanged, intensity 1 is today's run, the laws,
the record reader and its errors, CF times, the shipped storm scene."""
import numpy as np
import pytest
import xarray as xr
from hypothesis import given, settings
from hypothesis import strategies as st

from beachsim.beach import Beach, ConfigError
from beachsim.beach.processes.forcing import ForcingRecord
from beachsim.scenes.load import load_scene

DT, STEPS = 0.01, 40
T_END = DT * STEPS
PROCS = ["transport", "abrasion", "friction", "export", "sand"]


def _csv(path, rows, column="intensity"):
    path.write_text("time," + column + "\n" + "".join(f"{t!r},{v!r}\n" for t, v in rows))
    return str(path)


def _scene(processes=PROCS, forcing=None, **extra):
    cfg = {"seed": 7, "processes": list(processes), "domain": {"length": 5.0, "n_cells": 5},
           "initial": {"count": 400, "length": 40.0, "log_sd": 0.4},
           "transport": {"law": "null_point", "diffusivity": 0.5, "restoring_rate": 5.0, "fine_length": 20.0,
                         "coarse_length": 80.0},
           "pebbles": {"sand_threshold": 2.0}, "sand": {"diffusivity": 2.0, "drift_speed": 5.0},
           "time": {"dt": DT, "t_end": T_END, "output_every": 1, "splitting": "strang"},
           "output": {"snapshot_times": [0.0, T_END / 2, T_END]}}
    if forcing is not None:
        cfg["processes"] = cfg["processes"] + ["forcing"]
        cfg["forcing"] = forcing
    cfg.update(extra)
    return cfg


def _data_equal(a, b, names=None):
    names = names or [k for k in a.data_vars if k not in ("snapshot_time",)]
    return all(np.array_equal(a[k].values, b[k].values, equal_nan=True) for k in names)


def test_constant_intensity_one_is_todays_run(tmp_path):
    """A record equal to 1 over the whole run gives exactly the unforced run (every variable, every bit)."""
    rec = _csv(tmp_path / "one.csv", [(0.0, 1.0), (T_END, 1.0)])
    plain = Beach(_scene()).run()
    forced = Beach(_scene(forcing={"file": rec, "kind": "intensity", "variable": "intensity"})).run()
    assert _data_equal(plain, forced)
    # and the same through the wave-height law at H_s = H_ref
    rec_h = _csv(tmp_path / "h.csv", [(0.0, 1.5), (T_END, 1.5)], column="hs")
    waves = Beach(_scene(forcing={"file": rec_h, "reference_height": 1.5})).run()
    assert _data_equal(plain, waves)


def _records(ds):
    keys = ["count", "volume", "sand_volume", "mean_length", "mean_y1", "mean_y2", "total_sand_volume",
            "exported_count", "exported_sand_volume"]
    return [{k: ds[k].isel(time=i).values for k in keys if k in ds} for i in range(ds.sizes["time"])]


def _same(r, s):
    return all(np.array_equal(r[k], s[k], equal_nan=True) for k in r)


def _snapshot(ds, i):
    off = int(ds["snapshot_count"].values[:i].sum())
    n = int(ds["snapshot_count"].values[i])
    order = np.argsort(ds["pebble_id"].values[off:off + n])
    return {k: ds[k].values[off:off + n][order] for k in ("pebble_id", "pebble_x", "pebble_u1", "pebble_u2",
                                                           "pebble_u3")}


@pytest.mark.parametrize("calm_first", [True, False])
def test_a_calm_half_leaves_the_state_unchanged(tmp_path, calm_first):
    """Record zero over half the run: every output record and the per-pebble state over that half equal
    those at its start; the other half changes the beach."""
    rows = [(0.0, 0.0), (T_END / 2, 1.0), (T_END, 1.0)] if calm_first else \
        [(0.0, 1.0), (T_END / 2, 0.0), (T_END, 0.0)]
    ds = Beach(_scene(forcing={"file": _csv(tmp_path / "r.csv", rows), "kind": "intensity",
                               "variable": "intensity"})).run()
    recs = _records(ds)
    half = STEPS // 2
    calm, busy = (recs[:half + 1], recs[half:]) if calm_first else (recs[half:], recs[:half + 1])
    assert all(_same(calm[0], r) for r in calm[1:])
    assert not _same(busy[0], busy[-1])
    a, b = (_snapshot(ds, 0), _snapshot(ds, 1)) if calm_first else (_snapshot(ds, 1), _snapshot(ds, 2))
    assert all(np.array_equal(a[k], b[k]) for k in a)


@settings(max_examples=200, deadline=None)
@given(st.lists(st.floats(0.0, 10.0), min_size=1, max_size=8), st.floats(0.0, 0.99), st.floats(0.001, 1.0))
def test_step_mean_of_the_record_is_its_exact_average(values, a, width):
    """The mean over [a, b] of a piecewise-constant record (rows at 0, 1/n, 2/n, ...) is its integral over
    the interval divided by the length; one value over the interval is returned exactly."""
    n = len(values)
    t = np.arange(n) / n
    rec = ForcingRecord(t, values)
    b = a + width
    grid = np.linspace(a, b, 200001)
    mid = 0.5 * (grid[1:] + grid[:-1])
    exact = np.asarray(values)[np.searchsorted(t, mid, side="right") - 1].mean()
    # the midpoint rule is exact except in the sub-intervals holding a jump: error <= n_jumps * max / 200000
    assert rec.mean(a, b) == pytest.approx(exact, abs=n * max(values) / 2e5 + 1e-12)
    j = int(np.searchsorted(t, a, side="right")) - 1
    end = t[j + 1] if j + 1 < n else np.inf
    if b <= end:
        assert rec.mean(a, b) == values[j]


def test_wave_height_law_scales_with_energy(tmp_path):
    """H_s = sqrt(2) H_ref doubles the transport clock (energy ~ H^2) and H_s = 0 stops it."""
    from beachsim.beach.processes.forcing import Forcing

    f = Beach(_scene(forcing={"file": _csv(tmp_path / "h.csv", [(0.0, 0.0), (0.2, 2.0 ** 0.5), (T_END, 1.0)],
                                           column="hs")})).config["forcing"]
    tr, ab = Forcing.intensities(f, np.array([0.0, 0.2, T_END]), np.array([0.0, 2.0 ** 0.5, 1.0]))
    assert tr.mean(0.0, 0.1) == 0.0 and ab.mean(0.0, 0.1) == 0.0
    assert tr.mean(0.25, 0.3) == pytest.approx(2.0, rel=1e-15)
    f3 = dict(f, transport_exponent=2.5, abrasion_exponent=1.0)
    tr, ab = Forcing.intensities(f3, np.array([0.0]), np.array([2.0]))
    assert tr.v[0] == pytest.approx(2.0 ** 2.5) and ab.v[0] == pytest.approx(2.0)


def test_netcdf_record_and_cf_times(tmp_path):
    """A netCDF record with CF dates equals the CSV record in seconds; output times are seconds from the
    record's origin in memory, CF dates from that origin in the file."""
    origin = np.datetime64("2024-03-01T06:00:00")
    times = origin + np.array([0, 200, 400], dtype="timedelta64[ms]")
    xr.Dataset({"hs": ("time", [0.0, 1.0, 1.0])}, coords={"time": times}).to_netcdf(tmp_path / "r.nc")
    common = {"time_origin": "2024-03-01 06:00:00"}
    nc = _scene(forcing={"file": str(tmp_path / "r.nc"), **common})
    csv = _scene(forcing={"file": _csv(tmp_path / "r.csv", [(0.0, 0.0), (0.2, 1.0), (0.4, 1.0)], "hs"), **common})
    a = Beach(nc).run()
    b = Beach(csv).run(tmp_path / "out.nc")
    assert _data_equal(a, b)
    assert a["time"].values[0] == 0.0 and a["time"].values[-1] == pytest.approx(0.4, rel=1e-15)
    assert a["time"].attrs["time_origin"] == "2024-03-01 06:00:00" and a["time"].attrs["unit_seconds"] == 1.0
    with xr.open_dataset(tmp_path / "out.nc", decode_times=False) as raw:
        assert raw["time"].attrs["units"] == "seconds since 2024-03-01 06:00:00"
    with xr.open_dataset(tmp_path / "out.nc") as dated:
        assert dated["time"].values[0] == origin
        assert dated["time"].values[-1] == origin + np.timedelta64(400, "ms")


def test_unforced_output_times_are_unchanged():
    ds = Beach(_scene()).run()
    assert ds["time"].attrs["units"] == "1" and ds["time"].dtype == float and "time_origin" not in ds["time"].attrs


@pytest.mark.parametrize("rows,message", [
    ([(0.1, 1.0), (T_END, 1.0)], r"must cover the run .*; it starts after 0"),
    ([(0.0, 1.0), (0.2, 1.0)], r"must cover the run \[0, time.t_end = 0.4\] s .*; it ends before t_end"),
    ([(0.0, 1.0), (0.2, -1.0), (T_END, 1.0)], r"intensity must be finite and >= 0; data row 2 is not"),
    ([(0.0, 1.0), (0.0, 1.0), (T_END, 1.0)], "strictly increasing"),
    ([(0.0, 200.0), (T_END, 1.0)], r"time.dt: restoring_rate \* dt \* \(largest transport intensity"),
])
def test_bad_records_are_clear_errors(tmp_path, rows, message):
    f = {"file": _csv(tmp_path / "r.csv", rows), "kind": "intensity", "variable": "intensity"}
    with pytest.raises(ConfigError, match=message):
        Beach(_scene(forcing=f))


def test_missing_file_column_and_origin_are_clear_errors(tmp_path):
    with pytest.raises(ConfigError, match="forcing.file: must be given"):
        Beach(_scene(forcing={}))
    with pytest.raises(ConfigError, match="forcing.file: .*none.csv: no such file"):
        Beach(_scene(forcing={"file": str(tmp_path / "none.csv")}))
    rec = _csv(tmp_path / "r.csv", [(0.0, 1.0), (T_END, 1.0)])
    with pytest.raises(ConfigError, match=r"forcing.file: .*must name columns 'time' and 'hs'"):
        Beach(_scene(forcing={"file": rec}))
    with pytest.raises(ConfigError, match="forcing.time_origin: must be an ISO date"):
        Beach(_scene(forcing={"file": rec, "variable": "intensity", "time_origin": "yesterday"}))


def test_shipped_storm_scene_moves_only_in_the_storm():
    """The storm scene (record next to it, path relative to the scene file): the beach is unchanged over
    the calm 33 h before the storm and after it ends (64 h), and graded and abraded during it."""
    sc = load_scene("storm", ["initial.count=2000"])
    ds = Beach(sc.config).run()
    t = (ds["time"].values - ds["time"].values[0]) / 3600.0  # s -> h
    recs = _records(ds)
    before = [r for r, h in zip(recs, t) if h <= 33]
    after = [r for r, h in zip(recs, t) if h >= 64]
    assert all(_same(before[0], r) for r in before) and all(_same(after[0], r) for r in after)
    assert not _same(before[0], after[0])
    assert float(ds["total_sand_volume"][-1]) > 0
    assert ds.attrs["forcing_max_transport_intensity"] == pytest.approx((3.0 / 2.0) ** 2)


def test_cli_bad_record_exits_2_naming_the_key(tmp_path, capsys):
    """A scene whose record does not cover the run: exit code 2, one line naming forcing.file, nothing written;
    the record's relative path is taken next to the scene file."""
    from beachsim.cli import app

    (tmp_path / "r.csv").write_text("time,hs\n0,1.0\n0.1,1.0\n")
    scene = tmp_path / "s.toml"
    scene.write_text('processes = ["transport", "forcing"]\n[forcing]\nfile = "r.csv"\n'
                     '[time]\ndt = 0.01\nt_end = 0.4\n')
    out = tmp_path / "o.nc"
    assert app.main(["run", str(scene), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "forcing.file" in err[0] and "must cover the run" in err[0]
    assert str(tmp_path / "r.csv") in err[0]
    assert not out.exists()


def test_storm_scene_rates_are_combined_per_day():
    """The storm scene's rates are those of `combined` with one time unit = 86400 s, as its comment says."""
    storm, comb = load_scene("storm").config, load_scene("combined").config
    day = 86400.0
    for sec, key in (("transport", "diffusivity"), ("transport", "restoring_rate"), ("abrasion", "rate")):
        assert storm[sec][key] == pytest.approx(comb[sec][key] / day, rel=1e-5), (sec, key)
    assert storm["time"]["dt"] == pytest.approx(comb["time"]["dt"] * day)
    for sec in ("domain", "initial", "friction"):
        assert storm[sec] == comb[sec]


@pytest.mark.parametrize("origin", ["", "NaT", "nat", "now", "today", "2024-13-01", "2024-01-01T00:00+01:00",
                                    "24-01-01"])
def test_time_origin_must_be_a_real_iso_date(tmp_path, origin):
    """Issue 26, finding 14: "" and "NaT" were accepted and wrote the CF units 'seconds since Na'."""
    rec = _csv(tmp_path / "r.csv", [(0.0, 1.0), (T_END, 1.0)])
    with pytest.raises(ConfigError, match="forcing.time_origin: must be an ISO date"):
        Beach(_scene(forcing={"file": rec, "kind": "intensity", "variable": "intensity", "time_origin": origin}))


@pytest.mark.parametrize("origin", ["2024-01-01", "2024-01-01 06:30", "2024-01-01T06:30:00Z", "1850-06-01 00:00:00"])
def test_iso_time_origins_are_accepted(tmp_path, origin):
    rec = _csv(tmp_path / "r.csv", [(0.0, 1.0), (T_END, 1.0)])
    Beach(_scene(forcing={"file": rec, "kind": "intensity", "variable": "intensity", "time_origin": origin}))


def test_record_errors_name_the_line_not_the_text(tmp_path):
    p = tmp_path / "r.csv"
    p.write_text("time,intensity\n0,1\n0.2,SECRETWORD\n")
    with pytest.raises(ConfigError, match=r"r.csv: line 3: column 'intensity' must hold a number") as e:
        Beach(_scene(forcing={"file": str(p), "kind": "intensity", "variable": "intensity"}))
    assert "SECRETWORD" not in str(e.value)
