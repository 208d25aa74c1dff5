"""Resume is right by construction: a run stopped after any step, step 0 included, resumes to the data of a
straight run (issue 26, finding 1: a stop before the first step used to write t = 0 and its snapshot twice)."""
from __future__ import annotations

import pytest

from beachsim.beach import Beach, resume
from beachsim.beach.engine.driver import Driver
from beachsim.beach.engine.output_files import OutputPaths
from testkit import SMALL_BEACH, assert_same_data, scene, stop_after

#: 9 steps, output every 2 (so the last step is an output off the grid) and snapshots at 0, between
#: outputs and at the end: every kind of record a stop can fall next to
CFG = scene(SMALL_BEACH, title="every step", initial={"count": 120}, supply={"rate": 300.0},
            processes=["transport", "abrasion", "supply"],
            time={"t_end": 0.09, "output_every": 2}, output={"snapshot_times": [0.0, 0.03, 0.09]})


@pytest.fixture(scope="module")
def straight():
    return Beach(CFG).run()


@pytest.mark.parametrize("k", range(Driver.steps_of(Beach(CFG).config)))
def test_a_stop_after_any_step_resumes_to_a_straight_run(tmp_path, straight, k):
    out = tmp_path / "run.nc"
    part = Beach(CFG).run(out, stop=stop_after(k), checkpoint_seconds=None, load=True)
    assert part.attrs["run_status"] == "interrupted" and part.attrs["steps_done"] == k
    assert part.sizes["time"] == Driver.records_through(k, 2, 9)
    assert OutputPaths(out).checkpoint.is_file()
    ds = resume(out)
    assert ds.attrs["run_status"] == "completed"
    assert ds.sizes["time"] == straight.sizes["time"] == 6 and ds.sizes["snapshot"] == 3
    assert_same_data(straight, ds, bounds_as_coords=True)


def test_records_through_counts_the_records_of_a_run():
    # outputs at 0, 2, 4, 6, 8 and the last step 9
    assert [Driver.records_through(k, 2, 9) for k in range(10)] == [1, 1, 2, 2, 3, 3, 4, 4, 5, 6]
    assert Driver.records_through(9, 3, 9) == 4  # the last step on the grid: no extra record


def test_a_writer_that_does_not_hold_the_records_of_the_step_is_refused(tmp_path):
    b = Beach(CFG)
    b.run(tmp_path / "a.nc", stop=stop_after(3), checkpoint_seconds=None)
    from beachsim.beach.engine.writer import MemoryWriter

    class Short(MemoryWriter):
        pass
    drv = b._driver
    w = Short(drv.diagnostics.grid, drv.diagnostics.outputs, {}, True, drv.diagnostics.snapshots)
    drv.writer = w
    with pytest.raises(RuntimeError, match="holds 0 output records; after step 3 a run holds 2"):
        drv.run(start=3)
