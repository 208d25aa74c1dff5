"""Transport of the beach model: stationary profiles against the laws' analytic ones, boundaries, export."""
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import stats

from beachsim.beach import Beach
from beachsim.beach.processes.transport import segregation_number, stationary_cell_probabilities
from testkit import assert_standardised_walk

L = 10.0
N_CELLS = 20

# Relaxation: null_point is an Ornstein-Uhlenbeck process (rate k = 1 per time unit, t_end = 8: the initial
# uniform profile is forgotten to e^-8); uniform_drift relaxes at D (pi^2/L^2 + lambda^2/4) >= 0.2 per unit
# (t_end = 40: e^-8). The Euler-Maruyama bias of the stationary law is O(dt) (k dt = 0.01, and for constant
# drift the interior step is exact; mirror reflection is first order), well below the counting noise of
# N = 10^4 pebbles in 20 cells (~4.5 % per cell).
LAWS = {
    "null_point": ({"law": "null_point", "diffusivity": 0.25, "restoring_rate": 1.0, "fine_length": 4.0,
                    "coarse_length": 128.0}, {"min_length": 8.0, "max_length": 64.0}, 0.01, 8.0),
    "uniform_drift": ({"law": "uniform_drift", "diffusivity": 2.0, "drift_speed": 0.87, "pivot_length": 40.0},
                      {"min_length": 20.0, "max_length": 80.0}, 0.02, 40.0),
}


def _transport_only(law, seed, n=10_000, shape_drift=0.0):
    t, sizes, dt, t_end = LAWS[law]
    cfg = {"seed": seed, "processes": ["transport"], "domain": {"length": L, "n_cells": N_CELLS},
           "initial": {"count": n, "length_distribution": "loguniform", **sizes,
                       "shape_distribution": "triangle"},
           "transport": {**t, "shape_drift": shape_drift},
           "time": {"dt": dt, "t_end": t_end, "output_every": 10**6, "splitting": "lie"}}
    b = Beach(cfg)
    ds = b.run()
    return b, ds


def _chi2_pvalue(observed, expected):
    chi = float(((observed - expected) ** 2 / expected).sum())
    return stats.chi2.sf(chi, observed.size - 1)


@pytest.mark.slow  # chi-square on three seeds of long runs
@pytest.mark.parametrize("law", list(LAWS))
@pytest.mark.parametrize("shape_drift", [0.0, 0.3])
def test_stationary_profile_matches_analytic(law, shape_drift):
    """Counts per cell and the mean-length profile against exp(Phi(x)/D) of each pebble (3 seeds)."""
    pvals, wrong = [], []
    for seed in (11, 12, 13):
        b, ds = _transport_only(law, seed, shape_drift=shape_drift)
        p = b.pebbles()
        edges = np.append(ds["x_bounds"].values[:, 0], L)
        P = stationary_cell_probabilities(b.config["transport"], L, edges, p["u1"], p["u2"], p["u3"])
        obs = ds["count"].isel(time=-1).values
        pvals.append(_chi2_pvalue(obs, P.sum(axis=0)))
        # the test has power: a profile for twice the diffusivity is rejected
        t_wrong = dict(b.config["transport"], diffusivity=2.0 * b.config["transport"]["diffusivity"])
        wrong.append(_chi2_pvalue(obs, stationary_cell_probabilities(t_wrong, L, edges, p["u1"], p["u2"],
                                                                     p["u3"]).sum(axis=0)))
        # mean length per cell: expected sum_i l_i P_ic / sum_i P_ic; noise sd_c / sqrt(n_c)
        lengths = 2 * p["u3"]
        exp_mean = (lengths[:, None] * P).sum(0) / P.sum(0)
        exp_sd = np.sqrt((lengths[:, None] ** 2 * P).sum(0) / P.sum(0) - exp_mean ** 2)
        got = ds["mean_length"].isel(time=-1).values
        ok = obs >= 50
        z = (got[ok] - exp_mean[ok]) / (exp_sd[ok] / np.sqrt(obs[ok]))
        assert np.all(np.abs(z) < 4.5), (law, seed, z)
    # a correct profile passes at the 1e-3 level on every seed, a wrong one fails on every seed
    assert min(pvals) > 1e-3, pvals
    assert max(wrong) < 1e-3, wrong


def test_null_point_grades_the_beach_coarse_up_beach():
    b, ds = _transport_only("null_point", 3)
    m = ds["mean_length"].isel(time=-1).values
    ok = ds["count"].isel(time=-1).values >= 50
    rho = stats.spearmanr(ds["x"].values[ok], m[ok]).statistic
    assert rho > 0.95


def test_segregation_number():
    t = LAWS["null_point"][0] | {"law": "null_point"}
    assert segregation_number(t, L) == pytest.approx(1.0 * L ** 2 / 0.25)
    t = LAWS["uniform_drift"][0]
    assert segregation_number(t, L) == pytest.approx(0.87 * L / 2.0)
    assert segregation_number(dict(t, diffusivity=0.0), L) == math.inf


@settings(max_examples=15)
@given(seed=st.integers(0, 2**32), d=st.floats(0.01, 50.0), dt=st.floats(0.01, 0.5),
       noise=st.sampled_from(["gaussian", "two_point"]))
def test_reflecting_walls_keep_pebbles_inside(seed, d, dt, noise):
    """Whatever the step (even steps longer than L) and the increments, reflection keeps 0 <= x <= L and nobody
    leaves."""
    cfg = {"seed": seed, "processes": ["transport"], "domain": {"length": 1.0, "n_cells": 5},
           "initial": {"count": 200}, "transport": {"law": "uniform_drift", "diffusivity": d, "drift_speed": 3.0,
                                                    "noise": noise},
           "time": {"dt": dt, "t_end": 5 * dt, "output_every": 1}}
    b = Beach(cfg)
    ds = b.run()
    x = b.pebbles()["x"]
    assert np.all((x >= 0) & (x <= 1.0))
    assert (ds["total_count"] == 200).all()
    assert (ds["count"].sum("x") == 200).all()


def _survival(t, D, length, shift, n_terms=400):
    """Fraction left at t of a pure random walk started uniform on [0, length] (reflecting at length),
    absorbed at -shift: the odd-mode series of the survival probability integrated over the start."""
    lam = length + shift
    k = 2 * np.arange(n_terms) + 1
    return float(np.sum(8 * lam / ((k * np.pi) ** 2 * length) * np.cos(k * np.pi * shift / (2 * lam))
                        * np.exp(-(k * np.pi) ** 2 * D * t / (4 * lam ** 2))))


def test_export_through_absorbing_boundary_matches_the_series():
    """Exported fraction of a pure random walk against the survival series (3 seeds).

    With the Brownian-bridge crossing test the agreement is statistical; a
    discretely monitored wall alone would leave ~0.03 too many pebbles (it acts
    as a wall shifted outward by 0.5826 sqrt(2 D dt), Broadie, Glasserman & Kou
    1997), and the test tells the two apart.
    """
    D, dt, t_end, n = 0.5, 0.01, 1.0, 20_000
    exact = _survival(t_end, D, L / 10, 0.0)
    biased = _survival(t_end, D, L / 10, 0.5826 * math.sqrt(2 * D * dt))
    assert _survival(0.0, D, L / 10, 0.0) == pytest.approx(1.0, abs=2e-3)  # the series starts at 1
    for seed in (1, 2, 3):
        cfg = {"seed": seed, "processes": ["transport", "export"], "domain": {"length": L / 10, "n_cells": 4},
               "initial": {"count": n}, "transport": {"law": "uniform_drift", "diffusivity": D, "drift_speed": 0.0},
               "time": {"dt": dt, "t_end": t_end, "output_every": 10}}
        ds = Beach(cfg).run()
        left = ds["total_count"].values[-1] / n
        sd = math.sqrt(left * (1 - left) / n)
        assert abs(left - exact) < 4 * sd, (seed, left, exact)
        assert abs(left - biased) > 4 * sd, (seed, left, biased)
        assert ds["exported_count"].values[-1] == n - ds["total_count"].values[-1]


@pytest.mark.parametrize("noise", ["gaussian", "two_point"])
@pytest.mark.parametrize("seed", [1, 2, 3])
def test_the_free_walk_has_the_drift_diffusion_mean_and_variance_with_either_noise(seed, noise):
    """uniform_drift away from the walls (a drift constant in x, sizes fixed): z = (dx - v t) / sqrt(2 D t) has
    mean 0 and variance 1 exactly with either noise (Monte Carlo tolerances: 4.5 / sqrt(N), 4.5 sqrt(2 / N)).
    Two-point increments make z = (2 k - n) / sqrt(n) for n = 5 steps (checked to round-off) and its excess
    kurtosis -2 / n = -0.4, the normal's 0 (within 4.5 sqrt(24 / N) = 0.16: the wrong noise is 11 sd away)."""
    D, dt, steps, n0 = 0.5, 0.02, 5, 20000
    cfg = {"seed": seed, "processes": ["transport"], "domain": {"length": 1000.0, "n_cells": 10},
           "initial": {"count": n0, "length_distribution": "loguniform", "min_length": 20.0, "max_length": 80.0},
           "transport": {"law": "uniform_drift", "diffusivity": D, "drift_speed": 0.87, "pivot_length": 40.0,
                         "noise": noise},
           "time": {"dt": dt, "t_end": steps * dt, "output_every": steps, "splitting": "lie"},
           "output": {"snapshot_times": [0.0]}}
    b = Beach(cfg)
    ds = b.run()
    x0 = dict(zip(ds.pebble_id.values, ds.pebble_x.values))
    p = b.pebbles()
    start = np.array([x0[i] for i in p["pid"]])
    keep = (start > 10.0) & (start < 990.0)  # 10 m = 14 sd of the walk: no wall reached
    v = 0.87 * np.log(2.0 * p["u3"][keep] / 40.0)  # the law's drift a ln(length / pivot), no shape term
    assert np.ptp(v) > 1.0  # the drift differs by size
    t = steps * dt
    assert_standardised_walk((p["x"][keep] - start[keep] - v * t) / math.sqrt(2.0 * D * t), steps, noise)


def test_an_unknown_noise_is_refused_naming_the_key_and_the_choices():
    from beachsim.config.keys import ConfigError
    cfg = {"processes": ["transport"], "transport": {"noise": "uniform"}}
    with pytest.raises(ConfigError, match=r"transport\.noise.*gaussian.*two_point"):
        Beach(cfg)
