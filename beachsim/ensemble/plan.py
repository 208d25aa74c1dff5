"""What an ensemble runs: the scene, its swept cases, the member seeds and each member's configuration."""
from __future__ import annotations

import copy
import hashlib
import json
from collections.abc import Iterable, Mapping
from dataclasses import dataclass

import numpy as np

from beachsim.config.keys import ConfigError
from beachsim.ensemble.seeds import member_seeds
from beachsim.scenes import ScenarioError, Scene, load_scene
from beachsim.scenes.ensemble_schema import ENSEMBLE_SCHEMA, Case, parse_sweep, sweep_cases, validate_ensemble


@dataclass
class Plan:
    """A validated ensemble.

    Attributes
    ----------
    scene : Scene
        The scene with the common overrides, its own seed (the root seed).
    members : int
        Members per case.
    seeds : numpy.ndarray of int64
        ``member_seeds(scene seed, members)``: member k's seed in every case.
    cases : list of Case
        The swept combinations (one case without overrides when nothing is swept).
    configs : list of dict
        The validated configuration of each case, with the root seed.
    source : str
        The scene's file or name (the ``source`` of each member's ``Beach``).
    """

    scene: Scene
    members: int
    seeds: np.ndarray
    cases: list[Case]
    configs: list[dict]
    source: str

    @property
    def sweep(self) -> dict:
        """Swept key -> list of values (the order of the case dimension)."""
        out: dict = {}
        for c in self.cases:
            for k, v in c.values.items():
                if v not in out.setdefault(k, []):
                    out[k].append(v)
        return out

    def member_config(self, case: int, member: int) -> dict:
        """The configuration of (case, member): the case's with ``seed = seeds[member]``.

        The same as ``load_scene(scene, overrides + case.overrides, seed=seeds[member]).config``
        (the seed key has no derived keys), i.e. ``beachsim run SCENE --set ... --seed <seed>``.
        """
        cfg = copy.deepcopy(self.configs[case])
        cfg["seed"] = int(self.seeds[member])
        return cfg

    def fingerprint(self) -> str:
        """A hash of everything that determines the members' output (configurations, seeds)."""
        blob = json.dumps({"configs": self.configs, "seeds": [int(s) for s in self.seeds],
                           "cases": [list(c.overrides) for c in self.cases]}, sort_keys=True, default=str)
        return hashlib.sha256(blob.encode()).hexdigest()[:32]


def _as_sweep(sweep) -> dict:
    """A sweep given as a dict (key -> values) or as ``--sweep`` strings ``KEY=V1,V2``."""
    if sweep is None:
        return {}
    if isinstance(sweep, Mapping):
        return {str(k): (list(v) if isinstance(v, (list, tuple)) else v) for k, v in sweep.items()}
    if isinstance(sweep, str):
        sweep = [sweep]
    out: dict = {}
    for expr in sweep:
        k, v = parse_sweep(expr)
        if k in out:
            raise ScenarioError(f"--sweep {expr!r}: {k} is swept twice; give all its values in one --sweep")
        out[k] = v
    return out


def plan_ensemble(scene, *, members: int | None = None, sweep=None, overrides: Iterable[str] = (),
                  processes: dict | None = None) -> Plan:
    """Validate an ensemble: the scene, the members and every swept case.

    Parameters
    ----------
    scene : str, path, mapping or Scene
        A shipped scene name, a TOML file, a configuration dict, or a scene
        from :func:`beachsim.scenes.load_scene` (then ``overrides`` must be empty).
    members : int, optional
        Members per case (default: the scene's ``ensemble.members``).
    sweep : dict or iterable of str, optional
        Swept key -> list of values, or ``"KEY=V1,V2"`` strings (``--sweep``);
        added to (and for the same key replacing) the scene's ``ensemble.sweep``.
    overrides : iterable of str
        ``KEY=VALUE`` overrides common to all members.
    processes : dict, optional
        User process classes (name -> class); they must be importable on the workers.

    Raises
    ------
    ScenarioError
        An invalid scene, override, member count or swept value (nothing runs).
    """
    if isinstance(scene, Scene):
        if list(overrides):
            raise ValueError("overrides: give them to load_scene with the scene, or pass the scene's name")
        sc = scene
        processes = processes if processes is not None else sc.processes
        base = sc.path if sc.path is not None else dict(sc.config)
        overrides = list(sc.overrides)
    else:
        overrides = list(overrides)
        sc = load_scene(scene, overrides, processes=processes)
        base = scene
    if not sc.scene_kind.ensembles:
        raise ScenarioError(f"{sc.path or sc.name}: ensembles run beach scenes; this is a {sc.kind} experiment "
                            "scene")
    src = str(sc.path or sc.name)
    try:
        n = sc.ensemble["members"] if members is None else \
            ENSEMBLE_SCHEMA["ensemble"]["members"].check(members, "ensemble.members", f"{src} (--members)")
        merged = {**sc.ensemble["sweep"], **_as_sweep(sweep)}
        ens = validate_ensemble({"members": n, "sweep": merged}, {}, src, None)
    except ConfigError as e:
        raise ScenarioError(str(e)) from e
    cases = sweep_cases(ens["sweep"])
    configs = []
    for c in cases:
        try:
            configs.append(load_scene(base, overrides + list(c.overrides), processes=processes,
                                      name=sc.name).config if c.overrides else copy.deepcopy(sc.config))
        except ScenarioError as e:
            raise ScenarioError(f"sweep case {c.index} ({', '.join(c.overrides)}): {e}") from e
    return Plan(scene=sc, members=int(n), seeds=member_seeds(int(sc.config["seed"]), int(n)), cases=cases,
                configs=configs, source=src)
