"""The thesis's numbers and claims (:file:`published.toml`) and the records built from them.

Each ``[[entry]]`` of ``published.toml`` (package data) is one number or claim
of thesis chapters 4–7: where it is, the quote, what ctdkit computes, the
relation and the tolerance (with where the tolerance comes from), the
conditions, its kind (a check, an input, true by construction, or not
reproducible) and the cause of a known difference, whose ``{names}`` are
filled with numbers measured in the run.  The chapter steps compute ``ours``;
:attr:`ctdkit.thesis.Value.verdict` compares — nothing is asserted here.

Examples
--------
>>> ENTRIES["eq_6_8.phase_hpf"]["value"], ENTRIES["eq_6_8.phase_hpf"]["tolerance"]
(5.52, 0.1)
>>> entry("eq_6_8.phase_hpf", 5.71).verdict
'missed'
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from ctdkit.thesis.model import Value

__all__ = [
    "ENTRIES",
    "PUBLISHED",
    "PUBLISHED_FILE",
    "TOLERANCE",
    "WHY",
    "entry",
    "load_entries",
    "measured",
]

#: The data file of the thesis's numbers and claims (shipped in the wheel).
PUBLISHED_FILE = Path(__file__).with_name("published.toml")


def load_entries(path: str | Path = PUBLISHED_FILE) -> dict[str, dict[str, Any]]:
    """The ``[[entry]]`` tables of a ``published.toml``, by key.

    Raises
    ------
    ValueError
        A key repeats, or an entry lacks ``key``, ``where``, ``quantity`` or
        ``relation``, or a ``'≈'`` entry has no ``tolerance``.
    """
    try:
        import tomllib
    except ImportError:  # Python 3.10
        import tomli as tomllib  # type: ignore[no-redef]
    with Path(path).open("rb") as fh:
        raw = tomllib.load(fh).get("entry", [])
    out: dict[str, dict[str, Any]] = {}
    for e in raw:
        missing = [f for f in ("key", "where", "quantity", "relation") if f not in e]
        if missing:
            raise ValueError(f"{path}: entry {e.get('key', '?')!r} lacks {missing}")
        if e["key"] in out:
            raise ValueError(f"{path}: key {e['key']!r} appears twice")
        if e["relation"] == "≈" and "tolerance" not in e:
            raise ValueError(f"{path}: entry {e['key']!r} ('≈') has no tolerance")
        out[e["key"]] = e
    return out


#: Every entry of :data:`PUBLISHED_FILE`, by key.
ENTRIES: dict[str, dict[str, Any]] = load_entries()

#: Numbers the thesis publishes: key → (figure/table, quantity, value, unit, relation).
PUBLISHED: dict[str, tuple[str, str, float, str, str]] = {
    k: (e["where"], e["quantity"], float(e["value"]), e.get("unit", ""), e["relation"])
    for k, e in ENTRIES.items()
    if "value" in e
}
#: Absolute tolerance of each ``'≈'``/``'='`` published number, in its unit.
TOLERANCE: dict[str, float] = {
    k: float(e["tolerance"]) for k, e in ENTRIES.items() if "tolerance" in e
}
#: The stated cause of a difference, where there is one (``{names}`` unfilled).
WHY: dict[str, str] = {k: e["why"] for k, e in ENTRIES.items() if "why" in e}


class _Facts(dict):  # str.format_map: a missing name stays as {name}
    def __missing__(self, name: str) -> str:
        return "{" + name + "}"


class _Number(float):  # a float fact without a format spec prints 5 significant digits
    def __format__(self, spec: str) -> str:
        return format(float(self), spec or ".5g")


def _fill(text: str, facts: dict[str, Any]) -> str:
    """``text`` with its ``{names}`` from ``facts``; names without a fact stay as written.

    A float without a format spec prints with 5 significant digits, None as "never".
    """
    shown = {
        k: "never" if v is None else _Number(v) if isinstance(v, float) else v
        for k, v in facts.items()
    }
    try:
        return text.format_map(_Facts(shown))
    except (ValueError, TypeError):  # a format spec on a missing (str) name
        return text


def entry(key: str, ours: Any, *, as_key: str | None = None, **facts: Any) -> Value:
    """Our value (or claim verdict) for entry ``key`` of :data:`ENTRIES`.

    Parameters
    ----------
    key : str
        The entry.
    ours : float, bool or None
        Our number, or whether the claim holds.
    as_key : str, optional
        Key of the record when one entry is checked on several inputs
        (``fig_7_11.found`` per cast).
    **facts
        Measured numbers that fill the ``{names}`` of the entry's texts.
    """
    e = ENTRIES[key]
    quantity = _fill(e["quantity"], facts)
    claim = e["relation"] == "claim"
    return Value(
        as_key or key,
        e["where"],
        quantity,
        bool(ours) if claim and ours is not None else ours,
        float(e["value"]) if "value" in e else None,
        e.get("unit", ""),
        e["relation"],
        claim=quantity if claim else "",
        why=_fill(e.get("why", ""), facts),
        tolerance=float(e["tolerance"]) if "tolerance" in e else None,
        quote=e.get("quote", ""),
        conditions=_fill(e.get("conditions", ""), facts),
        tolerance_why=e.get("tolerance_why", ""),
        kind=e.get("kind", "check"),
    )


def measured(
    key: str, figure: str, quantity: str, ours: Any, unit: str = "", why: str = ""
) -> Value:
    """A number we compute for which the thesis publishes none."""
    return Value(key, figure, quantity, ours, None, unit, relation="value", why=why)
