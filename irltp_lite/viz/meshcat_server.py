"""A meshcat server that listens on 127.0.0.1 only, the client window that talks to it with
timeouts, and the local record of every command (what meshcat's server would keep).

meshcat 0.3.2's own launcher binds its ZMQ socket to ``tcp://127.0.0.1`` but its tornado web
server to *every* interface (``app.listen(port)`` with no address), pipes the server's stderr
without ever reading it, and its client sockets have no timeouts (a dead server hangs the caller
forever). Here the server's web app is forced onto 127.0.0.1, the client's ZMQ socket has
send/receive timeouts and ``linger=0``, and the server stops by itself when its parent process
dies. A server that stops answering raises `MeshcatServerError` within ``timeout`` seconds; the
local record is kept, so the page can still be exported. `viz.meshcat` builds scenes on top.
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

import umsgpack
import zmq

with warnings.catch_warnings():  # meshcat 0.3.2 imports the deprecated zmq.eventloop.ioloop
    warnings.filterwarnings("ignore", message="zmq.eventloop.ioloop", category=DeprecationWarning)
    import meshcat
    from meshcat.servers.tree import SceneTree, find_node, walk

from irltp_lite.errors import IrltpError

LOOPBACK = "127.0.0.1"
VIEWER_JS = Path(meshcat.__file__).parent / "viewer" / "dist" / "main.min.js"


class MeshcatServerError(IrltpError, ConnectionError):
    """The meshcat server could not start, or stopped answering within the timeout."""


# --- the local record of a scene (what meshcat's server keeps) -------------------------------


class SceneRecord:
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


def standalone_page(commands: Sequence[bytes], title: str) -> str:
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


def is_loopback(url: str) -> bool:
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
            "irltp_lite.viz.meshcat_server",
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
        if not (is_loopback(self.zmq_url) and is_loopback(self.web_url)):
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


def serve(parent_pid: int) -> None:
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


class ClientWindow:
    """Records every command; forwards it to a live server (with timeouts) when there is one."""

    def __init__(self, zmq_url: str | None, web_url: str | None, timeout: float) -> None:
        self.recorder = SceneRecord()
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
        return standalone_page(self.recorder.commands(), "irltp_lite scene")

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


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description="loopback meshcat server (internal)")
    parser.add_argument("--serve", action="store_true", required=True)
    parser.add_argument("--parent-pid", type=int, required=True)
    serve(parser.parse_args(argv).parent_pid)


if __name__ == "__main__":
    main()
