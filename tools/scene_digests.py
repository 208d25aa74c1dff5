"""Digests of every shipped scene's output, to check that a change keeps the numbers bit for bit.

    python tools/scene_digests.py before.json          # on the old code (e.g. a git worktree)
    python tools/scene_digests.py after.json           # on the new code
    python tools/scene_digests.py --compare before.json after.json

Beach scenes run at small sizes (at most 3000 pebbles, 30 steps of their own
``time.dt``, outputs every 10 steps, two snapshots), in memory and to a file;
experiment scenes run as shipped (the sigma sweep reduced to two sigmas, one
seed, 16 pebbles). Each variable's bytes are hashed; for beach runs the global
attributes too (but ``history``, ``wall_seconds``), with ``config_json``
compared after sorting the ``output.diagnostics`` list. How issue 21 was
checked (docs: CHANGELOG).
"""
from __future__ import annotations

import argparse
import hashlib
import json
import os
import sys
import tempfile

import numpy as np

SKIP_ATTRS = {"history", "wall_seconds", "run_id"}
EXPERIMENT_SETS = {"paper_sigma_sweep": ["sweep.n_seeds=1", "sweep.n_pebbles=16", "sweep.sigmas=[inf, 1.0]",
                                         "sweep.tau=0.05"]}


def _hash(v: np.ndarray) -> str:
    raw = "|".join(map(str, v.ravel())).encode() if v.dtype == object else np.ascontiguousarray(v).tobytes()
    return hashlib.blake2b(raw, digest_size=12).hexdigest()


def digest(ds) -> dict:
    out = {k: [str(ds[k].dtype), list(ds[k].shape), _hash(ds[k].values)] for k in sorted(ds.variables)}
    attrs = {k: str(v) for k, v in sorted(ds.attrs.items()) if k not in SKIP_ATTRS}
    if "config_json" in attrs:
        cfg = json.loads(attrs["config_json"])
        cfg["output"]["diagnostics"] = sorted(cfg["output"]["diagnostics"])
        attrs["config_json"] = json.dumps(cfg, sort_keys=True)
    out["_attrs"] = attrs
    return out


def scene_digests() -> dict:
    import xarray as xr

    from beachsim import cli
    from beachsim.beach import Beach
    from beachsim.scenes import list_scenes, load_scene

    res = {}
    for name, kind, _ in list_scenes():
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "o.nc")
            if kind == "beach":
                cfg = load_scene(name).config
                cfg["initial"]["count"] = min(cfg["initial"]["count"], 3000)
                cfg["time"]["t_end"] = cfg["time"]["dt"] * 30
                cfg["time"]["output_every"] = 10
                cfg["output"]["snapshot_times"] = [0.0, cfg["time"]["dt"] * 15]
                res[name] = {"memory": digest(Beach(cfg, source=name).run()),
                             "file": digest(Beach(cfg, source=name).run(path))}
            else:
                argv = ["run", name, "--out", path, "--quiet"]
                argv += [a for s in EXPERIMENT_SETS.get(name, []) for a in ("--set", s)]
                if cli.main(argv) != 0:
                    raise SystemExit(f"{name}: the run failed")
                with xr.open_dataset(path, decode_times=False) as ds:
                    res[name] = {"file": {k: v for k, v in digest(ds).items() if k != "_attrs"}}
        print(name, "done", file=sys.stderr, flush=True)
    return res


def compare(a: dict, b: dict) -> list[str]:
    """One line per scene and mode: 'same', or the variables and attributes that differ."""
    lines = []
    for name in sorted(set(a) | set(b)):
        for mode in sorted(set(a.get(name, {})) | set(b.get(name, {}))):
            x, y = a.get(name, {}).get(mode, {}), b.get(name, {}).get(mode, {})
            data = sorted(k for k in set(x) | set(y) if k != "_attrs" and x.get(k) != y.get(k))
            xa, ya = x.get("_attrs", {}), y.get("_attrs", {})
            attrs = sorted(k for k in set(xa) | set(ya) if xa.get(k) != ya.get(k))
            lines.append(f"{name} {mode}: " + ("same" if not (data or attrs) else f"data {data} attrs {attrs}"))
    return lines


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("out", nargs="?", help="JSON file to write")
    p.add_argument("--compare", nargs=2, metavar=("BEFORE", "AFTER"))
    args = p.parse_args(argv)
    if args.compare:
        a, b = (json.load(open(f)) for f in args.compare)
        lines = compare(a, b)
        print("\n".join(lines))
        return 0 if all(line.endswith("same") for line in lines) else 1
    if not args.out:
        p.error("give OUT or --compare BEFORE AFTER")
    with open(args.out, "w") as f:
        json.dump(scene_digests(), f, indent=1, sort_keys=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
