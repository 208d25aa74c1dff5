"""The memory estimate and the bounds checked before a run (issue 11)."""
from __future__ import annotations

import numpy as np
import pytest

from beachsim.beach import Beach, check_resources, estimate_memory
from beachsim.beach.memory import MAX_STEPS, available_memory
from beachsim.config.keys import ConfigError
from testkit import scene


BASE = {"processes": ["transport", "abrasion", "supply"], "domain": {"length": 6.0, "n_cells": 5},
        "initial": {"count": 3000, "length": 50.0}, "supply": {"rate": 4000.0},
        "time": {"dt": 0.01, "t_end": 0.3, "output_every": 10}, "output": {"length_bins": 8, "shape_bins": 6}}


def _cfg(**over):
    return Beach(scene(BASE, **over)).config


def _pebble_bytes(beach) -> int:
    st = beach.state
    b = sum(v.nbytes for v in vars(st).values() if isinstance(v, np.ndarray) and v.ndim and v.size > st.sand_volume.size)
    ab, tr = beach._driver.processes["abrasion"], beach._driver.processes["transport"]
    return b + ab._records.nbytes + ab._idx.nbytes + tr._ln_memo.nbytes + tr._u3_memo.nbytes


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_estimate_bounds_the_pebble_arrays_a_run_allocates(seed):
    cfg = _cfg(seed=seed)
    b = Beach(cfg)
    b.run()
    got = _pebble_bytes(b)
    est = estimate_memory(cfg).parts["pebble arrays"][0]
    # the estimate allows for the growth of the arrays (x1.5) and the cold slots' reuse (x2): an upper
    # bound within the factor 1.5 * 2 = 3 of what one growth step needs
    assert got <= est <= 4 * got


def test_per_cell_part_scales_with_cells_and_bins():
    a = estimate_memory(_cfg()).parts["output record"][0]
    b = estimate_memory(_cfg(domain={"n_cells": 10})).parts["output record"][0]
    c = estimate_memory(_cfg(output={"shape_bins": 12})).parts["output record"][0]
    assert b == pytest.approx(2 * a)
    assert c > 3 * a  # shape bins enter squared


def test_refusal_names_keys_estimate_and_available():
    cfg = _cfg()
    est = estimate_memory(cfg).total
    with pytest.raises(ConfigError, match=r"initial\.count: the run needs about .* but 1 KiB are available"):
        check_resources(cfg, "scene.toml", available=1024)
    assert check_resources(cfg, "scene.toml", available=int(2 * est)).total == est


def test_available_memory_is_known_here():
    a = available_memory()
    assert a is None or a > 0


def test_unbounded_work_is_refused():
    with pytest.raises(ConfigError, match=r"time\.dt: .* steps is more than float64 counts exactly"):
        check_resources(_cfg(time={"dt": 1e-300, "t_end": 1.0}), "s")
    ok = _cfg(time={"dt": 1.0 / MAX_STEPS * 0.5, "t_end": 0.5})
    check_resources(ok, "s", available=2 ** 62)  # exactly at the bound: accepted
    with pytest.raises(ConfigError, match=r"transport\.diffusivity: the random-walk step"):
        check_resources(_cfg(transport={"diffusivity": 1e308}), "s")
    with pytest.raises(ConfigError, match=r"initial\.length: pebbles up to"):
        check_resources(_cfg(initial={"length": 1e150}), "s")
