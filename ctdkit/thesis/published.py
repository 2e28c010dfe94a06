"""The thesis's published numbers (:file:`published.toml`) and the records built from them.

Each ``[[entry]]`` of ``published.toml`` (package data) gives one number of the
thesis: ``key``, ``where`` (figure, table, equation or section), ``quantity``,
``value``, ``unit``, ``relation`` (``'≈'``, ``'<'``, ``'>'``, ``'='``),
``tolerance`` (relative; absolute around 0) and, where ours differ, ``why``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from ctdkit.thesis.model import Value

__all__ = [
    "PUBLISHED",
    "PUBLISHED_FILE",
    "TOLERANCE",
    "WHY",
    "claim",
    "measured",
    "published_value",
]

#: The data file of published values (shipped in the wheel).
PUBLISHED_FILE = Path(__file__).with_name("published.toml")


def _load(path: Path) -> list[dict[str, Any]]:
    try:
        import tomllib
    except ImportError:  # Python 3.10
        import tomli as tomllib  # type: ignore[no-redef]
    with path.open("rb") as fh:
        return list(tomllib.load(fh)["entry"])


_ENTRIES = _load(PUBLISHED_FILE)

#: Numbers the thesis publishes: key → (figure/table, quantity, value, unit, relation).
PUBLISHED: dict[str, tuple[str, str, float, str, str]] = {
    e["key"]: (e["where"], e["quantity"], e["value"], e["unit"], e["relation"]) for e in _ENTRIES
}
#: Tolerance of each published number (relative; absolute for a thesis value of 0).
TOLERANCE: dict[str, float] = {e["key"]: e["tolerance"] for e in _ENTRIES}
#: Why ours differ from the thesis, where they do (shown in REPORT.md).
WHY: dict[str, str] = {e["key"]: e["why"] for e in _ENTRIES if "why" in e}


def published_value(key: str, ours: Any, why: str = "") -> Value:
    """Our value for the published number ``key``, with its thesis value and tolerance."""
    fig, quantity, thesis, unit, rel = PUBLISHED[key]
    return Value(
        key,
        fig,
        quantity,
        ours,
        float(thesis),
        unit,
        rel,
        why=why or WHY.get(key, ""),
        tolerance=TOLERANCE[key],
    )


def claim(key: str, figure: str, text: str, holds: Any, why: str = "") -> Value:
    """Whether the thesis's qualitative claim ``text`` holds in our run."""
    return Value(key, figure, text, bool(holds), relation="claim", claim=text, why=why)


def measured(
    key: str, figure: str, quantity: str, ours: Any, unit: str = "", why: str = ""
) -> Value:
    """A number we compute for which the thesis publishes none."""
    return Value(key, figure, quantity, ours, None, unit, relation="value", why=why)
