"""Figures the notebooks draw: several labelled flights on one hex map stay distinguishable."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from matplotlib.colors import to_hex  # noqa: E402

from irltp_lite.errors import InvalidInputError  # noqa: E402
from irltp_lite.geo.world import make_scenario  # noqa: E402
from irltp_lite.viz import COLORS, plot_level, plot_levels  # noqa: E402
from irltp_lite.viz.mpl import LABELLED_COLORS  # noqa: E402


@pytest.fixture(scope="module")
def flights():
    sc = make_scenario((6, 6, 3), "dense", seed=0)
    line = sc.world.layout.cell_to_point(np.array([sc.start, sc.goal]))
    return sc, [line, line + 1.0, line + 2.0]


def test_labelled_flights_get_their_own_colours_and_one_figure_legend(flights):
    sc, lines = flights
    fig = plot_levels(sc.world, trajectories=lines, labels=["IRL-TP", "expert", "MaxEnt"])
    assert [ax.get_legend() for ax in fig.axes[: sc.world.shape[2]]] == [None] * 3
    (legend,) = fig.legends
    entries = {
        t.get_text(): to_hex(h.get_color())
        for t, h in zip(legend.get_texts(), legend.legend_handles, strict=True)
    }
    assert entries == {"IRL-TP": "#08306b", "expert": "#ff7f00", "MaxEnt": "#6a3d9a"}
    assert to_hex(COLORS["trajectory"]) == LABELLED_COLORS[0]  # the first flight keeps the paper's
    plt.close(fig)


def test_unlabelled_flights_stay_dark_blue_and_labels_must_match(flights):
    sc, lines = flights
    ax = plot_level(sc.world, 0, trajectories=lines)
    colours = {to_hex(line.get_color()) for line in ax.get_lines()}
    assert colours == {to_hex(COLORS["trajectory"])} and ax.get_legend() is None
    with pytest.raises(InvalidInputError, match="2 labels for 3 trajectories"):
        plot_level(sc.world, 0, trajectories=lines, labels=["a", "b"])
    plt.close("all")
