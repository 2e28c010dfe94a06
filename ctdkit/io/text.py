"""Delimited text: CSV casts (with an optional ``KEY = value`` header), ``.wtr``, MK21 EDF."""

from __future__ import annotations

import re
from collections.abc import Mapping
from typing import Any

import numpy as np
import pandas as pd
import xarray as xr

from ctdkit.exceptions import FileFormatError
from ctdkit.io._common import PathLike, parse_table, read_text, sanitize_name
from ctdkit.io._finish import finish_cast
from ctdkit.io.columns import columns_to_cast
from ctdkit.io.positions import parse_lat_lon
from ctdkit.profile import add_history, validate_profile
from ctdkit.variables import CAST_DIM, DEPTH_DIM, cf_attrs

__all__ = ["parse_castaway", "parse_csv", "read_castaway", "read_csv", "read_edf", "read_wtr"]

_NA = ("", "NA", "NaN", "nan", "NULL", "null", "-", "--")
_SEPARATORS = (",", "\t", ";", None)


def _split(line: str, sep: str | None) -> list[str]:
    """Fields of a line; empty fields after a trailing separator (``a;b;``) are dropped."""
    if sep is None:
        return line.split()
    fields = [t.strip() for t in line.split(sep)]
    while len(fields) > 1 and not fields[-1]:
        fields.pop()
    return fields


def _is_number(tok: str) -> bool:
    try:
        float(tok)
    except ValueError:
        return tok in _NA
    return True


def _find_table(lines: list[str], path: PathLike) -> tuple[str | None, int, int]:
    """Separator, header line index and first data line index of a delimited table."""
    for sep in _SEPARATORS:
        header = None
        fallback = None  # a header whose first data line has another field count
        for i, line in enumerate(lines):
            fields = _split(line, sep)
            if len(fields) < 2:
                continue
            numeric = sum(_is_number(f) for f in fields if f)
            if numeric == 0 and all(fields):
                header = (
                    i
                    if header is None or len(_split(lines[header], sep)) != len(fields)
                    else header
                )
                continue
            if header is not None and 2 * numeric >= len(fields):
                if len(fields) == len(_split(lines[header], sep)):
                    return sep, header, i
                fallback = fallback or (sep, header, i)  # e.g. a short table above the data
            if numeric:
                header = None
        if fallback:
            return fallback
        if (
            header is not None
            and sep is not None
            and header == max(i for i, line in enumerate(lines) if line.strip())
        ):
            raise FileFormatError(f"{path}: no data lines after the header (line {header + 1})")
    raise FileFormatError(
        f"{path}: no table found: expected a header row of column names followed by "
        "numeric data lines (comma, tab, semicolon or space separated)"
    )


def _table(text: str, path: PathLike) -> tuple[dict[str, np.ndarray], dict[str, Any], list[str]]:
    """Columns (float where numeric, else strings), header metadata and units of a text table."""
    lines = text.splitlines()
    sep, h, first = _find_table(lines, path)
    names = _split(lines[h], sep)
    ncols = len(names)
    units = [""] * ncols
    row = _split(lines[h + 1], sep) if first > h + 1 else []
    if (
        row
        and len(row) <= ncols
        and (len(row) == ncols or bool(sep and lines[h + 1].rstrip().endswith(sep)))
    ):
        units = row + [""] * (ncols - len(row))
    meta = _key_values(lines[:h])
    rows: list[list[str]] = []
    numbers: list[int] = []
    for k in range(first, len(lines)):
        line = lines[k]
        if not line.strip():
            continue
        if re.match(r"\s*END", line, flags=re.IGNORECASE):
            break
        fields = _split(line, sep)
        if len(fields) < ncols and sep is not None and line.rstrip("\r\n").endswith(sep):
            fields += [""] * (ncols - len(fields))  # empty last values before a trailing sep
        if len(fields) != ncols:
            raise FileFormatError(
                f"{path}: line {k + 1}: found {len(fields)} fields, expected {ncols} "
                f"(inconsistent column count; columns {names})"
            )
        rows.append(fields)
        numbers.append(k + 1)
    if not rows:
        raise FileFormatError(f"{path}: no data lines after the header (line {h + 1})")
    cols: dict[str, np.ndarray] = {}
    seen: set[str] = set()
    for j, name in enumerate(names):
        key = name if name not in seen else f"{name}_{j}"
        seen.add(key)
        raw = [r[j] for r in rows]
        ok = [_is_number(t) for t in raw]
        if all(ok):
            cols[key] = np.array(["nan" if t in _NA else t for t in raw], dtype=np.float64)
        elif sum(ok) > len(ok) // 2:
            i = ok.index(False)
            raise FileFormatError(
                f"{path}: line {numbers[i]}, column {name!r}: non-numeric value {raw[i]!r}; "
                "expected a number"
            )
        else:
            cols[key] = np.array(raw, dtype=object)
    return cols, meta, units


def _key_values(lines: list[str]) -> dict[str, Any]:
    meta: dict[str, Any] = {}
    for line in lines:
        key, sep, value = line.partition("=")
        if not sep:
            key, sep, value = line.partition(":")
        spaced = re.match(r"[*#%]*\s*((?:lat|lon)\w*)\s+([-+\d][^=:]*)$", line, re.IGNORECASE)
        if not sep and spaced:  # '*Lat -63.420' (Oceanscience UCTD)
            key, sep, value = spaced.group(1), " ", spaced.group(2)
        if not sep:
            if line.strip() and "title" not in meta:
                meta["title"] = line.strip()
            continue
        k = sanitize_name(key.strip().lstrip("*#% ")).lower()
        v = value.strip()
        if k.startswith("lat"):
            lat = parse_lat_lon(v, "N", "S")
            if lat is not None:
                meta["latitude"] = -lat if "(s)" in key.lower() else lat
        elif k.startswith("lon"):
            lon = parse_lat_lon(v, "E", "W")
            if lon is not None:
                meta["longitude"] = -lon if "(w)" in key.lower() else lon
        else:
            meta[k] = v
    return meta


def read_csv(
    path: PathLike,
    *,
    variables: Mapping[str, str] | None = None,
    latitude: float | None = None,
    time_units: str | None = None,
) -> xr.Dataset:
    r"""Read a delimited text cast or trajectory (CSV, TSV, ``.ctd``) as one raw cast.

    The first row whose fields are all names is the header (an optional units
    row may follow); ``KEY = value`` (or ``KEY: value``) lines before it are
    metadata (``LATITUDE (N) = 71.391`` sets the latitude).  Columns are
    recognised case-insensitively by :data:`ctdkit.io.columns.ALIASES`
    (``depth``/``Depth``/``depth_m``, ``temp``/``temperature``/``T``,
    ``pressure``/``pres``/``dbar``, ``time`` …), or mapped with ``variables``.
    A line starting with ``END`` ends the data.

    Parameters
    ----------
    path : str or path-like
        The file (plain or compressed).
    variables : mapping, optional
        Canonical name -> column name, e.g. ``{"temperature": "T_probe"}``.
    latitude : float, optional
        Latitude [°N] for pressure -> depth (overrides the file's).
    time_units : str, optional
        Unit of a numeric time column (see :func:`ctdkit.io.columns.numeric_time`):
        ``'unix'``, ``'unix_ms'``, ``'datenum'``, ``'timeJ'``, ``'timeS'`` or
        ``'<unit> since <date>'``; default told from the values when it can be.

    Returns
    -------
    xarray.Dataset
        One raw cast along ``sample`` in time order (when there is a time column).

    Raises
    ------
    FileFormatError
        No table, no temperature or depth/pressure column (the columns found are
        listed), inconsistent column counts or non-numeric values (with the line).

    Examples
    --------
    >>> import pathlib, tempfile
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "cast.ctd"
    >>> _ = p.write_text("LATITUDE (N)= 71.391\nPres,Temp\nDB,DEGC\n10,-1.2\n20,-1.3\nEND\n")
    >>> ds = read_csv(p)
    >>> ds["temperature"].values.tolist(), round(float(ds["depth"][1]), 3)
    ([-1.2, -1.3], 19.795)
    """
    text, _ = read_text(path)
    return parse_csv(text, path=path, variables=variables, latitude=latitude, time_units=time_units)


def parse_csv(
    text: str,
    *,
    path: PathLike = "<csv>",
    variables: Mapping[str, str] | None = None,
    latitude: float | None = None,
    time_units: str | None = None,
) -> xr.Dataset:
    """Parse the text of a delimited cast file (see :func:`read_csv`)."""
    cols, meta, units = _table(text, path)
    masked = woce_flags(cols)
    lat = latitude if latitude is not None else meta.pop("latitude", None)
    lon = meta.pop("longitude", None)
    var_attrs = {
        name: {"source_units": u} for name, u in zip(cols, units, strict=False) if u.strip()
    }
    ds = columns_to_cast(
        cols,
        path=path,
        variables=variables,
        latitude=lat,
        attrs=meta,
        var_attrs=var_attrs,
        reader="read_csv",
        time_units=time_units,
    )
    if lon is not None and "longitude" not in ds.attrs:
        ds.attrs["longitude"] = float(lon)
    if masked:
        ds = add_history(ds, f"WOCE flag 9 (not sampled) -> NaN: {masked}")
    return ds


def woce_flags(cols: dict[str, np.ndarray]) -> dict[str, int]:
    """Set values whose WOCE ``<NAME>_FLAG_W`` is 9 (not sampled, e.g. -999) to NaN, in place.

    Returns the number of values masked per column.

    Examples
    --------
    >>> cols = {"CTDOXY": np.array([-999.0, 259.7]), "CTDOXY_FLAG_W": np.array([9.0, 2.0])}
    >>> woce_flags(cols), cols["CTDOXY"].tolist()
    ({'CTDOXY': 1}, [nan, 259.7])
    """
    masked = {}
    for name in list(cols):
        base = name[: -len("_FLAG_W")] if name.upper().endswith("_FLAG_W") else None
        if base in cols and cols[base].dtype.kind == "f" and cols[name].dtype.kind == "f":
            bad = cols[name] == 9
            if bad.any():
                cols[base] = np.where(bad, np.nan, cols[base])
                masked[base] = int(bad.sum())
    return masked


def read_wtr(path: PathLike) -> xr.Dataset:
    r"""Read an rLakeAnalyzer ``.wtr`` thermistor-chain file: one profile per timestamp.

    The file is tab-separated: a ``datetime`` column, then ``wtr_<depth>``
    columns of water temperature [°C] at each sensor depth [m].  ``NA`` is NaN.

    Returns
    -------
    xarray.Dataset
        Dims ``(cast, depth)``: ``temperature`` with the sensor depths as the
        ``depth`` coordinate and ``time`` per cast.

    Raises
    ------
    FileFormatError
        No ``datetime`` column, no ``wtr_<depth>`` columns, bad values.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "lake.wtr"
    >>> _ = p.write_text("datetime\twtr_0\twtr_2.5\n2020-07-01 12:00\t24.1\t18.3\n")
    >>> ds = read_wtr(p)
    >>> dict(ds.sizes), ds["depth"].values.tolist()
    ({'cast': 1, 'depth': 2}, [0.0, 2.5])
    """
    text, _ = read_text(path)
    lines = text.splitlines()
    header_i = next((i for i, line in enumerate(lines) if line.strip()), 0)
    names = lines[header_i].split("\t")
    names = [n.strip() for n in names]
    if not names or names[0].lower() != "datetime":
        raise FileFormatError(
            f"{path}: line {header_i + 1}: expected a .wtr header 'datetime<TAB>wtr_<depth>…'; "
            f"found columns {names[:5]}"
        )
    depths = []
    for n in names[1:]:
        m = re.fullmatch(r"wtr_(\d+(?:\.\d+)?)", n, flags=re.IGNORECASE)
        if not m:
            raise FileFormatError(
                f"{path}: column {n!r}: expected 'wtr_<depth in m>' (e.g. wtr_0.5)"
            )
        depths.append(float(m.group(1)))
    if not depths:
        raise FileFormatError(f"{path}: no wtr_<depth> columns; found {names}")
    body = [(k + 1, line) for k, line in enumerate(lines) if k > header_i and line.strip()]
    if not body:
        raise FileFormatError(f"{path}: no data lines after the header (line {header_i + 1})")
    stamps = [line.split("\t", 1)[0].strip() for _, line in body]
    rest = [line.split("\t", 1)[1] if "\t" in line else "" for _, line in body]
    temps = parse_table(rest, [k for k, _ in body], len(depths), path=path, sep="\t", na_values=_NA)
    try:
        time = np.asarray(pd.to_datetime(stamps, format="ISO8601"), dtype="datetime64[ns]")
    except (ValueError, TypeError) as exc:
        raise FileFormatError(
            f"{path}: datetime column: cannot read dates ({str(exc).split('. ')[0]}); "
            "expected ISO 8601 "
            "'YYYY-MM-DD HH:MM[:SS]' as rLakeAnalyzer writes"
        ) from None
    order = np.argsort(depths, kind="stable")
    z = np.asarray(depths)[order]
    ds = xr.Dataset(
        {
            "temperature": ((CAST_DIM, DEPTH_DIM), temps[:, order], cf_attrs("temperature")),
            "time": ((CAST_DIM,), time, cf_attrs("time")),
        },
        coords={DEPTH_DIM: ((DEPTH_DIM,), z, cf_attrs("depth"))},
        attrs={
            "Conventions": "CF-1.8",
            "instrument": "thermistor chain",
            "source_file": str(path),
            "start_time": pd.Timestamp(time.min()).strftime("%Y-%m-%dT%H:%M:%SZ"),
        },
    )
    ds = add_history(ds, f"read_wtr: {len(time)} profiles x {len(z)} sensors")
    return validate_profile(ds)


def read_edf(path: PathLike) -> xr.Dataset:
    """Read a Sippican MK21 export data file (``.EDF``, XBT) as a raw cast.

    Returns
    -------
    xarray.Dataset
        A raw cast with ``temperature``, ``depth``, ``time`` (launch time +
        elapsed seconds) and the other fields under sanitized names.  When the
        wire broke, the constant temperature it reports from the break to the
        end is flagged (``qc_flag``, bit ``stuck_value``, see
        :func:`ctdkit.stuck_value`); nothing is removed.
    """
    text, _ = read_text(path)
    lines = text.splitlines()
    try:
        data_at = next(i for i, line in enumerate(lines) if line.strip().lower() == "// data")
    except StopIteration:
        raise FileFormatError(f"{path}: no '// Data' line; expected a MK21 EDF file") from None
    meta: dict[str, str] = {}
    fields: list[str] = []
    for line in lines[:data_at]:
        key, sep, value = line.partition(":")
        if not sep or line.startswith("//"):
            continue
        k, v = key.strip(), value.strip()
        if re.fullmatch(r"Field\d+", k):
            fields.append(v)
        else:
            meta[sanitize_name(k).lower()] = v
    if not fields:
        raise FileFormatError(f"{path}: no 'FieldN : name (unit)' lines in the EDF header")
    body = [(k + 1, line) for k, line in enumerate(lines) if k > data_at and line.strip()]
    if not body:
        raise FileFormatError(f"{path}: no data lines after '// Data' (line {data_at + 1})")
    table = parse_table([b for _, b in body], [k for k, _ in body], len(fields), path=path)
    names = [sanitize_name(re.sub(r"\(.*?\)", "", f).strip()).lower() for f in fields]
    cols = dict(zip(names, table.T, strict=True))
    core = {"temperature": cols.pop("temperature", None), "depth": cols.pop("depth", None)}
    if core["temperature"] is None or core["depth"] is None:
        raise FileFormatError(f"{path}: EDF needs Temperature and Depth fields; found {fields}")
    launch = pd.to_datetime(
        f"{meta.get('date_of_launch', '')} {meta.get('time_of_launch', '')}",
        format="%m/%d/%Y %H:%M:%S",
        errors="coerce",
    )
    time = None
    if "time" in cols and not pd.isna(launch):
        time = launch.to_datetime64() + (cols["time"] * 1e9).astype("timedelta64[ns]")
    extra = {("elapsed_time" if k == "time" else k): v for k, v in cols.items()}
    lat = parse_lat_lon(meta.pop("latitude", ""), "N", "S")
    lon = parse_lat_lon(meta.pop("longitude", ""), "E", "W")
    ds = finish_cast(
        core,
        extra=extra,
        time=time,
        latitude=lat,
        longitude=lon,
        start_time=None if pd.isna(launch) else launch,
        instrument=f"XBT {meta.get('probe_type', '')}".strip(),
        source_file=path,
        attrs=meta,
        history=[f"read_edf: {len(table)} samples, launch date read as MM/DD/YYYY"],
    )
    from ctdkit.processing import stuck_value  # the QC layer, lazily: a wire break

    flagged = stuck_value(ds)
    return flagged if flagged["qc_flag"].values.any() else ds


def read_castaway(
    path: PathLike,
    *,
    variables: Mapping[str, str] | None = None,
    latitude: float | None = None,
) -> xr.Dataset:
    r"""Read a SonTek CastAway-CTD CSV export (``% key,value`` header) as one raw cast.

    Parameters
    ----------
    path : str or path-like
        The file (plain or compressed).
    variables : mapping, optional
        Canonical name -> column name, overriding the automatic mapping.
    latitude : float, optional
        Latitude [°N] for pressure -> depth (overrides the file's).

    Returns
    -------
    xarray.Dataset
        One raw cast: ``pressure`` [dbar], ``depth`` [m], ``temperature``
        [°C], ``conductivity`` [S/m] (the file's µS/cm × 1e-4), ``salinity``;
        ``start_time`` from ``% Cast time (UTC)``, position from
        ``% Start latitude`` and ``% Start longitude`` (absent when the cast had no
        GPS fix).

    Raises
    ------
    FileFormatError
        No ``%`` header lines, no table, or the errors of :func:`read_csv`.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "cast.csv"
    >>> _ = p.write_text(
    ...     "% Device,10G100412\n% Cast time (UTC),2011-11-06 20:38:24\n"
    ...     "% Start latitude,43.08\n% Start longitude,-70.93\n%\n"
    ...     "Pressure (Decibar),Temperature (Celsius),"
    ...     "Conductivity (MicroSiemens per Centimeter)\n0.5,12.0,30000\n1.0,11.5,30100\n"
    ... )
    >>> ds = read_castaway(p)
    >>> ds.attrs["start_time"], ds["conductivity"].values.tolist()
    ('2011-11-06T20:38:24Z', [3.0, 3.01])
    """
    text, _ = read_text(path)
    return parse_castaway(text, path=path, variables=variables, latitude=latitude)


def parse_castaway(
    text: str,
    *,
    path: PathLike = "<castaway>",
    variables: Mapping[str, str] | None = None,
    latitude: float | None = None,
) -> xr.Dataset:
    """Parse the text of a CastAway CSV export (see :func:`read_castaway`)."""
    lines = text.splitlines()
    meta: dict[str, str] = {}
    first = next((i for i, line in enumerate(lines) if not line.startswith("%")), len(lines))
    for line in lines[:first]:
        key, _, value = line[1:].partition(",")
        if key.strip() and value.strip():  # '% End latitude,' (no fix): absent, never ''
            meta[sanitize_name(key.strip()).lower()] = value.strip()
    if not meta:
        raise FileFormatError(
            f"{path}: line 1: expected a CastAway '% key,value' header; found {lines[:1]!r}"
        )
    lat = parse_lat_lon(meta.get("start_latitude", ""), "N", "S")
    lon = parse_lat_lon(meta.get("start_longitude", ""), "E", "W")
    stamp = meta.pop("cast_time_utc", "")
    cols, _, _ = _table("\n".join(lines[first:]), path)
    ds = columns_to_cast(
        cols,
        path=path,
        variables=variables,
        latitude=latitude if latitude is not None else lat,
        attrs={"castaway_" + k: v for k, v in meta.items()},
        instrument=f"SonTek CastAway-CTD {meta.get('device', '')}".strip(),
        reader="read_castaway",
    )
    if lon is not None:
        ds.attrs["longitude"] = lon
    if stamp:
        ds.attrs["start_time"] = pd.Timestamp(stamp).strftime("%Y-%m-%dT%H:%M:%SZ")
        ds.attrs["start_time_source"] = "% Cast time (UTC)"
    return ds
