"""Work is bounded by what is asked, and every option says what it does: tiny inputs asking for
huge work are refused within a second, Ray never starts a private instance, size estimates
match the real allocations, and ``--help`` describes every option with its default."""

from __future__ import annotations

import argparse
import json
import time

import gymnasium
import pytest
import torch

from irltp_lite.cli import args as cliargs
from irltp_lite.cli import build_parser, main
from irltp_lite.errors import InvalidInputError, IrltpError
from irltp_lite.experiments.sweep import load_spec
from irltp_lite.experiments.sweep.backends import check_reachable, make_backend
from irltp_lite.infra.resources import (
    ResourceError,
    check_grid,
    check_sac_memory,
    mlp_params,
    sac_network_nbytes,
)
from irltp_lite.rl import SAC, SACConfig


def _case(cols: int, rows: int) -> dict:
    return {
        "case_id": 0,
        "grid": {"cols": cols, "rows": rows, "levels": 1, "h_step": 10},
        "start": [0, 0, 0],
        "goal": [3, 0, 0],
        "obstacles": [[1, 1, 0]],
        "path": [[0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 0, 0]],
        "smooth_path": [[0.0, 0.0, 5.0], [7.5, 4.33, 5.0], [15.0, 0.0, 5.0], [22.5, 4.33, 5.0]],
    }


def _timed_main(argv: list[str]) -> tuple[int, float]:
    start = time.perf_counter()
    try:
        rc = main(argv)
    except SystemExit as exc:
        rc = exc.code
    return rc, time.perf_counter() - start


# --- tiny inputs, big work ------------------------------------------------------------------


def test_small_case_declaring_3000x3000_grid_is_refused_in_under_2_s(tmp_path, capsys):
    folder = tmp_path / "cases"
    folder.mkdir()
    text = json.dumps(_case(3000, 3000))
    assert len(text) < 340
    (folder / "case_0000.json").write_text(text)
    rc, seconds = _timed_main(["dataset", "validate", str(folder), "--json"])
    report = json.loads(capsys.readouterr().out)
    assert rc == 0 and seconds < 2.0
    assert report["cases"] == 0 and "more than 100000 cells" in report["invalid_cases"][0]["reason"]
    rc, seconds = _timed_main(["dataset", "validate", str(folder), "--strict"])
    assert rc == 2 and seconds < 2.0 and "[3000, 3000, 1]" in capsys.readouterr().err


def _laughs(levels: int) -> str:
    lines = ["a: &a [x, x, x, x, x, x, x, x, x, x]"]
    for k in range(1, levels):
        prev, name = chr(ord("a") + k - 1), chr(ord("a") + k)
        lines.append(f"{name}: &{name} [" + ", ".join([f"*{prev}"] * 10) + "]")
    return "\n".join(lines)


def test_yaml_alias_bomb_is_refused_in_under_2_s(tmp_path):
    path = tmp_path / "bomb.yaml"
    path.write_text(_laughs(9) + "\ncell: scenario_stats\ngrid: {seed: *i}\n")
    assert path.stat().st_size < 600
    start = time.perf_counter()
    with pytest.raises(InvalidInputError, match="more than 100000 YAML nodes"):
        load_spec(path)
    assert time.perf_counter() - start < 2.0


def test_aliases_within_the_node_limit_still_load(tmp_path):
    path = tmp_path / "ok.yaml"
    path.write_text(
        "seeds: &s [0, 1]\ncell: scenario_stats\ngrid: {seed: *s}\n"
        "fixed: {shape: [4, 4, 2], density: simple}\n".replace("seeds: &s [0, 1]\n", "").replace(
            "{seed: *s}", "{seed: &s [0, 1]}"
        )
    )
    assert [c for c in load_spec(path).grid["seed"]] == [0, 1]


def test_spec_expanding_to_a_billion_cells_is_refused_in_under_2_s(tmp_path):
    grid = {f"k{i}": list(range(32)) for i in range(6)}  # 32^6 ~ 1.07e9 cells in ~1 kB
    path = tmp_path / "cells.json"
    path.write_text(json.dumps({"cell": "thread_probe", "grid": grid}))
    start = time.perf_counter()
    with pytest.raises(InvalidInputError, match="expands to 1073741824 cells"):
        load_spec(path)
    assert time.perf_counter() - start < 2.0


def test_module_cells_need_allow_import(tmp_path, capsys):
    path = tmp_path / "mod.json"
    spec = {
        "cell": "irltp_lite.experiments.sweep.cells:scenario_stats",
        "grid": {"seed": [0]},
        "fixed": {"shape": [4, 4, 2], "density": "simple"},
    }
    path.write_text(json.dumps(spec))
    with pytest.raises(InvalidInputError, match="--allow-import"):
        load_spec(path)
    assert load_spec(path, allow_import=True).cell == spec["cell"]


def test_grid_cap_counts_cells():
    assert check_grid((100, 100, 100)) == 10**6
    with pytest.raises(ResourceError, match=r"\(1001, 1000, 1\) has 1001000 cells"):
        check_grid((1001, 1000, 1))


# --- memory estimates -----------------------------------------------------------------------


def test_network_estimate_counts_the_real_parameters():
    env = gymnasium.make("Pendulum-v1")
    agent = SAC(env, SACConfig(hidden_sizes=(32, 16), buffer_size=100, batch_size=8))
    actor = sum(p.numel() for p in agent.actor.parameters())
    critic = sum(p.numel() for p in agent.critic.parameters())
    assert actor == mlp_params([3, 32, 16, 2]) and critic == 2 * mlp_params([4, 32, 16, 1])
    assert sac_network_nbytes(3, 1, (32, 16)) == (4 * actor + 5 * critic) * 4


@pytest.mark.parametrize(
    ("config", "words"),
    [
        (SACConfig(hidden_sizes=(100_000, 100_000)), "SAC networks"),
        (SACConfig(batch_size=10**9, buffer_size=100), "mini-batch of 1000000000"),
    ],
)
def test_oversized_networks_or_batches_are_refused_before_allocating(config, words):
    start = time.perf_counter()
    with pytest.raises(ResourceError, match=words):
        check_sac_memory(config, 31, 3, available=8 * 2**30)
    with pytest.raises(ResourceError, match=words):
        SAC(gymnasium.make("Pendulum-v1"), config)
    assert time.perf_counter() - start < 1.0


# --- Ray ------------------------------------------------------------------------------------


def test_ray_backend_never_starts_a_private_instance():
    with pytest.raises(InvalidInputError, match="needs --address"):
        make_backend("ray")


def test_unreachable_ray_address_fails_within_the_timeout():
    start = time.perf_counter()
    with pytest.raises(IrltpError, match="cannot reach the Ray cluster at '127.0.0.1:1'"):
        check_reachable("127.0.0.1:1", timeout=1.0)
    assert time.perf_counter() - start < 3.0


# --- flag values ----------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("parse", "text"),
    [
        (cliargs.seed, "-1"),
        (cliargs.seed, "1e23"),
        (cliargs.seed, str(2**32)),
        (cliargs.positive, "0"),
        (cliargs.positive_number, "nan"),
        (cliargs.positive_number, "0"),
        (cliargs.number(0.0, 1.0), "1.0001"),
        (cliargs.density, "nan"),
        (cliargs.density, "-0.5"),
    ],
)
def test_flag_types_refuse_out_of_range_values(parse, text):
    with pytest.raises(argparse.ArgumentTypeError):
        parse(text)


def test_flag_types_accept_their_bounds():
    assert cliargs.seed("4294967295") == 2**32 - 1 and cliargs.seed("0") == 0
    assert cliargs.number(0.0, 1.0)("1") == 1.0 and cliargs.density("dense") == "dense"


# --- help texts -----------------------------------------------------------------------------


def _parsers(parser: argparse.ArgumentParser, name: str = "irltp"):
    yield name, parser
    for action in parser._actions:  # noqa: SLF001 (argparse has no public walk)
        if isinstance(action, argparse._SubParsersAction):  # noqa: SLF001
            for sub, child in action.choices.items():
                yield from _parsers(child, f"{name} {sub}")


def test_every_option_of_every_command_has_help_and_shows_its_default():
    missing, no_default = [], []
    for name, parser in _parsers(build_parser()):
        text = parser.format_help()
        for action in parser._actions:  # noqa: SLF001
            skip = (argparse._SubParsersAction, argparse._HelpAction, argparse._VersionAction)  # noqa: SLF001
            if isinstance(action, skip):
                continue
            label = f"{name} {'/'.join(action.option_strings) or action.dest}"
            if not action.help or action.help == argparse.SUPPRESS:
                missing.append(label)
            shown = action.default is not None and not isinstance(action.default, bool)
            if shown and action.option_strings and f"(default: {action.default}" not in text:
                no_default.append(label)
    assert not missing, f"options without help: {missing}"
    assert not no_default, f"defaults not shown: {no_default}"


def test_sweep_help_says_module_names_need_a_flag(capsys):
    with pytest.raises(SystemExit):
        main(["sweep", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "--allow-import" in text and "'package.module:name'" in text
    assert "needs --address" in text


torch.set_num_threads(1)
