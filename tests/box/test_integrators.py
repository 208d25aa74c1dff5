"""Integrator tests: convergence orders, events, step-size guard, invariants, input errors."""
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from beachsim.box import flows
from beachsim.box.integrate import StepTooLargeError

CASES = {
    "steady_state": lambda **kw: flows.steady_state((0.4, 0.7, 1.0), (0.6, 0.8, 0.5), **kw),
    "self_dual": lambda **kw: flows.self_dual((0.4, 0.7, 1.0), **kw),
    "two_body": lambda **kw: flows.two_body((0.4, 0.7, 1.0), (0.5, 0.9, 0.8), **kw),
}
FRICTION = dict(nu_s=0.3, nu_r=0.4, law="friction10")
T_END = 0.02  # a quarter of the earliest extinction (two_body: t = 0.079; steady 0.10; self-dual 0.13)


def _end(ds):
    keys = ["y1", "y2", "y3"] + (["z1", "z2", "z3"] if "z1" in ds else [])
    return np.array([float(ds[k][-1]) for k in keys])


@pytest.mark.parametrize("flow", sorted(CASES))
@pytest.mark.parametrize("method, order", [("euler", 1), ("rk4", 4)])
def test_measured_convergence_order(flow, method, order):
    run = CASES[flow]
    ref = _end(run(method="DOP853", rtol=1e-13, atol=1e-15, t_end=T_END, **FRICTION))
    ns = [20, 40, 80, 160] if method == "euler" else [5, 10, 20, 40]
    errs = [np.abs(_end(run(method=method, dt=T_END / n, t_end=T_END, **FRICTION)) - ref).max() for n in ns]
    slopes = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    # asymptotic regime: the last halving gives the order to within 10 %
    assert abs(slopes[-1] - order) < 0.1 * order, (errs, slopes)
    assert errs[-1] > 1e-13  # ~500 eps: above round-off, so the slope is meaningful


def test_reference_is_converged_in_tolerance():
    """DOP853 at rtol 1e-13 agrees with rtol 5e-14 to ~1e-12: a valid reference."""
    run = CASES["two_body"]
    a = _end(run(method="DOP853", rtol=1e-13, atol=1e-15, t_end=T_END, **FRICTION))
    b = _end(run(method="DOP853", rtol=5e-14, atol=1e-15, t_end=T_END, **FRICTION))
    assert np.abs(a - b).max() < 1e-11


@pytest.mark.parametrize("method", ["Radau", "LSODA", "RK45"])
def test_other_adaptive_methods_agree(method):
    run = CASES["steady_state"]
    ref = _end(run(method="DOP853", rtol=1e-12, t_end=T_END, **FRICTION))
    got = _end(run(method=method, rtol=1e-9, atol=1e-12, t_end=T_END, **FRICTION))
    assert np.abs(got - ref).max() < 1e-6


def test_step_too_large_is_an_error_naming_dt_and_a_safe_value():
    with pytest.raises(StepTooLargeError, match=r"dt=0.05 .* Use dt <= ") as exc:
        flows.steady_state((0.83, 0.91, 1.0), (1.0, 1.0, 0.1), method="euler", dt=0.05)
    safe = float(str(exc.value).split("Use dt <= ")[1].split(",")[0])
    # the suggested step passes the same stage of the run (the guard is local in time)
    t_fail = float(str(exc.value).split("near t=")[1].split(":")[0])
    ds = flows.steady_state((0.83, 0.91, 1.0), (1.0, 1.0, 0.1), method="euler", dt=safe, t_end=t_fail + 0.05)
    assert np.isfinite(ds.y1).all()


def test_vanish_event_stops_at_sand_size():
    ds = flows.steady_state((0.5, 0.7, 1.0), (1.0, 1.0, 0.5), sand_size=0.01)
    assert ds.attrs["status"] == "vanished"
    assert float(ds.u1[-1]) == pytest.approx(0.01, rel=1e-6)
    assert float(ds.u1[-2]) > 0.01
    ds = flows.steady_state((0.5, 0.7, 1.0), (1.0, 1.0, 0.5), sand_size=0.03, method="rk4", dt=1e-5)
    assert ds.attrs["status"] == "vanished" and float(ds.u1[-1]) < 0.03 <= float(ds.u1[-2])


def test_sphere_event():
    ds = flows.self_dual((0.9, 0.95, 100.0), sphere_tol=1e-3, stop_at_sphere=True)
    assert ds.attrs["status"] == "sphere"
    assert 1 - float(ds.y1[-1]) == pytest.approx(1e-3, rel=1e-6)
    assert ds.attrs["t_sphere"] == pytest.approx(float(ds.time[-1]))


def test_relabelling_keeps_axes_sorted():
    # nearly equal u1, u2 under a large abrader (Gauss term dominant): d(du2 - du1)/d(u2 - u1)
    # ~ 4c/u^3 is four times the relative rate, so one Euler step changing the axes by ~40 %
    # makes u2 overtake u1
    dt = 3.3e-3
    ds = flows.steady_state((0.99, 0.995, 1.0), (1.0, 1.0, 10.0), method="euler", dt=dt,
                            t_end=dt, max_rel_change=0.5)
    assert ds.attrs["n_relabel"] >= 1
    assert (ds.u1 <= ds.u2).all() and (ds.u2 <= ds.u3).all()


@settings(max_examples=40)
@given(st.floats(0.01, 1.0), st.floats(0.01, 1.0), st.floats(0.05, 20.0), st.floats(0.05, 20.0),
       st.floats(0.0, 20.0), st.floats(0.0, 20.0), st.sampled_from(["friction10", "friction_multi"]))
def test_trajectories_stay_in_the_zingg_triangle(a, b, y3, z3, nu_s, nu_r, law):
    y1, y2 = sorted((a, b))
    ds = flows.two_body((y1, y2, y3), (y1, y2, z3), nu_s=nu_s, nu_r=nu_r, law=law, rtol=1e-8,
                        sand_size=1e-3 * min(y3, z3))
    for r in ("y", "z"):
        r1, r2 = ds[f"{r}1"].values, ds[f"{r}2"].values
        assert np.isfinite(r1).all() and np.isfinite(r2).all()
        assert (r1 > 0).all() and (r1 <= r2).all() and (r2 <= 1).all()
        assert (np.diff(ds[f"{r}3"].values) <= 0).all()  # sizes never grow


def test_dataset_layout():
    ds = CASES["two_body"](t_end=T_END, **FRICTION)
    for v in ("u1", "u2", "u3", "y1", "y2", "y3", "v1", "v2", "v3", "z1", "z2", "z3"):
        assert v in ds and ds[v].dims == ("time",) and "units" in ds[v].attrs
    for k in ("method", "nu_s", "nu_r", "law", "status", "rtol", "sand_size"):
        assert k in ds.attrs
    np.testing.assert_allclose(ds.y1, ds.u1 / ds.u3)


@pytest.mark.parametrize("kw, word", [
    (dict(y0=(0.8, 0.5, 1.0)), "y1"),
    (dict(y0=(0.5, 0.8, -1.0)), "y3"),
    (dict(y0=(0.5, 0.8)), "3 entries"),
    (dict(nu_s=-1.0), "nu_s"),
    (dict(law="coulomb"), "law"),
    (dict(method="heun"), "method"),
    (dict(method="euler"), "dt is required"),
    (dict(method="rk4", dt=0.0), "dt"),
    (dict(t_end=float("nan")), "t_end"),
    (dict(sand_size=0.0), "sand_size"),
])
def test_bad_arguments_raise_value_error_naming_them(kw, word):
    args = dict(y0=(0.5, 0.8, 1.0))
    args.update(kw)
    with pytest.raises(ValueError, match=word):
        flows.self_dual(args.pop("y0"), **args)


def test_output_interval_does_not_change_the_solution():
    """Recording every step or every 7th gives the same states at the shared times."""
    a = flows.self_dual((0.3, 0.6, 1.0), method="rk4", dt=1e-3, t_end=0.05, record_every=1)
    b = flows.self_dual((0.3, 0.6, 1.0), method="rk4", dt=1e-3, t_end=0.05, record_every=7)
    assert float(b.time[-1]) == pytest.approx(0.05, abs=1e-15)  # lands exactly on t_end
    common = a.sel(time=b.time.values[:-1], method="nearest")
    np.testing.assert_array_equal(common.y1.values, b.y1.values[:-1])
    assert float(a.y1[-1]) == float(b.y1[-1])


def test_vectorised_unified_rates_match_the_integrator_rhs():
    y1 = np.array([0.3, 0.5, 0.9])
    y2 = np.array([0.6, 0.8, 0.95])
    d = flows.unified_rates((y1, y2, 2.0), (0.5, 0.7, 1.0), nu_s=0.2, nu_r=0.3)
    for i in range(3):
        ds = flows.steady_state((y1[i], y2[i], 2.0), (0.5, 0.7, 1.0), nu_s=0.2, nu_r=0.3,
                                method="euler", dt=1e-9, t_end=1e-9)
        assert float(ds.y1[-1] - ds.y1[0]) / 1e-9 == pytest.approx(d[0][i], rel=1e-5)
        assert float(ds.y3[-1] - ds.y3[0]) / 1e-9 == pytest.approx(d[2][i], rel=1e-5)


def test_t_eval_beyond_extinction_returns_start_and_vanish_state():
    ds = flows.two_body((0.3, 0.6, 10.0), (0.4, 0.7, 8.0), t_end=20.0, t_eval=[20.0])
    assert ds.attrs["status"] == "vanished"
    assert float(ds.time[0]) == 0.0 and 0 < float(ds.time[-1]) < 20.0
    assert ds.sizes["time"] == 2
