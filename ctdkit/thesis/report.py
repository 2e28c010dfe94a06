"""REPORT.md and results.json: the text and JSON form of a :class:`ReproduceResult`."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ctdkit.thesis.model import ReproduceResult, is_number

__all__ = ["jsonable", "report_markdown"]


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
        return "yes" if x else "**no**"
    if is_number(x):
        x = float(x)
        if x == 0 or 1e-3 <= abs(x) < 1e5:
            return f"{x:.4g}"
        return f"{x:.3e}"
    return str(x)


def _row(*cells: Any) -> str:
    """One Markdown table row; ``|`` inside a cell is escaped."""
    return "| " + " | ".join(str(c).replace("|", "\\|") for c in cells) + " |"


def report_markdown(result: ReproduceResult) -> str:
    """The ``REPORT.md`` text: run facts, ours vs thesis, claims, figures, skipped parts."""
    vals = result.values
    pub = [v for v in vals if v.thesis is not None]
    claims = [v for v in vals if v.relation == "claim"]
    plain = [v for v in vals if v.relation == "value"]
    lines = [
        "# ctdkit reproduce: the thesis's figures and tables",
        "",
        f"* run time: **{result.seconds:.1f} s**; {len(result.figures)} figures, "
        f"{sum(len(s.tables) for s in result.steps)} tables, {len(pub)} published numbers, "
        f"{len(claims)} qualitative claims",
        f"* real casts: {result.data or 'none (no --data)'}. The thesis's MARES AUV casts "
        '("MARES SET", fig. 4.2–4.8, 7.11–7.12) are not available; recorded Sea-Bird and '
        "Seaglider casts from `--data` stand in for them.",
        "* ESC replays at Δt = 10 ms (the kernel is exact for a held reference), table 6.2 at "
        "the thesis's 1 ms.",
        "",
        "## Ours vs thesis (published numbers)",
        "",
        _row("where", "quantity", "ours", "thesis", "difference", "agrees", "why they differ"),
        _row(*["---"] * 7),
    ]
    for v in pub:
        rel = "" if v.relation in ("≈", "=") else f"{v.relation} "
        unit = f" {v.unit}" if v.unit else ""
        lines.append(
            _row(
                v.figure,
                v.quantity,
                f"{_fmt(v.ours)}{unit}",
                f"{rel}{_fmt(v.thesis)}{unit}",
                _fmt(v.difference),
                _fmt(v.agrees),
                v.why,
            )
        )
    lines += ["", "## The thesis's qualitative claims", ""]
    lines += [_row("where", "claim", "holds", "note"), _row(*["---"] * 4)]
    lines += [_row(v.figure, v.claim, _fmt(v.ours), v.why) for v in claims]
    lines += ["", "## Other numbers (no published value)", ""]
    lines += [_row("where", "quantity", "ours", "note"), _row(*["---"] * 4)]
    for v in plain:
        unit = f" {v.unit}" if v.unit else ""
        lines.append(_row(v.figure, v.quantity, f"{_fmt(v.ours)}{unit}", v.why))
    lines += ["", "## Steps", "", _row("step", "seconds", "figures", "note"), _row(*["---"] * 4)]
    for s in result.steps:
        figs = ", ".join(f"`{f.filename}`" for f in s.figures) or "—"
        lines.append(_row(s.name, f"{s.seconds:.1f}", figs, s.skipped or ""))
    return "\n".join(lines) + "\n"
