"""Sand transport (process ``sand``): conservation, positivity, the analytic stationary profile, the model."""
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from beachsim.beach import Beach
from beachsim.scenes.load import load_scene
from beachsim.beach.processes.sand import sand_substeps, sand_transport_step, stationary_sand_profile


@settings(max_examples=200, deadline=None)
@given(v=st.lists(st.floats(0.0, 1e9), min_size=1, max_size=40), d=st.floats(0.0, 50.0),
       w=st.floats(0.0, 500.0), dx=st.floats(0.01, 5.0), dt=st.floats(1e-4, 0.5), outflow=st.booleans())
def test_sand_step_conserves_volume_and_stays_non_negative(v, d, w, dx, dt, outflow):
    """Field + exported volume is conserved to round-off for any field, coefficients and step; no cell goes
    negative (the sub-step condition); a closed boundary exports nothing."""
    V = np.array(v)
    total = V.sum()
    out = sand_transport_step(V, dx, dt, d, w, outflow, np.zeros(V.size + 1))
    n_sub = sand_substeps(dt, dx, d, w)
    # each sub-step moves every face flux once: round-off of order eps per cell and sub-step
    assert abs(V.sum() + out - total) <= 1e-14 * n_sub * V.size * max(total, 1.0)
    assert np.all(V >= -1e-15 * max(total, 1.0) * n_sub)
    assert out >= 0.0
    if not outflow:
        assert out == 0.0


def _stationary(n_cells, length, D, w, q, dt):
    """Stationary field of the kernel driven by a constant source (q dx dt per cell, then a transport step).

    The step is linear in the field: its matrix M is read off the kernel's action on unit fields, and the
    fixed point of V -> M (V + s) is solved for directly (no time loop).
    """
    dx = length / n_cells
    flux = np.zeros(n_cells + 1)
    M = np.empty((n_cells, n_cells))
    for j in range(n_cells):
        e = np.zeros(n_cells)
        e[j] = 1.0
        sand_transport_step(e, dx, dt, D, w, True, flux)
        M[:, j] = e
    s = np.full(n_cells, q * dx * dt)
    V = np.linalg.solve(np.eye(n_cells) - M, M @ s)
    return V / dx


def _cell_average(length, n_cells, D, w, q):
    """Exact average of the analytic profile over each cell (its antiderivative at the cell edges)."""
    e = np.linspace(0.0, length, n_cells + 1)
    C = q / w * (length * e - e ** 2 / 2) + q * D / w ** 2 * (e + D / w * np.exp(-w * e / D))
    return np.diff(C) / np.diff(e)


def test_stationary_profile_for_a_constant_source():
    """Against c(x) = (q/w)(L - x) + (qD/w^2)(1 - exp(-wx/D)): the upwind scheme is first order, its error
    halves when dx halves (ratio in [0.4, 0.6]); and it is the modified equation's profile, with the
    numerical diffusivity D + w dx / 2, to second order (ratio in [0.15, 0.35])."""
    L, D, w, q = 10.0, 1.0, 2.0, 3.0
    # dt small so that the O(dt) splitting error (q dt per cell, relative w dt / L = 2e-6) is far below the
    # spatial errors (relative w dx / (2 D) = 0.1 first order, its square second order, at 50 cells)
    err, err_mod = [], []
    for n in (50, 100, 200):
        c = _stationary(n, L, D, w, q, 1e-5)
        scale = q * L / w
        err.append(np.max(np.abs(c - _cell_average(L, n, D, w, q))) / scale)
        dx = L / n
        err_mod.append(np.max(np.abs(c - _cell_average(L, n, D + w * dx / 2, w, q))) / scale)
    r = np.array(err[1:]) / np.array(err[:-1])
    r_mod = np.array(err_mod[1:]) / np.array(err_mod[:-1])
    assert np.all((0.4 < r) & (r < 0.6)), (err, r)
    assert np.all((0.15 < r_mod) & (r_mod < 0.35)), (err_mod, r_mod)
    assert err[0] < 0.05  # w dx / (2 D) = 0.1: the first-order error is a fraction of it


def _scene(small_beach, processes, splitting, **extra):
    """The small beach (fixture ``small_beach``) with seed 4, moving sand, 20 steps."""
    cfg = small_beach(seed=4, processes=list(processes), sand={"diffusivity": 5.0, "drift_speed": 40.0},
                      time={"splitting": splitting})
    cfg.update(extra)
    return cfg


@pytest.mark.parametrize("splitting", ["lie", "strang"])
@pytest.mark.parametrize("processes", [("abrasion", "sand"), ("abrasion", "transport", "sand"),
                                       ("abrasion", "friction", "transport", "export", "supply", "sand")],
                         ids="+".join)
def test_volume_balance_closes_with_moving_sand(small_beach, processes, splitting):
    """pebbles + sand + exported pebbles + exported sand = initial + supplied, to round-off; sand leaves only
    with export."""
    ds = Beach(_scene(small_beach, processes, splitting)).run()
    ref = float(ds.attrs["initial_volume"]) + float(ds["supplied_volume"].max())
    assert np.all(np.abs(ds["volume_balance"].values) <= 1e-12 * ref)
    exported = ds["exported_sand_volume"].values
    if "export" in processes:
        assert exported[-1] > 0 and np.all(np.diff(exported) >= 0)
    else:
        assert np.all(exported == 0)
    assert ds.attrs["sand_offshore_boundary"] == ("outflow" if "export" in processes else "closed")


def test_sand_moves_seaward_and_is_absent_from_output_without_the_process(small_beach):
    """With a seaward drift and a closed edge the sand gathers seaward; a scene without `sand` keeps its
    sand where it was made and has no exported_sand_volume variable."""
    still = Beach(_scene(small_beach, ("abrasion", "transport"), "lie")).run()
    moved = Beach(_scene(small_beach, ("abrasion", "transport", "sand"), "lie")).run()
    assert "exported_sand_volume" not in still
    s0, s1 = (d["sand_volume"].isel(time=-1).values for d in (still, moved))
    assert s1.sum() == pytest.approx(s0.sum(), rel=1e-12)  # same pebbles, same abrasion: sand moves only
    assert s1[0] / s1.sum() > s0[0] / s0.sum()


def test_sand_writes_only_what_it_declares(small_beach):
    from beachsim.beach import check_writes

    b = Beach(_scene(small_beach, ("abrasion", "transport", "export", "sand"), "lie"))
    ctx, procs, state = b._build()
    seen = set()
    for _ in range(3):
        for name in ("transport", "export", "sand", "abrasion"):
            seen |= check_writes(procs[name], state, 0.0, 0.01)
    assert {"sand_volume", "exported_sand_volume"} <= seen


def test_shipped_sand_scene_values_follow_from_its_transport_law():
    """sand_transport: D_s is the pebbles' diffusivity and w the null-point drift of a 2 mm grain at mid-beach,
    as its comment derives (4 digits); a short run closes the balance with sand leaving."""
    sc = load_scene("sand_transport", ["time.t_end=0.4"])
    c = sc.config
    t, L = c["transport"], c["domain"]["length"]
    x_eq = L * np.log(2.0 / t["fine_length"]) / np.log(t["coarse_length"] / t["fine_length"])
    assert c["sand"]["drift_speed"] == pytest.approx(t["restoring_rate"] * (L / 2 - x_eq), rel=1e-4)
    assert c["sand"]["diffusivity"] == t["diffusivity"]
    ds = Beach(c).run()
    ref = float(ds.attrs["initial_volume"]) + float(ds["supplied_volume"].max())
    assert np.all(np.abs(ds["volume_balance"].values) <= 1e-12 * ref)
    assert float(ds["exported_sand_volume"][-1]) > 0
