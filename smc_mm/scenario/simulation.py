"""Scenario sections ``[simulation]`` and ``[metrics]``."""

from __future__ import annotations

from ..errors import ConfigError
from ..simulator import SimulationConfig
from .table import Table, checked

__all__ = ["read_metrics", "read_simulation"]


def read_simulation(st: Table) -> SimulationConfig:
    """Timing and integrator."""
    simulation = checked(
        st.source,
        "simulation",
        lambda: SimulationConfig(
            duration=st.get("duration", float, 10.0),
            control_rate=st.get("control_rate", float, 1000.0),
            integrator=st.get("integrator", str, "semi_implicit_euler"),
            substeps=st.get("substeps", int, 1),
        ),
    )
    st.finish()
    # A lower bound (the smallest robot, nq = nv = 1) refuses an impossible duration before
    # the URDF is read; the runner checks again with the robot's sizes before any sampling.
    simulation.check_memory(1, 1, what=f"{st.source}: simulation.")
    return simulation


def read_metrics(mt: Table, simulation: SimulationConfig) -> float:
    """The transient window [s] excluded from the error metrics."""
    source = mt.source
    transient = mt.get("transient", float, 1.0)
    if not transient >= 0:
        raise ConfigError(f"{source}: metrics.transient must be >= 0 s, got {transient!r}")
    # The metrics need two samples t_k >= transient (as in compute_metrics): check before any run.
    last_but_one = (simulation.n_steps - 1) * simulation.dt
    if last_but_one < transient - 1e-12:
        raise ConfigError(
            f"{source}: metrics.transient = {transient:g} s leaves fewer than 2 samples of the "
            f"{simulation.duration:g} s run; use a transient <= {last_but_one:g} s or a longer "
            "simulation.duration"
        )
    mt.finish()
    return transient
