"""``ctdkit compare``: every tracker on the same field, one row of metrics per tracker."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from ctdkit.cli._common import (
    DEPTH,
    FINITE,
    POSITIVE,
    SEED,
    add_common,
    add_input,
    add_overwrite,
    check_out,
    check_replay,
    emit_json,
    esc_config,
    load_input,
    number,
    parse_var_map,
    recorded_field,
    write_out,
)


def register(sub: Any) -> None:
    """Add the ``compare`` subcommand."""
    from ctdkit.trackers.base import TRACKERS

    p = sub.add_parser(
        "compare",
        help="run the thermocline trackers side by side on one field (or a suite)",
        description=(
            "Run every tracker (thesis ESC, improved Newton ESC, gradient-threshold, "
            "peak-gradient and average-gradient-band yo-yos) on the same field from the same "
            "start, with the same vehicle, sensors and energy model, and print one row per "
            "tracker: tracker, t_converge_s, fraction_within_1m, rms_error_m, crossings, "
            "energy_J, energy_per_crossing_J.  With --suite, run all built-in profiles "
            "(and the files given) and write a table."
        ),
    )
    add_input(p)
    p.add_argument(
        "--trackers",
        nargs="+",
        choices=TRACKERS,
        default=list(TRACKERS),
        metavar="NAME",
        help=f"trackers to run (default all: {', '.join(TRACKERS)})",
    )
    p.add_argument(
        "--duration",
        type=POSITIVE,
        metavar="S",
        help="simulated time [s] (2500; a recorded T(z, t): its span, at most one replay day)",
    )
    p.add_argument(
        "--start-depth",
        type=DEPTH,
        metavar="M",
        help="start depth [m] (default 5 m above the true max-gradient depth)",
    )
    p.add_argument("--dt", type=POSITIVE, default=0.01, metavar="S", help="step [s] (default 0.01)")
    p.add_argument("--z-top", type=DEPTH, metavar="M", help="shallowest allowed depth [m]")
    p.add_argument(
        "--z-bottom",
        type=DEPTH,
        metavar="M",
        help="deepest allowed depth [m] (default 30 for built-ins; FILE: the data's useful "
        "range, 10 m below the deepest gradient of 20%% of the maximum, at least 30 m)",
    )
    p.add_argument("--A1", dest="a1", type=FINITE, help="thesis ESC demodulation amplitude A1")
    p.add_argument("--A2", dest="a2", type=FINITE, help="thesis ESC perturbation amplitude A2 [m]")
    p.add_argument("--K-zeta", dest="k_zeta", type=FINITE, help="thesis ESC integrator gain K_zeta")
    p.add_argument("--omega", type=POSITIVE, help="thesis ESC perturbation frequency [rad/s]")
    p.add_argument("--noise", type=number(lo=0), metavar="SIGMA", help="sensor noise sigma [°C]")
    p.add_argument("--seed", type=SEED, default=0, help="seed of the sensor noise (default 0)")
    p.add_argument("--leg", choices=("down", "up"), default="down", help="leg of a raw FILE")
    p.add_argument(
        "--time-varying", action="store_true", help="use every leg/cast of FILE as T(z, t)"
    )
    p.add_argument("--plot", metavar="PNG", help="overlay the depth tracks in a figure")
    p.add_argument(
        "--suite",
        nargs="*",
        metavar="FILE",
        help="batch: all built-in profiles plus these files; write the table to --out",
    )
    p.add_argument(
        "--out",
        metavar="TABLE",
        help="write the table to TABLE (.csv or .md; with --suite default: print markdown)",
    )
    add_overwrite(p)
    add_common(p)
    p.set_defaults(func=run)


def _read(path: str, args: argparse.Namespace) -> Any:
    from ctdkit.io import read

    return read(path, variables=parse_var_map(args.var) or None, latitude=args.latitude)


def _write_table(df: Any, out: str | None, args: argparse.Namespace) -> None:
    from ctdkit.trackers.comparison import to_markdown

    if out is None:
        print(to_markdown(df))
        return
    suffix = Path(out).suffix.lower()
    if suffix == ".csv":
        write_out(args, out, lambda tmp: df.to_csv(tmp, index=False))
    elif suffix in (".md", ".markdown"):
        write_out(args, out, lambda tmp: tmp.write_text(to_markdown(df) + "\n", encoding="utf-8"))
    else:
        raise ValueError(f"--out must end in .csv or .md; found {out!r}")


def _run_suite(args: argparse.Namespace) -> int:
    from ctdkit.trackers.comparison import compare, compare_suite, suite_table

    if args.file or args.profile:
        raise ValueError("--suite takes its files after --suite, not FILE or --profile")
    duration = 2500.0 if args.duration is None else args.duration
    check_replay(args, esc_config(args))
    df = compare_suite(trackers=args.trackers, config=esc_config(args), duration=duration,
                       rng=args.seed)  # fmt: skip
    rows: list[dict[str, Any]] = [{str(k): v for k, v in r.items()} for r in df.to_dict("records")]
    for path in args.suite:
        field, cfg = recorded_field(_read(path, args), args)
        c = compare(field, args.trackers, cfg, duration=duration, rng=args.seed)
        rows += [{"profile": Path(path).name, "start_depth": c.start_depth, **r} for r in c.rows()]
    table = suite_table(rows)
    if args.json:
        emit_json(table.to_dict("records"))
    else:
        _write_table(table, args.out, args)
    if args.json and args.out:
        _write_table(table, args.out, args)
    return 0


def run(args: argparse.Namespace) -> int:
    """Run ``ctdkit compare``."""
    check_out(args)
    if args.suite is not None:
        return _run_suite(args)
    from ctdkit.trackers.comparison import compare, suite_table, to_markdown

    ds = load_input(args)
    if args.profile:
        source, config = args.profile, esc_config(args)
    else:
        source, config = recorded_field(ds, args)
    check_replay(args, config)
    result = compare(
        source,
        args.trackers,
        config,
        duration=args.duration,
        start_depth=args.start_depth,
        rng=args.seed,
    )
    rows = result.rows()
    if args.plot:
        from ctdkit.plot import plot_tracks, save

        save(plot_tracks(result), args.plot)
    if args.out:
        _write_table(suite_table(rows), args.out, args)
    if args.json:
        emit_json(rows)
        return 0
    first = next(iter(result.results.values()))
    span = float(first.series["time"].values[-1])
    print(
        f"start depth {result.start_depth:.2f} m, {span:.0f} s at dt = {config.dt:g} s, "
        f"limits {config.z_top:g}-{config.z_bottom:g} m, field {first.series.attrs['field']}"
    )
    print(to_markdown(suite_table(rows)))
    return 0
