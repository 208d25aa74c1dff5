"""The CF file encoding (beachsim.beach.engine.cf): round trips, and metadata every output variable needs."""
from __future__ import annotations

import numpy as np
import xarray as xr
from hypothesis import given, settings
from hypothesis import strategies as st

from beachsim.beach.engine import cf
from beachsim.beach.declarations import scene_registry
from beachsim.beach.engine.diagnostics import ENGINE_SNAPSHOTS
from beachsim.beach.processes import PROCESSES
from beachsim.beach.schema import validate_config


def test_every_output_variable_has_cf_metadata():
    # every declared output of every shipped process (all of them in one scene) gets valid attributes
    cfg = validate_config({"processes": ["transport", "abrasion", "friction", "supply", "export", "lithology",
                                         "sand"]})
    reg = scene_registry(cfg, PROCESSES)
    assert {"lithology_count", "exported_sand_volume", "sand_volume", "total_sand_volume"} <= set(reg.outputs)
    for name, o in reg.outputs.items():
        assert o.file_dims[0] == "time", name
        assert o.attrs.get("long_name") and "units" in o.attrs, name
        assert "axis" not in o.attrs and "positive" not in o.attrs, name
        assert np.dtype(o.dtype).kind in "fi", name
    for o in ENGINE_SNAPSHOTS + tuple(reg.snapshots.values()):
        assert o.attrs.get("long_name") and "units" in o.attrs, o.name


@settings(max_examples=50, deadline=None)
@given(times=st.lists(st.floats(0.0, 1e3, allow_nan=False), min_size=1, max_size=6),
       seconds=st.one_of(st.none(), st.floats(1e-3, 1e6)),
       labels=st.lists(st.sampled_from(["disc", "rod", "run 1", "a_b"]), min_size=1, max_size=4, unique=True))
def test_encode_then_decode_gives_back_the_dataset(times, seconds, labels):
    tattrs = {"long_name": "model time", "units": "1", "axis": "T"}
    if seconds is not None:
        tattrs["unit_seconds"] = seconds
    ds = xr.Dataset({"v": (("time", "k"), np.ones((len(times), len(labels))), {"long_name": "v", "units": "1"})},
                    coords={"time": ("time", np.array(times), tattrs),
                            "k": ("k", np.array(labels, dtype=object), {"long_name": "label"})})
    enc = cf.encode_dataset(ds)
    assert enc.time.attrs["units"] == cf.TIME_UNITS and enc.time.attrs["standard_name"] == "time"
    np.testing.assert_allclose(enc.time.values, np.array(times) * (1.0 if seconds is None else seconds))
    np.testing.assert_array_equal(enc.k.values, np.arange(len(labels)))
    back = cf.decode_dataset(enc)
    np.testing.assert_allclose(back.time.values, times, rtol=1e-12)
    assert back.time.attrs == tattrs
    assert list(back.k.values) == ["_".join(s.split()) for s in labels]  # blanks become underscores


def test_file_round_trip_through_netcdf(tmp_path):
    ds = xr.Dataset({"v": (("time",), [1.0, 2.0], {"long_name": "v", "units": "mm"})},
                    coords={"time": ("time", [0.0, 0.5], {"long_name": "model time", "units": "1",
                                                          "unit_seconds": 600.0})})
    p = tmp_path / "a.nc"
    cf.encode_dataset(ds, title="t").to_netcdf(p)
    plain = xr.open_dataset(p)  # plain xarray: CF datetimes from the nominal start
    assert plain.time.values[1] == np.datetime64("1970-01-01T00:05:00")
    plain.close()
    back = cf.open_output(p, load=True)
    xr.testing.assert_identical(back.drop_attrs(), ds.drop_attrs())
    assert back.time.attrs["unit_seconds"] == 600.0 and back.attrs["Conventions"] == "CF-1.11"


def test_decode_leaves_files_without_the_encoding_alone():
    ds = xr.Dataset(coords={"time": ("time", [0.0, 1.0], {"units": "1"}), "c": ("c", ["a", "b"])})
    out = cf.decode_dataset(ds)
    xr.testing.assert_identical(out, ds)
