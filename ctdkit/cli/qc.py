"""``ctdkit qc FILE``: flag spikes (nothing dropped), print counts per reason."""

from __future__ import annotations

import argparse
from typing import Any

from ctdkit.cli._common import (
    COUNT,
    add_common,
    add_input,
    add_overwrite,
    check_out,
    emit_json,
    load_input,
    number,
)

METHODS = ("thesis", "wild-edit", "median-mad")


#: A threshold option: a number > 0, or ``none`` to switch the test off.
_threshold = number(lo=0, lo_open=True, none=True)


def register(sub: Any) -> None:
    """Add the ``qc`` subcommand."""
    p = sub.add_parser(
        "qc",
        help="flag spikes (thesis rule, Wild Edit or median/MAD) and count flags per reason",
        description="Flag suspect samples of FILE (nothing is dropped), print the number of "
        "samples and of flags per reason, optionally write the flagged Dataset.  The tests run "
        "along the samples in time order, over the whole record (both legs) unless --leg.",
    )
    add_input(p)
    p.add_argument("--method", choices=METHODS, default="thesis", help="QC test (default thesis)")
    p.add_argument("--variable", default="temperature", help="variable to test")
    p.add_argument(
        "--max-dt", type=_threshold, default=0.5, help="thesis: temperature jump [°C] (none: off)"
    )
    p.add_argument(
        "--max-dz",
        type=_threshold,
        default=0.5,
        help="thesis: depth jump [m] (none: off; use it for binned casts)",
    )
    p.add_argument("--max-dtdz", type=_threshold, default=2.0, help="thesis: |dT/dZ| [°C/m]")
    p.add_argument("--max-run", type=COUNT, help="thesis: re-anchor after N rejections in a row")
    p.add_argument(
        "--leg",
        choices=("all", "down", "up"),
        default="all",
        help="test one leg of a raw cast only (default all samples)",
    )
    p.add_argument("--out", metavar="OUT.nc", help="write the flagged Dataset as netCDF")
    add_overwrite(p)
    add_common(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run ``ctdkit qc``."""
    import ctdkit

    check_out(args)
    ds = load_input(args)
    if args.leg != "all":
        ds = ctdkit.select_leg(ds, args.leg)
    if args.method == "thesis":
        out = ctdkit.despike(
            ds,
            args.variable,
            max_dt=args.max_dt,
            max_dz=args.max_dz,
            max_dtdz=args.max_dtdz,
            max_run=args.max_run,
        )
    elif args.method == "wild-edit":
        out = ctdkit.wild_edit(ds, args.variable)
    else:
        out = ctdkit.median_mad(ds, args.variable)
    info: dict[str, Any] = ctdkit.qc_summary(out, args.variable)
    info = {**info, "variable": args.variable, "method": args.method}
    if args.out:
        from ctdkit.io import write_netcdf

        write_netcdf(out, args.out, overwrite=args.overwrite, inputs=[args.file])
        info["out"] = args.out
    if args.json:
        emit_json(info)
        return 0
    kept = info["n_samples"] - info["n_flagged"]
    print(f"samples:  {info['n_samples']} ({args.variable}, method {args.method})")
    print(f"flagged:  {info['n_flagged']} (kept {kept})")
    for reason, count in info["flags"].items():
        if count:
            print(f"  {reason + ':':<18}{count}")
    if args.out:
        print(f"wrote {args.out}")
    return 0
