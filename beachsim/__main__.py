"""``python -m beachsim`` and the ``beachsim`` console script: the command line (see :mod:`beachsim.cli`).

This module imports nothing heavy: the command line's modules (numpy, numba,
xarray, matplotlib; about 10 s on a cold disk cache) are imported inside
:func:`main`, so that Ctrl-C or SIGTERM during those imports, or at any time
the command itself does not handle, ends with the one line ``beachsim:
aborted`` and exit code 1, as a stop does later, and not with a traceback or
a silent kill.
"""
import signal
import sys

#: the exit code of a stopped command (beachsim.cli.commands.EXIT_ERROR, not imported: it is not light)
EXIT_STOPPED = 1


def _terminate(signum, _frame):
    """SIGTERM as Ctrl-C: ``KeyboardInterrupt`` naming the signal (the commands that stop cleanly, ``run``,
    ``resume`` and ``ensemble``, install their own handlers and put this one back)."""
    raise KeyboardInterrupt(signal.Signals(signum).name)


def main(argv=None) -> int:
    """Entry point of the ``beachsim`` console script and of ``python -m beachsim``; returns the exit code."""
    try:
        signal.signal(signal.SIGTERM, _terminate)
    except ValueError:  # not in the main thread: the signals are someone else's
        pass
    try:
        from beachsim.cli.app import main as cli_main

        return cli_main(argv)
    except KeyboardInterrupt as e:  # before or after the command's own handling (imports, argument parsing)
        print("beachsim: aborted" + (f": {e}" if str(e) else ""), file=sys.stderr)
        return EXIT_STOPPED


if __name__ == "__main__":
    sys.exit(main())
