"""RBR ``.rsk`` files (an SQLite database per deployment), read with the standard library."""

from __future__ import annotations

import sqlite3
from pathlib import Path

import numpy as np
import xarray as xr

from ctdkit.exceptions import FileFormatError
from ctdkit.io._common import PathLike, sanitize_name, unique_name
from ctdkit.io._finish import finish_cast, finish_series
from ctdkit.io.columns import unit_factor

__all__ = ["read_rsk"]

#: RBR long name (lower case) -> canonical name; 'sea pressure' (absolute - 10.1325 dbar)
#: is the CTD pressure, the absolute 'pressure' is kept as pressure_absolute.
_KINDS = {
    "temperature": "temperature",
    "sea pressure": "pressure",
    "pressure": "pressure_absolute",
    "depth": "depth",
    "conductivity": "conductivity",
    "salinity": "salinity",
}


def read_rsk(path: PathLike, *, latitude: float | None = None) -> xr.Dataset:
    """Read an RBR ``.rsk`` (logger/CTD) file as one raw cast.

    Parameters
    ----------
    path : str or path-like
        The ``.rsk`` file (uncompressed: it is an SQLite database).
    latitude : float, optional
        Latitude [°N] for pressure -> depth.

    Returns
    -------
    xarray.Dataset
        One raw cast along ``sample``: ``temperature`` [°C], ``pressure`` (RBR
        *sea* pressure [dbar]; the absolute pressure is ``pressure_absolute``),
        ``depth``, ``conductivity`` (mS/cm × 0.1 -> S/m), ``salinity``, every
        other channel under its sanitized long name (units in ``units``), and
        ``time`` from ``tstamp`` (ms since 1970, UTC).  A logger without depth
        or pressure (an RBRsolo T) is a time series along ``time`` with a
        scalar nominal ``depth`` (NaN: the file does not give it).

    Raises
    ------
    FileFormatError
        Not an RBR database (no ``channels``/``data`` tables) or no
        temperature, naming the file.

    Notes
    -----
    The schema (tables ``dbInfo``, ``instruments``, ``channels``, ``data``
    with one ``channelNN`` column per channel) is the same in RSK 1.x "full"
    and 2.x "EPdesktop" files; pyrsktools 1.3 reads neither of the zoo's
    samples (1.7.15 unsupported; 2.0.0 lacks a ``collapsed`` column), so the
    tables are read directly with :mod:`sqlite3`.
    """
    p = Path(path)
    if not p.is_file():
        raise FileNotFoundError(f"{p}: no such file")
    try:
        with sqlite3.connect(f"file:{p}?mode=ro", uri=True) as db:
            channels = db.execute(
                "SELECT channelID, shortName, longName, units FROM channels ORDER BY channelID"
            ).fetchall()
            rows = np.array(db.execute("SELECT * FROM data ORDER BY tstamp").fetchall(), float)
            info = db.execute("SELECT version, type FROM dbInfo").fetchone()
            inst = db.execute("SELECT serialID, model FROM instruments").fetchone()
    except sqlite3.Error as exc:
        raise FileFormatError(
            f"{p}: not an RBR .rsk database ({exc}); expected tables channels and data"
        ) from None
    if rows.size == 0:
        raise FileFormatError(f"{p}: the data table of this .rsk is empty")
    core: dict[str, np.ndarray] = {}
    extra: dict[str, np.ndarray] = {}
    var_attrs: dict[str, dict[str, str]] = {}
    history = [f"read_rsk: {len(rows)} samples, {len(channels)} channels (RSK {info[0]})"]
    for k, (_, short, long, units) in enumerate(channels, start=1):
        values = rows[:, k]
        name = _KINDS.get(str(long).strip().lower())
        if name and name not in core and name != "pressure_absolute":
            factor, note = unit_factor(name, str(long), str(units or ""))
            if factor != 1.0:
                values = values * factor
                history.append(note)
            core[name] = values
        else:
            name = unique_name(sanitize_name(name or long or short), set(core) | set(extra))
            extra[name] = values
            var_attrs[name] = {"long_name": str(long), "units": str(units or "")}
        var_attrs.setdefault(name, {})["rbr_name"] = str(short)
    found = [str(c[2]) for c in channels]
    if "temperature" not in core:
        raise FileFormatError(f"{p}: an .rsk needs a temperature channel; channels found: {found}")
    time = (rows[:, 0].astype(np.int64) * 1_000_000).astype("datetime64[ns]")
    profile = bool({"depth", "pressure"} & set(core))  # else a T logger: a time series
    build = finish_cast if profile else finish_series
    return build(
        core,
        extra=extra,
        var_attrs=var_attrs,
        time=time,
        latitude=latitude,
        start_time=time[0],
        instrument=f"RBR {inst[1]} {inst[0]}" if inst else "RBR",
        attrs={"start_time_source": "first tstamp (UTC)"},
        history=history,
        **({"source_file": p} if profile else {"path": p, "found": found}),
    )
