"""Numerical behaviour of the deterministic flows at the extremes (issues 2 and 7).

Every case asserts finite output, positive sizes, the ordering u1 <= u2 <= u3, sizes that never grow,
and, where the scheme has one, its convergence order.
"""
import numpy as np
import pytest

from beachsim.box import flows
from beachsim.box.integrate import StepTooLargeError


def _sane(ds, prefixes=("u",)):
    for p in prefixes:
        a, b, c = (ds[f"{p}{i}"].values for i in (1, 2, 3))
        assert np.isfinite(a).all() and np.isfinite(b).all() and np.isfinite(c).all()
        assert (a > 0).all()
        assert (a <= b).all() and (b <= c).all()
        # sizes never grow (tiny slack for the adaptive solvers' round-off)
        for v in (a, b, c):
            assert (np.diff(v) <= 1e-12 * v[:-1]).all()


@pytest.mark.parametrize("method", ["DOP853", "Radau", "LSODA"])
def test_very_flat_pebble(method):
    ds = flows.steady_state((1e-3, 0.5, 1.0), (1.0, 1.0, 0.2), method=method, sand_size=1e-5, rtol=1e-8)
    _sane(ds)
    assert ds.attrs["status"] == "vanished"


@pytest.mark.parametrize("method", ["DOP853", "LSODA"])
def test_needle(method):
    ds = flows.steady_state((0.01, 0.01, 1.0), (1.0, 1.0, 0.5), method=method, sand_size=1e-4, rtol=1e-8)
    _sane(ds)
    # the tips go first: the needle rounds off towards S before it vanishes
    assert float(ds.y1[-1]) > 0.5


@pytest.mark.parametrize("flow", ["steady", "self_dual"])
def test_start_within_1e9_of_the_sphere(flow):
    y0 = (1 - 1e-9, 1 - 5e-10, 1.0)
    ds = (flows.steady_state(y0, (1, 1, 1.0)) if flow == "steady" else flows.self_dual(y0))
    _sane(ds)
    assert ds.attrs["t_sphere"] == 0.0
    assert (1 - ds.y1 < 1e-6).all()  # R/r = 1 < 3 and self-dual: S attracts


def test_start_at_the_sphere_exactly():
    ds = flows.self_dual((1.0, 1.0, 1.0), nu_s=0.0, nu_r=0.0)
    _sane(ds)
    np.testing.assert_array_equal(ds.y1.values, 1.0)


@pytest.mark.slow  # compiles every fixed-step integrator
def test_near_extinction_fixed_steps_refuse_rather_than_return_garbage():
    # rates grow like c / u^2: a step that is fine at the start is not near the end
    with pytest.raises(StepTooLargeError, match="dt="):
        flows.steady_state((0.5, 0.7, 1.0), (1, 1, 0.5), method="rk4", dt=1e-3, sand_size=1e-6)
    ds = flows.steady_state((0.5, 0.7, 1.0), (1, 1, 0.5), sand_size=1e-6)  # adaptive: fine
    _sane(ds)
    # at u1 ~ 6e-6 mm the remaining lifetime u^3/c is below the spacing of doubles near
    # t = 0.107: the solver stops there and the pebble is reported vanished, not NaN
    assert ds.attrs["status"] == "vanished" and float(ds.u1[-1]) < 1e-5


@pytest.mark.parametrize("ratio", [1e-3, 1e3])
def test_extreme_size_ratios(ratio):
    """y3/z3 of 1e-3 (a grain among boulders) and 1e3 (a boulder among grains), two-body."""
    y3, z3 = 1.0, 1.0 / ratio
    ds = flows.two_body((0.4, 0.7, y3), (0.5, 0.8, z3), sand_size=1e-4 * min(y3, z3), rtol=1e-8)
    _sane(ds, ("u", "v"))
    assert ds.attrs["status"] == "vanished"
    # the smaller pebble vanishes, the larger is barely touched relative to its size
    small, big = ("u", "v") if ratio < 1 else ("v", "u")
    assert float(ds[f"{small}1"][-1]) <= 1e-4 * min(y3, z3) * (1 + 1e-6)
    assert float(ds[f"{big}3"][-1]) > 0.9 * float(ds[f"{big}3"][0])


@pytest.mark.parametrize("nu", [0.0, 100.0])
@pytest.mark.parametrize("law", ["friction10", "friction_multi"])
def test_friction_coefficients_0_and_100(nu, law):
    ds = flows.self_dual((0.3, 0.6, 10.0), nu_s=nu, nu_r=nu, law=law, sand_size=1e-3, rtol=1e-8)
    _sane(ds)
    if nu == 0.0:
        assert (np.diff(ds.y1.values) >= -1e-12).all()  # collisional self-dual: towards S


@pytest.mark.parametrize("method, order", [("euler", 1), ("rk4", 4)])
def test_largest_claimed_step_and_order_with_strong_friction(method, order):
    """The guard's suggested step runs; the order holds with nu = 100 (stiffer shape dynamics)."""
    kw = dict(nu_s=100.0, nu_r=100.0, t_end=0.02)
    y0 = (0.4, 0.7, 10.0)
    with pytest.raises(StepTooLargeError) as exc:
        flows.self_dual(y0, method=method, dt=0.02, **kw)
    safe = float(str(exc.value).split("Use dt <= ")[1].split(",")[0])
    _sane(flows.self_dual(y0, method=method, dt=safe, **kw))
    ref = flows.self_dual(y0, method="DOP853", rtol=1e-13, atol=1e-15, **kw)
    errs = []
    for n in ((64, 128) if method == "euler" else (32, 64)):
        ds = flows.self_dual(y0, method=method, dt=kw["t_end"] / n, **kw)
        errs.append(max(abs(float(ds[v][-1] - ref[v][-1])) for v in ("y1", "y2")))
    assert np.log2(errs[0] / errs[1]) == pytest.approx(order, rel=0.1)
