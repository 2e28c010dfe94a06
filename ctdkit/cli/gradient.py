"""``ctdkit gradient FILE``: vertical gradient −dT/dz and its maximum."""

from __future__ import annotations

import argparse
from typing import Any

import numpy as np

from ctdkit.cli._common import (
    COUNT,
    POSITIVE,
    add_common,
    add_input,
    add_overwrite,
    check_out,
    emit_json,
)
from ctdkit.cli.prepare import load_cast


def register(sub: Any) -> None:
    """Add the ``gradient`` subcommand."""
    p = sub.add_parser(
        "gradient",
        help="vertical temperature gradient -dT/dz (first difference, moving average or bins)",
        description="Compute G = -dT/dz (positive where temperature falls with depth) of FILE and "
        "report the depth and value of its maximum.  A raw cast is first prepared (ctdkit "
        "prepare: in air, glitches, soak, loops and the up leg left out) and binned to 1 m; a "
        "binned cast gets the first difference.",
    )
    add_input(p)
    p.add_argument(
        "--method",
        choices=("auto", "diff", "moving-average", "bin"),
        default="auto",
        help="estimator (default auto: bin on a raw cast, diff on a binned one)",
    )
    p.add_argument(
        "--window",
        type=COUNT,
        default=10,
        metavar="N",
        help="moving-average window [points] (default 10)",
    )
    p.add_argument(
        "--spacing",
        type=POSITIVE,
        default=1.0,
        metavar="M",
        help="bin spacing [m] (default 1; the thesis fig. 4.7 uses 1.6)",
    )
    p.add_argument("--variable", default="temperature", help="temperature variable")
    p.add_argument(
        "--leg",
        choices=("auto", "all", "down", "up"),
        default="auto",
        help="samples of a raw cast to use (default auto: first down-leg)",
    )
    p.add_argument(
        "--no-prepare",
        action="store_true",
        help="do not prepare a raw cast (use every sample of the chosen leg)",
    )
    p.add_argument(
        "--despike",
        action="store_true",
        help="flag spikes with the thesis rule first and leave them out",
    )
    p.add_argument("--table", action="store_true", help="also print (or put in JSON) the profile")
    p.add_argument("--plot", metavar="PNG", help="save a plot of the gradient profile")
    add_overwrite(p)
    add_common(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run ``ctdkit gradient``."""
    import ctdkit

    check_out(args)
    ds = load_cast(args)
    if args.despike:
        ds = ctdkit.despike(ds, args.variable)
    g = ctdkit.vertical_gradient(
        ds,
        args.method,
        window=args.window,
        spacing=args.spacing,
        variable=args.variable,
        leg=args.leg,
        prepare=False if args.no_prepare else None,
    )
    method = str(g.attrs["gradient_method"])
    info: dict[str, Any] = {
        "method": method,
        "window": args.window if method == "moving-average" else None,
        "spacing": args.spacing if method == "bin" else None,
        "samples": {
            "used": g.attrs["gradient_samples_used"],
            "total": g.attrs["gradient_samples_total"],
            "which": g.attrs["gradient_samples"],
            "prepared": bool(g.attrs["gradient_prepared"]),
        },
        "n_levels": int(g.sizes["level"]),
        "z_max_gradient": g["z_max_gradient"].values,
        "max_gradient": g["max_gradient"].values,
    }
    if args.table:
        info["depth"] = g["depth"].values
        info["gradient"] = g["gradient"].values
    if args.plot:
        import ctdkit.plot

        ctdkit.plot.save(ctdkit.plot.plot_gradient(g, label=method), args.plot)
        info["plot"] = args.plot
    if args.json:
        emit_json(info)
        return 0
    z = np.atleast_1d(info["z_max_gradient"])
    v = np.atleast_1d(info["max_gradient"])
    print(f"method:          {method} ({info['n_levels']} levels)")
    used = info["samples"]
    print(f"samples:         {used['used']} of {used['total']} ({used['which']})")
    for k, (zk, vk) in enumerate(zip(z, v, strict=True)):
        tag = f"cast {k}: " if z.size > 1 else ""
        print(f"{tag}max gradient:  {vk:.4f} °C/m at {zk:.2f} m  (-dT/dz)")
    if args.table and g["depth"].ndim == 1:
        for zk, gk in zip(g["depth"].values, g["gradient"].values, strict=True):
            print(f"{zk:10.3f} {gk:10.4f}")
    if args.plot:
        print(f"wrote {args.plot}")
    return 0
