"""Numerical behaviour of the multi-body process at the extremes (issue 7).

Every case checks, on the records and on the per-pebble final states (also of
the pebbles that left): finite values, positive half-axes, the ordering
u1 <= u2 <= u3, no half-axis and no volume that ever grows (abrasion only
removes material; the process keeps no sand, so "conservation" here is
monotone loss), and the population bookkeeping. Where the method has an
order it is checked: the process's weak error against its dt -> 0 limit
(:func:`beachsim.multibody.mean_field.mean_field_limit`) is first order in dt (the N = 2
orders are in ``tests/multibody/test_multibody_process.py``).
"""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from beachsim.multibody import mean_field

from beachsim.box import flows

from beachsim import multibody
from beachsim.box.integrate import StepTooLargeError
from beachsim.multibody.experiments import initial_population

NU = flows.critical_friction(0.5, 0.8, "friction10")


def _u(ds):
    """Records as half-axes ``(time, pebble, 3)`` (NaN once out of the process)."""
    y3 = ds["y3"].values
    return np.stack([ds["y1"].values * y3, ds["y2"].values * y3, y3], axis=-1)


def _final_u(ds):
    y3 = ds["final_y3"].values
    return np.column_stack([ds["final_y1"].values * y3, ds["final_y2"].values * y3, y3])


def _sane(ds, y0):
    y0 = np.asarray(y0, dtype=float)
    n = len(y0)
    u = _u(ds)
    alive = ds["alive"].values
    a = u[alive]
    assert np.isfinite(a).all()
    assert (a[:, 0] > 0).all()
    assert (a[:, 0] <= a[:, 1]).all() and (a[:, 1] <= a[:, 2]).all()
    # no half-axis and no volume grows between records (while in the process)
    with np.errstate(invalid="ignore"):
        assert not np.any(np.diff(u, axis=0) > 0)
        vol = np.prod(u, axis=-1)
        assert not np.any(np.diff(vol, axis=0) > 0)
    # final states, including those of pebbles that left: a real, sorted, positive box no larger than at t = 0
    f = _final_u(ds)
    assert np.isfinite(f).all(), f
    assert (f[:, 0] > 0).all(), f"non-positive half-axis in a final state: {f[f[:, 0] <= 0]}"
    assert (f[:, 0] <= f[:, 1] * (1 + 1e-15)).all() and (f[:, 1] <= f[:, 2] * (1 + 1e-15)).all()
    u0 = np.column_stack([y0[:, 0] * y0[:, 2], y0[:, 1] * y0[:, 2], y0[:, 2]])
    assert (f <= u0 * (1 + 1e-12)).all()
    assert np.all(ds["n_active"].values + ds["n_vanished"].values + ds["n_omitted"].values == n)
    van = ds["left_reason"].values == multibody.LEFT_VANISHED
    assert np.all(f[van, 0] < ds.attrs["sand_size"])
    assert np.all(f[~van, 0] >= ds.attrs["sand_size"])


SCHEMES = ["euler", "rk4"]


@pytest.mark.parametrize("scheme", SCHEMES)
def test_very_flat_pebble_y1_to_0(scheme):
    y0 = np.array([[1e-3, 0.5, 10.0], [0.4, 0.7, 10.0], [0.5, 0.8, 9.0]])
    ds = multibody.simulate(y0, n_steps=50_000, dt=1e-3, nu_s=NU[0], nu_r=NU[1], scheme=scheme, seed=0,
                         record_every=10)
    _sane(ds, y0)
    # its smallest half-axis is 0.01 mm against 1e-3 sand: the flat pebble goes first
    assert int(ds["left_reason"][0]) == multibody.LEFT_VANISHED
    assert ds.attrs["status"] == "too_few_pebbles"


@pytest.mark.parametrize("scheme", SCHEMES)
def test_needle(scheme):
    y0 = np.array([[1e-3, 1e-3, 10.0], [1e-3, 2e-3, 9.0], [0.4, 0.7, 10.0]])
    ds = multibody.simulate(y0, n_steps=50_000, dt=1e-3, scheme=scheme, seed=1, record_every=1, law="none")
    _sane(ds, y0)
    # both needles vanish; the box they abrade loses almost nothing (needles have b, c ~ 0)
    assert np.all(ds["left_reason"].values[:2] == multibody.LEFT_VANISHED)
    assert float(ds["final_y3"][2]) > 0.99 * 10.0


@pytest.mark.parametrize("scheme", SCHEMES)
@pytest.mark.parametrize("friction", [False, True])
def test_start_within_1e9_of_the_sphere(scheme, friction):
    y0 = np.array([[1 - 1e-9, 1 - 5e-10, 10.0], [1 - 1e-9, 1.0, 10.0], [1.0, 1.0, 9.5]])
    nu = NU if friction else (0.0, 0.0)
    ds = multibody.simulate(y0, n_steps=20_000, dt=1e-3, nu_s=nu[0], nu_r=nu[1], scheme=scheme, seed=2,
                         record_every=20)
    _sane(ds, y0)
    y1 = ds["y1"].values[ds["alive"].values]
    if friction:  # friction pulls spheres off S towards the attractor (y1 must fall)
        assert np.nanmin(ds["final_y1"].values) < 0.99
    else:  # collisional abrasion of similar spheres keeps them at S
        assert (1.0 - y1 < 1e-6).all()


@pytest.mark.parametrize("scheme", SCHEMES)
def test_near_extinction(scheme):
    """Pebbles just above the sand size: rates grow like c / u^2, the updates are split, then they vanish."""
    sand = 1e-3
    y0 = np.array([[0.5, 0.8, 1.5 * sand / 0.5], [0.6, 0.9, 1.2 * sand / 0.6], [0.7, 0.9, 5.0]])
    ds = multibody.simulate(y0, n_steps=5_000, dt=1e-2, scheme=scheme, seed=3, sand_size=sand, record_every=1)
    _sane(ds, y0)
    assert np.all(ds["left_reason"].values[:2] == multibody.LEFT_VANISHED)
    assert ds.attrs["n_split_updates"] > 0


@pytest.mark.parametrize("scheme", SCHEMES)
@pytest.mark.parametrize("mode", ["relative", "fixed"])
@pytest.mark.parametrize("ratio", [1e-3, 1e3])
def test_size_ratio_1e3_both_ways(ratio, mode, scheme):
    """y3/z3 = 1e-3 (a grain among boulders) and 1e3: the smaller vanishes, the larger barely changes."""
    y3, z3 = 1.0, 1.0 / ratio
    y0 = np.array([[0.4, 0.7, y3], [0.5, 0.8, z3]])
    sand = 1e-4 * min(y3, z3)
    ds = multibody.simulate(y0, n_steps=100_000, dt=1e-3, dt_mode=mode, scheme=scheme, seed=4, sand_size=sand,
                         nu_s=NU[0], nu_r=NU[1], record_every=1)
    _sane(ds, y0)
    small, big = (0, 1) if ratio < 1 else (1, 0)
    assert int(ds["left_reason"][small]) == multibody.LEFT_VANISHED
    assert float(ds["final_y3"][big]) > 0.9 * y0[big, 2]


@pytest.mark.parametrize("law", ["friction10", "friction_multi"])
@pytest.mark.parametrize("nu", [0.0, 100.0])
def test_friction_coefficients_0_and_100(nu, law):
    y0 = initial_population(6, shape_spread=0.05, log_size_spread=0.1, seed=5)
    kw = dict(n_steps=20_000, dt=1e-3, seed=5, record_every=50)
    ds = multibody.simulate(y0, nu_s=nu, nu_r=nu, law=law, **kw)
    _sane(ds, y0)
    if nu == 0.0:  # zero coefficients are the collisional flow exactly
        ref = multibody.simulate(y0, law="none", **kw)
        np.testing.assert_array_equal(ds["y1"].values, ref["y1"].values)
    else:  # friction 100 mm/time dominates: flattening, many split updates, still sane
        assert ds.attrs["n_split_updates"] > 0


def test_largest_step_with_raise_is_named_and_a_safe_step_passes():
    """The strict recursion refuses a step that would change a half-axis by more than max_rel_change.

    The error names the step and the relative rate; ``max_rel_change / rate``
    is then a step that passes (the rate of the first update is that of the
    initial state, so the bound is sharp up to the 1 % margin).
    """
    y0 = np.array([[0.3, 0.6, 10.0], [0.4, 0.7, 8.0]])
    kw = dict(dt_mode="fixed", nu_s=NU[0], nu_r=NU[1], on_large_step="raise", n_steps=1, max_rel_change=0.1)
    with pytest.raises(StepTooLargeError, match=r"dt=0\.5") as exc:
        multibody.simulate(y0, dt=0.5, **kw)
    msg = str(exc.value)
    rate = float(msg.split("relative rate ")[1].split()[0])
    safe = 0.1 / rate
    ds = multibody.simulate(y0, dt=0.99 * safe, **kw)
    _sane(ds, y0)
    with pytest.raises(StepTooLargeError):
        multibody.simulate(y0, dt=1.01 * safe, **kw)


@pytest.mark.parametrize("scheme", SCHEMES)
@pytest.mark.parametrize("dt", [1.0, 1e3])
def test_largest_claimed_split_step(scheme, dt):
    """``on_large_step="split"`` claims any step works: sub-steps keep every half-axis change below
    ``max_rel_change``, whose largest allowed value is just below 1. No half-axis may go negative,
    also not in the last sub-step of a pebble that vanishes (its final state is recorded)."""
    y0 = np.array([[0.3, 0.6, 10.0], [0.4, 0.7, 9.0], [0.5, 0.8, 11.0]])
    ds = multibody.simulate(y0, n_steps=200, dt=dt, scheme=scheme, max_rel_change=0.999, max_substeps=10**6,
                         nu_s=NU[0], nu_r=NU[1], seed=6, record_every=1)
    _sane(ds, y0)


def test_n1_is_refused_and_n2_is_the_two_body_flow():
    with pytest.raises(ValueError, match="N >= 2"):
        multibody.simulate(np.array([[0.3, 0.6, 10.0]]), n_steps=10, dt=1e-3)
    y0 = np.array([[0.4, 0.7, 10.0], [0.5, 0.9, 8.0]])
    ds = multibody.simulate(y0, n_steps=400, dt=2.5e-4, dt_mode="fixed", nu_s=NU[0], nu_r=NU[1], record_every=400)
    _sane(ds, y0)
    lim = mean_field.mean_field_limit(y0, [float(ds["time"][-1])], nu_s=NU[0], nu_r=NU[1])
    np.testing.assert_allclose(_final_u(ds), lim["u"][0], rtol=2e-3)  # Euler, 400 steps: O(dt) error


def test_all_pebbles_vanish_before_the_end():
    y0 = initial_population(8, shape_spread=0.05, log_size_spread=0.2, seed=7)
    ds = multibody.simulate(y0, n_steps=10**7, dt=1e-2, nu_s=NU[0], nu_r=NU[1], seed=7, record_every=1000)
    _sane(ds, y0)
    assert ds.attrs["status"] == "too_few_pebbles" and ds.attrs["n_steps_done"] < 10**7
    assert int((ds["left_reason"] == multibody.LEFT_VANISHED).sum()) == 7
    assert int(ds["n_active"][-1]) == 1


def test_omission_of_all_but_one_at_the_start():
    y0 = initial_population(8, log_size_spread=0.1, seed=8)
    ds = multibody.simulate(y0, n_steps=1000, dt=1e-3, sigma=1e-9, seed=8)
    _sane(ds, y0)
    assert ds.attrs["status"] == "too_few_pebbles" and ds.attrs["n_steps_done"] == 0
    assert int((ds["left_reason"] == multibody.LEFT_OMITTED).sum()) == 7


def test_weak_error_is_first_order_in_dt():
    """E[mean y1], E[mean y2] of N = 64 pebbles at T against the mean-field limit, 64 seeds.

    Fixed steps, so the population time is exactly 2 dt n_steps / N (nobody
    vanishes before T = 0.1). Measured: the error halves with dt (ratios
    2.07, 2.18 for y1); the standard error of the finest error is ~15 times
    smaller than the error itself, so an order outside [0.75, 1.3] is not noise.
    """
    n = 64
    y0 = initial_population(n, center=(0.3, 0.6), shape_spread=0.03, log_size_spread=0.05, seed=0)
    errs, ses = [], []
    for dt in (1.6e-2, 8e-3, 4e-3):
        n_steps = int(round(0.1 * n / (2 * dt)))
        lim = mean_field.population_statistics(mean_field.mean_field_limit(
            y0, [2 * dt * n_steps / n], nu_s=NU[0], nu_r=NU[1])["u"][0])
        d = []
        for seed in range(64):
            ds = multibody.simulate(y0, n_steps=n_steps, dt=dt, dt_mode="fixed", nu_s=NU[0], nu_r=NU[1], seed=seed,
                                 record_every=n_steps)
            assert int(ds["n_active"][-1]) == n
            s = mean_field.population_statistics(_final_u(ds))
            d.append([s["mean_y1"] - lim["mean_y1"], s["mean_y2"] - lim["mean_y2"]])
        d = np.array(d)
        errs.append(d.mean(axis=0))
        ses.append(d.std(axis=0, ddof=1) / np.sqrt(len(d)))
    errs, ses = np.array(errs), np.array(ses)
    assert np.all(np.abs(errs[-1]) > 8 * ses[-1])
    orders = np.log2(errs[:-1] / errs[1:])
    assert np.all((orders > 0.75) & (orders < 1.3)), orders


pebble = st.tuples(st.floats(1e-3, 1.0), st.floats(1e-3, 1.0), st.floats(-2.0, 3.0)).map(
    lambda t: (min(t[0], t[1]), max(t[0], t[1]), 10.0 ** t[2]))


@settings(max_examples=30)
@given(y0=st.lists(pebble, min_size=2, max_size=5), seed=st.integers(0, 2**32 - 1),
       nu=st.sampled_from([0.0, 2.5, 100.0]), law=st.sampled_from(["friction10", "friction_multi"]),
       log_dt=st.floats(-4.0, 0.0), max_rel=st.sampled_from([0.01, 0.05, 0.1]),
       scheme=st.sampled_from(SCHEMES))
def test_invariants_at_extreme_states(y0, seed, nu, law, log_dt, max_rel, scheme):
    """Sizes from 0.01 to 1000 mm, ratios down to 1e-3, friction up to 100, relative steps up to 1."""
    y = np.array(y0)
    sand = 1e-3 * float(np.min(y[:, 0] * y[:, 2]))
    ds = multibody.simulate(y, n_steps=300, dt=10.0 ** log_dt, nu_s=nu, nu_r=nu, law=law, scheme=scheme,
                         max_rel_change=max_rel, max_substeps=10**5, sand_size=sand, seed=seed, record_every=3)
    _sane(ds, y)
