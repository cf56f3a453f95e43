"""Tests of the visual tools: matplotlib maps, meshcat scenes and pages, the loopback server, widgets."""

from __future__ import annotations

import base64
import fcntl
import ipaddress
import os
import re
import shutil
import signal
import socket
import struct
import subprocess
import sys
import threading
import time
import urllib.request
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
import umsgpack  # noqa: E402
from matplotlib.colors import to_rgba  # noqa: E402
from matplotlib.container import BarContainer  # noqa: E402

from irltp_lite.cli import main as cli_main  # noqa: E402
from irltp_lite.errors import InvalidInputError  # noqa: E402
from irltp_lite.geo.world import HexWorld, bfs_distances, make_scenario  # noqa: E402
from irltp_lite.viz import mpl  # noqa: E402
from irltp_lite.viz.meshcat import (  # noqa: E402
    MeshcatServer,
    MeshcatServerError,
    Scene,
    hex_prism_mesh,
    resample_polyline,
    scenario_scene,
    tube_mesh,
)
from irltp_lite.viz.widgets import ExperimentConfig, ScenarioExplorer, quick_experiment  # noqa: E402

CI = os.environ.get("CI", "").lower() in ("1", "true", "yes")


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


@pytest.fixture(scope="module")
def scenario():
    return make_scenario((7, 6, 3), "dense", seed=4)


def _collection(ax, gid):
    found = [c for c in ax.collections if c.get_gid() == gid]
    assert len(found) == 1, f"expected one collection with gid {gid!r}"
    return found[0]


# --- matplotlib -----------------------------------------------------------------------------


def test_viz_import_is_light():
    code = (
        "import sys, irltp_lite.viz as v; heavy = {'matplotlib', 'meshcat', 'ipywidgets', "
        "'torch', 'zmq'} & set(sys.modules); assert not heavy, heavy; assert 'Scene' in dir(v)"
    )
    subprocess.run([sys.executable, "-c", code], check=True, timeout=60)


def test_plot_level_red_faces_are_the_obstacles(scenario):
    world = scenario.world
    path_cells = np.array([scenario.start, scenario.goal])
    for level in range(world.shape[2]):
        ax = mpl.plot_level(world, level, path=path_cells, start=scenario.start, goal=scenario.goal)
        cells = _collection(ax, mpl.HEX_GID)
        faces = cells.get_facecolor()
        assert len(faces) == world.shape[0] * world.shape[1]
        red = np.all(np.isclose(faces, to_rgba(mpl.COLORS["obstacle"])), axis=1)
        assert red.sum() == world.occupancy[:, :, level].sum()
        # the red faces sit on the obstacle cells: polygon centroid -> Hex(p) is an obstacle
        centroids = np.array([p.vertices[:6].mean(axis=0) for p in cells.get_paths()])
        xyz = np.c_[centroids, np.full(len(centroids), level * world.layout.h_step)]
        hit = world.layout.point_to_cell(xyz[red])
        assert world.occupancy[tuple(hit.T)].all()
        obstacles = np.argwhere(world.occupancy[:, :, level])
        obstacles = np.c_[obstacles, np.full(len(obstacles), level)]
        assert np.array_equal(np.sort(world.index(hit)), np.sort(world.index(obstacles)))
        amber = np.all(np.isclose(faces, to_rgba(mpl.COLORS["path"])), axis=1)
        assert amber.sum() == int((path_cells[:, 2] == level).sum())
        plt.close(ax.figure)


def test_trajectory_drawn_only_on_its_level(scenario):
    world = scenario.world
    pts = world.layout.cell_to_point(np.array([[0, 0, 0], [1, 0, 0], [1, 0, 1], [2, 0, 1]]))
    ax = mpl.plot_level(world, 1, trajectories=[pts])
    (whole,) = [ln for ln in ax.lines if ln.get_gid() == mpl.WHOLE_TRAJECTORY_GID]
    np.testing.assert_allclose(whole.get_xydata(), pts[:, :2])  # the flight is never cut
    (line,) = [ln for ln in ax.lines if ln.get_gid() != mpl.WHOLE_TRAJECTORY_GID]
    xy = line.get_xydata()
    assert np.isnan(xy[:2]).all() and np.allclose(xy[2:], pts[2:, :2])
    assert to_rgba(line.get_color()) == to_rgba(mpl.COLORS["trajectory"])
    with pytest.raises(InvalidInputError):
        mpl.plot_level(world, world.shape[2])


def test_plot_levels_one_panel_per_level(scenario):
    fig = mpl.plot_levels(scenario.world, start=scenario.start, goal=scenario.goal)
    visible = [ax for ax in fig.axes if ax.get_visible()]
    assert len(visible) == scenario.world.shape[2]
    assert all(
        len([c for c in ax.collections if c.get_gid() == mpl.HEX_GID]) == 1 for ax in visible
    )


def test_potential_map_colours_follow_values(scenario, rng):
    world = scenario.world
    values = rng.normal(size=world.n_cells)
    level = 1
    ax = mpl.plot_potential_map(world, values, level)
    heat = _collection(ax, mpl.POTENTIAL_GID)
    expected = values.reshape(world.shape)[:, :, level].reshape(-1)
    np.testing.assert_allclose(heat.get_array(), expected)
    ax.figure.canvas.draw()
    norm = heat.norm
    free = values.reshape(world.shape)[~world.occupancy]
    assert np.isclose(norm.vmin, free.min()) and np.isclose(norm.vmax, free.max())
    np.testing.assert_allclose(heat.get_facecolor(), heat.cmap(norm(expected)), atol=1e-6)
    # viridis brightens with the value: luminance order equals value order
    rgb = heat.get_facecolor()[:, :3]
    lum = rgb @ [0.2126, 0.7152, 0.0722]
    order = np.argsort(expected)
    assert np.all(np.diff(lum[order]) > -1e-3)
    overlay = _collection(ax, mpl.OBSTACLE_OVERLAY_GID)
    assert len(overlay.get_paths()) == world.occupancy[:, :, level].sum()
    # obstacles read as obstacles: an opaque obstacle-red cover over their reward colour
    np.testing.assert_allclose(overlay.get_facecolor(), [to_rgba(mpl.COLORS["obstacle"])])
    fig = mpl.plot_potential_map(world, values)  # all levels, one shared scale
    heats = [c for a in fig.axes for c in a.collections if c.get_gid() == mpl.POTENTIAL_GID]
    assert len(heats) == world.shape[2] and len({(h.norm.vmin, h.norm.vmax) for h in heats}) == 1
    with pytest.raises(InvalidInputError, match="values must have shape"):
        mpl.plot_potential_map(world, values[:-1], 0)


def test_moving_average_and_learning_curves(rng):
    values = rng.normal(size=(3, 40))
    smooth = mpl.moving_average(values, 5)
    brute = np.array([[row[max(0, t - 4) : t + 1].mean() for t in range(40)] for row in values])
    np.testing.assert_allclose(smooth, brute)
    ax = mpl.plot_learning_curves({"IRL-TP": values, "SAC": values[0]}, window=5)
    lines = {line.get_label(): line for line in ax.lines}
    np.testing.assert_allclose(lines["IRL-TP"].get_ydata(), brute.mean(axis=0))
    np.testing.assert_allclose(lines["SAC"].get_ydata(), brute[0])
    band = ax.collections[0].get_paths()[0].vertices[:, 1]
    spread = brute.std(axis=0, ddof=1)
    assert np.isclose(band.max(), (brute.mean(axis=0) + spread).max())
    with pytest.raises(InvalidInputError):
        mpl.plot_learning_curves({"bad": np.zeros((2, 2, 2))})


def test_metric_bars():
    table = {
        "DQN": {"success": 0.81},
        "IRL-TP": {"success": (0.976, 0.01)},
        "BC": {"success": np.nan},
    }
    ax = mpl.plot_metric_bars(table, "success", highlight="IRL-TP", reference={"IRL-TP": 0.976})
    bars = next(c for c in ax.containers if isinstance(c, BarContainer))
    np.testing.assert_allclose([b.get_height() for b in bars], [0.81, 0.976, 0.0])
    assert to_rgba(bars[1].get_facecolor()) == to_rgba(mpl.COLORS["trajectory"])
    assert [t.get_text() for t in ax.texts] == ["0.81", "0.976", "n/a"]
    with pytest.raises(InvalidInputError, match="'DQN' has no metric 'energy'"):
        mpl.plot_metric_bars(table, "energy")


# --- meshcat geometry and pages -------------------------------------------------------------


def _signed_volume(vertices, faces):
    v0, v1, v2 = (vertices[faces[:, k]].astype(np.float64) for k in range(3))
    return float(np.einsum("ij,ij->i", v0, np.cross(v1, v2)).sum() / 6.0)


def test_hex_prism_mesh_is_closed_and_outward(scenario):
    layout = scenario.world.layout
    cells = np.argwhere(scenario.world.occupancy)
    verts, faces = hex_prism_mesh(layout, cells, shrink=0.9)
    assert faces.shape == (20 * len(cells), 3) and verts.shape == (60 * len(cells), 3)
    # divergence theorem: outward-wound closed prisms have volume N * area * shrink^2 * h_step
    expected = len(cells) * layout.hex_area * 0.81 * layout.h_step
    assert np.isclose(_signed_volume(verts, faces), expected, rtol=1e-4)
    top_v, top_f = hex_prism_mesh(layout, cells[:1], top_only=True)
    assert top_f.shape == (4, 3) and np.allclose(top_v[:, 2], (cells[0, 2] + 0.5) * layout.h_step)


def test_tube_mesh_and_resampling():
    pts = np.array([[0.0, 0, 0], [10, 0, 0], [10, 0, 0], [10, 5, 5]])
    verts, faces = tube_mesh(pts, 0.5, sides=6)
    assert faces.shape == (2 * 6 * 2, 3)  # the zero-length segment is dropped
    radial = np.linalg.norm(verts[:36, 1:], axis=1)
    assert np.allclose(radial, 0.5, atol=1e-5)
    res = resample_polyline(pts, 1.0)
    assert np.allclose(res[0], pts[0]) and np.allclose(res[-1], pts[-1])
    steps = np.linalg.norm(np.diff(res, axis=0), axis=1)
    assert np.all(steps <= 1.0 + 1e-9) and len(res) == int(np.ceil(10 + np.sqrt(50))) + 1


def _page_commands(page: str) -> list[dict]:
    block = page.split("var commands = [", 1)[1].split("];", 1)[0]
    return [
        umsgpack.unpackb(base64.b64decode(s)) for s in re.findall(r'"([A-Za-z0-9+/=]+)"', block)
    ]


def test_static_page_without_server(scenario, tmp_path):
    traj = scenario.world.layout.cell_to_point(np.array([scenario.start, scenario.goal]))
    scene = scenario_scene(
        scenario.world,
        start=scenario.start,
        goal=scenario.goal,
        trajectories=[traj],
        corridor=scenario.world.free_cells()[:5],
        play=False,
    )
    assert scene.url is None
    page = scene.static_html()
    assert page.startswith("<!DOCTYPE html>") and "MeshCat.Viewer" in page
    cmds = _page_commands(page)
    objects = {c["path"]: c for c in cmds if c["type"] == "set_object"}
    assert {
        "/meshcat/irltp/obstacles",
        "/meshcat/irltp/floor",
        "/meshcat/irltp/corridor",
        "/meshcat/irltp/trajectory0/line",
        "/meshcat/irltp/trajectory0/tube",
        "/meshcat/irltp/start",
        "/meshcat/irltp/goal",
        "/meshcat/irltp/uav/body",
    } <= set(objects)
    (anim,) = [c for c in cmds if c["type"] == "set_animation"]
    assert anim["options"]["play"] is False
    mesh = objects["/meshcat/irltp/obstacles"]["object"]
    assert mesh["materials"][0]["color"] == 0xD7301F
    # deleting a node removes it from the page, as the server would
    scene.root["corridor"].delete()
    assert "/meshcat/irltp/corridor" not in {c["path"] for c in _page_commands(scene.static_html())}
    # the page is written atomically: a failed rename leaves the old file and no temporary
    out = tmp_path / "scene.html"
    out.write_text("old")
    real_replace = os.replace

    def broken(*args):
        raise OSError("disk full")

    os.replace = broken
    try:
        with pytest.raises(OSError, match="disk full"):
            scene.save_html(out)
    finally:
        os.replace = real_replace
    assert out.read_text() == "old" and sorted(p.name for p in tmp_path.iterdir()) == ["scene.html"]
    assert scene.save_html(out) == out and out.read_text() == scene.static_html()
    with pytest.raises(InvalidInputError, match="does not exist"):
        scene.save_html(tmp_path / "missing" / "x.html")


def _chromium() -> str:
    exe = shutil.which("chromium") or shutil.which("chromium-browser")
    if exe is None:
        message = "chromium is not installed (Debian package 'chromium')"
        if CI:
            pytest.fail(message)
        pytest.skip(message)
    return exe


def _screenshots(exe: str, pages: list[Path], tmp: Path) -> list[np.ndarray]:
    """Headless chromium screenshots (800 x 600) of the pages, taken concurrently."""
    from PIL import Image

    runs = []
    for k, page in enumerate(pages):
        png = tmp / f"shot{k}.png"
        cmd = [
            exe,
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-background-networking",
            "--enable-unsafe-swiftshader",
            f"--user-data-dir={tmp / f'profile{k}'}",
            f"--screenshot={png}",
            "--window-size=800,600",
            "--virtual-time-budget=3000",
            page.resolve().as_uri(),
        ]
        runs.append(
            (png, subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        )
    for _, proc in runs:
        assert proc.wait(timeout=120) == 0
    return [np.asarray(Image.open(png).convert("RGB"), dtype=np.int64) for png, _ in runs]


def _red_fraction(rgb: np.ndarray) -> float:
    r, gr, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    return float(np.mean((r > 110) & (r > 2 * gr) & (r > 2 * b)))


@pytest.mark.slow
def test_browser_draws_exported_page(tmp_path):
    exe = _chromium()
    sc = make_scenario((8, 8, 4), "dense", seed=2)
    path = sc.world.layout.cell_to_point(np.array([sc.start, sc.goal]))
    full = scenario_scene(sc.world, start=sc.start, goal=sc.goal, trajectories=[path], play=False)
    empty = scenario_scene(HexWorld.empty(sc.world.shape), trajectories=[path], play=False)
    pages = [
        scene.save_html(tmp_path / f"{name}.html")
        for name, scene in (("full", full), ("empty", empty))
    ]
    fractions = []
    for rgb in _screenshots(exe, pages, tmp_path):
        assert rgb.shape == (600, 800, 3)
        fractions.append(_red_fraction(rgb))
    # the obstacles cover a good part of the view; without obstacles nothing is red
    print("red pixel fractions (obstacles, empty world):", fractions)
    assert fractions[0] > 0.03, fractions
    assert fractions[1] < 0.002, fractions


# --- the live server: loopback only, and no hang when it is gone ----------------------------


def _listening(pid: int | None = None) -> list[tuple[str, int]]:
    """(address, port) of the TCP sockets in LISTEN state owned by ``pid`` (default: this process)."""
    fd_dir = Path(f"/proc/{pid or os.getpid()}/fd")
    inodes = set()
    for fd in fd_dir.iterdir():
        with_target = os.readlink(fd) if fd.is_symlink() else ""
        if with_target.startswith("socket:["):
            inodes.add(with_target[8:-1])
    found = []
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        for line in Path(table).read_text().splitlines()[1:]:
            fields = line.split()
            if fields[3] != "0A" or fields[9] not in inodes:  # 0A = LISTEN
                continue
            hex_addr, hex_port = fields[1].split(":")
            raw = bytes.fromhex(hex_addr)
            if len(raw) == 4:
                addr = socket.inet_ntoa(raw[::-1])
            else:  # four little-endian 32-bit words
                addr = str(
                    ipaddress.IPv6Address(b"".join(raw[i : i + 4][::-1] for i in range(0, 16, 4)))
                )
            found.append((addr, int(hex_port, 16)))
    return found


def _non_loopback_ipv4() -> list[str]:
    """IPv4 addresses of this machine's interfaces other than loopback (SIOCGIFADDR)."""
    out = []
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:
        for _, name in socket.if_nameindex():
            try:
                packed = fcntl.ioctl(
                    probe.fileno(), 0x8915, struct.pack("256s", name[:15].encode())
                )
            except OSError:
                continue
            addr = socket.inet_ntoa(packed[20:24])
            if not ipaddress.ip_address(addr).is_loopback:
                out.append(addr)
    return out


def test_listening_socket_probe_sees_wildcard_binds():
    # control for the test below: a socket on every interface is reported as 0.0.0.0
    with socket.socket() as s:
        s.bind(("0.0.0.0", 0))
        s.listen()
        assert ("0.0.0.0", s.getsockname()[1]) in _listening()


@pytest.mark.slow
def test_meshcat_server_listens_on_loopback_only():
    with MeshcatServer() as server:
        listening = _listening(server.pid)
        ports = {p for _, p in listening}
        assert len(listening) >= 2, listening  # ZMQ + web server
        assert all(ipaddress.ip_address(a).is_loopback for a, _ in listening), listening
        web_port = int(server.web_url.split(":")[2].split("/")[0])
        zmq_port = int(server.zmq_url.rsplit(":", 1)[1])
        assert {web_port, zmq_port} <= ports
        with urllib.request.urlopen(server.web_url, timeout=10) as reply:
            assert reply.status == 200 and b"meshcat" in reply.read().lower()
        for addr in _non_loopback_ipv4():  # reachable from outside? must be refused
            for port in (web_port, zmq_port):
                with socket.socket() as probe, pytest.raises(OSError):
                    probe.settimeout(2.0)
                    probe.connect((addr, port))
    assert not server.alive  # the with block stopped it


def _bounded(call, limit: float):
    """Run ``call`` in a thread; fail if it is still running after ``limit`` seconds."""
    outcome = {}

    def target():
        try:
            outcome["value"] = call()
        except BaseException as err:  # noqa: BLE001 (re-raised below)
            outcome["error"] = err

    thread = threading.Thread(target=target, daemon=True)
    t0 = time.monotonic()
    thread.start()
    thread.join(limit)
    assert not thread.is_alive(), f"call still blocked after {limit} s"
    return outcome, time.monotonic() - t0


@pytest.mark.slow
def test_no_call_hangs_once_the_server_is_killed(scenario):
    scene = Scene(server=True, timeout=2.0)
    try:
        assert scene.url.startswith("http://127.0.0.1:")
        scene.add_world(scenario.world)  # answered by the live server
        os.kill(scene.server.pid, signal.SIGKILL)
        scene.server.process.wait(5)
        # the first call waits out its 2 s timeout, then raises; later calls raise at once
        outcome, seconds = _bounded(lambda: scene.add_markers(scenario.start, scenario.goal), 8.0)
        assert isinstance(outcome.get("error"), MeshcatServerError) and 1.5 < seconds < 5.0
        outcome, seconds = _bounded(lambda: scene.add_trajectory(np.zeros((2, 3)) + 1), 8.0)
        assert isinstance(outcome.get("error"), MeshcatServerError) and seconds < 1.0
        # the local record survives: the page still has everything drawn before and after
        paths = {c["path"] for c in _page_commands(scene.static_html())}
        assert {"/meshcat/irltp/obstacles", "/meshcat/irltp/start"} <= paths
    finally:
        _, seconds = _bounded(scene.close, 5.0)
    assert seconds < 2.0


def _gone(pid: int) -> bool:
    status = Path(f"/proc/{pid}/status")
    try:
        return "State:\tZ" in status.read_text()  # a zombie has exited
    except FileNotFoundError:
        return True


@pytest.mark.slow
def test_server_exits_when_its_parent_dies():
    # a shell starts the server with itself as parent, then dies: the orphan must stop by itself
    script = f"{sys.executable} -m irltp_lite.viz.meshcat --serve --parent-pid $$ & echo $!; wait"
    shell = subprocess.Popen(["bash", "-c", script], stdout=subprocess.PIPE, text=True)
    server_pid = int(shell.stdout.readline())
    try:
        assert shell.stdout.readline().startswith("zmq_url=tcp://127.0.0.1:")  # it is up
        shell.kill()
        shell.wait(10)
        deadline = time.monotonic() + 10
        while time.monotonic() < deadline and not _gone(server_pid):
            time.sleep(0.1)
        assert _gone(server_pid), "orphaned meshcat server kept running"
    finally:
        shell.stdout.close()
        if not _gone(server_pid):
            os.kill(server_pid, signal.SIGKILL)


# --- widgets ---------------------------------------------------------------------------------


def test_quick_experiment_temperature():
    base = dict(shape=(7, 7, 2), density=0.11, seed=5, features=())
    cold = quick_experiment(ExperimentConfig(temperature=0.01, **base))
    sc = cold.scenario
    shortest = bfs_distances(sc.world, sc.start)[sc.world.index(sc.goal)]
    # α → 0 with only the step cost: the soft policy is the shortest path
    assert np.isclose(cold.expected_steps, shortest, atol=1e-3)
    assert len(cold.greedy_cells) - 1 == shortest
    assert np.isclose(cold.visitation.sum(), cold.horizon)
    hot = quick_experiment(ExperimentConfig(temperature=3.0, **base))
    assert hot.expected_steps > shortest + 10  # entropy bonus beats the step cost
    assert np.isclose(hot.visitation.sum(), hot.horizon)


def test_explorer_redraws_when_widgets_change():
    explorer = ScenarioExplorer(ExperimentConfig(shape=(7, 7, 2), seed=1))
    assert explorer.n_redraws == 1 and explorer.figure is not None
    assert explorer.level.value == int(explorer.result.scenario.start[2])
    seen = {explorer.signature}
    explorer.density.value = 0.2
    assert explorer.n_redraws == 2 and explorer.signature not in seen
    seen.add(explorer.signature)
    before = explorer.result.visitation
    explorer.temperature.value = 0.8
    assert explorer.n_redraws == 3 and explorer.signature not in seen
    assert not np.allclose(before, explorer.result.visitation)
    seen.add(explorer.signature)
    reward = explorer.result.reward
    explorer.features["goal_distance"].value = False
    assert explorer.n_redraws == 4 and explorer.signature not in seen
    assert not np.allclose(reward, explorer.result.reward)
    explorer.set(seed=7, temperature=0.05, risk=False)  # several changes, one redraw
    assert explorer.n_redraws == 5 and explorer.result.scenario.seed == 7
    assert explorer.current_config().features == ()
    with pytest.raises(AttributeError):
        explorer.set(bogus=1)


def test_explorer_shows_png_inside_ipython(monkeypatch):
    import irltp_lite.viz.widgets as widgets_module

    monkeypatch.setattr(widgets_module, "_in_ipython", lambda: True)
    explorer = ScenarioExplorer(ExperimentConfig(shape=(6, 6, 2), seed=2), dpi=40)
    first = explorer.png
    assert first is not None and first.startswith(b"\x89PNG")
    (shown,) = explorer.output.outputs  # the widget's state holds the PNG itself (no capture)
    assert base64.b64decode(shown["data"]["image/png"]) == first
    explorer.seed.value = 3
    assert explorer.png != first and len(explorer.output.outputs) == 1
    assert base64.b64decode(explorer.output.outputs[0]["data"]["image/png"]) == explorer.png


# --- the view command -------------------------------------------------------------------------


def test_view_command(tmp_path, capsys):
    out = tmp_path / "view.html"
    assert (
        cli_main(["view", "--seed", "3", "--shape", "6", "6", "3", "--paused", "--html", str(out)])
        == 0
    )
    cmds = _page_commands(out.read_text())
    assert any(c["path"] == "/meshcat/irltp/obstacles" for c in cmds)
    assert [c["options"]["play"] for c in cmds if c["type"] == "set_animation"] == [False]
    assert '"obstacles"' in capsys.readouterr().out
    assert cli_main(["view", "--density", "thick", "--html", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "density" in err[0]
    assert cli_main(["view", "--case", "nowhere", "--html", str(out)]) == 2
    assert cli_main(["view", "--html", str(tmp_path / "no" / "x.html")]) == 2


def test_view_command_dataset_case(tmp_path, dataset_path):
    out = tmp_path / "case.html"
    assert cli_main(["view", "--case", f"{dataset_path}:3", "--html", str(out)]) == 0
    paths = {c["path"] for c in _page_commands(out.read_text())}
    assert {"/meshcat/irltp/trajectory0/line", "/meshcat/irltp/trajectory1/line"} <= paths
