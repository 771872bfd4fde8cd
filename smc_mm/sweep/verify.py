"""What a chunk of a sweep must hold: the records its spec implies, nothing else.

A resume trusts a chunk file only when its content is what the sweep would have written:
``{"chunk": c, "records": [...]}`` with one record per case of the chunk, in case order, and
each record

- a JSON object with exactly the keys ``case``, ``case_id``, the swept parameters,
  ``status``, ``diverged_at_s``, ``message`` and, for ``status = "ok"``, every metric column
  (see :func:`~smc_mm.sweep.engine.metric_columns`);
- ``case`` the case index (an integer), ``case_id`` its id, each parameter the value the
  spec gives that case (:func:`~smc_mm.sweep.cases.sweep_cases`);
- ``status`` one of ``ok``, ``diverged``, ``invalid``; ``message`` a string, empty when
  ``ok``; ``diverged_at_s`` a number, NaN unless ``diverged``;
- every metric a finite number, except those :func:`~smc_mm.metrics.compute_metrics` gives as
  ``None`` when they do not apply (written as NaN): ``velocity_limit.<joint>`` and
  ``effort_limit.<joint>`` for a joint without that URDF limit, and ``orientation_*`` when no
  orientation is held (the other metrics of a run that did not diverge are finite).

(The marker's SHA-256 of each chunk catches any other change; see :mod:`.store`.)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .cases import SweepCase

__all__ = ["STATUSES", "RecordRules", "chunk_problem", "record_problem"]

STATUSES = ("ok", "diverged", "invalid")
#: Metric column prefixes whose value may be NaN in an ``ok`` record (no limit given, no
#: orientation held): the metrics ``compute_metrics`` gives as ``None`` when they do not apply.
MAY_BE_NAN = (
    "velocity_limit.",
    "effort_limit.",
    "orientation_rms_error_rad",
    "orientation_max_error_rad",
)


@dataclass(frozen=True)
class RecordRules:
    """The columns of a sweep's records.

    Attributes:
        params: Swept parameter names, in spec order.
        metrics: Metric columns of an ``ok`` record.
    """

    params: tuple[str, ...]
    metrics: tuple[str, ...]

    @property
    def head(self) -> tuple[str, ...]:
        """Keys of every record."""
        return ("case", "case_id", *self.params, "status", "diverged_at_s", "message")


def _number(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool)


def _same(a, b) -> bool:
    """Whether a stored parameter value equals the spec's (numbers by value, NaN = NaN)."""
    if _number(a) and _number(b):
        return a == b or (a != a and b != b)
    return type(a) is type(b) and a == b


def _show(x) -> str:
    text = repr(x)
    return text if len(text) <= 40 else text[:37] + "..."


def record_problem(rec, case: SweepCase, rules: RecordRules) -> str | None:
    """Why ``rec`` is not the record of ``case`` (one short phrase), or None when it is."""
    if not isinstance(rec, dict):
        return f"is {_show(rec)}, not a record"
    if "case" not in rec:
        return "has no 'case'"
    if not (isinstance(rec["case"], int) and not isinstance(rec["case"], bool)):
        return f"has case {_show(rec['case'])}, not a case index"
    if rec["case"] != case.index:
        return f"is case {rec['case']}, expected case {case.index}"
    status = rec.get("status")
    if status not in STATUSES:
        return f"has status {_show(status)}; valid: {', '.join(STATUSES)}"
    want = set(rules.head) | (set(rules.metrics) if status == "ok" else set())
    have = set(rec)
    if want - have:
        return f"lacks {', '.join(sorted(want - have)[:3])}"
    if have - want:
        return f"has unexpected keys {', '.join(sorted(have - want)[:3])}"
    if rec["case_id"] != case.id:
        return f"has case_id {_show(rec['case_id'])}, expected {case.id!r}"
    for name in rules.params:
        if not _same(rec[name], case.params[name]):
            return f"has {name} = {_show(rec[name])}, the spec gives {case.params[name]!r}"
    message, at = rec["message"], rec["diverged_at_s"]
    if not isinstance(message, str) or (status == "ok" and message):
        return f"has message {_show(message)} for status {status!r}"
    if not _number(at) or (status != "diverged" and at == at):
        return f"has diverged_at_s {_show(at)} for status {status!r}"
    if status == "ok":
        for name in rules.metrics:
            x = rec[name]
            if not _number(x):
                return f"has metric {name} = {_show(x)}, not a number"
            if not math.isfinite(x) and not (x != x and name.startswith(MAY_BE_NAN)):
                return f"has metric {name} = {x!r}, not finite"
    return None


def chunk_problem(doc, chunk: int, cases: list[SweepCase], rules: RecordRules) -> str | None:
    """Why the parsed chunk file ``doc`` is not chunk ``chunk`` of these cases, or None."""
    if not isinstance(doc, dict):
        return f"a JSON {type(doc).__name__}, not a chunk object"
    if set(doc) != {"chunk", "records"}:
        return f"keys {', '.join(sorted(map(str, doc)))}, expected chunk and records"
    if doc["chunk"] != chunk or isinstance(doc["chunk"], bool):
        return f"labelled chunk {_show(doc['chunk'])}"
    recs = doc["records"]
    if not isinstance(recs, list):
        return f"records {_show(recs)}, not a list"
    if len(recs) != len(cases):
        return f"{len(recs)} records for the chunk's {len(cases)} cases"
    for j, (rec, case) in enumerate(zip(recs, cases)):
        why = record_problem(rec, case, rules)
        if why is not None:
            return f"record {j} {why}"
    return None
