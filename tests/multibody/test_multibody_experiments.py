"""The paper's multi-body experiments (section 5): verdicts over several seeds.

Every stochastic verdict is checked for each of 4 seeds, with the survivor
counts in the failure message. Convergence is the mean distance to the fixed
point (0.5, 0.8) of the pebbles at shape time tau = 0.3
(:func:`beachsim.multibody.measures.convergence_metric`); the deterministic self-dual flow
from the same start gets 0.0078 there, the start is 0.28 away. "Converges"
means below 0.05 and "does not converge" above 0.1; the spread of the
measure over 8 seeds is in ``docs/paper_reproduction.md``.
"""
from __future__ import annotations

import numpy as np
import pytest

from beachsim import multibody
from beachsim.multibody import experiments as mx

SEEDS = (0, 1, 2, 3)


def _summaries(sigma, **kw):
    out = []
    for seed in SEEDS:
        ds = mx.segregation_run(sigma, seed=seed, **kw)
        out.append(multibody.convergence_summary(ds))
    return out


def _report(summ):
    return [(round(s["metric"], 4), s["n_reached"], s["n_vanished_before"], s["n_omitted_before"]) for s in summ]


@pytest.fixture(scope="module")
def sweep_cases():
    return {"none": _summaries(None), "sigma=2": _summaries(2.0), "sigma=0.3": _summaries(0.3)}


@pytest.mark.slow  # many multi-body paths
def test_uncorrelated_draws_without_omission_do_not_converge(sweep_cases):
    summ = sweep_cases["none"]
    assert all(s["metric"] > 0.1 and s["n_reached"] >= 10 for s in summ), _report(summ)


def test_weak_segregation_sigma_2_does_not_converge(sweep_cases):
    summ = sweep_cases["sigma=2"]
    assert all(s["metric"] > 0.1 and s["n_reached"] >= 3 for s in summ), _report(summ)


def test_strong_segregation_converges(sweep_cases):
    summ = sweep_cases["sigma=0.3"]
    assert all(s["metric"] < 0.05 and s["n_reached"] >= 2 for s in summ), _report(summ)


def test_convergence_improves_with_segregation(sweep_cases):
    med = {k: np.median([s["metric"] for s in v]) for k, v in sweep_cases.items()}
    assert med["sigma=0.3"] < med["sigma=2"] < med["none"], med


@pytest.mark.slow  # many multi-body paths
def test_full_correlation_converges_like_the_deterministic_flow():
    """r = 1: every pebble meets copies of itself, so the population follows the self-dual flow."""
    summ = _summaries(None, draw="correlated", r=1.0, n=16)
    det = mx.deterministic_distance()
    assert all(s["n_reached"] == 16 and abs(s["metric"] - det) < 0.3 * det + 0.002 for s in summ), (_report(summ), det)


# ------------------------------------------------------------------ Fig. 7
@pytest.mark.parametrize("rel_size", [1e-3, -1e-3, 1e-4])
def test_two_almost_identical_pebbles_split(rel_size):
    """N = 2 (deterministic): they share the self-dual path, then repel each other."""
    ds = mx.splitting_2body(rel_size=rel_size)
    sep = mx.split_separation(ds)
    t = ds["time"].values
    early = t < 0.25 * t[-1]
    assert np.nanmax(sep[early]) < 0.01, np.nanmax(sep[early])
    assert np.nanmax(sep) > 0.1, np.nanmax(sep)
    small, large = (0, 1) if rel_size > 0 else (1, 0)
    # the smaller pebble is abraded by a larger one: it rounds off and vanishes first
    assert ds["left_reason"].values[small] == multibody.LEFT_VANISHED
    assert ds["final_y1"].values[small] > ds["final_y1"].values[large] + 0.1


# ------------------------------------------------------------------ Fig. 6a
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_four_body_u_turn_with_zig_zag_only_where_the_abraders_disagree(seed):
    ds = mx.uturn_4body(seed=seed)
    y1 = ds["y1"].values[:, 0]
    ok = np.isfinite(y1)
    k = int(np.argmin(y1[ok]))
    det = mx.mean_abrader_steady_state()
    # U-turn: away from the sphere, then back to it (Type II), as the mean-field flow
    assert 0 < k < ok.sum() - 1 and y1[ok][k] < 0.8 and ds["final_y1"].values[0] > 0.99
    assert abs(y1[ok][k] - float(det["y1"].min())) < 0.006
    # each Euler update moves y1 with the sign of the exact dy1/dt under its abrader:
    # y3 < every abrader's lambda_1 -> rounds, y3 > every lambda_1 -> flattens
    u = mx.soft_updates(ds)
    lo, hi = mx.loitering_band(u["y1"], u["y2"])
    assert np.all(u["dy1"][u["y3"] < lo] > 0) and np.all(u["dy1"][u["y3"] > hi] < 0)
    band = (u["y3"] >= lo) & (u["y3"] <= hi)
    flips = np.flatnonzero(np.sign(u["dy1"][1:]) != np.sign(u["dy1"][:-1]))
    assert len(flips) >= 10  # fuzzy zig-zag near the turn
    assert np.all(band[flips] | band[flips + 1])


@pytest.mark.slow  # paths at shrinking steps
def test_four_body_path_converges_to_the_mean_abrader_flow_as_dt_shrinks():
    det_min = float(mx.mean_abrader_steady_state()["y1"].min())
    dev = {dt: np.mean([abs(np.nanmin(mx.uturn_4body(seed=s, dt=dt)["y1"].values[:, 0]) - det_min)
                        for s in SEEDS]) for dt in (2e-3, 2.5e-4)}
    assert dev[2.5e-4] < 0.5 * dev[2e-3], dev


# ------------------------------------------------------------------ Fig. 6b
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_nine_body_collisional_run_mostly_goes_to_the_sphere_along_the_self_dual_paths(seed):
    ds = mx.nine_body_self_dual(seed=seed, record_every=20)
    assert mx.reached_sphere(ds).sum() >= 7
    refs = mx.self_dual_paths(mx.nine_body_population(9, seed=seed))
    dev = [mx.path_deviation(ds, p, refs[p]) for p in range(9)]
    assert max(dev) < 0.06, np.round(dev, 3)
