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
    """One number we reproduce, beside the thesis's.

    Attributes
    ----------
    key : str
        Stable identifier (``fig_5_7.best_spacing``).
    figure, quantity, unit : str
        Where in the thesis, what, and its unit.
    ours : float, bool or None
        Our value (None when it could not be computed, e.g. no convergence).
    thesis : float or None
        The published value (:data:`PUBLISHED`), None for a qualitative claim.
    relation : str
        ``'≈'``, ``'<'``, ``'>'``, ``'='`` (how ours must compare with ``thesis``),
        or ``'claim'`` (``ours`` is a bool: does the thesis's statement hold here).
    claim : str
        The thesis's statement (for qualitative checks).
    why : str
        Why ours differ, where they do.
    tolerance : float, optional
        Relative tolerance of ``'≈'`` (absolute for a thesis value of 0);
        default :data:`DEFAULT_TOLERANCE`.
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
        tol = DEFAULT_TOLERANCE if self.tolerance is None else self.tolerance
        if self.relation == "=":
            tol = 1e-9
        return abs(o - t) <= (tol if t == 0 else tol * abs(t))

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready record (``ours`` and ``thesis`` side by side)."""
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
            "difference": self.difference,
            "agrees": self.agrees,
            "claim": self.claim,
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
