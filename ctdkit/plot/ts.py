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
    robust: bool = True,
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
    robust : bool, default True
        Limit the axes to the 2–98 percentiles of S_A and Θ (plus 15 %), so
        a few wild samples (a raw cast's bottom, deck spikes) do not squash the
        water masses; the number of points left outside is written on the plot.
        False shows every point.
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
    q = (2.0, 98.0) if robust else (0.0, 100.0)
    slo, shi = np.percentile(sa[ok], q)
    tlo, thi = np.percentile(ct[ok], q)
    pad_s, pad_t = 0.15 * max(shi - slo, 0.05), 0.15 * max(thi - tlo, 0.5)
    sg = np.linspace(slo - pad_s, shi + pad_s, 120)
    tg = np.linspace(tlo - pad_t, thi + pad_t, 120)
    outside = ok & ((sa < sg[0]) | (sa > sg[-1]) | (ct < tg[0]) | (ct > tg[-1]))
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
    ax.set_xlim(sg[0], sg[-1])
    ax.set_ylim(tg[0], tg[-1])
    if outside.any():
        ax.text(
            0.02,
            0.02,
            f"{int(outside.sum())} points outside the axes (robust=False shows them)",
            transform=ax.transAxes,
            fontsize=7,
            color="0.3",
        )
    ax.set_xlabel("Absolute Salinity S$_A$ [g kg$^{-1}$]")
    ax.set_ylabel("Conservative Temperature Θ [°C]")
    ax.set_title("T–S diagram, σ$_0$ contours [kg m$^{-3}$]", fontsize=10)
    return ax
