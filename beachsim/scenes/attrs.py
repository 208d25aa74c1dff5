"""The scene configuration stored in output files, and the friction it used."""
from __future__ import annotations

import json
from collections.abc import Mapping

from beachsim.box.analysis import critical_friction


def config_from_attrs(attrs: Mapping) -> dict | None:
    """The scene configuration stored in a file's global attributes (JSON), if any."""
    for key in ("config_json", "config", "scene_config", "configuration"):
        v = attrs.get(key)
        if isinstance(v, str):
            try:
                d = json.loads(v)
            except json.JSONDecodeError:
                continue
            if isinstance(d, dict):
                return d
    return None


def friction_of(attrs: Mapping) -> tuple[str, float, float] | None:
    """``(law, nu_s, nu_r)`` of the scene that wrote a file, or None without friction.

    Beach files: the stored configuration's ``friction`` section when
    ``processes`` holds ``"friction"`` (``nu_s = nu_r = None`` means: from
    ``friction.fixed_point`` by :func:`beachsim.box.flows.critical_friction`).
    Experiment files: their ``friction`` section. Single-flow files of
    :mod:`beachsim.box.flows`: their ``law``, ``nu_s``, ``nu_r`` attributes.
    """
    cfg = config_from_attrs(attrs)
    if cfg is not None and "experiment" in cfg:
        f = cfg.get("friction", {})
        law, nu_s, nu_r = (f.get("law", "none"), f.get("nu_s"), f.get("nu_r"))
        point = f.get("fixed_point")
    elif cfg is not None:
        if "friction" not in cfg.get("processes", ()):
            return None
        f = cfg.get("friction", {})
        law, nu_s, nu_r, point = f.get("law", "friction10"), f.get("nu_s"), f.get("nu_r"), f.get("fixed_point")
    else:
        law, nu_s, nu_r, point = attrs.get("law"), attrs.get("nu_s"), attrs.get("nu_r"), None
    if law in (None, "none"):
        return None
    if nu_s is None or nu_r is None:
        if point is None:
            return None
        nu_s, nu_r = critical_friction(float(point[0]), float(point[1]), law=str(law))
    nu_s, nu_r = float(nu_s), float(nu_r)
    if nu_s == 0 and nu_r == 0:
        return None
    return str(law), nu_s, nu_r
