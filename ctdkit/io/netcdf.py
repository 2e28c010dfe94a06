"""netCDF: ctdkit CF files (lossless round trip), Argo profiles, glider/AUV trajectories."""

from __future__ import annotations

import json
import threading
import warnings
from collections.abc import Iterable, Mapping
from datetime import datetime
from pathlib import Path
from typing import Any, Literal

import numpy as np
import pandas as pd
import xarray as xr

from ctdkit._files import write_atomic
from ctdkit._validation import check_choice
from ctdkit.exceptions import (
    CtdkitError,
    FileFormatError,
    InsufficientDataWarning,
    LimitExceededError,
    MissingLatitudeWarning,
    UnsafeFileError,
)
from ctdkit.io._common import PathLike, open_bytes
from ctdkit.io._finish import check_dataset, is_time_series
from ctdkit.io.columns import columns_to_cast
from ctdkit.limits import check_limit, inflation_cap
from ctdkit.profile import (
    ASSUMED_LATITUDE,
    add_history,
    pressure_to_depth,
    split_legs,
    validate_profile,
)
from ctdkit.variables import ARGO_GOOD_FLAGS, CAST_DIM, SAMPLE_DIM, cf_attrs

__all__ = [
    "ARGO_GOOD_FLAGS",
    "ARGO_QC_ATTRS",
    "HDF5_BUILTIN_FILTERS",
    "check_hdf5_safe",
    "is_glider",
    "read_netcdf",
    "write_netcdf",
]

#: Marker written by :func:`write_netcdf` in the global attributes.
FORMAT_MARKER = "ctdkit-cf-1"
_ENCODED = "ctdkit_encoded_attrs"
#: Held while :func:`write_netcdf` writes: the netCDF-C/HDF5 libraries under netCDF4 are not
#: thread-safe, and two threads writing at once crash the process (a segfault, not an error).
WRITE_LOCK = threading.Lock()

ArgoAdjusted = Literal["prefer", "adjusted", "raw"]
ArgoQC = Literal["keep", "mask"]

#: CF flag attributes of the Argo QC variables (``temperature_qc`` …).
ARGO_QC_ATTRS = {
    "long_name": "Argo quality flag",
    "flag_values": np.arange(10, dtype=np.int8),
    "flag_meanings": "no_qc good probably_good bad_potentially_correctable bad changed "
    "not_used not_used estimated missing",
    "conventions": "Argo reference table 2",
}
_ARGO_PARAMS = {"PRES": "pressure", "TEMP": "temperature", "PSAL": "salinity"}


def _open(path: PathLike) -> xr.Dataset:
    import netCDF4

    raw, _ = open_bytes(path)
    if not raw:
        raise FileFormatError(f"{path}: empty file (0 bytes); expected netCDF")
    if raw[:4] == b"\x89HDF":
        check_hdf5_safe(raw, path)
    try:
        nc = netCDF4.Dataset("inmemory.nc", mode="r", memory=raw)
    except (OSError, RuntimeError, ValueError) as exc:
        raise FileFormatError(
            f"{path}: not a readable netCDF file, damaged or truncated (the netCDF library: "
            f"{getattr(exc, 'strerror', None) or exc}); expected a complete netCDF-3 or "
            "netCDF-4 file"
        ) from None
    try:
        _check_declared_size(nc, len(raw), path)
        store = xr.backends.NetCDF4DataStore(nc)
        return xr.open_dataset(store).load()
    except CtdkitError:
        raise
    except (ValueError, TypeError) as exc:  # CF decoding: time units, calendar, scale_factor
        raise FileFormatError(
            f"{path}: a variable cannot be decoded with its CF attributes (xarray: "
            f"{' '.join(str(exc).split())}); expected CF units, calendar and numeric "
            "scale_factor/add_offset/_FillValue"
        ) from None
    except (OSError, RuntimeError, IndexError) as exc:
        raise FileFormatError(
            f"{path}: damaged or truncated netCDF: its data cannot be read (the netCDF "
            f"library: {' '.join(str(exc).split())}); expected a complete netCDF file"
        ) from None
    finally:
        nc.close()


#: HDF5 filters netCDF-4 writes without plugins (deflate, shuffle, fletcher32, szip,
#: n-bit, scale-offset); any other id is a user-defined filter (a plugin library).
HDF5_BUILTIN_FILTERS = (1, 2, 3, 4, 5, 6)


def check_hdf5_safe(raw: bytes, path: PathLike) -> None:
    """Refuse an HDF5 (netCDF-4) file that would make the library read outside it.

    External storage (a dataset whose bytes live in another file, e.g.
    ``/etc/passwd``), external links, virtual datasets (mappings onto other
    files) and user-defined filters (plugin libraries loaded at read time) are
    each a :class:`~ctdkit.exceptions.UnsafeFileError`.  The check reads only
    the metadata, with h5py, before any data is read.

    Raises
    ------
    UnsafeFileError
        Naming the file, the object and what it points to.
    """
    import io

    import h5py

    try:
        f = h5py.File(io.BytesIO(raw), "r")
    except (OSError, RuntimeError, ValueError):
        return  # not readable as HDF5: the netCDF library gives the error
    problems: list[str] = []  # collected: h5py's visitors must not raise

    def link(name: str) -> None:
        lk = f.get(name, getlink=True)
        if isinstance(lk, h5py.ExternalLink):
            problems.append(f"{name!r} is an external link to {lk.filename}:{lk.path}")

    def obj(name: str, item: Any) -> None:
        if not isinstance(item, h5py.Dataset):
            return
        if item.external:
            files = sorted({str(e[0]) for e in item.external})
            problems.append(f"variable {name!r} has external storage in {files}")
        if item.is_virtual:
            files = sorted({str(m.file_name) for m in item.virtual_sources()})
            problems.append(f"variable {name!r} is a virtual dataset mapped onto {files}")
        dcpl = item.id.get_create_plist()
        for i in range(dcpl.get_nfilters()):
            code = dcpl.get_filter(i)[0]
            if code not in HDF5_BUILTIN_FILTERS:
                problems.append(f"variable {name!r} needs the user-defined HDF5 filter {code}")

    try:
        with f:
            f.visit_links(link)
            f.visititems(obj)
    except (OSError, RuntimeError, ValueError, KeyError):
        pass  # damaged metadata: the netCDF library gives the error
    if problems:
        raise UnsafeFileError(
            f"{path}: {problems[0]}; ctdkit reads only data stored inside the file (an "
            "untrusted netCDF-4 file could make the library read other files or load plugins)"
        )


def _check_declared_size(nc: Any, nbytes: int, path: PathLike) -> None:
    """Caps of :mod:`ctdkit.limits` on what a netCDF file declares, before reading data."""
    check_limit("max_columns", len(nc.variables), f"{path}: number of variables")
    for name, dim in nc.dimensions.items():
        check_limit("max_samples", len(dim), f"{path}: dimension {name!r} length")
    total = 0
    for var in nc.variables.values():
        total += int(np.prod(var.shape, dtype=np.float64)) * getattr(var.dtype, "itemsize", 8)
    cap = inflation_cap(nbytes)
    if total > cap:
        raise LimitExceededError(
            f"{path}: its variables declare {total} bytes from a {nbytes}-byte file, more than "
            f"the cap {cap} (min(max_input_bytes, max(max_inflation_ratio × file size, "
            "min_inflation_cap))): raise it with CTDKIT_MAX_INFLATION_RATIO or "
            "CTDKIT_MAX_INPUT_BYTES"
        )


def read_netcdf(
    path: PathLike,
    *,
    variables: Mapping[str, str] | None = None,
    latitude: float | None = None,
    adjusted: ArgoAdjusted = "prefer",
    qc: ArgoQC = "keep",
) -> xr.Dataset:
    """Read a netCDF cast file: ctdkit CF, Argo profile, or a generic trajectory.

    Parameters
    ----------
    path : str or path-like
        The file (plain or compressed).
    variables : mapping, optional
        Canonical name -> netCDF variable for trajectories whose names are not
        recognised (e.g. ``{"temperature": "sci_water_temp"}``).
    latitude : float, optional
        Latitude [°N] for pressure -> depth (overrides the file's).
    adjusted : {'prefer', 'adjusted', 'raw'}, default 'prefer'
        Argo only: ``'prefer'`` uses ``*_ADJUSTED`` in each profile where it is
        filled, else the raw values (the choice is recorded in ``history``).
    qc : {'keep', 'mask'}, default 'keep'
        Argo only: ``'mask'`` sets values whose QC flag is not in
        :data:`ARGO_GOOD_FLAGS` to NaN; ``'keep'`` keeps them with their flags.

    Returns
    -------
    xarray.Dataset
        * ctdkit CF file: exactly the Dataset that was written.
        * Argo: dims ``(cast, sample)``, one cast per ``N_PROF``, with
          ``pressure``, ``temperature``, ``salinity``, their ``*_qc`` flags,
          ``depth`` from each profile's latitude, and per-cast ``time``,
          ``latitude``, ``longitude``.
        * trajectory (glider, AUV): one raw cast along ``sample`` in time
          order; a glider's (:func:`is_glider`) yos are legs (``leg``,
          ``leg_direction`` of :func:`ctdkit.split_legs`, as :func:`ctdkit.io.read_slocum`).

    Warns
    -----
    InsufficientDataWarning
        An Argo profile has no temperature that passes QC.
    """
    check_choice(adjusted, "adjusted", ("prefer", "adjusted", "raw"))
    check_choice(qc, "qc", ("keep", "mask"))
    ds = _open(path)
    if ds.attrs.get("ctdkit_format") == FORMAT_MARKER:
        return _decode_ctdkit(ds, path)
    if "N_PROF" in ds.dims and ("TEMP" in ds.variables or "PRES" in ds.variables):
        return _read_argo(ds, path, latitude=latitude, adjusted=adjusted, qc=qc)
    return _read_trajectory(ds, path, variables=variables, latitude=latitude)


# --------------------------------------------------------------------------- ctdkit CF


def _encode_attr(value: Any) -> tuple[str | None, Any]:
    if value is None:
        return "none", ""
    if isinstance(value, (bool, np.bool_)):
        return "bool", np.int8(bool(value))
    if isinstance(value, (dict, list, tuple)):
        return "json", json.dumps(value)
    if isinstance(value, (datetime, pd.Timestamp, np.datetime64)):
        return "timestamp", pd.Timestamp(value).isoformat()
    if isinstance(value, (str, int, float, np.number, np.ndarray, bytes)):
        return None, value
    raise TypeError(
        f"attribute value {value!r} of type {type(value).__name__} cannot be stored in netCDF"
    )


def _decode_attr(kind: str, value: Any) -> Any:
    if kind == "none":
        return None
    if kind == "bool":
        return bool(int(value))
    if kind == "json":
        return json.loads(value)
    if kind == "timestamp":
        return pd.Timestamp(value)
    return value


def write_netcdf(
    ds: xr.Dataset,
    path: PathLike,
    *,
    overwrite: bool = False,
    inputs: Iterable[PathLike | None] = (),
) -> None:
    """Write a ctdkit Dataset as CF netCDF-4 that :func:`read_netcdf` reads back exactly.

    Every variable, coordinate, flag variable (``flag_values``,
    ``flag_meanings``, ``flag_masks``) and attribute is written, ``history``
    included.  Attribute values netCDF cannot hold are encoded and restored on
    reading: ``None``, ``bool``, ``dict``/``list``/``tuple`` (as JSON) and
    timestamps; their types are listed in the global attribute
    ``ctdkit_encoded_attrs``.

    Parameters
    ----------
    ds : xarray.Dataset
        A profile Dataset (checked with :func:`ctdkit.validate_profile`), or a
        moored time series (dimension ``time``, scalar ``depth``).
    path : str or path-like
        Output file, written to a temporary file in its folder and renamed into
        place (:func:`ctdkit._files.write_atomic`): a failure leaves the old
        file, or nothing.
    overwrite : bool, default False
        Replace an existing ``path``.
    inputs : iterable of path-like, optional
        The files ``ds`` was read from: ``path`` must not be one of them (same
        inode), whatever ``overwrite`` says.  The Dataset's ``source_file``
        attribute is always checked.

    Raises
    ------
    TypeError
        An attribute value of a type that cannot be stored (named in the message).
    OutputExistsError
        ``path`` exists and ``overwrite`` is false, or ``path`` is an input.
    WriteError
        The write failed (disk full, folder missing, no permission): one line.

    Examples
    --------
    >>> import ctdkit, tempfile, pathlib
    >>> ds = ctdkit.make_profile(depth=[0.0, 1.0], temperature=[10.0, 9.0], attrs={"ok": True})
    >>> out = pathlib.Path(tempfile.mkdtemp()) / "cast.nc"
    >>> write_netcdf(ds, out)
    >>> read_netcdf(out).identical(ds)
    True
    """
    check_dataset(ds)
    out = ds.copy(deep=False)
    encoded: dict[str, str] = {}

    def encode(scope: str, attrs: Mapping[str, Any]) -> dict[str, Any]:
        new = {}
        for k, v in attrs.items():
            try:
                kind, stored = _encode_attr(v)
            except TypeError as exc:
                raise TypeError(f"{scope or 'global'} attribute {k!r}: {exc}") from None
            if kind:
                encoded[f"{scope}:{k}"] = kind
            new[k] = stored
        return new

    for name in list(out.variables):
        out[name].attrs = encode(str(name), out[name].attrs)
    out.attrs = encode("", out.attrs)
    cf_encode(out, encoded)
    out.attrs["ctdkit_format"] = FORMAT_MARKER
    if encoded:
        out.attrs[_ENCODED] = json.dumps(encoded)
    sources = [ds.attrs.get("source_file")] if isinstance(ds.attrs.get("source_file"), str) else []
    write_atomic(
        path,
        lambda tmp: _to_netcdf(out, tmp),
        inputs=[*inputs, *sources],
        overwrite=overwrite,
    )


def _to_netcdf(ds: xr.Dataset, path: Path) -> None:
    """``ds.to_netcdf(path)`` with the netCDF4 engine, one thread at a time (:data:`WRITE_LOCK`)."""
    with WRITE_LOCK:
        ds.to_netcdf(path, engine="netcdf4")


#: Sea-Bird / instrument unit text -> UDUNITS (the original is kept for the round trip).
CF_UNITS = {
    "deg c": "degree_Celsius",
    "degc": "degree_Celsius",
    "celsius": "degree_Celsius",
    "psu": "1",
    "pss-78": "1",
    "% saturation": "percent",
    "%": "percent",
    "db": "dbar",
    "decibar": "dbar",
    "decibars": "dbar",
    "seconds": "s",
    "meter": "m",
    "meters": "m",
    "ntu": "1",
    "fnu": "1",
}
#: Global attributes CF and ACDD ask for, filled when the Dataset has none.
_CF_GLOBALS = ("Conventions", "title", "source", "references")
_CF_ADDED = "ctdkit_cf_added"


def cf_units(text: str) -> str | None:
    """A UDUNITS spelling of ``text`` ('ITS-90, deg C' -> 'degree_Celsius'), or None.

    The part after the last comma is the unit in Sea-Bird long names
    ('Chen-Millero, m/s'); it is checked with ``cf_units`` when installed.

    Examples
    --------
    >>> cf_units("ITS-90, deg C"), cf_units("sigma-t, kg/m^3"), cf_units("PSU")
    ('degree_Celsius', 'kg/m^3', '1')
    """
    unit = str(text).rsplit(",", 1)[-1].strip()
    unit = CF_UNITS.get(unit.lower(), unit)
    try:
        import cf_units as _cfu
    except ImportError:  # pragma: no cover - cf_units comes with compliance-checker
        return unit if unit else None
    try:
        _cfu.Unit(unit)
    except ValueError:
        return None
    return unit


def _stash(attrs: dict[str, Any], key: str, name: str, encoded: dict[str, str]) -> None:
    """Move ``attrs[key]`` to ``ctdkit_<key>``; reading moves it back."""
    attrs[f"ctdkit_{key}"] = attrs.pop(key)
    encoded[f"{name}:ctdkit_{key}"] = f"rename:{key}"


def _add(attrs: dict[str, Any], key: str, value: Any, name: str, encoded: dict[str, str]) -> None:
    """Set a CF attribute the Dataset lacks; reading drops it again."""
    attrs[key] = value
    encoded[f"{name}:{key}"] = "cf_added"


def _flags_consistent(dtype: np.dtype, attrs: Mapping[str, Any]) -> bool:
    """CF 3.5: flag_values of the variable's type, one per flag_meanings word."""
    values = np.atleast_1d(attrs["flag_values"])
    meanings = str(attrs.get("flag_meanings", "")).split()
    return values.dtype == dtype and (not meanings or len(meanings) == values.size)


def cf_encode(out: xr.Dataset, encoded: dict[str, str]) -> None:
    """Make ``out`` pass CF-1.8 checks without losing what :func:`read_netcdf` restores.

    By rule, for every variable: ``_FillValue``/``missing_value`` attributes
    (metadata of decoded values, of any type) are stored as ``ctdkit_<name>``,
    so that reading neither masks by them nor drops them; a unit text UDUNITS
    cannot read is stored as ``ctdkit_units`` (with a UDUNITS spelling in
    ``units`` when there is one);
    ``status_flag`` variables carry no units; flag attributes that contradict
    their variable (another dtype, another count of meanings) and
    ``ancillary_variables`` naming absent variables are stashed; a variable
    without ``long_name``/``standard_name`` gets a ``long_name`` (its source
    name); latitude/longitude get their standard names; int64 is written as
    int32 (CF-1.8 has no 64-bit integers) when the values fit, else float64,
    and restored on reading; times are float64 nanoseconds (exact for spans up
    to 104 days; seconds beyond) since their first whole second, without a fill
    value when they are a coordinate (a time series' ``time``).  Missing
    global ``title``/``source``/``references``/``Conventions`` are filled.
    Everything added is listed in ``ctdkit_encoded_attrs`` /
    ``ctdkit_cf_added`` so that :func:`read_netcdf`
    returns the Dataset that was written.
    """
    for name in list(out.variables):
        var = out[name]
        attrs = dict(var.attrs)
        for key in ("_FillValue", "missing_value"):
            if key in attrs:  # metadata here (values are decoded): xarray would mask by it
                _stash(attrs, key, str(name), encoded)
        unit = attrs.get("units")
        is_flag = "status_flag" in str(attrs.get("standard_name", ""))
        if isinstance(unit, str) and unit:
            valid = None if is_flag else cf_units(unit)
            if valid != unit:
                _stash(attrs, "units", str(name), encoded)
                if valid is not None:
                    _add(attrs, "units", valid, str(name), encoded)
        if "flag_values" in attrs and not _flags_consistent(var.dtype, attrs):
            values = np.atleast_1d(attrs["flag_values"])
            for key in ("flag_values", "flag_meanings", "flag_masks"):
                if key in attrs:
                    _stash(attrs, key, str(name), encoded)
            meanings = str(attrs.get("ctdkit_flag_meanings", "")).split()
            if len(meanings) == values.size and var.dtype.kind in "iuf":  # only the dtype differs
                _add(attrs, "flag_values", values.astype(var.dtype), str(name), encoded)
                _add(attrs, "flag_meanings", " ".join(meanings), str(name), encoded)
        ancillary = attrs.get("ancillary_variables")
        if isinstance(ancillary, str) and any(a not in out.variables for a in ancillary.split()):
            _stash(attrs, "ancillary_variables", str(name), encoded)
        if attrs.get("standard_name") == "time" and " since " not in str(attrs.get("units", "")):
            if not np.issubdtype(var.dtype, np.datetime64):  # elapsed seconds called 'time'
                _stash(attrs, "standard_name", str(name), encoded)
        if not attrs.get("long_name") and not attrs.get("standard_name"):
            label = attrs.get("source_name") or attrs.get("sbe_long_name") or str(name)
            _add(attrs, "long_name", str(label), str(name), encoded)
        if name in ("latitude", "longitude") and not attrs.get("standard_name"):
            _add(attrs, "standard_name", str(name), str(name), encoded)
        if var.dtype == np.int64:
            values = var.values
            fits = values.size == 0 or (
                np.iinfo(np.int32).min < values.min() and values.max() <= np.iinfo(np.int32).max
            )
            var.encoding["dtype"] = "int32" if fits else "float64"
            _add(attrs, "ctdkit_dtype", "int64", str(name), encoded)
        if np.issubdtype(var.dtype, np.datetime64):
            good = var.values[~np.isnat(var.values)].astype("datetime64[ns]")
            epoch = good.min().astype("datetime64[s]") if good.size else np.datetime64(0, "s")
            span = int((good.max() - epoch).astype(np.int64)) if good.size else 0
            # integer ns offsets below 2**53 (104 days) are exact in float64
            step = "nanoseconds" if span < 2**53 else "seconds"
            var.encoding.update(units=f"{step} since {epoch}", dtype="float64", calendar="standard")
            if name in var.dims and good.size == var.size:  # CF: no fill on a coordinate
                var.encoding["_FillValue"] = None
        var.attrs = attrs
    defaults = {
        "title": f"{out.attrs.get('instrument', 'CTD')} cast"
        + (
            f" from {Path(str(out.attrs['source_file'])).name}"
            if "source_file" in out.attrs
            else ""
        ),
        "source": str(out.attrs.get("instrument", "CTD measurements")),
        "references": "ctdkit data model: https://ctdkit.readthedocs.io",
        "Conventions": "CF-1.8",
    }
    added = [k for k in _CF_GLOBALS if not out.attrs.get(k)]
    for k in added:
        out.attrs[k] = defaults[k]
    if added:
        out.attrs[_CF_ADDED] = json.dumps(added)


def _plain(attrs: Mapping[str, Any]) -> dict[str, Any]:
    """Scalar attributes come back from netCDF as numpy scalars: return Python ones."""
    return {k: v.item() if isinstance(v, np.generic) else v for k, v in attrs.items()}


def _decode_ctdkit(ds: xr.Dataset, path: PathLike) -> xr.Dataset:
    try:
        encoded = json.loads(ds.attrs.get(_ENCODED, "{}"))
        if not isinstance(encoded, dict):
            raise TypeError(f"a JSON {type(encoded).__name__}, not an object")
        added = json.loads(ds.attrs.get(_CF_ADDED, "[]"))
        if not isinstance(added, list):
            raise TypeError(f"{_CF_ADDED}: a JSON {type(added).__name__}, not a list")
        internal = ("ctdkit_format", _ENCODED, _CF_ADDED, *map(str, added))
        attrs = {k: v for k, v in _plain(ds.attrs).items() if k not in internal}
        for name in ds.variables:
            ds[name].attrs = _plain(ds[name].attrs)
        # first drop what cf_encode added (restoring int64), then undo its renames
        for key in sorted(encoded, key=lambda k: encoded[k] != "cf_added"):
            kind = str(encoded[key])
            scope, _, name = str(key).partition(":")
            target = attrs if scope == "" else ds[scope].attrs
            if kind == "cf_added":
                if name == "ctdkit_dtype" and name in target:
                    ds[scope] = ds[scope].astype(str(target[name]))
                    target = ds[scope].attrs
                target.pop(name, None)
            elif kind.startswith("rename:") and name in target:  # stashed by cf_encode
                target[kind.partition(":")[2]] = target.pop(name)
            elif name in target:
                target[name] = _decode_attr(kind, target[name])
    except (ValueError, TypeError, KeyError, AttributeError) as exc:
        raise FileFormatError(
            f"{path}: damaged global attribute {_ENCODED!r} ({' '.join(str(exc).split())}); "
            "expected the JSON object ctdkit.write_netcdf writes (scope:name -> kind)"
        ) from None
    ds.attrs = attrs
    for name in ds.variables:
        ds[name].encoding = {}
    return ds


# --------------------------------------------------------------------------- Argo


def _qc_codes(values: np.ndarray) -> np.ndarray:
    """Argo QC characters (bytes or str) -> int8 flags; blank or missing -> 9.

    Examples
    --------
    >>> _qc_codes(np.array([b"1", b"4", b" ", b""], dtype=object)).tolist()
    [1, 4, 9, 9]
    """
    arr = np.asarray(values)
    codes = arr.astype("S1").view(np.uint8).astype(np.int16) - ord("0")
    codes = codes.reshape(arr.shape)
    return np.where((codes >= 0) & (codes <= 9), codes, 9).astype(np.int8)


def _text(value: Any) -> str:
    if isinstance(value, bytes):
        return value.decode(errors="replace").strip()
    return str(value).strip()


def _read_argo(
    ds: xr.Dataset,
    path: PathLike,
    *,
    latitude: float | None,
    adjusted: ArgoAdjusted,
    qc: ArgoQC,
) -> xr.Dataset:
    nprof = ds.sizes["N_PROF"]
    if nprof == 0:
        raise FileFormatError(f"{path}: Argo file with no profile (N_PROF = 0); expected >= 1")
    lats = (
        np.asarray(ds["LATITUDE"].values, dtype=float)
        if "LATITUDE" in ds
        else np.full(nprof, np.nan)
    )
    lons = (
        np.asarray(ds["LONGITUDE"].values, dtype=float)
        if "LONGITUDE" in ds
        else np.full(nprof, np.nan)
    )
    history = [f"read_netcdf: Argo file, {nprof} profiles, adjusted={adjusted!r}, qc={qc!r}"]
    data: dict[str, Any] = {}
    for param, name in _ARGO_PARAMS.items():
        if param not in ds:
            continue
        raw = np.asarray(ds[param].values, dtype=np.float64)
        raw_qc = (
            _qc_codes(ds[f"{param}_QC"].values)
            if f"{param}_QC" in ds
            else np.zeros(raw.shape, np.int8)
        )
        values, flags = raw.copy(), raw_qc.copy()
        adj_name = f"{param}_ADJUSTED"
        source = np.array(["raw"] * nprof, dtype=object)
        if adjusted != "raw" and adj_name in ds:
            adj = np.asarray(ds[adj_name].values, dtype=np.float64)
            adj_qc = _qc_codes(ds[f"{adj_name}_QC"].values) if f"{adj_name}_QC" in ds else raw_qc
            for i in range(nprof):
                if adjusted == "adjusted" or np.isfinite(adj[i]).any():
                    values[i], flags[i] = adj[i], adj_qc[i]
                    source[i] = "adjusted"
        history.append(f"{name}: {param} {'/'.join(f'{s}' for s in source)} per profile")
        if qc == "mask":
            values = np.where(np.isin(flags, ARGO_GOOD_FLAGS), values, np.nan)
        data[name] = values
        data[f"{name}_qc"] = flags
        data[f"{name}_source"] = source
    if "temperature" not in data or "pressure" not in data:
        raise FileFormatError(
            f"{path}: Argo file without TEMP or PRES; found {sorted(ds.variables)}"
        )
    if latitude is not None:
        lats = np.full(nprof, float(latitude))
        history.append(f"latitude {latitude} given by the caller for every profile")
    depth = np.full(data["pressure"].shape, np.nan)
    for i in range(nprof):
        lat = lats[i]
        if not np.isfinite(lat):
            warnings.warn(
                f"{path}: profile {i} has no latitude; depth computed from pressure assuming "
                f"latitude {ASSUMED_LATITUDE}°N (pass latitude= to set it)",
                MissingLatitudeWarning,
                stacklevel=3,
            )
            lat = ASSUMED_LATITUDE
        depth[i] = pressure_to_depth(data["pressure"][i], lat)
    history.append("depth from pressure with gsw.z_from_p at each profile's latitude")
    dims = (CAST_DIM, SAMPLE_DIM)
    out = xr.Dataset()
    for name in ("temperature", "depth", "pressure", "salinity"):
        if name in data or name == "depth":
            out[name] = (dims, depth if name == "depth" else data[name], cf_attrs(name))
    for name in ("temperature", "pressure", "salinity"):
        if name in data:
            out[f"{name}_qc"] = (dims, data[f"{name}_qc"], {**ARGO_QC_ATTRS})
            out[f"{name}_source"] = (
                (CAST_DIM,),
                data[f"{name}_source"],
                {"long_name": f"{name}: 'adjusted' (*_ADJUSTED) or 'raw' values"},
            )
    if "JULD" in ds:
        out["time"] = (
            (CAST_DIM,),
            np.asarray(ds["JULD"].values, dtype="datetime64[ns]"),
            cf_attrs("time"),
        )
        out["start_time"] = (
            (CAST_DIM,),
            np.array(
                [
                    pd.Timestamp(t).strftime("%Y-%m-%dT%H:%M:%SZ") if not pd.isna(t) else ""
                    for t in out["time"].values
                ],
                dtype=object,
            ),
            {"long_name": "start_time of each cast"},
        )
    out["latitude"] = (
        (CAST_DIM,),
        lats,
        {"long_name": "latitude of each cast", "units": "degrees_north"},
    )
    out["longitude"] = (
        (CAST_DIM,),
        lons,
        {"long_name": "longitude of each cast", "units": "degrees_east"},
    )
    for var, key in (
        ("PLATFORM_NUMBER", "platform_number"),
        ("CYCLE_NUMBER", "cycle_number"),
        ("DATA_MODE", "data_mode"),
        ("DIRECTION", "direction"),
        ("PROFILE_TEMP_QC", "profile_temperature_qc"),
    ):
        if var in ds:
            vals = ds[var].values
            arr = (
                np.array([_text(v) for v in vals], dtype=object)
                if vals.dtype.kind in "OSU"
                else vals
            )
            out[key] = ((CAST_DIM,), arr, {"long_name": f"Argo {var}"})
    out.attrs = {
        "Conventions": "CF-1.8",
        "instrument": "Argo float",
        "source_file": str(path),
        "source_format": "Argo profile netCDF",
        **{f"argo_{k}": v for k, v in ds.attrs.items() if isinstance(v, (str, int, float))},
    }
    if nprof == 1:
        out.attrs.update(latitude=float(lats[0]), longitude=float(lons[0]))
        if "start_time" in out:
            out.attrs["start_time"] = str(out["start_time"].values[0])
    good = np.isin(data["temperature_qc"], ARGO_GOOD_FLAGS) & np.isfinite(data["temperature"])
    for i in range(nprof):
        if not good[i].any():
            counts = dict(
                zip(*np.unique(data["temperature_qc"][i], return_counts=True), strict=True)
            )
            found = {int(k): int(v) for k, v in counts.items()}
            warnings.warn(
                f"{path}: profile {i}: no temperature passes Argo QC "
                f"(flags {list(ARGO_GOOD_FLAGS)}); "
                f"TEMP QC flags found {found}; values kept, flagged in temperature_qc",
                InsufficientDataWarning,
                stacklevel=3,
            )
            history.append(f"profile {i}: no temperature passes QC (flags found {found})")
    for line in history:
        out = add_history(out, line)
    return validate_profile(out)


# --------------------------------------------------------------------------- trajectories


def _mask_valid_range(values: np.ndarray, attrs: Mapping[str, Any]) -> int:
    """Set float values outside CF ``valid_min``/``valid_max``/``valid_range`` to NaN, in place.

    xarray does not apply the valid range; CF (and netCDF4-python) treat values
    outside it as missing, e.g. a glider's on-deck depths below ``valid_min = 0``.
    """
    if values.dtype.kind != "f":
        return 0
    lo, hi = attrs.get("valid_min"), attrs.get("valid_max")
    try:
        if "valid_range" in attrs:
            lo, hi = np.ravel(attrs["valid_range"])[:2]
        lo, hi = (None if v is None else float(v) for v in (lo, hi))
    except (ValueError, TypeError):
        raise ValueError(
            "valid_min/valid_max/valid_range must be numbers (valid_range two of them); "
            "found "
            + "/".join(str(attrs.get(k)) for k in ("valid_min", "valid_max", "valid_range"))
        ) from None
    bad = np.zeros(values.shape, dtype=bool)
    with np.errstate(invalid="ignore"):
        if lo is not None:
            bad |= values < lo
        if hi is not None:
            bad |= values > hi
    values[bad] = np.nan
    return int(bad.sum())


def _read_trajectory(
    ds: xr.Dataset,
    path: PathLike,
    *,
    variables: Mapping[str, str] | None,
    latitude: float | None,
) -> xr.Dataset:
    from ctdkit.io.columns import map_columns

    one_d = {str(k): v for k, v in ds.variables.items() if v.ndim == 1}
    std = {k: str(v.attrs.get("standard_name", "")) for k, v in one_d.items()}
    mapping = map_columns(list(one_d), variables, path, standard_names=std)
    if "temperature" not in mapping:
        raise FileFormatError(
            f"{path}: no temperature variable; 1-D variables found: {sorted(one_d)} "
            "(map one with variables={'temperature': NAME} or --var temperature=NAME)"
        )
    dim = one_d[mapping["temperature"]].dims[0]
    table = {k: np.array(v.values) for k, v in one_d.items() if v.dims == (dim,)}
    var_attrs = {k: dict(v.attrs) for k, v in one_d.items() if k in table}
    masked = []
    for k, values in table.items():
        try:
            n = _mask_valid_range(values, var_attrs[k])
        except ValueError as exc:
            raise FileFormatError(f"{path}: variable {k!r}: {exc}") from None
        if n:
            masked.append(f"{k}: {n}")

    attrs = {
        k: v
        for k, v in _plain(ds.attrs).items()
        if isinstance(v, (str, int, float)) and k != "start_time"
    }
    for key, limit in (("latitude", 90.0), ("longitude", 360.0)):
        if key in attrs:  # a global position (float32, text …): a number, else kept apart
            value = attrs.pop(key)
            try:
                number = float(value)
            except (TypeError, ValueError):
                number = float("nan")
            if abs(number) <= limit:
                attrs[key] = number
            else:
                attrs[f"header_{key}"] = value
    if latitude is None and "latitude" not in mapping:
        latitude = attrs.get("latitude")  # for pressure -> depth, as the caller's would be
    attrs["source_format"] = "trajectory netCDF"
    out = columns_to_cast(
        table,
        path=path,
        variables={k: v for k, v in mapping.items() if k in (variables or {})},
        latitude=latitude,
        attrs=attrs,
        var_attrs=var_attrs,
        standard_names={k: v for k, v in std.items() if k in table},
        instrument=str(ds.attrs.get("platform_type", ds.attrs.get("glider_model", ""))) or None,
        reader="read_netcdf",
    )
    if masked:
        out = add_history(
            out, "values outside valid_min/valid_max set to NaN (CF): " + ", ".join(masked)
        )
    if is_glider(ds.attrs) and not is_time_series(out):
        out = split_legs(out)  # each dive or climb (yo) is a leg, as read_slocum labels them
    return out


#: Global attributes that name the platform of a trajectory file (IOOS glider DAC, OG1,
#: Seaglider basestation, OOI).
_PLATFORM_ATTRS = ("platform", "platform_type", "OOI_platform_type", "glider_model")


def is_glider(attrs: Mapping[str, Any]) -> bool:
    """True when a trajectory file's global attributes say it is from a glider.

    A glider file has an attribute whose name starts with ``glider``
    (``glider_name``, ``glider`` …; IOOS DAC, Seaglider) or a platform
    attribute whose text contains ``glider`` (``platform_type = 'Slocum
    Glider'``, OG1 ``platform = 'glider'``).

    Examples
    --------
    >>> is_glider({"platform_type": "Slocum Glider"}), is_glider({"platform": "AUV"})
    (True, False)
    """
    if any(str(k).lower().startswith("glider") for k in attrs):
        return True
    return any("glider" in str(attrs.get(k, "")).lower() for k in _PLATFORM_ATTRS)
