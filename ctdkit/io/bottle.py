"""Sea-Bird bottle files (``.btl``): one averaged sample per bottle fired, with its spread."""

from __future__ import annotations

import re
from collections.abc import Mapping

import numpy as np
import pandas as pd
import xarray as xr

from ctdkit.exceptions import FileFormatError
from ctdkit.io._common import PathLike, read_text, sanitize_name, unique_name
from ctdkit.io._finish import finish_cast
from ctdkit.io.seabird import classify_channel, local_time_text, parse_header

__all__ = ["parse_btl", "read_btl"]

#: Width of the Bottle and Date columns, then of every other column (Sea-Bird Bottle Summary).
_LEAD, _WIDTH = 22, 11
#: Short-name prefix -> long name for classify_channel (a .btl has no '# name' lines).
_LONG = (
    (r"t\d68|tv?\d68", "Temperature [IPTS-68, deg C]"),
    (r"tv?\d90", "Temperature [ITS-90, deg C]"),
    (r"pr", "Pressure [db]"),
    (r"dep[SF]M", "Depth [salt water, m]"),
    (r"depF", "Depth [fresh water, ft]"),
    (r"c\d(mS/cm|S/m|uS/cm)", "Conductivity [{unit}]"),
    (r"sal\d\d", "Salinity, Practical [PSU]"),
)


def _long_name(short: str) -> str:
    for pattern, long in _LONG:
        m = re.match(pattern, short)
        if m:
            second = re.match(r"[A-Za-z]+1", short) is not None  # t190C, c1S/m, sal11
            unit = m.group(1) if m.groups() else ""
            return long.format(unit=unit).replace(" [", ", 2 [", 1 if second else 0)
    return ""


def read_btl(
    path: PathLike,
    *,
    variables: Mapping[str, str] | None = None,
    latitude: float | None = None,
) -> xr.Dataset:
    r"""Read a Sea-Bird bottle summary (``.btl``): one sample per bottle fired.

    Parameters
    ----------
    path : str or path-like
        The file (plain or compressed).
    variables : mapping, optional
        Canonical name -> column (Sea-Bird short name), overriding the mapping.
    latitude : float, optional
        Latitude [°N] for pressure -> depth; overrides the header's.

    Returns
    -------
    xarray.Dataset
        A raw cast along ``sample`` (one per bottle, in firing order): the
        averaged values (``(avg)`` rows) under canonical names, each channel's
        standard deviation over the bottle's scans as ``<name>_sdev`` (the
        ``(sdev)`` rows; ``(min)``/``(max)`` rows are not kept), ``bottle``
        (rosette position) and ``time`` (the bottle's date and time).

    Raises
    ------
    FileFormatError
        No ``Bottle … Date`` column header, or a bottle row that cannot be read
        (the message names the line).

    Notes
    -----
    Sea-Bird's Bottle Summary writes the two first columns (bottle, date) in
    22 characters, then every channel in 11-character columns, names included
    (``T190CTurbWETntu0`` is two names run together).  A ``.btl`` has no
    ``# name`` lines: channels are classified from their short names
    (``T090C``, ``PrDM``, ``C0mS/cm``, ``Sal00`` …) with the same rules as
    :func:`ctdkit.read_cnv`; IPTS-68 temperatures are converted to ITS-90.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "cast.btl"
    >>> _ = p.write_text(
    ...     "* NMEA Latitude = 56 52.31 N\n"
    ...     "    Bottle        Date      T090C       PrDM\n"
    ...     "  Position        Time\n"
    ...     "      1    Apr 30 2018     3.6092     65.415 (avg)\n"
    ...     "              19:20:40     0.0001      0.178 (sdev)\n"
    ... )
    >>> ds = read_btl(p)
    >>> ds["temperature"].values.tolist(), ds["temperature_sdev"].values.tolist()
    ([3.6092], [0.0001])
    """
    text, _ = read_text(path)
    return parse_btl(text, path=path, variables=variables, latitude=latitude)


def parse_btl(
    text: str,
    *,
    path: PathLike = "<btl>",
    variables: Mapping[str, str] | None = None,
    latitude: float | None = None,
) -> xr.Dataset:
    """Parse the text of a Sea-Bird ``.btl`` file (see :func:`read_btl`)."""
    lines = text.splitlines()
    top = next((i for i, line in enumerate(lines) if re.match(r"\s*Bottle\s+Date\b", line)), None)
    if top is None:
        raise FileFormatError(
            f"{path}: no 'Bottle  Date …' column header; expected a Sea-Bird .btl bottle summary"
        )
    h = parse_header([*lines[:top], "*END*"], path)
    head = lines[top]
    names = [head[k : k + _WIDTH].strip() for k in range(_LEAD, len(head.rstrip()), _WIDTH)]
    ncols = len(names)
    rows: dict[str, list[list[float]]] = {"avg": [], "sdev": []}
    bottles: list[float] = []
    stamps: list[str] = []
    date = ""
    for k in range(top + 2, len(lines)):
        line = lines[k].rstrip()
        m = re.search(r"\((avg|sdev|min|max)\)$", line)
        if not line.strip():
            continue
        if m is None:
            raise FileFormatError(
                f"{path}: line {k + 1}: expected a bottle row ending in (avg), (sdev), (min) "
                f"or (max); found {line[:60]!r}"
            )
        kind = m.group(1)
        body = line[: m.start()]
        cells = [body[j : j + _WIDTH].strip() for j in range(_LEAD, _LEAD + ncols * _WIDTH, _WIDTH)]
        try:
            values = [float(c) if c else np.nan for c in cells]
        except ValueError:
            raise FileFormatError(
                f"{path}: line {k + 1}: non-numeric value in {cells}; expected numbers in "
                f"{_WIDTH}-character columns"
            ) from None
        if kind == "avg":
            bottle, date = body[:10].strip(), body[10:_LEAD].strip()
            bottles.append(float(bottle) if bottle.isdigit() else np.nan)
            rows["avg"].append(values)
        elif kind == "sdev":
            stamps.append(f"{date} {body[:_LEAD].strip()}")
            rows["sdev"].append(values)
    if not rows["avg"]:
        raise FileFormatError(f"{path}: no (avg) bottle rows after the header (line {top + 1})")
    avg = np.array(rows["avg"], dtype=float)
    sdev = np.array(rows["sdev"], dtype=float) if len(rows["sdev"]) == len(avg) else None
    return _to_cast(h, names, avg, sdev, bottles, stamps, path, variables, latitude)


def _to_cast(h, names, avg, sdev, bottles, stamps, path, variables, latitude) -> xr.Dataset:
    forced = {str(col).lower(): canon for canon, col in (variables or {}).items()}
    core: dict[str, np.ndarray] = {}
    extra: dict[str, np.ndarray] = {"bottle": np.asarray(bottles)}
    var_attrs: dict[str, dict[str, str]] = {"bottle": {"long_name": "Rosette position"}}
    history = [f"read_btl: {len(avg)} bottles, {len(names)} channels"]
    for j, raw in enumerate(names):
        short = raw[:1].lower() + raw[1:]
        c = classify_channel(j, short, _long_name(short))
        name = forced.get(raw.lower()) or forced.get(short.lower())
        if name is None and c.kind not in (None, "flag", "time"):
            name = f"{c.kind}_2" if c.secondary else c.kind
        if name is None or name in core:
            name = unique_name(sanitize_name(raw), set(core) | set(extra))
        values = avg[:, j]
        factor = c.factor if name.split("_")[0] == c.kind else 1.0
        if factor != 1.0:
            values = values * factor
            history.append(c.note)
        canon = ("temperature", "depth", "pressure", "conductivity", "salinity")
        (core if name in canon else extra)[name] = values
        var_attrs[name] = {"sbe_name": raw}
        if sdev is not None and np.isfinite(sdev[:, j]).any():
            extra[f"{name}_sdev"] = sdev[:, j] * factor
            var_attrs[f"{name}_sdev"] = {
                "long_name": f"standard deviation of {name} over the bottle's scans",
                "sbe_name": raw,
            }
    if "temperature" not in core or not {"depth", "pressure"} & set(core):
        raise FileFormatError(
            f"{path}: a .btl needs a temperature and a depth or pressure column; "
            f"columns found: {names}"
        )
    time: np.ndarray | None = None
    if len(stamps) == len(avg):
        parsed = pd.to_datetime(pd.Series(stamps), format="%b %d %Y %H:%M:%S", errors="coerce")
        time = parsed.to_numpy(dtype="datetime64[ns]")
    ds = finish_cast(
        core,
        extra=extra,
        var_attrs=var_attrs,
        time=time,
        latitude=latitude if latitude is not None else h.latitude,
        longitude=h.longitude,
        start_time=h.start_time if h.start_time_utc else None,
        instrument=h.attrs.get("instrument", "Sea-Bird CTD"),
        source_file=path,
        attrs={
            "featureType": "profile",
            "bottle_file": "averaged bottle values (Sea-Bird Bottle Summary)",
            "start_time_source": h.start_time_source or None,
        },
        history=history,
    )
    if h.start_time is not None and not h.start_time_utc:
        ds.attrs["start_time"] = local_time_text(h.start_time)
    return ds
