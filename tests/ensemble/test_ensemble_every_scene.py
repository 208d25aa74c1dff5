"""``beachsim ensemble`` runs every shipped beach scene (2 members, tiny sizes) into a store (issue 21).

The sand_transport scene once failed before any member ran, because the store
read another metadata table than the writer: the store and the files now read
the same declarations, so each store holds exactly the variables of a single
run of its scene, with the same values for the member that shares its seed.
"""
from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

from beachsim import cli
from beachsim.beach import Beach
from beachsim.scenes import list_scenes, load_scene

BEACH_SCENES = [name for name, kind, _ in list_scenes() if kind == "beach"]


def _tiny(name: str) -> list[str]:
    """Overrides that make a scene tiny: few pebbles and two output steps of its own time step."""
    dt = load_scene(name).config["time"]["dt"]
    return ["initial.count=120", f"time.t_end={2 * dt!r}", "time.output_every=1", "output.snapshot_times=[]"]


def test_every_beach_scene_is_listed():
    assert {"sand_transport", "lithology_mix", "storm", "supply_and_export"} <= set(BEACH_SCENES)


@pytest.mark.slow
@pytest.mark.parametrize("name", BEACH_SCENES)
def test_ensemble_of_each_shipped_beach_scene(name, dask_client, tmp_path, capsys):
    out = tmp_path / f"{name}.zarr"
    sets = [a for s in _tiny(name) for a in ("--set", s)]
    code = cli.main(["ensemble", name, "--members", "2", *sets, "--scheduler", dask_client.scheduler.address, "--out", str(out),
                     "--quiet"])
    assert code == 0, capsys.readouterr().err
    sc = load_scene(name, _tiny(name))
    with xr.open_zarr(out) as ens:
        assert (ens.member_status.values == 1).all()
        seed = int(ens.member_seed[0])
        cfg = dict(sc.config, seed=seed)
        single = Beach(cfg, source=name).run()
        per_run = {k for k in ens.data_vars if not k.startswith(("member_", "case_"))}
        assert per_run == set(single.data_vars), name
        for k in per_run:  # member 0 is the single run with its seed, bit for bit
            a, b = ens[k].isel(case=0, member=0).values, single[k].values
            assert a.dtype == b.dtype and a.shape == b.shape, k
            assert np.array_equal(a, b, equal_nan=a.dtype.kind == "f"), k
