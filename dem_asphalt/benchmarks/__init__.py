"""Benchmarks that ship with the package (so that ``python -m dem_asphalt.benchmarks.X`` works)."""
