"""A meshcat server on the loopback interface only, run as a child process.

meshcat's own server binds its ZeroMQ socket to 127.0.0.1 but its web server to every
interface (tornado's ``listen(port)``).  :class:`LoopbackBridge` pins the web server to
127.0.0.1 as well, and ``python -m smc_mm.viewer.server [--port P]`` runs it, printing
``zmq_url=...`` and ``web_url=...`` like ``meshcat-server`` does.  :class:`MeshcatServer` starts
that process, waits for the two lines and stops it on :meth:`~MeshcatServer.close`.

No server outlives the process that started it: ``close()`` runs on every exit of a ``with``
block (an exception, Ctrl-C, or SIGTERM/SIGHUP under :func:`smc_mm.signals.signals_as_exceptions`),
and the child itself (``--parent-pid``) watches its parent and exits within
:data:`WATCHDOG_PERIOD` seconds once the parent is gone, however it ended (SIGKILL included).
"""

from __future__ import annotations

import argparse
import contextlib
import io
import os
import select
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from ..errors import ConfigError, ViewerError
from .backend import require_meshcat

__all__ = ["HOST", "MeshcatServer", "check_port_free"]

HOST = "127.0.0.1"
_BUSY_EXIT = 3
WATCHDOG_PERIOD = 0.2
"""How often [s] the server child checks that the process that started it is still there."""


def check_port_free(port: int) -> None:
    """Raise if ``port`` cannot be bound on 127.0.0.1 (as tornado binds it: SO_REUSEADDR).

    Raises:
        ConfigError: port is outside 1..65535.
        ViewerError: the port is busy.
    """
    if not isinstance(port, int) or not 1 <= port <= 65535:
        raise ConfigError(f"port must be an integer in 1..65535, got {port!r}")
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            sock.bind((HOST, port))
        except OSError:
            raise ViewerError(
                f"port {port} on {HOST} is busy; choose another with --port "
                "(or leave --port out to take the first free port from 7000)"
            ) from None


class MeshcatServer:
    """A loopback meshcat server process.

    Args:
        port: Web port on 127.0.0.1 (default: the first free one from 7000).
        timeout: Longest wait for the server to come up [s].

    Attributes:
        web_url: The viewer's address, ``http://127.0.0.1:<port>/static/``.
        zmq_url: The command socket, ``tcp://127.0.0.1:<port>``.

    Raises:
        ViewerError: meshcat is missing, the port is busy, or the server did not start.
    """

    def __init__(self, port: int | None = None, timeout: float = 30.0) -> None:
        require_meshcat()
        if port is not None:
            check_port_free(port)
        cmd = [sys.executable, "-u", "-m", "smc_mm.viewer.server", "--parent-pid", str(os.getpid())]
        if port is not None:
            cmd += ["--port", str(port)]
        env = dict(os.environ)  # the child must import this very smc_mm, installed or not
        root = str(Path(__file__).resolve().parents[2])
        env["PYTHONPATH"] = os.pathsep.join(p for p in (root, env.get("PYTHONPATH")) if p)
        self._stderr = tempfile.TemporaryFile()
        self.process = subprocess.Popen(
            cmd, stdout=subprocess.PIPE, stderr=self._stderr, stdin=subprocess.DEVNULL, env=env
        )
        self._out = b""
        try:
            self.zmq_url = self._read_value("zmq_url=", timeout)
            self.web_url = self._read_value("web_url=", timeout)
        except BaseException:
            self.close()
            raise
        self._visualizer = None

    def _read_value(self, key: str, timeout: float) -> str:
        """Read the child's stdout (unbuffered, via select) up to the line ``key...``."""
        deadline = time.monotonic() + timeout
        stdout = self.process.stdout
        assert stdout is not None
        fd = stdout.fileno()
        while True:
            lines = self._out.split(b"\n")
            for i, raw in enumerate(lines[:-1]):
                line = raw.decode("utf-8", "replace").strip()
                if line.startswith(key):
                    self._out = b"\n".join(lines[i + 1 :])
                    return line[len(key) :]
            left = deadline - time.monotonic()
            ready, _, _ = select.select([fd], [], [], max(0.0, min(left, 0.5)))
            chunk = os.read(fd, 4096) if ready else b""
            self._out += chunk
            if not chunk and self.process.poll() is not None:
                self._stderr.seek(0)
                err = self._stderr.read().decode("utf-8", "replace").strip().splitlines()
                reason = err[-1] if err else f"exit code {self.process.returncode}"
                raise ViewerError(f"the meshcat server did not start: {reason}")
            if left <= 0:
                raise ViewerError(f"the meshcat server did not start within {timeout:g} s")

    def visualizer(self):
        """A ``meshcat.Visualizer`` connected to this server (its replies time out after 20 s)."""
        if self._visualizer is None:
            meshcat = require_meshcat()
            import zmq

            with contextlib.redirect_stdout(io.StringIO()):  # ViewerWindow prints the URL
                window = meshcat.visualizer.ViewerWindow(
                    zmq_url=self.zmq_url, start_server=False, server_args=[]
                )
            for sock_option in (zmq.RCVTIMEO, zmq.SNDTIMEO):
                window.zmq_socket.setsockopt(sock_option, 20000)
            window.zmq_socket.setsockopt(zmq.LINGER, 0)
            self._visualizer = meshcat.Visualizer(window=window)
        return self._visualizer

    def wait_for_browser(self) -> None:
        """Block until a browser has opened :attr:`web_url` (Ctrl-C to give up).

        Raises:
            ViewerError: the server process ended.
        """
        import zmq

        sock = self.visualizer().window.zmq_socket
        sock.send(b"wait")
        while True:
            try:
                sock.recv()
                return
            except zmq.Again:
                if self.process.poll() is not None:
                    raise ViewerError("the meshcat server stopped while waiting for a browser")

    def close(self) -> None:
        """Stop the server process (idempotent)."""
        if self._visualizer_socket_open():
            self._visualizer.window.zmq_socket.close(linger=0)
        if self.process.poll() is None:
            self.process.terminate()
            try:
                self.process.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()
        if self.process.stdout is not None:
            self.process.stdout.close()
        self._stderr.close()

    def _visualizer_socket_open(self) -> bool:
        vis = getattr(self, "_visualizer", None)
        return vis is not None and not vis.window.zmq_socket.closed

    def __enter__(self) -> MeshcatServer:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def _loopback_bridge_class():
    from meshcat.servers.zmqserver import ZMQWebSocketBridge

    class LoopbackBridge(ZMQWebSocketBridge):
        """meshcat's server with its web server bound to 127.0.0.1 only."""

        def make_app(self):
            app = super().make_app()
            listen = app.listen

            def listen_loopback(port, **kwargs):
                kwargs["address"] = HOST
                return listen(port, **kwargs)

            app.listen = listen_loopback
            return app

        def wait_for_websockets(self):
            # meshcat answers "wait" on the raw socket from a timer callback, outside its
            # ZMQStream; the stream then misses the edge-triggered event of the next request
            # and the client hangs.  Answering through the stream keeps it polling.
            if len(self.websocket_pool) > 0:
                self.zmq_stream.send(b"ok")
            else:
                self.ioloop.call_later(0.1, self.wait_for_websockets)

    return LoopbackBridge


def _watch_parent(parent_pid: int) -> None:
    """Exit this process once ``parent_pid`` is no longer its parent (a daemon thread).

    When a parent dies its children are handed to init (or a subreaper), so ``os.getppid()``
    changes; this covers every way the parent can end, SIGKILL included.
    """
    import threading

    def watch() -> None:
        while os.getppid() == parent_pid:
            time.sleep(WATCHDOG_PERIOD)
        os._exit(0)

    if os.getppid() != parent_pid:
        os._exit(0)
    threading.Thread(target=watch, name="parent-watchdog", daemon=True).start()


def main(argv: list[str] | None = None) -> int:
    """Run a loopback meshcat server until terminated (or until ``--parent-pid`` is gone)."""
    parser = argparse.ArgumentParser(description="meshcat server bound to 127.0.0.1 only")
    parser.add_argument("--port", type=int, default=None, help="web port (default: 7000 and up)")
    parser.add_argument(
        "--parent-pid",
        type=int,
        default=None,
        help="exit as soon as this process is no longer our parent (it ended, even by SIGKILL)",
    )
    args = parser.parse_args(argv)
    if args.parent_pid is not None:
        _watch_parent(args.parent_pid)
    bridge_cls = _loopback_bridge_class()
    try:
        bridge = bridge_cls(host=HOST, port=args.port)
    except OSError as exc:
        print(f"port {args.port} on {HOST} is busy: {exc}", file=sys.stderr)
        return _BUSY_EXIT
    print(f"zmq_url={bridge.zmq_url}")
    print(f"web_url={bridge.web_url}")
    sys.stdout.flush()
    with contextlib.suppress(KeyboardInterrupt):
        bridge.run()
    return 0


if __name__ == "__main__":
    os.environ.setdefault("PYTHONUNBUFFERED", "1")
    sys.exit(main())
