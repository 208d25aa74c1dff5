"""Frictional PDE (eqs friction10, friction_multi with finite n) against the box-equation limit."""
import numpy as np
import pytest
from hypothesis import given, strategies as st

from beachsim.box import flows
from beachsim.box.collisional import collisional_rates_u
from beachsim.box.friction import FRICTION_LAWS, friction_rates_u
from beachsim.pde import ConvexityLostError, SphereGrid, evolve
from beachsim.pde.laws import friction_speed
from beachsim.pde.points import sh_eval
from beachsim.pde.radial import RadialRep

ELL = (0.6, 0.8, 1.0)
B, C = 0.5, 0.25            # spherical abrader of radius 0.5
Z = (1.0, 1.0, 0.5)


@pytest.mark.parametrize("law", ["friction10", "friction_multi"])
def test_laws_tend_to_the_box_limit_at_the_vertices(law):
    """At R = u_i, R_min = u1, R_max = u3 the PDE speed tends to the box speed as n -> infinity."""
    code = FRICTION_LAWS[law]
    for u in ((0.3, 0.5, 1.0), (0.6, 0.8, 1.0), (0.2, 0.9, 1.3)):
        box = -np.array(friction_rates_u(code, *u, 0.7, 1.3))
        for n, tol in ((200.0, 1e-9), (30.0, None)):
            pde = np.array([friction_speed(code, ui, u[0], u[2], 0.7, 1.3, n) for ui in u])
            y1, y2 = u[0] / u[2], u[1] / u[2]
            # the corrections are O(y1^n), O((y1/y2)^n), O(y2^n) times at most 2 nu / y1
            bound = 2 * 1.3 / y1 * max(y1 ** n, (y1 / y2) ** n, y2 ** n) + 1e-12
            np.testing.assert_allclose(pde, box, atol=tol if tol else bound)


@given(st.floats(1.0, 3.0), st.floats(1.0, 60.0), st.sampled_from(["friction10", "friction_multi"]))
def test_laws_meet_the_sliding_and_rolling_assumptions(rmax_over_rmin, n, law):
    """Eq (slidingassumption): the sliding speed decreases with R; eq (rollingassumption):
    rolling is >= 0 at R_min, 0 at R_max and not larger at either end than inside."""
    code = FRICTION_LAWS[law]
    rmin, rmax = 1.0, rmax_over_rmin
    R = np.linspace(rmin, rmax, 201)
    slide = np.array([friction_speed(code, r, rmin, rmax, 1.0, 0.0, n) for r in R])
    roll = np.array([friction_speed(code, r, rmin, rmax, 0.0, 1.0, n) for r in R])
    assert np.all(np.diff(slide) <= 1e-15)
    assert roll[0] >= 0 and abs(roll[-1]) < 1e-12
    assert roll.max() >= max(roll[0], roll[-1])
    assert np.all(slide >= 0) and np.all(roll >= -1e-15)


@pytest.mark.parametrize("law", ["friction10", "friction_multi"])
def test_initial_vertex_speeds_with_friction(law):
    """t = 0, ellipsoid: PDE vertex speeds = collisional box speeds + the law at finite n, and
    within O(y^n) of the box equations' friction limit."""
    code = FRICTION_LAWS[law]
    nu_s, nu_r, n = 0.7, 1.1, 30.0
    g = SphereGrid(32)
    rep = RadialRep(g, B, C, law=code, nu_s=nu_s, nu_r=nu_r, n=n)
    alm = rep.initial_from_semi_axes(ELL)
    dalm, _ = rep.rhs(alm)
    du = np.array([sh_eval(dalm, g.lmax, *e) for e in np.eye(3)])
    coll = np.array(collisional_rates_u(*ELL, B, C))
    fin = np.array([friction_speed(code, ui, ELL[0], ELL[2], nu_s, nu_r, n) for ui in ELL])
    # R_min, R_max are refined off the grid, so r1^-n is exact to the spectral error (~1e-6 at L = 32)
    np.testing.assert_allclose(du, coll - fin, rtol=2e-5)
    limit = coll + np.array(friction_rates_u(code, *ELL, nu_s, nu_r))
    y1, y2 = ELL[0] / ELL[2], ELL[1] / ELL[2]
    bound = 2 * (nu_s + nu_r) / y1 * max(y1 ** n, (y1 / y2) ** n, y2 ** n)   # as in the law test
    assert np.max(np.abs(du - limit)) < 2e-5 + bound


@pytest.fixture(scope="module")
def directions():
    """Frictional displacement (friction run minus collisional run) in the (y1, y2) plane."""
    T = np.linspace(0.005, 0.04, 8)
    kw = dict(t_eval=T, rtol=1e-11, atol=1e-13)
    box0 = flows.steady_state(ELL, Z, **kw).sel(time=T)
    pde0 = evolve(ELL, b=B, c=C, degree=24, t_eval=T, t_end=T[-1], stop_fraction=None,
                  representation="radial", dt_factor=0.02)
    out = {}
    for law in ("friction10", "friction_multi"):
        for kind, (nu_s, nu_r) in (("sliding", (1.0, 0.0)), ("rolling", (0.0, 1.0))):
            box = flows.steady_state(ELL, Z, nu_s=nu_s, nu_r=nu_r, law=law, **kw).sel(time=T)
            pde = evolve(ELL, b=B, c=C, nu_s=nu_s, nu_r=nu_r, law=law, n=20, degree=24, t_eval=T,
                         t_end=T[-1], stop_fraction=None, dt_factor=0.02)
            db = np.stack([(box.y1 - box0.y1).values, (box.y2 - box0.y2).values])
            dp = np.stack([(pde.y1 - pde0.y1).sel(time=T).values, (pde.y2 - pde0.y2).sel(time=T).values])
            out[law, kind] = db, dp
    return out


@pytest.mark.parametrize("law", ["friction10", "friction_multi"])
@pytest.mark.parametrize("kind", ["sliding", "rolling"])
def test_frictional_directions_match_the_box_limit(directions, law, kind):
    db, dp = directions[law, kind]
    for d in (db, dp):
        assert np.all(d[0] < 0)                                   # both make the pebble flatter
        if kind == "sliding":
            assert np.all(np.abs(d[1]) < 0.15 * np.abs(d[0]))     # sliding: y2 hardly moves
        else:
            assert np.all(d[1] < 0)                               # rolling: y2 falls too
    ang = np.degrees(np.abs(np.angle((dp[0] + 1j * dp[1]) / (db[0] + 1j * db[1]))))
    assert np.all(ang < 10), ang
    ratio = np.hypot(*dp) / np.hypot(*db)
    # the PDE's effect starts at the box rate and then falls behind: with finite n the sliding
    # (rolling) speed is spread over the flattened face instead of acting at one vertex
    assert 0.8 < ratio[0] <= 1.05 and np.all(ratio > 0.3) and np.all(np.diff(ratio) < 0), ratio


def test_sliding_with_weak_collisions_loses_convexity():
    """With b, c small the flattened face is dug out (eq slidingassumption): a clear error."""
    kw = dict(b=0.1, c=0.01, nu_s=1.0, law="friction10", n=20, degree=24, t_end=0.2, stop_fraction=None)
    with pytest.raises(ConvexityLostError, match="Sliding friction"):
        evolve(ELL, **kw)
    ds = evolve(ELL, on_failure="stop", **kw)
    assert ds.attrs["status"] == "convexity_lost" and "radius of curvature" in ds.attrs["message"]
    assert 0 < ds.time.values[-1] < 0.2
    # the face nearest the centroid became flat before failing: its radius grew without bound
    assert ds.y1.values[-1] < ds.y1.values[0]
