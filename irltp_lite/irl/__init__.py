"""Inverse reinforcement learning: tabular and deep Maximum-Entropy IRL (Ziebart 2008/2010,
Wulfmeier 2015), the reward-learning half of IRL-TP (§3.2, Eq. 3–10)."""
