"""Reproduce the thesis's figures and tables from ctdkit's public API (``ctdkit reproduce``).

Every step below regenerates one group of figures of the thesis *Autonomous
Identification and Tracking of Thermoclines* (FEUP, 2019) and returns

* :class:`FigureSpec` objects — pure data (lines on panels) that
  :func:`ctdkit.plot.plot_figure` draws, saved as ``fig_<chapter>_<n>_<slug>.png``;
* :class:`Value` records — every number we compute, beside the number the thesis
  publishes (:data:`PUBLISHED`) or the qualitative claim it makes.

Nothing here re-implements an algorithm: gradients come from
:mod:`ctdkit.gradient`, QC from :func:`ctdkit.despike`, the chapter-5 studies from
:mod:`ctdkit.spacing`, the ESC from :func:`ctdkit.esc.replay` /
:func:`ctdkit.esc.batch_replay`, the vehicle and filter responses from
:func:`ctdkit.esc.closed_loop_phase` and :func:`ctdkit.esc.highpass_response`.

The thesis's real casts (MARES AUV, "MARES SET") are not available; with
``data=`` pointing at ``../shared/data`` the real-cast figures (4.4–4.8 bottom,
7.11–7.12) use recorded Sea-Bird and Seaglider casts instead.  Without it those
panels are skipped (the JSON says so).

The ESC replays run at Δt = 10 ms (the closed-loop kernel is exact for a
reference held over the step, so the tracking does not depend on Δt) except
table 6.2, whose energy uses the force derivative of the sampled reference and
is computed at the thesis's Δt = 1 ms.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np

__all__ = [
    "CHAPTERS",
    "PUBLISHED",
    "FigureSpec",
    "Line",
    "Panel",
    "ReproduceResult",
    "StepResult",
    "Value",
    "report_markdown",
    "reproduce",
    "steps",
]

Chapter = Literal["chapter4", "chapter5", "chapter6", "chapter7"]
CHAPTERS: tuple[str, ...] = ("chapter4", "chapter5", "chapter6", "chapter7")

#: Numbers the thesis publishes: key → (figure/table, quantity, value, unit, relation).
#: ``relation`` says how ours should compare: ``'≈'`` equal within the tolerance of
#: :data:`TOLERANCE`, ``'<'``/``'>'`` a bound the thesis states, ``'='`` exact.
PUBLISHED: dict[str, tuple[str, str, float, str, str]] = {
    "table_5_1.spacing_n2": ("table 5.1", "spacing of 2 sensors over 1 m", 1.0, "m", "≈"),
    "table_5_1.spacing_n3": ("table 5.1", "spacing of 3 sensors over 1 m", 0.5, "m", "≈"),
    "table_5_1.spacing_n4": ("table 5.1", "spacing of 4 sensors over 1 m", 0.33, "m", "≈"),
    "table_5_1.spacing_n5": ("table 5.1", "spacing of 5 sensors over 1 m", 0.25, "m", "≈"),
    "table_5_1.spacing_n6": ("table 5.1", "spacing of 6 sensors over 1 m", 0.2, "m", "≈"),
    "fig_5_4.improvement_2_to_6": (
        "fig. 5.4",
        "error improvement 2 → 6 sensors, 1 − e_ratio(6)",
        0.20,
        "",
        "<",
    ),
    "fig_5_5.e_ratio_3": ("fig. 5.5", "e_ratio(3): 3 even sensors = 2 end sensors", 1.0, "", "="),
    "fig_5_7.best_spacing": ("fig. 5.7", "best spacing, profile 1 (logistic, 6 m)", 1.75, "m", "≈"),
    "fig_5_8.best_spacing": ("fig. 5.8", "best spacing, profile 2 (tanh, 3.5 m)", 1.0, "m", "≈"),
    "eq_6_7.phase_kp25": ("eq. 6.7", "vehicle phase, Kp = 25, ω = 0.2094 rad/s", -5.59, "°", "≈"),
    "sec_6_3_2.phase_kp5_T20": ("§6.3.2", "vehicle phase, Kp = 5, T = 20 s", -36.0, "°", "≈"),
    "eq_6_8.phase_hpf": ("eq. 6.8", "high-pass phase at ω, ω_h = ω/10", 5.52, "°", "≈"),
    "eq_6_9.phase_total": ("eq. 6.9", "Φ_G + Φ_HPF", 0.0, "°", "≈"),
    "fig_6_16.speedup_a1_x2": ("fig. 6.16", "speed-up for A1 × 2 (0.5 → 1)", 2.0, "×", "≈"),
    "fig_6_20.speedup_a2_x2": ("fig. 6.20", "speed-up for A2 × 2 (1 → 2)", 2.0, "×", "≈"),
    "fig_6_18.max_diff_a1_half_kzeta_x2": (
        "fig. 6.18",
        "max |ΔẐ| for (A1/2, 2K_ζ) vs table 6.3",
        0.0,
        "m",
        "≈",
    ),
    "table_6_2.energy_T90": ("table 6.2", "energy, T = 90 s, 2500 s", 4.0114e3, "J", "≈"),
    "table_6_2.energy_T30": ("table 6.2", "energy, T = 30 s, 2500 s", 5.8514e3, "J", "≈"),
    "table_6_2.energy_T10": ("table 6.2", "energy, T = 10 s, 2500 s", 2.992e4, "J", "≈"),
    "table_6_2.crossings_T90": ("table 6.2", "crossings, T = 90 s", 56, "", "≈"),
    "table_6_2.crossings_T30": ("table 6.2", "crossings, T = 30 s", 131, "", "≈"),
    "table_6_2.crossings_T10": ("table 6.2", "crossings, T = 10 s", 385, "", "≈"),
    "table_6_2.energy_ratio_10_30": ("table 6.2", "E(T = 10 s) / E(T = 30 s)", 5.113, "", "≈"),
    "fig_6_30.loglog_exponent": (
        "fig. 6.30",
        "log-log slope of energy vs crossings (from table 6.2)",
        1.042,
        "",
        "≈",
    ),
    "fig_6_31.z_hat_maf": ("fig. 6.31", "Ẑ_MAF at 2500 s, parabola", 15.0, "m", "≈"),
    "fig_6_31.gradient": ("fig. 6.31", "gradient tracked, parabola", 0.225, "°C/m", "≈"),
    "fig_7_2.z_hat_maf": ("fig. 7.2", "Ẑ_MAF, symmetric parabola", 15.0, "m", "≈"),
    "fig_7_2.gradient": ("fig. 7.2", "gradient, symmetric parabola", 0.225, "°C/m", "≈"),
    "fig_7_5.parabola_variation": (
        "fig. 7.5",
        "parabola gradient drop over 2.6 m from the peak",
        0.005,
        "°C/m",
        "≈",
    ),
    "fig_7_5.gaussian_variation": (
        "fig. 7.5",
        "Gaussian gradient drop over 2.6 m from the peak",
        0.03,
        "°C/m",
        "≈",
    ),
    "fig_7_9.t_follow": ("fig. 7.9", "time after which the ESC follows", 500.0, "s", "≈"),
}

#: Relative tolerance of ``'≈'`` comparisons (absolute for a thesis value of 0).
TOLERANCE: dict[str, float] = {
    "fig_5_7.best_spacing": 0.01,
    "fig_5_8.best_spacing": 0.01,
    "eq_6_7.phase_kp25": 0.02,
    "sec_6_3_2.phase_kp5_T20": 0.05,
    "eq_6_8.phase_hpf": 0.05,
    "eq_6_9.phase_total": 0.5,
    "fig_6_18.max_diff_a1_half_kzeta_x2": 1e-6,
    "fig_6_31.z_hat_maf": 0.01,
    "fig_7_2.z_hat_maf": 0.01,
    "fig_6_31.gradient": 0.02,
    "fig_7_2.gradient": 0.02,
    "table_6_2.crossings_T90": 0.05,
    "table_6_2.crossings_T30": 0.05,
    "table_6_2.crossings_T10": 0.05,
    "fig_7_9.t_follow": 0.5,
}
DEFAULT_TOLERANCE = 0.15

_PHASE_WHY = (
    "the thesis's Φ = −31° is the lag of vehicle + HPF; in ctdkit's A1 sin(ωt − Φ) the sine "
    "that lags by 31° is phi = +31° (phi = −31° would add lead and slow the loop)"
)

#: Why ours differ from the thesis, where they do (shown in REPORT.md).
WHY: dict[str, str] = {
    "table_5_1.spacing_n4": "1/3 m; the thesis rounds to 0.33",
    "eq_6_8.phase_hpf": "exact atan(ω_h/ω) = atan(0.1) = 5.71°; the thesis read 5.52° off its "
    "Bode plot (fig. 6.7)",
    "eq_6_9.phase_total": "sum of the two exact phases; the thesis's ≈ 0 uses 5.52°",
    "eq_6_7.phase_kp25": "the closed loop Z/Zref = k/(s + k) is first order (the controller "
    "zero cancels the plant pole); the thesis read −5.59° off fig. 6.6b",
    "table_6_2.energy_T90": "the T100 curve is our least-squares cubic of the published chart "
    "(forward/reverse); the thesis's fit and its Simulink force path are not published — "
    "slow missions are dominated by the curve's low-thrust end",
    "table_6_2.energy_T30": "same T100 fit difference as T = 90 s",
    "table_6_2.energy_T10": "same T100 fit difference; the fast mission is closer because "
    "high thrust dominates",
    "table_6_2.energy_ratio_10_30": "follows from the energies above",
    "fig_6_30.loglog_exponent": "the thesis calls energy vs crossings 'approximately "
    "quadratic'; its own table gives a log-log slope ≈ 1.04",
    "fig_6_16.speedup_a1_x2": "convergence time includes the fixed one-period MAF delay and "
    "the nonlinear approach from z_top, so doubling the gain does not halve it exactly",
    "fig_6_20.speedup_a2_x2": "A2 also widens the excursion; the 0.5 m tolerance is reached "
    "earlier than 2× with a larger A2",
    "fig_7_5.parabola_variation": "exact: 2.6²/1000 = 0.0068 °C/m; the thesis read ≈ 0.005 off "
    "its figure",
    "fig_5_7.best_spacing": "the optimum depends on the noise draw: over 10 seeds of 100 "
    "realisations 1.75 m is best 8 times, 1.5 m twice (docs: spacing study)",
    "fig_5_8.best_spacing": "a near tie: the mean errors at 1.0 and 1.25 m are 0.082 and 0.079 "
    "°C/m with seed 0; over 10 seeds 1.0 m is the optimum 8 times (docs: spacing study)",
    "fig_7_9.t_follow": "our criterion: Ẑ_MAF within 0.5 m of the moving truth to the end; "
    "the thesis judges fig. 7.9 by eye",
}


# --------------------------------------------------------------------------- data model
@dataclass(frozen=True)
class Line:
    """One curve of a panel: ``y`` against ``x`` with a label and a matplotlib format."""

    x: Any
    y: Any
    label: str | None = None
    fmt: str = "-"
    lw: float = 1.2


@dataclass(frozen=True)
class Panel:
    """One Axes: lines, labels, optional inverted y axis (depth down) and log x axis."""

    lines: tuple[Line, ...]
    xlabel: str = ""
    ylabel: str = ""
    title: str = ""
    invert_y: bool = False
    logx: bool = False
    hlines: tuple[float, ...] = ()


@dataclass(frozen=True)
class FigureSpec:
    """A thesis figure as data: number (``'6.31'``), file slug, title and panels.

    ``replay`` (a :class:`ctdkit.esc.ReplayResult`) draws with
    :func:`ctdkit.plot.plot_replay` instead of ``panels``.
    """

    number: str
    slug: str
    title: str
    panels: tuple[Panel, ...] = ()
    replay: Any = None

    @property
    def filename(self) -> str:
        """``fig_<number with _>_<slug>.png``, e.g. ``fig_6_31_replay.png``."""
        return f"fig_{self.number.replace('.', '_')}_{self.slug}.png"


@dataclass(frozen=True)
class Value:
    """One number we reproduce, beside the thesis's.

    Attributes
    ----------
    key : str
        Stable identifier (``fig_5_7.best_spacing``).
    figure, quantity, unit : str
        Where in the thesis, what, and its unit.
    ours : float, bool or None
        Our value (None when it could not be computed, e.g. no convergence).
    thesis : float or None
        The published value (:data:`PUBLISHED`), None for a qualitative claim.
    relation : str
        ``'≈'``, ``'<'``, ``'>'``, ``'='`` (how ours must compare with ``thesis``),
        or ``'claim'`` (``ours`` is a bool: does the thesis's statement hold here).
    claim : str
        The thesis's statement (for qualitative checks).
    why : str
        Why ours differ, where they do.
    """

    key: str
    figure: str
    quantity: str
    ours: Any
    thesis: float | None = None
    unit: str = ""
    relation: str = "claim"
    claim: str = ""
    why: str = ""

    @property
    def difference(self) -> float | None:
        """``ours − thesis`` (None without both numbers)."""
        if self.thesis is None or not _is_number(self.ours):
            return None
        return float(self.ours) - float(self.thesis)

    @property
    def agrees(self) -> bool | None:
        """Whether ours satisfies the thesis's value or claim (None for plain numbers)."""
        if self.relation == "claim":
            return bool(self.ours) if isinstance(self.ours, (bool, np.bool_)) else None
        if self.thesis is None or not _is_number(self.ours):
            return False if self.thesis is not None else None
        o, t = float(self.ours), float(self.thesis)
        if self.relation == "<":
            return o < t
        if self.relation == ">":
            return o > t
        tol = TOLERANCE.get(self.key, DEFAULT_TOLERANCE)
        if self.relation == "=":
            tol = 1e-9
        return abs(o - t) <= (tol if t == 0 else tol * abs(t))

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready record (``ours`` and ``thesis`` side by side)."""
        ours = bool(self.ours) if isinstance(self.ours, (bool, np.bool_)) else self.ours
        if _is_number(ours):
            ours = float(ours)
        return {
            "key": self.key,
            "figure": self.figure,
            "quantity": self.quantity,
            "ours": ours,
            "thesis": self.thesis,
            "unit": self.unit,
            "relation": self.relation,
            "difference": self.difference,
            "agrees": self.agrees,
            "claim": self.claim,
            "why": self.why,
        }


def _is_number(x: Any) -> bool:
    return isinstance(x, (int, float, np.integer, np.floating)) and not isinstance(
        x, (bool, np.bool_)
    )


def _published(key: str, ours: Any, why: str = "") -> Value:
    fig, quantity, thesis, unit, rel = PUBLISHED[key]
    return Value(key, fig, quantity, ours, float(thesis), unit, rel, why=why or WHY.get(key, ""))


def _claim(key: str, figure: str, claim: str, holds: Any, why: str = "") -> Value:
    return Value(key, figure, claim, bool(holds), relation="claim", claim=claim, why=why)


def _ours(key: str, figure: str, quantity: str, ours: Any, unit: str = "", why: str = "") -> Value:
    return Value(key, figure, quantity, ours, None, unit, relation="value", why=why)


@dataclass(frozen=True)
class StepResult:
    """Output of one step: its figures, values and tables (or why it was skipped)."""

    name: str
    chapter: str
    figures: tuple[FigureSpec, ...] = ()
    values: tuple[Value, ...] = ()
    tables: dict[str, Any] = field(default_factory=dict)
    skipped: str | None = None
    seconds: float = 0.0


@dataclass(frozen=True)
class ReproduceResult:
    """Everything :func:`reproduce` computed (and wrote, when ``out`` was given)."""

    steps: tuple[StepResult, ...]
    seconds: float
    data: str | None
    files: tuple[str, ...] = ()

    @property
    def values(self) -> list[Value]:
        """Every value of every step."""
        return [v for s in self.steps for v in s.values]

    @property
    def figures(self) -> list[FigureSpec]:
        """Every figure of every step."""
        return [f for s in self.steps for f in s.figures]

    def to_dict(self) -> dict[str, Any]:
        """The content of ``results.json``."""
        from ctdkit import __version__

        return {
            "ctdkit_version": __version__,
            "generated_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
            "run_time_s": round(self.seconds, 2),
            "data": self.data,
            "chapters": sorted({s.chapter for s in self.steps}),
            "n_figures": len(self.figures),
            "n_tables": sum(len(s.tables) for s in self.steps),
            "steps": [
                {
                    "name": s.name,
                    "chapter": s.chapter,
                    "figures": [f.filename for f in s.figures],
                    "tables": sorted(s.tables),
                    "skipped": s.skipped,
                    "seconds": round(s.seconds, 2),
                }
                for s in self.steps
            ],
            "values": [v.to_dict() for v in self.values],
            "tables": {k: v for s in self.steps for k, v in s.tables.items()},
        }


# --------------------------------------------------------------------------- context
class _Context:
    """Shared inputs of the steps: data folder, seed, and a cache of replays."""

    def __init__(self, data: Path | None, seed: int, realisations: int) -> None:
        self.data, self.seed, self.realisations = data, seed, realisations
        self._replays: dict[Any, Any] = {}

    def replay(self, source: Any, config: Any, **kw: Any) -> Any:
        from ctdkit.esc import replay

        if not isinstance(source, str):  # recorded casts: not cached
            return replay(source, config, **kw)
        key = (source, config, tuple(sorted(kw.items())))
        if key not in self._replays:
            self._replays[key] = replay(source, config, **kw)
        return self._replays[key]

    def cast(self, relpath: str, leg: str | None = None) -> Any:
        """A real cast of the data folder (one leg), or None without data."""
        import warnings

        import ctdkit

        if self.data is None:
            return None
        path = self.data / relpath
        if not path.exists():
            return None
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ctdkit.CtdkitWarning)
            ds = ctdkit.read(path)
        return ds if leg is None else ctdkit.select_leg(ds, leg)


def _base(**changes: Any) -> Any:
    from ctdkit.esc import ESCConfig

    return ESCConfig(dt=0.01).replace(**changes)


def _t(r: Any) -> np.ndarray:
    return r.series["time"].values


def _tconv(r: Any) -> float | None:
    return r.metrics.t_converge_s


def _ratio(slow: float | None, fast: float | None) -> float | None:
    return None if slow is None or fast is None or fast == 0 else slow / fast


def _faster(a: float | None, b: float | None) -> bool:
    """Run with convergence time ``a`` converges faster than ``b`` (None = never)."""
    return a is not None and (b is None or a < b)


def _zhat_panel(runs: Sequence[tuple[str, Any]], title: str, var: str = "z_hat") -> Panel:
    lines = [Line(_t(r), r.series[var].values, label) for label, r in runs]
    r0 = runs[0][1]
    lines.append(Line(_t(r0), r0.series["z_true"].values, "max-gradient depth", "k--", 1.0))
    name = {"z_hat": "Ẑ", "z_hat_maf": "Ẑ_MAF"}.get(var, var)
    return Panel(tuple(lines), "time [s]", f"{name} [m]", title, invert_y=True)


# --------------------------------------------------------------------------- chapter 4
#: Real casts standing in for MARES SET: (path under --data, leg, label).
CH4_CAST = ("ctd/SBE19plus.cnv", "up", "SBE 19plus cast (up leg, below 1 m)")
#: Samples shallower than this are dropped from the real cast of chapter 4 [m].
CH4_MIN_DEPTH = 1.0
#: Real casts replayed in chapter 7: (path, leg, z_bottom [m], label).
CH7_CASTS = (
    ("ctd/SBE19plus.cnv", "up", 22.0, "SBE 19plus, up"),
    ("ctd/SBE19plus.cnv", "down", 22.0, "SBE 19plus, down"),
    ("glider/p5420304.nc", "up", 100.0, "Seaglider SG542, up"),
    ("glider/p5420304.nc", "down", 100.0, "Seaglider SG542, down"),
)
#: Moving-average windows of fig. 4.6 [points].
MA_WINDOWS = (10, 20, 30, 40, 50, 60)


def _ideal_cast(ctx: _Context) -> tuple[np.ndarray, np.ndarray, Any]:
    """The ideal logistic profile sampled upward every 0.15 m with eq. 5.4 noise."""
    from ctdkit import datasets
    from ctdkit.spacing import GradientNoise

    p = datasets.analytic("logistic")
    z = np.round(np.arange(30.0, -1e-9, -0.15), 6)
    dtdz = -p.gradient(z)
    noise = GradientNoise().field(np.random.default_rng(ctx.seed), dtdz, 1)[0]
    return z, p.temperature(z) + noise, p


def _chapter4(ctx: _Context) -> StepResult:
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
        figs["4.4"].append(_gradient_panel([("first difference", fd)], label))
        flagged = ctdkit.despike(ctdkit.make_profile(depth=z, temperature=t))
        good = flagged["qc_flag"].values == 0
        zc, tc = z[good], t[good]
        fdc = ctdkit.first_difference(zc, tc)
        figs["4.5"].append(_gradient_panel([("despiked first difference", fdc)], label))
        ma = {w: ctdkit.moving_average_gradient(zc, tc, w) for w in MA_WINDOWS if w < zc.size}
        figs["4.6"].append(_gradient_panel([(f"{w} points", g) for w, g in ma.items()], label))
        bg = ctdkit.bin_gradient(zc, tc, 1.6)
        figs["4.7"].append(_gradient_panel([("1.6 m bins", bg)], label))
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
        figs["4.8"].append(_gradient_panel([("two sensors 1 m apart", two)], label))
        values += [
            _ours(
                f"fig_4_5.flagged_{tag}",
                "fig. 4.5",
                f"samples flagged by despike, {label}",
                int((~good).sum()),
            ),
            _ours(
                f"fig_4_4.max_first_difference_{tag}",
                "fig. 4.4",
                f"max first-difference gradient, {label}",
                float(fd.max_gradient),
                "°C/m",
            ),
            _ours(
                f"fig_4_7.max_bin_{tag}",
                "fig. 4.7",
                f"max 1.6 m bin gradient, {label}",
                float(bg.max_gradient),
                "°C/m",
            ),
            _ours(
                f"fig_4_8.max_two_sensor_{tag}",
                "fig. 4.8",
                f"max two-sensor gradient, {label}",
                float(two.max_gradient),
                "°C/m",
            ),
            _ours(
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
                _claim(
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
                _ours(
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
                _claim(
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


def _gradient_panel(items: Sequence[tuple[str, Any]], title: str) -> Panel:
    lines = tuple(Line(g.gradient, g.depth, label, "-", 0.8) for label, g in items)
    return Panel(lines, "−dT/dz [°C/m]", "depth [m]", title, invert_y=True)


# --------------------------------------------------------------------------- chapter 5
def _chapter5(ctx: _Context) -> StepResult:
    from ctdkit import datasets, fit_sensor_slopes
    from ctdkit.spacing import sensor_count_error, spacing_error, thesis_spacings

    tanh, logistic = datasets.analytic("tanh"), datasets.analytic("logistic")
    count = sensor_count_error(tanh, n_realisations=ctx.realisations, rng=ctx.seed)
    values: list[Value] = []
    table = []
    for n, s, e, q in zip(count.n_sensors, count.spacing, count.e_mean, count.e_ratio, strict=True):
        values.append(_published(f"table_5_1.spacing_n{n}", float(s)))
        table.append({"n": int(n), "spacing_m": float(s), "e_mean": float(e), "e_ratio": float(q)})
    ratio = dict(zip(count.n_sensors.tolist(), count.e_ratio.tolist(), strict=True))
    values += [
        _published("fig_5_4.improvement_2_to_6", 1.0 - ratio[6]),
        _published("fig_5_5.e_ratio_3", ratio[3]),
        _claim(
            "fig_5_3.more_sensors_less_error",
            "fig. 5.3",
            "more sensors give a lower mean error",
            bool(np.all(np.diff(count.e_mean) <= 1e-15)),
        ),
    ]
    # fig. 5.5: three readings — the middle one shifted in T keeps a1; moved in z changes it
    z_even, z_moved = np.array([0.0, 0.5, 1.0]), np.array([0.0, 0.3, 1.0])
    t_line, t_shift = np.array([0.0, 0.5, 1.0]), np.array([0.0, 0.8, 1.0])
    fits = {
        "P1: on the line": fit_sensor_slopes(t_line, z_even),
        "P2: middle T shifted": fit_sensor_slopes(t_shift, z_even),
        "P3: middle sensor moved": fit_sensor_slopes(t_shift, z_moved),
    }
    a1 = {k: float(f.dtdz) for k, f in fits.items()}
    values += [
        _claim(
            "fig_5_5.a1_same_middle_shift",
            "fig. 5.5",
            "a1 is the same when only the middle reading changes (P1 vs P2)",
            abs(a1["P1: on the line"] - a1["P2: middle T shifted"]) < 1e-12,
        ),
        _claim(
            "fig_5_5.a1_changes_when_moved",
            "fig. 5.5",
            "moving the middle sensor changes a1 (P3; thesis a1 = 1.0132 on its own data)",
            abs(a1["P3: middle sensor moved"] - a1["P1: on the line"]) > 1e-3,
        ),
        _ours(
            "fig_5_5.a1_moved",
            "fig. 5.5",
            "a1 of P3 on our example readings",
            a1["P3: middle sensor moved"],
            "°C/m",
        ),
    ]
    studies = []
    for key, prof, label in (
        ("fig_5_7", logistic, "profile 1 (logistic, span 6 m)"),
        ("fig_5_8", tanh, "profile 2 (tanh, span 3.5 m)"),
    ):
        r = spacing_error(prof, thesis_spacings(prof.span), ctx.realisations, rng=ctx.seed)
        left, right = r.margins(0.5 * float(r.errors[0]))
        values += [
            _published(f"{key}.best_spacing", r.best_spacing),
            _claim(
                f"{key}.flatter_right",
                key.replace("fig_", "fig. ").replace("_", "."),
                "the error curve is flatter right of the optimum (margins at half the "
                "smallest-spacing error)",
                right > left,
            ),
        ]
        studies.append((key, label, r))
    z = np.linspace(0.0, 30.0, 601)
    figs = [
        FigureSpec(
            "5.3",
            "sensor_count_error",
            "Error for the different numbers of sensors",
            (
                Panel(
                    (Line(count.n_sensors, count.e_mean, "e_mean (eq. 5.9)", "o-"),),
                    "number of sensors",
                    "mean error [°C/m]",
                    f"{count.profile}",
                ),
                Panel(
                    tuple(
                        Line(count.error_profile[i], count.depth, f"n = {n}", "-", 0.6)
                        for i, n in enumerate(count.n_sensors)
                    ),
                    "e(n) [°C/m]",
                    "depth [m]",
                    "error along the profile (eq. 5.8)",
                    invert_y=True,
                ),
            ),
        ),
        FigureSpec(
            "5.4",
            "sensor_count_ratio",
            "Error ratio to two sensors (eq. 5.10)",
            (
                Panel(
                    (Line(count.n_sensors, count.e_ratio, "e_ratio", "o-"),),
                    "number of sensors",
                    "e_mean(n) / e_mean(2)",
                    "",
                    hlines=(0.8,),
                ),
            ),
        ),
        FigureSpec(
            "5.5",
            "three_sensors",
            "Least squares with 2 and 3 sensors",
            (
                Panel(
                    tuple(
                        Line(
                            zz,
                            fits[k].temperature + fits[k].dtdz * (zz - fits[k].depth),
                            f"{k}: a1 = {a1[k]:.4f}",
                        )
                        for k, zz in zip(fits, (np.linspace(0, 1, 11),) * 3, strict=True)
                    )
                    + (
                        Line(z_even, t_line, "P1 readings", "ko"),
                        Line(z_even, t_shift, "P2 readings", "bs"),
                        Line(z_moved, t_shift, "P3 readings", "r^"),
                    ),
                    "sensor depth [m]",
                    "temperature [°C]",
                    "only moving a sensor changes a1",
                ),
            ),
        ),
        FigureSpec(
            "5.6",
            "spacing_profiles",
            "Profiles of the spacing study",
            (
                Panel(
                    (
                        Line(logistic.temperature(z), z, "profile 1 (logistic)"),
                        Line(tanh.temperature(z), z, "profile 2 (tanh)"),
                    ),
                    "temperature [°C]",
                    "depth [m]",
                    "",
                    invert_y=True,
                ),
                Panel(
                    (
                        Line(logistic.gradient(z), z, "profile 1"),
                        Line(tanh.gradient(z), z, "profile 2"),
                    ),
                    "−dT/dz [°C/m]",
                    "depth [m]",
                    "",
                    invert_y=True,
                ),
            ),
        ),
    ]
    for (_key, label, r), number in zip(studies, ("5.7", "5.8"), strict=True):
        figs.append(
            FigureSpec(
                number,
                "spacing_error",
                f"Spacing error, {label}",
                (
                    Panel(
                        (
                            Line(
                                r.spacings,
                                r.errors,
                                f"mean e (eq. 5.11), best {r.best_spacing:g} m",
                                "o-",
                            ),
                        ),
                        "spacing between the two sensors [m]",
                        "error [°C/m]",
                        label,
                    ),
                ),
            )
        )
    tables = {
        "table_5_1": table,
        "spacing_study": [
            {
                "profile": label,
                "best_spacing_m": r.best_spacing,
                "spacings_m": r.spacings.tolist(),
                "errors": r.errors.tolist(),
            }
            for _, label, r in studies
        ],
    }
    return StepResult(
        "sensor count and spacing (table 5.1, fig. 5.3–5.8)",
        "chapter5",
        tuple(figs),
        tuple(values),
        tables,
    )


# --------------------------------------------------------------------------- chapter 6
def _sine_fit(t: np.ndarray, x: np.ndarray, omega: float) -> tuple[float, float]:
    """Amplitude and phase [°] of the ω component of ``x(t)`` (least squares)."""
    design = np.column_stack([np.sin(omega * t), np.cos(omega * t), np.ones_like(t)])
    (a, b, _), *_ = np.linalg.lstsq(design, x, rcond=None)
    return math.hypot(a, b), math.degrees(math.atan2(b, a))


def _vehicle_run(ctx: _Context, period: float, k_pid: float, duration: float = 120.0) -> Any:
    """The vehicle following Ẑ + A2 sin ωt with Ẑ held at 15 m (K_ζ = 0, flat field)."""
    cfg = _base(omega=2 * math.pi / period, k_pid=k_pid, k_zeta=0.0)
    return ctx.replay("thesis-parabola", cfg, duration=duration, start_depth=15.0)


def _response(r: Any) -> tuple[float, float]:
    """(gain, phase [°]) of the vehicle depth relative to the reference, last 60 s."""
    t = _t(r)
    keep = t >= t[-1] - 60.0
    om = r.config.omega
    ga, pa = _sine_fit(t[keep], r.series["z"].values[keep], om)
    gr, pr = _sine_fit(t[keep], r.series["zref"].values[keep], om)
    return ga / gr, (pa - pr + 180.0) % 360.0 - 180.0


def _chapter6_vehicle(ctx: _Context) -> StepResult:
    from ctdkit import datasets
    from ctdkit.esc import closed_loop_phase, highpass_response

    runs = {
        (p, k): _vehicle_run(ctx, p, k) for p, k in ((10, 1.0), (20, 1.0), (30, 1.0), (30, 5.0))
    }
    resp = {k: _response(r) for k, r in runs.items()}

    def tz(run: Any, label: str) -> tuple[Line, Line]:
        return (
            Line(_t(run), run.series["zref"].values, f"reference {label}", "--", 1.0),
            Line(_t(run), run.series["z"].values, f"depth {label}"),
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
        _published("eq_6_7.phase_kp25", phi_g),
        _published("sec_6_3_2.phase_kp5_T20", closed_loop_phase(5.0, 2 * math.pi / 20)),
        _published("eq_6_8.phase_hpf", phi_h),
        _published("eq_6_9.phase_total", phi_g + phi_h),
        _ours(
            "fig_6_4.gain_kp5_T10",
            "fig. 6.4",
            "vehicle gain |Z/Zref|, Kp = 5, T = 10 s",
            resp[(10, 1.0)][0],
        ),
        _ours(
            "fig_6_4.phase_kp5_T10",
            "fig. 6.4",
            "vehicle phase (simulated), Kp = 5, T = 10 s",
            resp[(10, 1.0)][1],
            "°",
        ),
        _ours(
            "fig_6_5.phase_kp5_T20_simulated",
            "fig. 6.5",
            "vehicle phase (simulated), Kp = 5, T = 20 s",
            resp[(20, 1.0)][1],
            "°",
        ),
        _ours(
            "fig_6_5.phase_kp5_T30_simulated",
            "fig. 6.5",
            "vehicle phase (simulated), Kp = 5, T = 30 s",
            resp[(30, 1.0)][1],
            "°",
        ),
        _ours(
            "fig_6_6.phase_kp25_T30_simulated",
            "fig. 6.6",
            "vehicle phase (simulated), Kp = 25, T = 30 s",
            resp[(30, 5.0)][1],
            "°",
        ),
        _claim(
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


def _chapter6_esc(ctx: _Context) -> StepResult:
    """Fig. 6.8–6.23: the ESC blocks and parameters on the thesis parabola."""
    par, dur = "thesis-parabola", 4000.0
    base = _base()
    om = base.omega

    def run(**changes: Any) -> Any:
        return ctx.replay(par, base.replace(**changes), duration=dur)

    ref = run()
    hp100 = run(omega_h=om / 100)
    left = ctx.replay(par, base, duration=300.0)
    right = ctx.replay(par, base, duration=300.0, start_depth=20.0)
    slow_cfg = _base(k_pid=1.0, omega=2 * math.pi / 20)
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
        t = _t(r)
        keep = (t >= base.period) & (t < 3 * base.period)
        return float(np.mean(r.series["xi"].values[keep]))

    def overshoot(r: Any) -> float:
        zh = r.series["z_hat"].values
        return float(zh.max() - r.metrics.z_true)

    def excursion(r: Any) -> float:
        t, z = _t(r), r.series["z"].values
        last = z[t >= t[-1] - 200.0]
        return float(last.max() - last.min())

    tc = {
        k: _tconv(r)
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
        _ours(
            "fig_6_31.t_converge",
            "fig. 6.9",
            "convergence time, table 6.3 (ω_h = ω/10)",
            tc["ref"],
            "s",
        ),
        _claim(
            "fig_6_9.wh10_faster",
            "fig. 6.9",
            "ω_h = ω/10 converges faster than ω/100",
            _faster(tc["ref"], tc["hp100"]),
        ),
        _claim(
            "fig_6_11.left_positive",
            "fig. 6.11",
            "left of the optimum the demodulated product is positive and Ẑ increases",
            first_mean_xi(left) > 0 and left.series["z_hat"].values[-1] > base.z_top,
        ),
        _claim(
            "fig_6_12.right_negative",
            "fig. 6.12",
            "right of the optimum the product is negative and Ẑ decreases",
            first_mean_xi(right) < 0 and right.series["z_hat"].values[-1] < 20.0,
            why="judged over periods 2–3: the high-pass filter starts from 0, so its start-up "
            "transient first pushes Ẑ deeper (to ≈ 24.8 m) before it turns back",
        ),
        _ours(
            "fig_6_13.t_converge_phi0",
            "fig. 6.13",
            "convergence time, Φ = 0 (Kp = 5, T = 20 s)",
            tc["phi0"],
            "s",
        ),
        _ours(
            "fig_6_13.t_converge_phi31",
            "fig. 6.13",
            "convergence time, Φ = −31° (ctdkit phi = +31°)",
            tc["phi31"],
            "s",
            why=_PHASE_WHY,
        ),
        _claim(
            "fig_6_13.phi31_faster",
            "fig. 6.13",
            "Φ = −31° reaches the steady state faster than Φ = 0 (Kp = 5, T = 20 s)",
            _faster(tc["phi31"], tc["phi0"]),
            why=_PHASE_WHY,
        ),
        _claim(
            "fig_6_14.3w_slower",
            "fig. 6.14",
            "ω = 3·ω_ESC converges more slowly",
            _faster(tc["ref"], tc["w3"]),
        ),
        _ours(
            "fig_6_15.overshoot_w",
            "fig. 6.15",
            "Ẑ overshoot beyond 15 m, ω_ESC",
            overshoot(ref),
            "m",
        ),
        _ours(
            "fig_6_15.overshoot_w3",
            "fig. 6.15",
            "Ẑ overshoot beyond 15 m, ω_ESC/3",
            overshoot(w13),
            "m",
        ),
        _claim(
            "fig_6_15.w_third_oscillates",
            "fig. 6.15",
            "ω = ω_ESC/3 oscillates more",
            overshoot(w13) > overshoot(ref),
        ),
        _claim(
            "fig_6_16.a1_1_faster",
            "fig. 6.16",
            "A1 = 1 converges faster than 0.5",
            _faster(tc["a1_1"], tc["ref"]),
        ),
        _published("fig_6_16.speedup_a1_x2", _ratio(tc["ref"], tc["a1_1"])),
        _claim(
            "fig_6_17.a1_01_slower",
            "fig. 6.17",
            "A1 = 0.1 converges more slowly",
            _faster(tc["ref"], tc["a1_01"]),
        ),
        _published("fig_6_18.max_diff_a1_half_kzeta_x2", diff_half),
        _claim(
            "fig_6_18.both_up_faster",
            "fig. 6.18",
            "A1 and K_ζ both doubled is faster",
            _faster(tc["both"], tc["ref"]),
        ),
        _claim(
            "fig_6_19.a2_02_slower",
            "fig. 6.19",
            "A2 = 0.2 converges more slowly",
            _faster(tc["ref"], tc["a2_02"]),
        ),
        _claim(
            "fig_6_20.a2_2_faster",
            "fig. 6.20",
            "A2 = 2 converges faster",
            _faster(tc["a2_2"], tc["ref"]),
        ),
        _published("fig_6_20.speedup_a2_x2", _ratio(tc["ref"], tc["a2_2"])),
        _ours(
            "fig_6_21.t_converge_scheme2",
            "fig. 6.21",
            "convergence time, A1 = 0.25, A2 = 2",
            tc["scheme2"],
            "s",
        ),
        _claim(
            "fig_6_21.same_time",
            "fig. 6.21",
            "(A1, A2) = (0.5, 1) and (0.25, 2) converge at about the same time (±20 %)",
            tc["ref"] is not None
            and tc["scheme2"] is not None
            and abs(tc["scheme2"] - tc["ref"]) <= 0.2 * tc["ref"],
        ),
        _ours(
            "fig_6_21.excursion_scheme1",
            "fig. 6.21",
            "vertical excursion, A2 = 1",
            excursion(ref),
            "m",
        ),
        _ours(
            "fig_6_21.excursion_scheme2",
            "fig. 6.21",
            "vertical excursion, A2 = 2",
            excursion(scheme2),
            "m",
        ),
        _ours(
            "fig_6_23.final_error",
            "fig. 6.23",
            "final |Ẑ_MAF − 15 m|, A1 = A2 = 2.75",
            abs(limit.metrics.z_hat_maf_final - limit.metrics.z_true),
            "m",
        ),
    ]
    t_l = _t(left)
    sine = base.a1 * np.sin(om * t_l)
    demod = lambda r, title: Panel(  # noqa: E731
        (
            Line(_t(r), r.series["hpf"].values, "HPF output"),
            Line(
                _t(r),
                sine * float(np.max(np.abs(r.series["hpf"].values))) / base.a1,
                "A1 sin ωt (scaled)",
                "--",
                0.8,
            ),
            Line(_t(r), r.series["xi"].values, "product ξ", "-", 0.8),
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
                        Line(_t(ref), ref.series["hpf"].values, "ω_h = ω/10", "-", 0.6),
                        Line(_t(hp100), hp100.series["hpf"].values, "ω_h = ω/100", "-", 0.6),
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
            (_zhat_panel([("ω_h = ω/10", ref), ("ω_h = ω/100", hp100)], ""),),
        ),
        FigureSpec(
            "6.11",
            "left_of_optimum",
            "Start left of the optimum (z_top)",
            (
                demod(left, "(a) demodulation"),
                _zhat_panel([("Ẑ", left)], "(b) integration"),
            ),
        ),
        FigureSpec(
            "6.12",
            "right_of_optimum",
            "Start right of the optimum (20 m)",
            (
                demod(right, "(a) demodulation"),
                _zhat_panel([("Ẑ", right)], "(b) integration"),
            ),
        ),
        FigureSpec(
            "6.13",
            "phase",
            "Φ = 0° vs Φ = −31° (Kp = 5, T = 20 s)",
            (_zhat_panel([("Φ = 0°", phi0), ("Φ = −31° (phi = +31°)", phi31)], ""),),
        ),
        FigureSpec("6.14", "omega_x3", "ω vs 3ω", (_zhat_panel([("ω", ref), ("3ω", w3)], ""),)),
        FigureSpec(
            "6.15", "omega_third", "ω vs ω/3", (_zhat_panel([("ω", ref), ("ω/3", w13)], ""),)
        ),
        FigureSpec(
            "6.16",
            "a1_1",
            "A1 = 1 vs 0.5",
            (_zhat_panel([("A1 = 0.5", ref), ("A1 = 1", a1_1)], ""),),
        ),
        FigureSpec(
            "6.17",
            "a1_01",
            "A1 = 0.1 vs 0.5",
            (_zhat_panel([("A1 = 0.5", ref), ("A1 = 0.1", a1_01)], ""),),
        ),
        FigureSpec(
            "6.18",
            "a1_kzeta",
            "A1 and K_ζ trade one for one",
            (
                _zhat_panel(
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
            (_zhat_panel([("A2 = 1", ref), ("A2 = 0.2", a2_02)], ""),),
        ),
        FigureSpec(
            "6.20", "a2_2", "A2 = 2 vs 1", (_zhat_panel([("A2 = 1", ref), ("A2 = 2", a2_2)], ""),)
        ),
        FigureSpec(
            "6.21",
            "amplitudes",
            "Physical meaning of A1 and A2",
            (
                Panel(
                    (
                        Line(_t(ref), ref.series["z"].values, "z, A1 = 0.5, A2 = 1", "-", 0.6),
                        Line(
                            _t(scheme2),
                            scheme2.series["z"].values,
                            "z, A1 = 0.25, A2 = 2",
                            "-",
                            0.6,
                        ),
                        Line(_t(ref), ref.series["z_true"].values, "max-gradient depth", "k--"),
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
            (_zhat_panel([("A1 = A2 = 2.75", limit)], ""),),
        ),
    )
    return StepResult("ESC blocks and parameters (fig. 6.8–6.23)", "chapter6", figs, tuple(values))


def _chapter6_maf_energy(ctx: _Context) -> StepResult:
    """Fig. 6.25–6.26 (moving-average filter), 6.28 (T100 power), table 6.2 / fig. 6.30, 6.31."""
    from ctdkit.esc import ESCConfig, batch_replay, power
    from ctdkit.esc.energy import T100_MAX_THRUST, load_t100_table

    force = np.linspace(-T100_MAX_THRUST[1], T100_MAX_THRUST[0], 301)
    t100 = [Line(force, power(force), "least-squares cubic (forward / reverse)")]
    table_path = None if ctx.data is None else ctx.data / "t100" / "t100_data.csv"
    if table_path is not None and table_path.exists():
        _, thrust, watts = load_t100_table(table_path)
        t100.append(Line(thrust, watts, "T100 chart (12 V)", "k.", 1.0))

    ref = ctx.replay("thesis-parabola", _base(), duration=2500.0)
    t = _t(ref)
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
        _ours("fig_6_26.error_zhat", "fig. 6.26", "mean |Ẑ − 15 m| over the last 200 s", sse, "m"),
        _ours(
            "fig_6_26.error_zhat_maf",
            "fig. 6.26",
            "mean |Ẑ_MAF − 15 m| over the last 200 s",
            sse_maf,
            "m",
        ),
        _claim(
            "fig_6_26.maf_reduces_error",
            "fig. 6.26",
            "the moving-average filter reduces the steady-state error",
            sse_maf < sse,
        ),
    ]
    for p, row in zip(periods, rows, strict=True):
        values.append(_published(f"table_6_2.energy_T{p:.0f}", row["energy_J"]))
        values.append(_published(f"table_6_2.crossings_T{p:.0f}", row["crossings"]))
    values += [
        _published("table_6_2.energy_ratio_10_30", float(energy[2] / energy[1])),
        _published("fig_6_30.loglog_exponent", slope),
        _claim(
            "table_6_2.energy_rises_with_omega",
            "table 6.2",
            "energy and crossings rise with ω",
            bool(np.all(np.diff(energy) > 0) and np.all(np.diff(cross) > 0)),
        ),
        _published("fig_6_31.z_hat_maf", ref.metrics.z_hat_maf_final),
        _published("fig_6_31.gradient", ref.metrics.gradient_final),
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


# --------------------------------------------------------------------------- chapter 7
def _chapter7_static(ctx: _Context) -> StepResult:
    from ctdkit import datasets

    z = np.linspace(0.0, 30.0, 601)
    par, gau, asy = (datasets.analytic(n) for n in ("thesis-parabola", "gaussian", "asymmetric"))
    r_par = ctx.replay("thesis-parabola", _base(), duration=2500.0)
    r_gau = ctx.replay("gaussian", _base(a2=1.5, k_zeta=15.0), duration=2500.0)
    r_asy = ctx.replay("asymmetric", _base(), duration=2500.0)

    def drop(p: Any) -> float:
        zm = float(p.z_max_gradient())
        return float(p.gradient(zm) - p.gradient(zm + 2.6))

    values = [
        _published("fig_7_2.z_hat_maf", r_par.metrics.z_hat_maf_final),
        _published("fig_7_2.gradient", r_par.metrics.gradient_final),
        _published("fig_7_5.parabola_variation", drop(par)),
        _published("fig_7_5.gaussian_variation", drop(gau)),
    ]
    for key, fig, r, p in (
        ("fig_7_4", "fig. 7.4", r_gau, gau),
        ("fig_7_7", "fig. 7.7", r_asy, asy),
    ):
        values += [
            _ours(f"{key}.z_hat_maf", fig, "Ẑ_MAF at 2500 s", r.metrics.z_hat_maf_final, "m"),
            _ours(f"{key}.z_true", fig, "true max-gradient depth", float(p.z_max_gradient()), "m"),
            _ours(f"{key}.gradient", fig, "gradient tracked", r.metrics.gradient_final, "°C/m"),
            _claim(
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


def _chapter7_time_varying(ctx: _Context) -> StepResult:
    from ctdkit import datasets

    prof = datasets.analytic("time-varying")
    r = ctx.replay("time-varying", _base(), duration=3000.0)
    t = _t(r)
    err = r.series["z_hat_maf"].values - r.series["z_true"].values
    gerr = r.series["y"].values - r.series["max_gradient_true"].values
    after = t >= 500.0
    z = np.linspace(0.0, 30.0, 601)
    values = [
        _published("fig_7_9.t_follow", r.metrics.t_converge_s),
        _ours(
            "fig_7_10.rms_depth_error_after_500",
            "fig. 7.10",
            "RMS Ẑ_MAF − z*(t) after 500 s",
            float(np.sqrt(np.mean(err[after] ** 2))),
            "m",
        ),
        _claim(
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


def _chapter7_real(ctx: _Context) -> StepResult:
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
        cfg = _base(a1=0.1, a2=1.25, k_zeta=3.0, z_bottom=z_bottom)
        truth = float(make_field(cast, cfg, leg=leg).z_true[0])
        start = float(np.clip(truth + 1.0, cfg.z_top, z_bottom))
        r = ctx.replay(cast, cfg, duration=2500.0, start_depth=start, leg=leg)
        m = r.metrics
        key = f"fig_7_11.{Path(path).stem.lower()}_{leg}"
        values += [
            _ours(
                f"{key}.z_hat_maf",
                "fig. 7.11–7.12",
                f"Ẑ_MAF, {label}",
                m.z_hat_maf_final,
                "m",
                why="thesis (MARES, unavailable): 13 m up, 15 m down",
            ),
            _ours(
                f"{key}.z_true",
                "fig. 7.11–7.12",
                f"binned max-gradient depth, {label}",
                m.z_true,
                "m",
            ),
            _ours(
                f"{key}.gradient",
                "fig. 7.11–7.12",
                f"gradient tracked, {label}",
                m.gradient_final,
                "°C/m",
                why="thesis (MARES): 0.8 °C/m",
            ),
            _claim(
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


# --------------------------------------------------------------------------- driver
#: The steps, in order: (chapter, function).
_STEPS: tuple[tuple[str, Callable[[_Context], StepResult]], ...] = (
    ("chapter4", _chapter4),
    ("chapter5", _chapter5),
    ("chapter6", _chapter6_vehicle),
    ("chapter6", _chapter6_esc),
    ("chapter6", _chapter6_maf_energy),
    ("chapter7", _chapter7_static),
    ("chapter7", _chapter7_time_varying),
    ("chapter7", _chapter7_real),
)


def steps(only: str | None = None) -> list[str]:
    """Names of the step functions run for ``only`` (a chapter) or all.

    Examples
    --------
    >>> steps("chapter5")
    ['_chapter5']
    """
    if only is not None and only not in CHAPTERS:
        raise ValueError(f"only must be one of {list(CHAPTERS)}; found {only!r}")
    return [f.__name__ for ch, f in _STEPS if only is None or ch == only]


def reproduce(
    out: str | Path | None = None,
    *,
    only: Chapter | None = None,
    data: str | Path | None = None,
    seed: int = 0,
    realisations: int = 100,
    progress: bool | None = None,
) -> ReproduceResult:
    """Regenerate the thesis's figures and tables; write them to ``out`` when given.

    Parameters
    ----------
    out : path, optional
        Folder for the PNG figures, ``results.json`` and ``REPORT.md`` (created).
    only : {'chapter4', 'chapter5', 'chapter6', 'chapter7'}, optional
        Run one chapter only.
    data : path, optional
        Folder of real casts (``../shared/data``) for fig. 4.4–4.8 and 7.11–7.12.
    seed : int, default 0
        Seed of the noisy realisations.
    realisations : int, default 100
        Noisy realisations of the chapter-5 studies (thesis: 100).
    progress : bool, optional
        tqdm bar over the steps on stderr; default: only when stderr is a terminal.

    Returns
    -------
    ReproduceResult
    """
    import sys

    from tqdm.auto import tqdm

    names = steps(only)
    chosen = [(ch, f) for ch, f in _STEPS if f.__name__ in names]
    data_path = None if data is None else Path(data)
    if data_path is not None and not data_path.is_dir():
        raise ValueError(f"--data must be a folder of casts; found {str(data)!r}")
    ctx = _Context(data_path, seed, realisations)
    show = sys.stderr.isatty() if progress is None else progress
    t0 = time.perf_counter()
    results: list[StepResult] = []
    files: list[str] = []
    out_path = None if out is None else Path(out)
    if out_path is not None:
        out_path.mkdir(parents=True, exist_ok=True)
    bar = tqdm(chosen, desc="reproduce", unit="step", disable=not show, file=sys.stderr)
    for _, func in bar:
        ts = time.perf_counter()
        res = func(ctx)
        bar.set_postfix_str(res.name[:40])
        if out_path is not None:
            files += _write_figures(res.figures, out_path)
        results.append(_with_seconds(res, time.perf_counter() - ts))
    result = ReproduceResult(
        tuple(results),
        time.perf_counter() - t0,
        None if data_path is None else str(data_path),
        tuple(files),
    )
    if out_path is not None:
        import json

        from ctdkit._files import write_text_atomic  # atomic: never a half-written report

        text = json.dumps(_jsonable(result.to_dict()), indent=2, ensure_ascii=False) + "\n"
        write_text_atomic(out_path / "results.json", text, overwrite=True)
        write_text_atomic(out_path / "REPORT.md", report_markdown(result), overwrite=True)
    return result


def _with_seconds(res: StepResult, seconds: float) -> StepResult:
    from dataclasses import replace

    return replace(res, seconds=seconds)


def _write_figures(figs: Sequence[FigureSpec], out: Path) -> list[str]:
    from ctdkit.plot import plot_figure, save

    paths = []
    for f in figs:
        paths.append(save(plot_figure(f), str(out / f.filename), dpi=90))
    return paths


def _jsonable(v: Any) -> Any:
    if isinstance(v, dict):
        return {str(k): _jsonable(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_jsonable(x) for x in v]
    if isinstance(v, (np.bool_, bool)):
        return bool(v)
    if isinstance(v, np.integer):
        return int(v)
    if isinstance(v, (float, np.floating)):
        return float(v) if math.isfinite(v) else None
    if isinstance(v, np.ndarray):
        return _jsonable(v.tolist())
    return v


def _fmt(x: Any) -> str:
    if x is None:
        return "—"
    if isinstance(x, (bool, np.bool_)):
        return "yes" if x else "**no**"
    if _is_number(x):
        x = float(x)
        if x == 0 or 1e-3 <= abs(x) < 1e5:
            return f"{x:.4g}"
        return f"{x:.3e}"
    return str(x)


def _row(*cells: Any) -> str:
    """One Markdown table row; ``|`` inside a cell is escaped."""
    return "| " + " | ".join(str(c).replace("|", "\\|") for c in cells) + " |"


def report_markdown(result: ReproduceResult) -> str:
    """The ``REPORT.md`` text: run facts, ours vs thesis, claims, figures, skipped parts."""
    vals = result.values
    pub = [v for v in vals if v.thesis is not None]
    claims = [v for v in vals if v.relation == "claim"]
    plain = [v for v in vals if v.relation == "value"]
    lines = [
        "# ctdkit reproduce: the thesis's figures and tables",
        "",
        f"* run time: **{result.seconds:.1f} s**; {len(result.figures)} figures, "
        f"{sum(len(s.tables) for s in result.steps)} tables, {len(pub)} published numbers, "
        f"{len(claims)} qualitative claims",
        f"* real casts: {result.data or 'none (no --data)'}. The thesis's MARES AUV casts "
        '("MARES SET", fig. 4.2–4.8, 7.11–7.12) are not available; recorded Sea-Bird and '
        "Seaglider casts from `--data` stand in for them.",
        "* ESC replays at Δt = 10 ms (the kernel is exact for a held reference), table 6.2 at "
        "the thesis's 1 ms.",
        "",
        "## Ours vs thesis (published numbers)",
        "",
        _row("where", "quantity", "ours", "thesis", "difference", "agrees", "why they differ"),
        _row(*["---"] * 7),
    ]
    for v in pub:
        rel = "" if v.relation in ("≈", "=") else f"{v.relation} "
        unit = f" {v.unit}" if v.unit else ""
        lines.append(
            _row(
                v.figure,
                v.quantity,
                f"{_fmt(v.ours)}{unit}",
                f"{rel}{_fmt(v.thesis)}{unit}",
                _fmt(v.difference),
                _fmt(v.agrees),
                v.why,
            )
        )
    lines += ["", "## The thesis's qualitative claims", ""]
    lines += [_row("where", "claim", "holds", "note"), _row(*["---"] * 4)]
    lines += [_row(v.figure, v.claim, _fmt(v.ours), v.why) for v in claims]
    lines += ["", "## Other numbers (no published value)", ""]
    lines += [_row("where", "quantity", "ours", "note"), _row(*["---"] * 4)]
    for v in plain:
        unit = f" {v.unit}" if v.unit else ""
        lines.append(_row(v.figure, v.quantity, f"{_fmt(v.ours)}{unit}", v.why))
    lines += ["", "## Steps", "", _row("step", "seconds", "figures", "note"), _row(*["---"] * 4)]
    for s in result.steps:
        figs = ", ".join(f"`{f.filename}`" for f in s.figures) or "—"
        lines.append(_row(s.name, f"{s.seconds:.1f}", figs, s.skipped or ""))
    return "\n".join(lines) + "\n"
