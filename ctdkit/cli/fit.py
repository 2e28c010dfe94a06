"""``ctdkit fit FILE``: fit a thermocline model to each cast of a file."""

from __future__ import annotations

import argparse
import sys
from typing import Any

import numpy as np

from ctdkit.cli._common import (
    add_common,
    add_input,
    add_overwrite,
    check_out,
    emit_json,
    load_input,
)
from ctdkit.fit import fit_thermocline, fitted_dataset
from ctdkit.thermocline import MODELS


def register(sub: Any) -> None:
    """Add the ``fit`` subcommand."""
    p = sub.add_parser(
        "fit",
        help="fit a thermocline model (six-parameter, three-parameter, three-layer, tanh, "
        "logistic) to each cast",
        description="Fit a parametric thermocline model to FILE (or a built-in --profile): "
        "one result per cast. Gradients are -dT/dz [°C/m], depths in m positive down.",
    )
    add_input(p)
    p.add_argument("--model", default="six-parameter", choices=list(MODELS), help="model to fit")
    p.add_argument("--variable", default="temperature", help="temperature variable to fit")
    p.add_argument("--plot", metavar="PNG", help="draw the cast, the fit and the gradient")
    p.add_argument("--out", metavar="OUT.nc", help="write the fitted parameters to netCDF")
    add_overwrite(p)
    add_common(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run ``ctdkit fit``."""
    check_out(args)
    ds = load_input(args)
    fit = fit_thermocline(ds, model=args.model, variable=args.variable)
    summary = fit.summary()
    messages = np.atleast_1d(np.asarray(fit.message, dtype=object))
    for i, (ok, msg) in enumerate(zip(np.atleast_1d(fit.success), messages, strict=True)):
        where = f"cast {i}: " if fit.is_batch else ""
        if not ok:
            print(f"ctdkit fit: warning: {where}{msg}", file=sys.stderr)
        elif msg != "converged":  # a success with a remark (the peak held)
            print(f"ctdkit fit: note: {where}{msg}", file=sys.stderr)
    if args.out or args.plot:
        out = fitted_dataset(ds, fit)
    if args.out:
        from ctdkit.io import write_netcdf

        write_netcdf(out, args.out, overwrite=args.overwrite, inputs=[args.file])
    if args.plot:
        if fit.is_batch:
            raise ValueError("--plot draws one cast: choose it with --cast N")
        from ctdkit.plot import plot_thermocline_fit, save

        title = args.file or args.profile
        save(plot_thermocline_fit(out["depth"], out[args.variable], fit, title=title), args.plot)
    if args.json:
        emit_json(summary)
        return 0
    rows = summary if isinstance(summary, list) else [summary]
    for i, row in enumerate(rows):
        head = f"cast {i}: " if fit.is_batch else ""
        body = ", ".join(
            f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}" for k, v in row.items()
        )
        print(f"{head}{args.model}: {body}")
    return 0
