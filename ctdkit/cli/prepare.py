"""``ctdkit prepare FILE OUT.nc``: flag what is not the down profile of a raw cast."""

from __future__ import annotations

import argparse
from typing import Any

from ctdkit.cli._common import (
    FINITE,
    POSITIVE,
    add_common,
    add_input,
    add_overwrite,
    check_out,
    emit_json,
    load_input,
)


def register(sub: Any) -> None:
    """Add the ``prepare`` subcommand."""
    p = sub.add_parser(
        "prepare",
        help="flag in-air samples, pressure glitches, the surface soak, loops and the up leg "
        "of a raw cast (SBE Loop Edit); write the flagged Dataset",
        description="Prepare a raw cast for analysis: every step adds flags to 'prepare_flag' "
        "(nothing is deleted) and a history line; ctdkit's analyses leave the flagged samples "
        "out.  A binned cast or a chain is written unchanged.",
    )
    add_input(p, builtin=False)
    p.add_argument("out", metavar="OUT.nc", help="netCDF file to write")
    add_overwrite(p)
    for step, what in (
        ("in-air", "samples in air"),
        ("glitches", "pressure glitches"),
        ("soak", "the surface soak"),
        ("down-leg", "samples after the bottom"),
        ("loops", "loops and slow samples (Loop Edit)"),
        ("stuck", "stuck values"),
    ):
        p.add_argument(
            f"--no-{step}",
            action="store_true",
            help=f"do not flag {what}",
            dest=f"no_{step.replace('-', '_')}",
        )
    p.add_argument("--min-pressure", type=FINITE, default=0.0, help="in air below [dbar]")
    p.add_argument(
        "--min-velocity",
        type=POSITIVE,
        help="fixed minimum descent rate [m/s] (default 20 %% of the median rate)",
    )
    p.add_argument("--max-soak-depth", type=POSITIVE, default=20.0, help="deepest soak [m]")
    add_common(p)
    p.set_defaults(func=run)


def load_cast(args: argparse.Namespace) -> Any:
    """:func:`load_input` with the file name in ``attrs['source_file']`` (errors name it)."""
    ds = load_input(args)
    if getattr(args, "file", None):
        ds.attrs.setdefault("source_file", str(args.file))
    return ds


def write_and_emit(args: argparse.Namespace, out: Any, info: dict[str, Any]) -> bool:
    """Write ``--out`` if given (noted in ``info``); print JSON with ``--json`` (then True)."""
    if getattr(args, "out", None):
        from ctdkit.io import write_netcdf

        inputs = [args.file] if getattr(args, "file", None) not in (None, "-") else []
        write_netcdf(out, args.out, overwrite=getattr(args, "overwrite", False), inputs=inputs)
        info["out"] = args.out
    if args.json:
        emit_json(info)
    return bool(args.json)


def run(args: argparse.Namespace) -> int:
    """Run ``ctdkit prepare``."""
    import ctdkit

    check_out(args)
    ds = load_cast(args)
    out = ctdkit.prepare(
        ds,
        in_air=not args.no_in_air,
        glitches=not args.no_glitches,
        surface_soak=not args.no_soak,
        down_leg=not args.no_down_leg,
        loops=not args.no_loops,
        stuck=not args.no_stuck,
        min_pressure=args.min_pressure,
        min_velocity=args.min_velocity,
        max_soak_depth=args.max_soak_depth,
    )
    info: dict[str, Any] = ctdkit.prepare_summary(out)
    if write_and_emit(args, out, info):
        return 0
    if not info["prepared"]:
        print("not one raw cast (binned, a stack or a chain): written unchanged")
    else:
        print(f"samples:  {info['n_samples']}")
        print(f"used:     {info['n_used']} (down profile in water)")
        print(f"bad:      {info['n_bad']}; not the down profile: {info['n_unused']}")
        for reason, count in info["flags"].items():
            if count:
                print(f"  {reason + ':':<18}{count}")
    print(f"wrote {args.out}")
    return 0
