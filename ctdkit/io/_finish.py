"""Turn parsed columns into a ctdkit raw cast or time series (one code path for every loader)."""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import xarray as xr

from ctdkit.exceptions import FileFormatError, ProfileSchemaError
from ctdkit.io._common import PathLike
from ctdkit.profile import add_history, make_profile, validate_profile
from ctdkit.variables import SAMPLE_DIM, TIME_DIM, cf_attrs

__all__ = [
    "DEPTH_QC_ATTRS",
    "TIME_DIM",
    "check_dataset",
    "finish_cast",
    "finish_series",
    "is_time_series",
    "nominal_depth",
    "set_nominal_depth",
]

#: Attributes of the ``depth_qc`` flag variable (Argo flag scale).
DEPTH_QC_ATTRS = {
    "long_name": "Depth quality flag",
    "flag_values": np.array([1, 9], dtype=np.int8),
    "flag_meanings": "good missing_value",
    "comment": "9: depth is NaN (e.g. glider on deck); the sample is kept but is not valid",
}


def finish_cast(
    core: Mapping[str, np.ndarray],
    *,
    extra: Mapping[str, np.ndarray] | None = None,
    var_attrs: Mapping[str, Mapping[str, Any]] | None = None,
    time: np.ndarray | None = None,
    latitude: float | None = None,
    longitude: float | None = None,
    start_time: Any = None,
    instrument: str | None = None,
    source_file: PathLike | None = None,
    attrs: Mapping[str, Any] | None = None,
    history: Sequence[str] = (),
) -> xr.Dataset:
    """Build the cast with :func:`ctdkit.make_profile`, add attributes, history and checks.

    Samples with finite temperature but NaN depth (on deck, before a fix) are
    kept; they get ``depth_qc = 9``, which :func:`ctdkit.validate_profile` honours.
    """
    ds = _build(
        core,
        time=time,
        extra=extra,
        var_attrs=var_attrs,
        latitude=latitude,
        longitude=longitude,
        start_time=start_time,
        instrument=instrument,
        source_file=source_file,
        attrs=attrs,
    )
    depth = ds["depth"].values
    missing = ~np.isfinite(depth)
    if missing.any():
        qc = np.where(missing, 9, 1).astype(np.int8)
        ds["depth_qc"] = ((SAMPLE_DIM,), qc, dict(DEPTH_QC_ATTRS))
        history = [*history, f"{int(missing.sum())} samples without depth kept, depth_qc = 9"]
    if history:
        ds = add_history(ds, *history)
    return validate_profile(ds)


def _build(
    core: Mapping[str, np.ndarray],
    *,
    time: np.ndarray | None,
    extra: Mapping[str, np.ndarray] | None,
    var_attrs: Mapping[str, Mapping[str, Any]] | None,
    source_file: PathLike | None,
    attrs: Mapping[str, Any] | None,
    **meta: Any,
) -> xr.Dataset:
    """:func:`ctdkit.make_profile` (unvalidated), then the loader's variable attributes.

    Times already ``datetime64[ns]`` (every loader's) go in as a variable
    with the data model's attributes: :func:`pandas.to_datetime` would only
    copy them (0.5 ms, a third of the fixed cost of a small file).
    """
    extra = dict(extra or {})
    if isinstance(time, np.ndarray) and time.dtype == np.dtype("datetime64[ns]"):
        extra = {"time": time, **extra}  # the place make_profile gives it
        var_attrs = {
            **(var_attrs or {}),
            "time": {**cf_attrs("time"), **(var_attrs or {}).get("time", {})},
        }
        time = None
    ds = make_profile(
        **dict(core),
        time=time,
        source_file=str(source_file) if source_file is not None else None,
        extra=extra,
        attrs={k: v for k, v in (attrs or {}).items() if v is not None},
        validate=False,
        **meta,
    )
    variables = ds.variables  # Variables, not ds[name]: a DataArray per name is O(n_vars)
    for name, a in (var_attrs or {}).items():
        if name in variables:
            variables[name].attrs = {**variables[name].attrs, **a}
    return ds


#: Header keys (sanitized, lower case) that give the depth of a moored instrument [m].
#: Water depth (``bottom_depth``, ``sounding_depth``, ``water_depth``) is not one.
_NOMINAL_DEPTH_KEY = re.compile(r"(instrument_|nominal_|deployment_|sensor_|mooring_)?depth(_m)?")
_METRES = re.compile(r"\s*([-+]?\d+(?:\.\d*)?)\s*(?:m|meters?|metres?)?\s*", re.IGNORECASE)


def nominal_depth(attrs: Mapping[str, Any]) -> tuple[float, str] | None:
    """Instrument depth [m] from header key/values, with the key it came from; None if none.

    Keys are the sanitized, lower-case header keys of the loaders
    (``'** Depth (m): 59'`` -> ``depth_m``; ``instrument_depth``,
    ``nominal_depth``, ``deployment_depth``…); the value must be a number,
    optionally followed by ``m``.  Water depth (bottom, sounding) is never
    taken.

    Examples
    --------
    >>> nominal_depth({"bottom_depth": "5116", "instrument_depth": "47 m"})
    (47.0, 'instrument_depth')
    >>> nominal_depth({"sounding_depth_m": "0062"}) is None
    True
    """
    for key, value in attrs.items():
        if _NOMINAL_DEPTH_KEY.fullmatch(str(key)):
            m = _METRES.fullmatch(str(value))
            if m:
                return float(m.group(1)), str(key)
    return None


def _depth_attrs(source: str | None) -> dict[str, Any]:
    attrs: dict[str, Any] = {
        "standard_name": "depth",
        "long_name": "Nominal depth of the instrument",
        "units": "m",
        "positive": "down",
    }
    if source is None:
        attrs["comment"] = (
            "unknown: the file does not give the instrument depth "
            "(set it with ctdkit.read(..., depth=M) or --depth M)"
        )
    else:
        attrs["comment"] = source
    return attrs


def set_nominal_depth(ds: xr.Dataset, depth: float, source: str) -> xr.Dataset:
    """Set the nominal depth [m] of time series ``ds`` (in place; returned), with its source.

    Raises
    ------
    ValueError
        ``ds`` is a profile (its depth is measured), or ``depth`` is not a finite number.
    """
    if not is_time_series(ds):
        raise ValueError(
            f"{ds.attrs.get('source_file', 'dataset')}: depth={depth!r}: this is a profile "
            "with its own depth; depth= sets the nominal depth of a moored time series "
            f"(dimension '{TIME_DIM}')"
        )
    try:
        value = float(depth)
    except (TypeError, ValueError):
        raise TypeError(f"depth must be a number [m, positive down]; found {depth!r}") from None
    if not np.isfinite(value):
        raise ValueError(f"depth must be a finite number [m, positive down]; found {depth!r}")
    ds.coords["depth"] = ((), value, _depth_attrs(source))
    return ds


def is_time_series(ds: xr.Dataset) -> bool:
    """True when ``ds`` is a moored time series: ``temperature`` along ``time`` only."""
    return "temperature" in ds.variables and ds["temperature"].dims == (TIME_DIM,)


def check_dataset(ds: xr.Dataset) -> xr.Dataset:
    """:func:`ctdkit.validate_profile` for a profile; the time-series checks for a series.

    A time series has ``temperature`` and a ``datetime64`` coordinate along
    ``time`` and a scalar ``depth`` coordinate.

    Raises
    ------
    ProfileSchemaError
        A time series without its time coordinate or with a non-scalar depth.
    """
    if not is_time_series(ds):
        return validate_profile(ds)
    time = ds.variables.get(TIME_DIM)
    if time is None or not np.issubdtype(time.dtype, np.datetime64):
        raise ProfileSchemaError(
            f"time series needs a datetime64 coordinate '{TIME_DIM}'; found "
            f"{None if time is None else time.dtype}"
        )
    depth = ds.variables.get("depth")
    if depth is None or depth.ndim != 0:
        raise ProfileSchemaError(
            "time series needs a scalar 'depth' coordinate (the nominal depth [m], NaN when "
            f"unknown); found {None if depth is None else depth.dims}"
        )
    return ds


def finish_series(
    core: Mapping[str, np.ndarray],
    *,
    time: np.ndarray | None,
    path: PathLike,
    found: Sequence[str],
    extra: Mapping[str, np.ndarray] | None = None,
    var_attrs: Mapping[str, Mapping[str, Any]] | None = None,
    header: Mapping[str, Any] | None = None,
    latitude: float | None = None,
    longitude: float | None = None,
    start_time: Any = None,
    instrument: str | None = None,
    attrs: Mapping[str, Any] | None = None,
    history: Sequence[str] = (),
) -> xr.Dataset:
    """Build a moored time series: temperature against ``time`` at one nominal depth.

    The class of files with a temperature but no depth or pressure channel
    (SBE 56, RBRsolo T loggers, temperature-only CSV logs).  ``time`` is the
    dimension and a coordinate; ``depth`` is a scalar coordinate [m], from
    the header (:func:`nominal_depth` of ``header``) when it gives one, else
    NaN with a comment saying it is unknown.

    ``found`` are the file's channel names, for the error message.

    Raises
    ------
    FileFormatError
        No time for the samples (a record without depth needs its times),
        naming the file and its channels.
    """
    if time is None or np.isnat(time).all():
        raise FileFormatError(
            f"{path}: no depth or pressure channel, and no sample times for a time series; "
            f"channels found: {list(found)} (map one with variables={{'depth': COLUMN}} or "
            "--var depth=COLUMN)"
        )
    found = nominal_depth(header or {})
    value = np.nan if found is None else found[0]
    source = None if found is None else f"from the header ({found[1]!r})"
    n = len(time)
    ds = _build(
        core,
        depth=np.zeros(n),
        time=time,
        extra=extra,
        var_attrs=var_attrs,
        latitude=latitude,
        longitude=longitude,
        start_time=start_time,
        instrument=instrument,
        source_file=path,
        attrs=attrs,
    )
    ds = ds.drop_vars("depth").swap_dims({SAMPLE_DIM: TIME_DIM}).set_coords(TIME_DIM)
    ds.coords["depth"] = ((), value, _depth_attrs(source))
    note = f"time series: no depth or pressure channel, {n} samples along '{TIME_DIM}'; " + (
        f"nominal depth {value:g} m {source}" if found else "nominal depth unknown (NaN)"
    )
    ds = add_history(ds, *history, note)
    return check_dataset(ds)
