"""``python -m beachsim`` and the ``beachsim`` console script: the command line (see :mod:`beachsim.cli`).

This module imports nothing heavy: the command line's modules (numpy, numba,
xarray, matplotlib; about 10 s on a cold disk cache) are imported inside
:func:`main`, so that Ctrl-C or SIGTERM during those imports, or at any time
the command itself does not handle, ends with the one line ``beachsim:
aborted`` and exit code 1, as a stop does later, and not with a traceback or
a silent kill; a stop after the command has returned, while the interpreter
exits, is ignored (the command's exit code stands).
"""
import signal
import sys

#: the exit code of a stopped command (beachsim.cli.commands.EXIT_ERROR, not imported: it is not light)
EXIT_STOPPED = 1


def _terminate(signum, _frame):
    """SIGTERM as Ctrl-C: ``KeyboardInterrupt`` naming the signal (the commands that stop cleanly, ``run``,
    ``resume`` and ``ensemble``, install their own handlers and put this one back)."""
    raise KeyboardInterrupt(signal.Signals(signum).name)


def _ignore_stops() -> None:
    """After the command: Ctrl-C and SIGTERM are ignored while the interpreter exits (about a second after an
    ensemble). The work is done and its files are closed; a stop then would only turn the command's exit code
    into a traceback from a library's exit hook, or, once Python has put the default handlers back, a kill
    by the signal. A hung exit still ends with SIGKILL (or SIGQUIT)."""
    for s in (signal.SIGINT, signal.SIGTERM):
        signal.signal(s, signal.SIG_IGN)


def main(argv=None) -> int:
    """Entry point of the ``beachsim`` console script and of ``python -m beachsim``; returns the exit code.

    The program's entry: it sets the process's SIGTERM handler (and ignores both stops once the command has
    returned, :func:`_ignore_stops`). To run a command inside another program call
    :func:`beachsim.cli.main`, which leaves the signals alone.
    """
    try:
        signal.signal(signal.SIGTERM, _terminate)
    except ValueError:  # not in the main thread: the signals are someone else's
        return _run(argv)
    try:
        return _run(argv)
    finally:
        _ignore_stops()


def _run(argv) -> int:
    try:
        from beachsim.cli.app import main as cli_main

        return cli_main(argv)
    except KeyboardInterrupt as e:  # before or after the command's own handling (imports, argument parsing)
        print("beachsim: aborted" + (f": {e}" if str(e) else ""), file=sys.stderr)
        return EXIT_STOPPED


if __name__ == "__main__":
    sys.exit(main())
