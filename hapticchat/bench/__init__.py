"""Benchmarks: accuracy (the paper's Table 1) and speed, run by `hapticchat bench ...`."""
