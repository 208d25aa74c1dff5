"""IMEX ARS(2,2,2) stepping: stability of the stabiliser rule, order, the exactly shrinking sphere."""
import math

import numpy as np
import pytest
from scipy.optimize import brentq

from beachsim.pde import evolve
from beachsim.pde.status import RhsInfo
from beachsim.pde.stepping import GAMMA, Z_EXPLICIT, _stabiliser, ars222_step

B, C = 0.5, 0.25    # a spherical abrader of radius 0.5 (b^2 = c): closed-form sphere solution


def _scalar_rhs(lam):
    def rhs(u):
        return lam * u, RhsInfo(0, 1.0, 0.0, 1.0, np.zeros(3))
    return rhs


def test_ars222_tableau():
    assert GAMMA == pytest.approx(1 - 1 / math.sqrt(2))
    # stiffly accurate, second order: on u' = lam u the amplification matches exp to O(z^3)
    for z in (1e-2, 5e-3):
        u, _ = ars222_step(np.array([1.0]), np.array([-z]), 1.0, _scalar_rhs(-z), np.array([-0.3 * z]))
        assert abs(u[0] - math.exp(-z)) < 0.5 * z ** 3


@pytest.mark.parametrize("z_max", [0.5, 1.9, 3.0, 10.0, 1e2, 1e4])
def test_stabiliser_rule_is_stable_for_every_diffusivity_up_to_the_reference(z_max):
    """Model problem u' = -a lam u, a in [0, D_ref]: the per-mode rule never amplifies."""
    dt = 1.0
    a_impl = _stabiliser(np.array([-z_max]), dt)          # D_ref lam dt = z_max
    for theta in np.linspace(0.0, 1.0, 41):               # a / D_ref
        lam = -theta * z_max
        u, _ = ars222_step(np.array([1.0]), np.array([lam]), dt, _scalar_rhs(lam), a_impl)
        assert abs(u[0]) <= 1.0 + 1e-12, (z_max, theta, u)
    if z_max <= Z_EXPLICIT:
        assert a_impl[0] == 0.0          # explicit: no splitting error where it is not needed


def test_imex_order_on_a_split_linear_problem():
    """u' = (lam_e + lam_i) u with lam_i implicit: global error falls 4x per halving."""
    lam_e, lam_i, T = -1.0, -30.0, 0.5
    errs = []
    for n in (20, 40, 80):
        dt, u = T / n, np.array([1.0])
        for _ in range(n):
            rhs = _scalar_rhs(lam_e + lam_i)
            u, _ = ars222_step(u, (lam_e + lam_i) * u, dt, rhs, np.array([lam_i]))
        errs.append(abs(u[0] - math.exp((lam_e + lam_i) * T)))
    slopes = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all(np.abs(slopes - 2) < 0.3), (errs, slopes)


def _sphere_time(R, R0=1.0, b=B):
    """t(R) for dR/dt = -(1 + 2b/R + b^2/R^2): integral of R^2 / (R + b)^2."""
    G = lambda r: r - 2 * b * math.log(r + b) - b * b / (r + b)  # noqa: E731
    return G(R0) - G(R)


def _sphere_radius(t):
    return brentq(lambda r: _sphere_time(r) - t, 1e-9, 1.0, xtol=1e-15, rtol=1e-15)


@pytest.mark.parametrize("representation", ["support", "radial"])
def test_sphere_shrinks_exactly_with_second_order_in_time(representation):
    """A sphere stays a sphere with dR/dt = -(1 + 2b/R + c/R^2); the error is O(dt_factor^2)."""
    T = np.array([0.05, 0.1, 0.15, 0.2])        # extinction at t = 0.2347
    exact = np.array([_sphere_radius(t) for t in T])
    errs = []
    for fac in (0.08, 0.04, 0.02):
        ds = evolve((1.0, 1.0, 1.0), b=B, c=C, degree=8, representation=representation, dt_factor=fac,
                    t_eval=T, t_end=T[-1], stop_fraction=None)
        got = ds.u3.sel(time=T).values
        np.testing.assert_allclose(ds.y1.values, 1.0, rtol=1e-13)   # stays exactly spherical
        np.testing.assert_allclose(ds.u1.values, ds.u3.values, rtol=1e-13)
        errs.append(np.max(np.abs(got / exact - 1)))
    slopes = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all(np.abs(slopes - 2) < 0.25), (errs, slopes)
    assert errs[-1] < 1e-3, errs        # relative error of R (down to R(0.2) = 0.40), dt_factor 0.02
    vol = ds.volume.sel(time=T).values
    np.testing.assert_allclose(vol, 4 / 3 * np.pi * ds.u3.sel(time=T).values ** 3, rtol=1e-12)


def test_lands_exactly_on_output_times_and_stop_size():
    ds = evolve((0.8, 0.9, 1.0), b=0.3, c=0.05, degree=12, t_eval=[0.01, 0.0234, 0.05], stop_fraction=0.4)
    assert ds.attrs["status"] == "stop_fraction"
    np.testing.assert_array_equal(ds.time.values[:4], [0.0, 0.01, 0.0234, 0.05])
    assert ds.u3.values[-1] == pytest.approx(0.4 * ds.u3.values[0], rel=1e-9)
    assert ds.u3.values[-2] > 0.4 * ds.u3.values[0]
