"""Generic column tables (CSV, trajectory netCDF): aliases -> canonical names -> raw cast."""

from __future__ import annotations

import re
from collections.abc import Mapping
from typing import Any

import numpy as np
import pandas as pd
import xarray as xr

from ctdkit.exceptions import FileFormatError
from ctdkit.io._common import PathLike, find_column, resolve_mapping, sanitize_name, unique_name
from ctdkit.io._finish import finish_cast

__all__ = ["ALIASES", "columns_to_cast", "unit_factor"]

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
    ),
    "depth": ("ctd_depth", "depth", "depth_m", "dep", "z", "depth_below_surface"),
    "pressure": ("ctd_pressure", "pressure", "pres", "prs", "press", "dbar", "p", "sea_pressure"),
    "time": ("ctd_time", "time", "datetime", "date_time", "timestamp", "time_utc", "juld"),
    "conductivity": ("conductivity", "cond", "c"),
    "salinity": ("salinity", "sal", "psal", "practical_salinity", "s"),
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
) -> xr.Dataset:
    """Build one raw cast, in time order, from named 1-D columns.

    Columns are recognised by :data:`ALIASES` (or the caller's ``variables``);
    every other numeric column is kept under its sanitized name.
    """
    columns = list(table)
    mapping = map_columns(columns, variables, path, standard_names=standard_names)
    if "temperature" not in mapping:
        raise FileFormatError(
            f"{path}: no temperature column; columns found: {columns} "
            "(map one with variables={'temperature': COLUMN} or --var temperature=COLUMN)"
        )
    if "depth" not in mapping and "pressure" not in mapping:
        raise FileFormatError(
            f"{path}: no depth or pressure column; columns found: {columns} "
            "(map one with variables={'depth': COLUMN} or --var depth=COLUMN)"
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
    if "time" in mapping:
        if np.issubdtype(np.asarray(table[mapping["time"]]).dtype, np.number):
            history.append(f"numeric time column {mapping['time']!r} kept as is (no epoch known)")
            del mapping["time"]
        else:
            time = _times(table[mapping["time"]], mapping["time"], path)
    lat = latitude
    lon = None
    for key in ("latitude", "longitude"):
        if key in mapping:
            vals = _numeric(table[mapping[key]], mapping[key], path)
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
        name = unique_name(sanitize_name(col), taken | set(extra))
        extra[name] = values
        extra_attrs[name] = {**dict((var_attrs or {}).get(col, {})), "source_name": col}
    order = None
    if time is not None:
        tt = time.astype("datetime64[ns]").astype(np.int64).astype(float)
        tt[np.isnat(time)] = np.inf
        if np.any(np.diff(tt) < 0):
            order = np.argsort(tt, kind="stable")
            history.append("samples sorted into time order")
    if order is not None:
        core = {k: v[order] for k, v in core.items()}
        extra = {k: v[order] for k, v in extra.items()}
        time = time[order]
    attrs_core = {
        k: {**dict((var_attrs or {}).get(mapping[k], {})), "source_name": mapping[k]} for k in core
    }
    for a in attrs_core.values():
        for key in ("units", "standard_name", "long_name", "_FillValue", "missing_value"):
            a.pop(key, None)  # canonical CF attributes come from the data model
    if time is not None:
        extra_attrs.setdefault("time", {"source_name": mapping["time"]})
    return finish_cast(
        core,
        extra=extra,
        var_attrs={**attrs_core, **extra_attrs},
        time=time,
        latitude=lat,
        longitude=lon,
        start_time=_first_time(time),
        instrument=instrument,
        source_file=path,
        attrs=meta,
        history=history,
    )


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


def _times(values: Any, column: str, path: PathLike) -> np.ndarray:
    arr = np.asarray(values)
    if np.issubdtype(arr.dtype, np.datetime64):
        return arr.astype("datetime64[ns]")
    try:
        return np.asarray(pd.to_datetime(arr, utc=True).tz_localize(None), dtype="datetime64[ns]")
    except (ValueError, TypeError) as exc:
        raise FileFormatError(
            f"{path}: time column {column!r}: cannot read dates ({exc}); expected ISO 8601"
        ) from None
