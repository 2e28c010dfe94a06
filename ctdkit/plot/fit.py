"""Plot a thermocline fit: the cast, the fitted T(z) and the gradient, layers shaded."""

from __future__ import annotations

from typing import Any

import numpy as np

from ctdkit.fit import ThermoclineFit

__all__ = ["plot_thermocline_fit"]

_LAYERS = (
    ("mixed layer", "#cfe8ff"),
    ("thermocline", "#ffe0b3"),
    ("deep layer", "#dde8d5"),
)


#: Median level spacing [m] below which the gradient panel shows the 1 m-binned gradient
#: (the reference of ``rmse_column`` and of the column targets): the first differences
#: of a 24 Hz cast are ±tens of °C/m of noise.
DENSE_SPACING = 0.5


def _data_gradient(z: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, str]:
    """The data's gradient to draw: 1 m bins for a dense cast, else first differences."""
    from ctdkit.gradient import bin_gradient, first_difference

    if np.median(np.diff(z)) < DENSE_SPACING:
        res, label = bin_gradient(z, t, 1.0), "data, 1 m bins"
    else:
        res, label = first_difference(z, t), "data"
    return np.asarray(res.depth), np.asarray(res.gradient), label


def plot_thermocline_fit(
    depth: Any,
    temperature: Any,
    fit: ThermoclineFit,
    *,
    axes: Any = None,
    title: str | None = None,
) -> np.ndarray:
    """Draw a cast with its fitted thermocline model (like thesis fig. 2.3 / 4.1).

    Left: the measured temperature and the fitted T(z); middle: the gradient
    G = −dT/dz of the data (of 1 m bins when the levels are closer than
    :data:`DENSE_SPACING`, as ``rmse_column`` bins them) and the model's
    gradient; right: the residuals (data − model) of the levels the model
    describes.  The model is drawn over the depths it was fitted to
    (``fit.depth_range``: the column, or the window of the peak fit), not
    beyond.  The mixed layer, thermocline (``z_top`` … ``z_bottom``) and deep
    layer are shaded and the depth of the maximum gradient is marked.  Levels
    above a column the fit started below (a cold surface layer,
    :func:`~ctdkit.thermocline.batch.cold_surface`) stay in view, drawn as
    open circles.

    Parameters
    ----------
    depth, temperature : array_like
        The cast [m], [°C] (1-D).
    fit : ThermoclineFit
        A single-cast result of :func:`ctdkit.fit_thermocline`.
    axes : sequence of three matplotlib Axes, optional
        Where to draw; a new figure when None.
    title : str, optional
        Figure title.

    Returns
    -------
    numpy.ndarray of matplotlib.axes.Axes
        The three panels.

    Examples
    --------
    >>> from ctdkit import datasets, fit_thermocline
    >>> ds = datasets.load("tanh")
    >>> ax = plot_thermocline_fit(ds.depth, ds.temperature, fit_thermocline(ds, model="tanh"))
    >>> ax.shape
    (3,)
    """
    import matplotlib.pyplot as plt

    if fit.is_batch:
        raise ValueError("plot_thermocline_fit draws one cast; select one cast of the batch")
    z = np.asarray(depth, dtype=float).ravel()
    t = np.asarray(temperature, dtype=float).ravel()
    ok = np.isfinite(z) & np.isfinite(t)
    z, t = z[ok], t[ok]
    order = np.argsort(z)
    z, t = z[order], t[order]
    if axes is None:
        _, axes = plt.subplots(
            1, 3, sharey=True, figsize=(10, 6), layout="constrained", width_ratios=(3, 3, 2)
        )
    axes = np.asarray(axes).ravel()
    ax_t, ax_g, ax_r = axes[0], axes[1], axes[2]
    top, bottom = fit.params.get("z_top", np.nan), fit.params.get("z_bottom", np.nan)
    zlo, zhi = (z.min(), z.max()) if z.size else (0.0, 1.0)
    # the model is drawn over the depths it describes (the column it was fitted to)
    dlo, dhi = (float(d) for d in fit.depth_range)
    if fit.success and np.isfinite(dlo) and np.isfinite(dhi):
        mlo, mhi = max(dlo, zlo), min(dhi, zhi)
        pad = 0.1 * (mhi - mlo)
        # a column fit describes the cast from its top: levels it left out above it (a
        # cold surface layer, named in the message) stay in view; a peak window is cropped
        zlo, zhi = (zlo if fit.column else max(zlo, mlo - pad)), min(zhi, mhi + pad)
    else:
        mlo, mhi = zlo, zhi
    keep = (z >= zlo) & (z <= zhi)
    z, t = z[keep], t[keep]
    zz = np.linspace(mlo, mhi, 500)
    bounds = (zlo, top, bottom, zhi)
    for ax in axes:
        if np.isfinite(top) and np.isfinite(bottom):
            for (label, color), lo, hi in zip(_LAYERS, bounds[:-1], bounds[1:], strict=True):
                ax.axhspan(lo, hi, color=color, alpha=0.7, lw=0, label=label)
        zm = fit.params.get("z_max_gradient", np.nan)
        if np.isfinite(zm):
            ax.axhline(zm, color="crimson", lw=1, ls="--", label="max gradient")
    ax_t.plot(t, z, ".", ms=3, color="0.3", label="data")
    left = None
    if fit.success and fit.column and (z < mlo).any():
        (left,) = ax_t.plot(t[z < mlo], z[z < mlo], "o", ms=4, mfc="none", color="0.3")
    if z.size > 1:
        gz, g, glabel = _data_gradient(z, t)
        ax_g.plot(g, gz, ".", ms=3, color="0.3", label=glabel)
    if fit.success:
        ax_t.plot(fit.predict(zz), zz, color="C0", lw=2, label=f"{fit.model} fit")
        ax_g.plot(fit.gradient(zz), zz, color="C0", lw=2, label=f"{fit.model} fit")
        inside = (z >= mlo) & (z <= mhi)
        ax_r.plot(t[inside] - fit.predict(z[inside]), z[inside], ".", ms=3, color="0.3")
    ax_r.axvline(0.0, color="C0", lw=1)
    ax_t.set_xlabel("Temperature [°C]")
    ax_t.set_ylabel("Depth [m]")
    ax_g.set_xlabel("Gradient −dT/dz [°C/m]")
    ax_r.set_xlabel("Data − model [°C]")
    ax_t.set_ylim(zhi, zlo)
    if z.size > 1 and np.isfinite(g).any():
        # the panel spans the data's gradient and the model's, not a few extreme steps
        lo, hi = np.nanpercentile(g, [0.5, 99.5])
        if fit.success:
            gm = fit.gradient(zz)
            lo, hi = min(lo, np.nanmin(gm)), max(hi, np.nanmax(gm))
        pad = 0.08 * max(hi - lo, 1e-3)
        ax_g.set_xlim(lo - pad, hi + pad)
    handles, labels = ax_g.get_legend_handles_labels()
    if left is not None:  # the levels left out of the column: in the temperature panel
        handles.append(left)
        labels.append("left out of the column")
    ax_g.legend(handles, labels, loc="lower right", fontsize="small")
    if fit.success:
        msg = f"RMSE {fit.rmse:.3f} °C over {fit.n} levels"
        if np.isfinite(fit.rmse_column):
            msg += f"; {fit.rmse_column:.3f} °C vs the 1 m bins"
    else:
        msg = f"failed: {fit.message}"
    ax_t.set_title(msg if len(msg) < 70 else msg[:67] + "...", fontsize="small", loc="left")
    if title:
        ax_t.figure.suptitle(title)
    return axes
