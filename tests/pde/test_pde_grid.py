"""beachsim.pde grid, transforms, point evaluation and static geometry (no time stepping)."""
import numpy as np
import pytest

from beachsim.pde import points
from beachsim.pde.radial import RadialRep
from beachsim.pde.sphere_grid import SphereGrid
from beachsim.pde.support import SupportRep

AXES = np.array([0.5, 0.7, 1.0])   # a generic ellipsoid, mm


def _poly(x):
    """A degree-3 polynomial on the sphere (band-limited: represented exactly from L = 3)."""
    return x[0] + 2 * x[1] ** 2 + x[0] * x[2] + x[2] ** 3 + 0.3 * x[0] * x[1] * x[2]


def _poly_theta_phi(t, p):
    return _poly(np.array([np.sin(t) * np.cos(p), np.sin(t) * np.sin(p), np.cos(t) + 0 * p]))


def _ellipsoid_h(x, a=AXES):
    return np.sqrt((a[0] * x[0]) ** 2 + (a[1] * x[1]) ** 2 + (a[2] * x[2]) ** 2)


def _ellipsoid_r(x, a=AXES):
    return 1.0 / np.sqrt((x[0] / a[0]) ** 2 + (x[1] / a[1]) ** 2 + (x[2] / a[2]) ** 2)


def test_grid_layout_and_quadrature():
    g = SphereGrid(16)
    assert g.ntheta == 26 and g.nphi == 52          # ceil(1.5 L) + 2 latitudes, padded for products
    assert np.all(np.diff(g.theta) > 0)
    assert g.integrate(np.ones((g.ntheta, g.nphi))) == pytest.approx(4 * np.pi, rel=1e-14)
    # int z^2 = 4 pi / 3 exactly by Gauss-Legendre
    assert g.integrate(g.xyz[2] ** 2) == pytest.approx(4 * np.pi / 3, rel=1e-14)
    np.testing.assert_allclose(np.sum(g.xyz ** 2, axis=0), 1.0, rtol=1e-15)


def test_round_trip_is_exact_for_band_limited_fields():
    g = SphereGrid(12)
    rng = np.random.default_rng(1)
    alm = rng.normal(size=g.nalm) + 1j * rng.normal(size=g.nalm)
    alm[g.m == 0] = alm[g.m == 0].real           # real field
    np.testing.assert_allclose(g.analysis(g.synthesis(alm)), alm, atol=1e-12)


def test_derivative_conventions_against_finite_differences():
    """Gradient (f_t, f_p / sin t) and Hessian (Lap, H_tt - H_pp, 2 H_tp) in the frame (e_t, e_p)."""
    g = SphereGrid(8)
    alm = g.from_function(_poly)
    T, P = np.meshgrid(g.theta, g.phi, indexing="ij")
    e = 1e-4
    f = _poly_theta_phi(T, P)
    ft = (_poly_theta_phi(T + e, P) - _poly_theta_phi(T - e, P)) / (2 * e)
    fp = (_poly_theta_phi(T, P + e) - _poly_theta_phi(T, P - e)) / (2 * e)
    ftt = (_poly_theta_phi(T + e, P) - 2 * f + _poly_theta_phi(T - e, P)) / e ** 2
    fpp = (_poly_theta_phi(T, P + e) - 2 * f + _poly_theta_phi(T, P - e)) / e ** 2
    ftp = (_poly_theta_phi(T + e, P + e) - _poly_theta_phi(T + e, P - e) - _poly_theta_phi(T - e, P + e)
           + _poly_theta_phi(T - e, P - e)) / (4 * e * e)
    S, C = np.sin(T), np.cos(T)
    htt, htp, hpp = ftt, ftp / S - C / S ** 2 * fp, fpp / S ** 2 + C / S * ft
    grad = g.gradient(alm)
    lap, q, u = g.hessian(alm)
    # central differences with e = 1e-4: error ~ e^2 f''' ~ 1e-7 (divided by sin^2 near the poles)
    np.testing.assert_allclose(grad[0], ft, atol=1e-6)
    np.testing.assert_allclose(grad[1], fp / S, atol=1e-6)
    np.testing.assert_allclose(lap, htt + hpp, atol=2e-5)
    np.testing.assert_allclose(q, htt - hpp, atol=2e-5)
    np.testing.assert_allclose(u, 2 * htp, atol=2e-5)


def test_point_evaluation_matches_the_field_everywhere_including_poles():
    g = SphereGrid(10)
    alm = g.from_function(_poly)
    rng = np.random.default_rng(2)
    pts = rng.normal(size=(40, 3))
    pts /= np.linalg.norm(pts, axis=1)[:, None]
    pts[:2] = [[0, 0, 1], [0, 0, -1]]
    np.testing.assert_allclose(points.sh_eval_points(alm, g.lmax, pts), _poly(pts.T), atol=1e-13)


@pytest.mark.parametrize("rep_cls", [SupportRep, RadialRep])
def test_ellipsoid_curvature_converges_spectrally(rep_cls):
    """K = h^4 / (a^2 b^2 c^2) (support form), H = (a^2 + b^2 + c^2 - |x|^2) h^3 / (2 a^2 b^2 c^2)."""
    errs = []
    for L in (8, 16, 24, 32):
        g = SphereGrid(L)
        rep = rep_cls(g, 0.1, 0.01)
        alm = rep.initial_from_semi_axes(AXES)
        hm, k = rep.curvatures(alm)
        if rep_cls is SupportRep:
            n = g.xyz                                   # grid points are normals
            h = _ellipsoid_h(n)
            x = AXES[:, None, None] ** 2 * n / h        # the surface point with normal n
        else:
            x = _ellipsoid_r(g.xyz) * g.xyz             # grid points are directions from the centre
            h = 1.0 / np.sqrt(np.sum((x / AXES[:, None, None] ** 2) ** 2, axis=0))
        p2 = np.prod(AXES) ** 2
        k_ex = h ** 4 / p2
        h_ex = (np.sum(AXES ** 2) - np.sum(x ** 2, axis=0)) * h ** 3 / (2 * p2)
        errs.append(max(np.max(np.abs(k / k_ex - 1)), np.max(np.abs(hm / h_ex - 1))))
    errs = np.array(errs)
    # exponential convergence: every 8 degrees gain at least a factor 10 (a power law
    # L^-p would gain less and less: (32/24)^p); the radial function of the 1 : 2 ellipsoid
    # has its nearest complex singularity closer to the real sphere, so it converges more slowly
    gains = errs[:-1] / errs[1:]
    assert np.all(gains > 10), errs
    assert gains[-1] > 0.5 * gains[0], errs
    assert errs[-1] < (1e-6 if rep_cls is SupportRep else 5e-5), errs


def test_support_readout_volume_and_area_of_an_ellipsoid():
    g = SphereGrid(24)
    rep = SupportRep(g, 0.1, 0.01)
    alm = rep.initial_from_semi_axes(AXES)
    np.testing.assert_allclose(rep.widths(alm), AXES, rtol=1e-7)
    m = rep.measures(alm)
    assert m["volume"] == pytest.approx(4 / 3 * np.pi * np.prod(AXES), rel=1e-8)
    # smallest radius a^2 / c at the tips of the long axis (the poles, not grid points: the
    # nearest grid normal is ~0.06 rad away, where the radius is larger by O(0.06^2))
    assert AXES[0] ** 2 / AXES[2] < m["min_radius"] < AXES[0] ** 2 / AXES[2] * (1 + 5e-3)


def test_radial_extrema_support_values_and_volume():
    g = SphereGrid(24)
    rep = RadialRep(g, 0.1, 0.01)
    alm = rep.initial_from_semi_axes(AXES)
    rmap = g.synthesis(alm)
    rmin, rmax = points.distance_extrema(alm, g.lmax, rmap, g.xyz, 0.0, 0.0, 0.0)
    # refined off the grid: spectral accuracy, far better than the grid (spacing ~0.1 rad) would give
    assert rmin == pytest.approx(AXES[0], rel=1e-6) and rmax == pytest.approx(AXES[2], rel=1e-6)
    assert rmap.min() > AXES[0] * (1 + 1e-4)          # ... the grid alone misses the minimum
    np.testing.assert_allclose(rep.widths(alm), AXES, rtol=1e-6)
    vol, cen = rep.centroid(alm)
    assert vol == pytest.approx(4 / 3 * np.pi * np.prod(AXES), rel=1e-6)
    assert np.linalg.norm(cen) < 1e-12


def test_radial_from_support_and_recentring():
    g = SphereGrid(20)
    rep = RadialRep(g, 0.1, 0.01)
    shift = np.array([0.05, -0.03, 0.08])
    # the ellipsoid translated by `shift`: h(n) = h_E(n) + shift . n
    hmap = _ellipsoid_h(g.xyz) + np.tensordot(shift, g.xyz, axes=1)
    alm = rep.initial_from_support(hmap)
    _, cen = rep.centroid(alm)
    assert np.linalg.norm(cen) < 1e-8                 # re-centred on the centroid
    np.testing.assert_allclose(g.synthesis(alm), _ellipsoid_r(g.xyz), atol=2e-5)
    np.testing.assert_allclose(rep.widths(alm), AXES, rtol=2e-5)


def test_recentre_radial_of_a_sphere_is_exact():
    g = SphereGrid(8)
    alm = g.from_function(lambda x: np.ones(x.shape[1:]))
    c = np.array([0.1, 0.2, -0.15])
    r = points.recentre_radial(alm, g.lmax, g.synthesis(alm), g.xyz, *c)
    cw = np.tensordot(c, g.xyz, axes=1)
    exact = -cw + np.sqrt(cw ** 2 - c @ c + 1.0)      # |c + s w| = 1
    np.testing.assert_allclose(r, exact, atol=1e-12)


def test_degree_one_removal_and_tail_energy():
    g = SphereGrid(16)
    alm = g.from_function(lambda x: 1.0 + 0.2 * x[0] + 0.1 * x[2] ** 2)
    assert np.all(g.zero_degree_one(alm)[g.l == 1] == 0)
    assert g.tail_energy(alm) < 1e-14                 # degree 2 only
    sharp = SupportRep(SphereGrid(8), 0.1, 0.01).initial_from_semi_axes([0.25, 0.3, 1.0])
    smooth = SupportRep(SphereGrid(8), 0.1, 0.01).initial_from_semi_axes([0.8, 0.9, 1.0])
    assert SphereGrid(8).tail_energy(sharp) > 100 * SphereGrid(8).tail_energy(smooth)


def test_grid_rejects_bad_degree():
    with pytest.raises(ValueError, match="degree"):
        SphereGrid(2)
    with pytest.raises(ValueError, match="too small"):
        SphereGrid(16, ntheta=10)


def test_radial_rhs_reports_lost_star_shape_and_convexity():
    from beachsim.pde.status import ST_NONCONVEX, ST_NOT_STAR
    from beachsim.pde.stepping import _failure
    from beachsim.pde.status import ConvexityLostError, StarShapeLostError
    g = SphereGrid(12)
    rep = RadialRep(g, 0.1, 0.01)
    n_, info = rep.rhs(g.from_function(lambda x: 0.2 + x[2]))     # r < 0 below z = -0.2
    assert n_ is None and info.status == ST_NOT_STAR
    assert isinstance(_failure(info, 0.1, 1e-3, "radial"), StarShapeLostError)
    # a peanut: star-shaped but with a saddle (negative Gauss curvature) at the waist
    n_, info = rep.rhs(g.from_function(lambda x: 1.0 + 0.6 * x[2] ** 2))
    assert n_ is None and info.status == ST_NONCONVEX
    err = _failure(info, 0.1, 1e-3, "radial")
    assert isinstance(err, ConvexityLostError) and "not positive" in str(err)
