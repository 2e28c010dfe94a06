"""REPORT.md and results.json: the text and JSON form of a :class:`ReproduceResult`."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ctdkit.thesis.model import ReproduceResult, Value, is_number

__all__ = ["VERDICTS", "jsonable", "report_markdown", "verdict_counts"]


def jsonable(v: Any) -> Any:
    """``v`` with numpy scalars and arrays as Python numbers and lists, non-finite as None."""
    if isinstance(v, dict):
        return {str(k): jsonable(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [jsonable(x) for x in v]
    if isinstance(v, (np.bool_, bool)):
        return bool(v)
    if isinstance(v, np.integer):
        return int(v)
    if isinstance(v, (float, np.floating)):
        return float(v) if math.isfinite(v) else None
    if isinstance(v, np.ndarray):
        return jsonable(v.tolist())
    return v


def _fmt(x: Any) -> str:
    if x is None:
        return "—"
    if isinstance(x, (bool, np.bool_)):
        return "yes" if x else "no"
    if is_number(x):
        x = float(x)
        if x == 0 or 1e-3 <= abs(x) < 1e5:
            return f"{x:.4g}"
        return f"{x:.3e}"
    return str(x)


def _row(*cells: Any) -> str:
    """One Markdown table row; ``|`` inside a cell is escaped."""
    return "| " + " | ".join(str(c).replace("|", "\\|") for c in cells) + " |"


#: Verdicts in the order of the summary table.
VERDICTS = ("matched", "missed", "not reproducible", "not a check")
_VERDICT_MEANS = {
    "matched": "ours agrees within the tolerance, or the claim holds",
    "missed": "ours is outside the tolerance, or the claim fails (cause beside each)",
    "not reproducible": "the thesis's data are unavailable (MARES casts, unprinted readings)",
    "not a check": "an input ctdkit uses, or true by construction of ctdkit's code",
}


def verdict_counts(result: ReproduceResult) -> dict[str, int]:
    """Number of thesis entries of each verdict (:data:`VERDICTS`)."""
    verdicts = [v.verdict for v in result.values]
    return {k: verdicts.count(k) for k in VERDICTS}


def _ours_cell(v: Value) -> str:
    unit = f" {v.unit}" if v.unit and is_number(v.ours) else ""
    return f"{_fmt(v.ours)}{unit}"


def _thesis_cell(v: Value) -> str:
    if v.thesis is None:
        return "claim"
    unit = f" {v.unit}" if v.unit else ""
    if v.relation in ("<", ">"):
        return f"{v.relation} {_fmt(v.thesis)}{unit}"
    tol = "" if v.tolerance is None else f" ± {_fmt(v.tolerance)}"
    return f"{_fmt(v.thesis)}{tol}{unit}"


def report_markdown(result: ReproduceResult) -> str:
    """The ``REPORT.md`` text: a one-screen summary, then every entry, numbers, steps.

    The summary counts the thesis's numbers and claims by computed verdict and
    lists each miss with its measured cause and each entry that cannot be
    reproduced with the reason.
    """
    vals = result.values
    entries = [v for v in vals if v.verdict is not None]
    counts = verdict_counts(result)
    lines = [
        "# ctdkit reproduce: the thesis's numbers and claims, checked",
        "",
        f"Run time {result.seconds:.1f} s; {len(result.figures)} figures; real casts: "
        f"{result.data or 'none (no --data)'}. {len(entries)} entries of thesis chapters 4–7 "
        "(`ctdkit/thesis/published.toml`), each verdict computed from ours and the tolerance.",
        "",
        _row("verdict", "entries", "meaning"),
        _row(*["---"] * 3),
    ]
    lines += [_row(f"**{k}**", counts[k], _VERDICT_MEANS[k]) for k in VERDICTS]
    missed = [v for v in entries if v.verdict == "missed"]
    lines += ["", "**Missed** (ours · thesis · measured cause):", ""]
    lines += [_row("where", "quantity", "ours", "thesis", "cause"), _row(*["---"] * 5)]
    lines += [
        _row(v.figure, v.quantity, _ours_cell(v), _thesis_cell(v), v.why or "—") for v in missed
    ]
    other = [v for v in entries if v.verdict in ("not reproducible", "not a check")]
    lines += ["", "**Not reproducible / not a check**:", ""]
    lines += [_row("where", "quantity", "verdict", "why"), _row(*["---"] * 4)]
    lines += [_row(v.figure, v.quantity, v.verdict, v.conditions) for v in other]
    lines += [
        "",
        "## Every entry",
        "",
        "Tolerances come from the digits the thesis prints or the reading of its charts "
        "(`tolerance_why` in results.json); conditions say where ours differ from the thesis's.",
        "",
        _row("where", "quantity", "ours", "thesis", "verdict", "conditions", "note"),
        _row(*["---"] * 7),
    ]
    lines += [
        _row(
            v.figure,
            v.quantity,
            _ours_cell(v),
            _thesis_cell(v),
            v.verdict,
            v.conditions,
            v.why,
        )
        for v in entries
    ]
    plain = [v for v in vals if v.verdict is None]
    lines += ["", "## Other numbers (no published value)", ""]
    lines += [_row("where", "quantity", "ours", "note"), _row(*["---"] * 4)]
    lines += [_row(v.figure, v.quantity, _ours_cell(v), v.why) for v in plain]
    lines += ["", "## Steps", "", _row("step", "seconds", "figures", "note"), _row(*["---"] * 4)]
    for s in result.steps:
        figs = ", ".join(f"`{f.filename}`" for f in s.figures) or "—"
        lines.append(_row(s.name, f"{s.seconds:.1f}", figs, s.skipped or ""))
    return "\n".join(lines) + "\n"
