"""Options and helpers shared by the subcommands."""

from __future__ import annotations

import argparse
import json
import math
import re
import sys
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

__all__ = [
    "COUNT",
    "DEPTH",
    "ESC_OPTIONS",
    "FINITE",
    "INDEX",
    "LATITUDE",
    "POSITIVE",
    "SEED",
    "add_common",
    "add_depth",
    "add_input",
    "add_overwrite",
    "check_out",
    "check_replay",
    "emit_json",
    "esc_config",
    "load_input",
    "number",
    "parse_var_map",
    "recorded_field",
    "write_out",
]

# --------------------------------------------------------------------------- option types


def number(
    *,
    lo: float | None = None,
    hi: float | Callable[[], float] | None = None,
    lo_open: bool = False,
    integer: bool = False,
    none: bool = False,
) -> Callable[[str], Any]:
    """An argparse ``type``: a finite number in a range, else exit 2 with one line.

    Parameters
    ----------
    lo, hi : float, optional
        Bounds (inclusive; ``lo_open`` makes ``lo`` exclusive).  ``hi`` may be a
        callable read at parse time (a cap of :mod:`ctdkit.limits`).
    integer : bool, default False
        Accept integers only.
    none : bool, default False
        Also accept ``none`` (returned as ``None``: a test switched off).

    Examples
    --------
    >>> number(lo=0, lo_open=True)("0.5")
    0.5
    >>> number(lo=0, lo_open=True)("0")
    Traceback (most recent call last):
    ...
    argparse.ArgumentTypeError: expected a finite number > 0; found '0'
    >>> number(lo=-90, hi=90)("nan")
    Traceback (most recent call last):
    ...
    argparse.ArgumentTypeError: expected a finite number in [-90, 90]; found 'nan'
    """
    kind = "an integer" if integer else "a finite number"

    def parse(text: str) -> Any:
        if none and text.strip().lower() == "none":
            return None
        top = hi() if callable(hi) else hi
        if lo is not None and top is not None:
            want = f"{kind} in {'(' if lo_open else '['}{lo:g}, {top:g}]"
        elif lo is not None:
            want = f"{kind} {'>' if lo_open else '>='} {lo:g}"
        elif top is not None:
            want = f"{kind} <= {top:g}"
        else:
            want = kind
        try:
            value: Any = int(text) if integer else float(text)
        except ValueError:
            value = None
        ok = value is not None and math.isfinite(value)
        ok = ok and (lo is None or (value > lo if lo_open else value >= lo))
        ok = ok and (top is None or value <= top)
        if not ok:
            alt = " or 'none'" if none else ""
            raise argparse.ArgumentTypeError(f"expected {want}{alt}; found {text!r}")
        return value

    parse.__name__ = "integer" if integer else "number"
    return parse


def _max_depth() -> float:
    from ctdkit.limits import get_limit

    return float(get_limit("max_depth_m"))


#: Any finite number.
FINITE = number()
#: A finite number > 0 (time steps, spacings, gains that must be positive).
POSITIVE = number(lo=0, lo_open=True)
#: A depth [m]: 0 … ``max_depth_m`` of :mod:`ctdkit.limits` (12 000 m).
DEPTH = number(lo=0, hi=_max_depth)
#: A latitude [°N] in [−90, 90].
LATITUDE = number(lo=-90, hi=90)
#: An integer >= 1 (counts: realisations, windows, runs).
COUNT = number(lo=1, integer=True)
#: An integer >= 0 (indices: --cast).
INDEX = number(lo=0, integer=True)
#: A random seed: an integer >= 0 (numpy refuses negative seeds).
SEED = number(lo=0, integer=True)

#: argparse's test for "a negative number, not an option" without the exponent form
#: (``-1e3``); with it, ``--K-zeta -1e3`` and ``--K-zeta=-1e3`` parse alike.
_NEGATIVE_NUMBER = re.compile(r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$")


def add_common(p: argparse.ArgumentParser) -> None:
    """Add ``--json`` and ``--debug``; let option values be negative numbers like ``-1e3``."""
    p._negative_number_matcher = _NEGATIVE_NUMBER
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
        action=_VarAction,
        default=[],
        metavar="NAME=COLUMN",
        help="map an unrecognised column to a canonical variable (repeatable)",
    )
    p.add_argument(
        "--latitude", type=LATITUDE, metavar="DEG", help="latitude for pressure→depth [°N]"
    )
    p.add_argument(
        "--cast", type=INDEX, metavar="N", help="cast number (0, 1, …) for files with several casts"
    )
    add_format(p)


def add_depth(p: argparse.ArgumentParser) -> None:
    """Add ``--depth M``: the nominal depth of a moored record (``read``, ``convert``)."""
    p.add_argument(
        "--depth",
        type=DEPTH,
        metavar="M",
        help="nominal depth [m] of a moored record (temperature against time, no depth channel)",
    )


def add_format(p: argparse.ArgumentParser) -> None:
    """Add ``--format`` (force a reader; FILE ``-`` is standard input)."""
    p.add_argument(
        "--format",
        metavar="NAME",
        help="force the reader instead of detecting it: cnv, btl, castaway, csv, netcdf, wtr, "
        "edf, slocum, rsk or ios (ctdkit.io.FORMATS); FILE '-' reads standard input",
    )
    p.add_argument(
        "--cache",
        metavar="DIR",
        help="Slocum glider .cac cache folder (default: cac/ beside or above)",
    )
    p.add_argument(
        "--time-units",
        metavar="UNIT",
        help="unit of a numeric time column (--var time=COLUMN): unix, unix_ms, datenum, "
        "timeJ, timeS or '<seconds|days> since <date>'; default told from the values",
    )


def add_overwrite(p: argparse.ArgumentParser) -> None:
    """Add ``--overwrite`` (replace existing outputs; an input is never replaced)."""
    p.add_argument(
        "--overwrite",
        action="store_true",
        help="replace existing output files (never one of the inputs)",
    )


class _VarAction(argparse.Action):
    """``--var NAME=COLUMN``, repeatable; a malformed or conflicting mapping exits 2."""

    def __call__(self, parser, namespace, values, option_string=None) -> None:  # noqa: ANN001
        items = [*(getattr(namespace, self.dest, None) or []), str(values)]
        try:
            parse_var_map(items)
        except ValueError as exc:
            raise argparse.ArgumentError(self, str(exc)) from None
        setattr(namespace, self.dest, items)


def parse_var_map(items: Iterable[str]) -> dict[str, str]:
    """Parse repeated ``NAME=COLUMN`` options into a mapping.

    Raises
    ------
    ValueError
        An item without ``=``, a name given two columns, or a column given two names.

    Examples
    --------
    >>> parse_var_map(["temperature=T1", "depth=Z"])
    {'temperature': 'T1', 'depth': 'Z'}
    >>> parse_var_map(["temperature=A", "depth=A"])
    Traceback (most recent call last):
    ...
    ValueError: --var depth=A: column 'A' is already mapped to 'temperature'
    """
    out: dict[str, str] = {}
    for item in items:
        name, sep, column = item.partition("=")
        name, column = name.strip(), column.strip()
        if not sep or not name or not column:
            raise ValueError(f"--var expects NAME=COLUMN; found {item!r}")
        if name in out and out[name] != column:
            raise ValueError(f"--var {item}: {name!r} is already mapped to column {out[name]!r}")
        other = next((k for k, v in out.items() if v == column and k != name), None)
        if other is not None:
            raise ValueError(f"--var {item}: column {column!r} is already mapped to {other!r}")
        out[name] = column
    return out


# --------------------------------------------------------------------------- outputs


def _inputs(args: argparse.Namespace) -> list[Any]:
    files = [getattr(args, "file", None), *(getattr(args, "suite", None) or [])]
    return [f for f in files if f]


def check_out(args: argparse.Namespace, *paths: str | None) -> None:
    """Check the outputs ``paths`` (default ``--out`` and ``--plot``) before any work.

    An output that exists (without ``--overwrite``) or is one of the inputs is refused.

    Raises :class:`~ctdkit.exceptions.OutputExistsError` (an existing output
    without ``--overwrite``, or an input) or
    :class:`~ctdkit.exceptions.WriteError` (folder missing, no permission).
    """
    from ctdkit._files import check_output

    for path in paths or (getattr(args, "out", None), getattr(args, "plot", None)):
        if path:
            check_output(path, inputs=_inputs(args), overwrite=getattr(args, "overwrite", False))


def write_out(args: argparse.Namespace, path: str, write: Callable[[Path], Any]) -> None:
    """Write the output ``path`` atomically with ``write(tmp)`` (see :func:`check_out`)."""
    from ctdkit._files import write_atomic

    write_atomic(path, write, inputs=_inputs(args), overwrite=getattr(args, "overwrite", False))


def check_replay(args: argparse.Namespace, config: Any) -> None:
    """Bound a replay before it runs: steps ``--duration / dt``, the start depth.

    Raises
    ------
    LimitExceededError
        More than ``max_replay_steps`` steps (:mod:`ctdkit.limits`).
    ValueError
        ``--start-depth`` outside ``[z_top, z_bottom]`` (it is not clipped silently).
    """
    from ctdkit.limits import check_limit

    duration = getattr(args, "duration", None)
    if duration is not None:  # the defaults are bounded by the data (see ctdkit.esc.replay)
        check_limit(
            "max_replay_steps",
            duration / config.dt,
            f"--duration {duration:.10g} / dt {config.dt:g}: steps",
        )
    # z_bottom: --z-bottom is a DEPTH (bounded where parsed) and ctdkit.esc.make_field
    # bounds every config before a field is built
    start = getattr(args, "start_depth", None)
    if start is not None and not config.z_top <= start <= config.z_bottom:
        raise ValueError(
            f"--start-depth {start:g} m is outside [z_top, z_bottom] = "
            f"[{config.z_top:g}, {config.z_bottom:g}] m"
        )


def load_input(args: argparse.Namespace, *, series: bool = False) -> xr.Dataset:
    """Read FILE (or the built-in ``--profile``) as a profile Dataset.

    A moored time series (dimension ``time``: temperature at one depth) is
    refused in one line unless ``series`` (``read``, ``convert``); ``--depth``
    sets its nominal depth.
    """
    profile = getattr(args, "profile", None)
    if profile and args.file:
        raise ValueError("give FILE or --profile NAME, not both")
    if profile:
        from ctdkit import datasets

        ds = datasets.load(profile)
    elif args.file:
        from ctdkit.io import read, read_stdin

        reader = read_stdin if args.file == "-" else read
        ds = reader(
            args.file,
            variables=parse_var_map(args.var) or None,
            latitude=args.latitude,
            format=getattr(args, "format", None),
            cache=getattr(args, "cache", None),
            time_units=getattr(args, "time_units", None),
            depth=getattr(args, "depth", None),
        )
        if not series and ds["temperature"].dims == ("time",):
            raise ValueError(
                f"{args.file}: a time series (temperature against time at one depth, no depth "
                f"or pressure channel), not a profile: 'ctdkit {args.command}' needs temperature "
                "against depth; 'ctdkit read' and 'ctdkit convert' read it"
            )
    else:
        raise ValueError("no input: give FILE or --profile NAME")
    return ds if args.cast is None else select_cast(ds, args.cast)


def select_cast(ds: xr.Dataset, cast: int) -> xr.Dataset:
    """Cast number ``cast`` (``--cast``) of ``ds``, its per-cast metadata as attributes."""
    if "cast" not in ds.dims:
        if cast != 0:
            raise ValueError(f"--cast {cast}: the input has a single cast (use 0)")
        return ds
    n = ds.sizes["cast"]
    if not 0 <= cast < n:
        raise ValueError(f"--cast must be in 0…{n - 1}; found {cast}")
    ds = ds.isel(cast=cast)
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

    n = ds.sizes.get("cast", 1)
    if n > 1 and not args.time_varying:  # field_from_dataset takes the first: say so
        name = Path(str(ds.attrs.get("source_file", "the input"))).name
        print(
            f"ctdkit {args.command}: {n} casts in {name}: "
            "cast 0 replayed (--cast N chooses one, --time-varying replays all as T(z, t))",
            file=sys.stderr,
        )
    field = field_from_dataset(ds, leg=args.leg, time_varying=args.time_varying)
    changes = {f: getattr(args, f) for f in ESC_OPTIONS if getattr(args, f, None) is not None}
    return field, recorded_config(field, **changes)
