"""Collada and OBJ meshes drawn with their own materials and textures, everything inline.

A ``.dae`` file holds its colours in ``<effect>`` elements and names its texture images in
``<image><init_from>``; an ``.obj`` file names a material library (``mtllib``) whose ``map_Kd``
(and other ``map_*``) lines name texture images.  meshcat's ``_meshfile_object`` parses the
file in the browser with three.js's ColladaLoader or OBJLoader + MTLLoader and keeps the
file's materials; every file those loaders ask for is answered from ``resources``, a map from
the name written in the mesh file to a ``data:`` URI of the image read here, so the replay and
``report.html`` need no network and no file beside them.

Collada exporters often write ``<transparency>0</transparency>`` under ``opaque="A_ONE"``
meaning "opaque", which three.js reads as opacity 0: the part vanishes.  A material that would
come out fully transparent is made opaque here (:func:`opaque_dae`); a partly transparent one
is kept.

A file without materials of its own (a Collada file with no ``<effect>``, an OBJ file without
a readable ``mtllib``) is drawn as before: its triangles in the URDF visual's colour.  Images
three.js cannot decode from a ``data:`` URI by their name (``.tga``, ``.tif``) are left out:
their faces take the material's colour.
"""

from __future__ import annotations

import base64
import functools
import re
import urllib.parse
from pathlib import Path

from .backend import require_meshcat

__all__ = ["mesh_file_object", "opaque_dae", "texture_resources"]

#: Image types embedded as ``data:`` URIs (by file suffix).
IMAGE_TYPES = {
    ".png": "image/png",
    ".jpg": "image/jpeg",
    ".jpeg": "image/jpeg",
    ".gif": "image/gif",
    ".bmp": "image/bmp",
    ".webp": "image/webp",
}

_DAE_IMAGE = re.compile(r"<image\b[^>]*>.*?<init_from>\s*([^<]+?)\s*</init_from>", re.S)
_EFFECT = re.compile(r"<effect\b.*?</effect>", re.S)
_TRANSPARENT = re.compile(
    r"<transparent\b([^>]*)>\s*<color[^>]*>([^<]*)</color>\s*</transparent>", re.S
)
_TRANSPARENCY = re.compile(r"<transparency>\s*<float[^>]*>([^<]*)</float>\s*</transparency>", re.S)
_MTLLIB = re.compile(r"^\s*mtllib\s+(.+?)\s*$", re.M)
_MTL_MAP = re.compile(r"^\s*(?:map_\w+|bump|disp|decal|refl)\s+.*?(\S+)\s*$", re.M)


def _image_file(name: str, folder: Path) -> Path | None:
    """The image file a mesh names (relative to its folder, ``file://`` or URL-quoted)."""
    text = urllib.parse.unquote(name.strip())
    if text.startswith("file://"):
        text = text[len("file://") :]
    path = Path(text) if Path(text).is_absolute() else folder / text
    if path.suffix.lower() not in IMAGE_TYPES or not path.is_file():
        return None
    return path


def _data_uri(path: Path) -> str:
    mime = IMAGE_TYPES[path.suffix.lower()]
    return f"data:{mime};base64," + base64.b64encode(path.read_bytes()).decode("ascii")


def texture_resources(names, folder: Path) -> dict[str, str]:
    """``{name as written: data URI}`` of the named images found in ``folder`` (others left out)."""
    out = {}
    for name in names:
        path = _image_file(name, folder)
        if path is not None:
            out[name.strip()] = _data_uri(path)
    return out


def _opacity(effect: str) -> float:
    """The opacity three.js's ColladaLoader gives an ``<effect>`` (1 without transparency)."""
    t, c = _TRANSPARENCY.search(effect), _TRANSPARENT.search(effect)
    if t is None:
        return 1.0
    try:
        amount = float(t.group(1))
        rgba = [float(x) for x in c.group(2).split()] if c else [1.0, 1.0, 1.0, 1.0]
    except ValueError:
        return 1.0
    if c is not None and "RGB_ZERO" in c.group(1):
        return 1.0 - rgba[0] * amount
    return (rgba[3] if len(rgba) > 3 else 1.0) * amount


def opaque_dae(text: str) -> str:
    """The Collada text with the transparency of every fully transparent material removed."""

    def fix(match: re.Match) -> str:
        effect = match.group(0)
        return _TRANSPARENCY.sub("", effect) if _opacity(effect) <= 0.0 else effect

    return _EFFECT.sub(fix, text)


@functools.cache
def _object_class():
    mg = require_meshcat().geometry

    class MeshFileObject(mg.Object):
        """A mesh file parsed in the browser with its own materials (``_meshfile_object``)."""

        def __init__(self, fmt: str, data: str, resources: dict, mtl_library: str | None):
            mg.SceneElement.__init__(self)
            self.format, self.data = fmt, data
            self.resources, self.mtl_library = resources, mtl_library

        def lower(self):
            obj = {
                "uuid": self.uuid,
                "type": "_meshfile_object",
                "format": self.format,
                "data": self.data,
                "resources": self.resources,
                "matrix": [1.0, 0, 0, 0, 0, 1.0, 0, 0, 0, 0, 1.0, 0, 0, 0, 0, 1.0],
            }
            if self.mtl_library is not None:
                obj["mtl_library"] = self.mtl_library
            return {
                "metadata": {"version": 4.5, "type": "Object"},
                "geometries": [],
                "materials": [],
                "object": obj,
            }

    return MeshFileObject


def mesh_file_object(path: Path):
    """The meshcat object of a ``.dae`` or ``.obj`` file drawn with its own materials.

    Returns:
        The object, or ``None`` when the file has no materials of its own (draw its triangles
        in the URDF colour instead).

    Raises:
        OSError, UnicodeDecodeError: the file (or its material library) cannot be read.
    """
    text = path.read_text(encoding="utf-8")
    folder = path.parent
    if path.suffix.lower() == ".dae":
        if "<effect" not in text:
            return None
        resources = texture_resources(_DAE_IMAGE.findall(text), folder)
        return _object_class()("dae", opaque_dae(text), resources, None)
    libraries = []
    for name in _MTLLIB.findall(text):
        lib = folder / name
        if lib.is_file():
            libraries.append(lib.read_text(encoding="utf-8"))
    if not libraries:
        return None
    mtl = "\n".join(libraries)
    resources = texture_resources(_MTL_MAP.findall(mtl), folder)
    return _object_class()("obj", text, resources, mtl)
