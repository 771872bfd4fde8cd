"""The paper's four gain cases on the packaged scenario, and its claims as checks.

Claims (robot_spec.md, "The paper's claims"), made testable on the metrics:

1. every case tracks: end-effector RMS error < 1 mm for t >= the transient window;
2. the chattering index of joint 1 rises strictly through (50, 10), (20, 50), (50, 100),
   (100, 100), and (100, 100)'s is at least 10 times (50, 10)'s;
3. (50, 10) keeps a saturation margin of at least 0.2 on both joints;
4. each other case comes within 0.1 of a limit (margin < 0.1) on some joint.

Qualification, measured on the default scenario: the chattering of claim 2 happens during
the start-up correction of the 0.1 rad initial offset; once on the surface (t >= 1 s) all
four cases are equally smooth (``chattering_index_steady``).  See the README.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

from .resources import packaged_scenario

__all__ = ["PAPER_CASES", "ClaimCheck", "check_claims", "paper_scenario_path"]

PAPER_CASES = ((50.0, 10.0), (20.0, 50.0), (50.0, 100.0), (100.0, 100.0))
"""(lambda, k) of the paper's figure captions, in the paper's order."""


class ClaimCheck(NamedTuple):
    """One claim, whether it holds on the measured metrics, and the numbers behind it."""

    claim: str
    holds: bool
    detail: str


def paper_scenario_path():
    """The packaged paper scenario (``smc_mm/scenarios/paper.toml``)."""
    return packaged_scenario("paper.toml")


def check_claims(records: Sequence[dict]) -> list[ClaimCheck]:
    """Evaluate the paper's claims on the four case records, in PAPER_CASES order."""
    by_gain = {(float(r["lambda"]), float(r["k"])): r for r in records}
    missing = [c for c in PAPER_CASES if c not in by_gain]
    if missing:
        return [ClaimCheck("all four paper cases present", False, f"missing {missing}")]
    rs = [by_gain[c] for c in PAPER_CASES]
    rms = [r["ee_rms_error_m"] for r in rs]
    chat = [r["chattering_index"][0] for r in rs]
    m0 = rs[0]["saturation_margin"]
    others = [min(r["saturation_margin"]) for r in rs[1:]]
    return [
        ClaimCheck(
            "1. every case tracks (ee RMS < 1 mm after the transient)",
            all(x < 1e-3 for x in rms),
            "ee RMS [mm]: " + ", ".join(f"{1e3 * x:.4f}" for x in rms),
        ),
        ClaimCheck(
            "2. joint-1 chattering rises strictly, (100,100) >= 10 x (50,10)",
            all(a < b for a, b in zip(chat, chat[1:])) and chat[3] >= 10 * chat[0],
            "chattering index j1: "
            + ", ".join(f"{x:.3g}" for x in chat)
            + f" (ratio {chat[3] / chat[0]:.0f})",
        ),
        ClaimCheck(
            "3. (50,10) keeps a saturation margin >= 0.2 on both joints",
            all(x >= 0.2 for x in m0),
            "margins: " + ", ".join(f"{x:.3f}" for x in m0),
        ),
        ClaimCheck(
            "4. the other cases come within 0.1 of a limit",
            all(x < 0.1 for x in others),
            "smallest margin: " + ", ".join(f"{x:.3f}" for x in others),
        ),
    ]
