"""Calibration of a beach scene against observations: design, Nelder-Mead, curvature, all on dask.

:func:`calibrate` minimises the chi-square misfit of
:mod:`beachsim.calibration.misfit` over the fitted keys, in three phases,
every candidate evaluated as ``members`` ordinary beach runs through the
ensemble's member runner (:func:`beachsim.ensemble.evaluate`, via
:func:`beachsim.calibration.members.evaluate_candidates`) on a
``dask.distributed`` client (:func:`beachsim.ensemble.open_client`:
embedded ``LocalCluster`` by default, a scheduler by address), so a scene
with user processes (``processes=``, ``beachsim calibrate --process``)
calibrates like any other:

1. **design**: the centre of the box and a scrambled Sobol set
   (``scipy.stats.qmc``) of ``max(8, 4 d)`` points rounded up to a power of
   two, all submitted at once (this phase uses every worker); the design
   fixes the model's Monte Carlo noise (:meth:`Misfit.set_noise`) and gives
   the start: its best point;
2. **search**: ``scipy.optimize.minimize(method="Nelder-Mead")`` in the
   unit-scaled box from that start (initial simplex 0.15 per axis,
   ``xatol = 0.005``, ``fatol = 0.2`` in chi-square units). Nelder-Mead
   needs no gradient, which a Monte Carlo misfit does not have (even with
   common random numbers it is only piecewise smooth: pair matchings and
   cell changes are discrete), tolerates the small remaining roughness, and
   in the few dimensions a field survey constrains (1 to 5 keys) converges
   in tens of evaluations; population methods (differential evolution,
   CMA-ES) would need hundreds of candidates of several beach runs each.
   Each evaluation runs its members in parallel;
3. **curvature**: a stencil around the search's best point (one batch per
   step size), then a quadratic fitted to every candidate of the three
   phases within a misfit window above the minimum; its minimum is the
   estimate, its curvature the covariance (the sandwich
   ``4 H^-1 (R^T S R) H^-1``, which counts the correlations of the compared
   numbers) and the local identifiability verdicts
   (:mod:`beachsim.calibration.curvature`);
4. **profile**: for each key, :data:`~beachsim.calibration.profile.N_PROFILE`
   candidates over its whole range in one batch; a key whose profile does
   not rise above the misfit's noise, and stay above it out to the range's
   bound, on both sides is unidentifiable, with the reason
   (:mod:`beachsim.calibration.profile`); in the same batch, with
   ``interval="profile"`` (the default for one key),
   :data:`~beachsim.calibration.profile.N_INTERVAL` candidates per key over
   the estimate +- 3 curvature standard errors, whose smoothed profile gives
   the standard errors (the profile-likelihood interval).

``optimizer="cma"`` replaces Nelder-Mead in phase 2 with CMA-ES (the ``cma``
package, imported only then): one population per batch, so it keeps the
workers busy; docs/calibration.md compares the two on the twins.

**Common random numbers**: every candidate runs the same member seeds,
:func:`beachsim.ensemble.member_seeds` (``seed``, ``members``), so two
candidates differ by their parameters only, and differences of ``J``
between nearby candidates are not swamped by Monte Carlo noise.
"""
from __future__ import annotations

import math
import os
import time
from dataclasses import dataclass, field

import numpy as np
from scipy.stats import qmc

from beachsim.beach.processes import PROCESSES
from beachsim.beach.schema import validate_config
from beachsim.calibration import curvature as cv
from beachsim.calibration import profile as pf
from beachsim.calibration.members import evaluate_candidates
from beachsim.calibration.misfit import Misfit
from beachsim.calibration.parameters import CalibrationError, Parameter, check_parameters, with_values
from beachsim.calibration.search import FATOL, OPTIMIZERS, cma_search, nelder_mead_search, stencil
from beachsim.ensemble import member_seeds, open_client
from beachsim.ensemble.runners import runner_pool

#: how the standard errors are obtained (``calibrate(interval=)``, ``beachsim calibrate --interval``): the
#: profile-likelihood interval (:func:`beachsim.calibration.profile.interval`), the curvature at the estimate,
#: or ``auto``: the profile for a one-key fit, the curvature for several keys. Chosen by the coverage study
#: (docs/calibration.md, "Honest uncertainty"): with the profile the restoring rate's rms z went from 1.57 to
#: 1.44 and the diffusivity's stayed at 1.24, but along the valley of the 2-key friction fit (not a profile
#: re-minimised over the other key, and the friction misfit is rough) nu_s's went from 1.17 to 1.46
INTERVALS = ("auto", "profile", "curvature")


@dataclass
class CalibrationResult:
    """Fitted values with uncertainties, the misfit history and the run count.

    Attributes
    ----------
    parameters : list of Parameter
    values, std : dict
        Key -> fitted value and its standard error (key's unit; ``inf``: unidentifiable direction).
    covariance : (d, d) array
        In the keys' units.
    identifiable : dict
        Key -> bool (:mod:`beachsim.calibration.curvature`).
    misfit : float
        ``J`` at the fit; ``n_terms`` compared numbers.
    history : list of dict
        Every candidate: ``phase`` (design, search, curvature), the values, ``misfit``.
    n_runs : int
        Beach runs made.
    method : str
        ``"general"`` (beach runs) or ``"fixed point"`` (box flow, no run).
    reasons : dict
        Key -> why it is unidentifiable (``""`` when identifiable).
    profiles : dict
        Key -> its :class:`beachsim.calibration.profile.Profile` (general path).
    optimizer : str
        The search phase's optimiser (:data:`OPTIMIZERS`).
    interval : str
        How ``std``, ``std_low`` and ``std_high`` were obtained (:data:`INTERVALS`).
    diagnostics : dict
        ``std_curvature``: key -> the standard error from ``2 H^-1`` plus the
        members' roughness alone (before the sandwich), for the coverage study;
        ``misfit_searched``: ``J`` at the search's best point; ``std_low``,
        ``std_high``: key -> the asymmetric standard errors below and above
        the estimate (the local fit's ``J_min + 1`` crossings, scaled to
        ``std``, through the key's log or linear scale; ``std`` where a
        side has no crossing); ``std_low_curvature``, ``std_high_curvature``:
        the same from the curvature alone (equal to ``std_low``, ``std_high``
        with ``interval="curvature"``); ``std_sandwich``: key -> ``std`` from the
        curvature alone (the sandwich and the members' share); ``interval_profile``: key -> the
        profile-likelihood interval's grid (``t``, ``misfit``), its smoothed
        minimum ``t_min`` and residual sd.
    """

    parameters: list
    values: dict
    std: dict
    covariance: np.ndarray
    identifiable: dict
    misfit: float
    n_terms: int
    history: list = field(default_factory=list)
    n_runs: int = 0
    members: int = 0
    seed: int = 0
    wall_time: float = 0.0
    method: str = "general"
    config: dict = field(default_factory=dict)
    best: list = field(default_factory=list)
    misfit_model: Misfit | None = None
    notes: list = field(default_factory=list)
    reasons: dict = field(default_factory=dict)
    profiles: dict = field(default_factory=dict)
    optimizer: str = "nelder-mead"
    diagnostics: dict = field(default_factory=dict)
    interval: str = "curvature"


class _Evaluator:
    """Candidates -> misfits through dask, with a cache and a history."""

    def __init__(self, client, config, params, misfit, seeds, processes=None, source="scene", resume=None,
                 runners=None):
        self.client, self.config, self.params, self.misfit = client, config, params, misfit
        self.runners = runners  # the workers' member runners: batches without the scheduler
        self.processes, self.source, self.resume = processes, source, resume
        self.seeds = [int(s) for s in seeds]
        self.cache: dict[tuple, list] = {}
        self.history: list[dict] = []
        self._scaled: list[tuple] = []  # the scaled point of each history entry (its cache key)
        self.n_runs = 0

    def _values(self, s):
        return {p.key: p.value(v) for p, v in zip(self.params, s)}

    def members(self, points) -> list[list[dict]]:
        """Run (or recall) the members of every point at once."""
        keys = [tuple(np.round(np.asarray(s, dtype=float), 12)) for s in points]
        todo = list(dict.fromkeys(k for k in keys if k not in self.cache))
        if todo:
            res = evaluate_candidates(self.client, self.config, [self._values(k) for k in todo], self.seeds,
                                      self.misfit.plan, processes=self.processes, source=self.source,
                                      resume=self.resume, runners=self.runners)
            self.n_runs += len(todo) * len(self.seeds)
            for k, r in zip(todo, res):
                self.cache[k] = r
        return [self.cache[k] for k in keys]

    def points(self) -> tuple[np.ndarray, np.ndarray]:
        """Every distinct candidate evaluated so far (scaled) and its misfit.

        The scaled points are the ones evaluated (the members' cache keys), not
        ``p.scaled`` of the history's values: that round trip (``exp`` then ``log``)
        can move a point in its last bits and make a cached candidate run again.
        """
        seen = {}
        for key, h in zip(self._scaled, self.history):
            seen[key] = h["misfit"]
        return np.array(list(seen)), np.array(list(seen.values()))

    def __call__(self, points, phase: str) -> np.ndarray:
        out = []
        for s, mem in zip(points, self.members(points)):
            j = self.misfit(mem)
            self.history.append({"phase": phase, **self._values(s), "misfit": j})
            self._scaled.append(tuple(np.round(np.asarray(s, dtype=float), 12)))
            out.append(j)
        return np.array(out)


def process_sections(processes: dict | None = None) -> dict[str, str]:
    """Configuration section -> the process that owns it, from the processes' declarations.

    Every process of :data:`beachsim.beach.processes.PROCESSES` and of
    ``processes`` (user classes, name -> class, replacing a shipped one of
    the same name) that declares ``parameters`` owns its ``section``; a key
    of that section only acts when the scene runs the process.
    """
    classes = {**PROCESSES, **(processes or {})}
    return {cls.section: name for name, cls in classes.items() if cls.parameters and cls.section}


def _design(d: int, seed: int) -> np.ndarray:
    n = 2 ** math.ceil(math.log2(max(8, 4 * d)))
    pts = qmc.Sobol(d, scramble=True, seed=seed).random(n)
    return np.vstack([np.full(d, 0.5), pts])


def calibrate(config: dict, observed, fit, *, members: int = 2, seed: int = 0, client=None,
              scheduler: str | None = None, workers: int | None = None, maxfev: int = 60,
              source: str = "<scene>", processes: dict | None = None,
              resume: str | os.PathLike | None = None, dashboard: bool = False,
              log=None, optimizer: str = "nelder-mead", profile: bool = True,
              interval: str = "auto") -> CalibrationResult:
    """Fit scene keys to observations with beach runs on dask (module docstring).

    Parameters
    ----------
    config : dict
        A beach scene (validated here).
    observed : Targets or PebbleSample
        From :func:`beachsim.observations.read_targets` / :func:`read_pebbles`.
    fit : list of Parameter or of ``"KEY=LO:HI"``
        Float keys of the scene's schema (the keys of ``processes`` included).
    members : int
        Beach runs per candidate (>= 2: the Monte Carlo variance needs two).
    seed : int
        Root of the member seeds (common to every candidate).
    client, scheduler, workers
        Where the runs go (:func:`beachsim.ensemble.open_client`).
    maxfev : int
        Most evaluations (candidates) of the search phase.
    source : str
        The scene's name in error messages.
    processes : dict, optional
        User process classes (name -> class) the scene may list, as for
        :class:`beachsim.beach.Beach`; they travel to the workers as in
        :func:`beachsim.ensemble.evaluate`.
    resume : path, optional
        A directory that keeps every finished member (``evaluate(...,
        resume=)``). A calibration started again with the same arguments
        and directory retraces the same candidates (the design, Nelder-Mead
        and the stencil are deterministic given the misfits) and runs only
        the members not found there: its result is bit for bit the one an
        uninterrupted calibration gives. ``n_runs`` still counts every
        member the calibration used.
    dashboard, log
        Start the embedded cluster's dashboard (127.0.0.1) and give its
        address to ``log(message)`` (:func:`beachsim.ensemble.open_client`).
    optimizer : {"nelder-mead", "cma"}
        The search phase: Nelder-Mead (one candidate at a time) or CMA-ES
        (the ``cma`` package; a population of candidates at a time, run
        together on the workers). docs/calibration.md compares them.
    profile : bool
        Run the profile check of identifiability (:mod:`beachsim.calibration.profile`;
        ``N_PROFILE`` candidates per key, one batch).
    interval : {"auto", "profile", "curvature"}
        The standard errors: from the profile-likelihood interval (``N_INTERVAL`` more
        candidates per key, in the profile check's batch; ``std_low`` and ``std_high`` its
        half-widths, ``std`` their mean, the covariance scaled to it) or from the curvature at
        the estimate alone; ``auto``: the profile for one key, the curvature for several
        (:data:`INTERVALS`). docs/calibration.md ("Honest uncertainty") measures both.

    Returns
    -------
    CalibrationResult

    Raises
    ------
    CalibrationError
        An invalid fit, member count or ``maxfev``; a fitted key of a process
        the scene does not run; a failed member.
    """
    t0 = time.monotonic()
    params = check_parameters(fit, processes)
    if isinstance(members, bool) or not isinstance(members, int) or members < 2:
        raise CalibrationError(f"members: {members!r} is not allowed; allowed: an integer >= 2")
    if optimizer not in OPTIMIZERS:
        raise CalibrationError(f"optimizer: {optimizer!r} is not allowed; allowed: {', '.join(OPTIMIZERS)}")
    if interval not in INTERVALS:
        raise CalibrationError(f"interval: {interval!r} is not allowed; allowed: {', '.join(INTERVALS)}")
    if isinstance(maxfev, bool) or not isinstance(maxfev, int) or maxfev < 1:
        raise CalibrationError(f"maxfev: {maxfev!r} is not allowed; allowed: an integer >= 1")
    cfg = validate_config(config, source, processes=processes)
    owner = process_sections(processes)
    for p in params:
        sec = p.key.split(".")[0]
        if sec in owner and owner[sec] not in cfg["processes"]:
            raise CalibrationError(f"--fit {p.key}: the scene does not run the {owner[sec]!r} process "
                                   f"(processes = {cfg['processes']})")
        if p.key in ("friction.nu_s", "friction.nu_r"):
            other = "friction.nu_r" if p.key == "friction.nu_s" else "friction.nu_s"
            if cfg["friction"][other.split(".")[1]] is None and other not in [q.key for q in params]:
                raise CalibrationError(f"--fit {p.key}: friction needs both nu_s and nu_r; fit both, or set "
                                       f"{other} in the scene")
        cfg = _set(cfg, p.key, p.value(0.5))
    validate_config(cfg, source, processes=processes)
    d2 = cfg["domain"]
    longshore = (d2["longshore_length"], d2["longshore_cells"]) if d2.get("longshore_cells") is not None else None
    misfit = Misfit(observed, d2["length"], d2["n_cells"], seed=seed, longshore=longshore)
    seeds = member_seeds(seed, members)
    d = len(params)
    if interval == "auto":
        interval = "profile" if d == 1 else "curvature"
    with open_client(scheduler, workers, client=client, dashboard=dashboard, log=log) as c, runner_pool(c) as runners:
        ev = _Evaluator(c, cfg, params, misfit, seeds, processes, source, resume, runners)
        design = _design(d, seed)
        mem = ev.members(design)
        misfit.set_noise(mem)
        js = ev(design, "design")
        i0 = int(np.argmin(js))
        start = design[i0]
        s_start = misfit.noise_sd(mem[i0])
        if optimizer == "cma":
            best, opt_note = cma_search(ev, start, maxfev, seed)
        else:
            best, opt_note = nelder_mead_search(ev, start, maxfev, max(FATOL, s_start))
        j0 = ev([best], "search")[0]
        j_searched = j0
        s_j = misfit.noise_sd(ev.members([best])[0])
        h = stencil(ev, best, j0, max(cv.RISE, 4 * s_j))
        pts, vals = ev.points()
        H, g, G, s_r, _, c3 = cv.local_fit(pts, vals, best, h, cubic=True)
        est, cov_noise = best, np.zeros((d, d))
        searched = best
        at = np.zeros(d)  # the estimate's offset from the searched point, where the Hessian is taken
        H_searched = H
        pd = bool(np.all(np.linalg.eigvalsh(H) > 0))
        if pd:
            # the minimum of the local fit: the quadratic's vertex, or with cubic terms (an asymmetric
            # misfit) Newton's stationary point from it, with the Hessian there
            cm = cv.cubic_minimum(g, H, c3) or (-np.linalg.solve(H, g), H)
            q = best + cm[0]
            if np.all(np.abs(q - best) <= 2 * h) and np.all((q >= 0) & (q <= 1)):
                est, at, H = q, cm[0], cm[1]
                Hi = np.linalg.inv(H)
                cov_noise = (s_r if np.isfinite(s_r) else s_j) ** 2 * Hi @ G @ Hi
        j_est = ev([est], "estimate")[0]
        if j_est > j0 + max(1.0, 2 * (s_r if np.isfinite(s_r) else s_j)):
            # the local fit's minimum is significantly worse than the searched point: keep the latter
            est, cov_noise, j_est, at, H = searched, np.zeros((d, d)), j0, np.zeros(d), H_searched
        j0 = j_est
        best_members = ev.members([est])[0]
        best = est
        searched_values = searched
        cov_s, flat = cv.covariance(H)
        cov_curv = cov_s + cov_noise
        if pd:
            # the sandwich: the compared numbers' correlations (observations and members) through the
            # residuals' linear response around the searched point, the same candidates as the quadratic
            m = cv.local_mask(pts, searched, h)
            R = np.array([misfit.terms(mm)[0] for mm in ev.members(pts[m])])
            cov_s = cv.sandwich(pts[m], R, searched, H, misfit.whitened_covariance(best_members), at=at)
        cov_s = cov_s + cov_noise
        se_s = np.sqrt(np.diag(cov_s))
        # the curvature's asymmetric interval: the local fit's J_min + 1 crossings along each key (its valley),
        # scaled by the standard error over the symmetric half-width sqrt(2 H^-1) (so the sandwich and the
        # members' share count as in std); scaled units, nan where a side has no crossing
        ratio = np.full(d, np.nan)
        curv_sides = np.full((d, 2), np.nan)
        convex = pd and bool(np.all(np.linalg.eigvalsh(H) > 0))
        if convex:
            ratio = se_s / np.sqrt(2.0 * np.diag(np.linalg.inv(H)))
            for i in range(d):
                curv_sides[i] = np.array(cv.crossings(g, H_searched, c3, at, H, i, reach=4 * float(h[i]))) * ratio[i]
        profiles, prof_sides, prof_diag = {}, np.full((d, 2), np.nan), {}
        tp = [pf.profile_points(best, H, i) for i in range(d)] if profile else []
        ti = []
        if interval == "profile" and convex:
            # the profile-likelihood interval's grid: the estimate +- REACH curvature standard errors per side
            ti = [pf.interval_points(best, H, i, *[x if np.isfinite(x) else se_s[i] for x in curv_sides[i]])
                  for i in range(d)]
        batch = [p for _, p in tp] + [p for _, p in ti]
        if batch:
            ev.members(np.vstack(batch))  # the check's and the interval's candidates: one batch on the workers
            jp = ev(np.vstack([p for _, p in tp]), "profile").reshape(len(tp), -1) if tp else None
            ji = ev(np.vstack([p for _, p in ti]), "interval").reshape(len(ti), -1) if ti else None
        s_est = misfit.noise_sd(best_members) if profile else np.nan
        for i, p in enumerate(params):
            if tp:
                profiles[p.key] = pf.verdict(tp[i][0], tp[i][1], jp[i], best[i], j0, s_est, p.key, p.lo, p.hi)
            if ti:
                # the points on this key's valley inside the interval grid's span: with one key every candidate
                # evaluated (design, search, stencil, profile; all on the same common random numbers), else the
                # interval's and the check's points and the estimate
                if d == 1:
                    tt, jj = ev.points()
                    tt = tt[:, 0]
                else:
                    tt = np.concatenate([ti[i][0], [best[i]]] + ([tp[i][0]] if tp else []))
                    jj = np.concatenate([ji[i], [j0]] + ([jp[i]] if tp else []))
                keep = (tt >= ti[i][0][0] - 1e-12) & (tt <= ti[i][0][-1] + 1e-12)
                t_lo, t_hi, t_min, s_rp = pf.interval(tt[keep], jj[keep], near=best[i])
                # the interval's half-widths about the smoothed profile's own minimum, applied at the estimate
                # (which differs from it by the misfit's roughness: measured from the estimate, one side of
                # a diffusivity fit's interval came out a quarter of the curvature's, docs/calibration.md)
                prof_sides[i] = np.array([t_min - t_lo, t_hi - t_min]) * ratio[i]
                prof_diag[p.key] = {"t": [float(v) for v in ti[i][0]], "misfit": [float(v) for v in ji[i]],
                                    "t_min": t_min, "residual_sd": s_rp, "n_points": int(keep.sum())}
    std_sandwich = np.sqrt(np.diag(cov_s)) * np.array([p.slope(v) for p, v in zip(params, best)])
    sides = curv_sides.copy()
    if interval == "profile":
        use = np.isfinite(prof_sides) & (prof_sides > 0)
        sides[use] = prof_sides[use]
        # the symmetric standard error: the interval's half-width where both sides have one; the covariance's
        # rows and columns scaled to it (the correlations kept)
        both = np.isfinite(sides).all(axis=1) & use.any(axis=1)
        f = np.ones(d)
        f[both] = sides[both].mean(axis=1) / se_s[both]
        cov_s = cov_s * np.outer(f, f)
        se_s = se_s * f
    scale = np.array([p.slope(v) for p, v in zip(params, best)])  # delta method at the estimate
    cov = cov_s * np.outer(scale, scale)
    std = np.sqrt(np.diag(cov))
    values = {p.key: p.value(s) for p, s in zip(params, best)}

    def in_units(sd, fallback):
        """Scaled sides (below, above) -> the key's units through its scale; ``fallback`` where a side has none."""
        lo_ = {p.key: float(values[p.key] - p.value(best[i] - sd[i, 0])) if np.isfinite(sd[i, 0])
               else float(fallback[i]) for i, p in enumerate(params)}
        hi_ = {p.key: float(p.value(best[i] + sd[i, 1]) - values[p.key]) if np.isfinite(sd[i, 1])
               else float(fallback[i]) for i, p in enumerate(params)}
        return lo_, hi_

    std_low, std_high = in_units(sides, std)
    std_low_curv, std_high_curv = in_units(curv_sides, std_sandwich)
    reasons = {}
    for i, p in enumerate(params):
        if flat[i]:
            reasons[p.key] = "flat curvature: the fitted quadratic is not convex along a direction it loads on"
        elif not se_s[i] <= cv.MAX_SE_FRACTION:
            reasons[p.key] = (f"standard error {std[i]:.3g} exceeds a quarter of the scaled range: its 2-sigma "
                              f"interval covers [{p.lo:g}, {p.hi:g}]")
        elif p.key in profiles and not profiles[p.key].identifiable:
            reasons[p.key] = profiles[p.key].reason
        else:
            reasons[p.key] = ""
    ident = {k: not r for k, r in reasons.items()}
    notes = [opt_note] if opt_note else []
    for i, p in enumerate(params):
        if interval == "profile" and np.isfinite(curv_sides[i]).any() and not np.isfinite(prof_sides[i]).all():
            sides_missing = [n for n, ok in zip(("below", "above"), np.isfinite(prof_sides[i])) if not ok]
            notes.append(f"{p.key}: the profile-likelihood interval has no J_min + 1 crossing "
                         f"{' and '.join(sides_missing)} the estimate within its grid; the curvature's side kept")
    notes.append(f"Monte Carlo noise of J: sd {s_j:.3g} at the search's best point "
                 + ", ".join(f"{p.key} = {p.value(v):.4g}" for p, v in zip(params, searched_values))
                 + ("; estimate: the minimum of the fitted quadratic" if est is not searched
                    else "; estimate: the search's best point (the fitted quadratic has no minimum near it, or a worse one)"))
    fitted_cfg = cfg
    for k, v in values.items():
        fitted_cfg = _set(fitted_cfg, k, v)
    diag = {"std_curvature": {p.key: float(np.sqrt(cov_curv[i, i]) * scale[i]) for i, p in enumerate(params)},
            "misfit_searched": float(j_searched), "std_low": std_low, "std_high": std_high,
            "std_low_curvature": std_low_curv, "std_high_curvature": std_high_curv, "interval": interval,
            "std_sandwich": {p.key: float(std_sandwich[i]) for i, p in enumerate(params)},
            "interval_profile": prof_diag}
    return CalibrationResult(params, values, {p.key: float(s) for p, s in zip(params, std)}, cov, ident,
                             float(j0), misfit.n_terms, ev.history, ev.n_runs, members, seed,
                             time.monotonic() - t0, "general", fitted_cfg, best_members, misfit, notes,
                             reasons, profiles, optimizer, diag, interval)


def _set(cfg: dict, dotted: str, value: float) -> dict:
    return with_values(cfg, {dotted: value})


__all__ = ["CalibrationResult", "calibrate", "Parameter", "process_sections", "INTERVALS"]
