"""``export`` and ``sample`` write with the output safety of ``run`` (issue 26, hostile-input corpus): no
writing through a link, never over their own input, an existing file they did not write only with
``--overwrite``; a damaged input is refused naming it (exit 2), as ``plot`` does; ``resume`` of a file whose
saved scene is not JSON names the file."""
from __future__ import annotations

import shutil
from pathlib import Path

import pytest

import testkit


@pytest.fixture(scope="module")
def model_output(tmp_path_factory) -> Path:
    """One tiny beach run's output, copied by each test that needs it (``a.nc`` in its tmp_path)."""
    from beachsim import cli

    d = tmp_path_factory.mktemp("run")
    scene = d / "tiny.toml"
    scene.write_text(testkit.tiny_toml())
    assert cli.main(["run", str(scene), "--out", str(d / "a.nc"), "--quiet"]) == 0
    return d / "a.nc"


@pytest.fixture
def a_nc(model_output, tmp_path) -> Path:
    p = tmp_path / "a.nc"
    shutil.copyfile(model_output, p)
    return p


def _listing(d: Path) -> dict:
    return {p.name: (p.is_symlink(), p.read_bytes() if p.is_file() else None) for p in sorted(d.iterdir())}


def _refused(code: int, err: str, *names: str) -> str:
    lines = err.strip().splitlines()
    assert code == 2 and len(lines) == 1 and lines[0].startswith("beachsim: invalid input: "), err
    for n in names:
        assert n in lines[0], lines[0]
    return lines[0]


EXPORT = ("export", "--format", "csv")
SAMPLE = ("sample", "--at", "x=1,t=0.1")


def _cmd(which, a_nc, out, *more):
    head, *rest = EXPORT if which == "export" else SAMPLE
    return (head, a_nc, *rest, "--out", out, *more)


@pytest.mark.parametrize("which", ["export", "sample"])
def test_a_link_as_out_is_refused_and_the_linked_file_kept(cli_run, a_nc, tmp_path, which):
    precious = tmp_path / "precious.csv"
    precious.write_text("mine\n")
    (tmp_path / "x.csv").symlink_to("precious.csv")
    before = _listing(tmp_path)
    code, _, err = cli_run(*_cmd(which, a_nc, tmp_path / "x.csv"))
    _refused(code, err, "x.csv", "symbolic link")
    assert _listing(tmp_path) == before


@pytest.mark.parametrize("which", ["export", "sample"])
@pytest.mark.parametrize("overwrite", [False, True])
def test_the_input_as_out_is_refused_even_with_overwrite(cli_run, a_nc, tmp_path, which, overwrite):
    before = _listing(tmp_path)
    code, _, err = cli_run(*_cmd(which, a_nc, a_nc, *(["--overwrite"] if overwrite else [])))
    _refused(code, err, str(a_nc), "never writes over what a run reads")
    assert _listing(tmp_path) == before


@pytest.mark.parametrize("which", ["export", "sample"])
def test_an_unrelated_file_is_replaced_only_with_overwrite(cli_run, a_nc, tmp_path, which):
    precious = tmp_path / "precious.csv"
    precious.write_text("mine\n")
    before = _listing(tmp_path)
    code, _, err = cli_run(*_cmd(which, a_nc, precious))
    _refused(code, err, "precious.csv", "--overwrite")
    assert _listing(tmp_path) == before
    code, out, err = cli_run(*_cmd(which, a_nc, precious, "--overwrite"))
    assert code == 0, err
    assert f"wrote {precious}" in out and precious.read_text() != "mine\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.nc", "precious.csv"]  # no temporary or lock file


@pytest.mark.parametrize("which", ["export", "sample"])
def test_a_file_the_command_wrote_is_replaced_without_overwrite(cli_run, a_nc, tmp_path, which):
    out = tmp_path / "o.csv"
    assert cli_run(*_cmd(which, a_nc, out))[0] == 0
    first = out.read_bytes()
    out.write_bytes(first + b"\n")  # changed, still the command's own
    code, _, err = cli_run(*_cmd(which, a_nc, out))
    assert code == 0, err
    assert out.read_bytes() == first
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.nc", "o.csv"]


def test_export_of_a_truncated_output_is_refused_naming_it(cli_run, a_nc, tmp_path):
    data = a_nc.read_bytes()
    a_nc.write_bytes(data[:len(data) // 2])
    before = _listing(tmp_path)
    code, _, err = cli_run(*_cmd("export", a_nc, tmp_path / "x.csv"))
    _refused(code, err, str(a_nc), "cannot read as netCDF")
    assert _listing(tmp_path) == before


def test_resume_of_an_output_whose_scene_is_not_json_names_the_file(cli_run, a_nc, tmp_path):
    import netCDF4

    from beachsim.beach import ResumeError, resume

    secret = "CORPUS-SECRET-MARKER-5e1f0c"
    with netCDF4.Dataset(a_nc, "a") as nc:
        nc.setncattr("config_json", secret)
    before = _listing(tmp_path)
    code, out, err = cli_run("resume", a_nc, "--set", "time.t_end=0.6", "--quiet")
    line = _refused(code, err, str(a_nc), "config_json", "not a JSON table")
    assert secret not in line and secret not in out
    assert _listing(tmp_path) == before
    with pytest.raises(ResumeError, match="not a JSON table"):
        resume(a_nc, t_end=0.6)
    assert _listing(tmp_path) == before
