"""``--process FILE.py:CLASS`` files that do not load or declare badly: exit 2 and one line naming the file
(issue 26, finding 11: a syntax error, a failed import, an exception at import, a bad ``operator`` or a
non-``Key`` parameter exited 1, and ``sys.exit(0)`` at import exited 0 having done nothing)."""
from __future__ import annotations

import pytest

HEAD = "from beachsim.beach import Process\nfrom beachsim.config.keys import Key\n"

CASES = {
    "syntax": ("class Wind(Process)\n    name = 'wind'\n", "SyntaxError at line 3"),
    "import": ("import no_such_module_beachsim_test\n", "ModuleNotFoundError at line 3 while loading"),
    "raises": ("raise RuntimeError('boom at import')\n", "RuntimeError at line 3 while loading: boom at import"),
    "exit0": ("import sys\nsys.exit(0)\n", "called sys.exit(0) at line 4 while loading"),
    "exit_str": ("raise SystemExit('bye')\n", "called sys.exit('bye') at line 3 while loading"),
    "operator": ("class Wind(Process):\n    name = 'wind'\n    operator = 'sideways'\n",
                 "process 'wind': operator must be one of"),
    "not_key": ("class Wind(Process):\n    name = 'wind'\n    parameters = {'speed': 3.0}\n",
                "process 'wind': parameters['speed'] must be a beachsim.config.keys.Key"),
}


@pytest.mark.parametrize("case", sorted(CASES))
@pytest.mark.parametrize("command", ["validate", "schema"])
def test_a_bad_process_file_exits_2_naming_it(tmp_path, cli_run, case, command):
    body, needle = CASES[case]
    f = tmp_path / f"{case}.py"
    f.write_text(HEAD + body)
    argv = [command] + (["pure_transport"] if command == "validate" else []) + ["--process", f"{f}:Wind"]
    code, out, err = cli_run(*argv)
    lines = err.strip().splitlines()
    assert code == 2 and len(lines) == 1 and f"--process '{f}:Wind'" in lines[0] and needle in lines[0], err
    assert out == ""


def test_a_fifo_given_as_a_process_file_is_refused(tmp_path, cli_run):
    import os

    f = tmp_path / "pipe.py"
    os.mkfifo(f)
    code, _, err = cli_run("validate", "pure_transport", "--process", f"{f}:Wind")
    assert code == 2 and "pipe.py: is a FIFO" in err


def test_a_worker_loading_a_failing_file_fails_the_member_not_the_worker(tmp_path):
    """The ensemble's workers load the file as the command line does: sys.exit() in it is a member's error."""
    from beachsim.config.input_files import InputFileError
    from beachsim.ensemble.member import FileClass

    f = tmp_path / "later.py"
    f.write_text("import sys\nsys.exit(3)\n")
    with pytest.raises(InputFileError, match=r"later.py: called sys.exit\(3\) at line 2"):
        FileClass("beachsim_user_later_test", str(f), "Wind").load()
