"""beachsim.pde.evolve: the box read-out, both representations, Figure 2, invariants, input errors."""
import warnings

import numpy as np
import pytest
import xarray as xr
from hypothesis import given, settings, strategies as st

from beachsim.box import flows
from beachsim.box.analysis import loitering_sizes
from beachsim.box.collisional import collisional_rates_u
from beachsim.pde import ConvexityLostError, SphereGrid, evolve
from beachsim.pde.compare import FIGURE_2_CASES, abrader_for, compare_with_box, figure_2bc
from beachsim.pde.points import sh_eval
from beachsim.pde.radial import RadialRep
from beachsim.pde.support import SupportRep, axis_widths

ELL = (0.6, 0.75, 1.0)


# ---------------------------------------------------------------- PDE <-> box at t = 0
@pytest.mark.parametrize("rep_cls, degree, rtol", [(SupportRep, 24, 1e-7), (RadialRep, 32, 1e-5)])
def test_initial_vertex_speeds_are_the_box_equations(rep_cls, degree, rtol):
    """At an ellipsoid's vertices the PDE speed is exactly the box speed -(1 + 2 b H_i + c K_i).

    The box equations evaluate Bloore's speed with the curvature of the inscribed ellipsoid at
    its vertices; for an ellipsoid that is the true curvature there, so du_i/dt agree at t = 0
    up to the spectral error of the degree (the radial function of an ellipsoid converges more
    slowly than its support function, see test_pde_grid).
    """
    b, c = 0.3, 0.05
    g = SphereGrid(degree)
    rep = rep_cls(g, b, c)
    alm = rep.initial_from_semi_axes(ELL)
    dalm, info = rep.rhs(alm)
    if rep_cls is SupportRep:
        du = axis_widths(dalm, g.lmax)                 # d/dt (h(e) + h(-e)) / 2
    else:
        du = np.array([sh_eval(dalm, g.lmax, *e) for e in np.eye(3)])   # vertex on the ray: dr/dt
    np.testing.assert_allclose(du, collisional_rates_u(*ELL, b, c), rtol=rtol)


def test_short_run_read_out_has_the_box_rates():
    b, c = 0.3, 0.05
    h = 2e-5
    ds = evolve(ELL, b=b, c=c, degree=24, t_eval=[h, 2 * h], t_end=2 * h, dt_factor=0.01, stop_fraction=None)
    u = np.stack([ds[k].values for k in ("u1", "u2", "u3")])
    rate = (-3 * u[:, 0] + 4 * u[:, 1] - u[:, 2]) / (2 * h)     # second-order one-sided difference
    # O(h^2 u''') with u''' ~ 1e3 here
    np.testing.assert_allclose(rate, collisional_rates_u(*ELL, b, c), rtol=1e-4)


# ---------------------------------------------------------------- representations agree
@pytest.mark.slow  # two PDE solves to compare
def test_support_and_radial_representations_agree_on_collisional_flow():
    T = np.linspace(0.02, 0.16, 8)       # extinction near t = 0.22
    kw = dict(b=0.3, c=0.09, degree=24, dt_factor=0.02, t_eval=T, t_end=T[-1], stop_fraction=None)
    a = evolve(ELL, representation="support", **kw)
    r = evolve(ELL, representation="radial", **kw)
    assert a.attrs["representation"] == "support" and r.attrs["representation"] == "radial"
    # both spatially converged to ~5e-7 (tail energy) and second order in time (~1e-6 at 0.02)
    dy = np.maximum(np.abs(a.y1 - r.y1), np.abs(a.y2 - r.y2)).values
    assert dy.max() < 1e-5, dy
    np.testing.assert_allclose(a.u3, r.u3, rtol=1e-5)
    np.testing.assert_allclose(a.volume, r.volume, rtol=1e-5)
    assert r.centroid_offset.max() < 1e-10


# ---------------------------------------------------------------- Figure 2
def _single_turn(y):
    """Number of sign changes of the increments of y (ignoring increments below 1e-9)."""
    d = np.diff(y)
    s = np.sign(d[np.abs(d) > 1e-9])
    return int(np.sum(s[1:] != s[:-1]))


@pytest.fixture(scope="module")
def fig2():
    out = {}
    for key, degree in (("b", 32), ("c", 24)):
        y1, y2, y3 = FIGURE_2_CASES[key]["y0"]
        out[key] = compare_with_box((y1 * y3, y2 * y3, y3), z=FIGURE_2_CASES[key]["z"], degree=degree,
                                    dt_factor=0.02)
    return out


def test_figure_2b_is_type_I_in_pde_and_box(fig2):
    ds = fig2["b"]
    assert ds.attrs["b"] == pytest.approx(0.5) and ds.attrs["c"] == pytest.approx(0.25)
    for model in ("pde", "box"):
        sel = ds.sel(model=model)
        ok = np.isfinite(sel.y1.values)
        y1, y2 = sel.y1.values[ok], sel.y2.values[ok]
        assert np.all(np.diff(y1) > -1e-9) and np.all(np.diff(y2) > -1e-9), model   # O -> S, monotone
        assert y1[-1] > 0.95, model
    # the PDE reaches the sphere: at 2 % of the size it is round to better than 1 %
    assert 1 - ds.sel(model="pde").y1.values[-1] < 0.01
    # box equations against the PDE in the Zingg plane (the box is a heuristic; measured 0.022)
    assert ds.attrs["path_distance"] < 0.05


def test_figure_2c_is_a_type_II_loop_in_pde_and_box(fig2):
    ds = fig2["c"]
    assert ds.attrs["b"] == pytest.approx(0.1) and ds.attrs["c"] == pytest.approx(0.01)
    for model in ("pde", "box"):
        sel = ds.sel(model=model)
        ok = np.isfinite(sel.y1.values)
        y1 = sel.y1.values[ok]
        assert _single_turn(y1) == 1, model           # a simple loop: one extremum in y1
        assert y1.min() < y1[0] - 0.05, model           # first away from the sphere ...
        assert y1[-1] > y1[0] + 0.1, model              # ... then back towards it
    # the PDE turns where the box flow's loitering surface says it should: at the PDE's turning
    # point the size is close to lambda_1 of eq (quadratic) at the PDE's ratios
    pde = ds.sel(model="pde")
    i = int(np.argmin(pde.y1.values))
    lam1, _ = loitering_sizes(pde.y1.values[i], pde.y2.values[i], 0.1, 0.01)
    assert abs(pde.y3.values[i] / lam1 - 1) < 0.1
    assert abs(ds.attrs["min_y1_pde"] - ds.attrs["min_y1_box"]) < 0.01
    assert ds.attrs["path_distance"] < 0.02


def test_comparison_dataset_layout(fig2):
    ds = fig2["c"]
    assert list(ds.model.values) == ["pde", "box"]
    for k in ("u1", "u2", "u3", "y1", "y2", "y3"):
        assert ds[k].dims == ("model", "time")
    np.testing.assert_allclose(ds.d_y1.values, ds.y1.values[0] - ds.y1.values[1])
    # the box side is beachsim.box.flows.steady_state itself
    box = flows.steady_state(tuple(ds.y1.values[:, 0][:1]) + (float(ds.y2[0, 0]), float(ds.y3[0, 0])),
                             FIGURE_2_CASES["c"]["z"], t_eval=ds.time.values[:5], rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(ds.sel(model="box").y1.values[:5], box.y1.values[:5], rtol=1e-9)
    fig = figure_2bc(comparisons=fig2)
    assert len(fig.axes) == 2


def test_abrader_for_inverts_eq_coeffs():
    from beachsim.box.collisional import abrader_coefficients
    for b, c in ((0.5, 0.25), (0.5, 0.2), (0.3, 0.01)):
        z = abrader_for(b, c)
        assert z[0] == z[1] and 0 < z[0] <= 1
        np.testing.assert_allclose(abrader_coefficients(*z), (b, c), rtol=1e-12)
    with pytest.raises(ValueError, match="c must be"):
        abrader_for(0.1, 0.02)


# ---------------------------------------------------------------- invariants
@settings(max_examples=6)
@given(a=st.lists(st.floats(0.5, 1.0), min_size=3, max_size=3),
       b=st.floats(0.05, 0.6), cfrac=st.floats(0.0, 1.0), radial=st.booleans())
def test_invariants_of_the_collisional_flow(a, b, cfrac, radial):
    """0 < y1 <= y2 <= 1; no half-axis, volume or area ever grows; convex throughout."""
    c = cfrac * b * b           # Minkowski: c <= b^2
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)     # low degree on purpose: invariants only
        ds = evolve(a, b=b, c=c, degree=12, dt_factor=0.05, stop_fraction=0.3, record_every=1,
                    representation="radial" if radial else "support")
    assert np.all(ds.y1 > 0) and np.all(ds.y1 <= ds.y2 + 1e-12) and np.all(ds.y2 <= 1 + 1e-12)
    for k in ("u1", "u2", "u3", "volume", "area"):
        assert np.all(np.diff(ds[k].values) < 1e-12), k
    assert np.all(ds.min_radius > 0)
    assert ds.attrs["status"] == "stop_fraction"


# ---------------------------------------------------------------- other inputs and outputs
def test_support_function_input_matches_semi_axes_and_translation_is_harmless():
    g = SphereGrid(16)
    a = np.array(ELL)

    def h_ell(n):
        return np.sqrt(np.tensordot(a ** 2, n ** 2, axes=1))

    kw = dict(b=0.3, c=0.05, degree=16, t_eval=[0.02, 0.05], t_end=0.05, stop_fraction=None)
    ref = evolve(ELL, **kw)
    same = evolve(support=h_ell, **kw)
    moved = evolve(support=lambda n: h_ell(n) + np.tensordot([0.05, -0.02, 0.1], n, axes=1), **kw)
    xr.testing.assert_allclose(ref[["y1", "y2", "y3"]], same[["y1", "y2", "y3"]], rtol=1e-12)
    xr.testing.assert_allclose(ref[["y1", "y2", "y3", "volume"]], moved[["y1", "y2", "y3", "volume"]], rtol=1e-10)
    assert same.attrs["initial_shape"] == "support function"
    on_grid = evolve(support=h_ell(g.xyz), **kw)      # grid values work too
    xr.testing.assert_allclose(ref[["y1", "y2"]], on_grid[["y1", "y2"]], rtol=1e-12)


def test_non_convex_initial_body_is_rejected():
    def dented(n):      # support function with a negative radius of curvature near +z
        return 1.0 - 0.3 * np.exp(-20 * ((n[0]) ** 2 + n[1] ** 2)) * (n[2] > 0)

    with pytest.raises(ValueError, match="not convex"):
        evolve(support=dented, b=0.1, c=0.01, degree=16)


def test_snapshots_reproducibility_and_attributes():
    kw = dict(b=0.2, c=0.02, degree=12, stop_fraction=0.5, snapshots=True)
    a = evolve((0.7, 0.8, 1.0), **kw)
    b = evolve((0.7, 0.8, 1.0), **kw)
    xr.testing.assert_identical(a, b)                  # deterministic: same input, same output
    assert a.surface.dims == ("time", "theta", "phi")
    assert a.surface.shape[1:] == (SphereGrid(12).ntheta, SphereGrid(12).nphi)
    # snapshots are the support function: its maximum is at least the largest half-width
    assert np.all(a.surface.max(axis=(1, 2)) <= a.u3 + 1e-6)
    for key in ("b", "c", "degree", "representation", "dt_factor", "stop_fraction", "status", "semi_axes"):
        assert key in a.attrs
    assert a.attrs["status"] == "stop_fraction"


def test_low_degree_warns_about_the_spectral_tail():
    with pytest.warns(RuntimeWarning, match="tail energy"):
        ds = evolve((0.35, 0.4, 1.0), b=0.5, c=0.25, degree=8, stop_fraction=0.5)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        hi = evolve((0.35, 0.4, 1.0), b=0.5, c=0.25, degree=40, stop_fraction=0.5)
    assert ds.tail_energy.max() > 100 * hi.tail_energy.max()


@pytest.mark.parametrize("kwargs, match", [
    (dict(b=-0.1, c=0.0), "b must be"),
    (dict(b=0.1, c=np.nan), "c must be"),
    (dict(b=0.1, c=0.01, nu_s=-1.0), "nu_s"),
    (dict(b=0.1, c=0.01, nu_s=1.0), "law must be"),
    (dict(b=0.1, c=0.01, nu_r=1.0, law="friction10"), "n .*required"),
    (dict(b=0.1, c=0.01, nu_r=1.0, law="friction10", n=-2), "n must be"),
    (dict(b=0.1, c=0.01, law="magic"), "law is not an allowed choice"),
    (dict(b=0.1, c=0.01, degree=2), "degree"),
    (dict(b=0.1, c=0.01, degree=16.5), "degree"),
    (dict(b=0.1, c=0.01, representation="mesh"), "representation"),
    (dict(b=0.1, c=0.01, nu_s=1.0, law="friction10", n=10, representation="support"), "support"),
    (dict(b=0.1, c=0.01, dt_factor=0.0), "dt_factor"),
    (dict(b=0.1, c=0.01, stop_fraction=1.5), "stop_fraction"),
    (dict(b=0.1, c=0.01, t_end=-1.0), "t_end"),
    (dict(b=0.1, c=0.01, t_eval=[0.2, 0.1]), "t_eval"),
    (dict(b=0.1, c=0.01, record_every=0), "record_every"),
    (dict(b=0.1, c=0.01, on_failure="ignore"), "on_failure"),
    (dict(b=0.1, c=0.01, max_steps=0), "max_steps"),
])
def test_bad_arguments_raise_clear_errors(kwargs, match):
    with pytest.raises(ValueError, match=match):
        evolve((0.8, 0.9, 1.0), **kwargs)


@pytest.mark.parametrize("axes, match", [((1.0, 2.0), "3 entries"), ((1.0, -1.0, 2.0), "semi_axes"),
                                          ("abc", "semi_axes"), (None, "exactly one")])
def test_bad_shapes_raise_clear_errors(axes, match):
    with pytest.raises(ValueError, match=match):
        evolve(axes, b=0.1, c=0.01)


def test_bad_support_function_shape():
    with pytest.raises(ValueError, match="support must be"):
        evolve(support=lambda n: np.ones(5), b=0.1, c=0.01, degree=8)
    with pytest.raises(ValueError, match="support"):
        evolve((1.0, 1.0, 1.0), support=lambda n: n[0] * 0 + 1, b=0.1, c=0.01, degree=8)


def test_convexity_error_class_is_exported():
    assert issubclass(ConvexityLostError, RuntimeError)


# ---------------------------------------------------------------- eq (Bloore2)
def test_bloore_sphere_stability_threshold_from_the_pde():
    """Eq (Bloore2): a sphere abraded by spheres of radius r is stable iff R / r < 3 (degree 2);
    linear theory gives 9 for degree 3. Measured from the PDE's right-hand side by bisection."""
    from beachsim.pde.repro import bloore
    assert bloore(2)["critical_R_over_r"] == pytest.approx(3.0, abs=1e-3)      # O(eps) = 1e-4 shift
    assert bloore(3)["critical_R_over_r"] == pytest.approx(9.0, abs=1e-3)
