"""Draw the figures of :mod:`ctdkit.thesis` (figure specs: panels of lines)."""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["plot_figure"]


def plot_figure(spec: Any, axes: Any = None) -> Any:
    """Draw a :class:`ctdkit.thesis.FigureSpec`: one Axes per panel, side by side.

    Parameters
    ----------
    spec : ctdkit.thesis.FigureSpec
        The figure: its panels of lines, or a replay (drawn by
        :func:`ctdkit.plot.plot_replay`).
    axes : sequence of Axes, optional
        One Axes per panel; a new figure when None.

    Returns
    -------
    numpy.ndarray of Axes

    Examples
    --------
    >>> from ctdkit.thesis import FigureSpec, Line, Panel
    >>> spec = FigureSpec("5.4", "demo", "demo", (Panel((Line([2, 6], [1.0, 0.9], "ratio"),)),))
    >>> plot_figure(spec).shape
    (1,)
    """
    import matplotlib.pyplot as plt

    from ctdkit.plot.esc import plot_replay

    if spec.replay is not None:
        axes = plot_replay(spec.replay, axes)
        axes[0].figure.suptitle(f"Fig. {spec.number}: {spec.title}")
        return axes
    n = len(spec.panels)
    if n == 0:
        raise ValueError(f"figure {spec.number} has no panels and no replay")
    if axes is None:
        tall = all(p.invert_y and p.ylabel.startswith("depth") for p in spec.panels)
        size = (3.6 * n, 5.5) if tall else (5.2 * n, 3.8)
        fig, axes = plt.subplots(1, n, figsize=size, squeeze=False, layout="constrained")
        axes = axes[0]
    axes = np.asarray(axes, dtype=object).ravel()
    if axes.size != n:
        raise ValueError(f"figure {spec.number} needs {n} Axes; found {axes.size}")
    for ax, panel in zip(axes, spec.panels, strict=True):
        for line in panel.lines:
            ax.plot(np.asarray(line.x), np.asarray(line.y), line.fmt, lw=line.lw, label=line.label)
        for y in panel.hlines:
            ax.axhline(y, color="0.5", ls=":", lw=1)
        ax.set(xlabel=panel.xlabel, ylabel=panel.ylabel, title=panel.title)
        if panel.logx:
            ax.set_xscale("log")
        if panel.invert_y and not ax.yaxis_inverted():
            ax.invert_yaxis()
        if any(line.label for line in panel.lines):
            ax.legend(fontsize="small")
        ax.grid(alpha=0.3)
    axes[0].figure.suptitle(f"Fig. {spec.number}: {spec.title}")
    return axes
