"""A process written outside beachsim is a first-class citizen; every process changes only what it declares."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from beachsim import cli
from beachsim.beach import Beach, ConfigError, Process, check_writes, schema_markdown, step_order
from user_process_wind import Leaky, Wind

HERE = Path(__file__).resolve().parent
SPEC = f"{HERE / 'user_process_wind.py'}:Wind"
L = 30.0      # m, the default domain
T_END = 1.0   # time units
# pebbles start on the seaward half and travel half the domain by t_end: none reaches the berm crest,
# so every final position is the initial one plus speed * t_end exactly (up to the rounding of n additions)
SPEED = 0.5 * L / T_END


def _scene(speed, **extra):
    return {"seed": 4, "processes": ["wind"], "wind": {"speed": speed},
            "initial": {"count": 400, "x_max": 0.5 * L}, "time": {"dt": 0.01, "t_end": T_END}, **extra}


def test_user_process_runs_through_beach_with_its_own_section():
    still, moved = Beach(_scene(0.0), processes={"wind": Wind}), Beach(_scene(SPEED), processes={"wind": Wind})
    still.run()
    ds = moved.run()
    a, b = still.pebbles(), moved.pebbles()
    np.testing.assert_array_equal(a["pid"], b["pid"])
    n_steps = round(T_END / 0.01)
    np.testing.assert_allclose(b["x"] - a["x"], SPEED * T_END, rtol=0, atol=n_steps * 4e-16 * L)
    assert ds.attrs["wind_speed"] == SPEED and "wind" in ds.attrs["processes"].split()
    # the counts follow the positions: every pebble is now on the landward half
    assert int(ds["count"].isel(time=-1).sel(x=slice(0, 0.5 * L)).sum()) == 0


@pytest.mark.parametrize("value, why", [(-1.0, "below the allowed range"), ("fast", "must be a number")])
def test_user_parameter_is_validated_naming_the_key(value, why):
    with pytest.raises(ConfigError, match=rf"wind\.speed: .*{why}.*allowed: \[0, inf\)"):
        Beach(_scene(value), processes={"wind": Wind})
    with pytest.raises(ConfigError, match=r"wind\.sped: unknown key; did you mean 'wind\.speed'"):
        Beach({"processes": ["wind"], "wind": {"sped": 1.0}}, processes={"wind": Wind})


def test_without_the_class_the_scene_is_refused():
    with pytest.raises(ConfigError, match=r"processes: entry 0 \('wind'\) is not allowed"):
        Beach(_scene(SPEED))


def test_user_process_is_in_the_generated_schema():
    md = schema_markdown(processes={"wind": Wind})
    assert "### [wind]" in md and "| `wind.speed` | float | 0.0 | m per time unit | [0, inf) |" in md
    assert "[wind]" not in schema_markdown()


def test_cli_runs_validates_and_documents_a_user_process(tmp_path, capsys):
    scene = tmp_path / "windy.toml"
    scene.write_text(f'# a windy beach\nprocesses = ["transport", "wind"]\n[initial]\ncount = 300\n'
                     f'[wind]\nspeed = {SPEED}\n[time]\nt_end = 0.2\n')
    out = tmp_path / "windy.nc"
    assert cli.main(["run", str(scene), "--process", SPEC, "--out", str(out), "--quiet"]) == 0
    with xr.open_dataset(out) as ds:
        assert ds.attrs["processes"] == "transport wind" and ds.attrs["wind_speed"] == SPEED
    capsys.readouterr()
    assert cli.main(["run", str(scene), "--process", SPEC, "--set", "wind.speed=-1", "--out",
                     str(tmp_path / "bad.nc"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "wind.speed" in err and "-1" in err and "[0, inf)" in err and not (tmp_path / "bad.nc").exists()
    assert cli.main(["run", str(scene), "--out", str(tmp_path / "none.nc"), "--quiet"]) == 2
    assert "'wind'" in capsys.readouterr().err
    assert cli.main(["schema", "--process", SPEC]) == 0
    assert "`wind.speed`" in capsys.readouterr().out
    assert cli.main(["validate", str(scene), "--process", "no_such_module:Wind"]) == 2
    assert "cannot import module 'no_such_module'" in capsys.readouterr().err


def _built(processes, extra=None, **scene):
    b = Beach({"seed": 2, "processes": processes, "initial": {"count": 500}, "supply": {"rate": 2000.0},
               "output": {"snapshot_times": [0.05]}, "time": {"dt": 0.02}, **scene}, processes=extra)
    return b._build()


def test_every_shipped_process_writes_only_what_it_declares():
    # diffusivity 50 m^2 per time unit: a step of 0.02 spreads a pebble by sqrt(2 D dt) = 1.4 m, so the
    # supplied pebbles (seaward cell, 1 m) cross x = 0 within three steps
    ctx, procs, state = _built(["supply", "transport", "export", "abrasion", "friction"],
                               transport={"diffusivity": 50.0})
    seen = set()
    for _ in range(3):  # a few steps, so pebbles are exported, ground to sand and supplied
        for name in ("supply", "transport", "export", "abrasion"):
            seen |= check_writes(procs[name], state, 0.0, 0.02)
    assert {"x", "u1", "u3", "status", "sand_volume", "exported_count", "supplied_count", "tau"} <= seen


def test_an_undeclared_write_is_caught():
    ctx, procs, state = _built(["leaky"], {"leaky": Leaky})
    with pytest.raises(AssertionError, match=r"process 'leaky' changed \['u1'\]"):
        check_writes(procs["leaky"], state, 0.0, 0.01)


def test_step_order_follows_the_declarations():
    ctx, procs, state = _built(["wind", "export", "transport", "supply"], {"wind": Wind})
    assert [p.name for p in step_order(list(procs.values()))] == ["supply", "transport", "wind", "export"]

    class A(Process):
        name, after = "a", ("b",)

    class B(Process):
        name, after = "b", ("a",)

    with pytest.raises(ValueError, match="form a cycle"):
        step_order([A({}, ctx), B({}, ctx)])


def test_malformed_declarations_are_refused():
    class Reads(Process):
        name, reads = "reads", ("porosity",)

    class Clash(Process):
        name, section, parameters = "clash", "transport", {"k": Wind.parameters["speed"]}

    with pytest.raises(ValueError, match="'porosity'"):
        Beach({"processes": ["reads"]}, processes={"reads": Reads})
    with pytest.raises(ValueError, match="section 'transport' is already taken"):
        Beach({"processes": ["clash"]}, processes={"clash": Clash})
    with pytest.raises(ValueError, match="register it under its name"):
        Beach({"processes": ["gust"]}, processes={"gust": Wind})


def test_hooks_see_every_step_and_output_and_change_nothing():
    class Count:
        def __init__(self):
            self.before, self.after, self.outputs = [], [], []

        def before_step(self, driver, k, t):
            self.before.append(k)

        def after_step(self, driver, k, t):
            self.after.append((k, t))

        def at_output(self, driver, k, t, record):
            self.outputs.append((k, record["total_count"]))

    scene = {"seed": 3, "initial": {"count": 300}, "time": {"dt": 0.01, "t_end": 0.1, "output_every": 4}}
    plain = Beach(scene).run()
    hook = Count()
    ds = Beach(scene).run(hooks=[hook])
    n = 10
    assert hook.before == list(range(1, n + 1)) and [k for k, _ in hook.after] == hook.before
    assert hook.after[-1][1] == pytest.approx(0.1)
    assert [k for k, _ in hook.outputs] == [0, 4, 8, 10]
    assert [c for _, c in hook.outputs] == [int(v) for v in ds.total_count.values]
    xr.testing.assert_identical(ds.drop_attrs(), plain.drop_attrs())
    with pytest.raises(TypeError, match="a hook needs at least one"):
        Beach(scene).run(hooks=[object()])


def test_user_streams_are_reproducible_and_independent():
    ctx, _, _ = _built(["transport"])
    ctx2, _, _ = _built(["transport"])
    a, b = ctx.rng("wind").random(4), ctx2.rng("wind").random(4)
    np.testing.assert_array_equal(a, b)
    assert not np.allclose(ctx.rng("gust").random(4), ctx2.rng("wind").random(4))
