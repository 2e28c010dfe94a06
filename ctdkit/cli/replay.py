"""``ctdkit replay``: replay ESC tracking of the maximum gradient on a cast or built-in profile."""

from __future__ import annotations

import argparse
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
    recorded_field,
    write_out,
)

#: Keys of ``--json`` (a contract).
JSON_KEYS = (
    "z_hat_final",
    "z_hat_maf_final",
    "gradient_final",
    "z_true",
    "max_gradient_true",
    "t_converge_s",
    "steady_state_error_m",
    "rms_error_m",
    "crossings",
    "energy_J",
    "duration_s",
    "t_first_lock_s",
    "fraction_within_1m",
    "converged",
    "z_true_global",
    "z_true_local",
    "maximum_held",
    "z_true_second",
    "second_fraction",
    "z_true_flat",
    "note",
    "mission",
    "config",
)


#: Mission choices (``ctdkit.esc.MISSIONS``; kept here so that building the parser
#: does not import numba).
MISSIONS = ("esc", "profiles-then-esc", "profiles-surface-esc")


def register(sub: Any) -> None:
    """Add the ``replay`` subcommand."""
    p = sub.add_parser(
        "replay",
        help="replay ESC thermocline tracking on a cast or built-in profile",
        description="Simulate the profiler tracking the maximum temperature gradient by "
        "Extremum Seeking Control (thesis ch. 6-7) through FILE (its first down leg, "
        "binned) or a built-in --profile.",
    )
    add_input(p)
    p.add_argument(
        "--A1", dest="a1", type=FINITE, help="demodulation amplitude (0.5; FILE: 0.1, §7.3)"
    )
    p.add_argument(
        "--A2", dest="a2", type=FINITE, help="perturbation amplitude [m] (1; FILE: 1.25)"
    )
    p.add_argument("--K-zeta", dest="k_zeta", type=FINITE, help="integrator gain (10; FILE: 3)")
    p.add_argument("--omega", type=POSITIVE, help="perturbation frequency [rad/s] (0.21)")
    p.add_argument("--phi", type=FINITE, help="demodulation phase [rad] (0)")
    p.add_argument(
        "--duration",
        type=POSITIVE,
        metavar="S",
        help="time [s] (2500; FILE with the default mission: four profiles + 1500 s)",
    )
    p.add_argument("--start-depth", type=DEPTH, metavar="M", help="start depth [m]")
    p.add_argument("--dt", type=POSITIVE, metavar="S", help="step [s] (0.001)")
    p.add_argument("--z-top", type=DEPTH, metavar="M", help="upper limit [m] (0.675)")
    p.add_argument(
        "--z-bottom",
        type=DEPTH,
        metavar="M",
        help="lower limit [m] (default 30 for built-ins; FILE: the data's useful range, "
        "10 m below the deepest gradient of 20%% of the maximum, at least 30 m)",
    )
    p.add_argument("--noise", type=number(lo=0), metavar="SIGMA", help="sensor noise [°C] (0)")
    p.add_argument("--seed", type=SEED, metavar="S", help="seed of the sensor noise")
    p.add_argument(
        "--mission",
        choices=MISSIONS,
        help="mission logic (fig. 3.5; default esc, FILE: profiles-surface-esc starting the ESC "
        "at the largest measured gradient)",
    )
    p.add_argument("--leg", choices=("down", "up"), default="down", help="leg of FILE to use")
    p.add_argument(
        "--time-varying", action="store_true", help="use every leg/cast of FILE as T(z, t)"
    )
    p.add_argument(
        "--plot",
        metavar="PNG",
        help="save a figure like thesis fig. 6.31/7.2 (--time-varying: a T(z, t) section)",
    )
    p.add_argument("--out", metavar="OUT.nc", help="write the time series to netCDF")
    add_overwrite(p)
    add_common(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run ``ctdkit replay``."""
    import sys

    from ctdkit import datasets
    from ctdkit.esc import replay
    from ctdkit.esc.mission import STATE_CODES
    from ctdkit.esc.recorded import NEAR_EQUAL

    if args.profile and args.file:
        raise ValueError("give FILE or --profile NAME, not both")
    check_out(args)
    if args.profile or not args.file:
        if not args.profile:
            raise ValueError("no input: give FILE or --profile NAME")
        source: Any = datasets.analytic(args.profile)
        cfg = esc_config(args)  # built-ins: table 6.3 (z_bottom = 30 m unless --z-bottom)
    else:
        source, cfg = recorded_field(load_input(args), args)
    check_replay(args, cfg)
    result = replay(
        source,
        cfg,
        duration=args.duration,
        start_depth=args.start_depth,
        mission=args.mission,
        time_varying=args.time_varying,
        rng=args.seed,
    )
    summary = result.summary()
    if args.out:
        write_out(args, args.out, result.series.to_netcdf)
    if args.plot:
        from ctdkit.plot import plot_replay, save

        save(plot_replay(result), args.plot)
    if summary["note"] is not None:
        print(f"ctdkit replay: not converged: {summary['note']}", file=sys.stderr)
    if summary["z_true_flat"] is not None:
        top, bottom = summary["z_true_flat"]
        print(
            f"ctdkit replay: the largest gradient is flat from {top:.2f} to {bottom:.2f} m "
            "(sparse levels or a diffuse thermocline): the data place the thermocline in "
            "that layer, not at a depth",
            file=sys.stderr,
        )
    if (summary["second_fraction"] or 0.0) >= NEAR_EQUAL:
        print(
            f"ctdkit replay: two near-equal maxima: {summary['z_true_global']:.2f} m and "
            f"{summary['z_true_second']:.2f} m ({summary['second_fraction']:.0%} of the "
            "first): which is the thermocline depends on the scale it is measured at",
            file=sys.stderr,
        )
    if args.json:
        emit_json({k: summary[k] for k in JSON_KEYS})
        return 0
    m, c = summary, summary["config"]
    start = "default" if args.start_depth is None else f"{args.start_depth:g} m"
    esc = result.series["state"].values == STATE_CODES["esc"]
    if args.start_depth is None and esc.any():  # the default's value: where ESC began
        start = f"{float(result.series['z'].values[esc.argmax()]):.2f} m (default)"
    print(f"field:             {result.field.name}")
    print(f"mission:           {result.mission}, {m['duration_s']:g} s at dt = {cfg.dt:g} s")
    print(
        f"config:            A1 {c['a1']:g}, A2 {c['a2']:g} m, K_zeta {c['k_zeta']:g}, "
        f"omega {c['omega']:g} rad/s, phi {c['phi']:g}, Kp {c['kp']:g}, "
        f"z {c['z_top']:g}-{c['z_bottom']:g} m, start {start}, "
        f"start_fraction {c['start_fraction']:g}, noise {c['noise']:g} °C, "
        f"dist {c['dist']:g} m, thrusters {c['thrusters']}"
    )
    print(f"z_hat / z_hat_MAF: {m['z_hat_final']:.3f} / {m['z_hat_maf_final']:.3f} m")
    print(f"true max gradient: {m['max_gradient_true']:.4f} °C/m at {m['z_true']:.3f} m")
    held = "the global maximum" if m["maximum_held"] == "global" else "a local maximum"
    print(
        f"maxima:            global {m['z_true_global']:.2f} m, nearest local "
        f"{m['z_true_local']:.2f} m (holds {held})"
        + (
            ""
            if m["z_true_second"] is None
            else f", second {m['z_true_second']:.2f} m ({m['second_fraction']:.0%})"
        )
    )
    print(f"measured gradient: {m['gradient_final']:.4f} °C/m")
    t_c = m["t_converge_s"]
    print(f"converged at:      {'never' if t_c is None else f'{t_c:.1f} s'}")
    print(f"steady-state err:  {m['steady_state_error_m']:.4f} m")
    print(f"RMS depth error:   {m['rms_error_m']:.3f} m")
    print(f"crossings:         {m['crossings']}")
    print(f"energy:            {m['energy_J']:.1f} J")
    return 0
