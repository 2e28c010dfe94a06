"""Fisheries and Oceans Canada, Institute of Ocean Sciences "shell" files (``.ctd``, ``.bot`` …)."""

from __future__ import annotations

import re

import numpy as np
import pandas as pd
import xarray as xr

from ctdkit.exceptions import FileFormatError
from ctdkit.io._common import PathLike, parse_table, read_text, sanitize_name, unique_name
from ctdkit.io._finish import finish_cast
from ctdkit.io.positions import parse_lat_lon
from ctdkit.io.seabird import classify_channel

__all__ = ["parse_ios", "read_ios"]

_CANONICAL = ("temperature", "depth", "pressure", "conductivity", "salinity")


def read_ios(path: PathLike, *, latitude: float | None = None) -> xr.Dataset:
    """Read an IOS shell-format cast (``*IOS HEADER VERSION …``) as one raw cast.

    Parameters
    ----------
    path : str or path-like
        The file (plain or compressed).
    latitude : float, optional
        Latitude [°N] for pressure -> depth; overrides the header's.

    Returns
    -------
    xarray.Dataset
        One raw cast along ``sample``: channels of ``$TABLE: CHANNELS``
        classified as for Sea-Bird (``Pressure`` [decibar], ``Temperature``
        [deg C (ITS90)] …; the first of several temperatures is
        ``temperature``, the next ``temperature_2``), every other channel under
        its sanitized name with ``units``; the ``Pad`` value of ``$TABLE:
        CHANNEL DETAIL`` is NaN; ``START TIME : UTC …`` and ``LATITUDE :
        48 30.02 N`` / ``LONGITUDE`` from the ``*FILE`` and ``*LOCATION`` sections.

    Raises
    ------
    FileFormatError
        No ``$TABLE: CHANNELS``, no ``*END OF HEADER``, or data lines that do
        not have one value per channel (the line is named).

    Notes
    -----
    Format: DFO IOS Header Version 1.x ("shell" files of the Institute of
    Ocean Sciences, Sidney BC); sections start with ``*NAME``, tables with
    ``$TABLE:`` and end with ``$END``.
    """
    text, _ = read_text(path)
    return parse_ios(text, path=path, latitude=latitude)


def _table(lines: list[str], title: str) -> list[str]:
    start = next((i for i, line in enumerate(lines) if line.strip() == f"$TABLE: {title}"), None)
    if start is None:
        return []
    rows = []
    for line in lines[start + 1 :]:
        if line.strip() == "$END":
            break
        if line.strip() and not line.lstrip().startswith("!"):
            rows.append(line)
    return rows


def _field(lines: list[str], key: str) -> str:
    for line in lines:
        k, sep, v = line.partition(":")
        if sep and k.strip().upper() == key:
            return v.split("!")[0].strip()
    return ""


def parse_ios(text: str, *, path: PathLike = "<ios>", latitude: float | None = None) -> xr.Dataset:
    """Parse the text of an IOS shell file (see :func:`read_ios`)."""
    lines = text.splitlines()
    end = next((i for i, line in enumerate(lines) if line.startswith("*END OF HEADER")), None)
    if end is None:
        raise FileFormatError(f"{path}: no '*END OF HEADER' line; expected an IOS shell file")
    header = lines[:end]
    channels = []
    for row in _table(header, "CHANNELS"):
        m = re.match(r"\s*(\d+)\s+(\S+)\s+('[^']*'|\S+)", row)
        if m:
            channels.append((m.group(2), m.group(3).strip("'")))
    if not channels:
        raise FileFormatError(f"{path}: no '$TABLE: CHANNELS' in the header; expected one")
    pads: list[float | None] = []
    for row in _table(header, "CHANNEL DETAIL"):
        pad = row.split()[1] if len(row.split()) > 1 else ""
        try:
            pads.append(float(pad))
        except ValueError:
            pads.append(None)
    body = [(k + 1, line) for k, line in enumerate(lines[end + 1 :], start=end) if line.strip()]
    if not body:
        raise FileFormatError(f"{path}: no data lines after '*END OF HEADER' (line {end + 1})")
    table = parse_table(
        [line for _, line in body], np.array([k for k, _ in body]), len(channels), path=path
    )
    core: dict[str, np.ndarray] = {}
    extra: dict[str, np.ndarray] = {}
    var_attrs: dict[str, dict[str, str]] = {}
    history = [f"read_ios: {len(table)} records, {len(channels)} channels"]
    for j, (name, units) in enumerate(channels):
        values = table[:, j]
        if j < len(pads) and pads[j] is not None:
            values = np.where(values == pads[j], np.nan, values)
        c = classify_channel(j, sanitize_name(name), f"{name.split(':')[0]} [{units}]")
        canon = c.kind if c.kind in _CANONICAL else None
        if canon and canon in core:
            canon = f"{canon}_2" if f"{canon}_2" not in extra else None
        if canon in _CANONICAL:
            if c.factor != 1.0:
                values = values * c.factor
                history.append(c.note)
            core[canon] = values
        else:
            canon = canon or unique_name(sanitize_name(name), set(core) | set(extra))
            extra[canon] = values
        var_attrs[canon] = {"ios_name": name, "ios_units": units}
    start = _field(header, "START TIME")
    stamp = pd.Timestamp(start.removeprefix("UTC").strip()) if start.startswith("UTC") else None
    lat = parse_lat_lon(_field(header, "LATITUDE"), "N", "S")
    lon = parse_lat_lon(_field(header, "LONGITUDE"), "E", "W")
    if "temperature" not in core or not {"depth", "pressure"} & set(core):
        raise FileFormatError(
            f"{path}: an IOS cast needs a temperature and a depth or pressure channel; "
            f"channels found: {[n for n, _ in channels]}"
        )
    return finish_cast(
        core,
        extra=extra,
        var_attrs=var_attrs,
        latitude=latitude if latitude is not None else lat,
        longitude=lon,
        start_time=stamp,
        instrument=_field(header, "TYPE") or "CTD",
        source_file=path,
        attrs={"start_time_source": "START TIME (UTC)"} if stamp is not None else {},
        history=history,
    )
