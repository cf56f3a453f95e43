# ---
# jupyter:
#   jupytext:
#     formats: ipynb,py:percent
#     text_representation:
#       extension: .py
#       format_name: percent
#       format_version: '1.3'
#       jupytext_version: 1.19.8
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # 06 · meshcat views of scenarios and learned trajectories
#
# The paper shows its worlds as stacks of hexagonal prisms (Fig. 1–2) and its flights as dark
# blue lines through them (Fig. 3, 6–7). `irltp_lite.viz.Scene` draws the same in 3D with
# meshcat: obstacle prisms red, the safe corridor translucent light blue, trajectories as
# tubes, and a small quadrotor animated along a flight.
#
# A `Scene()` without a server records every meshcat command locally; `Scene.static_html()`
# packs them into one standalone page (viewer script inline, no network, no process), which we
# show inline through `IPython.display.HTML` and also write to a file (`irltp view … --html
# FILE` does the same from the command line).
#
# The trajectories: the safety-aware expert's flight, and a flight planned from a reward
# **learned** by tabular MaxEnt IRL (§3.2) on expert demonstrations from *other* scenarios.

# %%
import html
import os
import tempfile
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from IPython.display import HTML, display

from irltp_lite.demos.experts import expert_demonstration, fly, safe_smooth
from irltp_lite.experiments import metrics
from irltp_lite.geo.features import clearance, distance_to_obstacles
from irltp_lite.geo.mdp import TabularMDP, trajectory_from_cells
from irltp_lite.geo.world import make_scenario
from irltp_lite.irl.maxent import MaxEntConfig, build_problem, maxent_irl, soft_value_iteration
from irltp_lite.viz import MeshcatServerError, Scene, plot_levels, scenario_scene

QUICK = os.environ.get("IRLTP_QUICK") == "1"
SHAPE = (10, 10, 5)
N_TRAIN = 6 if QUICK else 40
OUT_DIR = Path(tempfile.mkdtemp(prefix="irltp_views_"))  # exported pages go here, not the repo


def show_page(page: str, height: int = 480) -> None:
    """Display a standalone meshcat page inline (an iframe with the page as its srcdoc)."""
    display(
        HTML(
            f'<div style="height: {height}px; width: 100%"><iframe srcdoc="'
            f'{html.escape(page, quote=True)}" style="width: 100%; height: 100%; '
            'border: none"></iframe></div>'
        )
    )


# %% [markdown]
# ## A dense scenario and its expert

# %%
scenario = make_scenario(SHAPE, "dense", seed=0)
world, start, goal = scenario.world, scenario.start, scenario.goal
expert = expert_demonstration(scenario)
print(f"expert: success={expert.success}, {expert.length:.1f} m, {len(expert.cells)} cells")

# %% [markdown]
# ## A learned reward and the flight it plans
#
# Expert demonstrations in `N_TRAIN` other dense scenarios; one linear reward over the
# goal-relative state-action features of `mdp.hex_goal_features`, shared by all scenarios
# (`build_problem` stacks their MDPs). In the scenario above, the most likely move of the
# learned soft-optimal policy at each step gives a cell path, smoothed with a safety margin
# (`experts.safe_smooth`) and flown by the tracking controller (`experts.fly`).

# %%
train = [make_scenario(SHAPE, "dense", seed=s) for s in range(100, 100 + N_TRAIN)]
train_demos = [expert_demonstration(sc) for sc in train]
mdps = [TabularMDP.from_world(sc.world, sc.goal, start=sc.start) for sc in train]
trajs = [
    [trajectory_from_cells(sc.world, d.cells)] for sc, d in zip(train, train_demos, strict=True)
]
horizon = 2 * max(len(d.cells) for d in train_demos)
fit = maxent_irl(
    build_problem(mdps, trajs), config=MaxEntConfig(horizon=horizon, iterations=60, lr=0.2, l2=1e-2)
)
print(f"NLL per move {fit.history['nll_per_step'][0]:.3f} -> {fit.history['nll_per_step'][-1]:.3f}")

mdp = TabularMDP.from_world(world, goal, start=start)
policy = soft_value_iteration(
    mdp, mdp.state_action_features @ fit.theta, horizon=40, keep_q=False
).policy
states = [int(world.index(start))]
for t in range(len(policy)):  # the most likely move at each step, until the goal
    if mdp.absorbing[states[-1]]:
        break
    states.append(int(mdp.next_state[states[-1], policy[t, states[-1]].argmax()]))
learned_cells = world.cell(np.array(states))
learned = fly(world, safe_smooth(world, world.layout.cell_to_point(learned_cells)))
print(
    f"learned-reward plan: reaches goal={bool(mdp.terminal[states[-1]])}, "
    f"{len(learned_cells)} cells, flight success={learned.success}"
)

# %% [markdown]
# The same two flights on the per-level matplotlib maps (expert cells amber):

# %%
fig = plot_levels(
    world,
    path=expert.cells,
    trajectories=[expert.positions, learned.positions],
    start=start,
    goal=goal,
    figsize=(12, 8.5),
)
fig.suptitle("expert flight and learned-reward flight (both dark blue), per level")
plt.show()
for name, positions, actions in (
    ("expert", expert.positions, expert.actions),
    ("learned", learned.positions, learned.actions),
):
    print(
        f"{name:>8}: length {metrics.trajectory_length(positions):6.1f} m, "
        f"min clearance {distance_to_obstacles(world, positions).min():.2f} m, "
        f"smoothness {metrics.smoothness(actions):.4f}"
    )

# %% [markdown]
# ## The 3D scene
#
# `scenario_scene` draws the world, the corridor, the trajectories (expert first, dark blue;
# learned second, purple) and the start/goal spheres, and animates the UAV along the first
# trajectory. The corridor is the paper's safe area (Fig. 5): free cells within one move of
# the expert's cells whose clearance is at least one cell (`metrics.corridor_cells`). The
# animation is loaded paused (`play=False`): use the page's animation controls to fly it.

# %%
clear = clearance(world, include_boundary=False).astype(np.float64)
clear[world.occupancy.reshape(-1)] = -np.inf
corridor = world.cell(
    metrics.corridor_cells(world.index(expert.cells), clear, world.neighbor_table, d_safe=1.0)
)
scene = scenario_scene(
    world,
    start=start,
    goal=goal,
    trajectories=[expert.positions, learned.positions],
    corridor=corridor,
    animate=True,
    play=False,
    title="dense scenario: expert and learned flights",
)
page = scene.static_html()
path = scene.save_html(OUT_DIR / "dense_scenario.html")
scene.close()
print(
    f"{len(corridor)} corridor cells, safe area {len(corridor) * world.layout.hex_area:.0f} m² "
    f"(cells × hex area); page of {len(page) / 1e6:.2f} MB written to {path}"
)
assert "<html" in page.lower() and path.stat().st_size == len(page.encode())
show_page(page)

# %% [markdown]
# ## Building a scene by hand
#
# The same pieces one by one: `add_world`, `add_corridor`, `add_trajectory`, `add_markers`,
# `animate_uav`. Here: the learned flight alone, its cell path as a corridor.

# %%
with Scene(title="learned flight") as scene:
    scene.add_world(world, opacity=0.6)
    scene.add_corridor(world, learned_cells, name="learned_cells", opacity=0.3)
    scene.add_trajectory(learned.positions, name="learned", color=0x6A3D9A)
    scene.add_markers(start, goal)
    scene.animate_uav(learned.positions, speed=10.0, play=False)
    show_page(scene.static_html(), height=420)

# %% [markdown]
# ## A live viewer
#
# `Scene(server=True)` starts a meshcat server bound to 127.0.0.1 only (it dies with this
# kernel) and streams the scene to a browser tab on this machine: rotate it, zoom in, play the
# UAV. The obstacles are drawn translucent so the flight stays visible between and above the
# prisms. In quick mode (the headless tests) and wherever the server cannot start, the
# static page above is the fallback.

# %%
live = None
if not QUICK:
    try:
        live = Scene(server=True, title="learned flight, live")
    except MeshcatServerError as err:
        print(f"no live meshcat server here ({err}); use the static pages above")
if live is not None:
    live.add_world(world, opacity=0.35)
    live.add_trajectory(expert.positions, name="expert")
    live.add_trajectory(learned.positions, name="learned", color=0x6A3D9A)
    live.add_markers(start, goal)
    live.animate_uav(learned.positions, speed=10.0, play=False)
    print(f"open {live.url} in a browser on this machine; live.close() stops the server")
else:
    print("live viewer not started (quick mode or no server): the static page above is the view")

# %% [markdown]
# **Next:** `07_published_dataset` looks at the paper's published expert cases.
