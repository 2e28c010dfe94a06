"""Former home of ``ctdkit reproduce``; the code lives in :mod:`ctdkit.thesis` now.

Every public name of the old module is re-exported here so that scripts doing
``from ctdkit.reproduce import reproduce`` keep working.

Examples
--------
>>> from ctdkit.reproduce import reproduce, steps
>>> import ctdkit.thesis
>>> reproduce is ctdkit.thesis.reproduce
True
"""

from __future__ import annotations

from ctdkit.thesis import (
    CH4_CAST,
    CH4_MIN_DEPTH,
    CH7_CASTS,
    CHAPTERS,
    DEFAULT_TOLERANCE,
    MA_WINDOWS,
    PUBLISHED,
    TOLERANCE,
    WHY,
    Chapter,
    FigureSpec,
    Line,
    Panel,
    ReproduceResult,
    StepResult,
    Value,
    report_markdown,
    reproduce,
    steps,
)

__all__ = [
    "CH4_CAST",
    "CH4_MIN_DEPTH",
    "CH7_CASTS",
    "CHAPTERS",
    "DEFAULT_TOLERANCE",
    "MA_WINDOWS",
    "PUBLISHED",
    "TOLERANCE",
    "WHY",
    "Chapter",
    "FigureSpec",
    "Line",
    "Panel",
    "ReproduceResult",
    "StepResult",
    "Value",
    "report_markdown",
    "reproduce",
    "steps",
]
