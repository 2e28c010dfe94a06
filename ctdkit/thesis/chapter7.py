"""Chapter 7 (fig. 7.1–7.12): static, time-varying and recorded thermoclines."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from ctdkit.thesis.context import (
    Context,
    base_config,
    faster,
    final_scheme,
    gradient_time,
    settle_time,
    t_converge,
    times,
)
from ctdkit.thesis.model import FigureSpec, Line, Panel, StepResult
from ctdkit.thesis.published import entry, measured

__all__ = [
    "CH7_CASTS",
    "FOLLOW_TOLERANCES",
    "REAL_START_DEPTH",
    "real_casts",
    "static",
    "time_varying",
]

#: Tolerances [m] whose follow times fig. 7.9's cause reports (0.5 m: the metric's).
FOLLOW_TOLERANCES = (0.5, 0.75, 1.0)
#: Depth where the real-cast missions start, as the thesis (§7.3) [m].
REAL_START_DEPTH = 15.0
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
    r_par = final_scheme(ctx)  # fig. 7.2 is fig. 6.31's run (§7.1.1: table 6.3 unchanged)
    r_sym = ctx.replay("thesis-parabola", base_config(), duration=2500.0)
    r_gau = ctx.replay("gaussian", base_config(a2=1.5, k_zeta=15.0), duration=2500.0)
    r_asy = ctx.replay("asymmetric", base_config(), duration=2500.0)

    def drop(p: Any) -> float:
        zm = float(p.z_max_gradient())
        return float(p.gradient(zm) - p.gradient(zm + 2.6))

    def reach(r: Any) -> tuple[float | None, float | None]:
        return gradient_time(r), t_converge(r)

    tg_par, tz_par = reach(r_par)
    tg_gau, tz_gau = reach(r_gau)
    top = float(r_gau.config.z_top)
    zz = np.linspace(top, top + 15.0, 15001)
    rise = np.flatnonzero(gau.gradient(zz) - gau.gradient(top) >= 0.005)
    values = [
        entry(
            "fig_7_2.gradient_before_depth",
            tg_par is not None and tz_par is not None and tg_par < tz_par,
            tg=tg_par,
            tz=tz_par,
        ),
        entry("sec_7_1_2.gaussian_5m", float(zz[rise[0]] - top) if rise.size else None),
        entry(
            "fig_7_4.same_time",
            tg_gau is not None
            and tz_gau is not None
            and abs(tg_gau - tz_gau) < r_gau.config.period,
            tg=tg_gau,
            tz=tz_gau,
        ),
        entry("fig_7_5.parabola_variation", drop(par)),
        entry("fig_7_5.gaussian_variation", drop(gau)),
    ]
    for key, r, p in (("fig_7_4", r_gau, gau), ("fig_7_7", r_asy, asy)):
        m, z0, g0 = r.metrics, float(p.z_max_gradient()), float(p.max_gradient())
        values.append(
            entry(
                f"{key}.reached",
                abs(m.z_hat_maf_final - z0) < 0.5 and abs(m.gradient_final / g0 - 1) < 0.05,
                z=m.z_hat_maf_final,
                z0=z0,
                g=m.gradient_final,
                g0=g0,
            )
        )
    t_asy, t_sym = t_converge(r_asy), t_converge(r_sym)
    t, zm = times(r_asy), r_asy.series["z_hat_maf"].values
    z0 = float(asy.z_max_gradient())
    t2, t8, tb = (
        float(t[np.argmax(zm >= d)]) if (zm >= d).any() else np.nan for d in (2.0, 8.0, z0 - 0.5)
    )
    fast, slow = 6.0 / (t8 - t2), (z0 - 0.5 - 8.0) / (tb - t8)
    values += [
        entry("sec_7_1_3.faster_than_symmetric", faster(t_asy, t_sym), tasym=t_asy, tsym=t_sym),
        entry("sec_7_1_3.slows_beyond_8m", bool(slow < fast), fast=fast, slow=slow),
    ]

    def shape(p: Any, label: str) -> Panel:
        return Panel(
            (Line(p.gradient(z), z, label),), "−dT/dz [°C/m]", "depth [m]", label, invert_y=True
        )

    zm = 15.0
    near = np.linspace(zm - 2.6, zm + 2.6, 105)
    figs = (
        FigureSpec("7.1", "parabola", "Parabolic gradient", (shape(par, "symmetric parabola"),)),
        FigureSpec("7.2", "parabola_replay", "ESC on the parabola (fig. 6.31's run)", replay=r_par),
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
    steady = np.abs(err[t >= 1000.0])

    def sign_changes(e: Any) -> int:
        side = np.sign(e)
        return int(np.sum(side[1:] != side[:-1]))

    n_cross = sign_changes(err[after])
    follow = {d: settle_time(t, err, d) or float("nan") for d in FOLLOW_TOLERANCES}
    n_raw = sign_changes(r.series["z_hat"].values[after] - r.series["z_true"].values[after])
    z = np.linspace(0.0, 30.0, 601)
    values = [
        entry(
            "fig_7_9.t_follow",
            settle_time(t, err, 0.5),
            lag=f"|error| {np.percentile(steady, 5):.2f}–{np.percentile(steady, 95):.2f} m "
            "(5–95 %) after 1000 s",
            follow=", ".join(f"{follow[d]:.0f} s within {d:g} m" for d in follow),
        ),
        measured(
            "fig_7_10.rms_depth_error_after_500",
            "fig. 7.10",
            "RMS Ẑ_MAF − z*(t) after 500 s",
            float(np.sqrt(np.mean(err[after] ** 2))),
            "m",
        ),
        entry(
            "fig_7_10.error_near_zero",
            bool(np.max(np.abs(err[after])) < 1.0),
            err=float(np.max(np.abs(err[after]))),
        ),
        entry("fig_7_10.crosses_solution", 1 <= n_cross <= 10, n=n_cross, raw=n_raw),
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
    name = "real casts (fig. 7.11–7.12)"
    if ctx.data is None:
        return StepResult(
            name,
            "chapter7",
            skipped="no --data: the thesis's MARES casts are not "
            "available; pass --data ../shared/data to replay recorded casts",
        )
    figs, values = [], []
    stand_in: dict[str, Any] = {}
    for k, (path, leg, z_bottom, label) in enumerate(CH7_CASTS):
        cast = ctx.cast(path)
        if cast is None:
            continue
        cfg = base_config(a1=0.1, a2=1.25, k_zeta=3.0, z_bottom=z_bottom)
        r = ctx.replay(cast, cfg, duration=2500.0, start_depth=REAL_START_DEPTH, leg=leg)
        m = r.metrics
        near = ctx.replay(
            cast, cfg, duration=2500.0, start_depth=min(m.z_true + 1.0, z_bottom), leg=leg
        )
        key = f"fig_7_11.{Path(path).stem.lower()}_{leg}"
        stand_in.setdefault(leg, (label, m))
        values += [
            measured(
                f"{key}.z_hat_maf", "fig. 7.11–7.12", f"Ẑ_MAF, {label}", m.z_hat_maf_final, "m"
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
            ),
            entry(
                "fig_7_11.found",
                abs(m.z_hat_maf_final - m.z_true) < 1.0,
                as_key=f"{key}.found",
                label=label,
                z=m.z_hat_maf_final,
                z0=m.z_true,
                g=m.gradient_final,
                z_near=near.metrics.z_hat_maf_final,
            ),
        ]
        figs.append(
            FigureSpec(
                "7.11" if leg == "up" else "7.12",
                f"real_{k}_{leg}",
                f"ESC on a real cast: {label} (A1 = 0.1, A2 = 1.25, K_ζ = 3, start 15 m)",
                replay=r,
            )
        )
    if {"up", "down"} <= set(stand_in):
        (lab_up, up), (lab_down, down) = stand_in["up"], stand_in["down"]
        both = f"{lab_up} {up.gradient_final:.3f}, {lab_down} {down.gradient_final:.3f} °C/m"
        values += [
            entry(
                "sec_7_3.gradient",
                0.5 * (up.gradient_final + down.gradient_final),
                stand_in=f"mean of {both}",
            ),
            entry("sec_7_3.depth_up", up.z_hat_maf_final, stand_in=lab_up),
            entry("sec_7_3.depth_down", down.z_hat_maf_final, stand_in=lab_down),
        ]
    return StepResult(name, "chapter7", tuple(figs), tuple(values))
