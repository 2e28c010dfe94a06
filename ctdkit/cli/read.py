"""``ctdkit read FILE``: summary of a cast file."""

from __future__ import annotations

import argparse
from typing import Any

import numpy as np
import xarray as xr

from ctdkit.cli._common import add_common, add_depth, add_input, emit_json, load_input


def register(sub: Any) -> None:
    """Add the ``read`` subcommand."""
    p = sub.add_parser(
        "read",
        help="summarise a cast file (casts, samples, variables, depth range, metadata)",
        description="Read FILE (or a built-in --profile) and print a summary.",
    )
    add_input(p)
    add_depth(p)
    add_common(p)
    p.set_defaults(func=run)


def summary(ds: xr.Dataset) -> dict[str, Any]:
    """Summary of a profile Dataset as a JSON-able dict."""
    vdim = ds["temperature"].dims[-1]
    depth = np.asarray(ds["depth"].values, dtype=float)
    finite = depth[np.isfinite(depth)]
    meta_keys = ("latitude", "longitude", "start_time", "instrument", "source_file")
    return {
        "casts": int(ds.sizes.get("cast", 1)),
        "samples": int(ds["temperature"].size),
        "vertical_dim": str(vdim),
        "variables": sorted(str(v) for v in ds.data_vars),
        "depth_min_m": float(finite.min()) if finite.size else None,
        "depth_max_m": float(finite.max()) if finite.size else None,
        "temperature_min_c": float(np.nanmin(ds["temperature"].values))
        if np.isfinite(ds["temperature"].values).any()
        else None,
        "temperature_max_c": float(np.nanmax(ds["temperature"].values))
        if np.isfinite(ds["temperature"].values).any()
        else None,
        **_time_range(ds),
        "metadata": {k: ds.attrs[k] for k in meta_keys if k in ds.attrs},
    }


def _time_range(ds: xr.Dataset) -> dict[str, str]:
    """``time_first``/``time_last`` (ISO 8601, to the second) of a datetime ``time``, if any."""
    if "time" not in ds.variables or not np.issubdtype(ds["time"].dtype, np.datetime64):
        return {}
    t = np.asarray(ds["time"].values).ravel()
    t = t[~np.isnat(t)]
    if not t.size:
        return {}
    iso = np.datetime_as_string(np.array([t.min(), t.max()]), unit="s")
    return {"time_first": str(iso[0]), "time_last": str(iso[1])}


def run(args: argparse.Namespace) -> int:
    """Run ``ctdkit read``."""
    ds = load_input(args, series=True)
    info = summary(ds)
    if args.json:
        emit_json(info)
        return 0
    print(f"casts:      {info['casts']}")
    print(f"samples:    {info['samples']} (along '{info['vertical_dim']}')")
    print(f"variables:  {', '.join(info['variables'])}")
    if info["depth_min_m"] is not None:
        print(f"depth:      {info['depth_min_m']:.2f} … {info['depth_max_m']:.2f} m")
    if info["temperature_min_c"] is not None:
        print(f"temperature:{info['temperature_min_c']:8.3f} … {info['temperature_max_c']:.3f} °C")
    if "time_first" in info:
        print(f"time:       {info['time_first']} … {info['time_last']}")
    for k, v in info["metadata"].items():
        print(f"{k + ':':<12}{v}")
    return 0
