"""Experiments on top of the methods: the evaluation harness and metrics, every method of
Tables 1–2 (`baselines`), the reproduction, ablations, sweeps and the paper's values.
"""
