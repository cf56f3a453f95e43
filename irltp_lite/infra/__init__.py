"""Infrastructure below every layer: atomic files, checkpoints, resource checks, run
provenance, output locks and scalar training logs.
"""
