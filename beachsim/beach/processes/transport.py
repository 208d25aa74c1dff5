"""Size-selective cross-shore transport: drift laws, the random walk, and their stationary profiles.

A pebble at ``x`` (m) with half-axes ``u1 <= u2 <= u3`` (mm) moves by

    dx = v(x, length, flatness) dt + sqrt(2 D dt) xi,      xi ~ N(0, 1)

(Euler-Maruyama; exact in distribution for a drift constant over the step;
with ``noise = "two_point"`` the increment ``xi`` is ``+-1`` with probability
1/2 each instead, the simplified weak Euler scheme of
:func:`beachsim.beach.engine.inline_draws.two_point`: same weak order, 1-1.6
ns less per increment, no longer exact for a constant drift),
with ``length = 2 u3`` (mm), ``flatness = y2 - y1`` (0 for spheres and rods,
up to 1 for thin discs) and the drift law

``null_point``
    ``v = k (x_eq(length) - x) + s (y2 - y1)`` with
    ``x_eq = L ln(length / fine_length) / ln(coarse_length / fine_length)``:
    each size has its own equilibrium position (the null-point picture of
    beach grading), coarse pebbles up-beach, fine ones seaward. Without
    abrasion the stationary density of a pebble is the Gaussian
    ``exp(-k (x - m)^2 / (2 D))`` restricted to [0, L] with
    ``m = x_eq + s (y2 - y1) / k``. Segregation number ``Pe = k L^2 / D``
    (drift across the domain ``k L`` times ``L`` over ``D``); a size's
    positional spread is ``L / sqrt(Pe)``.
``uniform_drift``
    ``v = a ln(length / pivot_length) + s (y2 - y1)``: a drift constant in x,
    up-beach for pebbles longer than the pivot. Stationary density
    ``exp(v x / D)`` on [0, L] (coarse pebbles pile against the berm, fine
    ones against the seaward edge). Segregation number ``Pe = a L / D`` per
    e-fold of length.

Both stationary densities are ``exp(Phi(x) / D)`` with ``Phi' = v``: the zero-flux
solution of the Fokker-Planck equation with reflecting walls. The shape term
(Bluck's shape zones: discs carried further up-beach) only shifts them.

Boundaries: the berm crest ``x = L`` reflects; the seaward edge ``x = 0``
reflects unless the scene has the ``export`` process; then pebbles that
crossed it leave the model: those with ``x < 0`` after a step, and those whose
path crossed and came back within the step, detected with the Brownian-bridge
crossing probability ``exp(-x0 x1 / (D dt))`` (without it the export rate of
a discretely monitored wall is biased by O(sqrt(dt))). Reflection is the
mirror image (weak order 1 for the stationary density).
"""
from __future__ import annotations

import math

import numba
import numpy as np
from numba import prange

from beachsim.beach.engine.inline_draws import NOISES, random, stream_state, walk_increment
from beachsim.beach.engine.process import Context, Process
from beachsim.beach.engine.state import ACTIVE, U1, U2, U3, X, PebbleState, cell_index
from beachsim.beach.engine.variables import Input, Stream
from beachsim.config.keys import ConfigError, Key

#: drift laws (code = index)
DRIFT_LAWS = ("null_point", "uniform_drift")
LAWS = {name: code for code, name in enumerate(DRIFT_LAWS)}
#: shape selection of the null-point law (``transport.shape_selection``)
SHAPE_SELECTIONS = ("none", "rollability")
#: kernel code of the null-point law with rollability-weighted backwash return
ROLLABILITY_NULL_POINT = 2


@numba.njit(cache=True)
def null_point_velocity(x, ln_length, flatness, restoring_rate, ln_fine, inv_ln_range, domain_length, shape_drift):
    """``k (x_eq - x) + s flatness`` with ``x_eq = L (ln length - ln fine) / ln(coarse / fine)``, m per time unit."""
    x_eq = domain_length * (ln_length - ln_fine) * inv_ln_range
    return restoring_rate * (x_eq - x) + shape_drift * flatness


@numba.njit(cache=True)
def rollability(u1, u2):
    """Zingg's second ratio ``S/I = u1 / u2``: 1 for a circular cross-section about the long axis (spheres,
    rods: they roll), small for discs and blades (they slide); the Zingg boundary is 2/3."""
    return u1 / u2


@numba.njit(cache=True)
def rollability_null_point_velocity(x, ln_length, roll, flatness, restoring_rate, ln_fine, inv_ln_range,
                                    domain_length, shape_drift):
    """``k (x_r - x) + s flatness`` with ``x_r = L - r (L - x_eq(length))``, m per time unit.

    The null-point drift split into a swash term ``k (L - x)`` (every pebble carried towards the swash
    limit, the berm crest) and a backwash return ``k (L - x_eq)``, the return weighted by the
    rollability ``r = S/I`` (:func:`rollability`): ``r = 1`` is the size law, ``r -> 0`` a pebble the
    backwash cannot roll back, stranded at the crest (Bluck's large-disc zone).
    """
    x_eq = domain_length * (ln_length - ln_fine) * inv_ln_range
    x_r = domain_length - roll * (domain_length - x_eq)
    return restoring_rate * (x_r - x) + shape_drift * flatness


@numba.njit(cache=True)
def uniform_drift_velocity(ln_length, flatness, drift_speed, ln_pivot, shape_drift):
    """``a ln(length / pivot) + s flatness``, m per time unit."""
    return drift_speed * (ln_length - ln_pivot) + shape_drift * flatness


@numba.njit(cache=True)
def drift_velocity(law, p, x, u1, u2, u3):
    """Drift ``v`` (m per time unit) of a pebble at ``x`` (m) with sorted half-axes (mm).

    ``law`` and ``p`` (the law's parameters in order) come from :func:`law_parameters`;
    ``length = 2 u3``, ``flatness = (u2 - u1) / u3``.
    """
    return drift_velocity_ln(law, p, x, u1, u2, u3, ln_length(u3))


@numba.njit(cache=True)
def ln_length(u3):
    """``ln(length)`` with ``length = 2 u3`` (u3 in mm): the size every drift law reads."""
    return math.log(2.0 * u3)


# inlined into the walk kernels: called per pebble with the parameter array, as a function call it cost
# ~15 ns per pebble (the array's struct passed by value), more than the rest of the half-step
@numba.njit(cache=True, inline="always")
def drift_velocity_ln(law, p, x, u1, u2, u3, lnl):
    """:func:`drift_velocity` given ``lnl = ln_length(u3)`` (so a caller can reuse the log)."""
    flat = (u2 - u1) / u3
    if law == 0:
        return null_point_velocity(x, lnl, flat, p[0], p[1], p[2], p[3], p[4])
    if law == 1:
        return uniform_drift_velocity(lnl, flat, p[0], p[1], p[2])
    return rollability_null_point_velocity(x, lnl, rollability(u1, u2), flat, p[0], p[1], p[2], p[3], p[4])


def law_parameters(t: dict, length: float) -> tuple[int, np.ndarray]:
    """``(law code, packed parameters)`` of a validated ``transport`` section for a domain of ``length`` m.

    Codes: 0 ``null_point``, 1 ``uniform_drift``, 2 (:data:`ROLLABILITY_NULL_POINT`) ``null_point`` with
    ``shape_selection = "rollability"``.
    """
    if t["law"] == "null_point":
        p = [t["restoring_rate"], math.log(t["fine_length"]),
             1.0 / math.log(t["coarse_length"] / t["fine_length"]), length, t["shape_drift"]]
        code = ROLLABILITY_NULL_POINT if t.get("shape_selection", "none") == "rollability" else LAWS["null_point"]
    else:
        p = [t["drift_speed"], math.log(t["pivot_length"]), t["shape_drift"]]
        code = LAWS[t["law"]]
    return code, np.array(p, dtype=float)


def segregation_number(t: dict, length: float) -> float:
    """Dimensionless segregation (Peclet) number of a ``transport`` section: drift across L over diffusion.

    ``k L^2 / D`` for ``null_point``, ``a L / D`` (per e-fold of length) for
    ``uniform_drift``; ``inf`` when ``D = 0``.
    """
    D = t["diffusivity"]
    drift = t["restoring_rate"] * length if t["law"] == "null_point" else t["drift_speed"]
    return math.inf if D == 0 else drift * length / D


def stationary_cell_probabilities(t: dict, length: float, edges, u1, u2, u3) -> np.ndarray:
    """Analytic stationary probability of each cell, without abrasion, for pebbles of given half-axes.

    Parameters
    ----------
    t : dict
        Validated ``transport`` section (``diffusivity > 0``).
    length : float
        Domain length L, m.
    edges : (n_cells + 1,) array
        Cell edges, m, from 0 to L.
    u1, u2, u3 : (n,) arrays
        Sorted half-axes of the pebbles, mm (constant without abrasion).

    Returns
    -------
    (n, n_cells) array
        Row i: the stationary distribution of pebble i over the cells,
        ``exp(Phi(x) / D)`` integrated over each cell (module docstring).
        The drift is evaluated through :func:`drift_velocity` (at x = 0 it
        gives ``k m`` for null_point and ``v`` for uniform_drift).
    """
    D = t["diffusivity"]
    if not D > 0:
        raise ValueError(f"transport.diffusivity must be > 0 for a stationary density; got {D!r}")
    code, p = law_parameters(t, length)
    edges = np.asarray(edges, dtype=float)
    v0 = np.array([drift_velocity(code, p, 0.0, a, b, c) for a, b, c in zip(u1, u2, u3)])
    k = t["restoring_rate"]
    if code in (LAWS["null_point"], ROLLABILITY_NULL_POINT) and k > 0:
        from scipy.special import ndtr  # 0.3 s to import: only for a stationary density, not for every scene

        m, sd = v0 / k, math.sqrt(D / k)
        cdf = ndtr((edges[None, :] - m[:, None]) / sd)
    else:  # a drift constant in x (uniform_drift, or null_point with k = 0 and only the shape term)
        lam = v0 / D
        # integral of exp(lam x) from 0 to e, shifted by its maximum to avoid overflow
        shift = np.maximum(lam * length, 0.0)
        with np.errstate(invalid="ignore", divide="ignore"):
            cdf = np.where(np.abs(lam[:, None]) * length > 1e-12,
                           (np.exp(lam[:, None] * edges[None, :] - shift[:, None])
                            - np.exp(-shift[:, None])) / lam[:, None],
                           edges[None, :] * np.exp(-shift[:, None]))
    mass = np.diff(cdf, axis=1)
    return mass / mass.sum(axis=1, keepdims=True)


@numba.njit(cache=True)
def reflect(x, length, reflect_offshore):
    """Mirror image of ``x`` (m) into ``[0, L]`` (berm crest reflecting; ``x = 0`` too if ``reflect_offshore``).

    O(1) work whatever the step: a walk reflected at both walls is periodic
    with period ``2 L``, so positions more than one image away are folded modulo
    ``2 L``. The one-image cases (every step shorter than ``L``) are the plain
    mirror images ``-x`` and ``2 L - x``. With an absorbing seaward edge one
    reflection at the berm is all there is; a result ``< 0`` has left.
    """
    if x < 0.0 and reflect_offshore:
        x = -x
    if x > length:
        if reflect_offshore and x > 2.0 * length:
            x = x % (2.0 * length)
        if x > length:
            x = 2.0 * length - x
    return x


@numba.njit(inline="always")
def walked(x, v, dt, sig, g, noise):
    """``x + (v dt + sig xi)``: the Euler-Maruyama step of the cross-shore walk (both paths),
    ``xi`` one unit increment from the inline stream ``g`` (``noise``: 0 normal, 1 two-point;
    :func:`beachsim.beach.engine.inline_draws.walk_increment`)."""
    return x + (v * dt + sig * walk_increment(g, noise))  # this association: the step's numbers since issue 13


# the step of one pebble, shared by random_walk_step and the fused walk across and along the shore
# (beachsim.beach.processes.fused_walk), so that both draw the same numbers in the same order
@numba.njit(inline="always")
def walked_x(F, i, g, law, p, D, dt, sig, length, reflect_offshore, ln_memo, u3_memo, noise):
    """``x`` (m) of pebble ``i`` after one Euler-Maruyama step (:func:`random_walk_step`; ``sig = sqrt(2 D dt)``).

    Draws from the inline stream ``g``: one unit increment (``noise``: 0 normal, 1 two-point), and a uniform
    for the Brownian bridge at an absorbing seaward edge. A result ``< 0`` has left through it.
    """
    x = F[X, i]
    u3 = F[U3, i]
    if u3_memo[i] == u3:
        lnl = ln_memo[i]
    else:
        lnl = ln_length(u3)
        ln_memo[i] = lnl
        u3_memo[i] = u3
    x = walked(x, drift_velocity_ln(law, p, x, F[U1, i], F[U2, i], u3, lnl), dt, sig, g, noise)
    x = reflect(x, length, reflect_offshore)
    if not reflect_offshore and x >= 0.0:
        # Brownian bridge: a path from x0 to x may have crossed 0 within the step, with
        # probability exp(-x0 x / (D dt)) whatever the drift; such a pebble is put outside
        x0 = F[X, i]
        if x0 * x < 20.0 * D * dt and random(g) < math.exp(-x0 * x / (D * dt)):
            x = -x if x > 0.0 else -1e-300
    return x


@numba.njit(parallel=True, cache=True)
def random_walk_step(F, status, cell, n, streams, law, p, D, dt, length, n_cells, reflect_offshore, ln_memo, u3_memo,
                     noise):
    """One Euler-Maruyama step of every active pebble; stream ``s`` serves the ``s``-th slice of pebbles.

    ``ln_memo``, ``u3_memo`` (capacity float64, scratch kept between calls) remember, for each
    position, the last ``ln_length(u3)`` computed there and the ``u3`` it was computed from. The
    log is reused when the pebble now at that position has exactly that ``u3``: ``ln_length`` is a
    function of ``u3`` alone, so the result is the same bit for bit whichever pebble it is. With
    Strang splitting the second half-step of one step and the first of the next see the same
    sizes (abrasion is not between them), which saves one log per pebble and step.

    Parameters
    ----------
    F : (4, capacity) float64
        Hot rows; ``x`` (m) is updated, ``u1, u2, u3`` (mm) are read.
    status, cell : (capacity,) int8, int32
        Only ``ACTIVE`` pebbles move; ``cell`` is updated.
    n : int
        Pebbles held.
    streams : (n_streams,) uint64
        The transport streams' states (:meth:`beachsim.beach.engine.process.Context.stream_states`):
        numpy's own draws, inlined (:mod:`beachsim.beach.engine.inline_draws`).
    law, p : int, float64 array
        Drift law code and packed parameters (:func:`law_parameters`).
    D, dt : float
        Diffusivity (m^2 per time unit) and step (time units).
    length, n_cells : float, int
        Domain length (m) and cell count.
    reflect_offshore : bool
        True: ``x = 0`` reflects; False: crossings (including Brownian-bridge ones) end at ``x < 0``.
    ln_memo, u3_memo : (capacity,) float64
        The remembered logs (above).
    noise : int
        The walk's unit increment (:data:`beachsim.beach.engine.inline_draws.NOISES`): 0 normal, 1 two-point.
    """
    n_streams = streams.shape[0]
    sig = math.sqrt(2.0 * D * dt)
    inv_dx = n_cells / length
    for s in prange(n_streams):
        g = stream_state(streams, s)
        for i in range(s * n // n_streams, (s + 1) * n // n_streams):
            if status[i] != ACTIVE:
                continue
            x = walked_x(F, i, g, law, p, D, dt, sig, length, reflect_offshore, ln_memo, u3_memo, noise)
            F[X, i] = x
            cell[i] = cell_index(x, inv_dx, n_cells)


class Transport(Process):
    """Size-selective drift plus random walk (module :mod:`beachsim.beach.processes.transport`)."""

    name = "transport"
    section_doc = "Size-selective drift plus a random walk (process `transport`)."
    parameters = {
        "law": Key("str", "null_point", "-", "drift law: null_point (each size has its own equilibrium "
                   "position) or uniform_drift (drift speed by size, constant in x)",
                   choices=DRIFT_LAWS),
        "diffusivity": Key("float", 0.5, "m^2 per time unit", "random-walk diffusivity D", lo=0.0),
        "restoring_rate": Key("float", 5.0, "1 per time unit", "null_point: rate k of the drift "
                              "k (x_eq(length) - x) towards the null point", lo=0.0),
        "fine_length": Key("float", 2.0, "mm", "null_point: length whose null point is x = 0",
                           lo=0.0, lo_open=True),
        "coarse_length": Key("float", 128.0, "mm", "null_point: length whose null point is x = L",
                             lo=0.0, lo_open=True),
        "drift_speed": Key("float", 1.0, "m per time unit", "uniform_drift: speed a in a ln(length / "
                           "pivot_length) (coarse up-beach, fine seaward)", lo=0.0),
        "pivot_length": Key("float", 40.0, "mm", "uniform_drift: length with zero drift",
                            lo=0.0, lo_open=True),
        "shape_drift": Key("float", 0.0, "m per time unit", "legacy phenomenological shape term: extra "
                           "up-beach drift per unit flatness y2 - y1 (superseded by shape_selection)", lo=0.0),
        "shape_selection": Key("str", "none", "-", "null_point: shape-selective return (rollability: the "
                               "backwash return k (L - x_eq) is weighted by the rollability S/I = y1/y2, so "
                               "discs and blades strand up-beach of spheres and rods of the same length; "
                               "none: size only)", choices=SHAPE_SELECTIONS),
        "noise": Key("str", "gaussian", "-", "the walk's increments: gaussian (normal, Euler-Maruyama) or two_point "
                     "(+-1 with probability 1/2, the simplified weak Euler scheme: same weak order, about 5 % off a "
                     "step; docs/accuracy.md)", choices=NOISES),
    }
    operator = "transport"
    clock = "transport"  # a time forcing scales the drift and the walk (beachsim.beach.processes.forcing)
    after = ("supply",)  # new pebbles move in the step they arrive
    streams = (Stream("transport", key=3, parallel=True),)
    inputs = {"offshore_boundary": Input("'reflecting' or 'absorbing' (a Brownian-bridge crossing leaves; process "
                                         "export sets it)", "reflecting")}
    reads = ("x", "u1", "u2", "u3", "status")
    writes = ("x", "cell")
    doc = ("drift by size (and shape) plus a random walk, reflecting at the berm crest and, "
           "without `export`, at the seaward edge")

    def __init__(self, cfg, ctx: Context):
        super().__init__(cfg, ctx)
        self.law, self.p = law_parameters(self.params, ctx.length)
        self.noise = NOISES.index(self.params["noise"])
        self._ln_memo = self._u3_memo = np.zeros(0)  # logs of sizes kept between half-steps (random_walk_step)

    @classmethod
    def check_config(cls, cfg: dict, source: str) -> None:
        t = cfg["transport"]
        if t["shape_selection"] != "none" and t["law"] != "null_point":
            raise ConfigError(source, "transport.shape_selection", f"{t['shape_selection']!r} needs "
                              f"transport.law = 'null_point'; got law {t['law']!r}")
        if not t["fine_length"] < t["coarse_length"]:
            raise ConfigError(source, "transport.coarse_length", f"must exceed transport.fine_length = "
                              f"{t['fine_length']!r}; got {t['coarse_length']!r}")
        dt = cfg["time"]["dt"]
        if "transport" in cfg["processes"] and t["law"] == "null_point" and t["restoring_rate"] * dt >= 1.0:
            raise ConfigError(source, "time.dt", f"restoring_rate * dt must be < 1 (an explicit step would "
                              f"overshoot the null point); got dt={dt!r} with transport.restoring_rate="
                              f"{t['restoring_rate']!r}")

    @property
    def reflect_offshore(self) -> bool:
        """The seaward edge reflects (else a pebble crossing it leaves: input ``offshore_boundary``)."""
        return self.inputs["offshore_boundary"] == "reflecting"

    @classmethod
    def check_bounds(cls, cfg: dict, source: str) -> None:
        D, dt = cfg["transport"]["diffusivity"], cfg["time"]["dt"]
        if not math.isfinite(2.0 * D * dt):
            raise ConfigError(source, "transport.diffusivity", f"the random-walk step sqrt(2 D dt) overflows "
                              f"float64; got diffusivity={D!r} with time.dt={dt!r}")

    @classmethod
    def bytes_per_pebble(cls, cfg: dict) -> int:
        """The remembered log of each position's size and the size it belongs to (2 f8)."""
        return 16

    @classmethod
    def time_step_limit(cls, level, get) -> float | None:
        """The null-point drift's ``restoring_rate * dt`` is kept at most what the level measured."""
        if get("law") != "null_point":
            return None
        k = float(get("restoring_rate"))
        return level.beach_kdt / k if k > 0.0 else None

    def memo(self, state: PebbleState):
        """The remembered logs of sizes by position and the sizes they belong to (:func:`random_walk_step`)."""
        if self._u3_memo.size < state.capacity:  # NaN equals no size: the first step computes every log
            self._ln_memo = np.zeros(state.capacity)
            self._u3_memo = np.full(state.capacity, np.nan)
        return self._ln_memo, self._u3_memo

    def step(self, state: PebbleState, t: float, dt: float) -> None:
        self.memo(state)
        random_walk_step(state.F, state.status, state.cell, state.n, self.ctx.stream_states("transport"), self.law,
                   self.p, self.params["diffusivity"], dt, self.ctx.length, self.ctx.n_cells,
                   self.reflect_offshore, self._ln_memo, self._u3_memo, self.noise)

    def attrs(self) -> dict:
        return {"segregation_number": segregation_number(self.params, self.ctx.length),
                "offshore_boundary": "reflecting" if self.reflect_offshore else "absorbing"}
