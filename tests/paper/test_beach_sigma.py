"""The beach model against the multi-body process: the one-cell limit and the sigma limit (section 5)."""
import numpy as np
import pytest

from beachsim import multibody
from beachsim.box.flows import critical_friction
from beachsim.multibody.experiments import SEGREGATION_CENTER, TARGET, deterministic_distance
from beachsim.beach import Beach
from beachsim.paper.beach_sigma import convergence, sigma_scene

# slow: statistical checks of the sigma limit on sorting beaches of thousands of pebbles
pytestmark = pytest.mark.slow


# ---------------------------------------------------------------- one cell = uncorrelated multi-body process
def _one_cell(seed, n, steps, dt):
    cfg = {"seed": seed, "processes": ["abrasion", "friction"], "domain": {"length": 1.0, "n_cells": 1},
           "initial": {"count": n, "length_distribution": "lognormal", "length": 40.0, "log_sd": 0.3,
                       "shape_distribution": "normal", "y1": 0.5, "y2": 0.75, "shape_sd": 0.08},
           "pebbles": {"sand_threshold": 1e-3}, "abrasion": {"max_rel_change": 0.1},
           "friction": {"fixed_point": list(TARGET)},
           "time": {"dt": dt, "t_end": steps * dt, "output_every": steps},
           "output": {"snapshot_times": [0.0, steps * dt]}}
    ds = Beach(cfg).run()
    n0 = int(ds["snapshot_count"][0])
    u = np.stack([ds["pebble_u1"].values, ds["pebble_u2"].values, ds["pebble_u3"].values], axis=1)
    return u[:n0], u[n0:]


def _population_statistics(y1, y2, y3):
    """Survivors, mean size, mean and spread of the ratios."""
    return np.array([y3.size, y3.mean(), y1.mean(), y2.mean(), y1.std(), y2.std()])


def _markov_at(y0, seed, times, dt):
    n = y0.shape[0]
    nu_s, nu_r = critical_friction(*TARGET, "friction10")
    # N/2 draws advance every pebble once on average: the process's own clock (mean abrasion time per
    # pebble in the process) is the beach's time; records every N/2 draws (~dt), then the record nearest t
    m = multibody.simulate(y0, n_steps=int(1.25 * max(times) * n / 2 / dt), dt=dt, dt_mode="fixed", nu_s=nu_s,
                        nu_r=nu_r, law="friction10", seed=seed, record_every=max(1, n // 2), sand_size=1e-3,
                        max_rel_change=0.1)
    out = []
    for t in times:
        k = int(np.argmin(np.abs(m["time"].values - t)))
        assert abs(m["time"].values[k] - t) < 0.01 * t
        rec = m.isel(time=k)
        ok = np.isfinite(rec["y3"].values)
        out.append(_population_statistics(rec["y1"].values[ok], rec["y2"].values[ok], rec["y3"].values[ok]))
    return out


def test_one_cell_abrasion_equals_uncorrelated_multibody_process():
    """Abrasion only, one cell: the beach's random matching and the process's uncorrelated pair draws give the
    same population (survivors, mean size, mean and spread of y1, y2) at equal time, from the same start.

    The yardstick is the spread between independent runs of the process itself (4 replicates per seed); the
    same comparison against the process run 10 % longer fails, so the test can tell a wrong time rescaling.
    """
    n, steps, dt = 1200, 400, 0.0025
    t_end = steps * dt
    diffs, noise, wrong = [], [], []
    for seed in (1, 2, 3):
        u0, u1 = _one_cell(seed, n, steps, dt)
        y0 = np.stack([u0[:, 0] / u0[:, 2], u0[:, 1] / u0[:, 2], u0[:, 2]], axis=1)
        beach = _population_statistics(u1[:, 0] / u1[:, 2], u1[:, 1] / u1[:, 2], u1[:, 2])
        ref, late = _markov_at(y0, 100 + seed, (t_end, 1.1 * t_end), dt)
        diffs.append(beach - ref)
        wrong.append(beach - late)
        for rep in range(4):
            noise.append(_markov_at(y0, 200 + 10 * seed + rep, (t_end,), dt)[0] - ref)
    scale = np.sqrt(np.mean(np.square(noise), axis=0))
    assert np.all(np.abs(diffs) < 4 * scale), (np.array(diffs) / scale)
    assert np.all(np.abs(np.array(wrong)[:, 0]) > 4 * scale[0])  # survivors tell 10 % too much time


# ---------------------------------------------------------------- the sigma limit
TAU = multibody.TAU_EVAL


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_sorting_beach_keeps_the_attractor_mixed_beach_loses_it(seed):
    """The multi-body process's convergence measure (each pebble at shape time TAU) on both beaches.

    Sizes spread over a factor e^2 (the paper's sigma = 2). Sorting beach (segregation number 1e5, a size's
    positional spread 0.3 cell, relaxation time 1/k = 0.02), as small sigma: nearly every pebble reaches
    TAU, at a mean distance to (0.5, 0.8) within 1.5x of the deterministic self-dual flow from the same start.
    Mixed beach (no transport), as sigma = 2: fewer than 5 % of the pebbles reach TAU (the rest are ground
    away first) and those reaching TAU / 3 are more than 2x further from the attractor than the flow.
    """
    det = deterministic_distance(SEGREGATION_CENTER, TAU, target=TARGET)
    det3 = deterministic_distance(SEGREGATION_CENTER, TAU / 3, target=TARGET)
    cfg = sigma_scene(True, seed)
    assert Beach(cfg).config["transport"]["diffusivity"] == pytest.approx(50.0 * 10.0 ** 2 / 1e5)
    (s,) = convergence(cfg, (TAU,))
    assert s["n_reached"] >= 0.9 * s["n_pebbles"], s
    assert s["metric"] < 1.5 * det, (s, det)
    m3, m = convergence(sigma_scene(False, seed), (TAU / 3, TAU))
    assert m["n_reached"] < 0.05 * m["n_pebbles"], m
    assert m3["metric"] > 2 * det3, (m3, det3)


def test_stronger_sorting_converges_better():
    """Convergence measure at TAU falls monotonically with the segregation number (two seeds each)."""
    metric = [np.mean([convergence(sigma_scene(True, seed, n=1000, segregation_number=pe), (TAU,))[0]["metric"]
                       for seed in (4, 5)]) for pe in (1e3, 1e4, 1e5)]
    assert metric[0] > 2 * metric[1] and metric[1] > 1.5 * metric[2] > 0, metric


def test_shape_grading_enhances_the_attractor():
    """Bluck's shape zones on a moderately sorting beach: discs drifting up-beach bring the pebbles closer
    to the attractor at TAU (the paper's closing claim), on each of three seeds."""
    for seed in (1, 2, 3):
        plain, graded = (convergence(sigma_scene(True, seed, n=1000, segregation_number=1e3, shape_drift=sd),
                                     (TAU,))[0]["metric"] for sd in (0.0, 200.0))
        assert graded < 0.97 * plain, (seed, plain, graded)
