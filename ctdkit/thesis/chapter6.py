"""Chapter 6 (fig. 6.3–6.31, table 6.2): the ESC loop, its parameters, its energy."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ctdkit.thesis.context import Context, base_config, faster, ratio, t_converge, times, zhat_panel
from ctdkit.thesis.model import FigureSpec, Line, Panel, StepResult
from ctdkit.thesis.published import PUBLISHED, claim, measured, published_value

__all__ = ["esc_blocks", "maf_energy", "vehicle"]

_PHASE_WHY = (
    "the thesis's Φ = −31° is the lag of vehicle + HPF; in ctdkit's A1 sin(ωt − Φ) the sine "
    "that lags by 31° is phi = +31° (phi = −31° would add lead and slow the loop)"
)


# --------------------------------------------------------------------------- chapter 6
def _sine_fit(t: np.ndarray, x: np.ndarray, omega: float) -> tuple[float, float]:
    """Amplitude and phase [°] of the ω component of ``x(t)`` (least squares)."""
    design = np.column_stack([np.sin(omega * t), np.cos(omega * t), np.ones_like(t)])
    (a, b, _), *_ = np.linalg.lstsq(design, x, rcond=None)
    return math.hypot(a, b), math.degrees(math.atan2(b, a))


def _vehicle_run(ctx: Context, period: float, k_pid: float, duration: float = 120.0) -> Any:
    """The vehicle following Ẑ + A2 sin ωt with Ẑ held at 15 m (K_ζ = 0, flat field)."""
    cfg = base_config(omega=2 * math.pi / period, k_pid=k_pid, k_zeta=0.0)
    return ctx.replay("thesis-parabola", cfg, duration=duration, start_depth=15.0)


def _response(r: Any) -> tuple[float, float]:
    """(gain, phase [°]) of the vehicle depth relative to the reference, last 60 s."""
    t = times(r)
    keep = t >= t[-1] - 60.0
    om = r.config.omega
    ga, pa = _sine_fit(t[keep], r.series["z"].values[keep], om)
    gr, pr = _sine_fit(t[keep], r.series["zref"].values[keep], om)
    return ga / gr, (pa - pr + 180.0) % 360.0 - 180.0


def vehicle(ctx: Context) -> StepResult:
    """Fig. 6.3–6.7, eq. 6.7–6.9: test profile, vehicle response, high-pass filter."""
    from ctdkit import datasets
    from ctdkit.esc import closed_loop_phase, highpass_response

    runs = {
        (p, k): _vehicle_run(ctx, p, k) for p, k in ((10, 1.0), (20, 1.0), (30, 1.0), (30, 5.0))
    }
    resp = {k: _response(r) for k, r in runs.items()}

    def tz(run: Any, label: str) -> tuple[Line, Line]:
        return (
            Line(times(run), run.series["zref"].values, f"reference {label}", "--", 1.0),
            Line(times(run), run.series["z"].values, f"depth {label}"),
        )

    w = np.logspace(-3, 1, 300)
    phase = {kp: [closed_loop_phase(kp, x) for x in w] for kp in (5.0, 25.0)}
    om = 2 * math.pi / 30
    hp = {
        lbl: highpass_response(w, om / d) for lbl, d in (("ω_h = ω/10", 10), ("ω_h = ω/100", 100))
    }
    phi_g = closed_loop_phase(25.0, 0.2094)
    phi_h = float(np.degrees(np.angle(highpass_response(0.2094, 0.02094))))
    values = [
        published_value("eq_6_7.phase_kp25", phi_g),
        published_value("sec_6_3_2.phase_kp5_T20", closed_loop_phase(5.0, 2 * math.pi / 20)),
        published_value("eq_6_8.phase_hpf", phi_h),
        published_value("eq_6_9.phase_total", phi_g + phi_h),
        measured(
            "fig_6_4.gain_kp5_T10",
            "fig. 6.4",
            "vehicle gain |Z/Zref|, Kp = 5, T = 10 s",
            resp[(10, 1.0)][0],
        ),
        measured(
            "fig_6_4.phase_kp5_T10",
            "fig. 6.4",
            "vehicle phase (simulated), Kp = 5, T = 10 s",
            resp[(10, 1.0)][1],
            "°",
        ),
        measured(
            "fig_6_5.phase_kp5_T20_simulated",
            "fig. 6.5",
            "vehicle phase (simulated), Kp = 5, T = 20 s",
            resp[(20, 1.0)][1],
            "°",
        ),
        measured(
            "fig_6_5.phase_kp5_T30_simulated",
            "fig. 6.5",
            "vehicle phase (simulated), Kp = 5, T = 30 s",
            resp[(30, 1.0)][1],
            "°",
        ),
        measured(
            "fig_6_6.phase_kp25_T30_simulated",
            "fig. 6.6",
            "vehicle phase (simulated), Kp = 25, T = 30 s",
            resp[(30, 5.0)][1],
            "°",
        ),
        claim(
            "fig_6_5.T30_less_lag_than_T20",
            "fig. 6.5",
            "T = 30 s lags less than T = 20 s (Kp = 5)",
            abs(resp[(30, 1.0)][1]) < abs(resp[(20, 1.0)][1]),
        ),
    ]
    par = datasets.analytic("thesis-parabola")
    zz = np.linspace(0.0, 30.0, 301)
    figs = (
        FigureSpec(
            "6.3",
            "test_profile",
            "Gradient and temperature of the ESC test profile (eq. 6.2–6.3)",
            (
                Panel(
                    (Line(par.gradient(zz), zz, "eq. 6.2"),),
                    "−dT/dz [°C/m]",
                    "depth [m]",
                    "gradient",
                    invert_y=True,
                ),
                Panel(
                    (Line(par.temperature(zz), zz, "eq. 6.3"),),
                    "temperature [°C]",
                    "depth [m]",
                    "temperature",
                    invert_y=True,
                ),
            ),
        ),
        FigureSpec(
            "6.4",
            "vehicle_T10",
            "Feedback response for T = 10 s (Kp = 5)",
            (Panel(tz(runs[(10, 1.0)], ""), "time [s]", "depth [m]", "", invert_y=True),),
        ),
        FigureSpec(
            "6.5",
            "vehicle_T20_T30",
            "Sinusoidal references, T = 20 s and 30 s (Kp = 5)",
            (
                Panel(
                    tz(runs[(20, 1.0)], "T = 20 s"),
                    "time [s]",
                    "depth [m]",
                    "T = 20 s",
                    invert_y=True,
                ),
                Panel(
                    tz(runs[(30, 1.0)], "T = 30 s"),
                    "time [s]",
                    "depth [m]",
                    "T = 30 s",
                    invert_y=True,
                ),
            ),
        ),
        FigureSpec(
            "6.6",
            "controller_gain",
            "Influence of Kp in the position controller",
            (
                Panel(
                    tz(runs[(30, 1.0)], "Kp = 5") + tz(runs[(30, 5.0)], "Kp = 25")[1:],
                    "time [s]",
                    "depth [m]",
                    "T = 30 s",
                    invert_y=True,
                ),
                Panel(
                    tuple(Line(w, phase[kp], f"Kp = {kp:g}") for kp in phase),
                    "ω [rad/s]",
                    "phase of Z/Zref [°]",
                    "Bode phase",
                    logx=True,
                ),
            ),
        ),
        FigureSpec(
            "6.7",
            "highpass_bode",
            "Bode diagram of the high-pass filter (ω = 2π/30)",
            (
                Panel(
                    tuple(Line(w, 20 * np.log10(np.abs(h)), lbl) for lbl, h in hp.items()),
                    "ω [rad/s]",
                    "gain [dB]",
                    "",
                    logx=True,
                ),
                Panel(
                    tuple(Line(w, np.degrees(np.angle(h)), lbl) for lbl, h in hp.items()),
                    "ω [rad/s]",
                    "phase [°]",
                    "",
                    logx=True,
                ),
            ),
        ),
    )
    return StepResult(
        "test profile, vehicle response and high-pass filter (fig. 6.3–6.7)",
        "chapter6",
        figs,
        tuple(values),
    )


def esc_blocks(ctx: Context) -> StepResult:
    """Fig. 6.8–6.23: the ESC blocks and parameters on the thesis parabola."""
    par, dur = "thesis-parabola", 4000.0
    base = base_config()
    om = base.omega

    def run(**changes: Any) -> Any:
        return ctx.replay(par, base.replace(**changes), duration=dur)

    ref = run()
    hp100 = run(omega_h=om / 100)
    left = ctx.replay(par, base, duration=300.0)
    right = ctx.replay(par, base, duration=300.0, start_depth=20.0)
    slow_cfg = base_config(k_pid=1.0, omega=2 * math.pi / 20)
    phi0 = ctx.replay(par, slow_cfg, duration=dur)
    phi31 = ctx.replay(par, slow_cfg.replace(phi=math.radians(31.0)), duration=dur)
    w3, w13 = run(omega=3 * om), run(omega=om / 3)
    a1_1, a1_01 = run(a1=1.0), run(a1=0.1)
    half, both = run(a1=0.25, k_zeta=20.0), run(a1=1.0, k_zeta=20.0)
    a2_02, a2_2 = run(a2=0.2), run(a2=2.0)
    scheme2 = run(a1=0.25, a2=2.0)
    limit = run(a1=2.75, a2=2.75)

    def first_mean_xi(r: Any) -> float:
        # after the high-pass start-up transient (its state starts at 0): periods 2 and 3
        t = times(r)
        keep = (t >= base.period) & (t < 3 * base.period)
        return float(np.mean(r.series["xi"].values[keep]))

    def overshoot(r: Any) -> float:
        zh = r.series["z_hat"].values
        return float(zh.max() - r.metrics.z_true)

    def excursion(r: Any) -> float:
        t, z = times(r), r.series["z"].values
        last = z[t >= t[-1] - 200.0]
        return float(last.max() - last.min())

    tc = {
        k: t_converge(r)
        for k, r in {
            "ref": ref,
            "hp100": hp100,
            "phi0": phi0,
            "phi31": phi31,
            "w3": w3,
            "w13": w13,
            "a1_1": a1_1,
            "a1_01": a1_01,
            "both": both,
            "a2_02": a2_02,
            "a2_2": a2_2,
            "scheme2": scheme2,
        }.items()
    }
    diff_half = float(np.max(np.abs(half.series["z_hat"].values - ref.series["z_hat"].values)))
    values = [
        measured(
            "fig_6_31.t_converge",
            "fig. 6.9",
            "convergence time, table 6.3 (ω_h = ω/10)",
            tc["ref"],
            "s",
        ),
        claim(
            "fig_6_9.wh10_faster",
            "fig. 6.9",
            "ω_h = ω/10 converges faster than ω/100",
            faster(tc["ref"], tc["hp100"]),
        ),
        claim(
            "fig_6_11.left_positive",
            "fig. 6.11",
            "left of the optimum the demodulated product is positive and Ẑ increases",
            first_mean_xi(left) > 0 and left.series["z_hat"].values[-1] > base.z_top,
        ),
        claim(
            "fig_6_12.right_negative",
            "fig. 6.12",
            "right of the optimum the product is negative and Ẑ decreases",
            first_mean_xi(right) < 0 and right.series["z_hat"].values[-1] < 20.0,
            why="judged over periods 2–3: the high-pass filter starts from 0, so its start-up "
            "transient first pushes Ẑ deeper (to ≈ 24.8 m) before it turns back",
        ),
        measured(
            "fig_6_13.t_converge_phi0",
            "fig. 6.13",
            "convergence time, Φ = 0 (Kp = 5, T = 20 s)",
            tc["phi0"],
            "s",
        ),
        measured(
            "fig_6_13.t_converge_phi31",
            "fig. 6.13",
            "convergence time, Φ = −31° (ctdkit phi = +31°)",
            tc["phi31"],
            "s",
            why=_PHASE_WHY,
        ),
        claim(
            "fig_6_13.phi31_faster",
            "fig. 6.13",
            "Φ = −31° reaches the steady state faster than Φ = 0 (Kp = 5, T = 20 s)",
            faster(tc["phi31"], tc["phi0"]),
            why=_PHASE_WHY,
        ),
        claim(
            "fig_6_14.3w_slower",
            "fig. 6.14",
            "ω = 3·ω_ESC converges more slowly",
            faster(tc["ref"], tc["w3"]),
        ),
        measured(
            "fig_6_15.overshoot_w",
            "fig. 6.15",
            "Ẑ overshoot beyond 15 m, ω_ESC",
            overshoot(ref),
            "m",
        ),
        measured(
            "fig_6_15.overshoot_w3",
            "fig. 6.15",
            "Ẑ overshoot beyond 15 m, ω_ESC/3",
            overshoot(w13),
            "m",
        ),
        claim(
            "fig_6_15.w_third_oscillates",
            "fig. 6.15",
            "ω = ω_ESC/3 oscillates more",
            overshoot(w13) > overshoot(ref),
        ),
        claim(
            "fig_6_16.a1_1_faster",
            "fig. 6.16",
            "A1 = 1 converges faster than 0.5",
            faster(tc["a1_1"], tc["ref"]),
        ),
        published_value("fig_6_16.speedup_a1_x2", ratio(tc["ref"], tc["a1_1"])),
        claim(
            "fig_6_17.a1_01_slower",
            "fig. 6.17",
            "A1 = 0.1 converges more slowly",
            faster(tc["ref"], tc["a1_01"]),
        ),
        published_value("fig_6_18.max_diff_a1_half_kzeta_x2", diff_half),
        claim(
            "fig_6_18.both_up_faster",
            "fig. 6.18",
            "A1 and K_ζ both doubled is faster",
            faster(tc["both"], tc["ref"]),
        ),
        claim(
            "fig_6_19.a2_02_slower",
            "fig. 6.19",
            "A2 = 0.2 converges more slowly",
            faster(tc["ref"], tc["a2_02"]),
        ),
        claim(
            "fig_6_20.a2_2_faster",
            "fig. 6.20",
            "A2 = 2 converges faster",
            faster(tc["a2_2"], tc["ref"]),
        ),
        published_value("fig_6_20.speedup_a2_x2", ratio(tc["ref"], tc["a2_2"])),
        measured(
            "fig_6_21.t_converge_scheme2",
            "fig. 6.21",
            "convergence time, A1 = 0.25, A2 = 2",
            tc["scheme2"],
            "s",
        ),
        claim(
            "fig_6_21.same_time",
            "fig. 6.21",
            "(A1, A2) = (0.5, 1) and (0.25, 2) converge at about the same time (±20 %)",
            tc["ref"] is not None
            and tc["scheme2"] is not None
            and abs(tc["scheme2"] - tc["ref"]) <= 0.2 * tc["ref"],
        ),
        measured(
            "fig_6_21.excursion_scheme1",
            "fig. 6.21",
            "vertical excursion, A2 = 1",
            excursion(ref),
            "m",
        ),
        measured(
            "fig_6_21.excursion_scheme2",
            "fig. 6.21",
            "vertical excursion, A2 = 2",
            excursion(scheme2),
            "m",
        ),
        measured(
            "fig_6_23.final_error",
            "fig. 6.23",
            "final |Ẑ_MAF − 15 m|, A1 = A2 = 2.75",
            abs(limit.metrics.z_hat_maf_final - limit.metrics.z_true),
            "m",
        ),
    ]
    t_l = times(left)
    sine = base.a1 * np.sin(om * t_l)
    demod = lambda r, title: Panel(  # noqa: E731
        (
            Line(times(r), r.series["hpf"].values, "HPF output"),
            Line(
                times(r),
                sine * float(np.max(np.abs(r.series["hpf"].values))) / base.a1,
                "A1 sin ωt (scaled)",
                "--",
                0.8,
            ),
            Line(times(r), r.series["xi"].values, "product ξ", "-", 0.8),
        ),
        "time [s]",
        "[°C/m]",
        title,
    )
    figs = (
        FigureSpec(
            "6.8",
            "highpass_response",
            "High-pass filter output for two cut-offs",
            (
                Panel(
                    (
                        Line(times(ref), ref.series["hpf"].values, "ω_h = ω/10", "-", 0.6),
                        Line(times(hp100), hp100.series["hpf"].values, "ω_h = ω/100", "-", 0.6),
                    ),
                    "time [s]",
                    "HPF output [°C/m]",
                    "",
                ),
            ),
        ),
        FigureSpec(
            "6.9",
            "highpass_zhat",
            "Ẑ for two high-pass cut-offs",
            (zhat_panel([("ω_h = ω/10", ref), ("ω_h = ω/100", hp100)], ""),),
        ),
        FigureSpec(
            "6.11",
            "left_of_optimum",
            "Start left of the optimum (z_top)",
            (
                demod(left, "(a) demodulation"),
                zhat_panel([("Ẑ", left)], "(b) integration"),
            ),
        ),
        FigureSpec(
            "6.12",
            "right_of_optimum",
            "Start right of the optimum (20 m)",
            (
                demod(right, "(a) demodulation"),
                zhat_panel([("Ẑ", right)], "(b) integration"),
            ),
        ),
        FigureSpec(
            "6.13",
            "phase",
            "Φ = 0° vs Φ = −31° (Kp = 5, T = 20 s)",
            (zhat_panel([("Φ = 0°", phi0), ("Φ = −31° (phi = +31°)", phi31)], ""),),
        ),
        FigureSpec("6.14", "omega_x3", "ω vs 3ω", (zhat_panel([("ω", ref), ("3ω", w3)], ""),)),
        FigureSpec(
            "6.15", "omega_third", "ω vs ω/3", (zhat_panel([("ω", ref), ("ω/3", w13)], ""),)
        ),
        FigureSpec(
            "6.16",
            "a1_1",
            "A1 = 1 vs 0.5",
            (zhat_panel([("A1 = 0.5", ref), ("A1 = 1", a1_1)], ""),),
        ),
        FigureSpec(
            "6.17",
            "a1_01",
            "A1 = 0.1 vs 0.5",
            (zhat_panel([("A1 = 0.5", ref), ("A1 = 0.1", a1_01)], ""),),
        ),
        FigureSpec(
            "6.18",
            "a1_kzeta",
            "A1 and K_ζ trade one for one",
            (
                zhat_panel(
                    [
                        ("A1 = 0.5, K_ζ = 10", ref),
                        ("A1 = 0.25, K_ζ = 20", half),
                        ("A1 = 1, K_ζ = 20", both),
                    ],
                    "",
                ),
            ),
        ),
        FigureSpec(
            "6.19",
            "a2_02",
            "A2 = 0.2 vs 1",
            (zhat_panel([("A2 = 1", ref), ("A2 = 0.2", a2_02)], ""),),
        ),
        FigureSpec(
            "6.20", "a2_2", "A2 = 2 vs 1", (zhat_panel([("A2 = 1", ref), ("A2 = 2", a2_2)], ""),)
        ),
        FigureSpec(
            "6.21",
            "amplitudes",
            "Physical meaning of A1 and A2",
            (
                Panel(
                    (
                        Line(times(ref), ref.series["z"].values, "z, A1 = 0.5, A2 = 1", "-", 0.6),
                        Line(
                            times(scheme2),
                            scheme2.series["z"].values,
                            "z, A1 = 0.25, A2 = 2",
                            "-",
                            0.6,
                        ),
                        Line(times(ref), ref.series["z_true"].values, "max-gradient depth", "k--"),
                    ),
                    "time [s]",
                    "vehicle depth [m]",
                    "",
                    invert_y=True,
                ),
            ),
        ),
        FigureSpec(
            "6.23",
            "stability_limit",
            "A1 = A2 = 2.75 (stability limit)",
            (zhat_panel([("A1 = A2 = 2.75", limit)], ""),),
        ),
    )
    return StepResult("ESC blocks and parameters (fig. 6.8–6.23)", "chapter6", figs, tuple(values))


def maf_energy(ctx: Context) -> StepResult:
    """Fig. 6.25–6.26 (moving-average filter), 6.28 (T100 power), table 6.2 / fig. 6.30, 6.31."""
    from ctdkit.esc import ESCConfig, batch_replay, power
    from ctdkit.esc.energy import T100_MAX_THRUST, load_t100_table

    force = np.linspace(-T100_MAX_THRUST[1], T100_MAX_THRUST[0], 301)
    t100 = [Line(force, power(force), "least-squares cubic (forward / reverse)")]
    table_path = None if ctx.data is None else ctx.data / "t100" / "t100_data.csv"
    if table_path is not None and table_path.exists():
        _, thrust, watts = load_t100_table(table_path)
        t100.append(Line(thrust, watts, "T100 chart (12 V)", "k.", 1.0))

    ref = ctx.replay("thesis-parabola", base_config(), duration=2500.0)
    t = times(ref)
    err = ref.series["z_hat"].values - ref.series["z_true"].values
    err_maf = ref.series["z_hat_maf"].values - ref.series["z_true"].values
    last = t >= t[-1] - 200.0
    sse, sse_maf = float(np.mean(np.abs(err[last]))), float(np.mean(np.abs(err_maf[last])))
    periods = (90.0, 30.0, 10.0)
    batch = batch_replay(
        "thesis-parabola",
        {"omega": [2 * math.pi / p for p in periods]},
        ESCConfig(),
        duration=2500.0,
        progress=False,
    )
    energy = batch["energy_J"].values
    cross = batch["crossings"].values
    rows = [
        {"T_s": p, "omega": 2 * math.pi / p, "energy_J": float(e), "crossings": int(c)}
        for p, e, c in zip(periods, energy, cross, strict=True)
    ]
    slope = float(np.polyfit(np.log(cross), np.log(energy), 1)[0])
    values = [
        measured(
            "fig_6_26.error_zhat", "fig. 6.26", "mean |Ẑ − 15 m| over the last 200 s", sse, "m"
        ),
        measured(
            "fig_6_26.error_zhat_maf",
            "fig. 6.26",
            "mean |Ẑ_MAF − 15 m| over the last 200 s",
            sse_maf,
            "m",
        ),
        claim(
            "fig_6_26.maf_reduces_error",
            "fig. 6.26",
            "the moving-average filter reduces the steady-state error",
            sse_maf < sse,
        ),
    ]
    for p, row in zip(periods, rows, strict=True):
        values.append(published_value(f"table_6_2.energy_T{p:.0f}", row["energy_J"]))
        values.append(published_value(f"table_6_2.crossings_T{p:.0f}", row["crossings"]))
    values += [
        published_value("table_6_2.energy_ratio_10_30", float(energy[2] / energy[1])),
        published_value("fig_6_30.loglog_exponent", slope),
        claim(
            "table_6_2.energy_rises_with_omega",
            "table 6.2",
            "energy and crossings rise with ω",
            bool(np.all(np.diff(energy) > 0) and np.all(np.diff(cross) > 0)),
        ),
        published_value("fig_6_31.z_hat_maf", ref.metrics.z_hat_maf_final),
        published_value("fig_6_31.gradient", ref.metrics.gradient_final),
    ]
    thesis_e = [PUBLISHED[f"table_6_2.energy_T{p:.0f}"][2] for p in periods]
    thesis_c = [PUBLISHED[f"table_6_2.crossings_T{p:.0f}"][2] for p in periods]
    figs = (
        FigureSpec(
            "6.25",
            "maf_error",
            "Depth error with the moving-average filter",
            (
                Panel(
                    (Line(t, err, "Ẑ − z*", "-", 0.6), Line(t, err_maf, "Ẑ_MAF − z*")),
                    "time [s]",
                    "depth error [m]",
                    "",
                ),
            ),
        ),
        FigureSpec(
            "6.26",
            "maf_error_last200",
            "Depth error, last 200 s",
            (
                Panel(
                    (
                        Line(t[last], err[last], "Ẑ − z*", "-", 0.8),
                        Line(t[last], err_maf[last], "Ẑ_MAF − z*"),
                    ),
                    "time [s]",
                    "depth error [m]",
                    "",
                ),
            ),
        ),
        FigureSpec(
            "6.28",
            "t100_power",
            "Power of one T100 thruster as a function of thrust",
            (Panel(tuple(t100), "thrust [N] (negative: reverse)", "power [W]", ""),),
        ),
        FigureSpec(
            "6.30",
            "energy_crossings",
            "Crossings of the max-gradient depth vs energy",
            (
                Panel(
                    (
                        Line(cross, energy, "ctdkit", "o-"),
                        Line(thesis_c, thesis_e, "thesis table 6.2", "s--"),
                    ),
                    "crossings",
                    "energy [J]",
                    "2500 s, T = 90, 30, 10 s",
                ),
            ),
        ),
        FigureSpec("6.31", "replay", "ESC simulation, table 6.3 parameters", replay=ref),
    )
    return StepResult(
        "moving-average filter, energy, final scheme (fig. 6.25–6.31, table 6.2)",
        "chapter6",
        figs,
        tuple(values),
        {"table_6_2": rows},
    )
