"""meshcat 3D scenes of hex worlds: obstacle prisms, corridors, trajectories and an animated UAV.

The scene of the IRL-TP paper (Fig. 1–2, 6–7): hexagonal prisms stacked in altitude levels,
obstacles red, the flight corridor translucent light blue, trajectories dark blue.

Two ways to use a `Scene`:

* **without a server** (default): every meshcat command is recorded locally, exactly as
  meshcat's server would keep it, and `Scene.static_html` packs it into one standalone page
  (no network, no process);
* **with a live server** (``Scene(server=True)``): a `MeshcatServer` subprocess that listens on
  127.0.0.1 only. meshcat 0.3.2's own launcher binds its ZMQ socket to ``tcp://127.0.0.1`` but
  its tornado web server to *every* interface (``app.listen(port)`` with no address), pipes the
  server's stderr without ever reading it, and its client sockets have no timeouts (a dead
  server hangs the caller forever). Here the server's web app is forced onto 127.0.0.1, the
  client's ZMQ socket has send/receive timeouts and ``linger=0``, and the server stops by itself
  when its parent process dies. A server that stops answering raises `MeshcatServerError` within
  ``timeout`` seconds; the local record is kept, so the page can still be exported.
"""

from __future__ import annotations

import argparse
import atexit
import base64
import html
import os
import selectors
import subprocess
import sys
import time
import warnings
import webbrowser
from collections.abc import Sequence
from pathlib import Path
from typing import Any
from urllib.parse import urlparse

import numpy as np
import umsgpack
import zmq

with warnings.catch_warnings():  # meshcat 0.3.2 imports the deprecated zmq.eventloop.ioloop
    warnings.filterwarnings("ignore", message="zmq.eventloop.ioloop", category=DeprecationWarning)
    import meshcat
    import meshcat.geometry as g
    import meshcat.transformations as tf
    from meshcat.animation import Animation
    from meshcat.servers.tree import SceneTree, find_node, walk

from irltp_lite.errors import InvalidInputError, IrltpError
from irltp_lite.geo.hexgrid import HexLayout
from irltp_lite.infra.fileio import atomic_write_text

LOOPBACK = "127.0.0.1"
VIEWER_JS = Path(meshcat.__file__).parent / "viewer" / "dist" / "main.min.js"
HEX_COLORS = {  # the matplotlib palette of `irltp_lite.viz.mpl`, as meshcat integers
    "obstacle": 0xD7301F,
    "free": 0xA6D8F0,
    "trajectory": 0x08306B,
    "path": 0xFFD23F,
    "start": 0x2CA02C,
    "goal": 0xFFBF00,
    "uav": 0x333333,
}
_TRAJECTORY_COLORS = (0x08306B, 0x6A3D9A, 0x1F78B4, 0x33A02C, 0xB15928)


class MeshcatServerError(IrltpError, ConnectionError):
    """The meshcat server could not start, or stopped answering within the timeout."""


# --- geometry: hex prisms as one triangle mesh (numpy) ---------------------------------------


def hex_prism_mesh(
    layout: HexLayout, cells: np.ndarray, *, shrink: float = 1.0, top_only: bool = False
) -> tuple[np.ndarray, np.ndarray]:
    """One merged triangle mesh of the hex prisms of ``cells`` (level k spans ``(k ± ½) h_step``).

    Every triangle has its own three vertices, so the viewer's vertex normals are face normals
    (flat shading). Triangles wind counter-clockwise seen from outside.

    Args:
        layout: the hex geometry.
        cells: ``(N, 3)`` cells.
        shrink: scale of each hexagon about its centre (< 1 leaves gaps between prisms).
        top_only: only the top face of each prism (a flat tile), e.g. for a floor.

    Returns:
        ``(vertices (3 * T, 3) float32, faces (T, 3) uint32)`` with ``T = 20 N`` (``4 N`` if
        ``top_only``).
    """
    cells = np.asarray(cells, dtype=np.int64).reshape(-1, 3)
    centres = layout.cell_to_point(cells)
    ring = centres[:, None, :2] + shrink * (layout.corners(cells) - centres[:, None, :2])
    z0 = (centres[:, 2] - 0.5 * layout.h_step)[:, None, None] + np.zeros((1, 6, 1))
    bottom = np.concatenate([ring, z0], axis=2)  # (N, 6, 3)
    top = bottom + np.array([0.0, 0.0, layout.h_step])
    corners = np.concatenate([bottom, top], axis=1)  # (N, 12, 3): bottom 0-5, top 6-11
    j = np.arange(1, 5)
    tris = [np.stack([np.full(4, 6), 6 + j, 7 + j], axis=1)]  # top fan, normal +z
    if not top_only:
        a, b = np.arange(6), (np.arange(6) + 1) % 6
        tris += [
            np.stack([np.zeros(4, int), j + 1, j], axis=1),  # bottom fan, normal -z
            np.stack([a, b, 6 + b], axis=1),  # sides, outward
            np.stack([a, 6 + b, 6 + a], axis=1),
        ]
    local = np.concatenate(tris)  # (20, 3) or (4, 3) indices into one prism's 12 corners
    vertices = corners[:, local.ravel(), :].reshape(-1, 3).astype(np.float32)
    faces = np.arange(len(vertices), dtype=np.uint32).reshape(-1, 3)
    return vertices, faces


def tube_mesh(points: np.ndarray, radius: float, sides: int = 6) -> tuple[np.ndarray, np.ndarray]:
    """A merged triangle mesh of open tubes (``sides``-gon cross-section) along a polyline.

    WebGL ignores line widths above 1 px, so trajectories are also drawn as tubes to stay visible.

    Args:
        points: ``(T, 3)`` polyline vertices in metres.
        radius: tube radius (m); sides: polygon sides of the cross-section.

    Returns:
        ``(vertices (6 * sides * S, 3) float32, faces (2 * sides * S, 3) uint32)`` for the
        ``S`` segments of non-zero length.
    """
    a, b = points[:-1], points[1:]
    axis = b - a
    length = np.linalg.norm(axis, axis=1)
    keep = length > 1e-9
    a, b, axis = a[keep], b[keep], axis[keep] / length[keep, None]
    # any unit vector not parallel to the axis, then an orthonormal frame (u, v) around it
    helper = np.where(np.abs(axis[:, 2:3]) < 0.9, [[0.0, 0.0, 1.0]], [[1.0, 0.0, 0.0]])
    u = np.cross(axis, helper)
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    v = np.cross(axis, u)
    angle = 2 * np.pi * np.arange(sides) / sides
    ring = radius * (
        np.cos(angle)[None, :, None] * u[:, None] + np.sin(angle)[None, :, None] * v[:, None]
    )
    lo, hi = a[:, None] + ring, b[:, None] + ring  # (S, sides, 3)
    k, k1 = np.arange(sides), (np.arange(sides) + 1) % sides
    quads = np.stack([lo[:, k], lo[:, k1], hi[:, k1], lo[:, k], hi[:, k1], hi[:, k]], axis=2)
    vertices = quads.reshape(-1, 3).astype(np.float32)  # (S, sides, 6, 3): two triangles a side
    return vertices, np.arange(len(vertices), dtype=np.uint32).reshape(-1, 3)


# --- the local record of a scene (what meshcat's server keeps) -------------------------------


class _Recorder:
    """The scene tree meshcat's ZMQ server keeps (msgpack blob per node), kept in this process."""

    def __init__(self) -> None:
        self.tree = SceneTree()

    def record(self, data: dict[str, Any], packed: bytes) -> None:
        kind = data["type"]
        path = [p for p in data.get("path", "").split("/") if p]
        if kind == "delete":
            if path:
                find_node(self.tree, path[:-1]).pop(path[-1], None)
            else:
                self.tree = SceneTree()
            return
        node = find_node(self.tree, path)
        if kind == "set_object":
            node.object, node.properties = packed, []
        elif kind == "set_transform":
            node.transform = packed
        elif kind == "set_property":
            node.properties.append(packed)
        elif kind == "set_animation":
            node.animation = packed

    def commands(self) -> list[bytes]:
        """The packed commands that rebuild the scene, in the server's replay order."""
        out: list[bytes] = []
        for node in walk(self.tree):
            out += [node.object] if node.object is not None else []
            out += node.properties
            out += [blob for blob in (node.transform, node.animation) if blob is not None]
        return out


def _page(commands: Sequence[bytes], title: str) -> str:
    """A standalone page: meshcat's viewer script inline and the commands replayed synchronously."""
    encoded = ",\n".join(f'"{base64.b64encode(c).decode("ascii")}"' for c in commands)
    return f"""<!DOCTYPE html>
<html>
<head><meta charset="utf-8"><title>{html.escape(title)}</title>
<style>body {{ margin: 0; }} #meshcat-pane {{ width: 100vw; height: 100vh; overflow: hidden; }}</style>
</head>
<body>
<div id="meshcat-pane"></div>
<script>{VIEWER_JS.read_text(encoding="utf-8")}</script>
<script>
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
var commands = [
{encoded}
];
commands.forEach(function (text) {{
  var raw = atob(text), bytes = new Uint8Array(raw.length);
  for (var i = 0; i < raw.length; i++) bytes[i] = raw.charCodeAt(i);
  viewer.handle_command_bytearray(bytes);
}});
</script>
</body>
</html>
"""


# --- the server, bound to loopback ----------------------------------------------------------


def _is_loopback(url: str) -> bool:
    return urlparse(url).hostname in (LOOPBACK, "localhost")


class MeshcatServer:
    """A meshcat server subprocess whose ZMQ and web sockets listen on 127.0.0.1 only.

    Stops on `close`, at interpreter exit, on leaving a ``with`` block, and by itself when the
    process that started it dies.

    Args:
        startup_timeout: seconds to wait for the server to report its URLs.

    Raises:
        MeshcatServerError: the server did not start in time or reported a non-loopback URL.
    """

    def __init__(self, *, startup_timeout: float = 30.0) -> None:
        cmd = [
            sys.executable,
            "-m",
            "irltp_lite.viz.meshcat",
            "--serve",
            "--parent-pid",
            str(os.getpid()),
        ]
        env = dict(os.environ)  # the child must import this package even from a bare checkout
        root = str(Path(__file__).resolve().parents[2])
        env["PYTHONPATH"] = os.pathsep.join(filter(None, [root, env.get("PYTHONPATH")]))
        self.process = subprocess.Popen(
            cmd,
            stdin=subprocess.DEVNULL,
            stdout=subprocess.PIPE,
            stderr=subprocess.DEVNULL,
            env=env,
            start_new_session=True,  # a Ctrl-C in a notebook cell must not kill the viewer
        )
        atexit.register(self.close)
        try:
            urls = self._read_urls(startup_timeout)
        except BaseException:
            self.close()
            raise
        self.zmq_url, self.web_url = urls["zmq_url"], urls["web_url"]
        if not (_is_loopback(self.zmq_url) and _is_loopback(self.web_url)):
            self.close()
            raise MeshcatServerError(f"meshcat server reported non-loopback URLs {urls}")

    def _read_urls(self, timeout: float) -> dict[str, str]:
        """Read ``zmq_url=…`` and ``web_url=…`` from the server's stdout, never blocking past ``timeout``."""
        urls: dict[str, str] = {}
        buffer = b""
        deadline = time.monotonic() + timeout
        with selectors.DefaultSelector() as sel:
            sel.register(self.process.stdout, selectors.EVENT_READ)
            while len(urls) < 2:
                left = deadline - time.monotonic()
                if left <= 0 or not sel.select(left):
                    raise MeshcatServerError(f"meshcat server did not start within {timeout:g} s")
                chunk = os.read(self.process.stdout.fileno(), 4096)
                if not chunk:
                    raise MeshcatServerError(
                        f"meshcat server exited during start-up (status {self.process.wait(1)})"
                    )
                buffer += chunk
                *lines, buffer = buffer.split(b"\n")
                for line in lines:
                    key, _, value = line.decode("utf-8", "replace").strip().partition("=")
                    if key in ("zmq_url", "web_url"):
                        urls[key] = value
        return urls

    @property
    def pid(self) -> int:
        return self.process.pid

    @property
    def alive(self) -> bool:
        return self.process.poll() is None

    def close(self, timeout: float = 3.0) -> None:
        """Stop the server (SIGTERM, then SIGKILL after ``timeout`` s); safe to call twice."""
        atexit.unregister(self.close)
        if self.process.poll() is None:
            self.process.terminate()
            try:
                self.process.wait(timeout)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait(timeout)
        if self.process.stdout is not None:
            self.process.stdout.close()

    def __enter__(self) -> MeshcatServer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __repr__(self) -> str:
        state = "running" if self.alive else "stopped"
        return f"MeshcatServer(pid={self.pid}, web_url={getattr(self, 'web_url', None)!r}, {state})"


def _serve(parent_pid: int) -> None:
    """Server process body: meshcat's ZMQ/websocket bridge with its web app held to loopback."""
    import tornado.ioloop
    from meshcat.servers.zmqserver import ZMQWebSocketBridge

    class LoopbackBridge(ZMQWebSocketBridge):
        def make_app(self):  # noqa: ANN202 (tornado type)
            app = super().make_app()
            listen = app.listen

            def listen_on_loopback(port: int, address: str | None = None, **kwargs: Any) -> Any:
                # meshcat calls app.listen(port): tornado would then bind every interface
                return listen(port, address=LOOPBACK, **kwargs)

            app.listen = listen_on_loopback
            return app

    bridge = LoopbackBridge(zmq_url=None, host=LOOPBACK)
    print(f"zmq_url={bridge.zmq_url}\nweb_url={bridge.web_url}", flush=True)
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, 1)  # nobody reads our pipes after start-up: never block on a full one
    os.dup2(devnull, 2)

    def stop_if_orphaned() -> None:
        if os.getppid() != parent_pid:
            tornado.ioloop.IOLoop.current().stop()

    tornado.ioloop.PeriodicCallback(stop_if_orphaned, 500).start()
    bridge.run()


# --- the client window meshcat.Visualizer talks to ------------------------------------------


class _Window:
    """Records every command; forwards it to a live server (with timeouts) when there is one."""

    def __init__(self, zmq_url: str | None, web_url: str | None, timeout: float) -> None:
        self.recorder = _Recorder()
        self.zmq_url, self.web_url, self.timeout = zmq_url, web_url, timeout
        self.socket: zmq.Socket | None = None
        self.failure: str | None = None
        if zmq_url is not None:
            self._connect()
            if web_url is None:
                self.web_url = self._request([b"url"]).decode("utf-8")
                self._connect()  # as meshcat does: a fresh socket after asking for the URL

    def _connect(self) -> None:
        if self.socket is not None:
            self.socket.close(linger=0)
        sock = zmq.Context.instance().socket(zmq.REQ)
        ms = int(self.timeout * 1000)
        sock.setsockopt(zmq.LINGER, 0)  # never block interpreter exit on unsent messages
        sock.setsockopt(zmq.SNDTIMEO, ms)
        sock.setsockopt(zmq.RCVTIMEO, ms)
        sock.setsockopt(zmq.IMMEDIATE, 1)  # queue only on live connections
        sock.connect(self.zmq_url)
        self.socket = sock

    def _request(self, frames: list[bytes]) -> bytes:
        if self.failure is not None:
            raise MeshcatServerError(self.failure)
        try:
            self.socket.send_multipart(frames)
            reply = self.socket.recv()
        except zmq.ZMQError as err:  # zmq.Again on timeout
            self.failure = (
                f"meshcat server at {self.zmq_url} did not answer within "
                f"{self.timeout:g} s ({err}); the scene is still recorded locally"
            )
            self.socket.close(linger=0)
            raise MeshcatServerError(self.failure) from None
        if reply.startswith(b"error"):
            raise MeshcatServerError(f"meshcat server refused {frames[0]!r}: {reply.decode()}")
        return reply

    def send(self, command: Any) -> None:
        data = command.lower()
        packed = umsgpack.packb(data)
        self.recorder.record(data, packed)
        if self.zmq_url is not None:
            self._request([data["type"].encode(), data["path"].encode(), packed])

    def get_scene(self) -> str:
        return _page(self.recorder.commands(), "irltp_lite scene")

    def open(self) -> None:
        if self.web_url is None:
            raise MeshcatServerError("this scene has no server; use Scene.save_html instead")
        webbrowser.open(self.web_url, new=2)

    def close(self) -> None:
        if self.socket is not None:
            self.socket.close(linger=0)
            self.socket = None
        if self.zmq_url is not None and self.failure is None:
            self.failure = "scene closed"


# --- the scene ------------------------------------------------------------------------------


MAX_SAMPLES = 200_000
"""Most points `resample_polyline` makes (animation frames): a trajectory that would need more
(e.g. a smooth point at x = 10^9 m) is refused before anything is allocated."""


def _points(trajectory: Any) -> np.ndarray:
    points = np.asarray(getattr(trajectory, "points", trajectory), dtype=np.float64)
    if points.ndim != 2 or points.shape[1] != 3 or len(points) == 0:
        raise InvalidInputError(f"a trajectory must be (T, 3) points in metres, got {points.shape}")
    if not np.isfinite(points).all():
        raise InvalidInputError("a trajectory has NaN or inf coordinates")
    return points


def resample_polyline(points: np.ndarray, spacing: float) -> np.ndarray:
    """Points ``(M, 3)`` every ``spacing`` metres of arc length along ``points`` ``(T, 3)`` (ends kept).

    Raises:
        InvalidInputError: ``spacing`` <= 0, or more than `MAX_SAMPLES` points would be needed.
    """
    if not spacing > 0:
        raise InvalidInputError(f"resampling spacing must be > 0, got {spacing}")
    arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(points, axis=0), axis=1))])
    if arc[-1] == 0.0:
        return points[:1].copy()
    if arc[-1] / spacing > MAX_SAMPLES:
        raise InvalidInputError(
            f"a trajectory {arc[-1]:.3g} m long needs more than {MAX_SAMPLES} animation frames "
            f"of {spacing:g} m (a point far outside the world?)"
        )
    ticks = np.append(np.arange(0.0, arc[-1], spacing), arc[-1])
    return np.stack([np.interp(ticks, arc, points[:, k]) for k in range(3)], axis=1)


def _headings(points: np.ndarray) -> np.ndarray:
    """Yaw ``(T,)`` of the planar motion leaving each point; vertical or final steps keep the last."""
    step = np.diff(points[:, :2], axis=0)
    moving = np.hypot(step[:, 0], step[:, 1]) > 1e-9
    yaw = np.where(moving, np.arctan2(step[:, 1], step[:, 0]), 0.0)
    last = np.maximum.accumulate(np.where(moving, np.arange(len(step)), -1))  # forward fill
    held = np.where(last >= 0, yaw[np.maximum(last, 0)], 0.0)
    return np.append(held, held[-1]) if len(held) else np.zeros(len(points))


class Scene:
    """A meshcat scene of one hex world (wraps `meshcat.Visualizer`).

    Args:
        server: False (record only, for `static_html`), True (start a loopback
            `MeshcatServer` owned and closed by this scene), a running `MeshcatServer`, or a
            ``tcp://…`` ZMQ URL of a server started elsewhere.
        timeout: seconds any call waits for the server before raising `MeshcatServerError`.
        title: the exported page's title.

    Everything is drawn under ``/irltp``, centred at the origin and scaled to a few units so
    meshcat's default camera frames it. Use as a context manager, or call `close`.
    """

    def __init__(
        self,
        *,
        server: bool | str | MeshcatServer = False,
        timeout: float = 5.0,
        title: str = "irltp_lite scene",
    ) -> None:
        self.server: MeshcatServer | None = None
        self._owns_server = server is True
        zmq_url = web_url = None
        if server is True:
            self.server = MeshcatServer()
        elif isinstance(server, MeshcatServer):
            self.server = server
        elif isinstance(server, str):
            zmq_url = server
        elif server is not False:
            raise InvalidInputError(
                f"server must be a bool, a MeshcatServer or a URL, got {server!r}"
            )
        if self.server is not None:
            zmq_url, web_url = self.server.zmq_url, self.server.web_url
        self.title = title
        try:
            self.window = _Window(zmq_url, web_url, timeout)
        except BaseException:
            self.close()
            raise
        self.vis = meshcat.Visualizer(window=self.window)
        self.root = self.vis["irltp"]
        self.vis["/Grid"].set_property("visible", False)
        self.vis["/Axes"].set_property("visible", False)
        self.layout: HexLayout | None = None

    @property
    def url(self) -> str | None:
        """The viewer's web URL (http://127.0.0.1:…/static/), or None without a server."""
        return self.window.web_url

    # -- content
    def add_world(self, world: Any, *, floor: bool = True, opacity: float = 1.0) -> Scene:
        """Obstacle prisms (one merged mesh, red), a light-blue floor, and a camera that fits.

        Args:
            world: a `HexWorld`.
            floor: draw the hex tiling under level 0.
            opacity: obstacle opacity (1 = opaque).
        """
        self.layout = world.layout
        self.fit_camera(world)
        blocked = np.argwhere(world.occupancy)
        if len(blocked):
            verts, faces = hex_prism_mesh(world.layout, blocked, shrink=0.97)
            material = g.MeshLambertMaterial(color=HEX_COLORS["obstacle"], opacity=opacity)
            self.root["obstacles"].set_object(g.TriangularMeshGeometry(verts, faces), material)
        if floor:
            ground = world.all_cells()[world.all_cells()[:, 2] == 0] - np.array([0, 0, 1])
            verts, faces = hex_prism_mesh(world.layout, ground, shrink=0.95, top_only=True)
            self.root["floor"].set_object(
                g.TriangularMeshGeometry(verts, faces),
                g.MeshLambertMaterial(color=HEX_COLORS["free"]),
            )
        return self

    def add_corridor(
        self, world: Any, cells: np.ndarray, *, name: str = "corridor", opacity: float = 0.25
    ) -> Scene:
        """Translucent light-blue prisms over ``cells`` ``(K, 3)`` (e.g. a flight corridor)."""
        cells = np.asarray(cells, dtype=np.int64).reshape(-1, 3)
        if len(cells):
            verts, faces = hex_prism_mesh(world.layout, cells, shrink=0.9)
            material = g.MeshLambertMaterial(
                color=HEX_COLORS["free"], opacity=opacity, transparent=True, depthWrite=False
            )
            self.root[name].set_object(g.TriangularMeshGeometry(verts, faces), material)
        return self

    def add_trajectory(
        self,
        trajectory: Any,
        *,
        name: str = "trajectory",
        color: int | None = None,
        tube_radius: float | None = None,
    ) -> Scene:
        """A polyline through ``(T, 3)`` points in metres (or an object with ``.points``).

        Drawn as a 1-px line plus a tube of ``tube_radius`` metres (default ``0.12 * size``; 0
        for the line only) under ``/irltp/<name>/line`` and ``/irltp/<name>/tube``.
        """
        points = _points(trajectory)
        color = HEX_COLORS["trajectory"] if color is None else color
        node = self.root[name]
        node["line"].set_object(
            g.Line(g.PointsGeometry(points.T.astype(np.float32)), g.LineBasicMaterial(color=color))
        )
        radius = 0.12 * (self.layout or HexLayout()).size if tube_radius is None else tube_radius
        if radius > 0 and len(points) > 1:
            verts, faces = tube_mesh(points, radius)
            if len(faces):
                node["tube"].set_object(
                    g.TriangularMeshGeometry(verts, faces), g.MeshLambertMaterial(color=color)
                )
        return self

    def add_markers(self, start: np.ndarray | None, goal: np.ndarray | None) -> Scene:
        """Green start and gold goal spheres at the centres of cells ``(3,)``."""
        layout = self.layout or HexLayout()
        for name, cell in (("start", start), ("goal", goal)):
            if cell is None:
                continue
            node = self.root[name]
            node.set_object(
                g.Sphere(0.35 * layout.size), g.MeshLambertMaterial(color=HEX_COLORS[name])
            )
            node.set_transform(tf.translation_matrix(layout.cell_to_point(np.asarray(cell))))
        return self

    def animate_uav(
        self,
        trajectory: Any,
        *,
        speed: float | None = 10.0,
        fps: float = 20.0,
        play: bool = True,
        repetitions: int = 1,
    ) -> Scene:
        """A small quadrotor flying along ``(T, 3)`` points in metres, facing its motion.

        Args:
            trajectory: ``(T, 3)`` points (or an object with ``.points``).
            speed: flight speed (m/s); the polyline is resampled to ``speed / fps`` metres per
                frame. None: one given point per frame.
            fps: animation frame rate.
            play: start playing on load; False loads it paused at the first point (the page's
                animation controls play it).
            repetitions: times the clip plays.
        """
        points = _points(trajectory)
        if speed is not None:
            points = resample_polyline(points, speed / fps)
        size = (self.layout or HexLayout()).size
        uav = self.root["uav"]
        uav["body"].set_object(
            g.Box([0.7 * size, 0.7 * size, 0.2 * size]),
            g.MeshLambertMaterial(color=HEX_COLORS["uav"]),
        )
        for k, angle in enumerate((np.pi / 4, -np.pi / 4)):
            arm = uav[f"arm{k}"]
            arm.set_object(
                g.Box([2.0 * size, 0.12 * size, 0.08 * size]),
                g.MeshLambertMaterial(color=HEX_COLORS["uav"]),
            )
            arm.set_transform(tf.rotation_matrix(angle, [0, 0, 1]))
        yaw = _headings(points)
        poses = [
            tf.translation_matrix(p) @ tf.rotation_matrix(a, [0, 0, 1])
            for p, a in zip(points, yaw, strict=True)
        ]
        uav.set_transform(poses[0])
        animation = Animation(default_framerate=fps)
        for frame, pose in enumerate(poses):
            with animation.at_frame(uav, frame) as at:
                at.set_transform(pose)
        self.vis.set_animation(animation, play=play, repetitions=repetitions)
        return self

    def fit_camera(self, world: Any, *, width: float = 4.0) -> Scene:
        """Centre the world at the origin, scale it to ``width`` units, and look from the south-east."""
        low, high = world.bounds
        scale = width / float(np.max(high - low))
        centre = 0.5 * (low + high)
        self.root.set_transform(tf.scale_matrix(scale) @ tf.translation_matrix(-centre))
        # the camera object lives in meshcat's y-up "rotated" frame: (x, y, z)_world -> (x, z, -y)
        self.vis["/Cameras/default/rotated/<object>"].set_property("position", [1.6, 4.2, 3.0])
        return self

    # -- export and lifetime
    def static_html(self) -> str:
        """A standalone HTML page (viewer script inline, ~0.9 MB) of everything drawn so far."""
        return _page(self.window.recorder.commands(), self.title)

    def save_html(self, path: str | os.PathLike) -> Path:
        """Write `static_html` to ``path`` atomically (temporary file + rename); returns the path."""
        path = Path(path)
        if not path.parent.is_dir():
            raise InvalidInputError(f"cannot write {path}: folder {path.parent} does not exist")
        return atomic_write_text(path, self.static_html())

    def show(self, height: int = 400) -> Any:
        """The page in a notebook cell (an iframe of `static_html`; no server needed)."""
        return self.vis.render_static(height=height)

    def open(self) -> Scene:
        """Open the live viewer in a web browser (needs a server)."""
        self.window.open()
        return self

    def close(self) -> None:
        """Close the ZMQ socket and stop the server if this scene started it; never blocks long."""
        window = getattr(self, "window", None)
        if window is not None:
            window.close()
        if self._owns_server and self.server is not None:
            self.server.close()

    def __enter__(self) -> Scene:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def scenario_scene(
    world: Any,
    *,
    start: np.ndarray | None = None,
    goal: np.ndarray | None = None,
    trajectories: Sequence[Any] = (),
    corridor: np.ndarray | None = None,
    animate: bool = True,
    play: bool = True,
    server: bool | str | MeshcatServer = False,
    title: str = "irltp_lite scene",
) -> Scene:
    """A `Scene` of a world with its corridor, trajectories (the first one flown by the UAV).

    Args:
        world: a `HexWorld`.
        start, goal: cells ``(3,)`` drawn as spheres.
        trajectories: ``(T, 3)`` point arrays (or objects with ``.points``), drawn as lines.
        corridor: cells ``(K, 3)`` drawn translucent.
        animate, play: animate the UAV along the first trajectory; start playing on load.
        server, title: as in `Scene`.
    """
    scene = Scene(server=server, title=title)
    scene.add_world(world)
    if corridor is not None:
        scene.add_corridor(world, corridor)
    for k, trajectory in enumerate(trajectories):
        scene.add_trajectory(
            trajectory, name=f"trajectory{k}", color=_TRAJECTORY_COLORS[k % len(_TRAJECTORY_COLORS)]
        )
    scene.add_markers(start, goal)
    if animate and len(trajectories):
        scene.animate_uav(trajectories[0], play=play)
    return scene


def _main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description="loopback meshcat server (internal)")
    parser.add_argument("--serve", action="store_true", required=True)
    parser.add_argument("--parent-pid", type=int, required=True)
    _serve(parser.parse_args(argv).parent_pid)


if __name__ == "__main__":
    _main()
