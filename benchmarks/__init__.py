"""Throughput figures for avalint, each printed beside an anchor measured in the same run.

Run ``python -m benchmarks`` from the repository root (``--help`` for options).
Never part of the test run.
"""
