"""``ctdkit derive FILE OUT.nc``: add TEOS-10 variables (S_A, Θ, σ0, ρ, N²) and write netCDF."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from ctdkit.cli._common import (
    add_common,
    add_input,
    add_overwrite,
    check_out,
    emit_json,
    load_input,
    number,
)

#: A longitude [°E]: −180 … 360 (both conventions).
LONGITUDE = number(lo=-180, hi=360)


def register(sub: Any) -> None:
    """Add the ``derive`` subcommand."""
    p = sub.add_parser(
        "derive",
        help="add TEOS-10 variables (gsw): salinity from conductivity, S_A, Θ, σ0, ρ, N²",
        description="Read FILE, add TEOS-10 variables computed with gsw (practical salinity "
        "from conductivity when there is no salinity, Absolute Salinity with the cast's "
        "position, Conservative Temperature, sigma0, in-situ density, N² between levels) "
        "and write them to OUT.nc (CF netCDF). The position comes from the file or from "
        "--latitude/--longitude; it is never assumed. --freshwater: a lake (S_A = 0).",
    )
    add_input(p, builtin=False)
    p.add_argument("out", metavar="OUT.nc", help="netCDF file to write")
    p.add_argument(
        "--longitude", type=LONGITUDE, metavar="DEG", help="longitude of the cast [°E, -180…360]"
    )
    p.add_argument("--freshwater", action="store_true", help="fresh water: S_A = 0, no position")
    p.add_argument(
        "--salinity-from",
        choices=("auto", "salinity", "conductivity"),
        default="auto",
        help="practical salinity source (auto: salinity if present, else conductivity)",
    )
    add_overwrite(p)
    add_common(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run ``ctdkit derive``."""
    from ctdkit.io import write_netcdf
    from ctdkit.ocean import derive

    check_out(args)  # before any work: an existing OUT.nc, or OUT.nc is FILE
    ds = load_input(args)
    out = derive(
        ds,
        latitude=args.latitude,
        longitude=args.longitude,
        freshwater=args.freshwater,
        salinity_from=args.salinity_from,
    )
    write_netcdf(out, args.out, overwrite=args.overwrite, inputs=[args.file])
    added = [str(v) for v in out.data_vars if v not in ds.data_vars]
    if args.json:
        emit_json({"out": str(args.out), "added": added})
    else:
        print(f"ctdkit derive: wrote {args.out} (+ {', '.join(added)})", file=sys.stdout)
    return 0
