"""Profile plots: flagged samples, gradient profiles (depth downward on the y axis)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import matplotlib.pyplot as plt
import numpy as np
import xarray as xr

from ctdkit.gradient import GradientResult
from ctdkit.qc import FLAG_BITS

__all__ = ["plot_flags", "plot_gradient", "plot_gradients"]

GradientLike = GradientResult | xr.Dataset


def _axes(ax: Any) -> Any:
    if ax is None:
        _, ax = plt.subplots(figsize=(4, 6))
    return ax


def _depth_down(ax: Any) -> None:
    if not ax.yaxis_inverted():
        ax.invert_yaxis()
    ax.set_ylabel("depth [m]")


def plot_flags(ds: xr.Dataset, variable: str = "temperature", *, ax: Any = None) -> Any:
    """Plot ``variable`` against depth with the flagged samples marked by reason.

    Parameters
    ----------
    ds : xarray.Dataset
        One cast flagged by :func:`ctdkit.despike` (or ``wild_edit``/``median_mad``).
    variable : str, default 'temperature'
        The variable and its flag variable (``qc_flag`` for temperature).
    ax : matplotlib.axes.Axes, optional
        Where to draw; a new figure if None.

    Returns
    -------
    matplotlib.axes.Axes

    Examples
    --------
    >>> import ctdkit, ctdkit.plot
    >>> ds = ctdkit.make_profile(depth=[0.0, 0.1, 0.2], temperature=[10.0, 19.0, 10.0])
    >>> ax = ctdkit.plot.plot_flags(ctdkit.despike(ds))
    >>> len(ax.lines) >= 2
    True
    """
    from ctdkit.qc import flag_name

    ax = _axes(ax)
    v = np.ravel(ds[variable].values)
    z = np.ravel(ds["depth"].broadcast_like(ds[variable]).values)
    name = flag_name(variable)
    flags = np.ravel(ds[name].values).astype(np.int64) if name in ds.variables else 0 * v
    good = flags == 0
    ax.plot(np.where(good, v, np.nan), z, "-", color="0.3", lw=0.8, label="accepted")
    markers = iter("xo^sdv")
    for reason, bit in FLAG_BITS.items():
        hit = (flags & bit) != 0
        if hit.any() and reason != "missing":
            ax.plot(
                v[hit], z[hit], next(markers), ms=4, ls="none", label=f"{reason} ({int(hit.sum())})"
            )
    ax.set_xlabel(f"{variable} [{ds[variable].attrs.get('units', '')}]")
    _depth_down(ax)
    ax.legend(fontsize="small")
    return ax


def _depth_gradient(g: GradientLike) -> tuple[np.ndarray, np.ndarray, str]:
    if isinstance(g, GradientResult):
        return np.atleast_2d(g.depth), np.atleast_2d(g.gradient), g.method
    return (
        np.atleast_2d(g["depth"].values),
        np.atleast_2d(g["gradient"].values),
        str(g.attrs.get("gradient_method", "")),
    )


def plot_gradient(
    g: GradientLike, *, ax: Any = None, label: str | None = None, **kwargs: Any
) -> Any:
    """Plot a gradient profile G = −dT/dz against depth (one line per cast).

    Parameters
    ----------
    g : GradientResult or xarray.Dataset
        From :mod:`ctdkit.gradient` or :func:`ctdkit.vertical_gradient`.
    ax : matplotlib.axes.Axes, optional
        Where to draw; a new figure if None.
    label : str, optional
        Legend label (default the method).
    **kwargs
        Passed to :meth:`matplotlib.axes.Axes.plot`.

    Returns
    -------
    matplotlib.axes.Axes

    Examples
    --------
    >>> import ctdkit, ctdkit.plot
    >>> g = ctdkit.first_difference([0.0, 1.0, 2.0], [20.0, 19.0, 17.0])
    >>> ctdkit.plot.plot_gradient(g).get_xlabel()
    '-dT/dz [°C/m]'
    """
    ax = _axes(ax)
    z, v, method = _depth_gradient(g)
    for k in range(z.shape[0]):
        ax.plot(v[k], z[k], label=(label or method) if k == 0 else None, **kwargs)
    ax.set_xlabel("-dT/dz [°C/m]")
    _depth_down(ax)
    ax.legend(fontsize="small")
    return ax


def plot_gradients(
    results: Mapping[str, GradientLike] | Sequence[GradientLike],
    *,
    axes: Any = None,
) -> Any:
    """Gradient profiles from several methods side by side (like the thesis's fig. 4.6).

    Parameters
    ----------
    results : mapping of label -> result, or sequence of results
        Each a GradientResult or a :func:`ctdkit.vertical_gradient` Dataset.
    axes : Axes or sequence of Axes, optional
        One Axes per result (side by side); a single Axes overlays them all;
        None creates a row of panels sharing the depth axis.

    Returns
    -------
    numpy.ndarray of Axes (or the single Axes given)

    Examples
    --------
    >>> import ctdkit, ctdkit.plot
    >>> z = [0.0, 0.5, 1.0, 1.5, 2.0]
    >>> t = [20.0, 19.8, 19.0, 18.9, 18.8]
    >>> rs = {"diff": ctdkit.first_difference(z, t), "bin": ctdkit.bin_gradient(z, t, 1.0)}
    >>> ctdkit.plot.plot_gradients(rs).shape
    (2,)
    """
    items = list(results.items()) if isinstance(results, Mapping) else [(None, r) for r in results]
    if not items:
        raise ValueError("plot_gradients needs at least one result; found none")
    if axes is None:
        _, axes = plt.subplots(
            1, len(items), figsize=(3 * len(items), 6), sharey=True, squeeze=False
        )
        axes = axes[0]
    if hasattr(axes, "plot"):  # one Axes: overlay
        for label, r in items:
            plot_gradient(r, ax=axes, label=label)
        return axes
    axes = np.asarray(axes, dtype=object).ravel()
    if axes.size != len(items):
        raise ValueError(f"axes must hold one Axes per result ({len(items)}); found {axes.size}")
    for a, (label, r) in zip(axes, items, strict=True):
        plot_gradient(r, ax=a, label=label)
        a.set_title(label or _depth_gradient(r)[2], fontsize="medium")
    for a in axes[1:]:
        a.set_ylabel("")
    return axes
