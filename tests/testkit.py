"""Plain helpers shared by the tests (importable as ``testkit``: ``tests/`` is on ``sys.path``
because ``tests/conftest.py`` lives there). The fixtures built on them are in ``conftest.py``.

A *scene* here is the dict form of a scene file (``Beach(cfg)``): sections are dicts, the
top-level keys (``seed``, ``processes``, ``title``) plain values. :func:`scene` builds a new one
from a base, so each test module states only the base it runs and the keys a test changes.
"""
from __future__ import annotations

import copy
import math

import numpy as np

#: the small beach of the engine tests (tests/beach/test_beach_run.py, test_sand.py): five cells,
#: drifting transport, a supply and a sand threshold, 20 steps
SMALL_BEACH = {"seed": 3, "processes": ["transport", "abrasion"], "domain": {"length": 5.0, "n_cells": 5},
               "initial": {"count": 300, "length": 40.0, "log_sd": 0.4},
               "transport": {"law": "uniform_drift", "diffusivity": 0.5, "drift_speed": 2.0,
                             "pivot_length": 60.0},
               "supply": {"rate": 500.0},
               "pebbles": {"sand_threshold": 2.0},
               "time": {"dt": 0.01, "t_end": 0.2, "output_every": 4, "splitting": "strang"}}

#: the tiny beach of the command-line and file tests: four cells of 2 m, 30 steps, small histograms
TINY_BEACH = {"title": "tiny", "seed": 8, "processes": ["transport", "abrasion"],
              "domain": {"length": 8.0, "n_cells": 4},
              "initial": {"count": 200, "length": 60.0},
              "time": {"dt": 0.01, "t_end": 0.3, "output_every": 5},
              "output": {"length_bins": 6, "shape_bins": 5, "snapshot_times": [0.0, 0.1, 0.2]}}

#: the friction section the tiny scenes use when they run friction
FRICTION10 = {"law": "friction10", "fixed_point": [0.5, 0.8]}

#: a section value that removes the key from the base (``scene(base, output={"snapshot_times": DROP})``)
class _Drop:
    def __deepcopy__(self, memo):
        return self

    def __repr__(self):
        return "DROP"


DROP = _Drop()


def scene(base: dict, **sections) -> dict:
    """A new scene dict: ``base`` copied, then each keyword applied in order.

    A dict value is merged into the section of that name key by key (a new section when the base
    has none); any other value replaces the key; :data:`DROP` removes it (also inside a section).
    ``base`` itself is never modified.
    """
    cfg = copy.deepcopy(base)
    for k, v in sections.items():
        if isinstance(v, dict):
            merged = {**cfg.get(k, {}), **copy.deepcopy(v)}
            cfg[k] = {kk: vv for kk, vv in merged.items() if vv is not DROP}
        elif v is DROP:
            cfg.pop(k, None)
        else:
            cfg[k] = copy.deepcopy(v)
    return cfg


def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    raise TypeError(f"no TOML form for {v!r}")


def toml_text(cfg: dict, comment: str | None = None) -> str:
    """The scene dict as a scene file: top-level keys first, then one ``[table]`` per section."""
    lines = [f"# {comment}"] if comment else []
    lines += [f"{k} = {_toml_value(v)}" for k, v in cfg.items() if not isinstance(v, dict)]
    for k, sec in cfg.items():
        if isinstance(sec, dict):
            lines += ["", f"[{k}]"] + [f"{kk} = {_toml_value(vv)}" for kk, vv in sec.items()]
    return "\n".join(lines) + "\n"


def tiny_toml(comment: str = "a tiny beach for the tests", **sections) -> str:
    """The text of the tiny beach scene file, :data:`TINY_BEACH` with ``sections`` applied."""
    return toml_text(scene(TINY_BEACH, **sections), comment)


def assert_same_data(a, b, *, bounds_as_coords: bool = False) -> None:
    """Every variable and coordinate of dataset ``a`` equal bit for bit in ``b`` (NaN where NaN).

    ``bounds_as_coords``: ``b`` was read with ``decode_coords="all"``, so the cell and bin bounds
    are coordinates there (the data variables must still be the same).
    """
    if bounds_as_coords:
        assert set(a.data_vars) <= set(b.variables) and set(b.data_vars) <= set(a.variables)
    else:
        assert set(a.variables) == set(b.variables)
    for v in a.variables:
        x, y = a[v].values, b[v].values
        assert x.shape == y.shape, v
        if x.dtype.kind == "f":
            assert np.array_equal(x.view(np.uint64), y.view(np.uint64)), v
        else:
            assert np.array_equal(x, y), v


def sigkill(proc, ready) -> int:
    """Wait until ``ready()`` (polled every 20 ms, at most 240 s), then SIGKILL the child ``proc``; its return code.

    The child must still be running when it is killed (a run that ended first proves nothing).
    """
    import os
    import signal
    import time

    try:
        deadline = time.monotonic() + 240
        while not ready() and time.monotonic() < deadline and proc.poll() is None:
            time.sleep(0.02)
        if proc.poll() is not None:
            raise AssertionError(f"the child ended (code {proc.returncode}) before it could be killed")
        os.kill(proc.pid, signal.SIGKILL)
        return proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait(timeout=30)


def stop_after(k: int):
    """A stop request (``Beach.run(stop=...)``) that turns true after ``k`` steps have run."""
    n = {"k": 0}

    def stop():
        n["k"] += 1
        return n["k"] > k
    return stop


def assert_standardised_walk(z, steps: int, noise: str) -> None:
    """``z``, a free walk's displacements less the drift over the square root of ``2 D t`` after ``steps``
    Euler-Maruyama steps, has the drift-diffusion solution's mean 0 and variance 1 (within 4.5 Monte Carlo sd:
    ``4.5 / sqrt(N)``, ``4.5 sqrt(2 / N)``) and the noise's excess kurtosis (``"gaussian"``: 0; ``"two_point"``:
    ``-2 / steps``, within ``4.5 sqrt(24 / N)``); two-point displacements lie on the lattice ``(2 k - steps) /
    sqrt(steps)`` to round-off."""
    z = np.asarray(z, dtype=float)
    n = z.size
    assert abs(z.mean()) < 4.5 / math.sqrt(n), z.mean()
    assert abs(z.var() - 1.0) < 4.5 * math.sqrt(2.0 / n), z.var()
    kurtosis = float(np.mean(z ** 4) / np.mean(z ** 2) ** 2 - 3.0)
    assert abs(kurtosis - (-2.0 / steps if noise == "two_point" else 0.0)) < 4.5 * math.sqrt(24.0 / n), kurtosis
    if noise == "two_point":
        k = (z * math.sqrt(steps) + steps) / 2.0  # the number of up steps
        np.testing.assert_allclose(k, np.round(k), atol=1e-6)
