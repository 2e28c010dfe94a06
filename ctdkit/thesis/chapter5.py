"""Chapter 5 (table 5.1, fig. 5.3–5.8): how many sensors, and how far apart."""

from __future__ import annotations

import numpy as np

from ctdkit.thesis.context import Context
from ctdkit.thesis.model import FigureSpec, Line, Panel, StepResult, Value
from ctdkit.thesis.published import entry

__all__ = ["sensors"]


def sensors(ctx: Context) -> StepResult:
    """Table 5.1, fig. 5.3–5.8: the sensor-count and spacing studies."""
    from ctdkit import datasets, fit_sensor_slopes
    from ctdkit.spacing import sensor_count_error, spacing_error, thesis_spacings

    tanh, logistic = datasets.analytic("tanh"), datasets.analytic("logistic")
    count = sensor_count_error(tanh, n_realisations=ctx.realisations, rng=ctx.seed)
    values: list[Value] = []
    table = []
    for n, s, e, q in zip(count.n_sensors, count.spacing, count.e_mean, count.e_ratio, strict=True):
        values.append(entry(f"table_5_1.spacing_n{n}", float(s)))
        table.append({"n": int(n), "spacing_m": float(s), "e_mean": float(e), "e_ratio": float(q)})
    ratio = dict(zip(count.n_sensors.tolist(), count.e_ratio.tolist(), strict=True))
    values += [
        entry("fig_5_4.improvement_2_to_6", 1.0 - ratio[6]),
        entry("fig_5_5.e_ratio_3", ratio[3]),
        entry("fig_5_3.more_sensors_less_error", bool(np.all(np.diff(count.e_mean) <= 1e-15))),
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
    p1, p2, p3 = a1.values()
    values += [
        entry("fig_5_5.a1_same_middle_shift", abs(p1 - p2) < 1e-12),
        entry("fig_5_5.a1_changes_when_moved", abs(p3 - p1) > 1e-3),
        entry("fig_5_5.a1_p3", p3),
    ]
    studies = []
    for key, prof, label, thesis_best in (
        ("fig_5_7", logistic, "profile 1 (logistic, span 6 m)", 1.75),
        ("fig_5_8", tanh, "profile 2 (tanh, span 3.5 m)", 1.0),
    ):
        span = float(prof.span)  # type: ignore[attr-defined]  # the sigmoid profiles have one
        r = spacing_error(prof, thesis_spacings(span), ctx.realisations, rng=ctx.seed)
        left, right = r.margins(0.5 * float(r.errors[0]))
        i_best = int(np.argmin(r.errors))
        i_thesis = int(np.argmin(np.abs(r.spacings - thesis_best)))
        sem = float(r.errors_std[i_best]) / np.sqrt(r.n_realisations)
        values += [
            entry(
                f"{key}.best_spacing",
                r.best_spacing,
                e_best=float(r.errors[i_best]),
                e_thesis=float(r.errors[i_thesis]),
                sem=sem,
            ),
            entry(f"{key}.flatter_right", right > left),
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
