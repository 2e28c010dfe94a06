"""Plots of an ESC replay (thesis fig. 6.31 / 7.2)."""

from __future__ import annotations

from typing import Any

import numpy as np

from ctdkit.plot._save import short_name

__all__ = ["plot_replay", "plot_replay_section"]


def plot_replay(result: Any, axes: Any = None) -> Any:
    """Draw a replay: temperature profile, depth/Ẑ/Ẑ_MAF vs time, measured vs true gradient.

    A time-varying field (a yo-yo log, a thermistor chain) is drawn as a
    section instead (:func:`plot_replay_section`).

    Parameters
    ----------
    result : ctdkit.esc.ReplayResult
        The output of :func:`ctdkit.esc.replay`.
    axes : array of 3 matplotlib Axes, optional
        Where to draw; a new figure when None.

    Returns
    -------
    numpy.ndarray of Axes
        ``[profile, depth, gradient]``.

    Examples
    --------
    >>> from ctdkit.esc import ESCConfig, replay
    >>> r = replay("thesis-parabola", ESCConfig(dt=0.01), duration=100)
    >>> plot_replay(r).shape
    (3,)
    """
    import matplotlib.pyplot as plt

    if result.field.time_varying:
        return plot_replay_section(result, axes)
    if axes is None:
        fig = plt.figure(figsize=(11, 6.5), layout="constrained")
        grid = fig.add_gridspec(2, 3)
        axes = np.array(
            [
                fig.add_subplot(grid[:, 0]),
                fig.add_subplot(grid[0, 1:]),
                fig.add_subplot(grid[1, 1:]),
            ]
        )
    ax_p, ax_z, ax_g = np.asarray(axes).ravel()[:3]
    s, f = result.series, result.field
    t = s["time"].values
    cfg = result.config
    z = f.depth[(f.depth >= cfg.z_top - cfg.dist) & (f.depth <= cfg.z_bottom + cfg.dist)]
    ax_p.plot(f(z, float(t[-1])), z, color="C0")
    ax_p.axhline(result.metrics.z_true, color="k", ls=":", lw=1, label="max gradient")
    ax_p.set(xlabel="temperature [°C]", ylabel="depth [m]", title=short_name(f.name))
    ax_p.invert_yaxis()
    ax_p.legend(loc="lower right", fontsize="small")
    ax_z.plot(t, s["z"], lw=0.6, color="0.6", label="z (vehicle)")
    ax_z.plot(t, s["z_hat"], lw=1, color="C1", label="Ẑ")
    ax_z.plot(t, s["z_hat_maf"], lw=1.5, color="C3", label="Ẑ_MAF")
    ax_z.plot(t, s["z_true"], lw=1, color="k", ls="--", label="true max-gradient depth")
    ax_z.set(ylabel="depth [m]", title="depth tracking")
    ax_z.invert_yaxis()
    ax_z.legend(loc="lower right", fontsize="small", ncol=2)
    ax_g.plot(t, s["y"], lw=0.6, color="C0", label="measured y")
    ax_g.plot(t, s["max_gradient_true"], lw=1, color="k", ls="--", label="true maximum")
    ax_g.set(xlabel="time [s]", ylabel="gradient −dT/dz [°C/m]")
    ax_g.legend(loc="lower right", fontsize="small")
    return np.asarray([ax_p, ax_z, ax_g])


def _time_axis(t: np.ndarray) -> tuple[np.ndarray, str]:
    span = float(t[-1] - t[0]) if t.size else 0.0
    if span > 3 * 86400:
        return t / 86400.0, "replay time [d]"
    if span > 3 * 3600:
        return t / 3600.0, "replay time [h]"
    return t, "replay time [s]"


def plot_replay_section(result: Any, axes: Any = None) -> Any:
    """Section of a time-varying replay: T(z, t) as colour with the vehicle track on top.

    The vehicle depth (thin), Ẑ_MAF and the true depth of the maximum gradient
    are drawn over the temperature section; a second panel shows the measured
    and the true maximum gradient.  Times are replay times (a record replayed
    ``time_scale`` times faster is labelled so in the title).

    Parameters
    ----------
    result : ctdkit.esc.ReplayResult
        A replay of a time-varying field.
    axes : array of 2 matplotlib Axes, optional
        Where to draw; a new figure when None.

    Returns
    -------
    numpy.ndarray of Axes
        ``[section, gradient]``.

    Examples
    --------
    >>> from ctdkit.esc import ESCConfig, replay
    >>> r = replay("time-varying", ESCConfig(dt=0.01), duration=300, start_depth=12.0)
    >>> plot_replay_section(r).shape
    (2,)
    """
    import matplotlib.pyplot as plt

    if axes is None:
        fig, axes = plt.subplots(
            2, 1, figsize=(11, 7), sharex=True, layout="constrained", height_ratios=(3, 1)
        )
    ax_s, ax_g = np.asarray(axes).ravel()[:2]
    s, f, cfg = result.series, result.field, result.config
    t = s["time"].values
    tt, label = _time_axis(t)
    scale = tt[-1] / t[-1] if t[-1] > 0 else 1.0
    inside = (f.depth >= cfg.z_top - cfg.dist - 1) & (f.depth <= cfg.z_bottom + cfg.dist + 1)
    z = f.depth[inside]
    times = f.times[(f.times >= t[0]) & (f.times <= t[-1])]
    times = times[:: max(1, -(-times.size // 300))]  # at most 300 columns: a screen's worth
    grid_t = np.unique(np.r_[t[0], times, t[-1]])
    zz, tg = np.meshgrid(z, grid_t)
    temp = f(zz, tg)
    mesh = ax_s.pcolormesh(grid_t * scale, z, temp.T, shading="nearest", cmap="RdYlBu_r")
    plt.colorbar(mesh, ax=ax_s, label="temperature [°C]", pad=0.01)
    step = max(1, t.size // 20000)
    ax_s.plot(
        tt[::step], s["z"].values[::step], lw=0.3, color="0.3", alpha=0.6, label="vehicle depth"
    )
    ax_s.plot(tt, s["z_hat_maf"], lw=1.5, color="m", label="Ẑ_MAF")
    ax_s.plot(tt, s["z_true"], lw=1.2, color="k", ls="--", label="true max-gradient depth")
    ax_s.set(ylabel="depth [m]", ylim=(float(z[-1]), float(z[0])))
    ax_s.set_title(short_name(f.name), fontsize="medium")
    ax_s.legend(loc="lower left", fontsize="small", ncol=3)
    ax_g.plot(tt[::step], s["y"].values[::step], lw=0.5, color="C0", label="measured y")
    ax_g.plot(tt, s["max_gradient_true"], lw=1, color="k", ls="--", label="true maximum")
    ax_g.set(xlabel=label, ylabel="−dT/dz [°C/m]")
    ax_g.legend(loc="upper right", fontsize="small")
    return np.asarray([ax_s, ax_g])
