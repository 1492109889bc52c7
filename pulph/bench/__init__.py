"""Benchmarks that reproduce the seed paper's study: ``python -m pulph.bench paper``."""
