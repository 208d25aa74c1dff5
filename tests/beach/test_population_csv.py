"""initial.from_csv / supply.from_csv: a run starts from (or is supplied with) measured pebbles."""
from __future__ import annotations

import numpy as np
import pytest

from beachsim.beach import Beach
from beachsim.beach.schema import validate_config
from beachsim.config.keys import ConfigError

ROWS = [(60.0, 40.0, 20.0, 2.5), (30.0, 24.0, 12.0, 7.5), (90.0, 80.0, 30.0, 5.0)]


def _csv(tmp_path, rows=ROWS, name="field.csv"):
    p = tmp_path / name
    p.write_text("long_mm,intermediate_mm,short_mm,x_m\n" + "".join(f"{a},{b},{c},{x}\n" for a, b, c, x in rows))
    return str(p)


def test_initial_population_is_resampled_from_the_rows(tmp_path):
    scene = {"processes": ["transport"], "domain": {"length": 10.0, "n_cells": 4},
             "initial": {"count": 300, "from_csv": _csv(tmp_path)}, "transport": {"diffusivity": 0.0,
                                                                                    "restoring_rate": 0.0},
             "time": {"dt": 0.1, "t_end": 0.1}}
    b = Beach(scene)
    b.run()
    p = b.pebbles()
    got = {(2 * a, 2 * m, 2 * c, x) for a, m, c, x in zip(p["u3"], p["u2"], p["u1"], p["x"])}
    # no drift, no diffusion: every pebble is a row of the file, at its station
    assert got <= set(ROWS) and len(got) == len(ROWS) and p["x"].size == 300


def test_same_seed_same_population_and_rows_below_sand_dropped(tmp_path):
    rows = ROWS + [(10.0, 5.0, 1.0, 1.0)]  # short / 2 = 0.5 mm < the default 1 mm sand threshold
    scene = {"processes": ["transport"], "initial": {"count": 200, "from_csv": _csv(tmp_path, rows)},
             "domain": {"length": 10.0, "n_cells": 2}, "time": {"dt": 0.1, "t_end": 0.1}}
    a, b = Beach(scene), Beach(scene)
    a.run()
    b.run()
    np.testing.assert_array_equal(a.pebbles()["u1"], b.pebbles()["u1"])
    assert a.pebbles()["u1"].min() >= 1.0 - 1e-12  # the too-small row never appears


def test_supply_from_csv_uses_the_supply_positions(tmp_path):
    scene = {"processes": ["transport", "supply"], "domain": {"length": 10.0, "n_cells": 10},
             "initial": {"count": 0}, "supply": {"rate": 200.0, "from_csv": _csv(tmp_path)},
             "transport": {"diffusivity": 0.0, "restoring_rate": 0.0}, "time": {"dt": 0.1, "t_end": 0.5}}
    b = Beach(scene)
    b.run()
    p = b.pebbles()
    assert p["x"].size > 0 and p["x"].max() <= 1.0  # the seaward cell, not the stations of the file
    assert {2 * u for u in p["u3"]} <= {r[0] for r in ROWS}


@pytest.mark.parametrize("rows, needle", [
    ([(60.0, 70.0, 20.0, 1.0)], "row 2: axes must satisfy"),
    ([(60.0, 40.0, 20.0, 50.0)], "beyond domain.length"),
    ([(2.0, 1.5, 1.0, 1.0)], "below pebbles.sand_threshold"),
])
def test_bad_csv_is_a_scene_error_naming_the_key(tmp_path, rows, needle):
    with pytest.raises(ConfigError) as e:
        validate_config({"initial": {"from_csv": _csv(tmp_path, rows)}, "domain": {"length": 10.0}}, "s.toml")
    assert "initial.from_csv" in str(e.value) and needle in str(e.value)


def test_missing_file(tmp_path):
    with pytest.raises(ConfigError, match="initial.from_csv.*none.csv: no such file"):
        validate_config({"initial": {"from_csv": str(tmp_path / "none.csv")}}, "s.toml")
