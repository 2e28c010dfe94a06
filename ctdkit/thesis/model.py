"""The data of ``ctdkit reproduce``: figures as panels of lines, and values beside the thesis's.

:class:`FigureSpec` objects are pure data that :func:`ctdkit.plot.plot_figure`
draws; :class:`Value` records hold one number (or claim) of ours beside the
thesis's, with the tolerance of :file:`published.toml` (see
:mod:`ctdkit.thesis.published`).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

__all__ = [
    "DEFAULT_TOLERANCE",
    "FigureSpec",
    "Line",
    "Panel",
    "ReproduceResult",
    "StepResult",
    "Value",
    "is_number",
]

#: Relative tolerance of a ``'≈'`` value built without one (absolute around 0).
DEFAULT_TOLERANCE = 0.15


@dataclass(frozen=True)
class Line:
    """One curve of a panel: ``y`` against ``x`` with a label and a matplotlib format."""

    x: Any
    y: Any
    label: str | None = None
    fmt: str = "-"
    lw: float = 1.2


@dataclass(frozen=True)
class Panel:
    """One Axes: lines, labels, optional inverted y axis (depth down) and log x axis."""

    lines: tuple[Line, ...]
    xlabel: str = ""
    ylabel: str = ""
    title: str = ""
    invert_y: bool = False
    logx: bool = False
    hlines: tuple[float, ...] = ()


@dataclass(frozen=True)
class FigureSpec:
    """A thesis figure as data: number (``'6.31'``), file slug, title and panels.

    ``replay`` (a :class:`ctdkit.esc.ReplayResult`) draws with
    :func:`ctdkit.plot.plot_replay` instead of ``panels``.
    """

    number: str
    slug: str
    title: str
    panels: tuple[Panel, ...] = ()
    replay: Any = None

    @property
    def filename(self) -> str:
        """``fig_<number with _>_<slug>.png``, e.g. ``fig_6_31_replay.png``."""
        return f"fig_{self.number.replace('.', '_')}_{self.slug}.png"


@dataclass(frozen=True)
class Value:
    """One number or claim of the thesis beside ours, with its computed verdict.

    Attributes
    ----------
    key : str
        Stable identifier (``fig_5_7.best_spacing``).
    figure, quantity, unit : str
        Where in the thesis, what we compute, and its unit.
    ours : float, bool or None
        Our value (None when it could not be computed, e.g. no convergence);
        for a claim, whether it holds in our run.
    thesis : float or None
        The published value (:data:`ctdkit.thesis.PUBLISHED`), None for a claim.
    relation : str
        ``'≈'`` (within ``tolerance``), ``'<'``, ``'>'``, ``'='`` (how ours must
        compare with ``thesis``), ``'claim'`` (``ours`` is a bool) or
        ``'value'`` (a number of ours without a thesis counterpart).
    claim : str
        The claim as tested (for ``'claim'``).
    why : str
        The cause of a difference, with the measured numbers.
    tolerance : float, optional
        Absolute tolerance of ``'≈'`` in ``unit``; when None,
        :data:`DEFAULT_TOLERANCE` relative (absolute around 0).
    quote, conditions, tolerance_why : str
        The thesis's words, the conditions of the number (the thesis's and
        ours) and where the tolerance comes from.
    kind : str
        ``'check'``; ``'input'`` (a value ctdkit uses as an input);
        ``'by construction'`` (holds whatever the loop does); ``'not
        reproducible'`` (the thesis's data are unavailable; ``ours`` is a
        stand-in).
    """

    key: str
    figure: str
    quantity: str
    ours: Any
    thesis: float | None = None
    unit: str = ""
    relation: str = "claim"
    claim: str = ""
    why: str = ""
    tolerance: float | None = None
    quote: str = ""
    conditions: str = ""
    tolerance_why: str = ""
    kind: str = "check"

    @property
    def difference(self) -> float | None:
        """``ours − thesis`` (None without both numbers)."""
        if self.thesis is None or not is_number(self.ours):
            return None
        return float(self.ours) - float(self.thesis)

    @property
    def agrees(self) -> bool | None:
        """Whether ours satisfies the thesis's value or claim (None for plain numbers)."""
        if self.relation == "claim":
            return bool(self.ours) if isinstance(self.ours, (bool, np.bool_)) else None
        if self.thesis is None or not is_number(self.ours):
            return False if self.thesis is not None else None
        o, t = float(self.ours), float(self.thesis)
        if self.relation == "<":
            return o < t
        if self.relation == ">":
            return o > t
        if self.tolerance is not None:
            tol = float(self.tolerance)
        else:
            tol = 1e-9 if self.relation == "=" else DEFAULT_TOLERANCE
            tol = tol if t == 0 else tol * abs(t)
        return abs(o - t) <= tol

    @property
    def verdict(self) -> str | None:
        """``'matched'``, ``'missed'``, ``'not reproducible'``, ``'not a check'`` or None.

        None for a number without a thesis counterpart.  ``'not a check'``
        for inputs and values that hold by construction.
        """
        if self.kind == "not reproducible":
            return "not reproducible"
        if self.kind in ("input", "by construction"):
            return "not a check"
        if self.relation == "value":
            return None
        return "matched" if self.agrees else "missed"

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready record (``ours`` and ``thesis`` side by side, and the verdict)."""
        ours = bool(self.ours) if isinstance(self.ours, (bool, np.bool_)) else self.ours
        if is_number(ours):
            ours = float(ours)
        return {
            "key": self.key,
            "figure": self.figure,
            "quantity": self.quantity,
            "ours": ours,
            "thesis": self.thesis,
            "unit": self.unit,
            "relation": self.relation,
            "tolerance": self.tolerance,
            "difference": self.difference,
            "agrees": self.agrees,
            "verdict": self.verdict,
            "kind": self.kind,
            "claim": self.claim,
            "quote": self.quote,
            "conditions": self.conditions,
            "tolerance_why": self.tolerance_why,
            "why": self.why,
        }


def is_number(x: Any) -> bool:
    """True for a real number (int or float, numpy or not), False for a bool or anything else."""
    return isinstance(x, (int, float, np.integer, np.floating)) and not isinstance(
        x, (bool, np.bool_)
    )


@dataclass(frozen=True)
class StepResult:
    """Output of one step: its figures, values and tables (or why it was skipped)."""

    name: str
    chapter: str
    figures: tuple[FigureSpec, ...] = ()
    values: tuple[Value, ...] = ()
    tables: dict[str, Any] = field(default_factory=dict)
    skipped: str | None = None
    seconds: float = 0.0


@dataclass(frozen=True)
class ReproduceResult:
    """Everything :func:`reproduce` computed (and wrote, when ``out`` was given)."""

    steps: tuple[StepResult, ...]
    seconds: float
    data: str | None
    files: tuple[str, ...] = ()

    @property
    def values(self) -> list[Value]:
        """Every value of every step."""
        return [v for s in self.steps for v in s.values]

    @property
    def figures(self) -> list[FigureSpec]:
        """Every figure of every step."""
        return [f for s in self.steps for f in s.figures]

    def to_dict(self) -> dict[str, Any]:
        """The content of ``results.json``."""
        from ctdkit import __version__

        return {
            "ctdkit_version": __version__,
            "generated_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
            "run_time_s": round(self.seconds, 2),
            "data": self.data,
            "chapters": sorted({s.chapter for s in self.steps}),
            "n_figures": len(self.figures),
            "n_tables": sum(len(s.tables) for s in self.steps),
            "steps": [
                {
                    "name": s.name,
                    "chapter": s.chapter,
                    "figures": [f.filename for f in s.figures],
                    "tables": sorted(s.tables),
                    "skipped": s.skipped,
                    "seconds": round(s.seconds, 2),
                }
                for s in self.steps
            ],
            "values": [v.to_dict() for v in self.values],
            "tables": {k: v for s in self.steps for k, v in s.tables.items()},
        }
