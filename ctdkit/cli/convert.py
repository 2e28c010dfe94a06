"""``ctdkit convert FILE OUT.nc``: any cast file to ctdkit CF netCDF."""

from __future__ import annotations

import argparse
from typing import Any

from ctdkit.cli._common import (
    add_common,
    add_input,
    add_overwrite,
    check_out,
    emit_json,
    load_input,
)


def register(sub: Any) -> None:
    """Add the ``convert`` subcommand."""
    p = sub.add_parser(
        "convert",
        help="convert a cast file to CF netCDF (lossless round trip with ctdkit.read)",
        description="Read FILE and write it as CF netCDF to OUT.",
    )
    add_input(p, builtin=False)
    p.add_argument("out", metavar="OUT.nc", help="netCDF file to write")
    add_overwrite(p)
    add_common(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run ``ctdkit convert``."""
    from ctdkit.io import write_netcdf

    check_out(args)
    ds = load_input(args)
    write_netcdf(ds, args.out, overwrite=args.overwrite, inputs=[args.file])
    if args.json:
        emit_json({"out": args.out, "samples": int(ds["temperature"].size)})
    else:
        print(f"wrote {args.out} ({int(ds['temperature'].size)} samples)")
    return 0
