"""Bounded work per step and no silent NaN (issue 26, findings 4 and 5).

* the sand field's sub-steps are bounded at validation by the step budget
  (``beachsim.beach.engine.budget.STEP_CELL_UPDATES``), with a message naming the key and its largest value;
* the abrasion kernel runs in calls of a bounded number of sub-steps, so a stop request ends a long step
  (checked with a timeout thread, not a timed assertion), and the split changes no number;
* an output record holding NaN where its variable may not stops the run with an error naming the variable,
  and the partial file says ``run_status = "failed: ..."``.
"""
import re
import threading

import numpy as np
import pytest
import xarray as xr

import testkit
from beachsim.beach import Beach, Process, Variable
from beachsim.beach.engine.budget import STEP_CELL_UPDATES, StepInterrupted
from beachsim.beach.engine.diagnostics import NonFiniteOutput
from beachsim.beach.processes import abrasion
from beachsim.config.keys import Key
from beachsim.scenes import ScenarioError
from beachsim.scenes.load import load_scene


# ---------------------------------------------------------------------------------------------- sand budget
@pytest.mark.parametrize("key, value", [("sand.diffusivity", "1e14"), ("sand.drift_speed", "1e14"),
                                        ("sand.diffusivity", "1e300"), ("sand.diffusivity", "1e308")])
def test_sand_sub_steps_beyond_the_step_budget_are_refused_at_validation(key, value):
    """The values that hung for minutes in one kernel call (or made NaN) are refused, naming the key, the
    sub-steps needed, the budget and the largest value allowed for this dt and dx."""
    with pytest.raises(ScenarioError) as e:
        load_scene("sand_transport", [f"{key}={value}"])
    msg = str(e.value)
    assert f"{key}: " in msg and "sand sub-steps per step" in msg and "time.dt = 0.01" in msg
    assert f"allowed: at most {STEP_CELL_UPDATES // 30:.4g} sub-steps per step" in msg
    assert re.search(rf"{re.escape(key)} <= [0-9.e+]+ for these time.dt and dx", msg)


@pytest.mark.parametrize("key", ["sand.diffusivity", "sand.drift_speed"])
def test_the_largest_value_the_message_names_is_accepted(key):
    """The limit in the message is the boundary: just below it validates, twice it does not."""
    with pytest.raises(ScenarioError) as e:
        load_scene("sand_transport", [f"{key}=1e14"])
    limit = float(re.search(rf"{re.escape(key)} <= ([0-9.e+]+)", str(e.value)).group(1))
    assert load_scene("sand_transport", [f"{key}={0.999 * limit!r}"]).config["sand"][key.split(".")[1]] > 0
    with pytest.raises(ScenarioError):
        load_scene("sand_transport", [f"{key}={2 * limit!r}"])


def test_a_forcing_multiplies_the_sand_sub_steps(tmp_path):
    """A forced step advances the sand field by dt times the record's intensity: a storm 100 times the
    reference height (intensity 10^4) makes a diffusivity that is fine unforced too large."""
    rec = tmp_path / "waves.csv"
    rec.write_text("time,hs\n0,1.0\n0.1,100.0\n1.0,1000.0\n")  # the last row begins after the run
    sections = dict(processes=["abrasion", "sand", "forcing"],
                    forcing={"file": str(rec)}, sand={"diffusivity": 1e7})
    cfg = testkit.scene(testkit.TINY_BEACH, **sections)
    from beachsim.beach.memory import check_resources
    from beachsim.beach.schema import validate_config
    from beachsim.config.keys import ConfigError

    check_resources(validate_config(testkit.scene(cfg, processes=["abrasion", "sand"])), "s")
    with pytest.raises(ConfigError, match=r"sand.diffusivity: .*largest transport intensity 1e\+04"):
        check_resources(validate_config(cfg), "s")


# ---------------------------------------------------------------------------------------------- abrasion chunks
def test_abrasion_in_small_kernel_calls_gives_the_same_numbers(monkeypatch, small_beach):
    """One sub-step per stream and call (the step split into thousands of calls) changes no bit."""
    cfg = small_beach(processes=["transport", "abrasion", "supply"], abrasion={"lone_abrader": "twin"},
                      output={"snapshot_times": [0.1]})
    whole = Beach(cfg).run()
    monkeypatch.setattr(abrasion, "CHUNK_PAIR_SUBSTEPS", 1)
    split = Beach(cfg).run()
    for k in whole.variables:
        np.testing.assert_array_equal(whole[k].values, split[k].values, err_msg=k)
    assert whole.attrs["abrasion_pairs"] == split.attrs["abrasion_pairs"]


def test_a_stop_request_ends_a_step_of_millions_of_sub_steps(tmp_path):
    """abrasion.max_rel_change = 1e-9 with max_substeps = 1e7: one step takes minutes. A stop request 0.3 s
    into the step ends it at the next kernel call: the run raises StepInterrupted and the partial file says
    interrupted. The join's timeout (60 s) catches a run that ignores the request."""
    cfg = testkit.scene(testkit.TINY_BEACH, initial={"count": 2000}, time={"dt": 0.05, "t_end": 1.0},
                        abrasion={"max_rel_change": 1e-9, "max_substeps": 10 ** 7},
                        output={"snapshot_times": []})
    stop = threading.Event()
    out = tmp_path / "long.nc"
    result = {}

    class StopSoon:  # the request comes 0.3 s into the first step (not before it: that stops between steps)
        def before_step(self, driver, k, t):
            if k == 1:
                threading.Timer(0.3, stop.set).start()

    def run():
        try:
            result["status"] = Beach(cfg).run(out, stop=stop, hooks=[StopSoon()])
        except BaseException as e:  # noqa: BLE001 - what the thread ended with is the result
            result["error"] = e

    worker = threading.Thread(target=run, daemon=True)
    worker.start()
    worker.join(timeout=60.0)
    assert not worker.is_alive(), "the run ignored the stop request inside a long step"
    assert isinstance(result.get("error"), StepInterrupted), result
    assert "stop was requested inside the step" in str(result["error"])
    with xr.open_dataset(tmp_path / "long.partial.nc") as ds:
        assert ds.attrs["run_status"] == "interrupted" and ds.sizes["time"] == 1


# ---------------------------------------------------------------------------------------------- NaN
class Spoil(Process):
    """A faulty process: its per-cell output becomes NaN in cell 2 from ``spoil.at`` on."""

    name = "spoil"
    parameters = {"at": Key("float", 0.095, "time unit", "when the output turns NaN", lo=0.0)}
    operator = "transport"
    variables = (Variable("spoilt", "cell", "1", "a per-cell value", output=True),)
    writes = ("spoilt",)

    def step(self, state, t, dt):
        if t + dt >= self.params["at"]:
            state.cells["spoilt"][2] = np.nan


def test_a_nan_in_a_record_stops_the_run_and_marks_the_file_failed(tmp_path):
    """The record holding NaN is not written: the run fails naming the variable, the cell, the time and
    the process whose keys to check; the partial file keeps the earlier records and run_status failed."""
    cfg = testkit.scene(testkit.TINY_BEACH, processes=["transport", "abrasion", "spoil"],
                        output={"snapshot_times": []})
    out = tmp_path / "spoilt.nc"
    with pytest.raises(NonFiniteOutput) as e:
        Beach(cfg, processes={"spoil": Spoil}).run(out)
    msg = str(e.value)
    assert "'spoilt' is nan in cell 2" in msg and "t = 0.1" in msg and "process(es) spoil" in msg
    assert "[spoil]" in msg
    with xr.open_dataset(tmp_path / "spoilt.partial.nc") as ds:
        assert ds.attrs["run_status"].startswith("failed: the output 'spoilt' is nan")
        assert ds.sizes["time"] == 2 and np.isfinite(ds["spoilt"].values).all()  # t = 0 and 0.05 only


def test_a_nan_run_in_memory_is_refused_too(small_beach):
    with pytest.raises(NonFiniteOutput, match="'spoilt'"):
        Beach(small_beach(processes=["transport", "spoil"]), processes={"spoil": Spoil}).run()


def test_outputs_that_may_be_nan_pass():
    """An empty cell's mean length is NaN by declaration (can_be_nan): no error."""
    cfg = testkit.scene(testkit.TINY_BEACH, initial={"count": 1}, output={"snapshot_times": []})
    ds = Beach(cfg).run()
    assert np.isnan(ds.mean_length.values).any()


def test_a_forced_step_beyond_the_budget_is_an_error_not_a_hang(small_beach):
    """Validation bounds the scene's own steps; a clock a user's process provides could still ask for
    more: the sand step refuses it at once (before the kernel) rather than running for minutes."""
    b = Beach(small_beach(processes=["transport", "abrasion", "sand"]))
    _, procs, state = b._build()
    before = state.cells["sand_volume"].copy()
    with pytest.raises(ValueError, match=r"sand at t = 0.0: the \(forced\) step 1000000000000.0 needs 1e\+12 "
                                         r"sub-steps, more than"):
        procs["sand"].step(state, 0.0, 1e12)
    np.testing.assert_array_equal(state.cells["sand_volume"], before)
