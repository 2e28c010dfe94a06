"""Thermocline trackers: the thesis ESC, improved ESCs and three classic yo-yo trackers.

Every tracker consumes the same sensor stream (time, depth, two-sensor
gradient) one sample at a time and returns the next depth reference
(:class:`~ctdkit.trackers.base.Tracker`).  The trackers themselves are numpy
only; the closed loop (:func:`track`) and the comparison (:func:`compare_trackers`)
use the ESC replay's plant (:class:`ctdkit.esc.Plant`) and load on first use (they import numba).
"""

from __future__ import annotations

from ctdkit.trackers.base import TRACKERS, BinnedLeg, LegBins, Ramp, Tracker
from ctdkit.trackers.newton import NewtonESC, ProfiledNewtonESC
from ctdkit.trackers.oracle import OracleTracker
from ctdkit.trackers.rescan import RescanESC
from ctdkit.trackers.yoyo import (
    AverageGradientBandTracker,
    GradientThresholdTracker,
    PeakGradientTracker,
)

#: Names loaded on first use, by module.
_LAZY = {
    "ctdkit.trackers.simulate": (
        "LOCK_TIME",
        "ROW_KEYS",
        "SAMPLE_DT",
        "ThesisESC",
        "TrackMetrics",
        "TrackResult",
        "first_lock",
        "track",
    ),
    "ctdkit.trackers.comparison": (
        "Comparison",
        "compare",
        "compare_suite",
        "compare_trackers",
        "default_start",
        "make_tracker",
        "suite_table",
        "to_markdown",
        "truth_columns",
    ),
}

__all__ = [
    "TRACKERS",
    "AverageGradientBandTracker",
    "BinnedLeg",
    "GradientThresholdTracker",
    "LegBins",
    "NewtonESC",
    "OracleTracker",
    "PeakGradientTracker",
    "ProfiledNewtonESC",
    "Ramp",
    "RescanESC",
    "Tracker",
    *(name for names in _LAZY.values() for name in names),
]


def __getattr__(name: str):  # noqa: ANN202 - PEP 562 lazy re-exports
    import importlib

    for module, names in _LAZY.items():
        if name in names:
            return getattr(importlib.import_module(module), name)
    raise AttributeError(f"module 'ctdkit.trackers' has no attribute {name!r}")
