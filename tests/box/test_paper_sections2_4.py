"""The paper's claims in sections 2-4, checked against the implemented equations.

Each test is one row of docs/paper_reproduction.md.
"""
import math

import numpy as np
import pytest
from hypothesis import given, strategies as st

from beachsim.box import flows
from beachsim.box.analysis import (
    bracketing_collisional, bracketing_friction, component_slopes, friction_slopes,
    loitering_sizes, paper_attractivity_criterion, self_dual_field, self_dual_slope,
    sphere_attractive, sphere_loitering_size,
)
from beachsim.box.collisional import abrader_coefficients, collisional_rates_y

# interior of the Zingg triangle, away from the edges where slopes are 0/0
interior = st.tuples(st.floats(0.02, 0.98), st.floats(0.02, 0.98)).filter(
    lambda p: p[0] < p[1] - 1e-3).map(lambda p: (p[0], p[1]))


# ------------------------------------------------------------------ section 2
@given(interior)
def test_bracket1_component_slopes(p):
    """eq (bracket1): y'M < y'E < y'G < y2/y1 in the interior, so (neccond_collision) holds."""
    y1, y2 = p
    e, m, g = component_slopes(y1, y2)
    assert m < e < g < y2 / y1
    assert bracketing_collisional(y1, y2) < 0


@given(interior)
def test_component_slopes_match_printed_closed_forms(p):
    """eq (component_flows); the printed y'M denominator 'F_1^E' must read F_1^M."""
    y1, y2 = p
    e, m, g = component_slopes(y1, y2)
    assert e == pytest.approx((y2 - 1) / (y1 - 1), rel=1e-12)
    assert m == pytest.approx(y1 * (y2 ** 2 - 1) / (y2 * (y1 ** 2 - 1)), rel=1e-12)
    assert g == pytest.approx(y2 * (y2 ** 3 - 1) / (y1 * (y1 ** 3 - 1)), rel=1e-12)


@pytest.mark.parametrize("b, c", [(0.5, 0.25), (0.1, 0.01), (1.0, 0.3), (0.4, 0.0)])
def test_loitering_sizes_at_sphere(b, c):
    """Both loitering surfaces reach b + sqrt(b^2 + 3c) at S (exact, and as a limit)."""
    l1, l2 = loitering_sizes(1.0, 1.0, b, c)
    expect = b + math.sqrt(b * b + 3 * c)
    assert l1 == pytest.approx(expect, rel=1e-14) and l2 == pytest.approx(expect, rel=1e-14)
    # approaching S the roots of the unreduced quadratic (eq quadratic) converge to it
    eps = 1e-5
    y1, y2 = 1 - 2 * eps, 1 - eps
    for i, (yi, yj) in enumerate(((y1, y2), (y2, y1))):
        fe, fm, fg = yi - 1, (1 - yi ** 2) / (2 * yi), (1 - yi ** 3) / (yi * yj ** 2)
        roots = np.roots([fe, 2 * b * fm, c * fg])
        if c > 0:  # "two out of four roots strictly positive, two strictly negative"
            assert (roots > 0).sum() == 1 and (roots < 0).sum() == 1
        pos = roots[roots > 0].max()
        assert pos == pytest.approx(expect, rel=1e-4)  # O(eps) distance from S
        assert loitering_sizes(y1, y2, b, c)[i] == pytest.approx(pos, rel=1e-9)


@given(interior, st.floats(0.05, 2.0), st.floats(0.0, 1.0))
def test_loitering_surfaces_have_global_minimum_at_sphere(p, b, cfrac):
    c = cfrac * b * b
    lam = loitering_sizes(*p, b, c)
    assert min(lam) >= sphere_loitering_size(b, c) * (1 - 1e-12)


@given(interior, st.floats(0.05, 2.0), st.floats(0.0, 1.0), st.floats(0.2, 5.0))
def test_sign_of_shape_rates_flips_at_loitering_surfaces(p, b, cfrac, scale):
    """Above lambda_i the flow moves away from S (dy_i < 0), below towards S."""
    c = cfrac * b * b
    y1, y2 = p
    lam = loitering_sizes(y1, y2, b, c)
    for y3 in (lam[0] * 0.7 * scale, lam[0] * 1.3 * scale):
        dy1, _, _ = collisional_rates_y(y1, y2, y3, b, c)
        assert (dy1 < 0) == (y3 > lam[0])


@pytest.mark.parametrize("ratio", [0.5, 2.0, 2.9, 3.1, 4.0])
def test_bloore_R_over_r_below_3_from_box_equations(ratio):
    """Spherical abraders (z = (1, 1, r)): the sphere attracts iff R/r < 3 (eq Bloore2)."""
    r = 0.4
    R = ratio * r
    assert sphere_attractive(R, (1.0, 1.0, r)) == (ratio < 3)
    assert paper_attractivity_criterion(R, (1.0, 1.0, r)) == (ratio < 3)
    # and the flow itself: a nearly spherical pebble moves towards S iff R/r < 3
    b, c = abrader_coefficients(1.0, 1.0, r)
    dy1, dy2, _ = collisional_rates_y(0.999, 0.9995, R, b, c)
    assert (dy1 > 0 and dy2 > 0) == (ratio < 3)


def test_paper_loiterglobal_is_necessary_not_sufficient():
    """eq (loiterglobal) y3/z3 < z1+z2+1 is implied by the exact criterion, not the reverse.

    Flat abrader z = (0.1, 0.1, 1): the printed criterion admits y3 = 1.1, yet
    lambda(S) = b + sqrt(b^2 + 3c) = 1.008 < 1.1, and a near-spherical pebble
    integrated under the steady-state flow moves away from S.
    """
    z = (0.1, 0.1, 1.0)
    assert paper_attractivity_criterion(1.1, z)
    assert not sphere_attractive(1.1, z)
    ds = flows.steady_state((0.99, 0.995, 1.1), z, t_end=0.01)
    assert float(ds.y1[-1]) < 0.99 and float(ds.y2[-1]) < 0.995


@given(st.floats(0.02, 1.0), st.floats(0.02, 1.0), st.floats(0.1, 3.0))
def test_exact_criterion_implies_paper_criterion(a, bb, z3):
    z1, z2 = sorted((a, bb))
    b, c = abrader_coefficients(z1, z2, z3)
    y3 = 0.999 * float(sphere_loitering_size(b, c))
    assert paper_attractivity_criterion(y3, (z1, z2, z3))


def test_figure2_type_I_and_type_II():
    """Fig 2b: (0.278, 0.329, 1) with r = 0.5 is Type I; Fig 2c: (0.83, 0.91, 1) with r = 0.1 is Type II."""
    ds1 = flows.steady_state((0.278, 0.329, 1.0), (1.0, 1.0, 0.5))
    ds2 = flows.steady_state((0.83, 0.91, 1.0), (1.0, 1.0, 0.1))
    assert flows.trajectory_type(ds1) == "Type I"
    assert flows.trajectory_type(ds2) == "Type II"
    assert ds1.attrs["b0"] == pytest.approx(0.5) and ds1.attrs["c0"] == pytest.approx(0.25)
    assert ds2.attrs["b0"] == pytest.approx(0.1) and ds2.attrs["c0"] == pytest.approx(0.01)


def test_type_II_turns_at_the_loitering_surface():
    """At the turning point L1 of the loop dy1/dt = 0, i.e. y3 = lambda_1(y1, y2)."""
    t = np.linspace(0, 0.8, 40001)
    ds = flows.steady_state((0.83, 0.91, 1.0), (1.0, 1.0, 0.1), t_eval=t)
    for var, i in (("y1", 0), ("y2", 1)):
        k = flows.turning_points(ds, var)
        assert len(k) == 1
        k = int(k[0])
        lam = loitering_sizes(float(ds.y1[k]), float(ds.y2[k]), 0.1, 0.01)[i]
        # the extremum is located to one output interval, over which y3 moves by |dy3/dt| dt
        dy3 = abs(float(ds.y3[k + 1] - ds.y3[k]))
        assert abs(float(ds.y3[k]) - lam) <= 2 * dy3


@given(interior)
def test_self_dual_collisional_flow_moves_towards_sphere(p):
    """eq (selfdual_monoton): both ratios increase everywhere in the interior.

    Proof: G_i = (1 - y_i)(-1 + 2 f^b m_i + f^c g_i) with f^b = (y1 + y2 + 1)/3,
    m_i = (1 + y_i)/(2 y_i). For i = 1: 2 f^b m_1 >= (2 y1 + 1)(1 + y1)/(3 y1)
    = (2 y1^2 + 3 y1 + 1)/(3 y1) > 1; for i = 2: (y1 + y2 + 1)(1 + y2)/(3 y2) > (y2 + 1)^2/(3 y2) >= 4/3.
    With f^c g_i > 0 the bracket is positive, and 1 - y_i > 0 in the interior.
    """
    g1, g2 = self_dual_field(*p)
    assert g1 > 0 and g2 > 0


def test_self_dual_collisional_trajectories_are_type_I():
    rng = np.random.default_rng(1)
    for _ in range(5):
        y1, y2 = np.sort(rng.uniform(0.1, 0.95, 2))
        ds = flows.self_dual((y1, y2, 100.0))  # large start: more shape time before vanishing
        assert flows.trajectory_type(ds) == "Type I"


# ------------------------------------------------------------------ section 3
@given(interior)
def test_friction_directions(p):
    """eq (friction_direction): sliding slope 0, rolling slope y2/y1 (both laws)."""
    y1, y2 = p
    for law in ("friction10", "friction_multi"):
        s, r = friction_slopes(y1, y2, law)
        assert s == 0.0
        assert r == pytest.approx(y2 / y1, rel=1e-13)


@given(interior)
def test_neccond1_bracketing_with_friction(p):
    """eq (neccond1): 0 = y'S <= y'C <= y2/y1 <= y'R, hence (neccond) holds."""
    y1, y2 = p
    c = self_dual_slope(y1, y2)
    assert 0 <= c <= y2 / y1
    for law in ("friction10", "friction_multi"):
        assert bracketing_friction(y1, y2, law) < 0


@given(interior, st.sampled_from(["friction10", "friction_multi"]))
def test_critical_friction_is_positive_and_makes_a_fixed_point(p, law):
    y1, y2 = p
    nu_s, nu_r = flows.critical_friction(y1, y2, law)
    assert nu_s > 0 and nu_r > 0
    g = self_dual_field(y1, y2, nu_s, nu_r, law)
    assert max(abs(g[0]), abs(g[1])) < 1e-9 * (1 + nu_s + nu_r)


def _end_state(law, start):
    nu_s, nu_r = flows.critical_friction(0.5, 0.8, law)
    # shape time tau = int dt / y3 grows like ln(y3(0) / y3) / F3 (F3 ~ 5-10 here):
    # a large start (1e4 mm) down to the sand size gives tau ~ 2, many e-folds of the flow
    ds = flows.self_dual((*start, 1e4), nu_s=nu_s, nu_r=nu_r, law=law)
    return float(ds.y1[-1]), float(ds.y2[-1])


def _distance_after(law, start):
    y1, y2 = _end_state(law, start)
    return math.hypot(y1 - 0.5, y2 - 0.8)


def test_fixed_points_at_05_08_and_their_types():
    """Fig 5: friction10 gives a stable attractor, friction_multi a saddle, at (0.5, 0.8)."""
    ns10, nr10 = flows.critical_friction(0.5, 0.8, "friction10")
    nsm, nrm = flows.critical_friction(0.5, 0.8, "friction_multi")
    assert flows.classify_fixed_point(0.5, 0.8, ns10, nr10, "friction10") == "stable node"
    assert flows.classify_fixed_point(0.5, 0.8, nsm, nrm, "friction_multi") == "saddle"
    # the rolling coefficient is set by the y2 equation alone and is shared by both laws
    assert nr10 == pytest.approx(nrm, rel=1e-14)
    # dynamics agree with the linear classification: nearby starts converge / leave
    for start in ((0.45, 0.75), (0.55, 0.85), (0.45, 0.85)):
        assert _distance_after("friction10", start) < 1e-3
    # saddle: its stable manifold is nearly vertical (eigenvector ~ (0.2, 1)); starts to
    # its left flatten (y1 -> 0), starts to its right go to the sphere (Fig 5b). From 0.03
    # off the saddle, tau ~ 1.8 at the unstable rate 1.33 carries them > 0.2 away, each side.
    assert _end_state("friction_multi", (0.47, 0.78))[0] < 0.3
    assert _end_state("friction_multi", (0.53, 0.82))[0] > 0.7


@pytest.mark.parametrize("target", [(0.3, 0.5), (0.7, 0.9), (0.2, 0.9)])
def test_friction10_attractors_elsewhere_are_stable(target):
    """The paper: the fixed points of (cr) for (friction10) are stable attractors."""
    nu_s, nu_r = flows.critical_friction(*target, "friction10")
    assert flows.classify_fixed_point(*target, nu_s, nu_r, "friction10").startswith("stable")


def test_classify_rejects_non_fixed_points():
    with pytest.raises(ValueError, match="not a fixed point"):
        flows.classify_fixed_point(0.5, 0.8, 1.0, 1.0)
    with pytest.raises(ValueError, match="open Zingg triangle"):
        flows.critical_friction(0.5, 1.0)
    with pytest.raises(ValueError, match="law"):
        flows.critical_friction(0.5, 0.8, law="friction11")


def test_small_friction_suffices_near_the_sphere():
    """Section 4.3: arbitrarily small friction stabilises shapes near S (friction10).

    The critical coefficients vanish linearly with the distance to S; for the
    alternative law (friction_multi) they tend to O(1) values instead.
    """
    prev = None
    for eps in (1e-1, 1e-2, 1e-3):
        nu_s, nu_r = flows.critical_friction(1 - eps, 1 - eps / 2, "friction10")
        assert 0 < nu_s < 3 * eps and 0 < nu_r < 3 * eps
        assert flows.classify_fixed_point(1 - eps, 1 - eps / 2, nu_s, nu_r).startswith("stable")
        if prev is not None:
            assert nu_s / prev == pytest.approx(eps / (10 * eps), rel=0.15)
        prev = nu_s
    assert min(flows.critical_friction(1 - 1e-3, 1 - 5e-4, "friction_multi")) > 1.0


def test_chalk_experiment_coefficients():
    """Section 3.3: plastic balls of radius 0.9 mm give b = 0.9 mm, c = 0.81 mm^2."""
    b, c = abrader_coefficients(1.0, 1.0, 0.9)
    assert b == pytest.approx(0.9, rel=1e-15) and c == pytest.approx(0.81, rel=1e-15)
