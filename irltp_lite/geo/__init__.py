"""The domain: the hex grid (Eq. 1), worlds and scenarios (Eq. 15–16), the point-mass UAV,
per-cell and per-state features φ, and tabular MDPs over the cells (Eq. 2).
"""
