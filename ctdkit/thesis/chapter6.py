"""Chapter 6 (fig. 6.3–6.31, table 6.2): the ESC loop, its parameters, its energy."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ctdkit.thesis.context import (
    THESIS_NOISE,
    Context,
    base_config,
    faster,
    final_scheme,
    ratio,
    settle_time,
    t_converge,
    times,
    zhat_panel,
)
from ctdkit.thesis.model import FigureSpec, Line, Panel, StepResult
from ctdkit.thesis.published import PUBLISHED, entry, measured

__all__ = [
    "LIMIT_AMPLITUDES",
    "PHI_DEGREES",
    "STEADY_WINDOW",
    "esc_blocks",
    "maf_energy",
    "settling_time",
    "vehicle",
]

#: Φ of fig. 6.13 and §6.3.2 [°, lag]: ctdkit's phi = +Φ in A1 sin(ωt − phi).
PHI_DEGREES = (0, 10, 20, 31)
#: A1 = A2 of fig. 6.23 (the thesis's stability limit first) and beyond it.
LIMIT_AMPLITUDES = (2.75, 3.5, 5.0, 7.5, 10.0)
#: Final part of each table 6.2 mission counted as steady state [s] (20, 60, 180 periods).
STEADY_WINDOW = 1800.0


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


def settling_time(kp: float, tolerance: float = 0.02, dt: float = 0.01) -> float:
    """2 % settling time of a 1 m reference step through :class:`ctdkit.esc.VehicleModel` [s].

    Examples
    --------
    >>> round(settling_time(5.0), 1)   # Kp = 5: first order, k = 0.086·5, ln(50)/k
    9.1
    """
    from ctdkit.esc import VehicleModel

    model = VehicleModel(kp, dt)
    x = model.initial_state(0.0)
    z = np.empty(int(round(60.0 / dt)))
    for i in range(z.size):
        x = model.step(x, 1.0)
        z[i] = x[0]
    outside = np.flatnonzero(np.abs(z - 1.0) > tolerance)
    return 0.0 if outside.size == 0 else float((outside[-1] + 1) * dt)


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
    g10, p10 = resp[(10, 1.0)]
    (g20, p20), (g30, p30), (_, p30_25) = resp[(20, 1.0)], resp[(30, 1.0)], resp[(30, 5.0)]
    values = [
        entry("sec_6_1.settling_kp5", settling_time(5.0)),
        entry("fig_6_4.attenuated_T10", g10 < 1 / math.sqrt(2), gain=g10, phase=p10),
        entry(
            "fig_6_5.T20_more_lag_and_attenuation",
            p20 < p30 and g20 < g30,
            g20=g20,
            p20=p20,
            g30=g30,
            p30=p30,
        ),
        entry("fig_6_6.kp25_less_lag", abs(p30_25) < abs(p30), p5=p30, p25=p30_25),
        entry("eq_6_7.phase_kp25", phi_g),
        entry("sec_6_3_2.phase_kp5_T20", closed_loop_phase(5.0, 2 * math.pi / 20)),
        entry("eq_6_8.phase_hpf", phi_h),
        entry("eq_6_9.phase_total", phi_g + phi_h),
        measured(
            "fig_6_4.gain_kp5_T10", "fig. 6.4", "vehicle gain |Z/Zref|, Kp = 5, T = 10 s", g10
        ),
        measured("fig_6_4.phase_kp5_T10", "fig. 6.4", "vehicle phase, Kp = 5, T = 10 s", p10, "°"),
        measured("fig_6_5.phase_kp5_T20", "fig. 6.5", "vehicle phase, Kp = 5, T = 20 s", p20, "°"),
        measured("fig_6_5.phase_kp5_T30", "fig. 6.5", "vehicle phase, Kp = 5, T = 30 s", p30, "°"),
        measured(
            "fig_6_6.phase_kp25_T30", "fig. 6.6", "vehicle phase, Kp = 25, T = 30 s", p30_25, "°"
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
    # fig. 6.10: open loop, the offset held (K_ζ = 0), the sine not clipped at the surface
    open_cfg = base_config(k_zeta=0.0, z_top=-1.5)
    left = ctx.replay(par, open_cfg, duration=300.0, start_depth=0.0)
    right = ctx.replay(par, open_cfg, duration=300.0, start_depth=20.0)
    slow_cfg = base_config(k_pid=1.0, omega=2 * math.pi / 20)
    phis = {
        deg: ctx.replay(par, slow_cfg.replace(phi=math.radians(deg)), duration=dur)
        for deg in PHI_DEGREES
    }
    w3, w13 = run(omega=3 * om), run(omega=om / 3)
    a1_1, a1_01 = run(a1=1.0), run(a1=0.1)
    half, both, both_down = (
        run(a1=0.25, k_zeta=20.0),
        run(a1=1.0, k_zeta=20.0),
        run(a1=0.25, k_zeta=5.0),
    )
    a2_02, a2_2 = run(a2=0.2), run(a2=2.0)
    scheme2 = run(a1=0.25, a2=2.0)
    limits = {a: run(a1=a, a2=a) for a in LIMIT_AMPLITUDES}

    def overshoot(r: Any) -> float:
        return float(r.series["z_hat"].values.max() - r.metrics.z_true)

    def swing(r: Any, var: str = "z") -> float:
        # peak-to-peak of a series over the last 200 s
        t, z = times(r), r.series[var].values
        last = z[t >= t[-1] - 200.0]
        return float(last.max() - last.min())

    def hpf_settled(r: Any) -> float:
        # the period-mean of the HPF output: its start-up offset decays with 1/ω_h
        t, h = times(r), r.series["hpf"].values
        n = max(1, int(round(r.config.period / float(t[1] - t[0]))))
        pm = np.abs(np.convolve(h, np.ones(n) / n, mode="valid"))
        return float(t[n - 1 + np.flatnonzero(pm > 0.1 * pm.max())[-1]])

    def demodulation(r: Any) -> dict[str, float]:
        t = times(r)
        keep = t >= 60.0
        om_r = r.config.omega
        _, ph = _sine_fit(t[keep], r.series["hpf"].values[keep], om_r)
        _, ps = _sine_fit(t[keep], np.sin(om_r * t[keep]), om_r)
        xi = r.series["xi"].values[keep]
        return {
            "phase": (ph - ps + 180.0) % 360.0 - 180.0,
            "mean": float(np.mean(xi)),
            "integral": float(np.sum(xi) * (t[1] - t[0])),
        }

    tc = {
        k: t_converge(r)
        for k, r in {
            "ref": ref,
            "hp100": hp100,
            "w3": w3,
            "w13": w13,
            "a1_1": a1_1,
            "a1_01": a1_01,
            "both": both,
            "both_down": both_down,
            "a2_02": a2_02,
            "a2_2": a2_2,
            "scheme2": scheme2,
        }.items()
    }
    t_phi = {deg: t_converge(r) for deg, r in phis.items()}
    t_lim = {a: t_converge(r) for a, r in limits.items()}
    dl, dr = demodulation(left), demodulation(right)
    t_phi_ok = [t for t in t_phi.values() if t is not None]
    phi_spread = len(t_phi_ok) == len(t_phi) and max(t_phi_ok) <= 1.5 * min(t_phi_ok)
    diff_half = float(np.max(np.abs(half.series["z_hat"].values - ref.series["z_hat"].values)))
    values = [
        measured("fig_6_9.t_converge", "fig. 6.9", "convergence time, table 6.3", tc["ref"], "s"),
        entry(
            "fig_6_8.wh100_slower",
            hpf_settled(hp100) > hpf_settled(ref),
            t10=hpf_settled(ref),
            t100=hpf_settled(hp100),
        ),
        entry(
            "fig_6_9.wh10_faster", faster(tc["ref"], tc["hp100"]), t10=tc["ref"], t100=tc["hp100"]
        ),
        entry(
            "fig_6_9.wh10_less_oscillation",
            overshoot(ref) < overshoot(hp100),
            o10=overshoot(ref),
            o100=overshoot(hp100),
        ),
        entry(
            "fig_6_11.left_positive",
            abs(dl["phase"]) < 90 and dl["mean"] > 0 and dl["integral"] > 0,
            phase=dl["phase"],
            mean=dl["mean"],
            integral=dl["integral"],
        ),
        entry(
            "fig_6_12.right_negative",
            abs(dr["phase"]) > 90 and dr["mean"] < 0 and dr["integral"] < 0,
            phase=dr["phase"],
            mean=dr["mean"],
            integral=dr["integral"],
        ),
        entry("fig_6_13.phi31_faster", faster(t_phi[31], t_phi[0]), t0=t_phi[0], t31=t_phi[31]),
        entry(
            "sec_6_3_2.phi_minimum_impact",
            phi_spread,
            times=", ".join(f"{t:.1f} (Φ = −{d}°)" for d, t in t_phi.items() if t is not None),
        ),
        entry("fig_6_14.3w_slower", faster(tc["ref"], tc["w3"]), t1=tc["ref"], t3=tc["w3"]),
        entry(
            "fig_6_15.w_third_oscillates",
            overshoot(w13) > overshoot(ref),
            o1=overshoot(ref),
            o3=overshoot(w13),
        ),
        entry("fig_6_15.w_third_slower", faster(tc["ref"], tc["w13"]), t1=tc["ref"], t3=tc["w13"]),
        entry("fig_6_16.a1_1_faster", faster(tc["a1_1"], tc["ref"])),
        entry("fig_6_16.speedup_a1_x2", ratio(tc["ref"], tc["a1_1"])),
        entry("fig_6_17.a1_01_slower", faster(tc["ref"], tc["a1_01"])),
        entry(
            "fig_6_17.slowdown_a1_x5",
            ratio(tc["a1_01"], tc["ref"]),
            t05=tc["ref"],
            t01=tc["a1_01"],
        ),
        entry("fig_6_18.a1_kzeta_trade", diff_half),
        entry("fig_6_18.both_up_faster", faster(tc["both"], tc["ref"])),
        entry("fig_6_18.both_down_slower", faster(tc["ref"], tc["both_down"])),
        entry("fig_6_19.a2_02_slower", faster(tc["ref"], tc["a2_02"])),
        entry(
            "fig_6_19.slowdown_a2_x5",
            ratio(tc["a2_02"], tc["ref"]),
            t1=tc["ref"],
            t02=tc["a2_02"],
        ),
        entry("fig_6_20.a2_2_faster", faster(tc["a2_2"], tc["ref"])),
        entry("fig_6_20.speedup_a2_x2", ratio(tc["ref"], tc["a2_2"])),
        entry("sec_6_4_2.travel_a2_2", swing(scheme2), travel1=swing(ref)),
        entry(
            "fig_6_21.same_time",
            ratio(tc["scheme2"], tc["ref"]),
            t1=tc["ref"],
            t2=tc["scheme2"],
        ),
        entry(
            "fig_6_21.a2_more_energy",
            scheme2.metrics.energy_J > ref.metrics.energy_J,
            e1=ref.metrics.energy_J,
            e2=scheme2.metrics.energy_J,
        ),
        entry(
            "fig_6_23.stability_limit",
            t_lim[LIMIT_AMPLITUDES[0]] is not None
            and all(t_lim[a] is None for a in LIMIT_AMPLITUDES[1:]),
            times=", ".join(
                f"{a:g}: " + ("never" if t is None else f"{t:.1f} s") for a, t in t_lim.items()
            ),
            ripple=", ".join(f"{a:g}: {swing(r, 'z_hat'):.1f} m" for a, r in limits.items()),
        ),
    ]
    sine = base.a1 * np.sin(om * times(left))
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

    def integral(r: Any, title: str) -> Panel:
        t = times(r)
        return Panel(
            (Line(t, np.cumsum(r.series["xi"].values) * (t[1] - t[0]), "∫ξ dt (open loop)"),),
            "time [s]",
            "integral of the product [°C/m·s]",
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
            "Left of the optimum: offset 0 m, open loop (fig. 6.10)",
            (
                demod(left, "(a) demodulation"),
                integral(left, "(b) integration"),
            ),
        ),
        FigureSpec(
            "6.12",
            "right_of_optimum",
            "Right of the optimum: offset 20 m, open loop (fig. 6.10)",
            (
                demod(right, "(a) demodulation"),
                integral(right, "(b) integration"),
            ),
        ),
        FigureSpec(
            "6.13",
            "phase",
            "Φ = 0° to −31° (Kp = 5, T = 20 s; ctdkit phi = +Φ lag)",
            (zhat_panel([(f"Φ = −{d}°", r) for d, r in phis.items()], ""),),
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
            "A1 = A2 = 2.75 (thesis: stability limit) and larger",
            (
                zhat_panel(
                    [(f"A1 = A2 = {a:g}", r) for a, r in limits.items()], "K_ζ = 10", "z_hat_maf"
                ),
            ),
        ),
    )
    return StepResult("ESC blocks and parameters (fig. 6.8–6.23)", "chapter6", figs, tuple(values))


def _energy_run(ctx: Context, period: float, noise: float, chart: Any) -> dict[str, Any]:
    """One mission of table 6.2 at Δt = 1 ms: energy, crossings, and the causes of a difference.

    ``idle_J`` is the energy of the power at zero thrust (the curve's intercepts)
    over the mission; ``linear_chart_J`` the energy with the T100 chart linearly
    interpolated instead of ctdkit's curve (None without the chart); both are
    means over the 10 ms record times the duration.
    """
    from ctdkit.esc import power
    from ctdkit.esc.energy_table import table_6_2_mission

    r = table_6_2_mission(period, noise, rng=ctx.seed, record_dt=0.01)
    t, f = times(r), r.series["F"].values
    side = np.sign(r.series["z"].values - r.series["z_true"].values)
    last = t >= t[-1] - STEADY_WINDOW
    idle = float(np.mean(power(np.sign(f) * 1e-9)) * 2500.0)
    lin = None if chart is None else float(np.mean(np.interp(f, *chart)) * 2500.0)
    return {
        "energy_J": r.metrics.energy_J,
        "crossings": r.metrics.crossings,
        "steady_crossings": int(np.sum(side[last][1:] != side[last][:-1])),
        "idle_J": idle,
        "linear_chart_J": lin,
    }


def maf_energy(ctx: Context) -> StepResult:
    """Fig. 6.25–6.26 (moving-average filter), 6.28 (T100 power), table 6.2 / fig. 6.30, 6.31."""
    from ctdkit.esc import power
    from ctdkit.esc.energy import T100_MAX_THRUST, load_t100_table

    force = np.linspace(-T100_MAX_THRUST[1], T100_MAX_THRUST[0], 301)
    t100 = [Line(force, power(force), "ctdkit's curve (least-squares cubic, forward / reverse)")]
    table_path = None if ctx.data is None else ctx.data / "t100" / "t100_data.csv"
    chart = None
    if table_path is not None and table_path.exists():
        _, thrust, watts = load_t100_table(table_path)
        order = np.argsort(thrust)
        chart = (thrust[order], watts[order])
        t100.append(Line(thrust, watts, "T100 chart (12 V)", "k.", 1.0))

    ref = ctx.replay("thesis-parabola", base_config(), duration=2500.0)
    t = times(ref)
    err = ref.series["z_hat"].values - ref.series["z_true"].values
    err_maf = ref.series["z_hat_maf"].values - ref.series["z_true"].values
    last = t >= t[-1] - 200.0
    sse, sse_maf = float(np.mean(np.abs(err[last]))), float(np.mean(np.abs(err_maf[last])))
    t_raw, t_maf = settle_time(t, err, 0.5), settle_time(t, err_maf, 0.5)
    periods = (90.0, 30.0, 10.0)
    noisy = [_energy_run(ctx, p, THESIS_NOISE, chart) for p in periods]
    clean = [_energy_run(ctx, p, 0.0, chart) for p in periods]
    energy = np.array([m["energy_J"] for m in noisy])
    cross = np.array([m["crossings"] for m in noisy])
    steady = [m["steady_crossings"] for m in noisy]
    rows = [
        {
            "T_s": p,
            "omega": 2 * math.pi / p,
            "noise_C": THESIS_NOISE,
            **n,
            "energy_J_no_noise": c["energy_J"],
            "crossings_no_noise": c["crossings"],
        }
        for p, n, c in zip(periods, noisy, clean, strict=True)
    ]
    thesis_e = [PUBLISHED[f"table_6_2.energy_T{p:.0f}"][2] for p in periods]
    thesis_c = [PUBLISHED[f"table_6_2.crossings_T{p:.0f}"][2] for p in periods]

    def exponent(c: Any, e: Any) -> float:
        return float(np.polyfit(np.log(np.asarray(c, float)), np.log(np.asarray(e, float)), 1)[0])

    active = energy - np.array([m["idle_J"] for m in noisy])
    final = final_scheme(ctx)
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
        entry("fig_6_26.maf_reduces_error", sse_maf < sse, maf=sse_maf, raw=sse),
        entry(
            "sec_6_6.maf_same_speed",
            t_raw is not None and t_maf is not None and abs(t_maf - t_raw) < ref.config.period,
            raw=t_raw,
            maf=t_maf,
        ),
    ]
    for p, n, c in zip(periods, noisy, clean, strict=True):
        tag = f"T{p:.0f}"
        lin = (
            "— (not computed: the T100 chart is read from --data, ../shared/data/t100)"
            if n["linear_chart_J"] is None
            else f"{n['linear_chart_J']:.0f} J"
        )
        values += [
            entry(
                f"table_6_2.energy_{tag}",
                n["energy_J"],
                sigma=THESIS_NOISE,
                e0=c["energy_J"],
                idle=n["idle_J"],
                lin=lin,
            ),
            entry(f"table_6_2.crossings_{tag}", n["crossings"], c0=c["crossings"]),
        ]
    counts = ", ".join(f"{s} (T = {p:.0f} s)" for s, p in zip(steady, periods, strict=True))
    values += [
        entry(
            "table_6_2.fewer_crossings_lower_omega",
            bool(np.all(np.diff(energy) > 0) and np.all(np.diff(cross) > 0)),
        ),
        entry("sec_6_7.crossing_ratio_30_90", ratio(cross[1], cross[0])),
        entry("sec_6_7.crossing_ratio_10_30", ratio(cross[2], cross[1])),
        entry("sec_6_7.steady_ratio_30_90", ratio(steady[1], steady[0]), counts=counts),
        entry("sec_6_7.steady_ratio_10_30", ratio(steady[2], steady[1]), counts=counts),
        entry(
            "fig_6_30.approximately_quadratic",
            exponent(cross, energy),
            thesis_p=exponent(thesis_c, thesis_e),
            p0=exponent([c["crossings"] for c in clean], [c["energy_J"] for c in clean]),
            p_active=exponent(cross, active),
        ),
        measured(
            "table_6_2.energy_ratio_10_30",
            "table 6.2",
            "E(T = 10 s) / E(T = 30 s)",
            float(energy[2] / energy[1]),
            why=f"the thesis's table gives {thesis_e[2] / thesis_e[1]:.3f} (not printed as such)",
        ),
        entry("fig_6_31.z_hat_maf", final.metrics.z_hat_maf_final, sigma=THESIS_NOISE),
        entry("fig_6_31.gradient", final.metrics.gradient_final),
    ]
    clean_e = [c["energy_J"] for c in clean]
    clean_c = [c["crossings"] for c in clean]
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
                        Line(cross, energy, f"ctdkit, σ = {THESIS_NOISE} °C", "o-"),
                        Line(clean_c, clean_e, "ctdkit, no sensor noise", "^:"),
                        Line(thesis_c, thesis_e, "thesis table 6.2", "s--"),
                    ),
                    "crossings",
                    "energy [J]",
                    "2500 s, T = 90, 30, 10 s",
                ),
            ),
        ),
        FigureSpec(
            "6.31",
            "replay",
            f"ESC simulation, table 6.3, sensor noise σ = {THESIS_NOISE} °C",
            replay=final,
        ),
    )
    return StepResult(
        "moving-average filter, energy, final scheme (fig. 6.25–6.31, table 6.2)",
        "chapter6",
        figs,
        tuple(values),
        {"table_6_2": rows},
    )
