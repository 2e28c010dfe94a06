"""Figures of the sensor count and spacing study (thesis fig. 5.3–5.4, 5.7–5.8)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import matplotlib.pyplot as plt
import numpy as np

__all__ = ["plot_sensor_count", "plot_spacing_error", "plot_spacing_study"]


def _axes(ax: Any) -> Any:
    if ax is None:
        _, ax = plt.subplots(figsize=(5, 3.5), layout="constrained")
    return ax


def plot_sensor_count(
    result: Any, *, ratio: bool = False, annotate: bool = True, ax: Any = None
) -> Any:
    """Error (fig. 5.3) or error ratio (fig. 5.4) versus the number of sensors.

    Parameters
    ----------
    result : ctdkit.sensors.spacing.SensorCountResult
        Output of :func:`ctdkit.sensors.spacing.sensor_count_error`.
    ratio : bool, default False
        Plot ``e_ratio`` (eq. 5.10) instead of ``e_mean`` (eq. 5.9).
    annotate : bool, default True
        Label each point with the sensor spacing.
    ax : matplotlib.axes.Axes, optional
        Axes to draw on; a new figure when None.

    Returns
    -------
    matplotlib.axes.Axes

    Examples
    --------
    >>> from ctdkit.sensors.spacing import sensor_count_error
    >>> from ctdkit.analytic import ParabolaProfile
    >>> ax = plot_sensor_count(sensor_count_error(ParabolaProfile(), n_realisations=2, rng=0))
    >>> ax.get_xlabel()
    'number of sensors'
    """
    ax = _axes(ax)
    y = result.e_ratio if ratio else result.e_mean
    ax.plot(result.n_sensors, y, "o-", label=result.profile)
    for n, s, v in zip(result.n_sensors, result.spacing, y, strict=True) if annotate else ():
        ax.annotate(f"{s:.2g} m", (n, v), textcoords="offset points", xytext=(4, 4), fontsize=8)
    ax.set_xticks(result.n_sensors)
    ax.set_xlabel("number of sensors")
    if ratio:
        ax.axhline(0.8, color="0.6", lw=0.8, ls="--")
        ax.set_ylabel("e_ratio = e_mean(n) / e_mean(2)")
        ax.set_title("Error ratio (thesis fig. 5.4)")
    else:
        ax.set_ylabel("e_mean [°C/m]")
        ax.set_title("Mean slope error (thesis fig. 5.3)")
    return ax


def plot_spacing_error(result: Any, *, ax: Any = None, label: str | None = None) -> Any:
    """Mean error of the maximum gradient versus the spacing of two sensors (fig. 5.7/5.8).

    Parameters
    ----------
    result : ctdkit.sensors.spacing.SpacingResult
        Output of :func:`ctdkit.sensors.spacing.spacing_error`.
    ax : matplotlib.axes.Axes, optional
        Axes to draw on; a new figure when None.
    label : str, optional
        Legend label (default: the profile name and span).

    Returns
    -------
    matplotlib.axes.Axes

    Examples
    --------
    >>> from ctdkit.sensors.spacing import spacing_error
    >>> from ctdkit.analytic import SigmoidProfile
    >>> r = spacing_error(SigmoidProfile.from_span("tanh", 3.5), [0.5, 1.0, 2.0], 2, rng=0)
    >>> plot_spacing_error(r).get_xlabel()
    'distance between the two sensors [m]'
    """
    ax = _axes(ax)
    if label is None:
        span = "" if result.span is None else f", span {result.span:.3g} m"
        label = f"{result.profile}{span}"
    (line,) = ax.plot(result.spacings, result.errors, "o-", ms=3, label=label)
    best = result.best_spacing
    ax.plot(
        [best],
        [np.min(result.errors)],
        "*",
        ms=12,
        color=line.get_color(),
        label=f"best {best:g} m",
    )
    ax.set_xlabel("distance between the two sensors [m]")
    ax.set_ylabel("mean |max G_ideal − max G_noisy| [°C/m]")
    ax.set_title("Spacing error (thesis fig. 5.7–5.8)")
    ax.legend(fontsize=8)
    return ax


def plot_spacing_study(
    sensor_count: Any, spacing: Sequence[Any], *, axes: Any = None
) -> np.ndarray:
    """The whole chapter on one figure: fig. 5.3, 5.4 and one panel per spacing study.

    Parameters
    ----------
    sensor_count : ctdkit.sensors.spacing.SensorCountResult or None
        Sensor-count study (two panels) or None.
    spacing : sequence of ctdkit.sensors.spacing.SpacingResult
        Spacing studies (one panel each).
    axes : array of matplotlib.axes.Axes, optional
        At least ``2 + len(spacing)`` axes; a new figure when None.

    Returns
    -------
    numpy.ndarray of matplotlib.axes.Axes
    """
    n = (2 if sensor_count is not None else 0) + len(spacing)
    if n == 0:
        raise ValueError("nothing to plot: give a sensor-count result or spacing results")
    if axes is None:
        cols = 2
        rows = (n + 1) // 2
        fig, axes = plt.subplots(rows, cols, figsize=(10, 3.6 * rows), layout="constrained")
        for extra in np.ravel(axes)[n:]:
            fig.delaxes(extra)
    flat = np.ravel(axes)
    if flat.size < n:
        raise ValueError(f"axes must hold at least {n} Axes; found {flat.size}")
    i = 0
    if sensor_count is not None:
        plot_sensor_count(sensor_count, ax=flat[0])
        plot_sensor_count(sensor_count, ratio=True, ax=flat[1])
        i = 2
    for r in spacing:
        plot_spacing_error(r, ax=flat[i])
        i += 1
    return flat[:n]
