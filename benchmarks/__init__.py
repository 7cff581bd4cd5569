"""Benchmarks: speed, memory and scaling, printed as ratios measured in one run."""
