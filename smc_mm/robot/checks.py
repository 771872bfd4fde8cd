r"""Checks of a robot description before and after Pinocchio builds its model.

Pinocchio and urdfdom accept physics that cannot be simulated: a negative mass or an inertia
that is not positive semi-definite changes the results silently, a massless leaf link makes
the mass matrix singular ("simulation diverged"), a NaN mass is read as 0 after a message on
stderr, a zero joint axis yields NaN kinematics, and a closed kinematic loop ends in "Model
does not have any body named ...".  These checks name the link or joint and the value.

Two passes:

1. :func:`check_urdf_file` on the URDF text (before Pinocchio): the file is a file, no link
   has two parents and no chain of joints closes on itself, every ``<mass>`` is a finite
   number >= 0, every ``<inertia>`` is finite and physical (below), every moving joint's
   ``<axis>`` is finite and non-zero.
2. :func:`check_model_physics` on the built model (after Pinocchio has lumped the links that
   hang on fixed joints into the moving body they ride on, ``model.inertias``): each moving
   body's lumped inertia is physical, and the joint-space mass matrix
   :math:`M(q)` (CRBA) is positive definite at the neutral configuration.  A massless link
   used as a frame (a tool flange, ``base_footprint``, the end-effector link) is fine: only a
   joint that moves no mass and no inertia at all (a massless leaf link on a moving joint) is
   refused, naming its link.

A rotational inertia about the centre of mass is physical when its principal moments
:math:`I_1, I_2, I_3` (eigenvalues of the symmetric 3 x 3 matrix) are >= 0 and satisfy the
triangle inequalities :math:`I_1 + I_2 \ge I_3` (and permutations), within a relative
tolerance of :data:`INERTIA_RTOL`.
"""

from __future__ import annotations

import inspect
import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from .._validate import check_instance, check_path, check_str, describe_value
from ..errors import ArgumentTypeError, ConfigError, SmcMmError, UrdfError

__all__ = [
    "INERTIA_RTOL",
    "check_model_physics",
    "check_robot_arguments",
    "check_urdf_file",
    "guard_arguments",
    "inertia_problem",
]

INERTIA_RTOL = 1e-6
"""Relative tolerance of the inertia checks (rounding in URDFs printed with 6-8 digits)."""

_MOVING = ("revolute", "continuous", "prismatic")
_INERTIA_KEYS = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")


def check_robot_arguments(urdf, base, ee_frame, variant) -> None:
    """Types of the first arguments of :class:`~smc_mm.robot.RobotModel`.

    Raises:
        ArgumentTypeError: names the argument, what it got and what is valid.
    """
    from ..bases import Base
    from .variant import ModelVariant

    if urdf is not None:
        check_path("urdf", urdf)
    if not isinstance(base, (str, Base)):
        raise ArgumentTypeError(
            f"base must be a base kind (a string such as 'planar' or 'fixed') or a Base, "
            f"got {base!r} ({type(base).__name__})"
        )
    check_str("ee_frame", ee_frame)
    if variant is not None:
        check_instance("variant", variant, ModelVariant, "a ModelVariant or None")


def check_urdf_file(path: Path) -> None:
    """Refuse a URDF path that is not a file, a loop, or unphysical numbers (module docs).

    Text that is not well-formed XML passes: Pinocchio's parser reports it.

    Raises:
        UrdfError: names the file and the link or joint with its value.
    """
    if path.is_dir():
        raise UrdfError(f"URDF {path} is a directory; give a URDF file")
    if not path.is_file():
        raise UrdfError(f"URDF file not found: {path}")
    try:
        root = ET.parse(path).getroot()
    except (ET.ParseError, OSError, UnicodeDecodeError, ValueError):
        return
    _check_tree(root, path)
    for link in root.findall("link"):
        _check_link(link, path)
    for joint in root.findall("joint"):
        _check_axis(joint, path)


def _check_tree(root, path: Path) -> None:
    parents: dict[str, tuple[str, str]] = {}  # child link -> (joint, parent link)
    for joint in root.findall("joint"):
        jname = joint.get("name", "?")
        p, c = joint.find("parent"), joint.find("child")
        if p is None or c is None:
            continue  # urdfdom reports it
        parent, child = p.get("link", ""), c.get("link", "")
        if child in parents:
            other, other_parent = parents[child]
            raise UrdfError(
                f"URDF {path} has a closed kinematic loop: link {child!r} has two parents, "
                f"{other_parent!r} (joint {other!r}) and {parent!r} (joint {jname!r}); a URDF "
                "must be a tree (each link one parent joint)"
            )
        parents[child] = (jname, parent)
    for start in parents:
        seen = [start]
        link = start
        while link in parents:
            link = parents[link][1]
            if link in seen:
                cycle = " -> ".join(seen[seen.index(link) :] + [link])
                raise UrdfError(
                    f"URDF {path} has a closed kinematic loop: the joints lead from link "
                    f"{link!r} back to itself ({cycle}); a URDF must be a tree"
                )
            seen.append(link)


def _number(text, what: str, path: Path) -> float:
    try:
        x = float(text)
    except (TypeError, ValueError):
        raise UrdfError(f"URDF {path}: {what} must be a number, got {text!r}") from None
    if not math.isfinite(x):
        raise UrdfError(f"URDF {path}: {what} must be finite, got {text!r}")
    return x


def inertia_problem(matrix: np.ndarray, scale: float | None = None) -> str | None:
    """Why a 3 x 3 rotational inertia [kg m^2] is not physical, or None when it is.

    Args:
        matrix: The inertia about the centre of mass.
        scale: Size for the relative tolerance (default: the largest principal moment).
    """
    inertia = np.asarray(matrix, dtype=float)
    if not np.all(np.isfinite(inertia)):
        return "it is not finite"
    atol = INERTIA_RTOL * max(1e-12, float(np.abs(inertia).max()))
    if not np.allclose(inertia, inertia.T, rtol=0, atol=atol):
        return "it is not symmetric"
    p = np.linalg.eigvalsh(0.5 * (inertia + inertia.T))
    tol = INERTIA_RTOL * (scale if scale is not None else max(float(np.abs(p).max()), 0.0))
    tol = max(tol, 1e-15)
    moments = ", ".join(f"{x:.6g}" for x in p)
    if p[0] < -tol:
        return f"its principal moments ({moments}) are not all >= 0 (not positive semi-definite)"
    if p[0] + p[1] < p[2] - tol:
        return (
            f"its principal moments ({moments}) break the triangle inequality "
            f"{p[0]:.6g} + {p[1]:.6g} >= {p[2]:.6g}"
        )
    return None


def _check_link(link, path: Path) -> None:
    name = link.get("name", "?")
    inertial = link.find("inertial")
    if inertial is None:
        return
    mass_el = inertial.find("mass")
    if mass_el is not None:
        mass = _number(mass_el.get("value"), f"link {name!r} <mass value>", path)
        if mass < 0:
            raise UrdfError(f"URDF {path}: link {name!r} has a negative mass {mass:g} kg")
    inertia_el = inertial.find("inertia")
    if inertia_el is None:
        return
    v = {
        k: _number(inertia_el.get(k, "0"), f"link {name!r} <inertia {k}>", path)
        for k in _INERTIA_KEYS
    }
    tol = max(INERTIA_RTOL * max(abs(x) for x in v.values()), 1e-12)  # rounding (-5e-20)
    for k in ("ixx", "iyy", "izz"):
        if v[k] < -tol:
            raise UrdfError(
                f"URDF {path}: link {name!r} has a negative moment of inertia {k}={v[k]:g} kg m^2"
            )


def _check_axis(joint, path: Path) -> None:
    if joint.get("type") not in _MOVING:
        return
    axis = joint.find("axis")
    if axis is None:
        return  # the URDF default (1, 0, 0)
    name = joint.get("name", "?")
    text = axis.get("xyz", "1 0 0")
    parts = text.split()
    try:
        xyz = [float(x) for x in parts]
    except ValueError:
        xyz = []
    if len(xyz) != 3 or not all(math.isfinite(x) for x in xyz):
        raise UrdfError(
            f"URDF {path}: joint {name!r} has axis xyz={text!r}; it must be 3 finite numbers"
        )
    if math.hypot(*xyz) < 1e-12:
        raise UrdfError(
            f"URDF {path}: joint {name!r} has a zero axis xyz={text!r}; give the direction it "
            "turns or slides about, e.g. '0 0 1'"
        )


def _body_link(model, jid: int) -> str:
    """The URDF link a joint moves (its first body frame), else the joint's name."""
    import pinocchio as pin

    for f in model.frames:
        if f.parentJoint == jid and f.type == pin.FrameType.BODY:
            return f.name
    return model.names[jid]


def check_model_physics(model, source) -> None:
    """Refuse a built model whose lumped bodies are unphysical or whose M(q) is singular.

    Args:
        model: The Pinocchio model as built from the URDF (before any reduction).
        source: The URDF path, for messages.

    Raises:
        UrdfError: names the link (and the joint that moves it) and the value.
    """
    import pinocchio as pin

    for jid in range(1, model.njoints):
        Y = model.inertias[jid]
        link = _body_link(model, jid)
        if not (math.isfinite(Y.mass) and Y.mass >= 0):
            raise UrdfError(
                f"URDF {source}: link {link!r} (moved by joint {model.names[jid]!r}) has mass "
                f"{Y.mass:g} kg after lumping its fixed children; it must be >= 0"
            )
        why = inertia_problem(Y.inertia)
        if why is not None:
            raise UrdfError(
                f"URDF {source}: link {link!r} (moved by joint {model.names[jid]!r}) has an "
                f"unphysical inertia after lumping its fixed children: {why}"
            )
    if model.nv == 0:
        return
    data = model.createData()
    q = pin.neutral(model)
    M = pin.crba(model, data, q)
    M = np.triu(M) + np.triu(M, 1).T
    scale = max(1.0, float(np.abs(np.diag(M)).max()))
    tol = 1e-12 * scale
    diag = np.diag(M)
    for jid in range(1, model.njoints):
        j = model.joints[jid]
        if j.nv == 0 or j.idx_v < 0:
            continue
        block = diag[j.idx_v : j.idx_v + j.nv]
        if np.any(block <= tol):
            link = _body_link(model, jid)
            raise UrdfError(
                f"URDF {source}: joint {model.names[jid]!r} moves link {link!r}, which has no "
                "mass and no inertia about the joint (nor does anything it carries), so the mass "
                f"matrix is singular; give link {link!r} an <inertial> with a <mass> > 0 and an "
                "<inertia>"
            )
    # A singular M at one configuration may be a kinematic alignment (two axes collinear at
    # q = 0, as in iCub's neck); singular at a second, seeded random configuration as well, it
    # is the model's physics.
    eig, vec = np.linalg.eigh(M)
    if np.all(np.isfinite(eig)) and eig[0] > tol:
        return
    dq = np.random.default_rng(0).uniform(-1.0, 1.0, model.nv)
    M2 = pin.crba(model, data, pin.integrate(model, q, dq))
    eig2 = np.linalg.eigvalsh(np.triu(M2) + np.triu(M2, 1).T)
    if np.all(np.isfinite(eig2)) and eig2[0] > tol:
        return
    i = int(np.argmax(np.abs(vec[:, 0])))
    jid = next(
        k
        for k in range(1, model.njoints)
        if model.joints[k].idx_v <= i < model.joints[k].idx_v + model.joints[k].nv
    )
    raise UrdfError(
        f"URDF {source}: the mass matrix is singular (smallest eigenvalue {eig[0]:.3g}), "
        f"mostly along joint {model.names[jid]!r} (link {_body_link(model, jid)!r}); check the "
        "masses and inertias of the links it moves"
    )


# -- arguments of RobotModel's methods ---------------------------------------------------
# Method -> its array arguments and their sizes ("nq", "nv"; "N,nq" for a batch).  Pinocchio
# checks sizes and types itself but raises Boost ArgumentError with a C++ signature or a
# ValueError with a source file name; the guard turns those into our errors, and only on
# failure, so the checks cost nothing on the hot path.
_METHOD_ARGS = {
    "integrate": (("q", "nq"), ("dv", "nv")),
    "difference": (("q0", "nq"), ("q1", "nq")),
    "mass_matrix": (("q", "nq"),),
    "nonlinear_effects": (("q", "nq"), ("v", "nv")),
    "inverse_dynamics": (("q", "nq"), ("v", "nv"), ("a", "nv")),
    "forward_dynamics": (("q", "nq"), ("v", "nv"), ("tau", "nv")),
    "frame_position": (("q", "nq"),),
    "frame_positions": (("qs", "N,nq"),),
    "frame_rotations": (("qs", "N,nq"),),
    "frame_velocity": (("q", "nq"), ("v", "nv")),
    "frame_acceleration": (("q", "nq"), ("v", "nv"), ("a", "nv")),
    "frame_jacobian": (("q", "nq"),),
    "frame_jacobian_dot": (("q", "nq"), ("v", "nv")),
}
_NAME_ARGS = {"frame_id": "name", "joint_q_index": "name", "joint_v_index": "name"}


def _diagnose(robot, method: str, bound) -> dict:
    """Raise our error for the first bad argument of a call; else return them as float arrays."""
    from .._validate import check_vector

    fixed = {}
    for arg, size in _METHOD_ARGS.get(method, ()):
        value = bound.arguments.get(arg)
        label = f"RobotModel.{method}: {arg}"
        if size == "N,nq":
            try:
                arr = np.asarray(value, dtype=float)
            except (TypeError, ValueError):
                arr = None
            if arr is None or arr.ndim != 2 or arr.shape[1] != robot.nq:
                shape = arr.shape if arr is not None else describe_value(value)
                raise ConfigError(
                    f"{label} must be an array of shape (N, nq = {robot.nq}), got {shape}"
                )
            fixed[arg] = arr
            continue
        fixed[arg] = check_vector(label, value, getattr(robot, size), finite=False, what=size)
    if method in _NAME_ARGS:
        check_str(f"RobotModel.{method}: {_NAME_ARGS[method]}", bound.arguments.get("name"))
    elif bound.arguments.get("frame") is not None:
        check_str(f"RobotModel.{method}: frame", bound.arguments["frame"])
    return fixed


def guard_arguments(cls):
    """Class decorator: bad arguments to the methods above raise our errors, not Boost's.

    A call that Pinocchio refuses is diagnosed: a wrong type or shape raises
    :class:`~smc_mm.errors.ArgumentTypeError` or :class:`~smc_mm.errors.ConfigError` naming
    the argument; valid values Pinocchio cannot take as they are (a list of floats) are
    converted to float arrays and the call is made again.
    """
    import functools

    for method in (*_METHOD_ARGS, *_NAME_ARGS):
        fn = getattr(cls, method, None)
        if fn is None:
            continue
        sig = inspect.signature(fn)

        def make(fn=fn, method=method, sig=sig):
            batch = method in ("frame_positions", "frame_rotations")

            @functools.wraps(fn)
            def guarded(self, *args, **kwargs):
                if batch:  # a wrong shape here gives wrong numbers, not an error: check first
                    bound = sig.bind(self, *args, **kwargs)
                    bound.arguments.update(_diagnose(self, method, bound))
                    return fn(*bound.args, **bound.kwargs)
                try:
                    return fn(self, *args, **kwargs)
                except SmcMmError:
                    raise
                except (TypeError, ValueError, RuntimeError, IndexError) as exc:
                    try:
                        bound = sig.bind(self, *args, **kwargs)
                    except TypeError:
                        raise exc from None
                    bound.arguments.update(_diagnose(self, method, bound))
                    try:
                        return fn(*bound.args, **bound.kwargs)
                    except SmcMmError:
                        raise
                    except (TypeError, ValueError, RuntimeError, IndexError) as again:
                        text = str(again).strip().splitlines()
                        raise ConfigError(
                            f"RobotModel.{method} failed on its arguments: "
                            f"{text[0] if text else type(again).__name__}"
                        ) from None

            return guarded

        setattr(cls, method, make())
    return cls
