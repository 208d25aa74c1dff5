"""The longshore axis of a 2D beach and its transport (issue 24): conservation per boundary, the walk against
the analytic drift-diffusion solution, the mechanism's sign, threads, output interval and resume."""
from __future__ import annotations

import math

import numpy as np
import pytest

from beachsim.beach import Beach, ConfigError, resume
from beachsim.beach.engine.state import ACTIVE
from beachsim.beach.processes.longshore import climate_weights, longshore_velocity, mobility, \
    mobility_coefficients
from testkit import FRICTION10, assert_same_data, assert_standardised_walk, scene, stop_after

#: a small 2D beach: 6 x 4 cells, every boundary kind, supply at the fed end, cross-shore export
BEACH_2D = {"seed": 4, "processes": ["transport", "abrasion", "friction", "supply", "export", "longshore_transport"],
            "domain": {"length": 8.0, "n_cells": 4, "longshore_length": 60.0, "longshore_cells": 6},
            "initial": {"count": 600, "length": 40.0, "log_sd": 0.5},
            "transport": {"law": "uniform_drift", "diffusivity": 0.5, "drift_speed": 2.0, "pivot_length": 40.0},
            "supply": {"rate": 3000.0},
            "friction": FRICTION10,
            "longshore_transport": {"shore_normal": 36.7, "diffusivity": 200.0, "drift_speed": 300.0,
                                    "wave_directions": [225.0, 170.0], "wave_heights": [2.0, 0.5],
                                    "wave_fractions": [0.3, 0.5], "start_boundary": "open",
                                    "end_boundary": "fed"},
            "pebbles": {"sand_threshold": 2.0},
            "time": {"dt": 0.01, "t_end": 0.3, "output_every": 5},
            "output": {"length_bins": 6, "shape_bins": 5}}


def test_volume_is_conserved_with_each_boundary_booked():
    ds = Beach(scene(BEACH_2D, longshore_transport={"end_boundary": "open"})).run()
    last = ds.isel(time=-1)
    assert ds["count"].dims == ("time", "y", "x") and ds["count"].shape[1:] == (6, 4)
    assert int(last.exported_count_start) > 0 and int(last.exported_count_end) > 0
    assert int(last.exported_count) > 0  # cross-shore export too
    # pebbles + sand + exported (cross-shore, y = 0, y = L_y) = initial + supplied, to round-off
    scale = float(ds.attrs["initial_volume"] + last.supplied_volume)
    assert np.all(np.abs(ds.volume_balance.values) <= 1e-12 * scale)
    terms = (last.total_volume + last.sand_volume.sum() + last.exported_volume + last.exported_volume_start +
             last.exported_volume_end - ds.attrs["initial_volume"] - last.supplied_volume)
    assert abs(float(terms)) <= 1e-12 * scale
    n = ds.attrs["initial_count"] + last.supplied_count - last.sand_count - last.exported_count - \
        last.exported_count_start - last.exported_count_end
    assert int(n) == int(last.total_count) == int(last["count"].sum())


def test_the_fed_end_receives_the_supply_and_cells_are_flat_indices():
    b = Beach(scene(BEACH_2D, longshore_transport={"diffusivity": 0.0, "drift_speed": 0.0},
                    time={"t_end": 0.05}))
    b.run()
    p = b.pebbles()
    ly, ny, nx, lx = 60.0, 6, 4, 8.0
    iy = np.minimum((p["y"] * ny / ly).astype(int), ny - 1)
    ix = np.minimum((p["x"] * nx / lx).astype(int), nx - 1)
    assert np.array_equal(p["cell"], iy * nx + ix)
    new = p["t_entry"] > 0
    assert new.sum() > 50 and np.all(p["y"][new] >= ly - ly / ny)  # supplied pebbles enter in the fed end cell
    assert np.all((p["y"] >= 0) & (p["y"] <= ly))


def test_mobility_vanishes_at_the_isbash_threshold_and_the_mechanism_sorts():
    # the threshold diameter of H = 0.5 m: u_c(d) = sqrt(g H)  <=>  d = H / (2 C_I^2 (s - 1))
    s, ci, h = 2650 / 1025, 0.86, 0.5
    d_c = h / (2 * ci ** 2 * (s - 1))
    assert mobility(0.999 * d_c, h, s, ci) > 0 and mobility(d_c * 1.001, h, s, ci) == 0.0
    assert mobility(1e-6, h, s, ci) == pytest.approx(1.0, abs=1e-5)
    # strong waves towards +y, weak ones towards -y of equal flux weight: fine pebbles go -y, coarse +y
    p = {"drift_speed": 1.0, "reference_height": 1.0, "wave_directions": [36.7 + 180 + 20, 36.7 + 180 - 20],
         "wave_heights": [3.0, 0.6], "wave_fractions": [0.1, 0.1 * (3.0 / 0.6) ** 2.5 * 1.05]}
    w = climate_weights(p, 36.7)
    assert w[0] > 0 > w[1]
    c = mobility_coefficients(p["wave_heights"], 2.6, 0.86)
    for d in (0.005, 0.02, 0.06, 0.2):  # the kernel's form of the mobility is the same equation
        for k, hk in enumerate(p["wave_heights"]):
            assert max(0.0, 1.0 - c[k] * d) == pytest.approx(mobility(d, hk, 2.6, 0.86), rel=1e-12, abs=1e-15)
    v = [longshore_velocity(d, w, c) for d in (0.005, 0.02, 0.06)]
    assert v[0] < 0 < v[2] and v[0] < v[1] < v[2]


@pytest.mark.parametrize("noise", ["gaussian", "two_point"])
@pytest.mark.parametrize("seed", [1, 2, 3])
def test_the_walk_has_the_analytic_drift_diffusion_mean_and_variance(seed, noise):
    """Without walls in reach the scheme is exact in distribution (drift constant in y), so the standardised
    displacements z = (dy - v(d) t) / sqrt(2 D t) are N(0, 1): the tolerances are Monte Carlo ones only
    (mean within 4.5 / sqrt(N), variance within 4.5 sqrt(2 / N)). With two-point increments the mean and
    variance are the same exactly; z is then (2 k - n) / sqrt(n) for n = 5 (Lie) steps, k of them up (checked to
    round-off), and its excess kurtosis is -2 / n = -0.4 instead of 0 (within 4.5 sqrt(24 / N) = 0.16 of the
    noise's value: the wrong noise would be 11 sd away)."""
    D, t_end = 2.0, 0.5
    cfg = {"seed": seed, "processes": ["longshore_transport"],
           "domain": {"length": 4.0, "n_cells": 1, "longshore_length": 1e5, "longshore_cells": 1},
           "initial": {"count": 20000, "length": 40.0, "log_sd": 0.6},
           "longshore_transport": {"shore_normal": 0.0, "diffusivity": D, "drift_speed": 10.0,
                                   "wave_directions": [200.0, 150.0], "wave_heights": [2.0, 0.4],
                                   "wave_fractions": [0.4, 0.6]},
           "time": {"dt": 0.1, "t_end": t_end, "output_every": 10, "splitting": "lie"},
           "output": {"snapshot_times": [0.0]}}
    cfg["longshore_transport"]["noise"] = noise
    b = Beach(cfg)
    ds = b.run()
    y0 = dict(zip(ds.pebble_id.values, ds.pebble_y.values))
    p = b.pebbles()
    start = np.array([y0[i] for i in p["pid"]])
    keep = (start > 200.0) & (start < 1e5 - 200.0)  # 200 m = 20 sd of the walk: no wall reached
    v = b._driver.processes["longshore_transport"].drift(2.0 * p["u2"][keep])
    assert np.ptp(v) > 1.0  # the drift differs by size
    assert_standardised_walk((p["y"][keep] - start[keep] - v * t_end) / math.sqrt(2.0 * D * t_end), 5, noise)


def test_threads_and_output_interval_change_nothing():
    cfg = scene(BEACH_2D, time={"t_end": 0.2, "output_every": 4})
    ref = Beach(cfg).run()
    two = Beach(scene(cfg, threads=2)).run()
    assert_same_data(ref, two)
    fine = Beach(scene(cfg, time={"output_every": 1})).run()
    assert_same_data(ref, fine.sel(time=ref.time))


def test_a_2d_run_resumes_bit_for_bit(tmp_path):
    cfg = scene(BEACH_2D, time={"t_end": 0.23}, output={"snapshot_times": [0.0, 0.1]})
    ref = Beach(cfg).run(tmp_path / "ref.nc")
    out = tmp_path / "run.nc"
    Beach(cfg).run(out, stop=stop_after(9), checkpoint_seconds=None)
    assert_same_data(ref, resume(out))


@pytest.mark.parametrize("over, key", [
    ({"domain": {"length": 8.0, "n_cells": 4, "longshore_cells": 3}}, "domain.longshore_length"),
    ({"processes": ["transport", "abrasion"]}, "processes"),
    ({"longshore_transport": {"wave_heights": [1.0]}}, "longshore_transport.wave_fractions"),
    ({"longshore_transport": {"shore_normal": None}}, "longshore_transport.shore_normal"),
])
def test_bad_2d_scenes_are_refused_naming_the_key(over, key):
    cfg = scene(BEACH_2D, **{k: v for k, v in over.items() if k != "domain"})
    if "domain" in over:
        cfg["domain"] = over["domain"]
    with pytest.raises(ConfigError, match=key.replace(".", r"\.")):
        Beach(cfg)


def test_longshore_transport_needs_the_axis():
    with pytest.raises(ConfigError, match=r"domain\.longshore_cells"):
        Beach({"processes": ["transport", "longshore_transport"]})


def test_the_chesil_scene_grades_fine_to_coarse_towards_portland_reduced():
    """The suite's version of docs/studies/chesil_longshore.py: 3000 pebbles in 7 longshore cells of 4 km, the
    scene's physics unchanged; the mean length over the stationary records grows monotonically from West Bay."""
    import warnings

    from beachsim.beach.longshore_stats import is_monotone, longshore_profile
    from beachsim.scenes.load import load_scene
    from benchmarks.bench_longshore import CHESIL_REDUCED  # the benchmark measures the noises on this scene

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        cfg = load_scene("chesil_longshore", CHESIL_REDUCED).config
    ds = Beach(cfg).run()
    _, m, n = longshore_profile(ds, t_min=100.0)
    assert n.sum() % 3000 == 0 and is_monotone(m), m


def test_longshore_transport_writes_only_what_it_declares():
    from beachsim.beach import check_writes

    b = Beach(scene(BEACH_2D, longshore_transport={"end_boundary": "open"}))
    ctx, procs, state = b._build()
    seen = set()
    for _ in range(3):
        for name in ("supply", "transport", "export", "longshore_transport", "abrasion"):
            seen |= check_writes(procs[name], state, 0.0, 0.01)
    assert {"y", "cell", "status", "exported_volume_start", "exported_count_end"} <= seen


def test_a_wave_record_drives_the_drift_by_its_direction(tmp_path):
    """longshore_transport.file: each step takes the record's height and direction at its midpoint as one class
    of fraction 1, so a constant record is the class table (bit for bit) and a calm moves nothing."""
    base = {"seed": 5, "processes": ["longshore_transport"],
            "domain": {"length": 4.0, "n_cells": 2, "longshore_length": 5000.0, "longshore_cells": 5},
            "initial": {"count": 500},
            "longshore_transport": {"shore_normal": 36.7, "diffusivity": 0.0, "drift_speed": 0.5,
                                    "wave_directions": [225.0], "wave_heights": [2.0], "wave_fractions": [1.0]},
            "time": {"dt": 60.0, "t_end": 600.0, "output_every": 5, "unit_seconds": 1.0}}
    rec = tmp_path / "waves.csv"
    rec.write_text("time,hs,direction\n0,2.0,225.0\n600,2.0,225.0\n")
    steady = Beach(base)
    steady.run()
    from_file = Beach(scene(base, longshore_transport={"file": str(rec), "wave_directions": [], "wave_heights": [],
                                                       "wave_fractions": []}))
    from_file.run()
    assert np.array_equal(steady.pebbles()["y"], from_file.pebbles()["y"])
    rec.write_text("time,hs,direction\n0,0.0,225.0\n600,0.0,225.0\n")  # a calm: no drift
    calm = Beach(scene(base, seed=6, longshore_transport={"file": str(rec), "wave_directions": [],
                                                          "wave_heights": [], "wave_fractions": []}))
    ds = calm.run()
    assert np.array_equal(ds["count"].isel(time=0).values, ds["count"].isel(time=-1).values)
    with pytest.raises(ConfigError, match=r"time\.unit_seconds"):
        Beach(scene(base, time={"unit_seconds": None}, longshore_transport={"file": str(rec)}))


def _one_size(seed, boundaries, D, t_end, count, cells=10, drift_speed=0.0, dt=0.01):
    return {"seed": seed, "processes": ["longshore_transport"],
            "domain": {"length": 4.0, "n_cells": 1, "longshore_length": 1000.0, "longshore_cells": cells},
            "initial": {"count": count, "length_distribution": "fixed", "length": 40.0,
                        "shape_distribution": "fixed", "y1": 0.5, "y2": 0.75},
            "longshore_transport": {"shore_normal": 0.0, "diffusivity": D, "drift_speed": drift_speed,
                                    "wave_directions": [200.0], "wave_heights": [1.5], "wave_fractions": [1.0],
                                    "start_boundary": boundaries[0], "end_boundary": boundaries[1]},
            "time": {"dt": dt, "t_end": t_end, "output_every": 10**6}}


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_closed_ends_reach_the_stationary_density_exp_v_y_over_d(seed):
    """Reflecting walls: the stationary density of a size is exp(v y / D) on [0, L_y] (zero flux). One size, so
    one drift v. exp(v y / D) is exactly invariant for the Gaussian step in the bulk; the mirror image at
    the walls is weak order 1, its bias at a step sd sqrt(2 D dt) = 40 m (v / D times it: 0.1) small against
    the Monte Carlo error of 10^4 pebbles: chi-square over the 10 cells below its 99.9 % point (27.9 for 9
    degrees). t_end = 6 is 5.3 relaxation times 1 / (D (pi^2 / L^2 + (v / 2D)^2))."""
    D = 8e4
    cfg = _one_size(seed, ("closed", "closed"), D, 6.0, 10000, drift_speed=120.0)
    b = Beach(cfg)
    ds = b.run()
    v = float(b._driver.processes["longshore_transport"].drift([0.75 * 40.0])[0])  # b-axis 2 u2 = y2 length
    lam = v / D
    assert 1.5 < lam * 1000.0 < 4.0  # a profile far from uniform
    edges = np.linspace(0.0, 1000.0, 11)
    p = np.diff(np.exp(lam * edges))
    p /= p.sum()
    obs = ds["count"].isel(time=-1).values[:, 0]
    exp = p * obs.sum()
    chi2 = float(((obs - exp) ** 2 / exp).sum())
    assert chi2 < 27.9, (obs, exp.round())


def test_open_ends_export_at_the_rate_of_free_diffusion_between_absorbing_walls():
    """No drift, both ends open, pebbles uniform at t = 0: the surviving fraction is
    S(t) = sum_k odd 8 / (k pi)^2 exp(-(k pi)^2 D t / L^2); each end takes half the exports (symmetry). The
    Brownian bridge makes the discretely monitored walls exact for this walk, even with steps of sd 100 m
    (dt = 0.5, 4 steps; without the bridge the walls would miss about a third of the exports); tolerance
    4.5 Monte Carlo sd."""
    D, t_end, n = 1e4, 2.0, 20000
    ds = Beach(_one_size(7, ("open", "open"), D, t_end, n, dt=0.5)).run()
    x = math.pi ** 2 * D * t_end / 1000.0 ** 2
    s = sum(8.0 / (k * math.pi) ** 2 * math.exp(-k * k * x) for k in range(1, 200, 2))
    left = int(ds.total_count.isel(time=-1))
    sd = math.sqrt(n * s * (1 - s))
    assert abs(left - n * s) < 4.5 * sd, (left, n * s)
    a, b = int(ds.exported_count_start.isel(time=-1)), int(ds.exported_count_end.isel(time=-1))
    assert a + b == n - left and abs(a - b) < 4.5 * math.sqrt(a + b)


def test_sand_and_wave_transport_run_on_a_2d_beach_row_by_row():
    """sand: each longshore row's sand moves across the shore as in 1D (conservation with its export);
    wave_transport: every longshore row gets the cross-shore swash velocity of the sea state."""
    import warnings

    from beachsim.scenes.load import load_scene

    cfg = scene(BEACH_2D, processes=BEACH_2D["processes"] + ["sand"], sand={"diffusivity": 0.5, "drift_speed": 1.0},
                longshore_transport={"end_boundary": "open"})
    ds = Beach(cfg).run()
    last = ds.isel(time=-1)
    assert float(last.exported_sand_volume) > 0 and ds.sand_volume.dims == ("time", "y", "x")
    scale = float(ds.attrs["initial_volume"] + last.supplied_volume)
    assert np.all(np.abs(ds.volume_balance.values) <= 1e-12 * scale)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sc = load_scene("chesil_year", ["initial.count=300", "time.t_end='3 h'", "time.output_every=1",
                                        "domain.longshore_length=500.0", "domain.longshore_cells=2",
                                        "processes=['longshore_transport', 'abrasion', 'friction', 'lithology', "
                                        "'wave_transport']", "longshore_transport.diffusivity=0.01"])
    w = Beach(sc.config).run()
    u = w.swash_velocity.isel(time=-1).values
    assert u.shape == (2, 30) and u.max() > 0 and np.array_equal(u[0], u[1])
    assert abs(float(w.volume_balance.isel(time=-1))) <= 1e-12 * float(w.attrs["initial_volume"])
    b = Beach(sc.config)  # listed first, longshore_transport still steps after wave_transport: the flat cells
    b.run()
    p = b.pebbles()
    assert np.array_equal(p["cell"], np.minimum((p["y"] / 250.0).astype(int), 1) * 30 +
                          np.minimum((p["x"] / 2.0).astype(int), 29))


#: the 2D beach of the fast path: the shipped transport, abrasion, friction and longshore walk, both ends open
FUSED_2D = scene(BEACH_2D, processes=["transport", "abrasion", "friction", "longshore_transport"],
                 longshore_transport={"end_boundary": "open"}, time={"t_end": 0.2})


def test_a_2d_beach_of_the_shipped_processes_takes_the_fast_path():
    """The fused fast path (issue 27) walks across and along the shore in both half-steps on a 2D beach of the
    shipped processes (auto); a 2D beach with supply keeps the general path (fused: refused naming step_path)."""
    b = Beach(FUSED_2D)
    assert b.run().attrs["step_path"] == "fused" and b.fused.ls is not None
    cfg = scene(BEACH_2D, time={"t_end": 0.02})
    b = Beach(cfg)
    b.run()
    assert b.fused is None
    with pytest.raises(ConfigError, match="step_path"):
        Beach(scene(cfg, step_path="fused")).run()


@pytest.mark.parametrize("splitting", ["strang", "lie"])
def test_the_2d_fast_path_conserves_volume_per_boundary_and_keeps_flat_cells(splitting):
    b = Beach(scene(FUSED_2D, time={"splitting": splitting}))
    ds = b.run()
    assert ds.attrs["step_path"] == "fused"
    last = ds.isel(time=-1)
    assert int(last.exported_count_start) > 0 and int(last.exported_count_end) > 0
    scale = float(ds.attrs["initial_volume"])
    assert np.all(np.abs(ds.volume_balance.values) <= 1e-12 * scale)
    terms = (last.total_volume + last.sand_volume.sum() + last.exported_volume_start + last.exported_volume_end -
             ds.attrs["initial_volume"])
    assert abs(float(terms)) <= 1e-12 * scale
    n = ds.attrs["initial_count"] - last.sand_count - last.exported_count_start - last.exported_count_end
    assert int(n) == int(last.total_count) == int(last["count"].sum())
    p = b.pebbles()
    iy = np.minimum((p["y"] * 6 / 60.0).astype(int), 5)
    ix = np.minimum((p["x"] * 4 / 8.0).astype(int), 3)
    assert np.array_equal(p["cell"], iy * 4 + ix) and np.all((p["y"] >= 0) & (p["y"] <= 60.0))


def test_the_2d_fast_path_is_independent_of_threads_and_output_interval_and_resumes(tmp_path):
    cfg = scene(FUSED_2D, time={"t_end": 0.23, "output_every": 4}, output={"snapshot_times": [0.0, 0.1]})
    ref = Beach(cfg).run(tmp_path / "ref.nc")
    assert ref.attrs["step_path"] == "fused"
    assert_same_data(ref, Beach(scene(cfg, threads=2)).run())
    plain = scene(cfg, output={"snapshot_times": []})
    sparse, fine = Beach(plain).run(), Beach(scene(plain, time={"output_every": 1})).run()
    assert_same_data(sparse, fine.sel(time=sparse.time))
    out = tmp_path / "run.nc"
    Beach(cfg).run(out, stop=stop_after(9), checkpoint_seconds=None)
    assert_same_data(ref, resume(out))


class _Looks:
    """A hook: at each step, whether the fast path holds a deferred half-step, and (``reads``) the y it sees."""

    def __init__(self, reads: bool):
        self.reads, self.pending, self.y = reads, [], []

    def after_step(self, driver, k, t):
        self.pending.append(driver.fused.pending)
        if self.reads:  # reading driver.state settles it
            st = driver.state
            self.y.append(st.F[st.hot_row("y"), :st.n].copy())


def test_the_2d_fast_path_defers_its_last_longshore_half_step_until_the_state_is_read():
    """Between outputs a Strang step's last longshore half-step waits for the next step's first pass; a hook
    reading ``driver.state`` gets it taken (nothing pending then), and the run's numbers stay those of a run in
    which nothing reads the state: the deferred and the immediate half-step draw the same numbers."""
    cfg = scene(FUSED_2D, time={"t_end": 0.1, "output_every": 5})
    quiet, looking = _Looks(False), _Looks(True)
    a, b = Beach(cfg), Beach(cfg)
    ds_a, ds_b = a.run(hooks=[quiet]), b.run(hooks=[looking])
    assert ds_a.attrs["step_path"] == "fused"
    assert quiet.pending == [True] * 10  # deferred after every step: the driver settles after the hooks
    assert not (a.fused.pending or b.fused.pending)  # settled at the end of the run
    assert looking.pending == [True] * 10 and len(looking.y) == 10
    assert_same_data(ds_a, ds_b)
    p = b.pebbles()
    st = b.state
    assert np.array_equal(looking.y[-1][st.status[:st.n] == ACTIVE], p["y"])


def _longshore_summaries(ds) -> np.ndarray:
    """Counts by longshore row, the exports at each end, the pebble volume left and the mean length."""
    last = ds.isel(time=-1)
    rows = last["count"].sum("x").values.astype(float)
    n = last["count"].values.astype(float)
    mean_len = float(np.nansum(n * np.nan_to_num(last["mean_length"].values)) / n.sum())
    return np.concatenate([rows, [float(last.exported_count_start), float(last.exported_count_end),
                                  float(last.total_volume), mean_len]])


@pytest.mark.slow
def test_the_2d_fast_path_samples_the_same_beach_as_the_general_path():
    """Ten seeds per path; each summary's Welch test at the Bonferroni level 0.001 / 10. The negative control,
    the general path with the longshore diffusivity doubled (what a walk along the shore taken twice per
    half-step would give), must be told apart by the same test."""
    from scipy import stats

    def summaries(cfg, seeds):
        return np.array([_longshore_summaries(Beach(scene(cfg, seed=sd)).run()) for sd in seeds])

    def smallest_p(a, b):
        return float(min(stats.ttest_ind(a[:, j], b[:, j], equal_var=False).pvalue for j in range(a.shape[1])))

    cfg = scene(FUSED_2D, time={"t_end": 0.3}, initial={"count": 1500})
    m, level = 10, 0.001 / 10
    f = summaries(scene(cfg, step_path="fused"), range(100, 100 + m))
    g = summaries(scene(cfg, step_path="general"), range(200, 200 + m))
    assert smallest_p(f, g) > level
    w = summaries(scene(cfg, step_path="general", longshore_transport={"diffusivity": 400.0}), range(300, 300 + m))
    assert smallest_p(f, w) < level


@pytest.mark.parametrize("noise", ["gaussian", "two_point"])
def test_the_2d_fast_path_walks_along_the_shore_in_both_half_steps_with_the_scenes_noise(noise):
    """One Strang step of the 2D fast path with no longshore drift, far from the ends: a pebble's longshore
    displacement is s (xi_1 + xi_2), s = sqrt(2 D_y dt / 2), the first increment from the walk pass and the
    second from the pairing pass. Two-point increments put it on -2 s, 0, +2 s with frequencies 1/4, 1/2, 1/4
    (4.5 binomial sd); normal ones off that lattice."""
    cfg = scene(FUSED_2D, time={"t_end": 0.01}, initial={"count": 4000}, output={"snapshot_times": [0.0]},
                domain={"longshore_length": 6.0e4},
                longshore_transport={"drift_speed": 0.0, "diffusivity": 200.0, "noise": noise,
                                     "end_boundary": "closed"})
    b = Beach(cfg)
    ds = b.run()
    assert ds.attrs["step_path"] == "fused"
    y0 = dict(zip(ds.pebble_id.values, ds.pebble_y.values))
    p = b.pebbles()
    start = np.array([y0[i] for i in p["pid"]])
    keep = (start > 100.0) & (start < 6.0e4 - 100.0)
    r = (p["y"] - start)[keep] / math.sqrt(2.0 * 200.0 * 0.005)
    lattice = np.abs(r - 2.0 * np.round(r / 2.0)) < 1e-6
    if noise == "two_point":
        assert lattice.all()
        freq = np.array([np.mean(np.round(r) == k) for k in (-2, 0, 2)])
        assert np.all(np.abs(freq - [0.25, 0.5, 0.25]) < 4.5 * np.sqrt(0.25 / r.size)), freq
    else:
        assert lattice.mean() < 0.01


def test_the_2d_fast_path_takes_a_wave_records_climate_at_each_half_steps_midpoint(tmp_path):
    """A record whose direction turns through the run (held from each sample to the next), no longshore diffusion and next to no abrasion (rate 1e-12,
    6e-11 of box time per step: sizes move by about 1e-10 of themselves): each pebble's y is then the sum of the drifts of the record's sea
    state at the midpoint of each half-step, whatever the draws, so the fast path must give the general path's
    y (its x differs: other draws) to within what the size changes move it: under 1e-6 m for 95 % of the
    pebbles, and under 1e-3 m for the few near the Isbash threshold, where the mobility 1 - (u_c / u)^2
    vanishes and amplifies them. Taking the second half-step's climate at the step's midpoint instead of its
    own would hold the first half-step's sample twice: every pebble would move otherwise by about 2 % of its
    drift per step."""
    rec = tmp_path / "waves.csv"  # a sample every 30 s, the half-step: each half-step holds its own direction
    rec.write_text("time,hs,direction\n" + "".join(f"{t},2.0,{200.0 + t / 12.0}\n" for t in range(0, 660, 30)))
    cfg = {"seed": 5, "processes": ["transport", "abrasion", "longshore_transport"],
           "domain": {"length": 4.0, "n_cells": 2, "longshore_length": 5.0e4, "longshore_cells": 5},
           "initial": {"count": 400},
           "transport": {"law": "uniform_drift", "diffusivity": 0.01},
           "abrasion": {"rate": 1e-12},
           "longshore_transport": {"shore_normal": 36.7, "diffusivity": 0.0, "drift_speed": 0.5, "file": str(rec)},
           "time": {"dt": 60.0, "t_end": 600.0, "output_every": 5, "unit_seconds": 1.0}}
    fused, general = Beach(cfg), Beach(scene(cfg, step_path="general"))
    assert fused.run().attrs["step_path"] == "fused"
    general.run()
    f, g = fused.pebbles(), general.pebbles()
    yf = dict(zip(f["pid"], f["y"]))
    diff = np.abs(np.array([yf[i] for i in g["pid"]]) - g["y"])
    assert np.quantile(diff, 0.95) < 1e-6 and diff.max() < 1e-3, (np.quantile(diff, 0.95), diff.max())
    assert not np.array_equal(np.sort(f["x"]), np.sort(g["x"]))  # the cross-shore walks drew other numbers
    rec.write_text("time,hs,direction\n0,2.0,200.0\n660,2.0,200.0\n")
    steady = Beach(cfg)
    steady.run()
    assert not np.array_equal(steady.pebbles()["y"], f["y"])  # the turning record moved them otherwise
