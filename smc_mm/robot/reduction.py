r"""Choose the controlled joints and lock every other one (Pinocchio's reduced model).

A robot from a URDF has many joints a task does not use (TIAGo: 48 velocity coordinates, 36 of
them in the hand, head and wheels).  :func:`reduce_model` keeps the *controlled* joints and
locks the others at a reference configuration :math:`q^\star`; ``pin.buildReducedModel`` then
welds each locked joint at its value, merging the bodies it carries into their parent:

.. math:: M_r(q_c) = M(q^\star \oplus q_c)_{cc}, \qquad
          h_r(q_c, v_c) = h(q^\star \oplus q_c,\; v_c \oplus 0)_c,

the full model's inertia and bias forces restricted to the controlled coordinates, with the locked
velocities zero.  Locked joints cost nothing per step.

Which joints are controlled:
    ``joints`` (a list of names) or ``chain = (from_link, to_frame)`` (the movable joints on the
    path from the first frame down to the second); by default every movable joint except mimic
    joints and the joints they follow.  The base's root joint always stays.

Where the others are locked:
    ``posture``: ``"zero"`` (the URDF zero clipped into the position limits, the default),
    ``"srdf:<state>"`` (a ``group_state`` of the SRDF, read by ``pin.loadReferenceConfigurations``)
    or a mapping joint name -> value [rad or m]; then ``locked`` (a mapping) overrides single
    joints.  The posture's values of the *controlled* joints are kept as the robot's reference
    posture (an initial guess or a secondary objective for inverse kinematics).

Mimic joints (``<mimic joint= multiplier= offset=>``):
    locked, at ``multiplier * leader + offset``.  Pinocchio 4.1 builds mimic joints
    (``mimic=True``) but its ABA, which the plant integrates, refuses them, so smc_mm locks the
    followers; a controlled joint that drives a mimic joint is refused (lock it too).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pinocchio as pin

from .._validate import shorten
from ..errors import ConfigError, FrameError, UrdfError

__all__ = ["Reduction", "UrdfJoint", "read_urdf_joints", "reduce_model", "shorten"]

_TOL = 1e-9


@dataclass(frozen=True)
class UrdfJoint:
    """A joint as the URDF declares it.

    Attributes:
        name: Joint name.
        type: URDF type (``revolute``, ``continuous``, ``prismatic``, ``fixed``, ...).
        mimic: ``(leader, multiplier, offset)`` for a mimic joint, else ``None``.
    """

    name: str
    type: str
    mimic: tuple[str, float, float] | None = None


def read_urdf_joints(urdf_path: str | Path) -> dict[str, UrdfJoint]:
    """Every ``<joint>`` of a URDF by name (type and mimic rule).

    Raises:
        UrdfError: the file is not XML.
    """
    try:
        root = ET.parse(str(urdf_path)).getroot()
    except (ET.ParseError, OSError) as exc:
        raise UrdfError(f"cannot parse URDF {urdf_path}: {exc}") from None
    out = {}
    for j in root.iter("joint"):
        name = j.get("name")
        if name is None or j.get("type") is None:
            continue  # <joint> elements inside <transmission> have no type
        m = j.find("mimic")
        mimic = None
        if m is not None and m.get("joint"):
            mimic = (m.get("joint"), float(m.get("multiplier", 1.0)), float(m.get("offset", 0.0)))
        out[name] = UrdfJoint(name, j.get("type"), mimic)
    return out


@dataclass(frozen=True)
class Reduction:
    """The outcome of :func:`reduce_model`.

    Attributes:
        model: The reduced Pinocchio model (base root joint plus controlled joints).
        controlled: Controlled joint names, in the reduced model's order.
        locked: Every locked joint -> its value [rad or m] (mimic followers included).
        q_full: Full-model configuration at which the joints are locked (base neutral,
            controlled joints at the posture).
        posture: Reduced-model configuration of the posture (base neutral).
        mimic: Mimic follower -> leader.
    """

    model: pin.Model
    controlled: tuple[str, ...]
    locked: dict[str, float] = field(hash=False)
    q_full: np.ndarray = field(hash=False)
    posture: np.ndarray = field(hash=False)
    mimic: dict[str, str] = field(hash=False, default_factory=dict)


def _movable(model: pin.Model) -> list[str]:
    return [n for n in model.names[1:] if n != "root_joint"]


def _unknown_joint(name: str, model: pin.Model, urdf_joints: Mapping[str, UrdfJoint], what: str):
    if name in urdf_joints and urdf_joints[name].type == "fixed":
        return ConfigError(
            f"{what}: joint {name!r} is fixed in the URDF; movable joints: "
            f"{shorten(_movable(model))}"
        )
    known = shorten(_movable(model))
    return ConfigError(f"{what}: unknown joint {name!r}; movable joints: {known}")


def _frame_joint(model: pin.Model, name: str, what: str) -> int:
    if not model.existFrame(name):
        frames = [f.name for f in model.frames if f.name != "universe"]
        raise FrameError(f"{what}: unknown frame {name!r}; frames: {shorten(frames)}")
    return model.frames[model.getFrameId(name)].parentJoint


def _chain_joints(model: pin.Model, chain) -> list[str]:
    ok = isinstance(chain, Sequence) and not isinstance(chain, str) and len(chain) == 2
    if not (ok and all(isinstance(c, str) for c in chain)):
        raise ConfigError(f"chain must be (from_link, to_frame), got {chain!r}")
    start, end = chain
    j0 = _frame_joint(model, start, "chain")
    j1 = _frame_joint(model, end, "chain")
    support = list(model.supports[j1])
    if j0 not in support:
        raise ConfigError(
            f"chain: {start!r} and {end!r} are not connected as a chain ({start!r} is not "
            f"between the root and {end!r}); swap them or pick a link above {end!r}"
        )
    path = support[support.index(j0) + 1 :]
    names = [model.names[j] for j in path if model.names[j] != "root_joint"]
    if not names:
        raise ConfigError(f"chain: no movable joint between {start!r} and {end!r}")
    return names


def _joint_value(model: pin.Model, q: np.ndarray, jid: int) -> float:
    j = model.joints[jid]
    if j.nq == 2 and j.nv == 1:
        return float(np.arctan2(q[j.idx_q + 1], q[j.idx_q]))
    return float(q[j.idx_q])


def _set_joint_value(model: pin.Model, q: np.ndarray, jid: int, value: float, what: str) -> None:
    j = model.joints[jid]
    name = model.names[jid]
    value = float(value)
    if not np.isfinite(value):
        raise ConfigError(f"{what}: value {value!r} for joint {name!r} is not finite")
    if j.nq == 2 and j.nv == 1:  # continuous: an angle, no limits
        q[j.idx_q], q[j.idx_q + 1] = np.cos(value), np.sin(value)
        return
    lo, hi = model.lowerPositionLimit[j.idx_q], model.upperPositionLimit[j.idx_q]
    if not (lo - _TOL <= value <= hi + _TOL):
        raise ConfigError(
            f"{what}: value {value:g} for joint {name!r} is outside its limits [{lo:g}, {hi:g}]"
        )
    q[j.idx_q] = value


def _zero_clipped(model: pin.Model) -> np.ndarray:
    q = pin.neutral(model)
    for jid in range(1, model.njoints):
        j = model.joints[jid]
        if j.nq == 1 and j.nv == 1:
            lo, hi = model.lowerPositionLimit[j.idx_q], model.upperPositionLimit[j.idx_q]
            q[j.idx_q] = min(max(0.0, lo), hi)
    return q


def _srdf_states(srdf: Path) -> list[str]:
    try:
        root = ET.parse(str(srdf)).getroot()
    except (ET.ParseError, OSError) as exc:
        raise ConfigError(f"cannot read SRDF {srdf}: {exc}") from None
    return [s.get("name") for s in root.iter("group_state") if s.get("name")]


def _posture_configuration(model: pin.Model, posture, srdf: Path | None) -> np.ndarray:
    q = _zero_clipped(model)
    if posture is None or (isinstance(posture, str) and posture == "zero"):
        return q
    if isinstance(posture, str):
        if not posture.startswith("srdf:"):
            raise ConfigError(
                f"posture {posture!r} unknown; valid: 'zero', 'srdf:<state>' or a table of joints"
            )
        state = posture[len("srdf:") :]
        if srdf is None:
            raise ConfigError(f"posture {posture!r} needs an SRDF file (srdf=...)")
        srdf = Path(srdf)
        if not srdf.is_file():
            raise ConfigError(f"SRDF file not found: {srdf}")
        states = _srdf_states(srdf)
        if state not in states:
            raise ConfigError(
                f"posture: SRDF {srdf.name} has no state {state!r}; states: "
                f"{shorten(states) or '(none)'}"
            )
        work = model.copy()
        pin.loadReferenceConfigurations(work, str(srdf), False)
        ref = np.array(work.referenceConfigurations[state], dtype=float)
        for jid in range(1, model.njoints):
            if model.names[jid] != "root_joint":
                _set_joint_value(model, q, jid, _joint_value(model, ref, jid), f"posture {posture}")
        return q
    if not isinstance(posture, Mapping):
        raise ConfigError(f"posture must be 'zero', 'srdf:<state>' or a table, got {posture!r}")
    return q  # mapping values are applied by the caller (they need the URDF's joint table)


def reduce_model(
    model: pin.Model,
    urdf_joints: Mapping[str, UrdfJoint],
    *,
    joints: Sequence[str] | None = None,
    chain: Sequence[str] | None = None,
    locked: Mapping[str, float] | None = None,
    posture: str | Mapping[str, float] | None = None,
    srdf: str | Path | None = None,
    also: Sequence[str] = (),
) -> Reduction:
    """Keep the controlled joints of ``model`` and lock the others (see the module docs).

    Args:
        model: Full Pinocchio model (root joint named ``"root_joint"`` for a mobile base).
        urdf_joints: :func:`read_urdf_joints` of its URDF (fixed joints, mimic rules).
        joints: Controlled joint names, or ``None``.
        chain: ``(from_link, to_frame)``: control the movable joints between them.
        locked: Joint name -> locked value [rad or m], overriding the posture.
        posture: ``"zero"``, ``"srdf:<state>"`` or a mapping joint name -> value.
        srdf: SRDF file for ``"srdf:<state>"``.
        also: Joints controlled whatever the selection says (a diff-drive base's wheels).

    Raises:
        ConfigError: unknown, fixed, mimic or doubly-specified joint; value outside the limits;
            unconnected chain; unknown SRDF state.
        FrameError: a chain end is not a frame.
    """
    movable = _movable(model)
    mimic = {
        n: u.mimic for n, u in urdf_joints.items() if u.mimic is not None and n in set(movable)
    }
    leaders = {m[0] for m in mimic.values()}
    if joints is not None and chain is not None:
        raise ConfigError("give joints or chain, not both")
    if chain is not None:
        wanted = _chain_joints(model, chain)
        what = f"chain {tuple(chain)}"
    elif joints is not None:
        if isinstance(joints, str) or not all(isinstance(n, str) for n in joints):
            raise ConfigError(f"joints must be a list of joint names, got {joints!r}")
        wanted = list(joints)
        what = "joints"
        for n in wanted:
            if n not in movable:
                raise _unknown_joint(n, model, urdf_joints, "joints")
        dup = sorted({n for n in wanted if wanted.count(n) > 1})
        if dup:
            raise ConfigError(f"joints: {dup} listed more than once")
    else:
        locked_names = set(locked or {})
        skip = set(mimic) | leaders | locked_names
        wanted = [n for n in movable if n not in skip]
        what = None
    for n in also:  # an unknown name is left to the base, which reports it in its own terms
        if n in movable and n not in wanted:
            wanted.append(n)
    if what is not None:
        for n in wanted:
            if n in mimic:
                raise ConfigError(
                    f"{what}: joint {n!r} is a mimic of {mimic[n][0]!r}; smc_mm locks mimic joints"
                )
            if n in leaders:
                follower = next(f for f, m in mimic.items() if m[0] == n)
                raise ConfigError(
                    f"{what}: joint {n!r} drives mimic joint {follower!r}, which smc_mm locks "
                    "(Pinocchio's ABA has no mimic support); lock it too"
                )
    controlled = set(wanted)

    q = _posture_configuration(model, posture, None if srdf is None else Path(srdf))
    overrides: list[tuple[Mapping[str, float], str]] = []
    if isinstance(posture, Mapping):
        overrides.append((posture, "posture"))
    if locked is not None:
        if not isinstance(locked, Mapping):
            raise ConfigError(f"locked must be a table joint name -> value, got {locked!r}")
        overrides.append((locked, "locked"))
    for table, name in overrides:
        for jname, value in table.items():
            if jname not in movable:
                raise _unknown_joint(jname, model, urdf_joints, name)
            if jname in mimic:
                raise ConfigError(
                    f"{name}: joint {jname!r} is a mimic of {mimic[jname][0]!r}; it follows it"
                )
            if name == "locked" and jname in controlled:
                raise ConfigError(f"locked: joint {jname!r} is controlled; it cannot be locked")
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise ConfigError(
                    f"{name}: value for joint {jname!r} must be a number, got {value!r}"
                )
            _set_joint_value(model, q, model.getJointId(jname), value, name)
    for follower, (leader, mult, offset) in mimic.items():
        lval = _joint_value(model, q, model.getJointId(leader))
        _set_joint_value(
            model,
            q,
            model.getJointId(follower),
            mult * lval + offset,
            f"mimic joint (follows {leader!r})",
        )

    lock_ids = [model.getJointId(n) for n in movable if n not in controlled]
    reduced = pin.buildReducedModel(model, lock_ids, q) if lock_ids else model.copy()
    order = [n for n in reduced.names[1:] if n != "root_joint"]
    posture_q = pin.neutral(reduced)
    for jid in range(1, reduced.njoints):
        if reduced.names[jid] != "root_joint":
            value = _joint_value(model, q, model.getJointId(reduced.names[jid]))
            _set_joint_value(reduced, posture_q, jid, value, "posture")
    return Reduction(
        model=reduced,
        controlled=tuple(order),
        locked={model.names[j]: _joint_value(model, q, j) for j in lock_ids},
        q_full=q,
        posture=posture_q,
        mimic={f: m[0] for f, m in mimic.items()},
    )
