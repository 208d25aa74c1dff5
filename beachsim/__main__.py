"""``python -m beachsim``: the command line (see :mod:`beachsim.cli`)."""
import sys

from beachsim.cli import main

sys.exit(main())
