"""Python warnings and library log lines keep the command line's one-line rule (issue 26, finding 14):
each is one line ``beachsim: warning: ...`` on stderr, a traceback of a library is not shown."""
from __future__ import annotations

import logging
import warnings


def test_a_scene_warning_is_one_line(cli_run):
    code, out, err = cli_run("validate", "pure_transport", "--set", "time.t_end=0.05")
    lines = err.strip().splitlines()
    assert code == 0 and len(lines) == 1 and lines[0].startswith("beachsim: warning: ")
    assert "output.snapshot_times: 7 time(s) after the run" in lines[0] and "valid beach scene" in out


def test_warnings_and_library_logs_are_one_line_each(cli_run, monkeypatch):
    from beachsim.cli import scene_commands

    def noisy(args):
        warnings.warn("a warning\nover two lines", RuntimeWarning)
        try:
            raise OSError("connection reset")
        except OSError:
            logging.getLogger("distributed.worker").error("worker lost\ndetails", exc_info=True)
        logging.getLogger("distributed.nanny").warning("restarting")  # below the level shown for distributed
        return 0

    monkeypatch.setattr(scene_commands, "cmd_validate", noisy)
    code, _, err = cli_run("validate", "pure_transport")
    lines = err.strip().splitlines()
    assert code == 0 and lines == ["beachsim: warning: a warning over two lines (RuntimeWarning)",
                                   "beachsim: error: distributed.worker: worker lost details"], err
    assert "Traceback" not in err


def test_the_command_leaves_warnings_and_logging_as_it_found_them(cli_run):
    show, handlers = warnings.showwarning, logging.getLogger("distributed").handlers[:]
    cli_run("validate", "pure_transport")
    assert warnings.showwarning is show and logging.getLogger("distributed").handlers == handlers
