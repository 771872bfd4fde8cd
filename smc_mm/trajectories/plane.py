r"""Planes in 3D: the orthonormal axes a planar path (circle, figure-eight) is drawn with.

A plane through a centre :math:`c_0` is given by its unit normal :math:`n` (or one of the named
planes ``"xy"``, ``"xz"``, ``"yz"``).  Its first axis :math:`e_a` is the world x axis projected
into the plane (the world y axis when :math:`|n \cdot e_x| > 0.9`), normalised; the second is
:math:`e_b = n \times e_a`, so :math:`(e_a, e_b, n)` is right-handed and a point turning from
:math:`e_a` toward :math:`e_b` turns counter-clockwise about :math:`n`.  The named planes give
``"xy"``: :math:`(e_x, e_y)`, normal :math:`+e_z`; ``"xz"``: :math:`(e_x, e_z)`, normal
:math:`-e_y`; ``"yz"``: :math:`(e_y, e_z)`, normal :math:`+e_x`.
"""

from __future__ import annotations

import numpy as np

from .._validate import check_str
from ..errors import ConfigError
from .sample import PathSample, finite_number

__all__ = ["PLANES", "in_plane", "plane_axes", "resolve_plane"]

PLANES = {"xy": (0.0, 0.0, 1.0), "xz": (0.0, -1.0, 0.0), "yz": (1.0, 0.0, 0.0)}


def plane_axes(normal) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Axes ``(e_a, e_b, n)`` of the plane with the given normal (module convention).

    Args:
        normal: Normal vector (3,), any non-zero length [-].

    Raises:
        ConfigError: not three finite numbers, or of zero length.

    """
    try:
        vals = tuple(normal)
    except TypeError:
        vals = (normal,)
    if len(vals) != 3:
        raise ConfigError(f"normal must be a vector (nx, ny, nz), got {normal!r}")
    n = np.array([finite_number("normal", x, "-") for x in vals])
    length = float(np.linalg.norm(n))
    if length < 1e-12:
        raise ConfigError(f"normal must have a non-zero length, got {normal!r}")
    n /= length
    ref = np.array([1.0, 0.0, 0.0]) if abs(n[0]) <= 0.9 else np.array([0.0, 1.0, 0.0])
    ea = ref - (ref @ n) * n
    ea /= np.linalg.norm(ea)
    eb = np.cross(n, ea)
    return ea, eb, n


def resolve_plane(plane: str, normal) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Axes of a plane given by name or by normal (``normal`` wins; then ``plane`` must be xy).

    Raises:
        ConfigError: unknown plane name, both a non-default plane and a normal, bad normal.

    """
    check_str("plane", plane)
    if plane not in PLANES:
        raise ConfigError(f"unknown plane {plane!r}; valid planes: {', '.join(PLANES)}")
    if normal is None:
        return plane_axes(PLANES[plane])
    if plane != "xy":
        raise ConfigError(f"give plane or normal, not both (plane={plane!r}, normal={normal!r})")
    return plane_axes(normal)


def in_plane(center, ea, eb, u: tuple, v: tuple):
    """Points :math:`c_0 + u e_a + v e_b` and their derivatives, (N, 3) each.

    Args:
        center: :math:`c_0` [m], (3,).
        ea: First plane axis (3,).
        eb: Second plane axis (3,).
        u: ``(value, rate, acceleration)`` of the coordinate along ``ea``, (N,) each.
        v: The same along ``eb``.

    """
    p = np.asarray(center, dtype=float) + np.outer(u[0], ea) + np.outer(v[0], eb)
    return PathSample(
        p, np.outer(u[1], ea) + np.outer(v[1], eb), np.outer(u[2], ea) + np.outer(v[2], eb)
    )
