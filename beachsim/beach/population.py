"""Pebble populations (initial and supplied): their declared keys, sampling and constraints.

A population is described by a section with the keys of :func:`population_keys`:
a length distribution (``length = 2 u3``, mm), a distribution of the box ratios
``(y1, y2)`` and a uniform position range (m). Pebbles whose smallest half-axis
``y1 length / 2`` would be below the sand threshold are redrawn: the
distributions are truncated there (such pebbles would be sand on arrival).

With ``from_csv`` the lengths and shapes (and, for ``initial``, the positions
when the file has them) are resampled with replacement from a measured
pebble CSV (:func:`beachsim.observations.read_pebbles`) instead: a run
starts from (or is supplied with) a measured beach.
"""
from __future__ import annotations

import functools
import math
import os
import sys

import numpy as np

from beachsim.beach.engine.process import Context
from beachsim.beach.engine.state import PebbleState, cells_of, pebble_volume
from beachsim.config.keys import ConfigError, Key
from beachsim.observations import ObservationError, read_pebbles

def population_keys(count, length, log_sd, lo_len, hi_len, y1, y2, sd, what):
    """Keys describing a population of pebbles (declared once, used by ``initial`` and ``supply``).

    The arguments are the defaults (lengths in mm; ``count`` None: no count key); ``what`` names the
    population in the descriptions.
    """
    keys = {
        "length_distribution": Key("str", "lognormal", "-", f"distribution of {what} lengths 2 u3",
                                   choices=("lognormal", "loguniform", "fixed")),
        "length": Key("float", length, "mm", "median length (lognormal) or the length (fixed)",
                      lo=0.0, lo_open=True),
        "log_sd": Key("float", log_sd, "1", "standard deviation of ln(length) (lognormal)", lo=0.0, hi=5.0),
        "min_length": Key("float", lo_len, "mm", "smallest length (loguniform)", lo=0.0, lo_open=True),
        "max_length": Key("float", hi_len, "mm", "largest length (loguniform)", lo=0.0, lo_open=True),
        "shape_distribution": Key("str", "normal", "-",
                                  "distribution of box ratios (y1, y2): fixed, normal (truncated to the "
                                  "Zingg triangle), triangle (uniform over y1 <= y2 <= 1)",
                                  choices=("fixed", "normal", "triangle")),
        "y1": Key("float", y1, "1", "mean (normal) or value (fixed) of y1 = u1/u3", lo=0.0, hi=1.0,
                  lo_open=True),
        "y2": Key("float", y2, "1", "mean (normal) or value (fixed) of y2 = u2/u3", lo=0.0, hi=1.0,
                  lo_open=True),
        "shape_sd": Key("float", sd, "1", "standard deviation of y1 and y2 (normal)", lo=0.0, hi=1.0),
        "x_min": Key("float", 0.0, "m", f"{what} positions are uniform on [x_min, x_max]", lo=0.0),
        "x_max": Key("float", None, "m", f"upper end of the {what} positions (None: see section doc)",
                     lo=0.0, nullable=True),
        "from_csv": Key("str", None, "path", f"pebble CSV (docs/calibration.md) resampled with replacement to the "
                        f"{what} pebbles: replaces the length and shape distributions, and for initial the "
                        f"positions when the file has x_m (a relative path in a scene file is relative to that "
                        f"file; None: the distributions above)", nullable=True),
    }
    if count is not None:
        keys = {"count": Key("int", count, "1", "number of pebbles at t = 0", lo=0, hi=10**9), **keys}
    return keys


_MAX_ROUNDS = 200


def _lengths(rng, k, p):
    if p["length_distribution"] == "lognormal":
        return np.exp(np.log(p["length"]) + p["log_sd"] * rng.standard_normal(k))
    if p["length_distribution"] == "loguniform":
        return np.exp(rng.uniform(np.log(p["min_length"]), np.log(p["max_length"]), k))
    return np.full(k, float(p["length"]))


def _ratios(rng, k, p):
    kind = p["shape_distribution"]
    if kind == "fixed":
        return np.full(k, float(p["y1"])), np.full(k, float(p["y2"]))
    if kind == "triangle":
        a, b = rng.random(k), rng.random(k)
        return 1.0 - np.maximum(a, b), 1.0 - np.minimum(a, b)  # uniform on 0 < y1 <= y2 <= 1
    return p["y1"] + p["shape_sd"] * rng.standard_normal(k), p["y2"] + p["shape_sd"] * rng.standard_normal(k)


def _shape_ok(a, b):
    """The draws that are pebbles: box ratios ``0 < y1 <= y2 <= 1`` (the Zingg triangle)."""
    return (a > 0) & (a <= b) & (b <= 1)


#: draws of the trial sample that validation makes of a population (fixed seed: validation is deterministic)
TRIAL_DRAWS = 4096


def check_sampling(p: dict, sec: str, n: float, sand_threshold: float, source: str) -> None:
    """Refuse a population whose truncated distributions would make :func:`sample_population` fail.

    A draw is kept when its shape is in the Zingg triangle and its smallest half-axis is at least the
    sand threshold; a pebble still rejected after ``_MAX_ROUNDS`` redraws stops the run. From the
    share ``q`` kept of :data:`TRIAL_DRAWS` trial draws, the expected number of such pebbles among the
    ``n`` the run draws is ``n (1 - q)^rounds``; at 0.5 or more the scene is refused here, naming the
    key that rejects most (``pebbles.sand_threshold`` or the shape keys).
    """
    if n <= 0 or p.get("from_csv") is not None:
        return
    rng = np.random.default_rng(0)
    with np.errstate(all="ignore"):  # lengths beyond the float range are refused elsewhere, by their volume
        ln, a, b = _lengths(rng, TRIAL_DRAWS, p), *_ratios(rng, TRIAL_DRAWS, p)
        shape = _shape_ok(a, b)
        big = shape & (a * ln / 2 >= sand_threshold)
    q = float(big.mean())
    # n capped: more pebbles than 1e12 are refused by their memory or volume, naming the count or rate
    if min(n, 1e12) * (1.0 - q) ** _MAX_ROUNDS < 0.5:
        return
    by_shape = shape.mean() < 0.5
    key = f"{sec}.shape_sd" if by_shape and p["shape_distribution"] == "normal" else \
        f"{sec}.y1" if by_shape else "pebbles.sand_threshold"
    raise ConfigError(source, key, f"{sec} draws are kept {q:.2%} of the time ({shape.mean():.1%} have "
                      f"0 < y1 <= y2 <= 1; of those, {big.sum() / max(shape.sum(), 1):.1%} a smallest half-axis "
                      f">= pebbles.sand_threshold = {sand_threshold!r} mm): sampling {n:.3g} pebbles with at most "
                      f"{_MAX_ROUNDS} redraws would fail; lower pebbles.sand_threshold, or change "
                      f"{', '.join(f'{sec}.{k}' for k in ('length', 'log_sd', 'y1', 'y2', 'shape_sd'))}")


def sample_population(rng: np.random.Generator, k: int, p: dict, sand_threshold: float, domain_length: float,
                      section: str = "population"):
    """Draw ``k`` pebbles: positions (m) and sorted half-axes (mm).

    Returns
    -------
    x, u1, u2, u3 : (k,) arrays

    Raises
    ------
    ValueError
        If the truncation at the sand threshold (or, for ``normal`` shapes, to
        the Zingg triangle) rejects almost every draw.
    """
    if p.get("from_csv") is not None:
        return _resample_csv(rng, k, p, sand_threshold, domain_length, section)
    length = np.empty(k)
    y1 = np.empty(k)
    y2 = np.empty(k)
    todo = np.arange(k)
    for _ in range(_MAX_ROUNDS):
        if todo.size == 0:
            break
        m = todo.size
        ln, a, b = _lengths(rng, m, p), *_ratios(rng, m, p)
        ok = _shape_ok(a, b) & (a * ln / 2 >= sand_threshold)
        length[todo[ok]], y1[todo[ok]], y2[todo[ok]] = ln[ok], a[ok], b[ok]
        todo = todo[~ok]
    if todo.size:
        raise ValueError(f"{section}: fewer than 1 in {_MAX_ROUNDS} drawn pebbles has 0 < y1 <= y2 <= 1 and a "
                         f"smallest half-axis >= pebbles.sand_threshold = {sand_threshold} mm; check "
                         f"{section}.length, log_sd, y1, y2, shape_sd")
    x_max = domain_length if p["x_max"] is None else p["x_max"]
    x = rng.uniform(p["x_min"], x_max, k)
    u3 = length / 2.0
    return x, y1 * u3, y2 * u3, u3


@functools.lru_cache(maxsize=8)
def _csv_rows(path: str, version, sand_threshold: float):
    """The rows of a pebble CSV kept (smallest half-axis >= the sand threshold): half-axes (mm), x (m).

    ``version`` (the file's mtime, size and inode) makes a changed file a new cache entry.
    """
    s = read_pebbles(path)
    keep = s.short / 2.0 >= sand_threshold
    if not keep.any():
        raise ObservationError(f"{path}: every pebble has a smallest half-axis short/2 below "
                               f"pebbles.sand_threshold = {sand_threshold} mm")
    return s.short[keep] / 2, s.intermediate[keep] / 2, s.long[keep] / 2, s.x[keep], s.has_x


def _read_csv(path: str, sand_threshold: float):
    try:
        st = os.stat(path)
    except OSError:
        st = None  # read_pebbles names the file and the reason
    key = (st.st_mtime_ns, st.st_size, st.st_ino) if st is not None else None
    return _csv_rows(path, key, float(sand_threshold))


def _resample_csv(rng, k, p, sand_threshold, domain_length, section):
    """``k`` pebbles drawn with replacement from the rows of ``p["from_csv"]`` (pebbles below the sand
    threshold left out, as the distributions are truncated there)."""
    u1, u2, u3, xs, has_x = _read_csv(p["from_csv"], sand_threshold)
    i = rng.integers(0, u1.size, k)
    if has_x and section == "initial":
        x = xs[i]
    else:
        x_max = domain_length if p["x_max"] is None else p["x_max"]
        x = rng.uniform(p["x_min"], x_max, k)
    return x, u1[i].copy(), u2[i].copy(), u3[i].copy()


def add_population(state: PebbleState, rng, k, p, sand_threshold, ctx: Context, t: float, section: str) -> float:
    """Sample ``k`` pebbles and append them to ``state``; returns their total volume (mm^3)."""
    x, u1, u2, u3 = sample_population(rng, k, p, sand_threshold, ctx.length, section)
    state.append(x, u1, u2, u3, t, cells_of(x, 1.0 / ctx.dx, ctx.n_cells))
    return float(np.sum(pebble_volume.py_func(u1, u2, u3)))


def check_population(c: dict, sec: str, source: str, x_max_default: float) -> None:
    """Constraints between the keys of a population section ``sec`` of a filled scene ``c``.

    ``x_max_default`` (m) is the upper end of the positions when ``x_max`` is None.
    """
    p = c[sec]
    L = c["domain"]["length"]
    if p["from_csv"] is not None:
        try:
            *_, xs, has_x = _read_csv(p["from_csv"], c["pebbles"]["sand_threshold"])
        except ObservationError as e:
            raise ConfigError(source, f"{sec}.from_csv", str(e)) from None
        if has_x and sec == "initial" and xs.max() > L:
            raise ConfigError(source, f"{sec}.from_csv", f"{p['from_csv']}: a station x_m is beyond "
                              f"domain.length = {L}")
    xmax = p["x_max"] if p["x_max"] is not None else x_max_default
    if not p["x_min"] < xmax <= L:
        raise ConfigError(source, f"{sec}.x_max", f"need {sec}.x_min < {sec}.x_max <= domain.length = {L}; "
                          f"got x_min={p['x_min']!r}, x_max={p['x_max']!r}")
    if p["length_distribution"] == "loguniform" and not p["min_length"] < p["max_length"]:
        raise ConfigError(source, f"{sec}.max_length", f"must exceed {sec}.min_length = "
                          f"{p['min_length']!r}; got {p['max_length']!r}")
    if p["shape_distribution"] != "triangle" and p["y1"] > p["y2"]:
        raise ConfigError(source, f"{sec}.y1", f"must be <= {sec}.y2 = {p['y2']!r} (box ratios u1/u3 <= "
                          f"u2/u3); got {p['y1']!r}")
    thr = c["pebbles"]["sand_threshold"]
    if p["length_distribution"] == "fixed" and p["shape_distribution"] == "fixed" \
            and p["length"] / 2 * p["y1"] < thr:
        raise ConfigError(source, f"{sec}.length", f"gives a smallest half-axis length/2 * y1 = "
                          f"{p['length'] / 2 * p['y1']!r} mm below pebbles.sand_threshold = {thr!r}")
    # the pebbles the run draws: the initial count, or the supply's rate over the run
    n = p["count"] if "count" in p else float(p.get("rate", 0.0)) * c["time"]["t_end"]
    check_sampling(p, sec, n, thr, source)


#: sums of volumes must stay below the float64 range by this factor (room for sums over steps and supply)
VOLUME_MARGIN = 2.0 ** 20
#: standard deviations of ln(length) covering every lognormal draw in practice (P(|z| > 9) ~ 2e-19 per draw)
LOGNORMAL_SIGMAS = 9.0


def largest_length(p: dict) -> float:
    """The longest pebble (mm) a population section can draw (lognormal: 9 standard deviations up)."""
    kind = p["length_distribution"]
    if kind == "loguniform":
        return p["max_length"]
    if kind == "fixed":
        return p["length"]
    return p["length"] * math.exp(min(LOGNORMAL_SIGMAS * p["log_sd"], 700.0))


def check_population_volume(c: dict, sec: str, n: float, count_key: str, source: str) -> None:
    """Refuse a population of section ``sec`` whose volume summed over ``n`` pebbles overflows float64.

    ``count_key`` is the dotted key that sets ``n`` (named when the number, not the size, is the problem).

    Raises
    ------
    ConfigError
        Naming the length key (or ``count_key``), the largest length and the limit.
    """
    big = sys.float_info.max / VOLUME_MARGIN
    lmax = largest_length(c[sec])
    vol = math.pi / 6.0 * lmax ** 3 if lmax < 1e100 else math.inf
    if n > 0 and not max(n, 1.0) * vol < big:
        key = f"{sec}.max_length" if c[sec]["length_distribution"] == "loguniform" else f"{sec}.length"
        if vol * 2.0 ** 30 < big:  # the pebbles are not the problem, their number is
            key = count_key
        raise ConfigError(source, key, f"pebbles up to {lmax:.3g} mm long: their volume summed over "
                          f"{n:.3g} pebbles overflows float64 (limit {big:.3g} mm^3)")
