"""A meshcat window that keeps the scene in memory and writes it out as one HTML file.

meshcat's own ``Visualizer.static_html()`` asks a running meshcat server (ZeroMQ plus a web
server) for its scene tree.  :class:`SceneRecorder` is a drop-in window for
``meshcat.Visualizer(window=...)`` that keeps the same tree in-process instead: writing an HTML
replay then opens no socket and needs no free port.  Its tree follows the server's rules
(``set_object`` clears a node's properties, ``delete`` drops a subtree), and
:meth:`SceneRecorder.get_scene` embeds meshcat's viewer script and replays every command in
tree order, synchronously, when the page loads.
"""

from __future__ import annotations

import base64
import html
from pathlib import Path

from .backend import require_meshcat

__all__ = ["SceneRecorder", "recording_visualizer"]

_PAGE = """<!DOCTYPE html>
<html>
<head>
<meta charset="utf-8">
<title>{title}</title>
<style>
body {{ margin: 0; }}
#meshcat-pane {{ width: 100vw; height: 100vh; overflow: hidden; }}
{style}
</style>
</head>
<body>
<div id="meshcat-pane"></div>
{overlay}
<script>
{script}
</script>
<script>
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
(function () {{
  var commands = [
{commands}
  ];
  for (var i = 0; i < commands.length; i++) {{
    var raw = atob(commands[i]);
    var bytes = new Uint8Array(raw.length);
    for (var j = 0; j < raw.length; j++) {{ bytes[j] = raw.charCodeAt(j); }}
    viewer.handle_command_bytearray(bytes);
  }}
  window.smcMmCommands = commands.length;
}})();
</script>
</body>
</html>
"""


class SceneRecorder:
    """In-memory stand-in for meshcat's ``ViewerWindow`` (see the module docstring).

    Attributes:
        web_url: Always ``None``: nothing is served.
        base_nodes: Node names of the robot's base links when the recorded base moves (set by
            :func:`~smc_mm.viewer.html.record_replay`; see :mod:`smc_mm.viewer.follow`).
    """

    web_url = None
    base_nodes: list[str] | None = None

    def __init__(self) -> None:
        meshcat = require_meshcat()
        from meshcat.servers.tree import SceneTree

        self._meshcat = meshcat
        self.tree = SceneTree()
        self.commands_sent = 0

    def send(self, command) -> None:
        """Apply one meshcat command (``SetObject``, ``SetTransform``, ...) to the tree."""
        import umsgpack
        from meshcat.servers.tree import SceneTree, find_node

        data = command.lower()
        packed = umsgpack.packb(data)
        path = [p for p in data["path"].split("/") if p]
        kind = data["type"]
        self.commands_sent += 1
        if kind == "delete":
            if path:
                parent = find_node(self.tree, path[:-1])
                parent.pop(path[-1], None)
            else:
                self.tree = SceneTree()
            return
        node = find_node(self.tree, path)
        if kind == "set_object":
            node.object = packed
            node.properties = []
        elif kind == "set_transform":
            node.transform = packed
        elif kind == "set_property":
            node.properties.append(packed)
        elif kind == "set_animation":
            node.animation = packed

    def packed_commands(self) -> list[bytes]:
        """Every stored command, msgpack-encoded, in the order the page replays them."""
        from meshcat.servers.tree import walk

        out: list[bytes] = []
        for node in walk(self.tree):
            if node.object is not None:
                out.append(node.object)
            out.extend(node.properties)
            if node.transform is not None:
                out.append(node.transform)
            if node.animation is not None:
                out.append(node.animation)
        return out

    def get_scene(self, title: str = "MeshCat", overlay: str = "", style: str = "") -> str:
        """The whole scene as one self-contained HTML page (meshcat's viewer script inlined).

        Args:
            title: Page title (plain text; escaped here).
            overlay: Trusted HTML placed above the viewer (e.g. a legend).
            style: Extra CSS rules.
        """
        script_path = Path(self._meshcat.__file__).parent / "viewer" / "dist" / "main.min.js"
        script = script_path.read_text(encoding="utf-8")
        commands = ",\n".join(
            f'"{base64.b64encode(c).decode("ascii")}"' for c in self.packed_commands()
        )
        return _PAGE.format(
            title=html.escape(title), style=style, overlay=overlay, script=script, commands=commands
        )

    def wait(self) -> str:
        """Nothing to wait for: no browser ever connects to a recorder."""
        return "ok"


def recording_visualizer():
    """A ``meshcat.Visualizer`` whose window is a fresh :class:`SceneRecorder`."""
    meshcat = require_meshcat()
    return meshcat.Visualizer(window=SceneRecorder())
