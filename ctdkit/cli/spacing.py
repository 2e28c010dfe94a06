"""``ctdkit spacing``: how many sensors and how far apart (thesis chapter 5)."""

from __future__ import annotations

import argparse
import os
from typing import Any

from ctdkit.cli._common import (
    COUNT,
    SEED,
    add_common,
    add_input,
    add_overwrite,
    check_out,
    emit_json,
    load_input,
)

#: Built-in profiles of the thesis spacing study (§5.1.2) and the sensor-count default.
STUDY_PROFILES = ("logistic", "tanh")
SENSOR_COUNT_PROFILE = "tanh"


def register(sub: Any) -> None:
    """Add the ``spacing`` subcommand."""
    p = sub.add_parser(
        "spacing",
        help="sensor count and sensor spacing error study (thesis chapter 5)",
        description="Sensor-count study (n = 2…6 sensors over 1 m, table 5.1, fig. 5.3–5.4) and "
        "two-sensor spacing study (fig. 5.7–5.8). Without a profile: the sensor count on the "
        "built-in 'tanh' profile and the spacing study on 'logistic' and 'tanh', as in the "
        "thesis. --profile takes a built-in NAME or a FILE.",
    )
    add_input(p)
    for action in p._actions:
        if action.dest == "profile":
            action.metavar = "NAME|FILE"
            action.help = "a built-in profile NAME (ctdkit.datasets.names()) or a cast FILE"
    p.add_argument("--plot", metavar="PNG", help="draw figures like 5.3/5.4 and 5.7/5.8")
    add_overwrite(p)
    p.add_argument(
        "--realisations", type=COUNT, default=100, metavar="N", help="noisy realisations (100)"
    )
    p.add_argument("--seed", type=SEED, default=0, metavar="S", help="random seed (0)")
    add_common(p)
    p.set_defaults(func=run)


def _profiles(args: argparse.Namespace) -> tuple[Any, list[tuple[str, Any]], dict[str, float]]:
    """(sensor-count profile, spacing profiles, crossing depths) from the arguments."""
    from ctdkit import bin_average, datasets, select_leg

    if args.profile and args.profile not in datasets.names() and os.path.exists(args.profile):
        if args.file:
            raise ValueError("give FILE or --profile NAME|FILE, not both")
        args.file, args.profile = args.profile, None
    if not args.profile and not args.file:
        count = datasets.analytic(SENSOR_COUNT_PROFILE)
        return count, [(n, datasets.analytic(n)) for n in STUDY_PROFILES], {}
    if args.profile:
        prof: Any = datasets.analytic(args.profile)
        if prof.time_varying:
            raise ValueError(f"--profile {args.profile}: a time-varying field has no single T(z)")
        return prof, [(args.profile, prof)], {}
    ds = load_input(args)
    if "depth" not in ds.dims:
        try:
            ds = select_leg(ds, "down")
        except ValueError:
            pass  # no down leg: use every sample
        ds = bin_average(ds, 0.5)
    if "cast" in ds.dims:
        raise ValueError(f"{args.file} holds {ds.sizes['cast']} casts: choose one with --cast N")
    ok = ds["temperature"].notnull()
    z = ds["depth"].where(ok, drop=True).values
    if z.size < 3:
        raise ValueError(f"{args.file}: fewer than 3 finite temperature bins")
    crossing = {"start_depth": float(z.max()), "end_depth": float(z.min())}
    return ds, [(str(args.file), ds)], crossing


def run(args: argparse.Namespace) -> int:
    """Run ``ctdkit spacing``."""
    from ctdkit.spacing import sensor_count_error, spacing_error, thesis_spacings

    if args.realisations < 1:
        raise ValueError(f"--realisations must be >= 1; found {args.realisations}")
    check_out(args)
    count_prof, study, crossing = _profiles(args)
    count = sensor_count_error(
        count_prof, n_realisations=args.realisations, rng=args.seed, **crossing
    )
    results = []
    for name, prof in study:
        span = getattr(prof, "span", None)
        if span is None and hasattr(prof, "attrs"):
            span = prof.attrs.get("true_span")
        travel = abs(crossing.get("start_depth", 30.0) - crossing.get("end_depth", 0.0))
        grid = [d for d in thesis_spacings(span) if d <= travel]
        r = spacing_error(prof, grid, args.realisations, rng=args.seed, **crossing)
        results.append((name, span, r))
    out = {
        "sensor_count": [
            {"n": int(n), "spacing_m": float(s), "e_mean": float(e), "e_ratio": float(q)}
            for n, s, e, q in zip(
                count.n_sensors, count.spacing, count.e_mean, count.e_ratio, strict=True
            )
        ],
        "spacing_study": [
            {
                "profile": name,
                "span_m": None if span is None else float(span),
                "best_spacing_m": r.best_spacing,
                "spacings_m": r.spacings.tolist(),
                "errors": r.errors.tolist(),
            }
            for name, span, r in results
        ],
    }
    if args.plot:
        _plot(count, [r for _, _, r in results], args.plot)
    if args.json:
        emit_json(out)
        return 0
    print(f"sensor count ({count.profile}, {count.n_realisations} realisations, eq. 5.9–5.10)")
    print(f"{'n':>3} {'spacing_m':>10} {'e_mean':>10} {'e_ratio':>8}")
    for row in out["sensor_count"]:
        print(
            f"{row['n']:>3} {row['spacing_m']:>10.3f} {row['e_mean']:>10.5f} {row['e_ratio']:>8.4f}"
        )
    for row in out["spacing_study"]:
        span = "?" if row["span_m"] is None else f"{row['span_m']:.3g}"
        print(
            f"\nspacing study {row['profile']} (span {span} m, eq. 5.11): "
            f"best spacing {row['best_spacing_m']:g} m"
        )
        for d, e in zip(row["spacings_m"], row["errors"], strict=True):
            mark = "  <- best" if d == row["best_spacing_m"] else ""
            print(f"  {d:6.2f} m  {e:8.4f} °C/m{mark}")
    if args.plot:
        print(f"\nwrote {args.plot}")
    return 0


def _plot(count: Any, results: list[Any], path: str) -> None:
    from ctdkit.plot import plot_spacing_study, save

    save(plot_spacing_study(count, results), path)
