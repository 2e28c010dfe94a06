"""Chapter 7 (fig. 7.1–7.12): static, time-varying and recorded thermoclines."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from ctdkit.thesis.context import Context, base_config, times
from ctdkit.thesis.model import FigureSpec, Line, Panel, StepResult
from ctdkit.thesis.published import claim, measured, published_value

__all__ = ["CH7_CASTS", "real_casts", "static", "time_varying"]

#: Real casts replayed in chapter 7: (path, leg, z_bottom [m], label).
CH7_CASTS = (
    ("ctd/SBE19plus.cnv", "up", 22.0, "SBE 19plus, up"),
    ("ctd/SBE19plus.cnv", "down", 22.0, "SBE 19plus, down"),
    ("glider/p5420304.nc", "up", 100.0, "Seaglider SG542, up"),
    ("glider/p5420304.nc", "down", 100.0, "Seaglider SG542, down"),
)


def static(ctx: Context) -> StepResult:
    """Fig. 7.1–7.7: symmetric parabola, Gaussian, asymmetric parabola."""
    from ctdkit import datasets

    z = np.linspace(0.0, 30.0, 601)
    par, gau, asy = (datasets.analytic(n) for n in ("thesis-parabola", "gaussian", "asymmetric"))
    r_par = ctx.replay("thesis-parabola", base_config(), duration=2500.0)
    r_gau = ctx.replay("gaussian", base_config(a2=1.5, k_zeta=15.0), duration=2500.0)
    r_asy = ctx.replay("asymmetric", base_config(), duration=2500.0)

    def drop(p: Any) -> float:
        zm = float(p.z_max_gradient())
        return float(p.gradient(zm) - p.gradient(zm + 2.6))

    values = [
        published_value("fig_7_2.z_hat_maf", r_par.metrics.z_hat_maf_final),
        published_value("fig_7_2.gradient", r_par.metrics.gradient_final),
        published_value("fig_7_5.parabola_variation", drop(par)),
        published_value("fig_7_5.gaussian_variation", drop(gau)),
    ]
    for key, fig, r, p in (
        ("fig_7_4", "fig. 7.4", r_gau, gau),
        ("fig_7_7", "fig. 7.7", r_asy, asy),
    ):
        values += [
            measured(f"{key}.z_hat_maf", fig, "Ẑ_MAF at 2500 s", r.metrics.z_hat_maf_final, "m"),
            measured(
                f"{key}.z_true", fig, "true max-gradient depth", float(p.z_max_gradient()), "m"
            ),
            measured(f"{key}.gradient", fig, "gradient tracked", r.metrics.gradient_final, "°C/m"),
            claim(
                f"{key}.reached",
                fig,
                "the peak depth (±0.5 m) and value (±5 %) are reached",
                abs(r.metrics.z_hat_maf_final - float(p.z_max_gradient())) < 0.5
                and abs(r.metrics.gradient_final / float(p.max_gradient()) - 1) < 0.05,
            ),
        ]

    def shape(p: Any, label: str) -> Panel:
        return Panel(
            (Line(p.gradient(z), z, label),), "−dT/dz [°C/m]", "depth [m]", label, invert_y=True
        )

    zm = 15.0
    near = np.linspace(zm - 2.6, zm + 2.6, 105)
    figs = (
        FigureSpec("7.1", "parabola", "Parabolic gradient", (shape(par, "symmetric parabola"),)),
        FigureSpec("7.2", "parabola_replay", "ESC on the parabola (table 6.3)", replay=r_par),
        FigureSpec("7.3", "gaussian", "Gaussian gradient", (shape(gau, "Gaussian"),)),
        FigureSpec(
            "7.4", "gaussian_replay", "ESC on the Gaussian (A2 = 1.5, K_ζ = 15)", replay=r_gau
        ),
        FigureSpec(
            "7.5",
            "parabola_vs_gaussian",
            "Parabola vs Gaussian near the peak",
            (
                Panel(
                    (
                        Line(near, par.gradient(near), "parabola"),
                        Line(near, gau.gradient(near), "Gaussian"),
                    ),
                    "depth [m]",
                    "−dT/dz [°C/m]",
                    "±2.6 m around the peak",
                ),
            ),
        ),
        FigureSpec("7.6", "asymmetric", "Asymmetric parabola", (shape(asy, "asymmetric"),)),
        FigureSpec("7.7", "asymmetric_replay", "ESC on the asymmetric parabola", replay=r_asy),
    )
    return StepResult("static thermoclines (fig. 7.1–7.7)", "chapter7", figs, tuple(values))


def time_varying(ctx: Context) -> StepResult:
    """Fig. 7.8–7.10: the time-varying thermocline (eq. 7.1–7.5)."""
    from ctdkit import datasets

    prof = datasets.analytic("time-varying")
    r = ctx.replay("time-varying", base_config(), duration=3000.0)
    t = times(r)
    err = r.series["z_hat_maf"].values - r.series["z_true"].values
    gerr = r.series["y"].values - r.series["max_gradient_true"].values
    after = t >= 500.0
    z = np.linspace(0.0, 30.0, 601)
    values = [
        published_value("fig_7_9.t_follow", r.metrics.t_converge_s),
        measured(
            "fig_7_10.rms_depth_error_after_500",
            "fig. 7.10",
            "RMS Ẑ_MAF − z*(t) after 500 s",
            float(np.sqrt(np.mean(err[after] ** 2))),
            "m",
        ),
        claim(
            "fig_7_10.error_near_zero",
            "fig. 7.10",
            "after 500 s the depth error stays close to 0 (|error| < 1 m)",
            bool(np.max(np.abs(err[after])) < 1.0),
        ),
    ]
    figs = (
        FigureSpec(
            "7.8",
            "time_varying_profiles",
            "Gradient at 0, 1500 and 3000 s",
            (
                Panel(
                    tuple(
                        Line(prof.gradient(z, tt), z, f"t = {tt:.0f} s")
                        for tt in (0.0, 1500.0, 3000.0)
                    ),
                    "−dT/dz [°C/m]",
                    "depth [m]",
                    "",
                    invert_y=True,
                ),
            ),
        ),
        FigureSpec("7.9", "time_varying_replay", "ESC on the time-varying thermocline", replay=r),
        FigureSpec(
            "7.10",
            "time_varying_error",
            "Depth and gradient error",
            (
                Panel((Line(t, err, "Ẑ_MAF − z*(t)"),), "time [s]", "depth error [m]", ""),
                Panel(
                    (Line(t, gerr, "y − max gradient", "-", 0.5),),
                    "time [s]",
                    "gradient error [°C/m]",
                    "",
                ),
            ),
        ),
    )
    return StepResult("time-varying thermocline (fig. 7.8–7.10)", "chapter7", figs, tuple(values))


def real_casts(ctx: Context) -> StepResult:
    """Fig. 7.11–7.12: recorded casts standing in for the MARES casts."""
    from ctdkit.esc import make_field

    name = "real casts (fig. 7.11–7.12)"
    if ctx.data is None:
        return StepResult(
            name,
            "chapter7",
            skipped="no --data: the thesis's MARES casts are not "
            "available; pass --data ../shared/data to replay recorded casts",
        )
    figs, values = [], []
    for k, (path, leg, z_bottom, label) in enumerate(CH7_CASTS):
        cast = ctx.cast(path)
        if cast is None:
            continue
        cfg = base_config(a1=0.1, a2=1.25, k_zeta=3.0, z_bottom=z_bottom)
        truth = float(make_field(cast, cfg, leg=leg).z_true[0])
        start = float(np.clip(truth + 1.0, cfg.z_top, z_bottom))
        r = ctx.replay(cast, cfg, duration=2500.0, start_depth=start, leg=leg)
        m = r.metrics
        key = f"fig_7_11.{Path(path).stem.lower()}_{leg}"
        values += [
            measured(
                f"{key}.z_hat_maf",
                "fig. 7.11–7.12",
                f"Ẑ_MAF, {label}",
                m.z_hat_maf_final,
                "m",
                why="thesis (MARES, unavailable): 13 m up, 15 m down",
            ),
            measured(
                f"{key}.z_true",
                "fig. 7.11–7.12",
                f"binned max-gradient depth, {label}",
                m.z_true,
                "m",
            ),
            measured(
                f"{key}.gradient",
                "fig. 7.11–7.12",
                f"gradient tracked, {label}",
                m.gradient_final,
                "°C/m",
                why="thesis (MARES): 0.8 °C/m",
            ),
            claim(
                f"{key}.found",
                "fig. 7.11–7.12",
                f"the ESC settles within 1 m of the cast's max-gradient depth ({label})",
                abs(m.z_hat_maf_final - m.z_true) < 1.0,
            ),
        ]
        figs.append(
            FigureSpec(
                "7.11" if leg == "up" else "7.12",
                f"real_{k}_{leg}",
                f"ESC on a real cast: {label} (A1 = 0.1, A2 = 1.25, K_ζ = 3)",
                replay=r,
            )
        )
    return StepResult(name, "chapter7", tuple(figs), tuple(values))
