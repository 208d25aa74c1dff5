"""Shared test settings: hypothesis without deadlines (the first call of a kernel compiles it)."""
import matplotlib
from hypothesis import HealthCheck, settings

matplotlib.use("Agg")

settings.register_profile("beachsim", deadline=None, max_examples=60,
                          suppress_health_check=[HealthCheck.too_slow], derandomize=True)
settings.load_profile("beachsim")
