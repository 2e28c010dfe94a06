"""Reproduce the thesis's figures and tables from ctdkit's public API (``ctdkit reproduce``).

Every step regenerates one group of figures of the thesis *Autonomous
Identification and Tracking of Thermoclines* (FEUP, 2019) and returns

* :class:`FigureSpec` objects — pure data (lines on panels) that
  :func:`ctdkit.plot.plot_figure` draws, saved as ``fig_<chapter>_<n>_<slug>.png``;
* :class:`Value` records — every number we compute, beside the number the thesis
  publishes (:data:`PUBLISHED`, from :file:`published.toml`) or the qualitative
  claim it makes.

One module per chapter (:mod:`~ctdkit.thesis.chapter4` … :mod:`~ctdkit.thesis.chapter7`),
the published values (:mod:`~ctdkit.thesis.published`), the report writer
(:mod:`~ctdkit.thesis.report`) and the driver (:mod:`~ctdkit.thesis.run`).
Nothing here re-implements an algorithm: gradients come from
:mod:`ctdkit.gradient`, QC from :func:`ctdkit.despike`, the chapter-5 studies from
:mod:`ctdkit.spacing`, the ESC from :func:`ctdkit.esc.replay` /
:func:`ctdkit.esc.batch_replay`, the vehicle and filter responses from
:func:`ctdkit.esc.closed_loop_phase` and :func:`ctdkit.esc.highpass_response`.

The thesis's real casts (MARES AUV, "MARES SET") are not available; with
``data=`` pointing at ``../shared/data`` the real-cast figures (4.4–4.8 bottom,
7.11–7.12) use recorded Sea-Bird and Seaglider casts instead.  Without it those
panels are skipped (the JSON says so).

The ESC replays run at Δt = 10 ms (the closed-loop kernel is exact for a
reference held over the step, so the tracking does not depend on Δt) except
table 6.2, whose energy uses the force derivative of the sampled reference and
is computed at the thesis's Δt = 1 ms.
"""

from __future__ import annotations

from ctdkit.thesis.chapter4 import CH4_CAST, CH4_MIN_DEPTH, MA_WINDOWS
from ctdkit.thesis.chapter7 import CH7_CASTS
from ctdkit.thesis.model import (
    DEFAULT_TOLERANCE,
    FigureSpec,
    Line,
    Panel,
    ReproduceResult,
    StepResult,
    Value,
)
from ctdkit.thesis.published import ENTRIES, PUBLISHED, TOLERANCE, WHY
from ctdkit.thesis.report import report_markdown, verdict_counts
from ctdkit.thesis.run import CHAPTERS, Chapter, reproduce, steps

__all__ = [
    "CH4_CAST",
    "CH4_MIN_DEPTH",
    "CH7_CASTS",
    "CHAPTERS",
    "DEFAULT_TOLERANCE",
    "ENTRIES",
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
    "verdict_counts",
]
