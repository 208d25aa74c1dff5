"""The built distributions work outside the repository: scenes, CLI, one version everywhere.

Builds the sdist and, from it, the wheel (as ``make dist`` does), installs the
wheel into a new virtual environment in a temporary folder and runs
``beachsim`` from another directory with the repository off the path. The
venv reuses this interpreter's installed dependencies through a ``.pth``
path line (plain path lines do not execute the editable install's finder),
so nothing is downloaded: the test runs offline in about 20 s.
"""
from __future__ import annotations

import os
import subprocess
import sys
import sysconfig
import tarfile
import zipfile
from pathlib import Path

import pytest
import xarray as xr

import beachsim

# slow: builds the wheel and the sdist and installs them into a fresh venv (about a minute)
pytestmark = pytest.mark.slow

REPO = Path(__file__).resolve().parents[2]
SCENES = sorted(p.stem for p in (REPO / "scenarios").glob("*.toml"))

pytest.importorskip("build", reason="the 'build' package is in the test extras (pip install -e '.[test]')")


def _run(cmd, cwd, env, timeout=300):
    r = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)
    assert r.returncode == 0, f"{' '.join(map(str, cmd))} exited {r.returncode}:\n{r.stdout}\n{r.stderr}"
    return r.stdout


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """(venv bin directory, a working directory outside the repository, environment, dist folder)."""
    tmp = tmp_path_factory.mktemp("wheel")
    dist = tmp / "dist"
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "BEACHSIM_SCENARIOS")}
    env["NUMBA_CACHE_DIR"] = str(tmp / "numba_cache")  # the installed copy compiles its own kernels
    # sdist, then the wheel from the unpacked sdist: a file missing from the sdist breaks the wheel too
    _run([sys.executable, "-m", "build", "--no-isolation", "--outdir", str(dist), str(REPO)], REPO, env)
    venv = tmp / "venv"
    _run([sys.executable, "-m", "venv", "--without-pip", str(venv)], tmp, env)
    vpy = venv / "bin" / "python"
    purelib = _run([str(vpy), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"], tmp, env).strip()
    deps = dict.fromkeys(sysconfig.get_paths()[k] for k in ("purelib", "platlib"))
    Path(purelib, "_beachsim_test_deps.pth").write_text("\n".join(deps) + "\n")
    wheel, = dist.glob("beachsim-*.whl")
    _run([sys.executable, "-m", "pip", "--python", str(vpy), "install", "--no-index", "--no-deps", "--quiet",
          str(wheel)], tmp, env)
    work = tmp / "elsewhere"
    work.mkdir()
    return venv / "bin", work, env, dist


def test_distributions_carry_the_scenes_and_license(installed):
    _, _, _, dist = installed
    wheel, = dist.glob("beachsim-*.whl")
    sdist, = dist.glob("beachsim-*.tar.gz")
    assert wheel.name.startswith(f"beachsim-{beachsim.__version__}-")
    names = zipfile.ZipFile(wheel).namelist()
    shipped = [Path(n) for n in names if n.startswith("beachsim/scenes/shipped/")]
    assert sorted(p.stem for p in shipped if p.suffix == ".toml") == SCENES
    data = sorted(p.name for p in (REPO / "scenarios").glob("*.csv"))  # records the scenes name (storm)
    assert data and sorted(p.name for p in shipped if p.suffix == ".csv") == data
    assert any(n.endswith("licenses/LICENSE") for n in names)
    members = {Path(*Path(m).parts[1:]).as_posix() for m in tarfile.open(sdist).getnames()}
    assert {f"scenarios/{s}.toml" for s in SCENES} <= members
    assert {"LICENSE", "CITATION.cff", "setup.py"} <= members


def test_installed_cli_lists_and_runs_scenes_outside_the_repo(installed):
    bin_dir, work, env, _ = installed
    where = _run([str(bin_dir / "python"), "-c",
                  "import beachsim, importlib.metadata as m; from beachsim.scenes import scenario_dir;"
                  "print(beachsim.__file__); print(scenario_dir()); print(m.version('beachsim'))"], work, env)
    module, scenes_dir, dist_version = where.split()
    venv = bin_dir.parent
    assert Path(module).is_relative_to(venv) and Path(scenes_dir).is_relative_to(venv)
    assert dist_version == beachsim.__version__
    assert _run([str(bin_dir / "beachsim"), "--version"], work, env).split() == ["beachsim", beachsim.__version__]

    listed = [line.split()[0] for line in _run([str(bin_dir / "beachsim"), "list"], work, env).splitlines()]
    assert listed == SCENES

    # a small pure_transport (the cheapest beach scene: one kernel family to compile)
    _run([str(bin_dir / "beachsim"), "run", "pure_transport", "--set", "initial.count=300",
          "--set", "time.t_end=0.2", "--set", "output.snapshot_times=[]", "--out", "t.nc", "--quiet"], work, env)
    _run([str(bin_dir / "beachsim"), "run", "paper_friction_attractor", "--out", "f.nc", "--quiet"], work, env)
    # a scene that names a data file beside it (the wave record of storm) finds it in the wheel too
    assert "valid" in _run([str(bin_dir / "beachsim"), "validate", "storm"], work, env)
    for name in ("t.nc", "f.nc"):
        with xr.open_dataset(work / name) as ds:
            assert ds.attrs["beachsim_version"] == beachsim.__version__
    with xr.open_dataset(work / "t.nc") as ds:
        assert int(ds.total_count.isel(time=-1)) == 300
