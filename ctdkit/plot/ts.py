"""Temperature–salinity diagram with σ0 contours (TEOS-10, gsw)."""

from __future__ import annotations

from typing import Any

import matplotlib.pyplot as plt
import numpy as np
import xarray as xr

__all__ = ["ts_diagram"]


def ts_diagram(
    ds: xr.Dataset,
    *,
    color_by: str | None = "pressure",
    levels: int | np.ndarray = 10,
    ax: Any = None,
    **derive_kwargs: Any,
) -> Any:
    """Draw Conservative Temperature against Absolute Salinity, with σ0 contours.

    Parameters
    ----------
    ds : xarray.Dataset
        A cast or ``cast`` stack; either already derived (has
        ``absolute_salinity`` and ``conservative_temperature``) or with what
        :func:`ctdkit.ocean.derive` needs (salinity or conductivity, position).
    color_by : str or None, default "pressure"
        Variable that colours the points (``None``: one colour per cast).
    levels : int or array_like, default 10
        σ0 contour levels [kg m-3] (a count or the values).
    ax : matplotlib.axes.Axes, optional
        Where to draw; a new figure if None.
    **derive_kwargs
        Passed to :func:`ctdkit.ocean.derive` (``latitude``, ``longitude``).

    Returns
    -------
    matplotlib.axes.Axes

    Notes
    -----
    The contours are ``gsw.sigma0(S_A, Θ)`` on a grid spanning the data
    (IOC, SCOR & IAPSO 2010), labelled in kg m-3.

    Examples
    --------
    >>> import ctdkit, ctdkit.plot
    >>> ds = ctdkit.make_profile(pressure=[0.0, 100, 500], temperature=[25.0, 15, 6],
    ...                          salinity=[36.0, 35.5, 34.6], latitude=20.0)
    >>> ds.attrs["longitude"] = -40.0
    >>> ax = ctdkit.plot.ts_diagram(ds)
    >>> ax.get_xlabel()
    'Absolute Salinity S$_A$ [g kg$^{-1}$]'
    """
    import gsw

    from ctdkit.ocean import derive

    if "absolute_salinity" not in ds or "conservative_temperature" not in ds:
        ds = derive(ds, **derive_kwargs)
    sa = np.asarray(ds["absolute_salinity"].values, float)
    ct = np.asarray(ds["conservative_temperature"].values, float)
    if ax is None:
        _, ax = plt.subplots(figsize=(5.5, 5))
    ok = np.isfinite(sa) & np.isfinite(ct)
    if not ok.any():
        raise ValueError("ts_diagram: no level has both Absolute Salinity and Θ")
    pad_s = 0.1 * max(np.ptp(sa[ok]), 0.05)
    pad_t = 0.1 * max(np.ptp(ct[ok]), 0.5)
    sg = np.linspace(sa[ok].min() - pad_s, sa[ok].max() + pad_s, 120)
    tg = np.linspace(ct[ok].min() - pad_t, ct[ok].max() + pad_t, 120)
    sig = gsw.sigma0(*np.meshgrid(sg, tg))
    cs = ax.contour(sg, tg, sig, levels=levels, colors="0.6", linewidths=0.7)
    ax.clabel(cs, fmt="%.1f", fontsize=7)
    if color_by is not None and color_by in ds:
        c = np.asarray(ds[color_by].broadcast_like(ds["absolute_salinity"]).values, float)
        sc = ax.scatter(sa[ok], ct[ok], c=c[ok], s=8, cmap="viridis_r")
        unit = ds[color_by].attrs.get("units", "")
        ax.figure.colorbar(sc, ax=ax, label=f"{color_by} [{unit}]" if unit else color_by)
    else:
        ax.plot(sa.T if sa.ndim > 1 else sa, ct.T if ct.ndim > 1 else ct, ".", ms=3)
    ax.set_xlabel("Absolute Salinity S$_A$ [g kg$^{-1}$]")
    ax.set_ylabel("Conservative Temperature Θ [°C]")
    ax.set_title("T–S diagram, σ$_0$ contours [kg m$^{-3}$]", fontsize=10)
    return ax
