"""Sea-Bird SeaSoft ASCII ``.cnv`` files (SBE 9, 19plus, 25, 25plus …)."""

from __future__ import annotations

import re
import warnings
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from datetime import datetime
from typing import Any

import numpy as np
import pandas as pd
import xarray as xr

from ctdkit.exceptions import FileFormatError, FileHeaderWarning
from ctdkit.io._common import (
    PathLike,
    parse_table,
    read_text,
    sanitize_name,
    unique_name,
)
from ctdkit.io._finish import finish_cast, finish_series
from ctdkit.io.positions import parse_lat_lon

__all__ = [
    "Channel",
    "Header",
    "classify_channel",
    "local_time_text",
    "parse_cnv",
    "parse_header",
    "read_cnv",
]

#: IPTS-68 to ITS-90: T90 = T68 / 1.00024 (Saunders 1990).
T68_FACTOR = 1.00024
#: dbar per psi.
DBAR_PER_PSI = 0.6894757
#: Conductivity unit -> factor to S/m.
CONDUCTIVITY_FACTORS = {"s/m": 1.0, "ms/cm": 0.1, "us/cm": 1e-4}


@dataclass(frozen=True)
class Channel:
    """One ``# name`` line of a cnv header, classified.

    Attributes
    ----------
    index : int
        Column number as declared by the ``# name N`` line.
    short, long, unit : str
        Sea-Bird short name, long name and unit (text in brackets).
    kind : str or None
        Canonical base name (``temperature``, ``pressure`` …) or None.
    secondary : bool
        True for the second sensor of a dual-sensor system.
    factor : float
        Multiply by this to get canonical units.
    note : str
        Conversion applied (for ``history``), '' if none.
    column : int
        Position of the column in the data table: the order of the ``# name``
        lines (equal to ``index`` in a well-formed header); -1 until placed.
    """

    index: int
    short: str
    long: str
    unit: str
    kind: str | None = None
    secondary: bool = False
    factor: float = 1.0
    note: str = ""
    column: int = -1


_NAME_RE = re.compile(r"^#\s*name\s+(\d+)\s*=\s*([^:]*?)\s*(?::\s*(.*))?$")
# Fathom (Sea-Bird's newer software) lists its columns as XML in '#' lines instead.
_XML_RE = re.compile(r"<(Column|Name|Units|Type|BadFlag)\b([^>]*)>([^<]*)")
_DEVICE_RE = re.compile(r"DeviceType='([^']+)'(?:\s+SerialNumber='([^']*)')?")
#: Bad-flag value SeaSoft and Fathom write when the header does not say (-9.990e-29).
DEFAULT_BAD_FLAG = -9.990e-29


def _fathom_channel(fields: dict[str, str]) -> Channel:
    """A channel from a Fathom ``<Column>`` element (Name, Units, Type)."""
    name, unit, kind = fields.get("Name", ""), fields.get("Units", ""), fields.get("Type", "")
    if kind.upper().startswith(("ITS", "IPTS")):
        unit = f"{kind}, {unit}"
    elif kind:
        name = f"{name}, {kind}"
    long = f"{name} [{unit}]" if unit else name
    return classify_channel(int(fields["Number"]), fields["ID"], long)


def classify_channel(index: int, short: str, long: str, column: int = -1) -> Channel:
    """Map a Sea-Bird channel to its canonical name from short name, long name and unit.

    ``column`` is its position in the data table when known (see :class:`Channel`).

    Examples
    --------
    >>> c = classify_channel(3, "t168C", "Temperature, 2 [ITS-68, deg C]")
    >>> c.kind, c.secondary, round(c.factor, 6)
    ('temperature', True, 0.99976)
    >>> classify_channel(0, "xx", "Pressure, Digiquartz [psi]").factor
    0.6894757
    """
    m = re.search(r"\[([^\]]*)\]", long)
    unit = m.group(1).strip() if m else ""
    name_part = long[: m.start()] if m else long
    low = name_part.strip().lower()
    ulow = unit.lower()
    s = short.strip()
    secondary = bool(re.search(r",\s*2\s*$", name_part.strip()))
    kind: str | None = None
    factor = 1.0
    note = ""
    if "difference" in low or "anomaly" in low:
        pass  # e.g. T2-T190C 'Temperature Difference, 2 - 1': a derived channel
    elif low.startswith("temperature") or (not low and re.fullmatch(r"tv?\d+C?", s)):
        kind = "temperature"
        if not long.strip() and re.fullmatch(r"t1\d+C?", s):
            secondary = True
        if "68" in ulow or "68" in low or re.search(r"68C?$", s):
            factor = 1.0 / T68_FACTOR
            note = f"{s}: IPTS-68 converted to ITS-90 (T90 = T68 / {T68_FACTOR})"
        elif "deg f" in ulow:
            kind = None  # °F is rare: keep it raw under its own name
    elif low.startswith("pressure") and "temperature" not in low:
        kind = "pressure"
        if "psi" in ulow or s.lower().endswith("psi"):
            factor = DBAR_PER_PSI
            note = f"{s}: pressure converted from psi to dbar (× {DBAR_PER_PSI})"
    elif low.startswith("depth") or (not low and re.fullmatch(r"dep[SF]M?", s)):
        kind = "depth"
        if "ft" in ulow.split(",")[-1].split():
            factor = 0.3048
            note = f"{s}: depth converted from ft to m"
    elif low.startswith("conductivity"):
        kind = "conductivity"
        key = ulow.replace("µ", "u").replace(" ", "")
        sm = re.search(r"([mu]?s/[cm]m?)", s.lower())
        key = key or (sm.group(1) if sm else "s/m")
        factor = CONDUCTIVITY_FACTORS.get(key, float("nan"))
        if np.isnan(factor):
            kind, factor = None, 1.0
        elif factor != 1.0:
            note = f"{s}: conductivity converted from {unit} to S/m (× {factor:g})"
    elif low.startswith("salinity"):
        kind = "salinity"
    elif s == "flag":
        kind = "flag"
    elif re.fullmatch(r"time[SMHJQKY]", s) or low.startswith(("time, elapsed", "julian days")):
        kind = "time"
    if kind in ("pressure", "depth", "time", "flag"):
        secondary = False
    return Channel(index, s, long.strip(), unit, kind, secondary, factor, note, column)


_DATE_FORMATS = ("%b %d %Y %H:%M:%S", "%b %d %Y %H:%M", "%d/%m/%Y %H:%M", "%d/%m/%Y %H:%M:%S")


def _parse_time(text: str) -> pd.Timestamp | None:
    t = re.sub(r"\[.*?\]", "", text).strip()
    t = " ".join(t.split())
    # SeaSoft 4.x wrote years after 1999 as 1900 + n: 'May 10 107 16:11:52' is 2007.
    t = re.sub(r"^(\w{3} \d{1,2}) (1\d\d) ", lambda m: f"{m[1]} {1900 + int(m[2])} ", t)
    for fmt in _DATE_FORMATS:
        try:  # datetime.strptime: 20× faster than pandas for one value
            return pd.Timestamp(datetime.strptime(t, fmt))
        except (ValueError, OverflowError):
            continue
    return None


def _float_or_none(text: str) -> float | None:
    try:
        return float(text)
    except ValueError:
        return None


def _value(line: str) -> str:
    """Text after the first ``=`` of a header line ('' when there is none)."""
    return line.partition("=")[2].strip()


#: First letters of the '# key' lines parse_header reads (name, nquan, span, start_time,
#: interval, bad_flag): any other '#' line after the channels is skipped at once.
_HASH_KEY_INITIALS = frozenset("nsib")


@dataclass
class Header:
    """What :func:`parse_header` reads from a Sea-Bird header (``.cnv``, ``.btl``, ``.ros``)."""

    channels: list[Channel] = field(default_factory=list)
    attrs: dict[str, Any] = field(default_factory=dict)
    spans: dict[int, tuple[float, float]] = field(default_factory=dict)
    bad_flag: float | None = None
    latitude: float | None = None
    longitude: float | None = None
    start_time: pd.Timestamp | None = None
    start_time_source: str = ""
    start_time_utc: bool = False
    clock: pd.Timestamp | None = None  # '# start_time': origin of timeS/timeJ channels
    end_line: int = 0


def parse_header(lines: list[str], path: PathLike) -> Header:
    """Read a Sea-Bird header (up to ``*END*``): channels, position, times, bad flag."""
    h = Header()
    user_positional: list[str] = []
    xml_channels: list[Channel] = []
    xml_column: dict[str, str] = {}
    nquan: int | None = None
    nmea_time = system_time = upload_time = None
    device: re.Match[str] | None = None
    header_label = ""
    for i, raw in enumerate(lines):
        line = raw.rstrip("\r\n")
        if "*END*" in line and line.strip() == "*END*":
            h.end_line = i + 1
            break
        hash_line = line[:1] == "#"  # cheap dispatch: most header lines start with '*'
        if hash_line and line[2:3] not in _HASH_KEY_INITIALS and h.channels:
            continue  # '# <sensor …', '# celltm_…' processing lines: nothing to read
        if hash_line and line.startswith("# name"):
            m = _NAME_RE.match(line)
            if not m:
                raise FileFormatError(
                    f"{path}: line {i + 1}: cannot read '# name' line {line!r}; "
                    "expected '# name N = short: long [unit]'"
                )
            short, long = m.group(2), m.group(3) or ""
            h.channels.append(classify_channel(int(m.group(1)), short, long, len(h.channels)))
        elif hash_line and line.startswith("# span"):
            m = re.match(r"#\s*span\s+(\d+)\s*=\s*([^,]+),\s*(\S+)", line)
            if m:
                try:
                    h.spans[int(m.group(1))] = (float(m.group(2)), float(m.group(3)))
                except ValueError:
                    pass
        elif hash_line and line.startswith("# interval"):
            m = re.match(r"#\s*interval\s*=\s*(\w+)\s*:\s*(\S+)", line)
            try:
                if m:
                    h.attrs["interval"] = float(m.group(2))
                    h.attrs["interval_unit"] = m.group(1)
            except ValueError:
                pass
        elif hash_line and line.startswith("# nquan"):
            nquan = int(_value(line)) if _value(line).isdigit() else None
        elif hash_line and line.startswith("# start_time"):
            value = _value(line)
            h.attrs["start_time_header"] = value
            h.clock = _parse_time(value)
            label = re.search(r"\[([^\]]*)\]", value)
            header_label = label.group(1).lower() if label else ""
        elif hash_line and line.startswith("# bad_flag"):
            try:
                h.bad_flag = float(_value(line))
            except ValueError:
                pass
        elif hash_line and not h.channels and "<" in line and re.match(r"#\s*<", line):
            for tag, args, text in _XML_RE.findall(line):
                if tag == "Column":
                    xml_column = dict(re.findall(r"(\w+)='([^']*)'", args))
                elif tag == "BadFlag" and h.bad_flag is None:
                    h.bad_flag = _float_or_none(text)
                elif xml_column:
                    xml_column[tag] = text.strip()
            if "</Column>" in line and {"Number", "ID"} <= set(xml_column):
                if xml_column["Number"].isdigit():
                    xml_channels.append(_fathom_channel(xml_column))
                xml_column = {}
        elif line.startswith("**"):
            body = line[2:].strip()
            key, sep, value = body.partition(":")
            if sep and key.strip() and not re.fullmatch(r"[\d\s.]+", key):
                k = sanitize_name(key.strip()).lower()
                v = value.strip()
                if k.startswith("lat"):
                    h.latitude = (
                        h.latitude if h.latitude is not None else parse_lat_lon(v, "N", "S")
                    )
                elif k.startswith("lon"):
                    h.longitude = (
                        h.longitude if h.longitude is not None else parse_lat_lon(v, "E", "W")
                    )
                if k.startswith(("lat", "lon")):  # the number goes to latitude/longitude
                    k = f"header_{k}"  # the text is kept apart: never latitude = ''
                if v:
                    h.attrs.setdefault(k, v)
            elif body:
                user_positional.append(body)
        elif line.startswith("*"):
            body = line[1:].strip()
            if body.startswith("NMEA Latitude"):
                h.latitude = parse_lat_lon(_value(body), "N", "S")
            elif body.startswith("NMEA Longitude"):
                h.longitude = parse_lat_lon(_value(body), "E", "W")
            elif body.startswith("NMEA UTC"):
                nmea_time = _parse_time(_value(body))
                h.attrs["nmea_utc"] = _value(body).strip()
            elif body.startswith("System UTC"):
                system_time = _parse_time(_value(body))
                h.attrs["system_utc"] = _value(body).strip()
            elif body.lower().startswith("system upload time"):
                upload_time = _parse_time(_value(body))
            elif body.startswith("Sea-Bird") and "instrument" not in h.attrs:
                h.attrs["instrument"] = " ".join(body.replace("Data File:", "").split())
            elif device is None and "DeviceType='" in body:  # SeatermV2 XML (SBE 56 …)
                device = _DEVICE_RE.search(body)
    else:
        raise FileFormatError(
            f"{path}: truncated header: no '*END*' line found in {len(lines)} lines; "
            "expected a Sea-Bird .cnv header ending in *END*"
        )
    if user_positional:
        h.attrs["user_header"] = "\n".join(user_positional)
        # Positional '** 04 06.34 N' lines (no key): take one latitude and one longitude.
        for body in user_positional:
            if h.latitude is None and re.fullmatch(r"\d{1,2}\s+\d{1,2}(\.\d+)?\s*[NS]", body):
                h.latitude = parse_lat_lon(body, "N", "S")
            elif h.longitude is None and re.fullmatch(r"\d{1,3}\s+\d{1,2}(\.\d+)?\s*[EW]", body):
                h.longitude = parse_lat_lon(body, "E", "W")
    if device is not None and "instrument" not in h.attrs:  # no '* Sea-Bird …' line
        h.attrs["instrument"] = f"Sea-Bird {device.group(1)} {device.group(2)}".strip()
    if not h.channels and xml_channels:
        h.channels = xml_channels
        h.attrs["channels_from"] = "Fathom <Columns> header (no '# name' lines)"
    h.channels = _place_channels(h.channels, nquan, path)
    _choose_start_time(h, nmea_time, system_time, upload_time, header_label)
    return h


def _place_channels(channels: list[Channel], nquan: int | None, path: PathLike) -> list[Channel]:
    """Columns in the order of the ``# name`` lines; warn when the indices are not 0…n-1.

    A header whose indices skip a number, repeat one or start at 1 still
    describes its columns in order (the data table has one column per line),
    so the order of the lines, never the declared number, places each column.
    """
    declared = [c.index for c in channels]
    if declared != list(range(len(channels))):
        repeats = sorted({i for i in declared if declared.count(i) > 1})
        what = f"repeated {repeats}" if repeats else "not 0…n-1"
        warnings.warn(
            f"{path}: '# name' indices are {what} ({declared[:8]}"
            f"{' …' if len(declared) > 8 else ''}); columns follow the order of the "
            f"{len(channels)} '# name' lines",
            FileHeaderWarning,
            stacklevel=4,
        )
    if nquan is not None and channels and nquan != len(channels):
        warnings.warn(
            f"{path}: '# nquan = {nquan}' but {len(channels)} '# name' lines; "
            "columns follow the '# name' lines",
            FileHeaderWarning,
            stacklevel=4,
        )
    return [c if c.column == k else replace(c, column=k) for k, c in enumerate(channels)]


def _choose_start_time(
    h: Header,
    nmea: pd.Timestamp | None,
    system: pd.Timestamp | None,
    upload: pd.Timestamp | None,
    header_label: str,
) -> None:
    """``start_time``: NMEA UTC, else System UTC, else the instrument's clock, else the upload.

    Only the first two are UTC; a ``# start_time`` labelled ``[NMEA time …]``
    or ``[System UTC …]`` is that clock (at the first scan) and replaces its
    header line.  The others are clocks of unknown
    time zone (instrument or PC), kept without a ``Z``.
    """
    if h.clock is not None and "nmea" in header_label:
        nmea = h.clock  # that clock at the first scan ('first data scan') or the header
    if h.clock is not None and "system utc" in header_label:
        system = h.clock
    choices = (
        (nmea, "NMEA UTC", True),
        (system, "System UTC", True),
        (h.clock, "instrument clock ('# start_time'; time zone not stated)", False),
        (upload, "System UpLoad Time (PC clock; time zone not stated)", False),
    )
    for stamp, source, utc in choices:
        if stamp is not None:
            h.start_time, h.start_time_source, h.start_time_utc = stamp, source, utc
            return


def read_cnv(
    path: PathLike,
    *,
    variables: Mapping[str, str] | None = None,
    latitude: float | None = None,
) -> xr.Dataset:
    r"""Read a Sea-Bird ``.cnv`` file (plain, ``.gz``, ``.bz2`` or ``.zip``) as a raw cast.

    Parameters
    ----------
    path : str or path-like
        The file.
    variables : mapping, optional
        Canonical name -> column (short name, sanitized name or long name)
        overriding the automatic channel mapping, e.g. ``{"temperature": "t190C"}``.
    latitude : float, optional
        Latitude [°N] for pressure -> depth; overrides the header's.

    Returns
    -------
    xarray.Dataset
        A raw cast (dimension ``sample``) in the ctdkit data model; every
        other channel is kept under its sanitized short name, with the
        Sea-Bird name, long name and unit in its attributes.

    Raises
    ------
    FileNotFoundError
        If ``path`` does not exist.
    FileFormatError
        Empty or binary file, truncated header, no data, non-numeric values,
        inconsistent column counts, no temperature or no depth/pressure channel.

    Notes
    -----
    Depth is taken from a depth channel when there is one (it is never
    relabelled as pressure); otherwise it is computed from pressure with
    TEOS-10 at the header (NMEA or ``** Latitude:``) latitude.  IPTS-68
    temperatures are converted with T90 = T68 / 1.00024; values equal to the
    header's ``bad_flag`` become NaN (except in ``flag`` itself, where
    bad_flag marks a scan flagged bad by Loop Edit).  NMEA times are UTC and
    stored as written (no time-zone shift).

    Examples
    --------
    >>> import pathlib, tempfile
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "cast.cnv"
    >>> _ = p.write_text(
    ...     "* NMEA Latitude = 41 10.80 N\n"
    ...     "# name 0 = depSM: Depth [salt water, m]\n"
    ...     "# name 1 = t068C: Temperature [ITS-68, deg C]\n*END*\n"
    ...     "      1.000    20.0048\n      2.000    19.0046\n"
    ... )
    >>> ds = read_cnv(p)
    >>> ds["temperature"].values.round(4).tolist(), ds.attrs["latitude"]
    ([20.0, 19.0], 41.18)
    """
    text, _ = read_text(path)
    return parse_cnv(text, path=path, variables=variables, latitude=latitude)


def parse_cnv(
    text: str,
    *,
    path: PathLike = "<cnv>",
    variables: Mapping[str, str] | None = None,
    latitude: float | None = None,
) -> xr.Dataset:
    """Parse the text of a ``.cnv`` file (see :func:`read_cnv`)."""
    lines = text.splitlines()
    h = parse_header(lines, path)
    if not h.channels:
        upload = _sbe37_upload(lines, h, path)
        if upload is not None:
            return _to_cast(
                h, upload[0], path=path, variables=variables, latitude=latitude, time=upload[1]
            )
        raise FileFormatError(
            f"{path}: line {h.end_line}: header has no '# name N = ...' channel lines; "
            "expected a Sea-Bird .cnv (or a SeaTerm SBE37 upload with "
            "'T, C, P, S, dd Mon yyyy, hh:mm:ss' lines)"
        )
    ncols = len(h.channels)
    body = lines[h.end_line :]
    keep = [i for i, line in enumerate(body) if line.strip()]
    if not keep:
        raise FileFormatError(f"{path}: no data lines after *END* (line {h.end_line})")
    data_lines = [body[i] for i in keep]
    numbers = np.asarray(keep) + h.end_line + 1
    last, before = len(data_lines[-1].rstrip()), len(data_lines[-2].rstrip()) if keep[1:] else 0
    if last < before and not text.endswith(("\n", "\r")):
        raise FileFormatError(
            f"{path}: line {numbers[-1]}: the last data line is shorter than the one before "
            f"({last} vs {before} characters) and the file does not end in a newline: "
            "truncated file? expected complete fixed-width lines"
        )
    table = parse_table(data_lines, numbers, ncols, path=path, fixed_width=11)
    # the header's bad_flag, else SeaSoft's default (never a measured value)
    flag = h.bad_flag if h.bad_flag is not None else DEFAULT_BAD_FLAG
    with np.errstate(invalid="ignore"):  # np.isclose(rtol=1e-6, atol=0), without its overhead
        bad = np.abs(table - flag) <= 1e-6 * abs(flag)
    for c in h.channels:
        if c.kind != "flag":
            table[bad[:, c.column], c.column] = np.nan
    return _to_cast(h, table, path=path, variables=variables, latitude=latitude)


_SBE37_LINE = re.compile(r"^\s*([-\d.,\s]+?),\s*(\d{1,2} \w{3} \d{4}),\s*(\d{2}:\d{2}:\d{2})\s*$")


def _sbe37_upload(
    lines: list[str], h: Header, path: PathLike
) -> tuple[np.ndarray, np.ndarray] | None:
    """Table and times of a SeaTerm SBE37 upload saved as .cnv (no '# name' lines), or None.

    The SBE37 writes ``T, C[, P][, S][, SV], dd Mon yyyy, hh:mm:ss`` (ITS-90
    °C, S/m, dbar, PSU, m/s); which optional fields are present is in its
    status lines (``pressure S/N``, ``output salinity``, ``output sound
    velocity``, each absent or ``do not …``).  The channels go into ``h``.
    """
    head = "\n".join(lines[: h.end_line]).lower()
    data = [(k + 1, line) for k, line in enumerate(lines) if k >= h.end_line and line.strip()]
    matched = ((k, _SBE37_LINE.match(line)) for k, line in data)
    rows = [(k, m) for k, m in matched if m is not None]
    if "sbe37" not in head.replace("-", "").replace(" ", "") or not rows:
        return None
    names = [("t090C", "Temperature [ITS-90, deg C]"), ("c0S/m", "Conductivity [S/m]")]
    if "pressure s/n" in head:
        names.append(("prdM", "Pressure, Strain Gauge [db]"))
    if re.search(r"(?<!not )output salinity", head):
        names.append(("sal00", "Salinity, Practical [PSU]"))
    if re.search(r"(?<!not )output sound velocity", head):
        names.append(("svCM", "Sound Velocity [Chen-Millero, m/s]"))
    table = parse_table(
        [m.group(1).replace(",", " ") for _, m in rows],
        np.array([k for k, _ in rows]),
        len(names),
        path=path,
    )
    h.channels = [classify_channel(j, *n, column=j) for j, n in enumerate(names)]
    h.attrs["channels_from"] = "SBE37 SeaTerm upload (channels from the instrument's status lines)"
    stamps = pd.to_datetime(
        [f"{m.group(2)} {m.group(3)}" for _, m in rows], format="%d %b %Y %H:%M:%S"
    )
    if not h.start_time_utc:  # the instrument's own clock beats the PC's upload time
        h.start_time = pd.Timestamp(stamps[0])
        h.start_time_source = "instrument clock (first sample; time zone not stated)"
    return table, np.asarray(stamps, dtype="datetime64[ns]")


def _to_cast(
    h: Header,
    table: np.ndarray,
    *,
    path: PathLike,
    variables: Mapping[str, str] | None,
    latitude: float | None,
    time: np.ndarray | None = None,
) -> xr.Dataset:
    channels = h.channels
    names_all = [c.short for c in channels]
    lookup: dict[str, Channel] = {}
    for c in channels:
        for key in (c.short, sanitize_name(c.short), c.long):
            lookup.setdefault(key, c)
            lookup.setdefault(key.lower(), c)
    forced: dict[int, str] = {}
    for canonical, column in (variables or {}).items():
        hit = lookup.get(column) or lookup.get(str(column).lower())
        if hit is None:
            raise FileFormatError(
                f"{path}: variables={{{canonical!r}: {column!r}}}: no channel {column!r}; "
                f"channels found: {names_all}"
            )
        forced[hit.column] = canonical
    assigned: dict[int, str] = dict(forced)
    taken = set(forced.values())
    for c in channels:
        if c.column in assigned or c.kind is None:
            continue
        want = f"{c.kind}_2" if c.secondary else c.kind
        if want not in taken:
            assigned[c.column] = want
            taken.add(want)
    history: list[str] = []
    data: dict[str, np.ndarray] = {}
    var_attrs: dict[str, dict[str, Any]] = {}
    for c in channels:
        values = table[:, c.column]
        name = assigned.get(c.column)
        if name is not None and name.split("_")[0] == (c.kind or ""):
            if c.factor != 1.0:
                values = values * c.factor
                history.append(c.note)
        if name is None:
            name = unique_name(sanitize_name(c.short), set(data) | taken)
        attrs: dict[str, Any] = {"sbe_name": c.short, "sbe_long_name": c.long}
        if c.unit:
            attrs["sbe_units"] = c.unit
        if c.note and name.split("_")[0] == c.kind:
            attrs["comment"] = c.note
        if c.kind is None or name not in assigned.values():
            attrs["long_name"] = c.long or c.short
            if c.unit:
                attrs["units"] = c.unit
        data[name] = values
        var_attrs[name] = attrs
    if "temperature" not in data:
        raise FileFormatError(
            f"{path}: no temperature channel; channels found: {names_all} "
            "(map one with variables={'temperature': COLUMN} or --var temperature=COLUMN)"
        )
    if "time" in data:
        tcol = data.pop("time")
        tchan = next(c for c in channels if assigned.get(c.column) == "time")
        time = _channel_time(tchan.short, tcol, h.clock or h.start_time)
        key = unique_name(sanitize_name(tchan.short), set(data))
        data[key] = tcol
        var_attrs[key] = var_attrs.pop("time")
        var_attrs[key].update(long_name=tchan.long or tchan.short, units=tchan.unit or "")
    if "flag" in data and h.bad_flag is not None:
        var_attrs["flag"]["comment"] = (
            f"value {h.bad_flag:g} (the header bad_flag) marks a scan flagged bad by SeaSoft"
        )
    attrs = {k: v for k, v in h.attrs.items() if k != "instrument"}
    if h.bad_flag is not None:
        attrs["bad_flag"] = h.bad_flag
    lat = latitude if latitude is not None else h.latitude
    if latitude is not None and h.latitude is not None and latitude != h.latitude:
        history.append(f"latitude {latitude} given by the caller (header says {h.latitude})")
    if h.start_time_source:
        attrs["start_time_source"] = h.start_time_source
    canon = ("temperature", "depth", "pressure", "conductivity", "salinity")
    build = finish_cast if {"depth", "pressure"} & set(data) else finish_series
    ds = build(
        {k: data.pop(k) for k in canon if k in data},
        extra=data,
        var_attrs=var_attrs,
        time=time,
        latitude=lat,
        longitude=h.longitude,
        start_time=h.start_time if h.start_time_utc else None,
        instrument=h.attrs.get("instrument", "Sea-Bird CTD"),
        attrs=attrs,
        history=[f"read_cnv: {len(table)} scans, {len(channels)} channels", *history],
        **(
            {"source_file": path}
            if build is finish_cast
            else {"path": path, "header": h.attrs, "found": names_all}
        ),
    )
    if h.start_time is not None and not h.start_time_utc:
        ds.attrs["start_time"] = local_time_text(h.start_time)
    return ds


def local_time_text(stamp: pd.Timestamp) -> str:
    """ISO 8601 text of a clock whose time zone is not known: no ``Z``, no offset.

    Examples
    --------
    >>> local_time_text(pd.Timestamp("2021-06-24 06:58:37"))
    '2021-06-24T06:58:37'
    """
    return pd.Timestamp(stamp).strftime("%Y-%m-%dT%H:%M:%S")


def _channel_time(short: str, values: np.ndarray, start: pd.Timestamp | None) -> np.ndarray | None:
    """Sample times from a Sea-Bird time channel; None when they need an unknown start."""
    unit = short[-1]
    finite = np.where(np.isfinite(values), values, 0.0)
    nat = ~np.isfinite(values)
    if unit in "SMH":
        if start is None:
            return None
        scale = {"S": 1.0, "M": 60.0, "H": 3600.0}[unit]
        t = start.to_datetime64() + (finite * scale * 1e9).astype("timedelta64[ns]")
    elif unit == "J":
        if start is None:
            return None
        jan1 = pd.Timestamp(year=start.year, month=1, day=1).to_datetime64()
        t = jan1 + ((finite - 1.0) * 86400e9).astype("timedelta64[ns]")
    else:
        epoch = {"Q": "2000-01-01", "K": "1970-01-01", "Y": "1970-01-01"}[unit]
        t = np.datetime64(epoch, "ns") + (finite * 1e9).astype("timedelta64[ns]")
    t = t.astype("datetime64[ns]")
    t[nat] = np.datetime64("NaT")
    return t
