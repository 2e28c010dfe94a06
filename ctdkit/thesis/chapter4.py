"""Chapter 4 (fig. 4.4–4.8): gradients of an ideal and a recorded cast by the thesis's methods."""

from __future__ import annotations

from typing import Any

import numpy as np

from ctdkit.thesis.context import Context, gradient_panel
from ctdkit.thesis.model import FigureSpec, Panel, StepResult, Value
from ctdkit.thesis.published import claim, measured

__all__ = ["CH4_CAST", "CH4_MIN_DEPTH", "MA_WINDOWS", "gradients"]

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
        small = [peaks[w] for w in (40, 50, 60) if w in peaks]
        large = [peaks[w] for w in (10, 20, 30) if w in peaks]
        if small and large:
            values.append(
                claim(
                    f"fig_4_6.wide_windows_lower_peak_{tag}",
                    "fig. 4.6",
                    f"windows of 40–60 points give a lower peak than 10–30 ({label})",
                    max(small) < min(large),
                    why="peaks by window: "
                    + ", ".join(f"{w}: {v:.3f}" for w, v in peaks.items())
                    + " °C/m",
                )
            )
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
            err = {
                "first difference": abs(float(fd.max_gradient) - true_max),
                "1.6 m bins": abs(float(bg.max_gradient) - true_max),
                "two sensors": abs(float(two.max_gradient) - true_max),
            }
            values.append(
                claim(
                    "fig_4_8.two_sensors_beat_single",
                    "fig. 4.8",
                    "two sensors 1 m apart estimate the peak better than a single "
                    "sensor's first difference",
                    err["two sensors"] < err["first difference"],
                )
            )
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
