"""``smc-mm sweep FILE --case ID``: one case of a sweep, alone, with the outputs of ``run``.

The case is rebuilt from the spec and its index and simulated alone through the same
engine as the sweep, so its metrics equal its row of the sweep's table bit for bit.
"""

from __future__ import annotations

from pathlib import Path

from ..errors import ConfigError
from ..scenario import CaseSpec, ControllerSpec, Scenario
from .cases import batch_case, case_index
from .engine import SweepContext, run_full
from .run import check_sweep

__all__ = ["run_single_case"]


def run_single_case(
    scenario: Scenario,
    case: str,
    out: Path,
    *,
    reproducible: bool = False,
    figures: bool = True,
    replay: bool = True,
) -> dict:
    """Run case ``case`` (``"c17"`` or ``"17"``) of the sweep alone; write ``out`` as ``run`` does.

    Returns:
        The case's record in ``out/metrics.json``.

    Raises:
        ConfigError: not a case of this sweep; random draws without a seed; the case is invalid.
        SimulationDivergedError: the case diverged (as it did in the sweep).
    """
    from ..report import write_report

    spec = check_sweep(scenario, reproducible)
    index = case_index(case, spec.n_cases)
    if spec.draws and spec.seed is None:
        raise ConfigError(
            f"{scenario.source}: --case needs sweep.seed to rebuild a random draw; set it to "
            "the seed recorded in the sweep's summary.json"
        )
    ctx = SweepContext(scenario, spec.seed)
    ((sc, outcome),) = run_full(ctx, [index])
    if isinstance(outcome, Exception):
        raise outcome
    bc = outcome.metadata.get("case", {})
    b = batch_case(scenario, sc, ctx.coordinates)
    params = ", ".join(
        f"{k}={v:g}" if isinstance(v, float) else f"{k}={v}" for k, v in sc.params.items()
    )
    label = f"{sc.id} {params}"
    outcome.metadata["case"] = {**bc, "label": label}
    (rec,) = write_report(
        out,
        scenario,
        [(CaseSpec(label, ControllerSpec(b.law, b.gains)), outcome)],
        figures=figures,
        replay=replay,
        command="sweep --case",
    )
    return rec
