"""Conventional baselines for the benchmarks: the same algorithms without geometric algebra, outside the library."""
