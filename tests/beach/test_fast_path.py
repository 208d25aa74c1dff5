"""The fast path (beachsim.beach.fast_path): when it is taken, that it is reproducible, and that it samples the
same beach as the general path (issue 27).

The fused step draws the second transport half-step's normals from the pairing streams instead of the
transport streams, so a seed gives other numbers than the general path; what must hold is that both are
the same Markov chain. The equivalence test compares the two over independent seeds, summary by summary (Welch's test at a
Bonferroni level), and shows with a negative control that the same test tells a wrong walk apart.
"""
import numpy as np
import pytest
from scipy import stats

from beachsim.beach import Beach
from beachsim.beach.processes.transport import Transport
from beachsim.config.keys import ConfigError
from beachsim.scenes import load_scene


def _combined(**over):
    cfg = load_scene("combined").config
    cfg = dict(cfg, initial=dict(cfg["initial"], count=over.pop("count", 1500)),
               output=dict(cfg["output"], snapshot_times=over.pop("snapshot_times", [])))
    cfg["time"] = dict(cfg["time"], t_end=over.pop("t_end", 0.3), output_every=over.pop("output_every", 10))
    cfg.update(over)
    return cfg


def _path(cfg) -> str:
    return str(Beach(cfg).run().attrs["step_path"])


def test_fast_path_is_taken_for_the_shipped_processes_only():
    assert _path(_combined()) == "fused"
    assert _path(_combined(step_path="general")) == "general"
    # Lie splitting is fused too (no walk in the pair pass)
    cfg = _combined()
    cfg["time"] = dict(cfg["time"], splitting="lie")
    assert _path(cfg) == "fused"


class MyTransport(Transport):
    """A user's process: a subclass of the shipped one, so not the shipped one."""


def test_a_users_process_keeps_the_general_path_and_fused_names_why():
    b = Beach(_combined(), processes={"transport": MyTransport})
    assert str(b.run().attrs["step_path"]) == "general"
    with pytest.raises(ConfigError, match=r"step_path.*'fused' cannot run this scene: process 'transport' is "):
        Beach(_combined(step_path="fused"), processes={"transport": MyTransport}).run()


@pytest.mark.parametrize("scene", ["storm", "lithology_mix", "supply_and_export", "sand_transport"])
def test_scenes_with_other_physics_keep_the_general_path(scene):
    cfg = load_scene(scene).config
    b = Beach(cfg)
    b._build_processes()
    assert b.fused is None
    with pytest.raises(ConfigError, match="step_path"):
        Beach(dict(cfg, step_path="fused"))._build_processes()


def _equal(a, b):
    for v in a.data_vars:
        x, y = a[v].values, b[v].values
        assert np.array_equal(x, y, equal_nan=x.dtype.kind in "fc"), v


def _noise(cfg, noise):
    return dict(cfg, transport=dict(cfg["transport"], noise=noise))


@pytest.mark.parametrize("path, noise", [("fused", "gaussian"), ("general", "gaussian"), ("fused", "two_point")])
def test_both_paths_are_bit_identical_across_threads_and_output_intervals(path, noise):
    runs = [Beach(_noise(_combined(step_path=path, threads=t, snapshot_times=[0.3], output_every=5), noise)).run()
            for t in (1, 2)]
    _equal(*runs)
    # the output interval changes what is written, not the run: the common times agree bit for bit
    sparse = Beach(_noise(_combined(step_path=path, output_every=15), noise)).run()
    for v in ("count", "mean_length", "volume"):
        np.testing.assert_array_equal(runs[0][v].sel(time=sparse.time).values, sparse[v].values)


def test_fused_and_general_paths_differ_only_in_the_draws():
    """Same seed: other numbers (the walk's noise is drawn elsewhere), same initial beach, same budget."""
    f, g = (Beach(_combined(step_path=p)).run() for p in ("fused", "general"))
    _equal(f.isel(time=[0]), g.isel(time=[0]))
    assert not np.array_equal(f["mean_length"].values[-1], g["mean_length"].values[-1])
    for ds in (f, g):  # volume balance to round-off on either path
        total = ds["volume"].sum("x") + ds["total_sand_volume"]
        np.testing.assert_allclose(total.values, float(ds.attrs["initial_volume"]), rtol=1e-12)


def _summaries(ds) -> np.ndarray:
    """Six summaries of the final beach that transport and abrasion both move: the grading (slope of ln mean
    length on x, weighted by counts), the sorting (mean within-cell sd of ln length from the size histogram),
    the share of pebbles in the seaward third, the pebble volume left, and the mean shape (y1, y2)."""
    last = ds.isel(time=-1)
    n = last["count"].values.astype(float)
    x = ds["x"].values
    ln_len = np.log(np.where(n > 0, last["mean_length"].values, 1.0))
    w = n / n.sum()
    xm = np.sum(w * x)
    slope = np.sum(w * (x - xm) * ln_len) / np.sum(w * (x - xm) ** 2)
    h = last["size_distribution"].values.astype(float)  # (x, length_bin)
    centres = np.log(ds["length_bin"].values)
    tot = h.sum(axis=1)
    occ = tot > 0
    mu = (h[occ] @ centres) / tot[occ]
    sd = np.sqrt(np.maximum((h[occ] @ centres ** 2) / tot[occ] - mu ** 2, 0.0))
    sorting = np.sum(sd * tot[occ]) / tot[occ].sum()
    seaward = n[: len(n) // 3].sum() / n.sum()
    return np.array([slope, sorting, seaward, float(last["volume"].sum()),
                     float(np.sum(w * np.nan_to_num(last["mean_y1"].values))),
                     float(np.sum(w * np.nan_to_num(last["mean_y2"].values)))])


def _smallest_p(a: np.ndarray, b: np.ndarray) -> float:
    """The smallest Welch two-sample p-value over the summaries (columns) of two sets of seeds (rows)."""
    return float(min(stats.ttest_ind(a[:, j], b[:, j], equal_var=False).pvalue for j in range(a.shape[1])))


@pytest.mark.slow
def test_fast_path_samples_the_same_beach_as_the_general_path():
    """Ten seeds per path; each summary's Welch test at the Bonferroni level 0.001 / 6 (conservative for
    correlated summaries). The negative control, the general path with the walk's diffusivity doubled (what a
    walk taken twice per half-step would give), must be told apart by the same test. The fast path with two-point
    increments (``transport.noise``, the simplified weak Euler scheme) must pass the same test against the
    general path's Gaussian walk: at the scene's step its weak error is below this Monte Carlo error."""
    m, level = 10, 0.001 / 6
    base = dict(count=3000, t_end=0.6, output_every=60)
    f = np.array([_summaries(Beach(_combined(seed=100 + i, step_path="fused", **base)).run()) for i in range(m)])
    g = np.array([_summaries(Beach(_combined(seed=200 + i, step_path="general", **base)).run()) for i in range(m)])
    assert _smallest_p(f, g) > level
    two = np.array([_summaries(Beach(_noise(_combined(seed=400 + i, step_path="fused", **base), "two_point")).run())
                    for i in range(m)])
    assert _smallest_p(two, g) > level
    cfg = _combined(step_path="general", **base)
    cfg["transport"] = dict(cfg["transport"], diffusivity=2.0 * cfg["transport"]["diffusivity"])
    w = np.array([_summaries(Beach(dict(cfg, seed=300 + i)).run()) for i in range(m)])
    assert _smallest_p(f, w) < level


@pytest.mark.parametrize("noise", ["gaussian", "two_point"])
def test_the_fused_step_walks_both_half_steps_with_the_scenes_noise(noise):
    """One Strang step of the fast path, far from the walls, with a drift constant in x (uniform_drift): a
    pebble's displacement less the two half-steps' drifts (the first at its size before abrasion, the second
    after) is sig (xi_1 + xi_2), sig = sqrt(2 D dt / 2). With two-point increments it is -2, 0 or +2 sig to
    round-off, with frequencies 1/4, 1/2, 1/4; with normal ones it is continuous."""
    cfg = _combined(step_path="fused", snapshot_times=[0.0], t_end=0.01, count=4000)
    cfg["domain"] = dict(cfg["domain"], length=1000.0)
    cfg["transport"] = dict(cfg["transport"], law="uniform_drift", noise=noise)
    b = Beach(cfg)
    ds = b.run()
    assert ds.attrs["step_path"] == "fused"
    t, h = cfg["transport"], 0.5 * cfg["time"]["dt"]
    start = {i: (x, u3) for i, x, u3 in zip(ds.pebble_id.values, ds.pebble_x.values, ds.pebble_u3.values)}
    p = b.pebbles()
    x0 = np.array([start[i][0] for i in p["pid"]])
    v0 = t["drift_speed"] * np.log(2.0 * np.array([start[i][1] for i in p["pid"]]) / t["pivot_length"])
    v1 = t["drift_speed"] * np.log(2.0 * p["u3"] / t["pivot_length"])
    keep = (x0 > 10.0) & (x0 < 990.0)
    assert np.mean(np.abs(v1 - v0)[keep] > 0) > 0.5  # abrasion changed most sizes within the step
    r = (p["x"] - x0 - h * (v0 + v1))[keep] / np.sqrt(2.0 * t["diffusivity"] * h)
    lattice = np.abs(r - 2.0 * np.round(r / 2.0)) < 1e-6
    if noise == "two_point":
        assert lattice.all()
        freq = np.array([np.mean(np.round(r) == k) for k in (-2, 0, 2)])
        assert np.all(np.abs(freq - [0.25, 0.5, 0.25]) < 4.5 * np.sqrt(0.25 / r.size))
    else:
        assert lattice.mean() < 0.01
