"""Files a scene names (forcing.file, initial.from_csv, supply.from_csv): read only when regular and small,
never echoed, resolved from the scene file's folder and kept absolute (issue 26, finding 7)."""
from __future__ import annotations

import json
import os
import threading

import pytest

from beachsim.scenes import ScenarioError, load_scene

SECRET = "root:$6$s3cr3t-hash:19000:0:99999:7:::"
PEBBLES = "long_mm,intermediate_mm,short_mm\n60,40,20\n30,24,12\n"
RECORD = "time,hs\n0,1.0\n10,1.0\n"
FORCED = ('processes = ["transport", "forcing"]\n[forcing]\nfile = "{file}"\n'
          '[time]\ndt = 0.1\nt_end = 1.0\n')
FROM_CSV = ('processes = ["transport"]\n[initial]\ncount = 50\nfrom_csv = "{file}"\n'
            '[time]\ndt = 0.1\nt_end = 0.2\n')


@pytest.fixture
def secret(tmp_path):
    p = tmp_path / "shadow"
    p.write_text(SECRET + "\nbin:*:19000:0:99999:7:::\n")
    return p


@pytest.mark.parametrize("scene", [FORCED, FROM_CSV])
def test_validate_never_shows_a_named_files_contents(tmp_path, secret, cli_run, scene):
    s = tmp_path / "s.toml"
    s.write_text(scene.format(file=secret))
    code, out, err = cli_run("validate", s)
    assert code == 2 and len(err.strip().splitlines()) == 1
    assert str(secret) in err and "s3cr3t" not in err + out and "99999" not in err + out


@pytest.mark.parametrize("scene, key", [(FORCED, "forcing.file"), (FROM_CSV, "initial.from_csv")])
def test_a_fifo_named_by_a_scene_is_refused_without_blocking(tmp_path, scene, key):
    fifo = tmp_path / "pipe.csv"
    os.mkfifo(fifo)
    s = tmp_path / "s.toml"
    s.write_text(scene.format(file="pipe.csv"))
    got = {}

    def target():
        try:
            load_scene(s)
        except BaseException as e:  # noqa: BLE001 - handed to the test
            got["error"] = e

    t = threading.Thread(target=target, daemon=True)
    t.start()
    t.join(20)
    if t.is_alive():  # release the blocked reader before failing: the test run must not hang
        os.close(os.open(fifo, os.O_WRONLY | os.O_NONBLOCK))
        t.join(5)
        pytest.fail("validating a scene naming a FIFO blocked")
    e = got.get("error")
    assert isinstance(e, ScenarioError) and key in str(e) and "FIFO" in str(e)


@pytest.mark.parametrize("scene, key", [(FORCED, "forcing.file"), (FROM_CSV, "initial.from_csv")])
def test_a_device_named_by_a_scene_is_refused(tmp_path, scene, key):
    s = tmp_path / "s.toml"
    s.write_text(scene.format(file="/dev/zero"))
    with pytest.raises(ScenarioError, match=f"{key}: /dev/zero: is a device"):
        load_scene(s)


def test_a_file_over_the_size_limit_is_refused(tmp_path, monkeypatch):
    from beachsim.config import input_files

    monkeypatch.setitem(input_files.SIZE_LIMITS, "pebbles", 40)
    (tmp_path / "p.csv").write_text(PEBBLES)
    s = tmp_path / "s.toml"
    s.write_text(FROM_CSV.format(file="p.csv"))
    with pytest.raises(ScenarioError, match=r"initial.from_csv: .*p.csv: \d+ bytes; a pebble file may have at most"):
        load_scene(s)


def test_from_csv_is_relative_to_the_scene_file_and_kept_absolute(tmp_path, monkeypatch):
    (tmp_path / "scenes").mkdir()
    (tmp_path / "scenes" / "p.csv").write_text(PEBBLES)
    (tmp_path / "scenes" / "s.toml").write_text(FROM_CSV.format(file="p.csv"))
    monkeypatch.chdir(tmp_path)  # the file is not in the working directory: found next to the scene
    cfg = load_scene("scenes/s.toml").config
    assert cfg["initial"]["from_csv"] == str(tmp_path / "scenes" / "p.csv")


def test_forcing_file_is_stored_absolute_so_the_dataset_finds_it_from_elsewhere(tmp_path, monkeypatch):
    from beachsim.beach import Beach

    (tmp_path / "scenes").mkdir()
    (tmp_path / "scenes" / "r.csv").write_text(RECORD)
    (tmp_path / "scenes" / "s.toml").write_text(FORCED.format(file="r.csv"))
    monkeypatch.chdir(tmp_path)
    sc = load_scene("scenes/s.toml", ["initial.count=20"])  # a relative scene path: the stored path is absolute
    ds = Beach(sc.config).run()
    assert json.loads(ds.attrs["config_json"])["forcing"]["file"] == str(tmp_path / "scenes" / "r.csv")
    monkeypatch.chdir(tmp_path / "scenes")
    assert Beach.from_dataset(ds).config["forcing"]["file"] == str(tmp_path / "scenes" / "r.csv")


def test_dotdot_is_resolved_from_the_scene_folder(tmp_path, monkeypatch):
    """The documented rule: a scene may name any file its user can read; ``..`` from the scene's folder."""
    (tmp_path / "data").mkdir()
    (tmp_path / "scenes").mkdir()
    (tmp_path / "data" / "p.csv").write_text(PEBBLES)
    (tmp_path / "scenes" / "s.toml").write_text(FROM_CSV.format(file="../data/p.csv"))
    monkeypatch.chdir(tmp_path / "data")
    cfg = load_scene(tmp_path / "scenes" / "s.toml").config
    assert os.path.samefile(cfg["initial"]["from_csv"], tmp_path / "data" / "p.csv")
    assert os.path.isabs(cfg["initial"]["from_csv"])


def test_a_path_given_with_set_or_in_a_dict_is_from_the_working_directory(tmp_path, monkeypatch):
    (tmp_path / "p.csv").write_text(PEBBLES)
    monkeypatch.chdir(tmp_path)
    sc = load_scene("pure_transport", ['initial.from_csv="p.csv"'])
    assert sc.config["initial"]["from_csv"] == str(tmp_path / "p.csv")
    d = {"processes": ["transport"], "initial": {"count": 10, "from_csv": "p.csv"},
         "time": {"dt": 0.1, "t_end": 0.2}}
    assert load_scene(d).config["initial"]["from_csv"] == str(tmp_path / "p.csv")
