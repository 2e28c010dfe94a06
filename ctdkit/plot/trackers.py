"""Plots of the tracker comparison (``ctdkit compare --plot``)."""

from __future__ import annotations

import os
from collections.abc import Mapping
from typing import Any

__all__ = ["plot_tracks"]


def plot_tracks(results: Any, ax: Any = None, *, variable: str = "z") -> Any:
    """Overlay the depth tracks of several trackers with the true max-gradient depth.

    Parameters
    ----------
    results : Comparison or mapping of str to TrackResult
        The runs (:func:`ctdkit.trackers.compare` or ``{name: track(...)}``).
    ax : matplotlib.axes.Axes, optional
        Where to draw; a new figure when None.
    variable : {'z', 'estimate', 'zref'}, default 'z'
        Which series to draw: the vehicle depth, the tracker's estimate or the
        reference.

    Returns
    -------
    matplotlib.axes.Axes

    Examples
    --------
    >>> from ctdkit.esc import ESCConfig
    >>> from ctdkit.trackers import compare
    >>> c = compare("gaussian", ["esc-newton"], ESCConfig(dt=0.01), duration=60)
    >>> ax = plot_tracks(c)
    >>> ax.get_ylabel(), ax.get_xlabel(), ax.get_title()
    ('depth [m]', 'replay time [s]', 'vehicle depth: gaussian')
    """
    import matplotlib.pyplot as plt

    from ctdkit._validation import check_choice

    check_choice(variable, "variable", ("z", "estimate", "zref"))
    runs: Mapping[str, Any] = getattr(results, "results", results)
    if ax is None:
        _, ax = plt.subplots(figsize=(9, 4.5))
    truth = None
    for name, res in runs.items():
        s = res.series
        ax.plot(s["time"], s[variable], lw=0.9, label=name)
        truth = s
    if truth is not None:
        ax.plot(truth["time"], truth["z_true"], "k--", lw=1.2, label="max-gradient depth")
    # replay time: a recorded T(z, t) longer than a day runs faster than recorded, which
    # the field's name says ("… (×199 faster)"); the title names the field
    ax.set_xlabel("replay time [s]")
    ax.set_ylabel("depth [m]")
    if not ax.yaxis_inverted():
        ax.invert_yaxis()
    ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize="small")
    title = {"z": "vehicle depth", "estimate": "estimate", "zref": "reference"}[variable]
    field = truth.attrs.get("field") if truth is not None else None
    ax.set_title(f"{title}: {os.path.basename(str(field))}" if field else title)
    return ax
