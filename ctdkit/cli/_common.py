"""Options and helpers shared by the subcommands."""

from __future__ import annotations

import argparse
import json
import math
import sys
from typing import Any

import numpy as np
import xarray as xr

__all__ = [
    "ESC_OPTIONS",
    "add_common",
    "add_input",
    "emit_json",
    "esc_config",
    "load_input",
    "parse_var_map",
    "recorded_field",
]


def add_common(p: argparse.ArgumentParser) -> None:
    """Add ``--json`` and ``--debug``."""
    p.add_argument("--json", action="store_true", help="print machine-readable JSON on stdout")
    p.add_argument("--debug", action="store_true", help="show the full traceback on errors")


def add_input(p: argparse.ArgumentParser, *, builtin: bool = True, required: bool = True) -> None:
    """Add FILE (or ``--profile NAME``), ``--var``, ``--latitude`` and ``--cast``."""
    nargs = "?" if (builtin or not required) else None
    p.add_argument("file", nargs=nargs, metavar="FILE", help="a cast file ctdkit reads")
    if builtin:
        p.add_argument(
            "--profile",
            metavar="NAME",
            help="a built-in profile instead of FILE (see ctdkit.datasets.names())",
        )
    p.add_argument(
        "--var",
        action="append",
        default=[],
        metavar="NAME=COLUMN",
        help="map an unrecognised column to a canonical variable (repeatable)",
    )
    p.add_argument("--latitude", type=float, metavar="DEG", help="latitude for pressure→depth [°N]")
    p.add_argument("--cast", type=int, metavar="N", help="cast number for files with several casts")


def parse_var_map(items: list[str]) -> dict[str, str]:
    """Parse repeated ``NAME=COLUMN`` options into a mapping."""
    out: dict[str, str] = {}
    for item in items:
        name, sep, column = item.partition("=")
        if not sep or not name.strip() or not column.strip():
            raise ValueError(f"--var expects NAME=COLUMN; found {item!r}")
        out[name.strip()] = column.strip()
    return out


def load_input(args: argparse.Namespace) -> xr.Dataset:
    """Read FILE (or the built-in ``--profile``) as a profile Dataset."""
    profile = getattr(args, "profile", None)
    if profile and args.file:
        raise ValueError("give FILE or --profile NAME, not both")
    if profile:
        from ctdkit import datasets

        ds = datasets.load(profile)
    elif args.file:
        from ctdkit.io import read

        ds = read(
            args.file,
            variables=parse_var_map(args.var) or None,
            latitude=args.latitude,
        )
    else:
        raise ValueError("no input: give FILE or --profile NAME")
    if args.cast is not None:
        if "cast" not in ds.dims:
            if args.cast != 0:
                raise ValueError(f"--cast {args.cast}: the input has a single cast (use 0)")
        else:
            n = ds.sizes["cast"]
            if not 0 <= args.cast < n:
                raise ValueError(f"--cast must be in 0…{n - 1}; found {args.cast}")
            ds = ds.isel(cast=args.cast)
            for key in ("latitude", "longitude", "start_time", "source_file"):
                if key in ds.variables and ds[key].ndim == 0:  # per-cast metadata -> attrs
                    value = ds[key].item()
                    if value is not None and value == value and value != "":
                        ds.attrs[key] = value
                    ds = ds.drop_vars(key)
    return ds


def _jsonable(value: Any) -> Any:
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return _jsonable(value.tolist())
    if isinstance(value, (np.bool_, bool)):
        return bool(value)
    if isinstance(value, (np.integer,)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        v = float(value)
        return v if math.isfinite(v) else None
    if isinstance(value, (np.datetime64,)):
        return str(value)
    return value


def emit_json(obj: Any) -> None:
    """Print ``obj`` as JSON (NaN/inf become ``null``)."""
    json.dump(_jsonable(obj), sys.stdout, indent=2, ensure_ascii=False)
    sys.stdout.write("\n")


#: ESCConfig fields set by the options of ``replay`` and ``compare`` (argparse dest = field).
ESC_OPTIONS = ("a1", "a2", "k_zeta", "omega", "phi", "dt", "z_top", "z_bottom", "noise")


def esc_config(args: argparse.Namespace, *, z_bottom: float | None = None) -> Any:
    """ESCConfig from the options given; ``z_bottom`` is the input's default for ``--z-bottom``."""
    from ctdkit.esc import ESCConfig

    changes = {f: getattr(args, f) for f in ESC_OPTIONS if getattr(args, f, None) is not None}
    if z_bottom is not None:
        changes.setdefault("z_bottom", z_bottom)
    return ESCConfig(**changes)


def recorded_field(ds: xr.Dataset, args: argparse.Namespace) -> tuple[Any, Any]:
    """A recorded cast as an ESC field (``--leg``, ``--time-varying``) and its ESCConfig.

    The config is :func:`ctdkit.esc.recorded.recorded_config` (the thesis's
    real-data gains, limits from the data's useful range); the options given
    override it.
    """
    from ctdkit.esc import field_from_dataset
    from ctdkit.esc.recorded import recorded_config

    field = field_from_dataset(ds, leg=args.leg, time_varying=args.time_varying)
    changes = {f: getattr(args, f) for f in ESC_OPTIONS if getattr(args, f, None) is not None}
    return field, recorded_config(field, **changes)
