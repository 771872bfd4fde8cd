"""The live meshcat viewer: a loopback-only server, fed by the Replayer, seen in a real browser."""

from __future__ import annotations

import socket
from pathlib import Path
from urllib.parse import urlparse

import numpy as np
import pytest
from browser import browser_page, canvas_is_webgl, changed_fraction, hue_pixels, next_frames
from browser import screenshot as take_screenshot
from test_viewer_scene import synthetic_result

from smc_mm.errors import ViewerError

pytest.importorskip("meshcat")

ORANGE = (242, 140, 38)
LINK1_X = "() => viewer.scene_tree.find(['meshcat', 'smc_mm', 'robot', 'link_1']).object.position.x"


def listening_addresses(port: int) -> set[str]:
    """Local addresses (IPv4 dotted, or 'ipv6') with a TCP socket listening on ``port``."""
    found = set()
    for table, v6 in (("/proc/net/tcp", False), ("/proc/net/tcp6", True)):
        path = Path(table)
        if not path.exists():
            continue
        for line in path.read_text().splitlines()[1:]:
            fields = line.split()
            addr, hexport = fields[1].split(":")
            if int(hexport, 16) == port and fields[3] == "0A":  # 0A: LISTEN
                found.add("ipv6" if v6 else socket.inet_ntoa(bytes.fromhex(addr)[::-1]))
    return found


@pytest.fixture(scope="module")
def server():
    from smc_mm.viewer import MeshcatServer

    with MeshcatServer() as srv:
        yield srv


def test_server_listens_on_loopback_only(server):
    """Both the web port and the ZeroMQ port listen on 127.0.0.1 and nowhere else."""
    web, zmq = urlparse(server.web_url), urlparse(server.zmq_url)
    assert web.hostname == zmq.hostname == "127.0.0.1"
    assert listening_addresses(web.port) == {"127.0.0.1"}
    assert listening_addresses(zmq.port) == {"127.0.0.1"}


def test_busy_port_names_the_port_and_the_option():
    """A port taken by someone else is a one-line ViewerError that suggests --port."""
    from smc_mm.viewer import MeshcatServer

    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen(1)
        port = taken.getsockname()[1]
        with pytest.raises(ViewerError, match=rf"port {port} on 127.0.0.1 is busy.*--port"):
            MeshcatServer(port=port)


def test_server_stops_on_close():
    """close() ends the server process and frees its port."""
    from smc_mm.viewer import MeshcatServer

    srv = MeshcatServer()
    port = urlparse(srv.web_url).port
    srv.close()
    assert srv.process.poll() is not None
    assert listening_addresses(port) == set()


@pytest.mark.browser
def test_live_viewer_renders_and_follows_the_replayer(server):
    """A browser on the server's URL draws the robot and redraws it when the Replayer moves on."""
    from smc_mm.viewer import Replayer

    r = synthetic_result()
    player = Replayer(r, server.visualizer())
    player.show_frame(0)
    x_at = {k: float(r.base_pose[k, 0] + 0.25 * np.cos(r.base_pose[k, 2])) for k in (0, 200)}
    with browser_page() as page:
        page.goto(server.web_url)
        page.wait_for_function(f"() => Math.abs(({LINK1_X})() - {x_at[0]!r}) < 1e-9")
        assert canvas_is_webgl(page)
        next_frames(page)
        first = take_screenshot(page)
        player.show_frame(200)
        page.wait_for_function(f"() => Math.abs(({LINK1_X})() - {x_at[200]!r}) < 1e-9")
        next_frames(page)
        later = take_screenshot(page)
        assert first.reshape(-1, 3).std(axis=0).max() > 10
        assert hue_pixels(first, ORANGE) > 200
        assert changed_fraction(first, later) > 0.005
        assert page.js_errors == []


@pytest.mark.browser
def test_wait_for_browser_returns_once_a_page_is_open(server):
    """wait_for_browser() unblocks when a browser has connected, and commands still flow after.

    (meshcat's own server stops answering after a "wait"; the loopback server does not.)
    """
    from smc_mm.viewer import Replayer

    with browser_page() as page:
        page.goto(server.web_url)
        page.wait_for_function("() => viewer.connection && viewer.connection.readyState === 1")
        server.wait_for_browser()
        player = Replayer(synthetic_result(), server.visualizer())
        player.show_frame(150)
        x = float(player.result.base_pose[150, 0] + 0.25 * np.cos(player.result.base_pose[150, 2]))
        page.wait_for_function(f"() => Math.abs(({LINK1_X})() - {x!r}) < 1e-9")
