"""Studies built on the closed loop: comparisons, the paper's report, sweeps, batches, benchmarks.

They are clients of :mod:`acc_sumo.simulation` and never reach inside a block.
"""
