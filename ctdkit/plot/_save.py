"""Saving figures from the command line."""

from __future__ import annotations

from typing import Any

import numpy as np


def save(drawn: Any, path: str, *, dpi: int = 120) -> str:
    """Save the figure that ``drawn`` (an Axes, an array of Axes or a Figure) belongs to.

    The figure is closed afterwards, so batch scripts do not accumulate open figures.
    The file is written atomically (a temporary file renamed into place), so a
    failed write leaves the old file or nothing; an existing file is replaced
    (the command line refuses it first unless ``--overwrite``).

    Parameters
    ----------
    drawn : matplotlib.axes.Axes or numpy.ndarray of Axes or matplotlib.figure.Figure
        What a ``ctdkit.plot`` function returned.
    path : str
        Output file; the format follows the extension (``.png``, ``.pdf``, ``.svg``).
    dpi : int, default 120
        Resolution of raster formats [dots per inch].

    Returns
    -------
    str
        ``path``.
    """
    import matplotlib.pyplot as plt
    from matplotlib.figure import Figure

    if isinstance(drawn, Figure):
        fig = drawn
    else:
        first = np.ravel(np.asarray(drawn, dtype=object))[0]
        fig = first.figure
    from ctdkit._files import write_atomic

    try:
        write_atomic(
            path, lambda tmp: fig.savefig(tmp, dpi=dpi, bbox_inches="tight"), overwrite=True
        )
    finally:
        plt.close(fig)
    return path


def short_name(name: str) -> str:
    """A field or file name for a title: a path's folders dropped, its suffix kept.

    Examples
    --------
    >>> short_name("/data/ctd/SBE19plus.cnv (down leg)")
    'SBE19plus.cnv (down leg)'
    >>> short_name("thesis-parabola")
    'thesis-parabola'
    """
    from pathlib import PurePath

    head, sep, tail = name.partition(" (")
    return (PurePath(head).name or head) + sep + tail
