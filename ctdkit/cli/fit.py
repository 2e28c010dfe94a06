"""``ctdkit fit FILE``: fit a thermocline model to each cast of a file."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

import numpy as np

from ctdkit.cli._common import (
    add_common,
    add_input,
    add_overwrite,
    check_out,
    emit_json,
    load_input,
    select_cast,
)
from ctdkit.fit import ThermoclineFit, fit_thermocline, fitted_dataset
from ctdkit.thermocline import MODELS, STATUS_MESSAGES

#: Short name of each failure (the summary line counts them).
REASONS = {
    1: "too few points",
    2: "no thermocline",
    3: "did not converge",
    4: "no peak",
    5: "poor fit",
}
#: A batch of more casts than this shows a progress bar (when stderr is a terminal).
PROGRESS_CASTS = 500
#: Casts per step of the progress bar.
PROGRESS_CHUNK = 250


def register(sub: Any) -> None:
    """Add the ``fit`` subcommand."""
    p = sub.add_parser(
        "fit",
        help="fit a thermocline model (six-parameter, three-parameter, three-layer, tanh, "
        "logistic) to each cast",
        description="Fit a parametric thermocline model to FILE (or a built-in --profile): "
        "one result per cast. Gradients are -dT/dz [°C/m], depths in m positive down. "
        "stderr ends with one summary line; exit status 1 when no cast could be fitted.",
    )
    add_input(p)
    p.add_argument("--model", default="six-parameter", choices=list(MODELS), help="model to fit")
    p.add_argument("--variable", default="temperature", help="temperature variable to fit")
    p.add_argument(
        "--plot", metavar="PNG", help="draw the cast, the fit, the gradient and the residuals"
    )
    p.add_argument("--out", metavar="OUT.nc", help="write the fitted parameters to netCDF")
    p.add_argument(
        "--no-prepare",
        dest="prepare",
        action="store_false",
        help="fit the samples as read (after their QC flags): skip ctdkit.prepare's "
        "bad-sample rules on a raw cast (in air, pressure glitches, stuck values); "
        "fit_thermocline(prepare=False)",
    )
    add_overwrite(p)
    add_common(p)
    p.set_defaults(func=run)


def summary_line(fit: ThermoclineFit) -> str:
    """``fitted 156 of 162 casts: 4 poor fit, 2 no thermocline`` (and the held peaks).

    Notes on fitted casts (peaks held at the binned maximum, no column fit) follow
    in parentheses, ``(of the 156 fitted: ...)`` after a list of failures.

    Examples
    --------
    >>> from ctdkit import datasets, fit_thermocline
    >>> summary_line(fit_thermocline(datasets.load("tanh"), model="tanh"))
    'fitted 1 of 1 cast'
    """
    status = np.atleast_1d(np.asarray(fit.status))
    n = status.size
    ok = int(np.atleast_1d(fit.success).sum())
    line = f"fitted {ok} of {n} cast{'s' if n != 1 else ''}"
    parts = [
        f"{int((status == k).sum())} {why}" for k, why in REASONS.items() if (status == k).any()
    ]
    notes = []
    held = int((status == 6).sum())
    if held:
        notes.append(f"{held} with the peak held at the binned maximum")
    nocol = int((np.atleast_1d(fit.success) & ~np.atleast_1d(fit.column)).sum())
    if nocol and fit.model != "three-parameter":
        notes.append(f"{nocol} without a column fit, so without layer parameters")
    if parts:
        line += ": " + ", ".join(parts)
    if notes:  # about fitted casts: not to be read as a breakdown of the failures before
        line += f" ({f'of the {ok} fitted: ' if parts else ''}" + "; ".join(notes) + ")"
    return line


def _fit(ds: Any, args: argparse.Namespace) -> ThermoclineFit:
    """Fit every cast; a long batch on a terminal in chunks, with a progress bar."""
    n = ds.sizes.get("cast", 1) if "cast" in ds["temperature"].dims else 1
    if n <= PROGRESS_CASTS or not sys.stderr.isatty():
        return fit_thermocline(ds, model=args.model, variable=args.variable, prepare=args.prepare)
    from tqdm import tqdm

    parts = []
    with tqdm(total=n, unit="cast", desc="ctdkit fit", file=sys.stderr) as bar:
        for i in range(0, n, PROGRESS_CHUNK):
            chunk = ds.isel(cast=slice(i, i + PROGRESS_CHUNK))
            parts.append(
                fit_thermocline(
                    chunk, model=args.model, variable=args.variable, prepare=args.prepare
                )
            )
            bar.update(chunk.sizes["cast"])
    return ThermoclineFit.concat(parts)


def _title(args: argparse.Namespace, ds: Any) -> str:
    """The plot's title: the file name, and the cast (with its time) chosen by ``--cast``."""
    title = Path(args.file).name if args.file else str(args.profile)
    if getattr(args, "cast", None) is None:
        return title
    title += f", cast {args.cast}"
    t = ds["time"].values if "time" in ds.variables and ds["time"].size == 1 else None
    if t is not None and np.issubdtype(t.dtype, np.datetime64) and not np.isnat(t.ravel()[0]):
        title += f" ({np.datetime_as_string(t.ravel()[0], unit='m').replace('T', ' ')})"
    return title


def run(args: argparse.Namespace) -> int:
    """Run ``ctdkit fit``."""
    check_out(args)
    ds = load_input(args)
    if args.plot and args.cast is None and ds.sizes.get("cast") == 1:
        args.cast = 0  # a file of one cast along a cast dimension (an Argo profile): plot it
        ds = select_cast(ds, 0)
    fit = _fit(ds, args)
    summary = fit.summary()
    if not fit.is_batch and not fit.success:
        print(f"ctdkit fit: warning: {fit.message}", file=sys.stderr)
    elif not fit.is_batch and fit.message != STATUS_MESSAGES[0]:  # a success with a remark
        print(f"ctdkit fit: note: {fit.message}", file=sys.stderr)
    if args.out or args.plot:
        out = fitted_dataset(ds, fit)
    if args.out:
        from ctdkit.io import write_netcdf

        write_netcdf(out, args.out, overwrite=args.overwrite, inputs=[args.file])
    if args.plot:
        if fit.is_batch:
            raise ValueError("--plot draws one cast: choose it with --cast N")
        from ctdkit.plot import plot_thermocline_fit, save

        title = _title(args, ds)
        save(plot_thermocline_fit(out["depth"], out[args.variable], fit, title=title), args.plot)
    if args.json:
        emit_json(summary)
    else:
        rows = summary if isinstance(summary, list) else [summary]
        for i, row in enumerate(rows):
            head = f"cast {i}: " if fit.is_batch else ""
            body = ", ".join(
                f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}"
                for k, v in row.items()
                if k != "message"
            )
            print(f"{head}{args.model}: {body}")
    print(f"ctdkit fit: {summary_line(fit)}", file=sys.stderr)
    return 0 if np.any(fit.success) else 1
