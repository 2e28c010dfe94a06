"""Chapter 4 (fig. 4.4–4.8): gradients of an ideal and a recorded cast by the thesis's methods."""

from __future__ import annotations

from typing import Any

import numpy as np

from ctdkit.thesis.context import Context, gradient_panel
from ctdkit.thesis.model import FigureSpec, Panel, StepResult, Value
from ctdkit.thesis.published import entry, measured

__all__ = [
    "CH4_CAST",
    "CH4_MIN_DEPTH",
    "MA_WINDOWS",
    "dispersion_band",
    "gradients",
    "half_peak_bottom",
    "max_change",
]

#: Real casts standing in for MARES SET: (path under --data, leg, label).
CH4_CAST = ("ctd/SBE19plus.cnv", "up", "SBE 19plus cast (up leg, below 1 m)")
#: Samples shallower than this are dropped from the real cast of chapter 4 [m].
CH4_MIN_DEPTH = 1.0
#: Moving-average windows of fig. 4.6 [points].
MA_WINDOWS = (10, 20, 30, 40, 50, 60)


def _ideal_cast(ctx: Context) -> tuple[np.ndarray, np.ndarray, Any]:
    """The ideal logistic profile sampled upward every 0.15 m with eq. 5.4 noise."""
    from ctdkit import datasets
    from ctdkit.spacing import GradientNoise

    p = datasets.analytic("logistic")
    z = np.round(np.arange(30.0, -1e-9, -0.15), 6)
    dtdz = -p.gradient(z)
    noise = GradientNoise().field(np.random.default_rng(ctx.seed), dtdz, 1)[0]
    return z, p.temperature(z) + noise, p


def gradients(ctx: Context) -> StepResult:
    """Fig. 4.4–4.8: first difference, despike, moving average, 1.6 m bins, two sensors."""
    import ctdkit

    z_i, t_i, prof = _ideal_cast(ctx)
    casts = [("ideal (logistic + eq. 5.4 noise)", z_i, t_i)]
    real = ctx.cast(CH4_CAST[0], CH4_CAST[1])
    if real is not None:
        z_r, t_r = real["depth"].values, real["temperature"].values
        below = z_r >= CH4_MIN_DEPTH  # the surface soak (sensor in air / at the surface)
        casts.append((CH4_CAST[2], z_r[below], t_r[below]))
    figs: dict[str, list[Panel]] = {k: [] for k in ("4.4", "4.5", "4.6", "4.7", "4.8")}
    values: list[Value] = []
    for k, (label, z, t) in enumerate(casts):
        tag = "ideal" if k == 0 else "real"
        fd = ctdkit.first_difference(z, t)
        figs["4.4"].append(gradient_panel([("first difference", fd)], label))
        flagged = ctdkit.despike(ctdkit.make_profile(depth=z, temperature=t))
        good = flagged["qc_flag"].values == 0
        zc, tc = z[good], t[good]
        fdc = ctdkit.first_difference(zc, tc)
        figs["4.5"].append(gradient_panel([("despiked first difference", fdc)], label))
        ma = {w: ctdkit.moving_average_gradient(zc, tc, w) for w in MA_WINDOWS if w < zc.size}
        figs["4.6"].append(gradient_panel([(f"{w} points", g) for w, g in ma.items()], label))
        bg = ctdkit.bin_gradient(zc, tc, 1.6)
        figs["4.7"].append(gradient_panel([("1.6 m bins", bg)], label))
        order = np.argsort(zc)
        rec = ctdkit.simulate_vehicle(
            (zc[order], tc[order]),
            2,
            1.0,
            log_period=0.15,
            start_depth=float(zc.max()),
            end_depth=float(zc.min()),
        )
        sl = rec.slopes()
        two = ctdkit.GradientResult(depth=sl.depth, gradient=sl.gradient, method="two sensors")
        figs["4.8"].append(gradient_panel([("two sensors 1 m apart", two)], label))
        values += [
            measured(
                f"fig_4_5.flagged_{tag}",
                "fig. 4.5",
                f"samples flagged by despike, {label}",
                int((~good).sum()),
            ),
            measured(
                f"fig_4_4.max_first_difference_{tag}",
                "fig. 4.4",
                f"max first-difference gradient, {label}",
                float(fd.max_gradient),
                "°C/m",
            ),
            measured(
                f"fig_4_7.max_bin_{tag}",
                "fig. 4.7",
                f"max 1.6 m bin gradient, {label}",
                float(bg.max_gradient),
                "°C/m",
            ),
            measured(
                f"fig_4_8.max_two_sensor_{tag}",
                "fig. 4.8",
                f"max two-sensor gradient, {label}",
                float(two.max_gradient),
                "°C/m",
            ),
            measured(
                f"fig_4_8.z_max_two_sensor_{tag}",
                "fig. 4.8",
                f"depth of the max two-sensor gradient, {label}",
                float(two.z_max_gradient),
                "m",
            ),
        ]
        peaks = {w: float(g.max_gradient) for w, g in ma.items()}
        bottoms = {w: half_peak_bottom(g.depth, g.gradient) for w, g in ma.items()}
        wide, narrow = [w for w in (40, 50, 60) if w in ma], [w for w in (10, 20, 30) if w in ma]
        if wide and narrow:
            peak_txt = ", ".join(f"{w}: {v:.3f}" for w, v in peaks.items()) + " °C/m"
            bottom_txt = ", ".join(f"{w}: {v:.1f}" for w, v in bottoms.items()) + " m"
            lower = max(peaks[w] for w in wide) < min(peaks[w] for w in narrow)
            deeper = min(bottoms[w] for w in wide) > max(bottoms[w] for w in narrow)
            values += [
                entry(f"fig_4_6.wide_windows_lower_peak_{tag}", lower, peaks=peak_txt),
                entry(f"fig_4_6.wide_windows_deeper_bottom_{tag}", deeper, bottoms=bottom_txt),
            ]
            if k == 1:
                bottom = float(np.mean([bottoms[w] for w in wide]))
                values.append(entry("fig_4_6.bottom_18m", bottom, bottoms=bottom_txt))
        if k == 1:
            values.append(entry("sec_4_2_1.max_variation", max_change(zc, tc, 5.0) / 5.0))
        if k == 0:
            true_max = float(prof.max_gradient())
            values.append(
                measured(
                    "fig_4_4.true_max_ideal",
                    "fig. 4.4",
                    "true max gradient of the ideal profile",
                    true_max,
                    "°C/m",
                )
            )
            single = abs(float(fd.max_gradient) - true_max)
            pair = abs(float(two.max_gradient) - true_max)
            lo, hi = dispersion_band(fd.depth, fd.gradient, 1.0)
            values += [
                entry("fig_4_8.two_sensors_beat_single", pair < single, two=pair, single=single),
                entry(
                    "fig_4_4.dispersion_band",
                    lo >= 12.0 and hi <= 20.5,
                    band=f"{lo:.1f}–{hi:.1f} m",
                ),
                entry("fig_4_4.layers_0_12_5_and_20_30", None),
            ]
    if real is None:
        skipped_note = "real cast panels skipped: no --data (the thesis's MARES SET is unavailable)"
    else:
        skipped_note = None
    titles = {
        "4.4": ("first_difference", "First-order derivative using a single sensor"),
        "4.5": ("despiked", "Pre-processing (despike: 0.5 °C, 0.5 m, 2 °C/m)"),
        "4.6": ("moving_average", "Moving-average filter of the first difference"),
        "4.7": ("bin_gradient", "Gradient over 1.6 m depth bins"),
        "4.8": ("two_sensors", "Gradient from two sensors 1 m apart"),
    }
    specs = tuple(FigureSpec(n, titles[n][0], titles[n][1], tuple(p)) for n, p in figs.items())
    return StepResult(
        "gradients (fig. 4.4–4.8)", "chapter4", specs, tuple(values), skipped=skipped_note
    )


def half_peak_bottom(depth: Any, gradient: Any) -> float:
    """Deepest depth below the peak reached before the gradient falls under half the peak [m].

    The "bottom of the thermocline" a smoothed gradient suggests (fig. 4.6).

    Examples
    --------
    >>> half_peak_bottom([10, 11, 12, 13, 14], [0.1, 1.0, 0.6, 0.4, 0.1])
    12.0
    """
    z, g = np.asarray(depth, dtype=float), np.asarray(gradient, dtype=float)
    order = np.argsort(z)
    z, g = z[order], g[order]
    i = int(np.nanargmax(g))
    below = ~(g[i:] >= 0.5 * g[i])  # NaN counts as below
    n = int(np.argmax(below)) if below.any() else below.size
    return float(z[i + max(n, 1) - 1])


def dispersion_band(depth: Any, gradient: Any, window: float) -> tuple[float, float]:
    """Shallowest and deepest depth where the running std of ``gradient`` exceeds half its maximum.

    The running standard deviation is taken over ``window`` metres of
    samples (fig. 4.4: where the first difference disperses).

    Examples
    --------
    >>> z = np.arange(0.0, 30.0, 0.15)
    >>> g = np.where((z > 12) & (z < 18), np.cos(40 * z), 0.0)
    >>> lo, hi = dispersion_band(z, g, 1.0)
    >>> 11.5 < lo < 12.5 and 17.5 < hi < 18.5
    True
    """
    z, g = np.asarray(depth, dtype=float), np.asarray(gradient, dtype=float)
    order = np.argsort(z)
    z, g = z[order], g[order]
    step = float(np.median(np.diff(z)))
    n = max(3, int(round(window / step)))
    kernel = np.ones(n) / n
    mean = np.convolve(g, kernel, mode="same")
    std = np.sqrt(np.maximum(np.convolve(g * g, kernel, mode="same") - mean**2, 0.0))
    inside = z[std > 0.5 * std.max()]
    return float(inside.min()), float(inside.max())


def max_change(depth: Any, temperature: Any, over: float) -> float:
    """Largest temperature change over any ``over`` metres of a cast [°C] (§4.2.1).

    Examples
    --------
    >>> max_change([0, 5, 10, 15], [20, 19, 16, 15.5], 5.0)
    3.0
    """
    z, t = np.asarray(depth, dtype=float), np.asarray(temperature, dtype=float)
    order = np.argsort(z)
    z, t = z[order], t[order]
    ok = z + over <= z[-1]
    return float(np.max(np.abs(t[ok] - np.interp(z[ok] + over, z, t))))
