"""What a run would fail on, validation refuses (issue 26, findings 13 and 14): populations the sampler
cannot draw (a sand threshold above the sizes, degenerate shapes), and snapshot times that would not be
written (after the run's end, or two in one step)."""
from __future__ import annotations

import pytest

from beachsim.beach import Beach, ConfigError
from testkit import TINY_BEACH, scene


@pytest.mark.parametrize("sections, key", [
    ({"pebbles": {"sand_threshold": 1000.0}}, "pebbles.sand_threshold"),
    ({"initial": {"length": 1e-300}}, "pebbles.sand_threshold"),
    ({"initial": {"shape_distribution": "fixed", "y1": 1e-300, "y2": 1e-300}}, "pebbles.sand_threshold"),
    ({"initial": {"y1": 0.99, "y2": 0.995, "shape_sd": 1.0, "length": 2.5}}, "initial."),
    ({"processes": ["transport", "abrasion", "supply"], "initial": {"count": 10},
      "supply": {"rate": 100.0, "length": 1.0}}, "pebbles.sand_threshold"),
])
def test_populations_the_sampler_would_fail_on_are_refused(sections, key):
    with pytest.raises(ConfigError, match=rf"{key}.*would fail"):
        Beach(scene(TINY_BEACH, **sections))


def test_a_population_that_samples_is_accepted():
    Beach(scene(TINY_BEACH, initial={"y1": 0.05, "y2": 0.1, "shape_sd": 0.2}))  # truncated, but most draws kept


def test_snapshot_times_after_the_end_are_a_warning():
    """Not an error: ``--set time.t_end=...`` shortens a scene without editing its snapshot list."""
    from beachsim.config.values import ConfigWarning

    with pytest.warns(ConfigWarning, match=r"output.snapshot_times: 1 time\(s\) after the run's end .* from 0.35"):
        Beach(scene(TINY_BEACH, output={"snapshot_times": [0.0, 0.1, 0.35]}))


def test_a_snapshot_time_given_twice_is_refused():
    with pytest.raises(ConfigError, match="output.snapshot_times: 0.1 is given twice"):
        Beach(scene(TINY_BEACH, output={"snapshot_times": [0.1, 0.1]}))


def test_two_snapshot_times_in_one_step_are_a_warning_and_one_snapshot():
    """A coarser ``time.dt`` (``--set``) may merge two times; the run goes on and says so."""
    from beachsim.config.values import ConfigWarning

    with pytest.warns(ConfigWarning, match=r"0.101 and 0.104 fall in one step \(step 11 of time.dt = 0.01"):
        b = Beach(scene(TINY_BEACH, output={"snapshot_times": [0.0, 0.101, 0.104]}))
    assert b.run().sizes["snapshot"] == 2


def test_every_accepted_snapshot_time_is_written():
    times = [0.0, 0.015, 0.021, 0.3]
    ds = Beach(scene(TINY_BEACH, output={"snapshot_times": times})).run()
    assert ds.sizes["snapshot"] == len(times)
