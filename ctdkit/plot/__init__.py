"""Plots (the only part of ctdkit that imports matplotlib).

Every function accepts ``ax=`` (or ``axes=``) and returns what it drew on.
Import explicitly: ``import ctdkit.plot``.
"""

from __future__ import annotations

from ctdkit.plot._save import save
from ctdkit.plot.esc import plot_replay, plot_replay_section
from ctdkit.plot.fit import plot_thermocline_fit
from ctdkit.plot.profile import plot_flags, plot_gradient, plot_gradients
from ctdkit.plot.reproduce import plot_figure
from ctdkit.plot.section import plot_section
from ctdkit.plot.spacing import plot_sensor_count, plot_spacing_error, plot_spacing_study
from ctdkit.plot.trackers import plot_tracks
from ctdkit.plot.ts import ts_diagram

__all__: list[str] = [
    "plot_figure",
    "plot_flags",
    "plot_gradient",
    "plot_gradients",
    "plot_replay",
    "plot_replay_section",
    "plot_section",
    "plot_sensor_count",
    "plot_spacing_error",
    "plot_spacing_study",
    "plot_thermocline_fit",
    "plot_tracks",
    "save",
    "ts_diagram",
]
