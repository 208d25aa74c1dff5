"""The multi-body Markov process (beachsim.multibody.process): definitions, limits, invariants, bad input.

Tolerances: Euler is first order, RK4 fourth; the N = 2 process *is* the
two-body recursion, so it is compared with the core's fixed-step flow to
round-off and with DOP853 (rtol 1e-12) for the observed order. The r = 1
process is the self-dual recursion pebble by pebble.
"""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from beachsim.box import flows

from beachsim import multibody
from beachsim.box.integrate import StepTooLargeError
from beachsim.multibody.experiments import deterministic_distance, initial_population

NU = flows.critical_friction(0.5, 0.8, "friction10")
Y2 = np.array([[0.3, 0.6, 10.0], [0.4, 0.7, 8.0]])


def _pop(n=6, seed=0):
    return initial_population(n, shape_spread=0.05, log_size_spread=0.05, seed=seed)


# ------------------------------------------------------------------ bad input
@pytest.mark.parametrize("kw, match", [
    (dict(y0=[[0.3, 0.6, 10.0]]), "N >= 2"),
    (dict(y0=[[0.3, 0.6], [0.3, 0.6]]), r"shape \(N, 3\)"),
    (dict(y0=[[0.7, 0.6, 1.0], [0.3, 0.6, 1.0]]), "y1"),
    (dict(y0=[[0.3, 0.6, -1.0], [0.3, 0.6, 1.0]]), r"y3, mm"),
    (dict(y0=[[np.nan, 0.6, 1.0], [0.3, 0.6, 1.0]]), "finite"),
    (dict(dt=0.0), "dt"),
    (dict(dt=np.nan), "dt"),
    (dict(n_steps=0), "n_steps"),
    (dict(n_steps=2.5), "n_steps"),
    (dict(dt_mode="adaptive"), "dt_mode"),
    (dict(draw="nearest"), "draw"),
    (dict(draw="correlated", r=1.5), r"r is above the allowed range; got 1.5; allowed: \[0, 1\]"),
    (dict(r=0.5), "draw='correlated'"),
    (dict(draw="sigma"), "needs sigma"),
    (dict(sigma=-1.0), "sigma"),
    (dict(sigma=0.5, sigma_rule="median"), "sigma_rule"),
    (dict(scheme="rk45"), "scheme"),
    (dict(law="coulomb"), "law"),
    (dict(nu_s=-1.0), "nu_s"),
    (dict(record_every=0), "record_every"),
    (dict(max_rel_change=1.0), "max_rel_change"),
    (dict(on_large_step="ignore"), "on_large_step"),
    (dict(seed=-3), "seed"),
    (dict(seed=1.5), "seed"),
    (dict(hard=[True, True]), "hard"),
    (dict(hard=[True]), "hard"),
    (dict(hard=[False, True], scheme="rk4"), "euler"),
    (dict(sand_size=5.0), "already sand"),
    (dict(tau_end=0.0), "tau_end"),
])
def test_bad_input_raises_value_error_naming_the_argument(kw, match):
    args = dict(y0=Y2, n_steps=10, dt=1e-3)
    args.update(kw)
    with pytest.raises(ValueError, match=match):
        multibody.simulate(args.pop("y0"), **args)


# ------------------------------------------------------------------ reproducibility, definitions
def test_same_seed_same_output_and_seed_in_attrs():
    kw = dict(n_steps=300, dt=5e-3, nu_s=NU[0], nu_r=NU[1], sigma=1.0)
    a = multibody.simulate(_pop(), seed=11, **kw)
    b = multibody.simulate(_pop(), seed=11, **kw)
    c = multibody.simulate(_pop(), seed=12, **kw)
    assert a.identical(b)
    assert not np.array_equal(a["y1"].values, c["y1"].values, equal_nan=True)
    assert a.attrs["seed"] == 11 and a.attrs["sigma"] == 1.0 and a.attrs["dt_mode"] == "relative"
    for key in ("n_steps", "dt", "nu_s", "nu_r", "law", "draw", "r", "sigma_rule", "scheme", "sand_size"):
        assert key in a.attrs


def test_seed_sequence_accepted_and_reproducible():
    ss = np.random.SeedSequence(2024)
    a = multibody.simulate(_pop(), n_steps=100, dt=5e-3, seed=ss)
    b = multibody.simulate(_pop(), n_steps=100, dt=5e-3, seed=np.random.SeedSequence(2024))
    assert a.identical(b) and a.attrs["seed"] == 2024


def test_correlated_r0_is_exactly_the_uncorrelated_draw():
    kw = dict(n_steps=400, dt=5e-3, nu_s=NU[0], nu_r=NU[1], seed=5)
    a = multibody.simulate(_pop(8), **kw)
    b = multibody.simulate(_pop(8), draw="correlated", r=0.0, **kw)
    assert np.array_equal(a["y1"].values, b["y1"].values, equal_nan=True)
    assert np.array_equal(a["y3"].values, b["y3"].values, equal_nan=True)


def test_draw_sigma_is_uncorrelated_with_omission():
    kw = dict(n_steps=400, dt=5e-3, nu_s=NU[0], nu_r=NU[1], seed=5, sigma=0.2)
    a = multibody.simulate(_pop(8), draw="sigma", **kw)
    b = multibody.simulate(_pop(8), **kw)
    assert np.array_equal(a["y3"].values, b["y3"].values, equal_nan=True)


@pytest.mark.parametrize("r", [0.3, 0.7])
def test_correlated_draw_copies_with_probability_r(r):
    """A copy is a self-dual step: one pebble advances; the share of such updates estimates r."""
    n, steps = 10, 6000
    ds = multibody.simulate(initial_population(n, seed=1), n_steps=steps, dt=1e-5, draw="correlated", r=r,
                         seed=3, record_every=steps)
    # every iteration advances 2 pebbles (distinct pair) or 1 (copy): total updates = 2 steps - copies
    copies = 2 * steps - int(ds["n_updates"].sum())
    # binomial: 5 standard deviations
    assert abs(copies / steps - r) < 5 * np.sqrt(r * (1 - r) / steps)


def test_time_coordinate_is_mean_abrasion_time_per_pebble():
    ds = multibody.simulate(_pop(6), n_steps=500, dt=2e-3, dt_mode="fixed", seed=0, record_every=50)
    # fixed dt, nothing vanished: every pair update adds 2 dt of abrasion over 6 pebbles
    assert int(ds["n_active"][-1]) == 6
    np.testing.assert_allclose(ds["time"].values, ds["step"].values * 2 * 2e-3 / 6, rtol=1e-12)
    np.testing.assert_allclose(ds["age"].values.sum(axis=1), ds["step"].values * 2 * 2e-3, rtol=1e-12)


def test_relative_step_is_dt_times_geometric_mean_size():
    ds_r = multibody.simulate(Y2, n_steps=1, dt=1e-3, dt_mode="relative")
    g = float(np.exp(np.mean(np.log(Y2[:, 2]))))
    ds_f = multibody.simulate(Y2, n_steps=1, dt=1e-3 * g, dt_mode="fixed")
    np.testing.assert_allclose(ds_r["y3"].values, ds_f["y3"].values, rtol=1e-14)
    np.testing.assert_allclose(ds_r["age"].values[-1], 1e-3 * g, rtol=1e-14)


# ------------------------------------------------------------------ N = 2 is the two-body flow
def test_n2_euler_is_the_two_body_euler_recursion():
    dt, n = 2e-3, 150
    ds = multibody.simulate(Y2, n_steps=n, dt=dt, dt_mode="fixed", nu_s=NU[0], nu_r=NU[1], seed=7)
    ref = flows.two_body(Y2[0], Y2[1], nu_s=NU[0], nu_r=NU[1], method="euler", dt=dt, t_end=n * dt)
    np.testing.assert_allclose(ds["time"].values, ref["time"].values, rtol=1e-12)
    for ours, theirs in (("y1", "y1"), ("y2", "y2"), ("y3", "y3")):
        np.testing.assert_allclose(ds[ours].values[:, 0], ref[theirs].values, rtol=1e-12, atol=1e-14)
    for ours, theirs in (("y1", "z1"), ("y2", "z2"), ("y3", "z3")):
        np.testing.assert_allclose(ds[ours].values[:, 1], ref[theirs].values, rtol=1e-12, atol=1e-14)


@pytest.mark.parametrize("scheme, order, lo, hi", [("euler", 1, 0.9, 1.1), ("rk4", 4, 3.6, 4.4)])
def test_n2_converges_to_the_two_body_ode_with_the_scheme_order(scheme, order, lo, hi):
    t_end = 0.3
    ref = flows.two_body(Y2[0], Y2[1], nu_s=NU[0], nu_r=NU[1], t_end=t_end, rtol=1e-12, atol=1e-14)
    exact = np.array([ref["y1"][-1], ref["y2"][-1], ref["z1"][-1], ref["z2"][-1]], dtype=float)
    ns = (50, 100, 200) if scheme == "euler" else (25, 50, 100)
    errs = []
    for n in ns:
        ds = multibody.simulate(Y2, n_steps=n, dt=t_end / n, dt_mode="fixed", nu_s=NU[0], nu_r=NU[1],
                             scheme=scheme, record_every=n, on_large_step="raise", max_rel_change=0.5)
        last = ds.isel(time=-1)
        got = np.array([last["y1"][0], last["y2"][0], last["y1"][1], last["y2"][1]], dtype=float)
        errs.append(np.max(np.abs(got - exact)))
    slopes = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all((slopes > lo) & (slopes < hi)), (scheme, errs, slopes)


# ------------------------------------------------------------------ r = 1 is the self-dual flow
def test_r1_is_the_self_dual_recursion_pebble_by_pebble():
    y0 = np.array([[0.25, 0.5, 10.0], [0.4, 0.9, 7.0], [0.6, 0.65, 12.0]])
    dt = 2e-3
    ds = multibody.simulate(y0, n_steps=600, dt=dt, dt_mode="fixed", nu_s=NU[0], nu_r=NU[1],
                         draw="correlated", r=1.0, seed=4)
    assert int(ds["n_updates"].sum()) == 600  # one pebble per iteration
    for p in range(3):
        k = int(ds["n_updates"][p])
        ref = flows.self_dual(tuple(y0[p]), nu_s=NU[0], nu_r=NU[1], method="euler", dt=dt, t_end=k * dt)
        np.testing.assert_allclose([ds["final_y1"][p], ds["final_y2"][p], ds["final_y3"][p]],
                                   [ref["y1"][-1], ref["y2"][-1], ref["y3"][-1]], rtol=1e-11)


def test_r1_relative_step_follows_the_deterministic_self_dual_trajectory():
    """Relative steps differ per update; the path must stay within the Euler error O(dt) of DOP853."""
    y0 = np.array([[0.3, 0.6, 10.0], [0.45, 0.7, 9.0], [0.7, 0.9, 11.0]])
    errs = []
    for dt in (4e-3, 2e-3):
        ds = multibody.simulate(y0, n_steps=int(1.2 / dt), dt=dt, nu_s=NU[0], nu_r=NU[1], draw="correlated",
                             r=1.0, seed=1, record_every=7)
        e = 0.0
        for p in range(3):
            ref = flows.self_dual(tuple(y0[p]), nu_s=NU[0], nu_r=NU[1], rtol=1e-10)
            age = ds["age"].values[:, p]
            ok = np.isfinite(age)
            for v in ("y1", "y2"):
                e = max(e, np.max(np.abs(ds[v].values[ok, p] - np.interp(age[ok], ref["time"], ref[v]))))
        errs.append(e)
    assert errs[0] < 0.05
    # first order: halving dt roughly halves the error (interpolation error is far smaller)
    assert 1.5 < errs[0] / errs[1] < 2.6, errs


def test_r1_convergence_metric_equals_the_deterministic_value():
    y0 = initial_population(8, shape_spread=0.0, log_size_spread=0.0)
    ds = multibody.simulate(y0, n_steps=40_000, dt=2e-4, nu_s=NU[0], nu_r=NU[1], draw="correlated", r=1.0,
                         seed=0, record_every=4, tau_end=0.32)
    s = multibody.convergence_summary(ds)
    assert s["n_reached"] == 8
    det = deterministic_distance(tau=multibody.TAU_EVAL)
    # Euler with shape step 2e-4: the distance is off by O(dt) relative to its own size
    assert abs(s["metric"] - det) < 0.1 * det, (s, det)


# ------------------------------------------------------------------ sigma rules
def _omitted_at_start(logs, sigma, rule):
    y0 = np.column_stack([np.full(len(logs), 0.5), np.full(len(logs), 0.8), 10.0 * np.exp(logs)])
    ds = multibody.simulate(y0, n_steps=1, dt=1e-9, sigma=sigma, sigma_rule=rule)
    return set(np.flatnonzero(ds["left_reason"].values == multibody.LEFT_OMITTED).tolist())


@pytest.mark.parametrize("logs, sigma, rule, expected", [
    # printed formula: sigma_i = distance to the farther end; sequential drops the outlier only
    ([0.0, 0.1, 0.2, 1.0], 0.5, "max_sequential", {3}),
    ([0.0, 0.8, 0.9, 1.0], 0.5, "max_sequential", {0}),
    # all at once: every pebble is more than 0.5 from one end
    ([0.0, 0.1, 0.2, 1.0], 0.5, "max_simultaneous", {0, 1, 2, 3}),
    ([0.0, 0.3, 0.35, 0.4, 0.7], 0.6, "max_simultaneous", {0, 4}),
    # the sentence: isolated pebbles
    ([0.0, 0.1, 0.2, 1.0], 0.5, "nearest_sequential", {3}),
    ([0.0, 0.1, 0.2, 1.0], 0.5, "nearest_simultaneous", {3}),
    ([0.0, 0.4, 0.8, 1.2, 1.6], 0.45, "nearest_simultaneous", set()),
    ([0.0, 0.1, 0.5, 0.55, 0.6], 0.2, "max_sequential", {0, 1}),
    ([0.0, 1.0, 2.1], 0.5, "nearest_simultaneous", {0, 1, 2}),
])
def test_sigma_rule_readings(logs, sigma, rule, expected):
    assert _omitted_at_start(np.array(logs), sigma, rule) == expected


def test_sequential_readings_stop_at_one_pebble():
    """All pebbles mutually isolated: one at a time leaves the last one; all at once leaves none."""
    logs = np.array([0.0, 1.0, 2.1])
    assert len(_omitted_at_start(logs, 0.5, "nearest_sequential")) == 2
    assert 2 in _omitted_at_start(logs, 0.5, "nearest_sequential")  # the most isolated goes first
    assert len(_omitted_at_start(logs, 0.5, "max_sequential")) == 2


def test_max_sequential_keeps_the_range_within_sigma_during_the_run():
    ds = multibody.simulate(_pop(12), n_steps=3000, dt=5e-3, nu_s=NU[0], nu_r=NU[1], sigma=0.3, seed=2)
    rng = ds["log_size_range"].values
    assert np.all(rng[np.isfinite(rng)] <= 0.3 + 1e-12)
    assert int(ds["n_omitted"][-1]) > 0
    # omitted pebbles are recorded with the step they left at, not dropped
    om = ds["left_reason"].values == multibody.LEFT_OMITTED
    assert np.all(ds["left_step"].values[om] >= 0)


# ------------------------------------------------------------------ vanishing, steps
def test_pebbles_vanish_into_sand_and_are_recorded():
    ds = multibody.simulate(_pop(5), n_steps=200_000, dt=0.01, nu_s=NU[0], nu_r=NU[1], seed=3)
    assert ds.attrs["status"] == "too_few_pebbles"
    reason = ds["left_reason"].values
    assert np.sum(reason == multibody.LEFT_VANISHED) == 4 and np.sum(reason == multibody.IN_PROCESS) == 1
    van = reason == multibody.LEFT_VANISHED
    assert np.all(ds["final_y1"].values[van] * ds["final_y3"].values[van] < ds.attrs["sand_size"])
    for p in np.flatnonzero(van):
        k = int(np.searchsorted(ds["step"].values, ds["left_step"].values[p]))
        assert np.all(np.isnan(ds["y1"].values[k:, p])) and not np.any(ds["alive"].values[k:, p])
        assert np.all(np.isfinite(ds["y1"].values[:k, p]))


def test_fixed_step_that_is_fine_at_first_becomes_too_large_and_is_detected():
    """Shape rates grow like 1/y3: the paper's fixed dt fails later; the relative step does not.

    Two identical pebbles stay identical (the self-dual flow), so the relative
    step changes the shape by the same amount per step all the way to sand.
    """
    y0 = np.array([[0.3, 0.6, 10.0], [0.3, 0.6, 10.0]])
    kw = dict(nu_s=NU[0], nu_r=NU[1], seed=1, on_large_step="raise", n_steps=400_000)
    first = multibody.simulate(y0, dt=0.005, dt_mode="fixed", **dict(kw, n_steps=1), record_every=1)
    assert first.attrs["n_steps_done"] == 1  # fine at the start
    with pytest.raises(StepTooLargeError, match="too large"):
        multibody.simulate(y0, dt=0.005, dt_mode="fixed", **kw)
    ds = multibody.simulate(y0, dt=0.005 / 10.0, dt_mode="relative", **kw)
    assert ds.attrs["status"] == "too_few_pebbles" and ds.attrs["n_split_updates"] == 0
    assert np.all(ds["left_reason"].values == multibody.LEFT_VANISHED)


def test_split_updates_are_first_order_in_the_sub_step_size():
    """A too-large update is sub-stepped by the core; the error then scales with max_rel_change."""
    ref = flows.two_body(Y2[0], Y2[1], nu_s=NU[0], nu_r=NU[1], t_end=0.3, rtol=1e-12, atol=1e-14)
    errs = []
    for mr in (0.04, 0.01):
        ds = multibody.simulate(Y2, n_steps=3, dt=0.1, dt_mode="fixed", nu_s=NU[0], nu_r=NU[1], max_rel_change=mr)
        assert ds.attrs["n_split_updates"] == 3
        errs.append(abs(float(ds["y1"][-1, 0]) - float(ref["y1"][-1])))
    assert 2.5 < errs[0] / errs[1] < 6.0, errs
    with pytest.raises(StepTooLargeError, match="max_rel_change"):
        multibody.simulate(Y2, n_steps=3, dt=0.1, dt_mode="fixed", nu_s=NU[0], nu_r=NU[1], on_large_step="raise")


def test_hard_pebbles_abrade_but_never_change():
    y0 = np.array([[0.5, 0.7, 1.0], [1.0, 1.0, 0.2], [0.8, 0.9, 0.3]])
    ds = multibody.simulate(y0, n_steps=100, dt=2e-3, hard=[False, True, True], law="none", seed=0)
    for p in (1, 2):
        np.testing.assert_array_equal(ds["y3"].values[:, p], y0[p, 2])
        assert int(ds["n_updates"][p]) == 0
    assert float(ds["y3"][-1, 0]) < 1.0


def test_dataset_writes_to_netcdf(tmp_path):
    ds = multibody.simulate(_pop(4), n_steps=200, dt=5e-3, sigma=0.5, seed=0)
    path = tmp_path / "multibody.nc"
    ds.to_netcdf(path)
    import xarray as xr
    back = xr.load_dataset(path)
    np.testing.assert_array_equal(back["y1"].values, ds["y1"].values)
    assert back.attrs["seed"] == 0


# ------------------------------------------------------------------ invariants (hypothesis)
pebble = st.tuples(st.floats(0.1, 1.0), st.floats(0.1, 1.0), st.floats(0.5, 20.0)).map(
    lambda t: (min(t[0], t[1]), max(t[0], t[1]), t[2]))


@settings(max_examples=40)
@given(y0=st.lists(pebble, min_size=2, max_size=6), seed=st.integers(0, 2**32 - 1),
       draw=st.sampled_from(["uncorrelated", "correlated"]), r=st.floats(0.0, 1.0),
       sigma=st.one_of(st.none(), st.floats(0.05, 3.0)), rule=st.sampled_from(sorted(multibody.SIGMA_RULES)),
       friction=st.booleans(), scheme=st.sampled_from(["euler", "rk4"]),
       dt=st.floats(1e-3, 5e-2), mode=st.sampled_from(["relative", "fixed"]))
def test_invariants_of_the_process(y0, seed, draw, r, sigma, rule, friction, scheme, dt, mode):
    nu = NU if friction else (0.0, 0.0)
    ds = multibody.simulate(np.array(y0), n_steps=300, dt=dt, dt_mode=mode, nu_s=nu[0], nu_r=nu[1],
                         draw=draw, r=r if draw == "correlated" else 0.0, sigma=sigma, sigma_rule=rule,
                         scheme=scheme, seed=seed, record_every=3)
    y1, y2, y3 = (ds[v].values for v in ("y1", "y2", "y3"))
    alive = ds["alive"].values
    # in the process: finite, a sorted box; out of it: NaN
    assert np.array_equal(alive, np.isfinite(y3)) and np.array_equal(alive, np.isfinite(y1))
    a = alive
    assert np.all(y1[a] > 0) and np.all(y1[a] <= y2[a] + 1e-15) and np.all(y2[a] <= 1 + 1e-15)
    # sizes never grow; shape time never decreases; a pebble that left never returns
    with np.errstate(invalid="ignore"):
        assert not np.any(np.diff(y3, axis=0) > 0)
        assert not np.any(np.diff(ds["tau"].values, axis=0) < 0)
    assert not np.any(np.diff(alive.astype(int), axis=0) > 0)
    n = len(y0)
    assert np.all(ds["n_active"].values + ds["n_vanished"].values + ds["n_omitted"].values == n)
    assert np.all(np.isfinite([ds["final_y1"], ds["final_y3"]]))
    left = ds["left_reason"].values != multibody.IN_PROCESS
    assert np.array_equal(left, ds["left_step"].values >= 0)
    assert np.array_equal(left, ~alive[-1])
    if sigma is None:
        assert not np.any(ds["left_reason"].values == multibody.LEFT_OMITTED)
    assert ds.attrs["status"] in ("n_steps", "too_few_pebbles")
