"""Benchmarks: the paper's Table 1 accuracy report and the tracker's speed."""
