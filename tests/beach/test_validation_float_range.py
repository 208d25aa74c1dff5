"""Values that validated and then made the run fail on a number float64 cannot hold (corpus of issue 26).

Each bound is derived from what the kernels compute (the comments at the checks say how):
the forced step ``dt * (H_s / H_ref)^p`` (forcing), the pair kernels' largest product, which
grows as ``sand_threshold^-4`` and with the erodibility ratio (abrasion, lithology).
"""
from __future__ import annotations

import copy
import math

import pytest

import testkit
from beachsim.beach import Beach
from beachsim.beach.schema import validate_config
from beachsim.config.keys import ConfigError


def _tiny(**sections):
    c = copy.deepcopy(testkit.TINY_BEACH)
    for k, v in sections.items():
        c[k] = v
    return c


def _forced(tmp_path, **forcing):
    rec = tmp_path / "w.csv"
    rec.write_text("time,hs\n0,1.0\n100,3.0\n200,0.0\n1000,5.0\n")
    return _tiny(processes=["transport", "abrasion", "forcing"], time={"dt": 10.0, "t_end": 300.0},
                 transport={"restoring_rate": 1e-5, "diffusivity": 1e-5}, output={"snapshot_times": []},
                 forcing={"file": str(rec), **forcing})


@pytest.mark.parametrize("forcing, key", [
    ({"reference_height": 1e-300}, "forcing.reference_height"),
    ({"reference_height": 5e-324}, "forcing.reference_height"),
    ({"transport_exponent": 1e300}, "forcing.transport_exponent"),
    ({"abrasion_exponent": 1e308}, "forcing.abrasion_exponent"),
])
def test_an_intensity_beyond_float64_names_the_forcing_key(tmp_path, forcing, key):
    with pytest.raises(ConfigError, match=rf"{key}: the \w+ intensity .* overflows float64; needs reference_height "
                                          r">= \S+ m at this exponent, or \w+_exponent <= \S+"):
        validate_config(_forced(tmp_path, **forcing), "s")


def test_the_forcing_bound_is_where_the_step_overflows(tmp_path):
    """The reference height named is the smallest whose forced step is finite (H_s max 5 m, dt 10 s, p = 2)."""
    ref_min = 5.0 * (10.0 / 1.7976931348623157e308) ** 0.5
    with pytest.raises(ConfigError, match=r"forcing\.reference_height: .*overflows float64"):
        validate_config(_forced(tmp_path, reference_height=ref_min * 0.99), "s")
    with pytest.raises(ConfigError) as e:  # finite: what refuses it is the null point's dt rule, not this bound
        validate_config(_forced(tmp_path, reference_height=ref_min * 1.01), "s")
    assert "time.dt: restoring_rate" in str(e.value) and "overflows" not in str(e.value)


@pytest.mark.parametrize("sand", [1e-300, 1e-100, 1e-78])
def test_a_sand_threshold_the_pair_rates_cannot_reach_is_refused(sand):
    with pytest.raises(ConfigError, match=r"pebbles\.sand_threshold: .* beyond float64 .*allowed: >= \S+ mm"):
        validate_config(_tiny(pebbles={"sand_threshold": sand}), "s")


def test_the_smallest_sand_threshold_is_allowed_and_below_it_refused():
    from beachsim.beach.processes.rate_range import largest_half_axis, smallest_sand_threshold

    c = validate_config(_tiny(), "s")
    s_min = smallest_sand_threshold(largest_half_axis(c))
    validate_config(_tiny(pebbles={"sand_threshold": s_min * 1.001}), "s")
    with pytest.raises(ConfigError, match="pebbles.sand_threshold"):
        validate_config(_tiny(pebbles={"sand_threshold": s_min * 0.999}), "s")


def test_a_tiny_sand_threshold_that_validates_fails_naming_the_threshold():
    """Above the float64 bound the run is followed or fails (exit 1) naming max_substeps and the threshold."""
    with pytest.raises(Exception, match=r"max_substeps .*pebbles\.sand_threshold = 1e-30 mm"):
        Beach(_tiny(pebbles={"sand_threshold": 1e-30})).run()


def _lith(erodibility):
    return _tiny(processes=["transport", "abrasion", "lithology"],
                 lithology={"names": ["hard", "soft"], "erodibility": erodibility, "density": [1.0, 1e300],
                            "initial_fractions": [0.5, 0.5]})


@pytest.mark.parametrize("erodibility", [[1e-300, 1e300], [1.0, 1e300], [5e-324, 1.0]])
def test_an_erodibility_ratio_beyond_float64_is_refused(erodibility):
    with pytest.raises(ConfigError, match=r"lithology\.erodibility: the ratio .* beyond float64; allowed: a ratio "
                                          r"<= 1e\d+"):
        validate_config(_lith(erodibility), "s")


def test_the_erodibility_bound_is_the_named_one():
    from beachsim.beach.processes.rate_range import largest_half_axis, smallest_sand_threshold

    c = validate_config(_tiny(), "s")
    s_min = smallest_sand_threshold(largest_half_axis(c))
    # the ratio at which the threshold's bound reaches the scene's threshold (1 mm)
    log_max = 4.0 * math.log(1.0 / s_min)
    validate_config(_lith([1.0, math.exp(log_max - 0.01)]), "s")
    with pytest.raises(ConfigError, match="lithology.erodibility"):
        validate_config(_lith([1.0, math.exp(log_max + 0.01)]), "s")
