"""Slocum glider binary logs (``.dbd/.ebd/.sbd/.tbd/.mbd/.nbd``, compressed ``.dcd/.ecd/…``)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import xarray as xr

from ctdkit.exceptions import FileFormatError
from ctdkit.io._common import PathLike
from ctdkit.io._finish import finish_cast
from ctdkit.io.columns import RECORD_QC_ATTRS, zero_records
from ctdkit.profile import split_legs

__all__ = ["SLOCUM_EXTENSIONS", "find_cache", "read_slocum"]

#: Science-bay file -> flight-computer file of the same segment (and compressed forms).
_PAIRS = {"ebd": "dbd", "tbd": "sbd", "nbd": "mbd", "ecd": "dcd", "tcd": "scd", "ncd": "mcd"}
#: Extensions read by :func:`read_slocum`.
SLOCUM_EXTENSIONS = tuple(_PAIRS) + tuple(_PAIRS.values())
#: Seconds since 1970 before which a CTD record is an unset clock (1971-01-01).
_EPOCH_GUARD = 365 * 86400.0


def find_cache(path: PathLike, cache: PathLike | None = None) -> Path:
    """The ``.cac`` sensor-list cache folder: ``cache``, else a ``cac/`` beside or above ``path``.

    Raises
    ------
    FileFormatError
        No such folder (the places searched are named).
    """
    if cache is not None:
        found = Path(cache)
        if not found.is_dir():
            raise FileFormatError(f"{path}: cache folder {cache} does not exist")
        return found
    here = Path(path).resolve().parent
    tried = [p / "cac" for p in (here, *here.parents)][:4]
    for candidate in tried:
        if candidate.is_dir():
            return candidate
    raise FileFormatError(
        f"{path}: no .cac sensor-list cache: expected a 'cac/' folder beside or above the file "
        f"(searched {', '.join(str(t) for t in tried)}) or --cache DIR"
    )


def _open(path: Path, cache: Path):
    try:
        import dbdreader
    except ImportError:
        raise FileFormatError(
            f"{path}: Slocum glider files need dbdreader: pip install ctdkit[glider]"
        ) from None
    try:
        return dbdreader.DBD(str(path), cacheDir=str(cache))
    except Exception as exc:  # dbdreader raises its own error types
        raise FileFormatError(f"{path}: dbdreader cannot open it ({exc})") from None


def _get(dbd, name: str) -> tuple[np.ndarray, np.ndarray]:
    if name not in dbd.parameterNames:
        return np.empty(0), np.empty(0)
    t, v = dbd.get(name)
    return np.asarray(t, dtype=float), np.asarray(v, dtype=float)


def read_slocum(
    path: PathLike, *, cache: PathLike | None = None, latitude: float | None = None
) -> xr.Dataset:
    """Read a Slocum glider segment (science CTD + flight GPS) with dbdreader.

    Parameters
    ----------
    path : str or path-like
        A science (``.ebd/.tbd/.nbd``, ``.ecd/…``) or flight (``.dbd/.sbd/.mbd``,
        ``.dcd/…``) file; its partner of the same segment, when present beside
        it, is read too (the CTD from the science file, GPS from the flight file).
    cache : str or path-like, optional
        Folder of ``.cac`` sensor-list caches; default a ``cac/`` folder beside
        or above the file.
    latitude : float, optional
        Latitude [°N] for pressure -> depth; default the median GPS latitude.

    Returns
    -------
    xarray.Dataset
        A raw cast along ``sample`` (one per CTD record): ``temperature``
        (``sci_water_temp``, °C), ``pressure`` (``sci_water_pressure``, bar × 10
        -> dbar), ``conductivity`` (``sci_water_cond``, S/m), ``time`` (the
        CTD's own ``sci_ctd41cp_timestamp`` when set, else ``sci_m_present_time``)
        and ``gps_latitude``/``gps_longitude`` interpolated on the CTD times
        (from ``m_gps_lat/lon``, else ``m_lat/lon``).  Records that are all zero
        or stamped before 1971 (an unset clock) are kept but NaN and flagged
        ``record_qc = 4``.  Each yo (dive or climb) is a leg: ``leg`` and
        ``leg_direction`` as :func:`ctdkit.split_legs` gives them.

    Raises
    ------
    FileFormatError
        No cache folder, dbdreader missing or failing, or no ``sci_water_temp``
        records (the file is named).

    Notes
    -----
    dbdreader (Smeed & Woodward; https://github.com/smerckel/dbdreader) decodes
    the binary; the sensor list of each file is in the ``.cac`` cache named by
    its ``sensor_list_crc``.
    """
    p = Path(path)
    cac = find_cache(p, cache)
    ext = p.suffix.lower().lstrip(".")
    partners = {v: k for k, v in _PAIRS.items()}
    other_ext = _PAIRS.get(ext) or partners.get(ext)
    others = [p.with_suffix(s) for s in ("." + str(other_ext), "." + str(other_ext).upper())]
    other = next((o for o in others if other_ext and o.exists()), None)
    science, flight = (p, other) if ext in _PAIRS else (other, p)
    files = [f for f in (science, flight) if f is not None]
    core: dict[str, np.ndarray] = {}
    time = np.empty(0)
    history = []
    for f in files:
        dbd = _open(f, cac)
        try:
            t, temp = _get(dbd, "sci_water_temp")
            if t.size and "temperature" not in core:
                _, pres = _get(dbd, "sci_water_pressure")
                _, cond = _get(dbd, "sci_water_cond")
                tc, ctd_t = _get(dbd, "sci_ctd41cp_timestamp")
                n = t.size
                core = {
                    "temperature": temp,
                    "pressure": pres[:n] * 10.0 if pres.size == n else np.full(n, np.nan),
                    "conductivity": cond[:n] if cond.size == n else np.full(n, np.nan),
                }
                time = t
                if ctd_t.size == n and np.all(ctd_t > _EPOCH_GUARD):
                    time = ctd_t
                    history.append("time: sci_ctd41cp_timestamp (the CTD's clock)")
                else:
                    history.append("time: sci_m_present_time (science computer clock)")
                history.append(f"CTD from {f.name}: {n} records; pressure bar × 10 -> dbar")
            gps_t, lat = _get(dbd, "m_gps_lat")
            _, lon = _get(dbd, "m_gps_lon")
            if not gps_t.size:
                gps_t, lat = _get(dbd, "m_lat")
                _, lon = _get(dbd, "m_lon")
            if gps_t.size and lat.size == lon.size == gps_t.size:
                core["_gps_t"], core["_lat"], core["_lon"] = gps_t, lat, lon
        finally:
            dbd.close()
    if "temperature" not in core:
        raise FileFormatError(
            f"{p}: no sci_water_temp records in {', '.join(f.name for f in files)}; "
            "expected a Slocum segment with a science CTD"
        )
    gps = [core.pop(k, np.empty(0)) for k in ("_gps_t", "_lat", "_lon")]
    bad = (time < _EPOCH_GUARD) | zero_records(core)
    for k in core:
        core[k] = np.where(bad, np.nan, core[k])
    extra: dict[str, np.ndarray] = {
        "record_qc": np.where(bad, 4, 1).astype(np.int8),
    }
    var_attrs = {"record_qc": dict(RECORD_QC_ATTRS)}
    lat0 = lon0 = None
    if gps[0].size:
        gt, glat, glon = gps
        extra["gps_latitude"] = np.interp(time, gt, glat, left=np.nan, right=np.nan)
        extra["gps_longitude"] = np.interp(time, gt, glon, left=np.nan, right=np.nan)
        lat0, lon0 = float(np.nanmedian(glat)), float(np.nanmedian(glon))
        history.append(f"GPS: {gt.size} fixes interpolated on the CTD times")
    if bad.any():
        history.append(f"{int(bad.sum())} all-zero or pre-1971 CTD records set NaN, record_qc = 4")
    stamps = np.where(bad, np.nan, time)
    t64 = np.full(time.shape, np.datetime64("NaT"), dtype="datetime64[ns]")
    ok = np.isfinite(stamps)
    t64[ok] = (stamps[ok] * 1e9).astype("int64").astype("datetime64[ns]")
    ds = finish_cast(
        core,
        extra=extra,
        var_attrs=var_attrs,
        time=t64,
        latitude=latitude if latitude is not None else lat0,
        longitude=lon0,
        start_time=t64[ok].min() if ok.any() else None,
        instrument="Slocum glider",
        source_file=p,
        attrs={"featureType": "trajectory", "start_time_source": "CTD record time (UTC)"},
        history=[f"read_slocum: {', '.join(f.name for f in files)}", *history],
    )
    return split_legs(ds)  # each dive or climb (yo) is a leg
