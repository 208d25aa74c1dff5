"""Numerical behaviour of the beach model at the extremes (issue 7).

Every case checks the final pebbles (finite, u1 > 0, u1 <= u2 <= u3, inside the domain), the output
(cell statistics finite exactly where a cell holds pebbles, totals finite), and the volume balance
pebbles + sand + exported = initial + supplied at every output time (to round-off: 1e-12 of the
volume). Where the method has an order it is checked: two pebbles alone in one cell are the two-body
recursion (Euler order 1, RK4 order 4), and with transport the coupled deterministic system (no
diffusion) is first order in x for both splittings (the transport step is Euler).
"""
from __future__ import annotations

import numpy as np
import pytest

from beachsim.box import flows
from beachsim.beach import Beach, ConfigError
from beachsim.beach.processes.abrasion import StepTooLargeError
from testkit import scene

ALL = ["transport", "abrasion", "friction"]


def _run(cfg):
    b = Beach(cfg)
    ds = b.run()
    return ds, b.pebbles(), b.config


def _sane(ds, p, cfg):
    u = np.column_stack([p["u1"], p["u2"], p["u3"]])
    assert np.isfinite(u).all() and np.isfinite(p["x"]).all()
    assert (u[:, 0] > 0).all()
    assert (u[:, 0] <= u[:, 1]).all() and (u[:, 1] <= u[:, 2]).all()
    assert (u[:, 0] >= cfg["pebbles"]["sand_threshold"]).all()  # smaller ones are sand
    L = cfg["domain"]["length"]
    assert ((p["x"] >= 0) & (p["x"] <= L)).all()
    # cell statistics: finite exactly where the cell holds pebbles; totals always finite
    cnt = ds["count"].values
    for v in ("mean_length", "mean_y1", "mean_y2"):
        if v in ds:
            a = ds[v].values
            assert np.isfinite(a[cnt > 0]).all() and np.isnan(a[cnt == 0]).all()
    for v in ("total_count", "total_volume", "total_sand_volume", "exported_volume", "supplied_volume",
              "volume_balance"):
        assert np.isfinite(ds[v].values).all()
    assert int(ds["total_count"][-1]) == u.shape[0]
    # conservation of volume: pebbles + sand + exported = initial + supplied
    ref = float(ds.attrs["initial_volume"]) + float(ds["supplied_volume"].max())
    assert np.abs(ds["volume_balance"].values).max() <= 1e-12 * max(ref, 1e-300)
    # sizes never grow: the total pebble volume of a closed beach only falls
    if "supply" not in cfg["processes"]:
        assert not np.any(np.diff(ds["total_volume"].values) > 1e-12 * ref)


def _scene(**sections):
    return scene({"processes": ALL, "seed": 3, "initial": {"count": 400}, "time": {"t_end": 0.3, "dt": 0.01}},
                 **sections)


@pytest.mark.parametrize("scheme", ["euler", "rk4"])
@pytest.mark.parametrize("shape, y1, y2", [("flat", 1e-3, 0.5), ("needle", 1e-3, 1e-3)])
def test_flat_and_needle_pebbles(shape, y1, y2, scheme):
    # length 4000 mm: the thin axis is 2 mm, above the 1 mm sand threshold
    ds, p, cfg = _run(_scene(initial={"shape_distribution": "fixed", "y1": y1, "y2": y2, "length": 4000.0,
                                      "log_sd": 0.2}, abrasion={"scheme": scheme}))
    _sane(ds, p, cfg)
    assert int(ds["sand_count"][-1]) > 0  # the thin axis goes: most become sand


@pytest.mark.parametrize("scheme", ["euler", "rk4"])
def test_start_within_1e9_of_the_sphere(scheme):
    ds, p, cfg = _run(_scene(processes=["transport", "abrasion"], abrasion={"scheme": scheme},
                             initial={"shape_distribution": "fixed", "y1": 1 - 1e-9, "y2": 1 - 5e-10,
                                      "log_sd": 0.2}))
    _sane(ds, p, cfg)
    # collisional abrasion by similar spheres keeps spheres (S attracts for size ratios below 3)
    assert (1 - p["u1"] / p["u3"] < 1e-6).all()


def test_near_extinction():
    """Every pebble starts with its smallest half-axis 10 % above the sand threshold."""
    ds, p, cfg = _run(_scene(initial={"length_distribution": "fixed", "length": 2 * 1.1 / 0.6,
                                      "shape_distribution": "fixed", "y1": 0.6, "y2": 0.8}))
    _sane(ds, p, cfg)
    assert int(ds["sand_count"][-1]) >= 0.9 * 400


@pytest.mark.parametrize("friction", [False, True])
def test_size_ratio_1e3_in_one_cell(friction):
    """Lengths from 4 to 4000 mm in one cell: grains among boulders and boulders among grains."""
    ds, p, cfg = _run(_scene(processes=["abrasion"] + (["friction"] if friction else []), domain={"n_cells": 1},
                             initial={"length_distribution": "loguniform", "min_length": 4.0,
                                      "max_length": 4000.0}, time={"t_end": 1.0}))
    _sane(ds, p, cfg)
    assert int(ds["sand_count"][-1]) > 0  # the grains go
    assert 2 * p["u3"].max() > 0.9 * 4000.0 * 0.9  # the largest boulders barely change


@pytest.mark.parametrize("law", ["friction10", "friction_multi"])
@pytest.mark.parametrize("nu", [0.0, 100.0])
def test_friction_coefficients_0_and_100(nu, law):
    ds, p, cfg = _run(_scene(friction={"law": law, "nu_s": nu, "nu_r": nu}))
    _sane(ds, p, cfg)
    if nu == 0.0:  # zero coefficients are the collisional flow: identical run without the friction process
        ds0, p0, _ = _run(_scene(processes=["transport", "abrasion"]))
        np.testing.assert_array_equal(p["u1"], p0["u1"])
        np.testing.assert_array_equal(p["x"], p0["x"])


def test_largest_transport_step_runs_and_a_larger_one_is_refused():
    """The schema claims restoring_rate * dt < 1: 0.99 runs; 1.0 is refused naming the key and the value."""
    ds, p, cfg = _run(_scene(processes=ALL + ["export"], time={"dt": 0.99 / 5.0, "t_end": 2.0}))
    _sane(ds, p, cfg)
    with pytest.raises(ConfigError, match=r"time\.dt.*restoring_rate \* dt must be < 1.*dt=0\.2"):
        Beach(_scene(time={"dt": 0.2}))


@pytest.mark.parametrize("scheme", ["euler", "rk4"])
def test_largest_abrasion_step_is_sub_stepped(scheme):
    """A step of 50 time units (every pebble ground far into its life in one step) at the largest
    sub-step limit the schema allows (0.5), stiff friction, all shapes: the pair steps are split so no
    half-axis changes by more than half, nothing goes negative and the volume balance holds."""
    ds, p, cfg = _run(_scene(transport={"restoring_rate": 0.01},
                             friction={"law": "friction_multi", "nu_s": 100.0, "nu_r": 100.0},
                             initial={"shape_distribution": "triangle"},
                             abrasion={"scheme": scheme, "max_rel_change": 0.5, "max_substeps": 10**7},
                             time={"dt": 50.0, "t_end": 100.0}))
    _sane(ds, p, cfg)


def test_too_many_sub_steps_is_an_error_naming_the_remedy():
    with pytest.raises(StepTooLargeError, match=r"abrasion\.max_substeps = 1 .*reduce time\.dt"):
        _run(_scene(abrasion={"max_substeps": 1}, time={"dt": 0.1}))


@pytest.mark.parametrize("count", [0, 1])
def test_populations_of_0_and_1(count):
    ds, p, cfg = _run(_scene(initial={"count": count}))
    _sane(ds, p, cfg)
    assert p["x"].size == count and int(ds["sand_count"][-1]) == 0  # a lone pebble has no partner


def _two_in_one_cell(dt, scheme, t_end=0.5):
    cfg = {"processes": ["abrasion", "friction"], "seed": 5, "domain": {"n_cells": 1},
           "initial": {"count": 2, "length": 20.0, "shape_sd": 0.1},
           "abrasion": {"scheme": scheme, "max_rel_change": 0.5}, "pebbles": {"sand_threshold": 1e-3},
           "time": {"dt": dt, "t_end": t_end}, "output": {"snapshot_times": [0.0]}}
    ds, p, c = _run(cfg)
    _sane(ds, p, c)
    order = np.argsort(p["pid"])
    u = np.column_stack([p["u1"], p["u2"], p["u3"]])[order]
    u0 = np.column_stack([ds["pebble_u1"].values, ds["pebble_u2"].values, ds["pebble_u3"].values])
    u0 = u0[np.argsort(ds["pebble_id"].values)]
    return u0, u, ds


@pytest.mark.slow  # convergence orders over many step sizes
def test_two_pebbles_in_one_cell_are_the_two_body_flow_with_the_scheme_order():
    nu = flows.critical_friction(0.5, 0.8)
    u0, _, _ = _two_in_one_cell(0.01, "euler")
    y, z = (u0[0, 0] / u0[0, 2], u0[0, 1] / u0[0, 2], u0[0, 2]), (u0[1, 0] / u0[1, 2], u0[1, 1] / u0[1, 2], u0[1, 2])
    ref = flows.two_body(y, z, nu_s=nu[0], nu_r=nu[1], t_end=0.5, rtol=1e-13, atol=1e-14, sand_size=1e-3)
    want = np.array([[float(ref[f"{a}{i}"][-1]) for i in (1, 2, 3)] for a in ("u", "v")])
    # Euler: the beach's pair step is the core's two-body recursion, step for step
    eul = flows.two_body(y, z, nu_s=nu[0], nu_r=nu[1], t_end=0.5, method="euler", dt=0.01, sand_size=1e-3)
    _, u, _ = _two_in_one_cell(0.01, "euler")
    np.testing.assert_allclose(u, [[float(eul[f"{a}{i}"][-1]) for i in (1, 2, 3)] for a in ("u", "v")],
                               rtol=1e-12)
    for scheme, order in (("euler", 1.0), ("rk4", 4.0)):
        errs = [np.abs(_two_in_one_cell(dt, scheme)[1] - want).max() for dt in (0.01, 0.005)]
        assert np.log2(errs[0] / errs[1]) == pytest.approx(order, abs=0.15), errs


def _coupled(dt, splitting, scheme):
    """Two identical pebbles in one cell drifting to their null point without diffusion: deterministic."""
    cfg = {"processes": ["transport", "abrasion"], "domain": {"n_cells": 1},
           "initial": {"count": 2, "length_distribution": "fixed", "length": 80.0, "shape_distribution": "fixed",
                       "y1": 0.4, "y2": 0.7, "x_min": 5.0, "x_max": 5.0 + 1e-9},
           "transport": {"diffusivity": 0.0, "restoring_rate": 5.0},
           "abrasion": {"scheme": scheme, "rate": 2.0}, "pebbles": {"sand_threshold": 0.01},
           "time": {"dt": dt, "t_end": 1.0, "splitting": splitting}}
    ds, p, c = _run(cfg)
    _sane(ds, p, c)
    return np.array([p["x"][0], p["u1"][0]])


@pytest.mark.parametrize("scheme, u_order", [("euler", 1.0), ("rk4", 4.0)])
@pytest.mark.parametrize("splitting", ["lie", "strang"])
def test_orders_of_the_coupled_deterministic_beach(splitting, scheme, u_order):
    """Size: the pair scheme's order (abrasion does not depend on x in one cell). Position: first order
    for Lie and Strang alike, because the transport sub-step is an Euler step of the drift (measured
    0.96-1.10 between dt = 0.01 and 0.005), so Strang's second order is not reached."""
    ref = _coupled(1e-4, "strang", "rk4")
    e = np.array([np.abs(_coupled(dt, splitting, scheme) - ref) for dt in (0.01, 0.005)])
    orders = np.log2(e[0] / e[1])
    assert orders[0] == pytest.approx(1.0, abs=0.2), orders
    assert orders[1] == pytest.approx(u_order, abs=0.15), orders


def test_empty_cells():
    ds, p, cfg = _run(_scene(initial={"count": 3}, domain={"n_cells": 1000}))
    _sane(ds, p, cfg)
    assert (ds["count"].values == 0).sum() >= 997 * ds.sizes["time"]


def test_all_pebbles_vanish_before_the_end():
    """Identical pebbles in pairs in one cell vanish together: the beach empties and the run goes on."""
    ds, p, cfg = _run(_scene(processes=["abrasion"], domain={"n_cells": 1},
                             initial={"count": 64, "length_distribution": "fixed", "length": 6.0,
                                      "shape_distribution": "fixed", "y1": 0.5, "y2": 0.7},
                             time={"t_end": 5.0, "dt": 0.01}))
    _sane(ds, p, cfg)
    assert p["x"].size == 0 and int(ds["sand_count"][-1]) == 64 and ds.attrs["run_status"] == "completed"
    assert float(ds["total_volume"][-1]) == 0.0


def test_all_but_the_odd_one_vanish_with_transport():
    ds, p, cfg = _run(_scene(initial={"count": 301, "length": 6.0, "log_sd": 0.1}, time={"t_end": 10.0}))
    _sane(ds, p, cfg)
    assert p["x"].size <= 30  # at most one pebble per cell is left without a partner


@pytest.mark.parametrize("how", ["one cell", "all in the first cell"])
def test_a_cell_holding_all_pebbles(how):
    if how == "one cell":
        cfg = _scene(domain={"n_cells": 1})
    else:  # no transport: they stay in the first of 30 cells
        cfg = _scene(processes=["abrasion", "friction"], initial={"x_max": 0.5})
    ds, p, cfg = _run(cfg)
    _sane(ds, p, cfg)
    assert (ds["count"].values[-1] > 0).sum() == 1
