"""Experiment scenes: the paper's deterministic and multi-body experiments as scene files.

A scene with a top-level ``[experiment]`` table names one of
:data:`EXPERIMENT_KINDS`; its keys are declared in :data:`EXPERIMENT_SCHEMA`
with the same :class:`beachsim.config.keys.Key` type and checker as the
beach scenes. ``kinds`` on a key names the experiment kinds that use it;
a key of another kind is refused.
"""
from __future__ import annotations

from collections.abc import Mapping

from beachsim.box.analysis import critical_friction
from beachsim.box.friction import friction_law, friction_law_names
from beachsim.config.accuracy import LEVEL_NAMES, apply_level
from beachsim.config.keys import ConfigError, Key, keys_table_markdown, validate_sections
from beachsim.config.options import ADAPTIVE_METHODS
from beachsim.multibody.experiments import SIGMAS
from beachsim.multibody.process import DEFAULT_SIGMA_RULE, SIGMA_RULES

#: kinds of experiment scene and what each reproduces
EXPERIMENT_KINDS = {
    "steady_state": "steady-state flow (eq steady / yf_stat) of pebbles in a frozen abrader: Type I and II "
                    "trajectories and loitering points (paper Fig. 2a, 4)",
    "self_dual": "self-dual flow with friction (eq yf_self) from several shapes: attractor or saddle at the "
                 "friction's fixed point (paper Fig. 5)",
    "sigma_sweep": "multi-body process with sigma-omission (section 5) over a range of sigma and seeds: the "
                   "convergence measure against sigma (paper Fig. 8)",
}


#: the accuracy target (``beachsim.config.accuracy.TARGETS``) of each experiment kind's numerical settings
EXPERIMENT_TARGETS = {"steady_state": "flow_scene", "self_dual": "flow_scene", "sigma_sweep": "sigma_sweep"}

_K_FLOW = ("steady_state", "self_dual")
EXPERIMENT_SCHEMA: dict[str, dict[str, Key]] = {
    "experiment": {
        "kind": Key("str", None, "-", "which experiment", choices=tuple(EXPERIMENT_KINDS), required=True),
        "title": Key("str", "", "-", "title of the run (netCDF global attribute)"),
        "seed": Key("int", 0, "1", "root seed of numpy's SeedSequence (sigma_sweep)", lo=0, hi=2**63 - 1),
        "method": Key("str", "DOP853", "-", "integrator of beachsim.box.flows", choices=ADAPTIVE_METHODS, kinds=_K_FLOW),
        "rtol": Key("float", 1e-10, "1", "relative tolerance of the integrator", lo=0.0, hi=1e-3, lo_open=True,
                       kinds=_K_FLOW),
    },
    "friction": {
        "law": Key("str", "none", "-", "friction law (box limit) of beachsim.box.friction",
                      choices=friction_law_names),
        "nu_s": Key("float", None, "mm per time unit", "sliding coefficient (None: from fixed_point)",
                       lo=0.0, nullable=True),
        "nu_r": Key("float", None, "mm per time unit", "rolling coefficient (None: from fixed_point)",
                       lo=0.0, nullable=True),
        "fixed_point": Key("point", None, "1", "(y1, y2) of the self-dual fixed point; nu_s, nu_r from "
                              "beachsim.box.flows.critical_friction", nullable=True),
    },
    "pebbles": {
        "y0": Key("boxes", None, "1, 1, mm", "initial pebbles [y1, y2, y3]", kinds=_K_FLOW, required=True),
        "names": Key("str_list", [], "-", "a name per pebble (default run_0, run_1, ...)", kinds=_K_FLOW),
    },
    "abrader": {
        "z": Key("boxes", [[1.0, 1.0, 0.5]], "1, 1, mm", "frozen abrader [z1, z2, z3]: one for all pebbles "
                    "or one per pebble", kinds=("steady_state",)),
    },
    # defaults: those of beachsim.multibody.experiments (imported from there)
    "sweep": {
        "sigmas": Key("sigma_list", [float(s) for s in SIGMAS], "1",
                         "omission thresholds sigma on |log(y3_i / y3_j)| (inf: no omission)", lo=0.0,
                         lo_open=True, kinds=("sigma_sweep",)),
        "n_seeds": Key("int", 4, "1", "independent runs per sigma (seeds experiment.seed + 0, 1, ...)", lo=1,
                          hi=1000, kinds=("sigma_sweep",)),
        "n_pebbles": Key("int", 64, "1", "pebbles per run (almost identical at the start)", lo=2, hi=10 ** 6,
                            kinds=("sigma_sweep",)),
        "dt": Key("float", 1e-4, "time per mm", "relative step: dt times the geometric-mean size (a step "
                     "in shape time)", lo=0.0, hi=0.1, lo_open=True, kinds=("sigma_sweep",)),
        "tau": Key("float", 0.3, "time per mm", "shape time at which the convergence measure is taken",
                      lo=0.0, hi=10.0, lo_open=True, kinds=("sigma_sweep",)),
        "sigma_rule": Key("str", DEFAULT_SIGMA_RULE, "-", "reading of the omission rule (docs/markov.md)",
                             choices=tuple(SIGMA_RULES), kinds=("sigma_sweep",)),
    },
}


_ACCURACY = Key("str", None, "-", "numerical accuracy level (docs/accuracy.md)", choices=LEVEL_NAMES)


def _applies(kind):
    def why(dotted, k):
        if k.kinds and kind not in k.kinds:
            return f"not used by experiment kind {kind!r} (only by {', '.join(k.kinds)})"
        return None
    return why


def validate_experiment(raw: Mapping, source: str = "<config>") -> dict:
    """Check an experiment scene against :data:`EXPERIMENT_SCHEMA`; returns it with defaults filled.

    Keys of sections that the chosen kind does not use are rejected (naming
    the kinds that use them), so a scene never carries settings that do nothing.

    Raises
    ------
    ConfigError
        Naming the source, the dotted key, the value and the allowed range.
    """
    raw = dict(raw)
    exp = raw.get("experiment")
    kind = None
    if isinstance(exp, Mapping):
        kind = EXPERIMENT_SCHEMA["experiment"]["kind"].check(exp.get("kind"), "experiment.kind", source)
    if raw.get("accuracy") is not None:
        # a level fills experiment.method / experiment.rtol or sweep.dt unless the scene sets them
        _ACCURACY.check(raw["accuracy"], "accuracy", source)
        if kind not in EXPERIMENT_TARGETS:
            raise ConfigError(source, "experiment.kind", f"an accuracy level needs one of "
                              f"{sorted(EXPERIMENT_TARGETS)}; got {kind!r}")
        raw = apply_level(raw, EXPERIMENT_TARGETS[kind], source=source)
    raw = {k: v for k, v in raw.items() if k != "accuracy"}
    why = _applies(kind)
    full = validate_sections(raw, EXPERIMENT_SCHEMA, source, skip=why)
    out = {sec: {n: v for n, v in vals.items() if why(f"{sec}.{n}", EXPERIMENT_SCHEMA[sec][n]) is None}
           for sec, vals in full.items()}
    _exp_relations(out, source)
    return {s: v for s, v in out.items() if v}


def _exp_relations(c: dict, source: str) -> None:
    f = c["friction"]
    given = f["nu_s"] is not None, f["nu_r"] is not None
    if given[0] != given[1]:
        raise ConfigError(source, "friction.nu_s", f"give both nu_s and nu_r, or neither; got nu_s={f['nu_s']!r}, "
                            f"nu_r={f['nu_r']!r}")
    if f["law"] == "none" and (given[0] or f["fixed_point"] is not None):
        raise ConfigError(source, "friction.law", "is 'none' but friction coefficients or a fixed point are "
                            "given; allowed with them: " + ", ".join(map(repr, friction_law_names(friction=True))))
    if f["law"] != "none":
        if given[0] and f["fixed_point"] is not None:
            raise ConfigError(source, "friction.fixed_point", f"give either nu_s and nu_r or fixed_point, not "
                                f"both; got fixed_point={f['fixed_point']!r}")
        if not given[0] and f["fixed_point"] is None:
            raise ConfigError(source, "friction.fixed_point", f"law {f['law']!r} needs nu_s and nu_r or a "
                                f"fixed_point; got neither")
        if f["fixed_point"] is not None and not friction_law(f["law"]).critical:
            raise ConfigError(source, "friction.fixed_point", f"law {f['law']!r} has no critical friction; give "
                                f"nu_s and nu_r, or one of {friction_law_names(critical=True)!r}")
    kind = c["experiment"]["kind"]
    if kind in _K_FLOW:
        n = len(c["pebbles"]["y0"])
        names = c["pebbles"]["names"]
        if names and len(names) != n:
            raise ConfigError(source, "pebbles.names", f"needs one name per pebble ({n}); got {len(names)}")
        if names and len(set(names)) != len(names):
            raise ConfigError(source, "pebbles.names", f"names must be distinct; got {names!r}")
    if kind == "steady_state":
        nz = len(c["abrader"]["z"])
        if nz not in (1, len(c["pebbles"]["y0"])):
            raise ConfigError(source, "abrader.z", f"needs 1 abrader or one per pebble "
                                f"({len(c['pebbles']['y0'])}); got {nz}")
    if kind == "sigma_sweep" and (f["law"] == "none" or f["fixed_point"] is None):
        raise ConfigError(source, "friction.fixed_point", f"sigma_sweep measures convergence to the fixed point "
                            f"of a friction law: give friction.law and friction.fixed_point (not nu_s, nu_r); got "
                            f"law={f['law']!r}, fixed_point={f['fixed_point']!r}")


def experiment_friction(cfg: Mapping) -> tuple[str, float, float]:
    """``(law, nu_s, nu_r)`` of a validated experiment scene (from the fixed point when given)."""
    f = cfg["friction"]
    if f["law"] == "none":
        return "none", 0.0, 0.0
    if f["fixed_point"] is not None:
        nu_s, nu_r = critical_friction(*f["fixed_point"], law=f["law"])
        return f["law"], nu_s, nu_r
    return f["law"], float(f["nu_s"]), float(f["nu_r"])


def experiment_schema_markdown(heading_level: int = 3) -> str:
    """:data:`EXPERIMENT_SCHEMA` as Markdown tables (key, type, default, unit, allowed, used by, description)."""
    head = "#" * heading_level
    parts = [f"{head} Experiment kinds\n\n| kind | what it runs |\n|---|---|\n" +
             "\n".join(f"| `{k}` | {v} |" for k, v in EXPERIMENT_KINDS.items())]
    for sec, keys in EXPERIMENT_SCHEMA.items():
        parts.append(f"{head} [{sec}]\n\n" + keys_table_markdown(keys.items(), f"{sec}.", used_by=True))
    return "\n\n".join(parts) + "\n"
