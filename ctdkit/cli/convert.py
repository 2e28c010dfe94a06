"""``ctdkit convert FILE OUT.nc``: any cast file to ctdkit CF netCDF."""

from __future__ import annotations

import argparse
from typing import Any

from ctdkit.cli._common import (
    add_common,
    add_depth,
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
    add_depth(p)
    p.add_argument(
        "out", metavar="OUT.nc", help="netCDF file to write ('-': netCDF bytes to standard output)"
    )
    add_overwrite(p)
    add_common(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run ``ctdkit convert``."""
    from ctdkit.io import write_netcdf

    if args.out != "-":
        check_out(args)
    ds = load_input(args, series=True)
    if args.out == "-":
        return _to_stdout(ds)
    write_netcdf(ds, args.out, overwrite=args.overwrite, inputs=[args.file])
    if args.json:
        emit_json({"out": args.out, "samples": int(ds["temperature"].size)})
    else:
        print(f"wrote {args.out} ({int(ds['temperature'].size)} samples)")
    return 0


def _to_stdout(ds: Any) -> int:
    """Write the netCDF bytes to standard output; refuse a terminal."""
    import shutil
    import sys
    import tempfile
    from pathlib import Path

    from ctdkit.io import write_netcdf

    if sys.stdout.isatty():
        print(
            "ctdkit convert: error: OUT '-' writes binary netCDF to standard output, "
            "which is a terminal; redirect it (> cast.nc) or pipe it",
            file=sys.stderr,
        )
        return 1
    with tempfile.TemporaryDirectory(prefix="ctdkit-stdout-") as tmp:
        spool = Path(tmp) / "out.nc"
        write_netcdf(ds, spool)
        sys.stdout.flush()
        with spool.open("rb") as src:
            shutil.copyfileobj(src, sys.stdout.buffer)
        sys.stdout.buffer.flush()
    return 0
