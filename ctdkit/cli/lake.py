"""``ctdkit lake FILE.wtr``: rLakeAnalyzer's descriptors of each profile, as JSON or CSV."""

from __future__ import annotations

import argparse
import csv
import math
import sys
from typing import Any

import numpy as np

from ctdkit.cli._common import add_input, emit_json, load_input, number

#: Output keys, in column order (the issue's contract).
KEYS = (
    "time",
    "thermocline_depth",
    "metalimnion_top",
    "metalimnion_bottom",
    "schmidt_stability",
    "center_buoyancy",
)


def register(sub: Any) -> None:
    """Add the ``lake`` subcommand."""
    p = sub.add_parser(
        "lake",
        help="lake descriptors per profile (rLakeAnalyzer parity): thermocline, metalimnion, "
        "Schmidt stability, centre of buoyancy",
        description="One row per profile of FILE (an rLakeAnalyzer .wtr chain or any cast "
        "file): time, thermocline_depth [m] (density-based, seasonal, as rLakeAnalyzer's "
        "thermo.depth), metalimnion_top/bottom [m] (meta.depths, slope 0.1 kg/m3/m), "
        "schmidt_stability [J/m2] (with --bathymetry), center_buoyancy [m]. Null/NaN where "
        "rLakeAnalyzer gives NA (mixed profiles: temperature range < --mixed-cutoff).",
    )
    add_input(p, builtin=False)
    p.add_argument("--bathymetry", metavar="FILE.bth", help="hypsography for Schmidt stability")
    p.add_argument(
        "--mixed-cutoff",
        type=number(lo=0),
        default=1.0,
        metavar="DEGC",
        help="mixed below this temperature range [°C] (1.0)",
    )
    p.add_argument(
        "--nonseasonal",
        action="store_true",
        help="thermocline and metalimnion around the strongest density gradient, not the "
        "seasonal peak (rLakeAnalyzer seasonal=FALSE)",
    )
    fmt = p.add_mutually_exclusive_group(required=True)
    fmt.add_argument("--json", action="store_true", help="JSON list of rows on stdout")
    fmt.add_argument("--csv", action="store_true", help="CSV on stdout (NaN where NA)")
    p.add_argument("--debug", action="store_true", help="show the full traceback on errors")
    p.set_defaults(func=run)


def rows(ds: Any, bathymetry: Any = None, **kwargs: Any) -> list[dict[str, Any]]:
    """One dict per profile with :data:`KEYS` (``schmidt_stability`` only with a bathymetry)."""
    from ctdkit.lake import lake_descriptors

    out = lake_descriptors(ds, bathymetry=bathymetry, **kwargs)
    n = int(np.prod([out.sizes[d] for d in out["thermocline_depth"].dims], dtype=int))
    times: list[str | None]
    if "time" in out.coords:
        times = list(np.atleast_1d(out["time"].values).astype("datetime64[s]").astype(str))
    else:  # one cast: its start time from the header (a .cnv's NMEA/system time)
        times = [_start_time(out.attrs.get("start_time")) if n == 1 else None] * n
    table: list[dict[str, Any]] = []
    cols = {k: np.atleast_1d(out[k].values).ravel() for k in KEYS[1:] if k in out}
    for i in range(n):
        row: dict[str, Any] = {"time": None if times[i] is None else str(times[i])}
        row.update({k: float(v[i]) for k, v in cols.items()})
        table.append(row)
    return table


def _start_time(value: Any) -> str | None:
    """``start_time`` attribute as ``YYYY-MM-DDTHH:MM:SS`` (UTC), or None."""
    if value is None:
        return None
    try:
        return str(np.datetime64(str(value).strip().rstrip("Z"), "s"))
    except ValueError:
        return None


def run(args: argparse.Namespace) -> int:
    """Run ``ctdkit lake``."""
    from ctdkit.lake import read_bth

    ds = load_input(args)
    bth = read_bth(args.bathymetry) if args.bathymetry else None
    table = rows(ds, bth, seasonal=not args.nonseasonal, mixed_cutoff=args.mixed_cutoff)
    if args.json:
        emit_json(table)
        return 0
    keys = [k for k in KEYS if k in table[0]] if table else list(KEYS)
    writer = csv.DictWriter(sys.stdout, fieldnames=keys, lineterminator="\n")
    writer.writeheader()
    for row in table:
        writer.writerow(
            {
                k: ("NaN" if isinstance(v, float) and math.isnan(v) else ("" if v is None else v))
                for k, v in row.items()
            }
        )
    return 0
