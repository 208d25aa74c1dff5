"""Benchmarks (``make bench``): each ``bench_*.py`` module exposes ``run(quick=False) -> str``."""
