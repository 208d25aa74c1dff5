"""Shape-selective transport (``transport.shape_selection = "rollability"``): the law, its stationary
profile, the term vanishing when off, and the Zingg ordering of the shipped ``shape_grading`` scene."""
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import stats

from beachsim.beach import Beach, ConfigError
from beachsim.beach.engine.diagnostics import ZINGG_CLASSES, zingg_class
from beachsim.beach.processes.transport import (ROLLABILITY_NULL_POINT, drift_velocity, law_parameters,
                                                stationary_cell_probabilities)
from beachsim.scenes.load import load_scene

L = 10.0
N_CELLS = 20
# null_point as in tests/beach/test_transport.py: an Ornstein-Uhlenbeck process of rate k = 1, t_end = 8
# forgets the uniform start to e^-8; Euler-Maruyama bias O(k dt) = 1e-2 is below the counting noise
T_NULL = {"law": "null_point", "diffusivity": 0.25, "restoring_rate": 1.0, "fine_length": 4.0,
          "coarse_length": 128.0}


def _section(**kw):
    return Beach({"transport": {**T_NULL, **kw}}).config["transport"]


@settings(max_examples=200, deadline=None)
@given(x=st.floats(0.0, L), u3=st.floats(2.0, 100.0), a=st.floats(0.05, 1.0), b=st.floats(0.05, 1.0))
def test_shape_term_vanishes_when_switched_off(x, u3, a, b):
    """Without shape selection (and shape_drift = 0) the drift depends on the length only: any two shapes
    of the same length have exactly the same velocity; with it, a round cross-section (S/I = 1) gives the
    size law and a flatter one of the same length drifts further up-beach."""
    y1, y2 = min(a, b), max(a, b)
    off = law_parameters(_section(), L)
    assert off[0] == 0
    v_box = drift_velocity(off[0], off[1], x, y1 * u3, y2 * u3, u3)
    v_sphere = drift_velocity(off[0], off[1], x, u3, u3, u3)
    assert v_box == v_sphere
    code, p = law_parameters(_section(shape_selection="rollability"), L)
    assert code == ROLLABILITY_NULL_POINT
    v_round = drift_velocity(code, p, x, y2 * u3, y2 * u3, u3)  # S/I = 1: a rod or a sphere
    assert v_round == pytest.approx(drift_velocity(off[0], off[1], x, y2 * u3, y2 * u3, u3), rel=1e-12, abs=1e-12)
    v_flat = drift_velocity(code, p, x, y1 * u3, y2 * u3, u3)
    # x_r - x_eq = (1 - S/I) (L - x_eq): up-beach exactly when the null point is below the crest
    x_eq = L * np.log(2 * u3 / 4.0) / np.log(128.0 / 4.0)
    assert v_flat - v_round == pytest.approx(1.0 * (1 - y1 / y2) * (L - x_eq), rel=1e-9, abs=1e-9)


def test_rollability_needs_the_null_point_law():
    with pytest.raises(ConfigError, match="transport.shape_selection.*null_point"):
        Beach({"transport": {"law": "uniform_drift", "shape_selection": "rollability"}})


def test_rollability_stationary_profile_matches_analytic():
    """Counts per cell against the Gaussian of each pebble's shape-dependent null point (chi-square, 3 seeds),
    with the power check of tests/beach/test_transport.py: the size-only profile is rejected."""
    pvals, wrong = [], []
    for seed in (21, 22, 23):
        cfg = {"seed": seed, "processes": ["transport"], "domain": {"length": L, "n_cells": N_CELLS},
               "initial": {"count": 10_000, "length_distribution": "loguniform", "min_length": 8.0,
                           "max_length": 64.0, "shape_distribution": "triangle"},
               "transport": {**T_NULL, "shape_selection": "rollability"},
               "time": {"dt": 0.01, "t_end": 8.0, "output_every": 10**6, "splitting": "lie"}}
        b = Beach(cfg)
        ds = b.run()
        p = b.pebbles()
        edges = np.append(ds["x_bounds"].values[:, 0], L)
        obs = ds["count"].isel(time=-1).values
        for t, out in ((b.config["transport"], pvals), (dict(b.config["transport"], shape_selection="none"), wrong)):
            exp = stationary_cell_probabilities(t, L, edges, p["u1"], p["u2"], p["u3"]).sum(axis=0)
            out.append(stats.chi2.sf(float(((obs - exp) ** 2 / exp).sum()), obs.size - 1))
    assert min(pvals) > 1e-3, pvals
    assert max(wrong) < 1e-3, wrong


def zingg_class_of(u1, u2, u3):
    """Zingg class index (the order of ZINGG_CLASSES) of each pebble, by the output's own rule."""
    return np.array([zingg_class(a, b, c) for a, b, c in zip(u1, u2, u3)])


def size_matched_positions(p, n_bins=10):
    """Mean cross-shore offset (m) of each Zingg class from the mean position of pebbles of its size
    (deciles of ln length), and its standard error: the ordering "at the same size"."""
    z = zingg_class_of(p["u1"], p["u2"], p["u3"])
    lnl = np.log(2 * p["u3"])
    edges = np.quantile(lnl, np.linspace(0, 1, n_bins + 1))
    b = np.clip(np.searchsorted(edges, lnl) - 1, 0, n_bins - 1)
    r = p["x"] - np.array([p["x"][b == k].mean() for k in range(n_bins)])[b]
    return {n: (r[z == k].mean(), r[z == k].std() / np.sqrt((z == k).sum())) for k, n in enumerate(ZINGG_CLASSES)}


@pytest.mark.slow  # a long graded beach
def test_shape_grading_orders_the_zingg_classes():
    """The shipped scene on three seeds: at the same size, spheres (equant) and rods lie seaward of discs and
    blades (Bluck 1967), each gap more than 5 standard errors; the scene has no shape constant of its own."""
    scene = load_scene("shape_grading")
    assert scene.config["transport"]["shape_selection"] == "rollability"
    assert scene.config["transport"]["shape_drift"] == 0.0
    for seed in (1, 2, 3):
        b = Beach(load_scene("shape_grading", seed=seed).config)
        b.run()
        pos = size_matched_positions(b.pebbles())
        for rnd in ("equant", "rod"):
            for flat in ("disc", "blade"):
                gap = pos[flat][0] - pos[rnd][0]
                assert gap > 5 * np.hypot(pos[flat][1], pos[rnd][1]), (seed, rnd, flat, pos)


def test_without_shape_selection_the_classes_are_not_ordered():
    """The scene's transport alone with the shape term switched off: shapes are drawn independently of sizes
    and nothing changes them, so every class's size-matched offset has expectation exactly 0 (|z| < 4 on
    two seeds); the ordering above comes from the shape term."""
    for seed in (1, 2):
        b = Beach(load_scene("shape_grading", ["transport.shape_selection=none", 'processes=["transport"]'],
                             seed=seed).config)
        b.run()
        pos = size_matched_positions(b.pebbles())
        z = np.array([m / se for m, se in pos.values()])
        assert np.all(np.abs(z) < 4), (seed, pos)
