"""User processes that misbehave (tests/beach/test_user_process_failures.py): loaded with --process FILE:CLASS."""
import sys

from beachsim.beach import Process


class Shadow(Process):
    """Takes the name of a shipped process."""

    name = "transport"
    operator = "transport"

    def step(self, state, t, dt):
        pass


class Exits(Process):
    """Calls sys.exit(0) in its step."""

    name = "exits"
    operator = "transport"
    reads = ("x",)

    def step(self, state, t, dt):
        sys.exit(0)


class Undeclared(Process):
    """Reads a variable nobody declares."""

    name = "undeclared"
    operator = "transport"
    reads = ("colour",)

    def step(self, state, t, dt):
        pass
