"""beachsim.beach.engine."""
