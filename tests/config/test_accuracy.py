"""Accuracy levels (beachsim.config.accuracy): resolution rules, the settings they produce, the mean-field
reference of the multi-body process, and that the levels order error and cost as documented.

The mean-field limit is checked against an independent computation (N = 2: the two-body flow of
``beachsim.box.flows``; N > 2: the mean over partners of the core's rates). The level ordering is a
stochastic verdict, made over 24 seeds with the standard error in the margin.
"""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from beachsim.config import accuracy
from beachsim.multibody import mean_field
from beachsim.beach.schema import beach_time_step

from beachsim.box import flows

from beachsim import multibody
from beachsim.config.accuracy import LEVEL_NAMES, LEVELS, TARGETS, resolve
from beachsim.scenes import apply_to_scene
from beachsim.multibody.experiments import initial_population
from beachsim.box.unified import box_coefficients, unified_rates_any

NU = flows.critical_friction(0.5, 0.8, "friction10")


# ------------------------------------------------------------------ resolution rules
@pytest.mark.parametrize("target", sorted(TARGETS))
@pytest.mark.parametrize("level", LEVEL_NAMES)
def test_every_level_gives_every_key_of_every_target(level, target):
    s = resolve(level, target)
    assert set(s) == set(TARGETS[target]) | {"accuracy", "overridden"}
    assert s["accuracy"] == level and s["overridden"] == []
    assert all(v is not None for v in s.values())


def test_default_level_is_balanced():
    assert resolve(None) == resolve("balanced") and accuracy.DEFAULT_LEVEL == "balanced"


@given(level=st.sampled_from(LEVEL_NAMES), dt=st.one_of(st.none(), st.floats(1e-9, 1.0)),
       scheme=st.one_of(st.none(), st.sampled_from(["euler", "rk4"])),
       mr=st.one_of(st.none(), st.floats(1e-3, 0.9)))
def test_explicit_settings_win_and_none_means_not_given(level, dt, scheme, mr):
    s = resolve(level, "multibody", dt=dt, scheme=scheme, max_rel_change=mr)
    lv = LEVELS[level]
    assert s["dt"] == (lv.multibody_dt if dt is None else dt)
    assert s["scheme"] == (lv.multibody_scheme if scheme is None else scheme)
    assert s["max_rel_change"] == (lv.multibody_max_rel if mr is None else mr)
    assert s["overridden"] == sorted(k for k, v in (("dt", dt), ("scheme", scheme), ("max_rel_change", mr))
                                     if v is not None)


@pytest.mark.parametrize("args, kw, match", [
    (("precise",), {}, r"accuracy is not an allowed choice; got 'precise'; allowed: one of 'fast', 'balanced', "
                       r"'reference'"),
    (("fast", "pde"), {}, "target is not an allowed choice"),
    (("fast", "multibody"), {"splitting": "lie"}, r"'splitting' is not a setting .* allowed keys"),
    (("fast", "multibody"), {"dt": -1.0}, r"dt: is below the allowed range; got -1.0; allowed: \(0, inf\)"),
    (("fast", "multibody"), {"dt": float("nan")}, r"dt: must be finite; got nan"),
    (("fast", "beach"), {"time.dt": "0.1"}, "time.dt: must be a number; got '0.1'"),
    (("fast", "multibody"), {"dt": True}, "dt: must be a number"),
    (("fast", "multibody"), {"scheme": "rk45"}, r"scheme: is not an allowed choice \(did you mean 'rk4'\?\)"),
    (("fast", "multibody"), {"max_rel_change": 1.0}, r"max_rel_change: is above the allowed range; got 1.0; "
                                                   r"allowed: \(0, 1\)"),
    (("fast", "beach"), {"time.splitting": "yoshida"}, "time.splitting: is not an allowed choice"),
    (("fast", "flows"), {"rtol": 0.1}, r"rtol: is above the allowed range; got 0.1; allowed: \(0, 0.001\]"),
    (("fast", "flows"), {"method": "Euler"}, "method: is not an allowed choice"),
])
def test_bad_level_key_or_value_is_a_value_error_naming_it(args, kw, match):
    with pytest.raises(ValueError, match=match):
        resolve(*args, **kw)


def test_scene_without_accuracy_is_unchanged():
    scene = {"time": {"dt": 0.3}, "initial": {"count": 10}}
    out = apply_to_scene(scene)
    assert out == scene and out is not scene


@pytest.mark.parametrize("level", LEVEL_NAMES)
def test_beach_scene_gets_the_level_and_keeps_what_it_sets(level):
    scene = {"accuracy": level, "time": {"dt": 0.004, "t_end": 1.0}, "abrasion": {"rate": 2.0}}
    out = apply_to_scene(scene)
    lv = LEVELS[level]
    assert out["time"] == {"dt": 0.004, "t_end": 1.0, "splitting": lv.beach_splitting}
    assert out["abrasion"] == {"rate": 2.0, "scheme": lv.beach_scheme, "max_rel_change": lv.beach_max_rel}
    assert out["accuracy"] == level
    assert scene == {"accuracy": level, "time": {"dt": 0.004, "t_end": 1.0}, "abrasion": {"rate": 2.0}}


@pytest.mark.parametrize("kind, keys", [("self_dual", {"experiment": {"method", "rtol"}}),
                                        ("steady_state", {"experiment": {"method", "rtol"}}),
                                        ("sigma_sweep", {"sweep": {"dt"}})])
def test_experiment_scene_gets_only_the_keys_of_its_kind(kind, keys):
    out = apply_to_scene({"accuracy": "fast", "experiment": {"kind": kind}})
    for sec, ks in keys.items():
        assert set(out[sec]) - {"kind"} == ks
    assert set(out) == {"accuracy", "experiment"} | set(keys)
    with pytest.raises(ValueError, match="experiment.kind"):
        apply_to_scene({"accuracy": "fast", "experiment": {"kind": "pde"}})


def test_level_settings_are_accepted_by_the_beach_schema():
    from beachsim.beach import ConfigError, validate_config

    for level in LEVEL_NAMES:
        cfg = validate_config({"accuracy": level})  # the schema applies the level (apply_to_scene)
        for dotted in TARGETS["beach"]:
            sec, key = dotted.split(".")
            assert cfg[sec][key] == resolve(level, "beach")[dotted]
        # explicit keys win over the level
        cfg = validate_config({"accuracy": level, "time": {"dt": 0.004}, "abrasion": {"scheme": "euler"}})
        assert cfg["time"]["dt"] == 0.004 and cfg["abrasion"]["scheme"] == "euler"
    with pytest.raises(ConfigError, match="accuracy"):
        validate_config({"accuracy": "precise"})


def test_level_settings_are_accepted_by_the_experiment_scenes():
    from beachsim import scenes

    for name, kind in (("paper_friction_attractor", "self_dual"), ("paper_sigma_sweep", "sigma_sweep")):
        for level in LEVEL_NAMES:
            s = resolve(level, "flow_scene" if kind == "self_dual" else "sigma_sweep")
            ovs = [f"{k}={v}" if not isinstance(v, str) else f'{k}="{v}"' for k, v in s.items()
                   if k not in ("accuracy", "overridden")]
            scene = scenes.load_scene(name, overrides=ovs)
            for k in TARGETS["flow_scene" if kind == "self_dual" else "sigma_sweep"]:
                sec, key = k.split(".")
                assert scene.config[sec][key] == s[k]


def test_level_settings_run_the_multi_body_process():
    y0 = initial_population(4, seed=0)
    for level in LEVEL_NAMES:
        s = resolve(level, "multibody")
        ds = multibody.simulate(y0, n_steps=50, scheme=s["scheme"], dt=s["dt"], max_rel_change=s["max_rel_change"],
                             nu_s=NU[0], nu_r=NU[1], seed=0)
        assert ds.attrs["dt"] == s["dt"] and ds.attrs["scheme"] == s["scheme"]


def test_levels_are_ordered_finer_to_coarser():
    f, b, r = (LEVELS[n] for n in LEVEL_NAMES)
    assert f.multibody_dt > b.multibody_dt > r.multibody_dt
    assert f.beach_dt >= b.beach_dt > r.beach_dt
    assert f.flow_rtol > b.flow_rtol > r.flow_rtol
    assert f.multibody_max_rel >= b.multibody_max_rel >= r.multibody_max_rel


# ------------------------------------------------------------------ the mean-field reference
def test_mean_field_of_two_pebbles_is_the_two_body_flow():
    y, z = (0.4, 0.7, 10.0), (0.5, 0.9, 8.0)
    ref = flows.two_body(y, z, nu_s=NU[0], nu_r=NU[1], t_end=1.0, rtol=1e-12, atol=1e-14)
    ts = ref["time"].values[1:-1]
    mf = mean_field.mean_field_limit([y, z], np.append(ts, 1.0), nu_s=NU[0], nu_r=NU[1], rtol=1e-12)
    assert np.isnan(mf["u"][-1]).all()  # after the stop
    # two solvers at rtol 1e-12: agreement to 1e-9 while the sizes are large; near extinction the
    # rates grow like c / u^2 and the relative difference grows (measured 7e-5 at u3 = 0.0013 mm, just
    # above the sand size 1e-3 mm)
    early = ts < 0.8 * float(ref["time"][-1])
    for k, p in enumerate(("u", "v")):
        got = mf["u"][:-1, k, :]
        want = np.column_stack([ref[f"{p}{i}"].values[1:-1] for i in (1, 2, 3)])
        np.testing.assert_allclose(got[early], want[early], rtol=1e-9)
        np.testing.assert_allclose(got, want, rtol=3e-4)
    # the smaller vanishes where the two-body flow says; then fewer than two are left and the limit stops
    assert ref.attrs["status"] == "vanished"
    assert np.nanmin(mf["vanish_time"]) == pytest.approx(float(ref["time"][-1]), rel=1e-9)
    assert mf["t_stop"] == pytest.approx(float(ref["time"][-1]), rel=1e-9)


def test_mean_field_rates_are_the_mean_over_partners_of_the_core_rates():
    rng = np.random.default_rng(0)
    y = initial_population(7, shape_spread=0.1, log_size_spread=0.5, seed=1)
    u = np.column_stack([y[:, 0] * y[:, 2], y[:, 1] * y[:, 2], y[:, 2]])
    u = u[:, rng.permutation(3)]  # any axis order
    out = np.empty_like(u)
    for law, nu in ((0, (0.0, 0.0)), (1, NU), (2, (1.0, 3.0))):
        mean_field.mean_field_rates(u, nu[0], nu[1], law, out)
        for i in range(len(u)):
            parts = [unified_rates_any(*u[i], *box_coefficients(*u[j]), nu[0], nu[1], law)
                     for j in range(len(u)) if j != i]
            np.testing.assert_allclose(out[i], np.mean(parts, axis=0), rtol=1e-12)


def test_mean_field_vanishing_and_bookkeeping():
    y0 = initial_population(6, shape_spread=0.05, log_size_spread=0.3, seed=2)
    ts = np.linspace(0.0, 3.0, 61)
    mf = mean_field.mean_field_limit(y0, ts, nu_s=NU[0], nu_r=NU[1])
    u, alive = mf["u"], mf["alive"]
    assert alive[0].all() and np.isfinite(u[alive]).all() and np.isnan(u[~alive]).all()
    a = u[alive]
    assert (a[:, 0] > 0).all() and (a[:, 0] <= a[:, 1]).all() and (a[:, 1] <= a[:, 2]).all()
    with np.errstate(invalid="ignore"):
        assert not np.any(np.diff(u, axis=0) > 0)  # sizes never grow
    van = np.isfinite(mf["vanish_time"])
    assert van.sum() == 5 and np.isfinite(mf["t_stop"])  # all but one vanish, then the limit stops
    for p in np.flatnonzero(van):  # a pebble is alive exactly before its vanishing time
        np.testing.assert_array_equal(alive[:, p], ts < mf["vanish_time"][p])


@pytest.mark.parametrize("kw, match", [
    (dict(y0=[[0.3, 0.6, 1.0]]), "N >= 2"),
    (dict(y0=[[0.7, 0.6, 1.0], [0.3, 0.6, 1.0]]), "y1"),
    (dict(times=[0.2, 0.1]), "increasing"),
    (dict(times=[-1.0]), "times"),
    (dict(nu_s=-1.0), "nu_s"),
    (dict(law="coulomb"), "law"),
    (dict(sand_size=5.0), "already sand"),
])
def test_mean_field_bad_input(kw, match):
    args = dict(y0=[[0.3, 0.6, 10.0], [0.4, 0.7, 9.0]], times=[0.1])
    args.update(kw)
    with pytest.raises(ValueError, match=match):
        mean_field.mean_field_limit(args.pop("y0"), args.pop("times"), **args)


def test_population_statistics():
    u = np.array([[1.0, 2.0, 4.0], [np.nan, np.nan, np.nan], [3.0, 2.0, 6.0]])  # second row: left
    s = mean_field.population_statistics(u)
    assert s == {"mean_y1": pytest.approx((0.25 + 2 / 6) / 2), "mean_y2": pytest.approx((0.5 + 0.5) / 2),
                 "mean_length": pytest.approx(10.0), "count": 2}
    assert mean_field.population_statistics(np.full((2, 3), np.nan))["count"] == 0


# ------------------------------------------------------------------ levels: error and cost
@pytest.mark.slow  # every accuracy level, timed
def test_multi_body_levels_order_the_weak_error_and_the_cost():
    """Each finer level cuts the weak error of mean y1 (against the mean-field limit) and costs more.

    N = 32 pebbles of the Fig. 8 start with friction at the critical
    coefficients, compared at population time 0.3 (nobody has vanished in the
    limit yet); 24 seeds. Measured (benchmark): weak error ~7e-3, 7e-4, 7e-5 for
    relative dt 1e-3, 1e-4, 1e-5, so each level should gain a factor > 3
    beyond two standard errors.
    """
    y0 = initial_population(32, seed=0)
    stats = {}
    for level in LEVEL_NAMES:
        s = resolve(level, "multibody")
        d, cost = [], []
        for seed in range(24):
            # fixed population time: relative steps shrink with the pebbles, so run in two legs
            y, t, updates = y0, 0.0, 0
            for leg, frac in enumerate((0.9, 1.0)):
                g = float(np.exp(np.mean(np.log(y[:, 2]))))
                n_steps = max(1, int(round(frac * (0.3 - t) * len(y) / (2 * s["dt"] * g))))
                ds = multibody.simulate(y, n_steps=n_steps, dt=s["dt"], scheme=s["scheme"],
                                     max_rel_change=s["max_rel_change"], nu_s=NU[0], nu_r=NU[1],
                                     seed=np.random.SeedSequence([seed, leg]), record_every=n_steps)
                assert int(ds["n_active"][-1]) == len(y0)
                y = np.column_stack([ds["final_y1"].values, ds["final_y2"].values, ds["final_y3"].values])
                t += float(ds["time"][-1])
                updates += n_steps
            lim = mean_field.mean_field_limit(y0, [t], nu_s=NU[0], nu_r=NU[1])
            d.append(np.mean(y[:, 0]) - mean_field.population_statistics(lim["u"][0])["mean_y1"])
            cost.append(updates)
        stats[level] = (abs(np.mean(d)), np.std(d, ddof=1) / np.sqrt(len(d)), np.mean(cost))
    (ef, sf, cf), (eb, sb, cb), (er, sr, cr) = (stats[n] for n in LEVEL_NAMES)
    assert ef - 2 * sf > 3 * (eb + 2 * sb)
    assert eb - 2 * sb > 3 * (er + 2 * sr)
    assert cf < cb < cr


def test_beach_time_step_is_capped_by_the_operators_own_steps():
    lv = LEVELS["fast"]
    assert beach_time_step("fast", {}) == lv.beach_dt  # default scene: k = 5, rate = 1
    assert beach_time_step("fast", {"transport": {"restoring_rate": 50.0}}) == pytest.approx(
        lv.beach_kdt / 50.0)
    assert beach_time_step("fast", {"abrasion": {"rate": 4.0}}) == pytest.approx(lv.beach_dt / 4.0)
    # never enlarged; only the processes the scene runs count
    assert beach_time_step("fast", {"abrasion": {"rate": 0.25}}) == lv.beach_dt
    assert beach_time_step("fast", {"processes": ["abrasion"], "transport": {"restoring_rate": 50.0}}) \
        == lv.beach_dt
    assert beach_time_step("fast", {"transport": {"law": "uniform_drift", "restoring_rate": 50.0}}) \
        == lv.beach_dt
    out = apply_to_scene({"accuracy": "fast", "transport": {"restoring_rate": 50.0}})
    assert out["time"]["dt"] == pytest.approx(lv.beach_kdt / 50.0)
    from beachsim.beach import validate_config

    for level in LEVEL_NAMES:  # every level keeps the model's transport stability rule k dt < 1
        cfg = validate_config({"accuracy": level, "transport": {"restoring_rate": 400.0}})
        assert cfg["time"]["dt"] * 400.0 < 1.0


@pytest.mark.slow  # 4 seeds at every accuracy level, timed
def test_beach_levels_order_the_weak_error_and_the_cost():
    """The combined scene at 1/20 of its pebbles to t = 2, 4 seeds, against Strang + RK4 at dt 0.00125.

    Measured: fast (dt 0.02, Lie, Euler) is off in mean y2 by 6.6e-4 (12 standard errors); balanced
    and reference are within the noise (|error| + 2 SE = 1.6e-4 and 2.6e-4, the standard errors
    differing by the seeds' luck), so each is required to beat fast by a factor 2 beyond 2 SE. Each
    seed shares the initial population with its reference, so the initial sampling noise cancels.
    """
    from beachsim.scenes.measure import beach_final_pebbles as beach_sample
    from beachsim.scenes.measure import paired_weak_errors as beach_weak_errors
    from beachsim.scenes.measure import shipped_beach_scene as beach_scene

    ref = {"time.dt": 0.00125, "time.splitting": "strang", "abrasion.scheme": "rk4", "abrasion.max_rel_change": 0.02}
    refs = [beach_sample(beach_scene("combined", scale=0.05, seed=s, settings=ref, t_end=2.0))[0] for s in range(4)]
    err, cost = {}, {}
    for level in LEVEL_NAMES:  # compile each level's kernels first: the cost compared is the run's, not numba's
        st_ = {k: v for k, v in resolve(level, "beach").items() if "." in k}
        beach_sample(beach_scene("combined", scale=0.005, seed=0, settings=st_, t_end=0.1))
    for level in LEVEL_NAMES:
        st_ = {k: v for k, v in resolve(level, "beach").items() if "." in k}
        runs = [beach_sample(beach_scene("combined", scale=0.05, seed=s, settings=st_, t_end=2.0)) for s in range(4)]
        err[level] = beach_weak_errors([r[0] for r in runs], refs)["mean_y2"]
        cost[level] = sum(r[1] for r in runs)
    (ef, sf), (eb, sb), (er, sr) = (err[n] for n in LEVEL_NAMES)
    assert abs(ef) > 5 * sf
    assert abs(eb) + 2 * sb < abs(ef) / 2 and abs(er) + 2 * sr < abs(ef) / 2
    assert cost["fast"] < cost["balanced"] < cost["reference"]


def test_mean_field_convergence_metric_of_identical_pebbles_is_the_self_dual_value():
    """Identical pebbles abrade each other as the self-dual flow; its shape time by a fine trapezoid."""
    from beachsim.box.metrics import shape_distance

    y0 = np.array([[0.3, 0.6, 10.0], [0.3, 0.6, 10.0], [0.3, 0.6, 10.0]])
    got = mean_field.mean_field_convergence_metric(y0, nu_s=NU[0], nu_r=NU[1])
    ds = flows.self_dual(tuple(y0[0]), nu_s=NU[0], nu_r=NU[1], rtol=1e-12, atol=1e-14,
                         t_eval=np.linspace(0.0, 2.5, 50001))
    t, y3 = ds["time"].values, ds["y3"].values
    tau = np.concatenate([[0.0], np.cumsum(0.5 * (1 / y3[1:] + 1 / y3[:-1]) * np.diff(t))])
    want = shape_distance([np.interp(0.3, tau, ds["y1"].values)], [np.interp(0.3, tau, ds["y2"].values)])
    assert got["n_reached"] == 3
    assert got["metric"] == pytest.approx(want, rel=1e-4)


def test_the_old_target_name_is_read_with_a_warning():
    with pytest.warns(DeprecationWarning, match="'markov' is now 'multibody'"):
        old = resolve("fast", "markov")
    assert old == resolve("fast", "multibody")
