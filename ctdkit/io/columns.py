"""Generic column tables (CSV, trajectory netCDF): aliases -> canonical names -> raw cast."""

from __future__ import annotations

import re
import warnings
from collections.abc import Mapping
from typing import Any

import numpy as np
import pandas as pd
import xarray as xr

from ctdkit.exceptions import FileFormatError, FileHeaderWarning
from ctdkit.io._common import (
    PathLike,
    find_column,
    normalize_name,
    resolve_mapping,
    sanitize_name,
    unique_name,
)
from ctdkit.io._finish import finish_cast, finish_series
from ctdkit.limits import check_limit

__all__ = [
    "ALIASES",
    "RECORD_QC_ATTRS",
    "TIME_UNITS",
    "columns_to_cast",
    "nmea_degrees",
    "numeric_time",
    "unit_factor",
    "zero_records",
]

#: Recognised column names (compared lower-case, units in brackets removed), in priority order.
ALIASES: Mapping[str, tuple[str, ...]] = {
    "temperature": (
        "temperature",
        "temp",
        "t",
        "temp_c",
        "temperature_c",
        "water_temperature",
        "sea_water_temperature",
        "wtr",
        "t090c",
        "ctdtmp",
    ),
    "depth": ("ctd_depth", "depth", "depth_m", "dep", "z", "depth_below_surface"),
    "pressure": (
        "ctd_pressure",
        "pressure",
        "pres",
        "prs",
        "press",
        "dbar",
        "p",
        "sea_pressure",
        "ctdprs",
    ),
    "time": (
        "ctd_time",
        "time",
        "datetime",
        "date_time",
        "date/time",
        "timestamp",
        "time_utc",
        "juld",
    ),
    "conductivity": ("conductivity", "cond", "c"),
    "salinity": ("salinity", "sal", "psal", "practical_salinity", "s", "ctdsal"),
    "latitude": ("latitude", "lat"),
    "longitude": ("longitude", "lon", "long"),
}
_STANDARD_NAMES = {
    "temperature": "sea_water_temperature",
    "depth": "depth",
    "pressure": "sea_water_pressure",
    "time": "time",
    "conductivity": "sea_water_electrical_conductivity",
    "salinity": "sea_water_practical_salinity",
    "latitude": "latitude",
    "longitude": "longitude",
}


#: Unit written in a column name -> (factor to the canonical unit, canonical name it applies to).
_UNITS: tuple[tuple[str, float, str], ...] = (
    (r"\bi?pts-?68\b|\bits-68\b", 1.0 / 1.00024, "temperature"),  # IPTS-68 -> ITS-90
    (r"micro\s*siemens\s*per\s*centimet|[uµμ]s/cm", 1e-4, "conductivity"),
    (r"milli\s*siemens\s*per\s*centimet|ms/cm", 0.1, "conductivity"),
    (r"\bpsi\b", 0.6894757, "pressure"),
    (r"\bbar\b", 10.0, "pressure"),
    (r"\bkpa\b", 0.1, "pressure"),
    (r"\b(ft|feet)\b", 0.3048, "depth"),
    (r"\bcm\b", 0.01, "depth"),
)


def unit_factor(canonical: str, column: str, unit: str = "") -> tuple[float, str]:
    """Factor to the canonical unit from the unit written in a column name or units row.

    Returns ``(1.0, '')`` when the unit is canonical or not recognised (the
    column name, with its unit, is kept in ``source_name``).

    Examples
    --------
    >>> unit_factor("conductivity", "Conductivity (MicroSiemens per Centimeter)")[0]
    0.0001
    >>> unit_factor("pressure", "Pressure (Decibar)")
    (1.0, '')
    """
    text = f"{column} {unit}".lower()
    for pattern, factor, name in _UNITS:
        if name == canonical and re.search(pattern, text):
            return factor, f"{canonical}: {column!r} × {factor:g} to canonical units"
    return 1.0, ""


def map_columns(
    columns: list[str],
    variables: Mapping[str, str] | None,
    path: PathLike,
    *,
    standard_names: Mapping[str, str] | None = None,
) -> dict[str, str]:
    """Canonical name -> column: the caller's ``variables`` first, then aliases, then CF names."""
    mapping = resolve_mapping(variables, columns, path)
    used = set(mapping.values())
    for canonical, aliases in ALIASES.items():
        if canonical in mapping:
            continue
        col = find_column(columns, aliases, exclude=used)
        if col is None and standard_names:
            std = _STANDARD_NAMES[canonical]
            col = next((c for c in columns if c not in used and standard_names.get(c) == std), None)
        if col is not None:
            mapping[canonical] = col
            used.add(col)
    return mapping


def columns_to_cast(
    table: Mapping[str, Any],
    *,
    path: PathLike,
    variables: Mapping[str, str] | None = None,
    latitude: float | None = None,
    attrs: Mapping[str, Any] | None = None,
    var_attrs: Mapping[str, Mapping[str, Any]] | None = None,
    standard_names: Mapping[str, str] | None = None,
    instrument: str | None = None,
    reader: str = "read_csv",
    time_units: str | None = None,
) -> xr.Dataset:
    """Build one raw cast, in time order, from named 1-D columns.

    Columns are recognised by :data:`ALIASES` (or the caller's ``variables``);
    every other numeric column is kept under its sanitized name.  A numeric
    time column becomes ``time`` by :func:`numeric_time` (``time_units``).
    """
    columns = list(table)
    check_limit("max_columns", len(columns), f"{path}: columns")
    mapping = map_columns(columns, variables, path, standard_names=standard_names)
    if "temperature" not in mapping:
        raise FileFormatError(
            f"{path}: no temperature column; columns found: {columns} "
            "(map one with variables={'temperature': COLUMN} or --var temperature=COLUMN)"
        )
    meta = dict(attrs or {})
    history = [f"{reader}: {len(np.asarray(table[mapping['temperature']]))} samples"]
    history += [f"{k} <- column {v!r}" for k, v in mapping.items()]
    core: dict[str, np.ndarray] = {}
    for name in ("temperature", "depth", "pressure", "conductivity", "salinity"):
        if name in mapping:
            core[name] = _numeric(table[mapping[name]], mapping[name], path)
            unit = str((var_attrs or {}).get(mapping[name], {}).get("source_units", ""))
            factor, note = unit_factor(name, mapping[name], unit)
            if factor != 1.0:
                core[name] = core[name] * factor
                history.append(note)
    time = None
    time_qc = None
    if "time" in mapping:
        column = mapping["time"]
        if np.issubdtype(np.asarray(table[column]).dtype, np.number):
            explicit = "time" in (variables or {}) or time_units is not None
            try:
                time, note = numeric_time(
                    table[column],
                    time_units,
                    column=column,
                    path=path,
                    start=meta.get("start_time", meta.get("start")),
                )
            except FileFormatError:
                if explicit:
                    raise
                history.append(f"numeric time column {column!r} kept as is (no epoch known)")
                del mapping["time"]
            else:
                history.append(note)
                unset = np.isnat(time) & np.isfinite(np.asarray(table[column], dtype=float))
                if unset.any():
                    time_qc = np.where(unset, 4, 1).astype(np.int8)
                    history.append(
                        f"{int(unset.sum())} records stamped 0 or before 1971 (an unset clock): "
                        "time NaT, time_qc = 4"
                    )
        else:
            values, date_col = _with_date(table, column)
            if date_col:
                history.append(f"time <- columns {date_col!r} + {column!r} (date and time of day)")
                mapping["date"] = date_col
            time = _times(values, date_col or column, path)
    lat = latitude
    lon = None
    for key in ("latitude", "longitude"):
        if key in mapping:
            vals = nmea_degrees(_numeric(table[mapping[key]], mapping[key], path), key)
            finite = vals[np.isfinite(vals)]
            value = float(np.median(finite)) if finite.size else None
            if key == "latitude" and lat is None:
                lat = value
            if key == "longitude":
                lon = value
    used = set(mapping.values()) - {mapping.get("latitude"), mapping.get("longitude")}
    extra: dict[str, np.ndarray] = {}
    extra_attrs: dict[str, dict[str, Any]] = {}
    taken = set(core) | {"time"}
    for col in columns:
        if col in used:
            continue
        values = np.asarray(table[col])
        if not (np.issubdtype(values.dtype, np.number) or np.issubdtype(values.dtype, "M")):
            values = pd.to_numeric(pd.Series(values), errors="coerce").to_numpy()
            if not np.isfinite(values).any():
                continue
        name = unique_name(sanitize_name(col), taken)
        taken.add(name)  # grown in place: a new set per column was quadratic in wide files
        extra[name] = values
        extra_attrs[name] = {**dict((var_attrs or {}).get(col, {})), "source_name": col}
    order = None
    if time is not None:
        tt = time.astype("datetime64[ns]").astype(np.int64).astype(float)
        tt[np.isnat(time)] = np.inf
        if np.any(np.diff(tt[np.isfinite(tt)]) < 0):  # NaT records do not force a sort
            order = np.argsort(tt, kind="stable")
            history.append("samples sorted into time order")
    zero = zero_records(core)
    if zero.any():
        core = {k: np.where(zero, np.nan, v) for k, v in core.items()}
        extra["record_qc"] = np.where(zero, 4, 1).astype(np.int8)
        extra_attrs["record_qc"] = dict(RECORD_QC_ATTRS)
        history.append(f"{int(zero.sum())} all-zero records (sensor off) set NaN, record_qc = 4")
    if time_qc is not None:
        extra["time_qc"] = time_qc
        extra_attrs["time_qc"] = {
            "long_name": "time quality flag",
            "flag_values": np.array([1, 4], dtype=np.int8),
            "flag_meanings": "good unset_clock_zero_or_before_1971",
        }
    if order is not None:
        core = {k: v[order] for k, v in core.items()}
        extra = {k: v[order] for k, v in extra.items()}
        time = time[order] if time is not None else None
    attrs_core = {
        k: {**dict((var_attrs or {}).get(mapping[k], {})), "source_name": mapping[k]} for k in core
    }
    for a in attrs_core.values():
        for key in ("units", "standard_name", "long_name", "_FillValue", "missing_value"):
            a.pop(key, None)  # canonical CF attributes come from the data model
    if time is not None:
        extra_attrs.setdefault("time", {"source_name": mapping["time"]})
    profile = "depth" in mapping or "pressure" in mapping  # else a logger: a time series
    build = finish_cast if profile else finish_series
    return build(
        core,
        extra=extra,
        var_attrs={**attrs_core, **extra_attrs},
        time=time,
        latitude=lat,
        longitude=lon,
        start_time=_first_time(time),
        instrument=instrument,
        attrs=meta,
        history=history,
        **({"source_file": path} if profile else {"path": path, "header": meta, "found": columns}),
    )


#: ``time_units`` choices of :func:`numeric_time` besides CF ``<unit> since <date>``.
TIME_UNITS = ("unix", "unix_ms", "datenum", "timeJ", "timeS")
_DAY_NS = 86400 * 10**9


def numeric_time(
    values: Any,
    units: str | None = None,
    *,
    column: str = "time",
    path: PathLike = "<table>",
    start: Any = None,
) -> tuple[np.ndarray, str]:
    """Times from a numeric column: unix seconds, days since, MATLAB datenum, timeJ, timeS.

    Parameters
    ----------
    values : array_like
        The column.
    units : str, optional
        ``'unix'`` (seconds since 1970), ``'unix_ms'``, ``'datenum'`` (MATLAB
        days, 1 = 0000-01-01), ``'timeJ'`` (Sea-Bird Julian day of ``start``'s
        year, 1.0 = Jan 1 00:00), ``'timeS'`` (seconds since ``start``) or a CF
        ``'<seconds|minutes|hours|days> since <date>'``.  Default: told from the
        values — 3e8…4.1e9 are unix seconds (1979–2099), 3e11…4.1e12 unix
        milliseconds, 7e5…8e5 MATLAB datenums (1916–2190); anything else needs
        ``units``.
    start : datetime-like, optional
        Start time for ``timeJ`` (its year) and ``timeS``.

    Returns
    -------
    (numpy.ndarray of datetime64[ns], str)
        The times and a note for ``history``.  Records stamped 0 or before
        1971 (an unset logger clock) are NaT.

    Raises
    ------
    FileFormatError
        The unit cannot be told from the values (pass ``time_units`` /
        ``--time-units``), or ``timeJ``/``timeS`` without a start time.

    Examples
    --------
    >>> t, note = numeric_time([1.6e9, 1.6e9 + 60])
    >>> str(t[0]), note
    ('2020-09-13T12:26:40.000000000', "time <- column 'time' as unix seconds")
    >>> str(numeric_time([738000.5], "datenum")[0][0])
    '2020-07-28T12:00:00.000000000'
    """
    v = np.asarray(values, dtype=float)
    finite = v[np.isfinite(v) & (v != 0)]
    unit = units
    if unit is None and finite.size:
        lo, hi = float(np.min(finite)), float(np.max(finite))
        for name, (a, b) in {"unix": (3e8, 4.1e9), "unix_ms": (3e11, 4.1e12)}.items():
            if a <= lo and hi <= b:
                unit = name
        if unit is None and 7e5 <= lo and hi <= 8e5:
            unit = "datenum"
    if unit is None:
        raise FileFormatError(
            f"{path}: numeric time column {column!r}: cannot tell its unit from the values "
            f"({finite.min() if finite.size else 'none'} …); give time_units= (--time-units): "
            f"one of {TIME_UNITS} or '<seconds|days> since <date>'"
        )
    ns = _to_ns(v, unit, column=column, path=path, start=start)
    with np.errstate(invalid="ignore"):
        ok = np.isfinite(ns) & (ns >= 365 * _DAY_NS)  # 0 / 1970 stamps: an unset clock
    out = np.full(v.shape, np.datetime64("NaT"), dtype="datetime64[ns]")
    out[ok] = ns[ok].astype(np.int64).astype("datetime64[ns]")
    return out, f"time <- column {column!r} as {unit_label(unit)}"


def unit_label(unit: str) -> str:
    """Words for a ``time_units`` value (for history)."""
    return {
        "unix": "unix seconds",
        "unix_ms": "unix milliseconds",
        "datenum": "MATLAB datenum",
        "timeJ": "Julian days of the start year",
        "timeS": "seconds since the start time",
    }.get(unit, unit)


def _to_ns(v: np.ndarray, unit: str, *, column: str, path: PathLike, start: Any) -> np.ndarray:
    scale = {"unix": 1e9, "unix_ms": 1e6}
    if unit in scale:
        return v * scale[unit]
    if unit == "datenum":  # MATLAB: day 719529 is 1970-01-01
        return (v - 719529.0) * _DAY_NS
    m = re.fullmatch(r"\s*(second|minute|hour|day)s?\s+since\s+(.+)", unit, flags=re.IGNORECASE)
    if m:
        step = {"second": 1e9, "minute": 60e9, "hour": 3600e9, "day": float(_DAY_NS)}
        epoch = (
            pd.Timestamp(m.group(2)).tz_localize(None)
            if pd.Timestamp(m.group(2)).tz
            else pd.Timestamp(m.group(2))
        )
        return epoch.value + v * step[m.group(1).lower()]
    if unit in ("timeJ", "timeS"):
        if start is None:
            raise FileFormatError(
                f"{path}: time column {column!r} in {unit} needs a start time (none in the file)"
            )
        t0 = pd.Timestamp(start)
        if unit == "timeS":
            return t0.value + v * 1e9
        return pd.Timestamp(year=t0.year, month=1, day=1).value + (v - 1.0) * _DAY_NS
    raise FileFormatError(
        f"{path}: time_units {unit!r} not understood; expected one of {TIME_UNITS} "
        "or '<seconds|minutes|hours|days> since <date>'"
    )


_TIME_OF_DAY = re.compile(r"\d{1,2}:\d{2}(:\d{2}(\.\d+)?)?")


def _with_date(table: Mapping[str, Any], column: str) -> tuple[Any, str | None]:
    """A time-of-day column joined to the table's date column (AML, SAIV …), if it needs one."""
    values = np.asarray(table[column])
    sample = [str(v).strip() for v in values[:50]]
    if not sample or not all(_TIME_OF_DAY.fullmatch(v) for v in sample if v):
        return values, None
    dates = [c for c in table if c != column and normalize_name(str(c)).startswith("date")]
    if not dates:
        return values, None
    date = np.asarray(table[dates[0]]).astype(str)
    return np.char.add(np.char.add(date, " "), values.astype(str)), dates[0]


#: Attributes of ``record_qc`` (records a logger wrote with its sensors off).
RECORD_QC_ATTRS = {
    "long_name": "record quality flag",
    "flag_values": np.array([1, 4], dtype=np.int8),
    "flag_meanings": "good all_zero_or_unset_clock",
}


def zero_records(core: Mapping[str, np.ndarray]) -> np.ndarray:
    """Records whose every canonical value is exactly 0 (a logger writing with its sensors off).

    Needs at least three channels: 0 °C at 0 m (or 0 dbar) is a real sample
    under ice, 0 °C at 0 dbar with conductivity 0 S/m is not.

    Examples
    --------
    >>> zero_records({"temperature": np.array([0.0, 9.1]), "pressure": np.array([0.0, 0.0]),
    ...               "conductivity": np.array([0.0, 3.2])})
    array([ True, False])
    """
    arrays = [np.asarray(v, dtype=float) for v in core.values()]
    if len(arrays) < 3:
        return np.zeros(len(arrays[0]) if arrays else 0, dtype=bool)
    return np.logical_and.reduce([a == 0 for a in arrays])


def nmea_degrees(values: np.ndarray, kind: str) -> np.ndarray:
    """Decimal degrees from a position column, reading NMEA ``dddmm.mmmm`` when it is one.

    A column whose values exceed ±90 (latitude) or ±180 (longitude) but stay
    within ±9000/±18000 is NMEA-style degrees and minutes (SeaExplorer,
    Slocum ``m_gps_lat``): 4408.899 -> 44° 08.899′ = 44.14832°.

    Examples
    --------
    >>> nmea_degrees(np.array([4408.899, -6313.188]), "latitude").round(5).tolist()
    [44.14832, -63.2198]
    """
    limit = 90.0 if kind == "latitude" else 180.0
    finite = np.abs(values[np.isfinite(values)])
    if not finite.size or finite.max() <= limit or finite.max() > 100 * limit:
        return values
    deg = np.trunc(values / 100.0)
    return deg + (values - 100.0 * deg) / 60.0


def _first_time(time: np.ndarray | None) -> Any:
    if time is None:
        return None
    good = time[~np.isnat(time)]
    return pd.Timestamp(good.min()) if good.size else None


def _numeric(values: Any, column: str, path: PathLike) -> np.ndarray:
    arr = np.asarray(values)
    if np.issubdtype(arr.dtype, np.number):
        return arr.astype(np.float64)
    s = pd.Series(arr)
    out = pd.to_numeric(s, errors="coerce")
    bad = out.isna() & s.notna() & ~s.astype(str).str.strip().isin(["", "NA", "NaN", "nan"])
    if bad.any():
        i = int(np.flatnonzero(bad.to_numpy())[0])
        raise FileFormatError(
            f"{path}: column {column!r}, row {i + 1}: non-numeric value {arr[i]!r}; "
            "expected a number"
        )
    return out.to_numpy(dtype=np.float64)


_NUMERIC_DATE = re.compile(r"\s*(\d{1,2})([/.\-])(\d{1,2})[/.\-](\d{2,4})\b")


def day_first(values: Any, column: str, path: PathLike) -> bool | None:
    """Order of ``NN/NN/YYYY`` dates: True day/month, False month/day, None not such dates.

    By rule: an order named in the column (``Date (mm/dd/yy)``), else a field
    above 12, else ``dd.mm.yyyy`` (dots: European), else ambiguous — read as
    month/day with a :class:`~ctdkit.exceptions.FileHeaderWarning`.
    """
    name = column.lower()
    if re.search(r"dd[/.\-]mm", name):
        return True
    if re.search(r"mm[/.\-]dd", name):
        return False
    matches = (_NUMERIC_DATE.match(str(v)) for v in np.asarray(values)[:2000])
    found = [m for m in matches if m is not None]
    if not found:
        return None
    if any(int(m.group(1)) > 12 for m in found):
        return True
    if any(int(m.group(3)) > 12 for m in found):
        return False
    if found[0].group(2) in ".-":  # 'dd.mm.yyyy' (European)
        return True
    warnings.warn(
        f"{path}: dates in {column!r} such as {found[0].group(0).strip()!r} can be "
        "day/month or month/day; read as month/day (name the order in the column, "
        "e.g. 'Date (dd/mm/yyyy)')",
        FileHeaderWarning,
        stacklevel=4,
    )
    return False


def _times(values: Any, column: str, path: PathLike) -> np.ndarray:
    arr = np.asarray(values)
    if np.issubdtype(arr.dtype, np.datetime64):
        return arr.astype("datetime64[ns]")
    first = day_first(arr, column, path)
    try:
        stamps = pd.to_datetime(arr, utc=True, dayfirst=bool(first), format="mixed")
        return np.asarray(stamps.tz_localize(None), dtype="datetime64[ns]")
    except (ValueError, TypeError) as exc:
        raise FileFormatError(
            f"{path}: time column {column!r}: cannot read dates ({exc}); expected ISO 8601"
        ) from None
