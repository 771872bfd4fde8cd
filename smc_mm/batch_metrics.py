r"""Metrics of a lockstep batch computed on the engine's histories, no result assembled.

A sweep keeps the time series of a few cases only; for the others :func:`batch_metrics`
reads the batch's (n, N, ...) histories (:class:`~smc_mm.batch.BatchRun`) a block of samples
at a time, derives what :func:`~smc_mm.engine.outcome.assemble` would store for the block
(tracked coordinates, wrapped errors, end-effector positions, envelope, applied torque,
orientation error) for all good lanes at once, and streams it into
:class:`~smc_mm.lane_metrics.LaneMetrics`: the one implementation that
:func:`~smc_mm.metrics.compute_metrics` also runs.  Every derived signal is elementwise per
sample and lane, and every sum runs sample after sample, so a lane's metrics equal
``compute_metrics`` of its :func:`~smc_mm.simulate_batch` result bit for bit
(``tests/test_batch_metrics.py``).

Memory: the temporaries of one block, about ``BLOCK_FLOATS`` floats each, never the whole
run's (n, N, nv) signals.
"""

from __future__ import annotations

import numpy as np

from .engine.outcome import describe_plant
from .lane_metrics import LaneMetrics, limits_of, stalls_of
from .metrics import orientation_angles
from .robot.coordinates import wrap_angle

__all__ = ["BLOCK_FLOATS", "batch_metrics"]

#: Floats per (samples x lanes x coordinates) block of derived signals (2 MB).
BLOCK_FLOATS = 1 << 18


def batch_metrics(br, reference, transient: float, orientation=None) -> dict[int, tuple]:
    """Metrics of every lane of ``br`` that did not fail.

    Args:
        br: The :class:`~smc_mm.batch.BatchRun`.
        reference: The joint reference it tracked.
        transient: Start of the evaluation window [s] (at least 2 samples left, checked by
            the scenario).
        orientation: The held ``[ik] orientation`` (``"initial"`` or [roll, pitch, yaw]), or
            ``None``.

    Returns:
        Case index -> (fields of :class:`~smc_mm.metrics.TrackingMetrics` from
        :meth:`LaneMetrics.finish`, joint names, coordinate names).
    """
    res, t = br.run, br.t
    n = len(t)
    ok = [i for i in range(len(br.cases)) if i not in br.failed]
    by_plant: dict = {}
    for i in ok:
        by_plant.setdefault(br.cases[i].plant, []).append(i)
    out: dict[int, tuple] = {}
    z_ref = np.asarray(reference.z)
    ee_ref = np.asarray(reference.ee.p)
    act = br.actuators
    for key, idx in by_plant.items():
        plant = br.plants[key]
        cm = plant.coords
        arm = plant.actuated_v_index if plant.rolling is not None else plant.arm_v_index
        arm = np.asarray(arm, dtype=int)
        coords = list(plant.coordinate_names)
        joints = [coords[i] for i in arm]
        described = describe_plant(plant, act)
        acc = LaneMetrics(
            t,
            transient,
            arm,
            stalls_of(described["actuators"], joints),
            limits_of(described["joint_limits"], joints),
            oriented=orientation is not None,
        )
        ang = np.asarray(cm.angular, dtype=bool)
        wrap = ang.size == plant.nv and ang.any()
        lanes = slice(None) if len(idx) == len(br.cases) else np.asarray(idx)
        L = len(idx)
        step = max(1, BLOCK_FLOATS // (L * plant.nv))
        for k0 in range(0, n, step):
            k1 = min(n, k0 + step)
            Q, V, TAU = (x[k0:k1][:, lanes] for x in (res.Q, res.V, res.TAU))
            b = k1 - k0
            z = cm.coordinates(Q)
            err = z - z_ref[k0:k1, None]
            if wrap:
                err[..., ang] = wrap_angle(err[..., ang])
            flat = np.ascontiguousarray(Q).reshape(b * L, -1)
            pos = plant.frame_positions(flat).reshape(b, L, 3)
            ee = np.linalg.norm(pos - ee_ref[k0:k1, None], axis=-1)
            angle = None
            if orientation is not None:
                angle = orientation_angles(plant, orientation, flat, z_ref).reshape(b, L)
            limit = act.envelope(V)
            applied = act.clip(TAU, limit)  # act.apply(TAU, V), its envelope computed once
            acc.add(err, ee, applied, TAU, limit, V, z, angle)
        for i, fields in zip(idx, acc.finish()):
            out[i] = (fields, joints, coords)
    return out
