"""The ``beachsim`` command line (top layer: it may import every other layer, none imports it)."""
from beachsim.cli.app import build_parser, main  # noqa: F401
from beachsim.cli.progress import Progress  # noqa: F401
