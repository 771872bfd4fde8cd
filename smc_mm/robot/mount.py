r"""An arm on a base: a fixed-base arm URDF mounted on a box-shaped planar base body.

:func:`mounted_urdf` writes a new URDF (into a cache folder, named by a hash of its text, so the
same arm and mount always give the same file) that holds

- a link ``mount_base_link``: a solid box of size :math:`(l_x, l_y, l_z)` [m] standing on the
  floor (its frame at the centre of the bottom face, the box centre at :math:`z = l_z / 2`), of
  mass :math:`m` [kg] and rotational inertia about its centre, by default the solid box's

  .. math:: I = \tfrac{m}{12}\,\mathrm{diag}(l_y^2 + l_z^2,\; l_x^2 + l_z^2,\; l_x^2 + l_y^2),

  with a box visual and collision for the replay;
- a fixed joint ``mount_joint`` from it to the arm's root link at the mount pose
  :math:`(x, y, z, \text{roll}, \text{pitch}, \text{yaw})` [m, rad] (default: centred on the top
  face);
- every link and joint of the arm unchanged (meshes keep their ``package://`` URIs; relative
  mesh paths are made absolute, since the file lives elsewhere).

Pinocchio then puts its planar root joint at ``mount_base_link``; the arm's fixed root is
lumped into that body.  A URDF file (rather than ``pin.appendModel``) keeps one description for
the dynamics, the viewer's meshes and the result file, which stores the arm's URDF and the
:class:`Mount` and writes the same file again on replay.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
import xml.etree.ElementTree as ET
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from ..errors import ConfigError, UrdfError

__all__ = ["MOUNT_LINK", "Mount", "cache_dir", "mounted_urdf"]

MOUNT_LINK = "mount_base_link"
MOUNT_JOINT = "mount_joint"


def _floats(value, n: int, what: str) -> tuple[float, ...]:
    try:
        out = tuple(float(x) for x in value)
    except (TypeError, ValueError):
        raise ConfigError(f"mount {what} must be {n} numbers, got {value!r}") from None
    if len(out) != n or not all(np.isfinite(out)):
        raise ConfigError(f"mount {what} must be {n} finite numbers, got {value!r}")
    return out


@dataclass(frozen=True)
class Mount:
    """The base body an arm is mounted on.

    Attributes:
        mass: Base mass [kg] (> 0).
        size: Box size (l_x, l_y, l_z) [m] (each > 0).
        inertia: Principal moments (I_xx, I_yy, I_zz) [kg m^2] about the box centre, or ``None``
            for the solid box's (module formula).
        pose: Arm root in the base frame, (x, y, z) [m] or (x, y, z, roll, pitch, yaw)
            [m, rad]; ``None``: (0, 0, l_z), centred on the top face.
    """

    mass: float = 30.0
    size: tuple[float, float, float] = (0.6, 0.5, 0.3)
    inertia: tuple[float, float, float] | None = None
    pose: tuple[float, ...] | None = None

    def __post_init__(self) -> None:
        mass = float(self.mass) if isinstance(self.mass, (int, float)) else float("nan")
        if isinstance(self.mass, bool) or not (np.isfinite(mass) and mass > 0):
            raise ConfigError(f"mount mass must be a positive number [kg], got {self.mass!r}")
        size = _floats(self.size, 3, "size [m]")
        if min(size) <= 0:
            raise ConfigError(f"mount size must be 3 positive lengths [m], got {self.size!r}")
        inertia = None if self.inertia is None else _floats(self.inertia, 3, "inertia [kg m^2]")
        if inertia is not None and min(inertia) <= 0:
            raise ConfigError(f"mount inertia must be 3 positive moments, got {self.inertia!r}")
        pose = None
        if self.pose is not None:
            n = len(self.pose) if isinstance(self.pose, Sequence) else -1
            pose = _floats(self.pose, 3 if n == 3 else 6, "pose (x, y, z[, roll, pitch, yaw])")
            pose = pose + (0.0, 0.0, 0.0) if len(pose) == 3 else pose
        object.__setattr__(self, "mass", mass)
        object.__setattr__(self, "size", size)
        object.__setattr__(self, "inertia", inertia)
        object.__setattr__(self, "pose", pose)

    @property
    def principal_inertia(self) -> tuple[float, float, float]:
        """(I_xx, I_yy, I_zz) [kg m^2] about the box centre (given, or the solid box's)."""
        if self.inertia is not None:
            return self.inertia
        lx, ly, lz = self.size
        m = self.mass / 12.0
        return (m * (ly * ly + lz * lz), m * (lx * lx + lz * lz), m * (lx * lx + ly * ly))

    @property
    def arm_pose(self) -> tuple[float, float, float, float, float, float]:
        """Arm root (x, y, z, roll, pitch, yaw) [m, rad] in the base frame."""
        if self.pose is not None:
            return self.pose  # type: ignore[return-value]
        return (0.0, 0.0, self.size[2], 0.0, 0.0, 0.0)

    def describe(self) -> dict:
        """Plain data for result files (inverse: :meth:`from_description`)."""
        out = asdict(self)
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in out.items()}

    @classmethod
    def from_description(cls, desc: Mapping | None) -> Mount | None:
        """Inverse of :meth:`describe` (``None`` stays ``None``)."""
        if desc is None:
            return None
        unknown = sorted(set(desc) - {"mass", "size", "inertia", "pose"})
        if unknown:
            raise ConfigError(f"mount: unknown key(s) {unknown}; valid: inertia, mass, pose, size")
        return cls(**dict(desc))


def cache_dir() -> Path:
    """Folder for generated URDFs.

    ``$SMC_MM_CACHE``, else ``$XDG_CACHE_HOME/smc_mm``, else ``~/.cache/smc_mm``.
    """
    env = os.environ.get("SMC_MM_CACHE")
    if env:
        return Path(env).expanduser()
    xdg = os.environ.get("XDG_CACHE_HOME")
    return (Path(xdg).expanduser() if xdg else Path.home() / ".cache") / "smc_mm"


def _fmt(values) -> str:
    return " ".join(repr(float(v)) for v in values)


def _absolute_meshes(root: ET.Element, urdf_dir: Path) -> None:
    for mesh in root.iter("mesh"):
        name = mesh.get("filename", "")
        if name and "://" not in name and not Path(name).is_absolute():
            mesh.set("filename", str((urdf_dir / name).resolve()))


def _root_link(root: ET.Element, urdf_path: Path) -> str:
    links = [ln.get("name") for ln in root.findall("link")]
    children = {c.get("link") for j in root.findall("joint") for c in j.findall("child")}
    roots = [ln for ln in links if ln not in children]
    if len(roots) != 1:
        raise UrdfError(f"cannot mount {urdf_path}: it has {len(roots)} root links {roots}")
    if MOUNT_LINK in links:
        raise UrdfError(f"cannot mount {urdf_path}: it already has a link {MOUNT_LINK!r}")
    return roots[0]


def _base_elements(mount: Mount, arm_root: str) -> tuple[ET.Element, ET.Element, ET.Element]:
    lx, ly, lz = mount.size
    ixx, iyy, izz = mount.principal_inertia
    material = ET.fromstring(
        '<material name="smc_mm_mount"><color rgba="0.35 0.37 0.4 1"/></material>'
    )
    link = ET.fromstring(
        f'<link name="{MOUNT_LINK}">'
        f'<inertial><origin xyz="0 0 {lz / 2!r}" rpy="0 0 0"/><mass value="{mount.mass!r}"/>'
        f'<inertia ixx="{ixx!r}" ixy="0" ixz="0" iyy="{iyy!r}" iyz="0" izz="{izz!r}"/></inertial>'
        f'<visual><origin xyz="0 0 {lz / 2!r}" rpy="0 0 0"/>'
        f'<geometry><box size="{_fmt(mount.size)}"/></geometry>'
        f'<material name="smc_mm_mount"/></visual>'
        f'<collision><origin xyz="0 0 {lz / 2!r}" rpy="0 0 0"/>'
        f'<geometry><box size="{lx!r} {ly!r} {lz!r}"/></geometry></collision>'
        "</link>"
    )
    x, y, z, r, p, yaw = mount.arm_pose
    joint = ET.fromstring(
        f'<joint name="{MOUNT_JOINT}" type="fixed"><parent link="{MOUNT_LINK}"/>'
        f'<child link="{arm_root}"/><origin xyz="{_fmt((x, y, z))}" rpy="{_fmt((r, p, yaw))}"/>'
        "</joint>"
    )
    return material, link, joint


def mounted_urdf(arm_urdf: str | Path, mount: Mount, folder: str | Path | None = None) -> Path:
    """Write (once) the URDF of ``arm_urdf`` mounted on ``mount``; return its path.

    Args:
        arm_urdf: A fixed-base arm URDF (one root link).
        mount: The base body and the mount pose.
        folder: Where to write (default :func:`cache_dir` / ``mounted``).

    Raises:
        UrdfError: the arm URDF is missing, not XML, or has no single root link.
    """
    arm_urdf = Path(arm_urdf)
    if not arm_urdf.is_file():
        raise UrdfError(f"URDF file not found: {arm_urdf}")
    try:
        root = ET.parse(str(arm_urdf)).getroot()
    except ET.ParseError as exc:
        raise UrdfError(f"cannot parse URDF {arm_urdf}: {exc}") from None
    arm_root = _root_link(root, arm_urdf)
    _absolute_meshes(root, arm_urdf.parent)
    material, link, joint = _base_elements(mount, arm_root)
    root.set("name", f"{root.get('name', arm_urdf.stem)}_on_base")
    for i, el in enumerate((material, link, joint)):
        root.insert(i, el)
    text = ET.tostring(root, encoding="unicode")
    digest = hashlib.sha256(text.encode()).hexdigest()[:16]
    out_dir = Path(folder) if folder is not None else cache_dir() / "mounted"
    path = out_dir / f"{arm_urdf.stem}_on_base_{digest}.urdf"
    if path.is_file():
        return path
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=out_dir, prefix=".tmp-", suffix=".urdf")
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write('<?xml version="1.0"?>\n' + text + "\n")
        os.replace(tmp, path)  # atomic: a concurrent writer produces the same bytes
    except OSError as exc:
        raise UrdfError(f"cannot write the mounted URDF into {out_dir}: {exc}") from None
    return path
