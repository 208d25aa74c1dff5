"""Twin experiments on the embedded dask cluster (2 workers): parameters recovered within 3 sigma.

Observations come from one run of a twin scene (:mod:`twins`) with one seed;
the calibration runs other seeds (its members). The recovered value's
standard error ``sigma`` is the calibration's own: ``2 H^-1`` from the
chi-square misfit's curvature (the observed run's Monte Carlo noise enters
through the observation variances: sample sizes, standard errors) plus the
estimator's share of the members' Monte Carlo noise
(:mod:`beachsim.calibration.curvature`). With the estimator approximately
normal, ``|estimate - truth| <= 3 sigma`` fails with probability 0.27 % per
parameter when the calibration is right; a biased estimator or an
underestimated sigma makes it fail. Each fit must also be identifiable
(sigma <= a quarter of its range), so the tolerance is not vacuous.
"""
from __future__ import annotations

import time

import numpy as np
import pytest

import twins
from beachsim.calibration import calibrate
from beachsim.observations import Targets, size_profile_of

# slow: each twin experiment is a calibration of tens of beach runs on the 2-worker cluster
pytestmark = pytest.mark.slow


def _check(r, truth: dict):
    print("twin:", _report(r))  # the values, errors, runs and wall time the report quotes (pytest -s)
    for k, v in truth.items():
        assert r.identifiable[k], (k, r.values, r.std)
        assert abs(r.values[k] - v) <= 3 * r.std[k], (k, r.values[k], v, r.std[k])
    # every candidate ran its members at most once (the cache), and each distinct one ran them
    distinct = {tuple(round(h[k], 6) for k in truth) for h in r.history}
    assert r.n_runs % r.members == 0 and len(distinct) <= r.n_runs // r.members < len(r.history)


@pytest.mark.parametrize("obs_seed, fit_seed", [(101, 7), (202, 8)])
def test_transport_fit_from_a_size_profile(dask_client, obs_seed, fit_seed):
    obs = twins.observe(twins.transport_scene(), obs_seed, 80)
    t = Targets(profile=size_profile_of(obs), source="twin")
    r = calibrate(twins.transport_scene(), t, ["transport.restoring_rate=0.5:8"], members=2, seed=fit_seed,
                  client=dask_client)
    _check(r, {"transport.restoring_rate": twins.K_TRUE})


def test_transport_fit_from_a_pebble_sample(dask_client):
    obs = twins.observe(twins.transport_scene(), 303, 80)
    r = calibrate(twins.transport_scene(), obs, ["transport.restoring_rate=0.5:8"], members=2, seed=9,
                  client=dask_client)
    _check(r, {"transport.restoring_rate": twins.K_TRUE})


@pytest.mark.parametrize("obs_seed, fit_seed", [(101, 7), (404, 5)])
def test_friction_fit_from_a_pebble_sample(dask_client, obs_seed, fit_seed):
    sc = twins.friction_scene()
    obs = twins.observe(sc, obs_seed, 200, stations=None)
    sc["initial"]["count"] = 1000  # the model's pebbles: its share of the noise 200 / 2000 = 10 %
    r = calibrate(sc, obs, ["friction.nu_s=0.5:6", "friction.nu_r=0.5:5"], members=2, seed=fit_seed,
                  client=dask_client)
    _check(r, {"friction.nu_s": twins.NU_TRUE[0], "friction.nu_r": twins.NU_TRUE[1]})


def test_joint_transport_and_friction_fit(dask_client):
    sc = twins.joint_scene(2000)
    obs = twins.observe(sc, 101, 40)
    sc["initial"]["count"] = 4000
    r = calibrate(sc, obs, ["transport.restoring_rate=0.5:8", "friction.nu_s=0.5:6"], members=2, seed=7,
                  client=dask_client)
    _check(r, {"transport.restoring_rate": twins.K_TRUE, "friction.nu_s": twins.NU_TRUE[0]})
    assert np.all(np.isfinite(r.covariance))


@pytest.mark.parametrize("obs_seed, fit_seed", [(101, 7), (505, 6)])
def test_shape_drift_is_unidentifiable_from_a_size_profile(dask_client, obs_seed, fit_seed):
    """A size profile hardly feels shape_drift (its shift s (y2 - y1) / k <= 0.05 m against a 1 m spread),
    while restoring_rate, fitted with it, stays identified: the verdict goes both ways."""
    obs = twins.observe(twins.transport_scene(), obs_seed, 80)
    t = Targets(profile=size_profile_of(obs), source="twin")
    r = calibrate(twins.transport_scene(), t, ["transport.restoring_rate=0.5:8", "transport.shape_drift=0:0.5"],
                  members=2, seed=fit_seed, client=dask_client)
    print("twin:", _report(r))
    assert not r.identifiable["transport.shape_drift"]
    assert r.identifiable["transport.restoring_rate"]
    assert abs(r.values["transport.restoring_rate"] - twins.K_TRUE) <= 3 * r.std["transport.restoring_rate"]


def _report(r):
    return {k: (round(r.values[k], 4), round(r.std[k], 4)) for k in r.values}, r.n_runs, round(r.wall_time, 1)


def test_a_resumed_calibration_gives_the_same_result(dask_client, tmp_path):
    """``resume=``: a calibration that lost part of its members (an interruption) and is started again runs
    only the missing ones and ends with the uninterrupted result, bit for bit."""
    obs = twins.observe(twins.transport_scene(), 101, 80)
    t = Targets(profile=size_profile_of(obs), source="twin")
    args = (twins.transport_scene(), t, ["transport.restoring_rate=0.5:8"])
    kept = tmp_path / "kept"
    full = calibrate(*args, members=2, seed=7, client=dask_client, resume=kept)
    files = sorted(kept.glob("member-*.pkl"))
    assert len(files) == full.n_runs  # every member kept, once
    for f in files[::2]:
        f.unlink()
    t0 = time.monotonic()
    again = calibrate(*args, members=2, seed=7, client=dask_client, resume=kept)
    assert len(list(kept.glob("member-*.pkl"))) == full.n_runs
    assert again.values == full.values and again.std == full.std and again.misfit == full.misfit
    assert again.history == full.history and again.n_runs == full.n_runs
    print("resumed in", round(time.monotonic() - t0, 1), "s; uninterrupted", round(full.wall_time, 1), "s")
