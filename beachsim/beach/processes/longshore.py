"""Longshore transport on a 2D beach: size-selective drift by the wave directions, a random walk, three boundaries.

A pebble at longshore position ``y`` (m, a hot per-pebble variable owned by this
process) with b-axis ``d = 2 u2`` moves by

    dy = v(d) dt + sqrt(2 D_y dt) xi,      xi ~ N(0, 1)

(exact in distribution: the drift does not depend on ``y``; with ``noise =
"two_point"`` the increment ``xi`` is ``+-1`` with probability 1/2 each, the
simplified weak Euler scheme of
:func:`beachsim.beach.engine.inline_draws.two_point`: the same mean and
variance, 1-1.6 ns less per pebble and step), with the drift
summed over the wave climate's classes ``k`` (direction from ``theta_k``,
height ``H_k``, fraction of time ``f_k``):

    v(d) = a sum_k f_k (H_k / H_ref)^(5/2) sin(2 alpha_k) m_k(d)

* ``(H/H_ref)^(5/2) sin 2 alpha``: the longshore energy-flux ("CERC") form of
  the longshore transport rate (Komar & Inman 1970, J. Geophys. Res. 75:5914;
  Shore Protection Manual 1984, eq. 4-49), ``alpha_k`` the waves' angle to the
  shore normal (:func:`beachsim.beach.processes.wave_transport.wave_angle`),
  positive when they travel towards ``+y``; waves travelling away from the
  shore (``|alpha| >= 90``) carry nothing. ``a`` (``drift_speed``) is the
  longshore speed of a fully mobile pebble under waves of ``H_ref`` at 45
  degrees: no published pebble speed was found, so it is a calibration target;
* ``m_k(d) = max(0, 1 - (u_c(d) / u_k)^2)``: the mobility of the clast under
  class ``k``, 0 below its Isbash threshold velocity
  ``u_c = C_I sqrt(2 g (s - 1) d)``
  (:func:`beachsim.beach.processes.wave_transport.threshold_velocity`; Izbash
  1935) and ``u_k = sqrt(g H_k)`` the bore speed of the breaking wave
  (shallow-water celerity at depth ``H``, :func:`bore_speed`).

This is the mechanism argued for Chesil Beach's longshore grading (Carr 1969,
J. Sed. Petrol. 39:297-311; Bird 1996, J. Coastal Res. 12): waves from the
prevailing direction are high enough to move every size, those from the
other direction are lower and move the fine pebbles more than the coarse
ones, so the net drift of coarse pebbles follows the prevailing waves and
that of fine ones may reverse. With no climate (``wave_heights = []``) the
drift is 0 and only the walk remains.

Boundaries at ``y = 0`` (``start_boundary``) and ``y = L_y``
(``end_boundary``): ``closed`` reflects (mirror image,
:func:`beachsim.beach.processes.transport.reflect`); ``open`` exports a
pebble that crossed it, including a crossing within the step
(Brownian-bridge probability ``exp(-d0 d1 / (D_y dt))``, ``d`` the
distances to the wall), its volume booked to ``exported_volume_start`` or
``exported_volume_end`` (the volume budget: pebbles + sand + exported at
each boundary = initial + supplied); ``fed`` reflects, and the pebbles of
the ``supply`` process enter in its end cell (both ``fed``: each pebble at
either end with probability 1/2; none: uniform along the shore). The
initial pebbles are uniform on ``[0, L_y)``.

The cell of a pebble on a 2D beach is the flat index ``iy * n_x + ix``: this
process runs after the cross-shore processes of the transport operator
(``after``) and rewrites ``cell`` from ``(x, y)``, so that abrasion pairs
within a 2D cell and the cross-shore kernels stay those of the 1D model.
Random numbers: :data:`~beachsim.beach.engine.process.N_STREAMS` streams,
stream ``s`` serving the ``s``-th slice of the pebbles (independent of the
number of threads).
"""
from __future__ import annotations

import math

import numba
import numpy as np
from numba import prange

from beachsim.beach.engine.diagnostics import transect_bearing
from beachsim.beach.engine.inline_draws import NOISES, random, stream_state, walk_increment
from beachsim.beach.engine.longshore_grid import longshore_bearing
from beachsim.beach.engine.process import N_STREAMS, Context, Process
from beachsim.beach.engine.state import ACTIVE, EXPORTED, U1, U2, U3, X, PebbleState, cell_index, pebble_volume
from beachsim.beach.engine.variables import Stream, Variable
from beachsim.beach.engine.timescale import TIME_ORIGIN_KEY
from beachsim.beach.processes.forcing import ForcingRecord, _parse_origin, check_record, read_record
from beachsim.beach.processes.transport import reflect
from beachsim.beach.processes.wave_transport import G, SeaState, threshold_velocity, wave_angle
from beachsim.config.keys import ConfigError, Key

BOUNDARIES = ("closed", "open", "fed")


@numba.njit(cache=True)
def bore_speed(height):
    """Speed (m/s) of the bore of a breaking wave of height ``height`` m: ``sqrt(g H)`` (shallow-water celerity)."""
    return math.sqrt(G * height)


@numba.njit(cache=True)
def mobility(d, height, s, c_isbash):
    """``max(0, 1 - (u_c(d) / u(H))^2)``: 0 at and below the Isbash threshold of a clast of diameter ``d`` m."""
    r = threshold_velocity(d, s, c_isbash) / bore_speed(height)
    return max(0.0, 1.0 - r * r)


def mobility_coefficients(heights, s, c_isbash) -> np.ndarray:
    """``(u_c(1 m) / u(H_k))^2`` per class: :func:`mobility` is ``max(0, 1 - c_k d)``, ``u_c^2`` being
    proportional to ``d`` (so the kernel takes no square root)."""
    return np.array([(threshold_velocity(1.0, s, c_isbash) / bore_speed(h)) ** 2 for h in heights], dtype=float)


# inlined into the walk kernel: as a call per pebble with two arrays passed by value it cost more than the walk
@numba.njit(cache=True, inline="always")
def longshore_velocity(d, weights, coefs):
    """Drift (m per time unit) of a clast of b-axis ``d`` m: ``sum_k w_k max(0, 1 - c_k d)``
    (:func:`climate_weights`, :func:`mobility_coefficients`: the mobility of :func:`mobility`)."""
    v = 0.0
    for k in range(weights.size):
        # max, not a branch: whether a class moves a pebble varies from pebble to pebble, so a branch here is
        # unpredictable (the gain was within the host's noise when measured; the sum is the same: adding
        # w * 0 = +-0 leaves v unchanged)
        v += weights[k] * max(1.0 - coefs[k] * d, 0.0)
    return v


def climate_weights(p: dict, shore_normal_bearing: float) -> np.ndarray:
    """``a f_k (H_k / H_ref)^(5/2) sin(2 alpha_k)`` per wave class (0 for waves travelling offshore).

    ``shore_normal_bearing`` is the bearing of ``+x`` (landward); ``+y`` is to its right (the default
    ``longshore_bearing``), so waves with ``alpha > 0`` travel towards ``+y``.
    """
    out = np.zeros(len(p["wave_heights"]))
    for k, (th, h, f) in enumerate(zip(p["wave_directions"], p["wave_heights"], p["wave_fractions"])):
        alpha = wave_angle(th, shore_normal_bearing)
        if abs(alpha) < 90.0:
            out[k] = p["drift_speed"] * f * (h / p["reference_height"]) ** 2.5 * math.sin(math.radians(2.0 * alpha))
    return out


@numba.njit(cache=True)
def _wall(y, ly, open_start, open_end):
    """``y`` after the walls: reflected at closed ones; outside ``[0, L_y]`` only through an open one."""
    if open_start and open_end:
        return y
    if not open_start and not open_end:
        return reflect(y, ly, True)
    if open_end:  # mirror: the open end as transport's absorbing x = 0
        return ly - reflect(ly - y, ly, False)
    return reflect(y, ly, False)


@numba.njit(cache=True)
def flat_cell(x, y, inv_dx, n_x, inv_dy, n_y):
    """Flat cell index ``iy * n_x + ix`` of the point ``(y, x)`` (edges in the last cell, as :func:`cell_index`)."""
    return cell_index(y, inv_dy, n_y) * n_x + cell_index(x, inv_dx, n_x)


# the step of one pebble, shared by longshore_walk_step and the fused walk across and along the shore
# (beachsim.beach.processes.fused_walk), so that both draw the same numbers in the same order
@numba.njit(inline="always")
def walked_y(F, i, yr, g, weights, coefs, D, dt, sig, ly, open_start, open_end, noise):
    """``(y, end)`` of pebble ``i`` after one longshore step (:func:`longshore_walk_step`; ``sig = sqrt(2 D dt)``).

    ``end`` is -1 if the pebble stays, else the open end it left through (0: ``y = 0``, 1: ``y = L_y``).
    Draws from the inline stream ``g``: one unit increment (``noise``: 0 normal, 1 two-point), and a uniform for a
    Brownian-bridge crossing.
    """
    return walked_y_at(F, i, yr, g, drift_of(F, i, weights, coefs), D, dt, sig, ly, open_start, open_end, noise)


@numba.njit(inline="always")
def drift_of(F, i, weights, coefs):
    """The longshore drift (m per time unit) of pebble ``i`` (b-axis ``2 u2`` mm) under the climate ``weights``, ``coefs``."""
    return longshore_velocity(2e-3 * F[U2, i], weights, coefs)


@numba.njit(inline="always")
def walked_y_at(F, i, yr, g, v, D, dt, sig, ly, open_start, open_end, noise):
    """:func:`walked_y` with the pebble's drift ``v`` (:func:`drift_of`) given: two steps of one pebble under one
    climate compute it once (the drift of a size does not change within a walk)."""
    y0 = F[yr, i]
    y = y0 + v * dt
    if sig > 0.0:
        y += sig * walk_increment(g, noise)
    y = _wall(y, ly, open_start, open_end)
    end = -1
    if y < 0.0:
        end = 0
    elif y > ly:
        end = 1
    elif D > 0.0:
        # Brownian bridge: a path between two inside points may have crossed an open wall
        if open_start and y0 * y < 20.0 * D * dt and random(g) < math.exp(-y0 * y / (D * dt)):
            end = 0
        elif open_end and (ly - y0) * (ly - y) < 20.0 * D * dt and \
                random(g) < math.exp(-(ly - y0) * (ly - y) / (D * dt)):
            end = 1
    return y, end


@numba.njit(parallel=True, cache=True)
def longshore_walk_step(F, status, cell, yr, n, streams, weights, coefs, D, dt, ly, n_y,
                        length, n_x, open_start, open_end, count_out, volume_out, noise):
    """One step of every active pebble along ``y``; stream ``s`` serves the ``s``-th slice of the pebbles.

    ``F[yr]`` (the hot row of ``y``, m) is updated, ``cell`` rewritten as the flat index; a pebble that left through an
    open end is flagged ``EXPORTED`` and counted in ``count_out[stream, end]``, ``volume_out[stream, end]``
    (end 0: ``y = 0``, 1: ``y = L_y``; the caller sums the streams in order, so the totals do not depend on
    the threads). ``noise``: the walk's unit increment (:data:`~beachsim.beach.engine.inline_draws.NOISES`: 0 normal,
    1 two-point).
    """
    n_streams = streams.shape[0]
    sig = math.sqrt(2.0 * D * dt)
    inv_dx = n_x / length
    inv_dy = n_y / ly
    for st in prange(n_streams):
        g = stream_state(streams, st)
        for i in range(st * n // n_streams, (st + 1) * n // n_streams):
            if status[i] != ACTIVE:
                continue
            y, end = walked_y(F, i, yr, g, weights, coefs, D, dt, sig, ly, open_start, open_end, noise)
            F[yr, i] = y
            if end >= 0:
                book_exit(F, i, status, st, end, count_out, volume_out)
            else:
                cell[i] = flat_cell(F[X, i], y, inv_dx, n_x, inv_dy, n_y)


@numba.njit(inline="always")
def book_exit(F, i, status, st, end, count_out, volume_out):
    """Pebble ``i`` left through longshore end ``end``: ``EXPORTED``, counted with its volume in stream ``st``'s row."""
    status[i] = EXPORTED
    count_out[st, end] += 1
    volume_out[st, end] += pebble_volume(F[U1, i], F[U2, i], F[U3, i])


@numba.njit(cache=True)
def place_new(F, status, cell, yr, n, u, lo, width, length, n_x, ly, n_y):
    """Give each pebble without a longshore position (NaN) ``y = lo_i + u_i width`` and its flat cell.

    ``u`` are uniform draws and ``lo`` the start of each pebble's range (one entry per new pebble, in
    order); returns the number placed.
    """
    k = 0
    for i in range(n):  # every new pebble, also one a cross-shore process exported in its first step
        if not math.isnan(F[yr, i]):
            continue
        F[yr, i] = lo[k] + u[k] * width
        cell[i] = flat_cell(F[X, i], F[yr, i], n_x / length, n_x, n_y / ly, n_y)
        k += 1
    return k


@numba.njit(cache=True)
def count_new(F, status, yr, n):
    """Pebbles without a longshore position (NaN ``y``, the hot row ``yr`` of ``F``): the new ones."""
    k = 0
    for i in range(n):
        if math.isnan(F[yr, i]):
            k += 1
    return k


def book_exports(state: PebbleState, counts: np.ndarray, volumes: np.ndarray) -> None:
    """Add a longshore walk's per-stream exports (``count_out``, ``volume_out`` of :func:`longshore_walk_step`)
    to the totals of each end, the streams summed in their order (the same sum whatever the threads)."""
    for e, end in enumerate(("start", "end")):
        state.totals[f"exported_count_{end}"] += int(counts[:, e].sum())
        vol = 0.0
        for s in range(counts.shape[0]):
            vol += float(volumes[s, e])
        state.totals[f"exported_volume_{end}"] += vol


def read_sea_record(p: dict, t_end: float | None = None, source: str = "<longshore_transport>") -> SeaState:
    """The height and direction record of a ``longshore_transport`` section (checked when ``t_end`` is given)."""
    origin = _parse_origin(p["time_origin"], source)
    parts = []
    for var in (p["height_variable"], p["direction_variable"]):
        try:
            t, v = read_record(p["file"], var, origin)
        except (OSError, ValueError) as e:
            raise ConfigError(source, "longshore_transport.file", str(e)) from None
        if t_end is not None:
            check_record(t, v, p["file"], var, t_end, source, "longshore_transport.file")
        parts.append(ForcingRecord(t, v))
    return SeaState(parts[0], parts[1], None)


def _end_variables(end: str, where: str) -> tuple:
    return (Variable(f"exported_volume_{end}", "domain", "mm3", f"pebble volume exported through the longshore "
                     f"boundary {where} since t = 0", output=True, balance=+1),
            Variable(f"exported_count_{end}", "domain", "1", f"pebbles exported through the longshore boundary "
                     f"{where} since t = 0", output=True, output_dtype="i4"))


class LongshoreTransport(Process):
    """Size-selective longshore drift by the wave climate plus a random walk (module docstring)."""

    name = "longshore_transport"
    section_doc = ("Longshore transport along y of a 2D beach (process `longshore_transport`; needs "
                   "domain.longshore_length and longshore_cells).")
    parameters = {
        "diffusivity": Key("float", 0.0, "m^2 per time unit", "longshore random-walk diffusivity D_y", lo=0.0),
        "drift_speed": Key("float", 0.0, "m per time unit", "longshore speed a of a fully mobile pebble under waves "
                           "of reference_height at 45 degrees to the shore normal (a calibration target)", lo=0.0),
        "reference_height": Key("float", 1.0, "m", "wave height H_ref of drift_speed", lo=0.0, lo_open=True),
        "wave_directions": Key("float_list", [], "degree", "nautical direction each wave class comes from",
                               lo=0.0, hi=360.0),
        "wave_heights": Key("float_list", [], "m", "breaking wave height H_k of each class", lo=0.0),
        "wave_fractions": Key("float_list", [], "1", "fraction of the time each class blows (sum <= 1)",
                              lo=0.0, hi=1.0),
        "file": Key("str", None, "path", "CSV (header row with `time` and the variables) or netCDF record of the "
                    "sea state driving the drift, instead of the wave classes: each step takes the height and "
                    "direction holding at its midpoint as one class of fraction 1 (time in s: time.unit_seconds "
                    "= 1); a relative path in a scene file is relative to that file", nullable=True),
        "height_variable": Key("str", "hs", "-", "column (variable) of the record holding the wave height, m"),
        "direction_variable": Key("str", "direction", "-", "column (variable) of the record holding the nautical "
                                  "direction the waves come from, degrees"),
        "time_origin": TIME_ORIGIN_KEY,
        "shore_normal": Key("float", None, "degree", "compass bearing of +x (landward shore normal) the wave "
                            "directions are measured against (None: that of the geolocated domain)", lo=0.0,
                            hi=360.0, hi_open=True, nullable=True),
        "isbash_coefficient": Key("float", 0.86, "1", "Isbash coefficient C_I of the threshold velocity "
                                  "(0.86 exposed stones, Izbash 1935)", lo=0.0, lo_open=True),
        "density": Key("float", 2650.0, "kg m-3", "pebble density (quartz, flint 2600)", lo=0.0, lo_open=True),
        "water_density": Key("float", 1025.0, "kg m-3", "sea-water density", lo=0.0, lo_open=True),
        "start_boundary": Key("str", "closed", "-", "the boundary y = 0: closed (reflects), open (exports), fed "
                              "(reflects; supply's pebbles enter in its cell)", choices=BOUNDARIES),
        "end_boundary": Key("str", "closed", "-", "the boundary y = longshore_length (as start_boundary)",
                            choices=BOUNDARIES),
        "noise": Key("str", "gaussian", "-", "the walk's increments: gaussian (normal) or two_point (+-1 with "
                     "probability 1/2, the simplified weak Euler scheme: same mean and variance, 1-1.6 ns less per "
                     "pebble and step; docs/accuracy.md)", choices=NOISES),
    }
    operator = "transport"
    # the cross-shore processes first: this one rewrites the flat cell from (x, y) and drops what they exported
    after = ("supply", "transport", "wave_transport", "export", "lithology")
    streams = (Stream("longshore", parallel=True), Stream("longshore_entry"))
    reads = ("x", "u1", "u2", "u3", "status", "y")
    writes = ("y", "cell", "status", "exported_volume_start", "exported_count_start", "exported_volume_end",
              "exported_count_end")
    variables = (
        # hot: a row of F moved with the pebble by abrasion's reordering (no gather through the slot)
        Variable("y", "pebble", "m", "longshore position, 0 at the domain's y = 0 end", initial=float("nan"),
                 output=True, hot=True),
        *_end_variables("start", "y = 0"),
        *_end_variables("end", "y = longshore_length"),
    )
    doc = ("size-selective longshore drift by the wave climate's directions (CERC flux form, Isbash mobility) plus "
           "a random walk along y of a 2D beach; closed, open (export booked per end) or fed ends; rewrites the "
           "flat cell iy * n_x + ix")

    def __init__(self, cfg, ctx: Context):
        super().__init__(cfg, ctx)
        p = self.params
        d = cfg["domain"]
        if p["shore_normal"] is not None:
            self.shore_normal = float(p["shore_normal"])
        else:
            self.shore_normal = transect_bearing(d) if d["origin_lon"] is not None else 0.0
        # +y to the right of +x looking landward (the default longshore_bearing) or to its left
        side = 1.0 if (longshore_bearing(d, self.shore_normal) - self.shore_normal) % 360.0 < 180.0 else -1.0
        self.weights = side * climate_weights(p, self.shore_normal)
        self.coefs = mobility_coefficients(p["wave_heights"], p["density"] / p["water_density"],
                                           p["isbash_coefficient"])
        self.noise = NOISES.index(p["noise"])
        self._counts = np.zeros((N_STREAMS, 2), dtype=np.int64)
        self._volumes = np.zeros((N_STREAMS, 2))
        self._side = side
        self._sea = read_sea_record(p) if p["file"] is not None else None
        self._placed_through = -1  # state.next_pid when every pebble was last given its y (none yet)

    @classmethod
    def check_config(cls, cfg: dict, source: str) -> None:
        d, p = cfg["domain"], cfg["longshore_transport"]
        if d.get("longshore_cells") is None:
            raise ConfigError(source, "domain.longshore_cells", "the longshore_transport process needs a longshore "
                              "axis (domain.longshore_length and longshore_cells); got none")
        n = {k: len(p[k]) for k in ("wave_directions", "wave_heights", "wave_fractions")}
        if len(set(n.values())) > 1:
            raise ConfigError(source, "longshore_transport.wave_fractions", f"wave_directions, wave_heights and "
                              f"wave_fractions must have one entry per wave class; got lengths {n}")
        if sum(p["wave_fractions"]) > 1.0 + 1e-12:
            raise ConfigError(source, "longshore_transport.wave_fractions", f"must sum to at most 1 (fractions of "
                              f"the time); got {p['wave_fractions']!r}")
        if any(h <= 0.0 for h in p["wave_heights"]):
            raise ConfigError(source, "longshore_transport.wave_heights", f"must be > 0; got {p['wave_heights']!r}")
        if p["drift_speed"] > 0.0 and p["wave_heights"] and p["shore_normal"] is None and d["origin_lon"] is None:
            raise ConfigError(source, "longshore_transport.shore_normal", "the wave directions need the shore's "
                              "orientation: give longshore_transport.shore_normal or a geolocated domain; got None")
        if p["file"] is not None:
            if cfg["time"].get("unit_seconds") != 1.0:
                raise ConfigError(source, "time.unit_seconds", f"must be 1 with longshore_transport.file (record "
                                  f"times are seconds); got {cfg['time'].get('unit_seconds')!r}")
            if p["shore_normal"] is None and d["origin_lon"] is None:
                raise ConfigError(source, "longshore_transport.shore_normal", "the record's directions need the "
                                  "shore's orientation: give shore_normal or a geolocated domain; got None")
            read_sea_record(p, cfg["time"]["t_end"], source)
        dt = cfg["time"]["dt"]
        if not math.isfinite(2.0 * p["diffusivity"] * dt):
            raise ConfigError(source, "longshore_transport.diffusivity", f"the random-walk step overflows; got "
                              f"{p['diffusivity']!r} with time.dt={dt!r}")

    @property
    def open_ends(self) -> tuple[bool, bool]:
        return self.params["start_boundary"] == "open", self.params["end_boundary"] == "open"

    def _place(self, state: PebbleState, initial: bool) -> None:
        if state.next_pid == self._placed_through:
            return  # no pebble entered since the last call: every one has its y (saves a pass over the state)
        self._placed_through = state.next_pid
        yr = state.hot_row("y")
        k = count_new(state.F, state.status, yr, state.n)
        if not k:
            return
        ly, ny = self.ctx.longshore_length, self.ctx.n_y
        fed = [e for e, key in ((0, "start_boundary"), (1, "end_boundary")) if self.params[key] == "fed"]
        rng = self.ctx.rngs["longshore_entry"]
        if not fed or initial:
            lo, width = np.zeros(k), ly  # initial pebbles (and supply without a fed end): along the whole shore
        else:
            dy = ly / ny
            end = np.full(k, fed[0]) if len(fed) == 1 else rng.integers(0, 2, k)
            lo, width = np.where(end == 0, 0.0, ly - dy), dy
        u = rng.random(k)
        place_new(state.F, state.status, state.cell, yr, state.n, u, lo, width, self.ctx.length,
                  self.ctx.n_x, ly, ny)

    def prepare(self, state: PebbleState) -> None:
        self._place(state, initial=True)  # the initial pebbles: uniform along the shore

    def step(self, state: PebbleState, t: float, dt: float) -> None:
        self.begin_step(state, t, dt)
        o0, o1 = self.open_ends
        c = self.ctx
        longshore_walk_step(state.F, state.status, state.cell, state.hot_row("y"), state.n, c.stream_states("longshore"),
                            self.weights, self.coefs, self.params["diffusivity"], dt, c.longshore_length, c.n_y,
                            c.length, c.n_x, o0, o1, self._counts, self._volumes, self.noise)
        self.end_step(state)

    def begin_step(self, state: PebbleState, t: float, dt: float) -> None:
        """What a step does before the walk: place new pebbles, clear the step's export counts, the climate at ``t``."""
        self._place(state, initial=False)  # supply's new pebbles (at a fed end)
        self._counts[:] = 0
        self._volumes[:] = 0.0
        self.weights, self.coefs = self.climate(t, dt)

    def climate(self, t: float, dt: float) -> tuple[np.ndarray, np.ndarray]:
        """``(weights, coefficients)`` of a step from ``t`` by ``dt``: the record's sea state at the step's
        midpoint as one class of fraction 1 (:meth:`record_climate`), else the scene's wave classes."""
        if self._sea is not None:
            return self.record_climate(t + 0.5 * dt)
        return self.weights, self.coefs

    def end_step(self, state: PebbleState) -> None:
        """What a step does after the walk: book the pebbles it exported at each end (streams summed in order)."""
        book_exports(state, self._counts, self._volumes)

    def record_climate(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """``(weights, coefficients)`` of the record's sea state at time ``t`` (s); no drift in a calm."""
        p = self.params
        hs, direction = self._sea.at(t)[:2]
        if not hs > 0.0:
            return np.zeros(1), np.zeros(1)
        one = dict(p, wave_directions=[direction % 360.0], wave_heights=[hs], wave_fractions=[1.0])
        return (self._side * climate_weights(one, self.shore_normal),
                mobility_coefficients([hs], p["density"] / p["water_density"], p["isbash_coefficient"]))

    def drift(self, b_axis_mm) -> np.ndarray:
        """The drift ``v(d)`` (m per time unit) of pebbles of b-axis ``b_axis_mm`` (mm)."""
        d = np.atleast_1d(np.asarray(b_axis_mm, dtype=float)) * 1e-3
        return np.array([longshore_velocity(v, self.weights, self.coefs) for v in d])

    def attrs(self) -> dict:
        return {"longshore_boundaries": f"{self.params['start_boundary']} {self.params['end_boundary']}"}
