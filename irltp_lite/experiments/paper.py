"""The IRL-TP paper's published figures (Tables 1–2, Fig. 5, abstract), for side-by-side display.

Source: Dang et al., "IRL-TP: Deep Inverse Reinforcement Learning-Based Trajectory Planning for
UAVs in Complex and Interference-Constrained Environments" (citation and summary: `docs/paper.md`).
These numbers come from the authors' simulator, which is not public: they are shown only under a
"paper" label, next to ours, never mixed with them. Table 1 gives trajectory length in "cm" in
its header, but the text reads the same figures as metres; we keep the numbers as printed.
Rows are keyed by our registry name of the method: the paper's GAIL is ``gail_ppo`` (GAIL trained
on policy, as Ho & Ermon train it).
"""

from __future__ import annotations

PAPER_TABLE1_COLUMNS = ("trajectory_length", "energy", "flight_time", "instability", "success_rate")
# Table 1: length (as printed), energy (J), time (s), instability, success rate (%).
PAPER_TABLE1: dict[str, tuple[float, float, float, float, float]] = {
    "greedy": (525.6, 1518, 92.4, 0.087, 80.7),
    "astar": (492.3, 1421, 86.9, 0.074, 85.2),
    "rrt_star": (501.8, 1455, 89.1, 0.079, 83.6),
    "mip": (438.7, 1235, 81.3, 0.041, 100.0),
    "dp": (455.4, 1296, 83.7, 0.048, 96.1),
    "qlearning": (478.6, 1384, 87.5, 0.066, 88.9),
    "dqn": (466.1, 1337, 85.9, 0.061, 91.4),
    "ppo": (459.3, 1312, 84.6, 0.055, 93.2),
    "bc": (471.9, 1358, 86.3, 0.063, 90.1),
    "gail_ppo": (452.7, 1291, 83.9, 0.050, 95.0),
    "rrt_rl": (456.2, 1305, 84.2, 0.052, 94.2),
    "irltp": (447.8, 1269, 82.1, 0.044, 97.6),
}

PAPER_TABLE2_COLUMNS = (
    "success_rate",
    "trajectory_length",
    "min_distance",
    "smoothness",
    "collisions_per_100",
    "convergence_episodes",
    "inference_ms",
)
# Table 2: success (%), length (m), min distance (m), smoothness, collisions/100 episodes,
# convergence (episodes, "~" in the paper), inference (ms/step).
PAPER_TABLE2: dict[str, tuple[float, float, float, float, float, float, float]] = {
    "dqn": (78.4, 132.6, 0.41, 0.037, 14, 950, 3.2),
    "ppo": (84.9, 125.3, 0.48, 0.031, 9, 620, 2.9),
    "sac": (87.6, 121.8, 0.52, 0.028, 7, 540, 3.5),
    "bc": (73.2, 138.9, 0.39, 0.042, 18, 120, 1.1),
    "gail_ppo": (85.1, 124.6, 0.50, 0.030, 8, 780, 3.8),
    "irltp": (93.7, 112.2, 0.71, 0.019, 2, 340, 2.6),
}

# Fig. 5 as read from the paper's text (approximate values, "~"): corridor generation time (s)
# and safe corridor area (m²) at the simple / medium / complex levels. Missing entries are not
# stated in the text.
PAPER_FIG5_TIME: dict[str, dict[str, float]] = {
    "dqn": {"simple": 0.15},
    "ppo": {"simple": 0.18},
    "sac": {"simple": 0.82, "medium": 1.05, "dense": 1.18},
    "gail_ppo": {"simple": 0.76, "medium": 0.98, "dense": 1.12},
    "irltp": {"simple": 0.32, "medium": 0.41, "dense": 0.53},
}
PAPER_FIG5_AREA: dict[str, dict[str, float]] = {
    "dqn": {"simple": 42, "medium": 18, "dense": 9},
    "ppo": {"simple": 49, "medium": 22, "dense": 11},
    "sac": {"simple": 62, "medium": 29},
    "gail_ppo": {"simple": 55, "medium": 25, "dense": 13},
    "irltp": {"simple": 69.5, "medium": 34, "dense": 20},
}

# Abstract: IRL-TP's task reward relative to the RL baselines.
PAPER_REWARD_RATIO = {"first_200_episodes": 1.6, "end_of_training": 1.3}
