"""``ctdkit qc FILE``: flag suspect samples (nothing dropped), print counts per reason.

The default (``--method auto``) prepares a raw cast (:func:`ctdkit.prepare`)
and runs the IOOS QARTOD tests (:func:`ctdkit.qartod`); a thermistor chain gets
the tests along time (:func:`ctdkit.chain_qc`).  ``thesis``, ``wild-edit`` and
``median-mad`` are the single tests as before.
"""

from __future__ import annotations

import argparse
from typing import Any

from ctdkit.cli._common import (
    COUNT,
    add_common,
    add_input,
    add_overwrite,
    check_out,
    number,
)
from ctdkit.cli.prepare import load_cast, write_and_emit

METHODS = ("auto", "qartod", "argo", "chain", "thesis", "wild-edit", "median-mad")
_FIELD = ("qartod", "argo", "chain")


#: A threshold option: a number > 0, or ``none`` to switch the test off.
_threshold = number(lo=0, lo_open=True, none=True)


def register(sub: Any) -> None:
    """Add the ``qc`` subcommand."""
    p = sub.add_parser(
        "qc",
        help="flag suspect samples (QARTOD, Argo, chain, thesis rule, Wild Edit, median/MAD) "
        "and count flags per reason",
        description="Flag suspect samples of FILE (nothing is dropped), print the number of "
        "samples and of flags per reason, optionally write the flagged Dataset.  The tests run "
        "along the samples in time order, over the whole record (both legs) unless --leg.",
    )
    add_input(p)
    p.add_argument(
        "--method",
        choices=METHODS,
        default="auto",
        help="QC tests (default auto: prepare + qartod on a cast, chain on a thermistor chain)",
    )
    p.add_argument(
        "--instrument",
        help="instrument class for the QARTOD limits (ctd, argo, thermistor, xbt, glider)",
    )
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
    ds = load_cast(args)
    if args.leg != "all":
        ds = ctdkit.select_leg(ds, args.leg)
    method = args.method
    if method == "auto":
        method = "chain" if ctdkit.qc.is_chain(ds) else "qartod"
    if method in _FIELD:
        return _run_field(args, ds, method)
    if method == "thesis":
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
    if write_and_emit(args, out, info):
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


def _run_field(args: argparse.Namespace, ds: Any, method: str) -> int:
    """QARTOD, Argo or chain tests (with ``prepare`` on a raw cast); QARTOD-scale flags."""
    import ctdkit

    if method == "chain":
        out = ctdkit.chain_qc(ds, args.variable)
    else:
        out = ctdkit.prepare(ds)
        if method == "qartod":
            out = ctdkit.qartod(out, args.variable, instrument=args.instrument)
        else:
            out = ctdkit.argo_qc(out, args.variable)
    info: dict[str, Any] = ctdkit.flag_report(out, args.variable)
    in_air = info["flags"].get("in_air", 0)
    in_water = info["n_samples"] - in_air
    info = {
        **info,
        "n_in_water": in_water,
        "percent_flagged_in_water": 100.0 * (info["n_flagged"] - in_air) / max(1, in_water),
        "variable": args.variable,
        "method": method,
        "prepared": ctdkit.qc.PREPARE_FLAG in out.variables,
    }
    if write_and_emit(args, out, info):
        return 0
    print(f"samples:  {info['n_samples']} ({args.variable}, method {method})")
    print(
        f"flagged:  {info['n_flagged']} bad ({in_air} in air; "
        f"{info['percent_flagged_in_water']:.2f} % of the samples in water)"
    )
    if info["n_unused"]:
        print(f"unused:   {info['n_unused']} good but not the down profile (soak, loops, up leg)")
    for reason, count in info["flags"].items():
        if count:
            print(f"  {reason + ':':<26}{count}")
    if args.out:
        print(f"wrote {args.out}")
    return 0
