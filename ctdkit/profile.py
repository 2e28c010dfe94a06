"""The ctdkit profile data model: one cast is an :class:`xarray.Dataset`.

A **raw cast** has one dimension ``sample`` (time order) and the data
variables ``temperature`` [°C] and ``depth`` [m, positive down], plus where
present ``pressure`` [dbar], ``conductivity`` [S/m], ``salinity`` [PSS-78],
``time`` and secondary sensors (``temperature_2`` …).  A **binned cast** has
the dimension ``depth`` (bin centres, a coordinate) instead.  Several casts
stack along a leading ``cast`` dimension, so the vertical axis is always last.
Cast metadata live in ``Dataset.attrs``: ``latitude``, ``longitude``,
``start_time`` (ISO 8601, UTC), ``instrument``, ``source_file`` and the
processing ``history`` (one line per step).
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping, Sequence
from datetime import datetime, timezone
from typing import Any

import numpy as np
import pandas as pd
import xarray as xr

from ctdkit._typing import ArrayLike, FloatArray, LegDirection
from ctdkit._validation import as_float_array, check_choice, check_positive
from ctdkit.binning import bin_edges, bin_index, bin_mean
from ctdkit.exceptions import (
    ImplausibleValueWarning,
    MissingLatitudeWarning,
    ProfileSchemaError,
)
from ctdkit.legs import find_legs
from ctdkit.variables import CAST_DIM, DEPTH_DIM, SAMPLE_DIM, TIME_DIM, VARIABLES, cf_attrs

__all__ = [
    "ASSUMED_LATITUDE",
    "add_history",
    "bin_average",
    "depth_to_pressure",
    "make_profile",
    "pressure_to_depth",
    "profile_arrays",
    "select_leg",
    "split_legs",
    "stack_casts",
    "validate_profile",
    "vertical_dim",
]

#: Latitude [°N] assumed for pressure → depth when a cast has none (with a warning).
ASSUMED_LATITUDE = 45.0
#: Plausible in-situ temperature range for sea and lake water [°C].
TEMPERATURE_RANGE = (-3.0, 40.0)
#: Tolerance for depths above the surface before they are called implausible [m].
NEGATIVE_DEPTH_TOLERANCE = 5.0


def _check_latitude(latitude: Any) -> float:
    try:
        lat = float(latitude)
    except (TypeError, ValueError):
        raise TypeError(f"latitude must be a number in degrees north; found {latitude!r}") from None
    if not -90.0 <= lat <= 90.0:
        raise ValueError(f"latitude must be within [-90, 90] degrees north; found {latitude!r}")
    return lat


def pressure_to_depth(pressure: ArrayLike, latitude: float) -> FloatArray:
    """Depth from sea pressure with TEOS-10 (``gsw.z_from_p``).

    Parameters
    ----------
    pressure : array_like
        Sea pressure [dbar].
    latitude : float
        Latitude of the cast [°N]; required (gravity varies by 0.5 % pole to
        equator, i.e. ~5 m at 1000 dbar).

    Returns
    -------
    numpy.ndarray
        Depth [m, positive down].

    Notes
    -----
    ``depth = -gsw.z_from_p(p, latitude)`` (IOC et al. 2010, TEOS-10 manual).

    Examples
    --------
    >>> float(pressure_to_depth(1000.0, 30.0).round(3))
    990.808
    """
    import gsw

    p = as_float_array(pressure, "pressure")
    lat = _check_latitude(latitude)
    with np.errstate(invalid="ignore"):  # ±inf pressure gives NaN depth
        return -np.asarray(gsw.z_from_p(p, lat), dtype=np.float64)


def depth_to_pressure(depth: ArrayLike, latitude: float) -> FloatArray:
    """Sea pressure from depth with TEOS-10 (``gsw.p_from_z``).

    Parameters
    ----------
    depth : array_like
        Depth [m, positive down].
    latitude : float
        Latitude of the cast [°N].

    Returns
    -------
    numpy.ndarray
        Sea pressure [dbar].

    Examples
    --------
    >>> float(depth_to_pressure(990.808, 30.0).round(2))
    1000.0
    """
    import gsw

    z = as_float_array(depth, "depth")
    lat = _check_latitude(latitude)
    return np.asarray(gsw.p_from_z(-z, lat), dtype=np.float64)


def add_history(ds: xr.Dataset, line: str, *more: str) -> xr.Dataset:
    """Return ``ds`` with ``line`` (and ``more`` lines) appended to ``attrs['history']``.

    Each line is UTC time-stamped; the Dataset is copied once, whatever the
    number of lines.

    Examples
    --------
    >>> import xarray as xr
    >>> add_history(xr.Dataset(), "made").attrs["history"].endswith("made")
    True
    >>> add_history(xr.Dataset(), "read", "checked").attrs["history"].count("ctdkit:")
    2
    """
    stamp = datetime.now(timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")
    lines = [f"{stamp} ctdkit: {text}" for text in (line, *more)]
    old = ds.attrs.get("history", "")
    new = "\n".join([old, *lines] if old else lines)
    out = ds.copy()
    out.attrs = {**ds.attrs, "history": new}
    return out


def vertical_dim(ds: xr.Dataset) -> str:
    """Name of the vertical dimension of a profile: ``'sample'`` or ``'depth'``.

    Raises
    ------
    ProfileSchemaError
        If ``temperature`` is missing or has neither dimension last.

    Examples
    --------
    >>> vertical_dim(make_profile(depth=[0, 1], temperature=[10, 9]))
    'sample'
    """
    if "temperature" not in ds.variables:
        found = sorted(map(str, ds.variables))
        raise ProfileSchemaError(f"profile has no 'temperature' variable; found variables {found}")
    dims = ds["temperature"].dims
    if not dims or dims[-1] not in (SAMPLE_DIM, DEPTH_DIM):
        raise ProfileSchemaError(
            f"temperature must have '{SAMPLE_DIM}' or '{DEPTH_DIM}' as its last dimension; "
            f"found dims {dims}"
            + (
                " (a time series at one depth, as a moored logger records: it has no profile "
                "to take a gradient or a thermocline from)"
                if dims == (TIME_DIM,)
                else ""
            )
        )
    return str(dims[-1])


def validate_profile(ds: xr.Dataset, *, strict: bool = False) -> xr.Dataset:
    """Check that ``ds`` follows the ctdkit data model; return it unchanged.

    Structural problems always raise; implausible values (temperatures outside
    −3…40 °C for most samples — kelvin or °F? —, depths above the surface
    beyond 5 m, non-finite depths where temperature is finite) warn with
    :class:`~ctdkit.exceptions.ImplausibleValueWarning`, or raise when
    ``strict=True``.

    Parameters
    ----------
    ds : xarray.Dataset
        A cast or a stack of casts.
    strict : bool, default False
        Raise on implausible values instead of warning.

    Returns
    -------
    xarray.Dataset
        ``ds`` itself.

    Raises
    ------
    TypeError
        If ``ds`` is not a Dataset.
    ProfileSchemaError
        Missing ``temperature`` or ``depth``, wrong dimension order, shapes that
        differ, non-numeric values (and, with ``strict``, implausible values).

    Examples
    --------
    >>> ds = make_profile(depth=[0, 5, 10], temperature=[20, 15, 10])
    >>> validate_profile(ds) is ds
    True
    """
    if not isinstance(ds, xr.Dataset):
        raise TypeError(f"profile must be an xarray.Dataset; found {type(ds).__name__}")
    vdim = vertical_dim(ds)
    if "depth" not in ds.variables:
        raise ProfileSchemaError(
            "profile has no 'depth' variable [m, positive down]; give depth, or pressure and "
            f"latitude; found variables {sorted(map(str, ds.variables))}"
        )
    t = ds["temperature"]
    z = ds["depth"]
    for name in ("temperature", "depth"):
        if not np.issubdtype(ds[name].dtype, np.number):
            raise ProfileSchemaError(f"{name} must be numeric; found dtype {ds[name].dtype}")
    if vdim == SAMPLE_DIM and z.dims != t.dims[-z.ndim :]:
        raise ProfileSchemaError(
            f"depth dims {z.dims} must match the trailing dims of temperature {t.dims}"
        )
    if t.dims[:-1] and t.dims[0] != CAST_DIM:
        raise ProfileSchemaError(
            f"a stack of casts must have dims ('{CAST_DIM}', '{vdim}'); found {t.dims}"
        )
    problems: list[str] = []
    tv = np.asarray(t.values, dtype=np.float64)
    zv = np.broadcast_to(np.asarray(z.values, dtype=np.float64), tv.shape)
    # Each check first looks at the extremes (one pass, no temporary arrays); the costly
    # test (median, masks) runs only when they show a problem: same outcome, 10x faster.
    lo, hi = TEMPERATURE_RANGE
    if tv.size and not lo <= np.fmin.reduce(tv, axis=None) <= np.fmax.reduce(tv, axis=None) <= hi:
        # some value outside the range: the median is inside unless one of the two middle
        # values of the sorted finite values is outside (counted; infinities count as outside)
        n = int(np.count_nonzero(np.isfinite(tv)))
        below, above = np.count_nonzero(tv < lo), np.count_nonzero(tv > hi)
        median_in = n == 0 or (below <= (n - 1) // 2 and above <= n - 1 - n // 2)
        median = lo if median_in else float(np.median(tv[np.isfinite(tv)]))
        if not lo <= median <= hi:
            problems.append(
                f"temperature median {median:.2f} is outside {lo}…{hi} °C: kelvin or °F? "
                "ctdkit expects °C"
            )
    if not np.isfinite(zv).all():
        bad_z = np.isfinite(tv) & ~np.isfinite(zv)
        if "depth_qc" in ds.variables:  # samples flagged by a loader (e.g. on deck) are known
            bad_z &= np.broadcast_to(np.asarray(ds["depth_qc"].values) == 1, bad_z.shape)
        if bad_z.any():
            problems.append(
                f"{int(bad_z.sum())} samples have finite temperature but non-finite depth"
            )
    if zv.size and np.fmin.reduce(zv, axis=None) < -NEGATIVE_DEPTH_TOLERANCE:
        with np.errstate(invalid="ignore"):
            shallow = zv < -NEGATIVE_DEPTH_TOLERANCE
        problems.append(
            f"{int(shallow.sum())} depths are above the surface by more than "
            f"{NEGATIVE_DEPTH_TOLERANCE} m (min {np.nanmin(zv):.2f} m): is depth positive down?"
        )
    if problems:
        where = ds.attrs.get("source_file", "profile")
        msg = f"{where}: " + "; ".join(problems)
        if strict:
            raise ProfileSchemaError(msg)
        warnings.warn(msg, ImplausibleValueWarning, stacklevel=2)
    return ds


def make_profile(
    *,
    temperature: ArrayLike,
    depth: ArrayLike | None = None,
    pressure: ArrayLike | None = None,
    conductivity: ArrayLike | None = None,
    salinity: ArrayLike | None = None,
    time: ArrayLike | None = None,
    latitude: float | None = None,
    longitude: float | None = None,
    start_time: str | datetime | None = None,
    instrument: str | None = None,
    source_file: str | None = None,
    extra: Mapping[str, ArrayLike] | None = None,
    attrs: Mapping[str, Any] | None = None,
    validate: bool = True,
) -> xr.Dataset:
    """Build a raw cast (dimension ``sample``) from plain arrays.

    Parameters
    ----------
    temperature : array_like
        In-situ temperature [°C], 1-D, one value per sample.
    depth : array_like, optional
        Depth [m, positive down].  If omitted it is computed from ``pressure``
        with TEOS-10 at ``latitude``.
    pressure : array_like, optional
        Sea pressure [dbar].
    conductivity : array_like, optional
        Conductivity [S/m].
    salinity : array_like, optional
        Practical salinity [PSS-78].
    time : array_like, optional
        Sample times (``datetime64`` or anything :func:`pandas.to_datetime` reads).
    latitude, longitude : float, optional
        Cast position [°N, °E].  Without ``latitude``, depth from pressure uses
        :data:`ASSUMED_LATITUDE` and warns (:class:`MissingLatitudeWarning`).
    start_time : str or datetime, optional
        Start of the cast (stored as ISO 8601 UTC).
    instrument, source_file : str, optional
        Metadata stored in ``attrs``.
    extra : mapping, optional
        Further variables ``name -> array`` along ``sample`` (e.g. ``temperature_2``).
    attrs : mapping, optional
        Further global attributes.
    validate : bool, default True
        Run :func:`validate_profile` on the result.

    Returns
    -------
    xarray.Dataset
        The cast, with CF attributes on every canonical variable.

    Raises
    ------
    ValueError
        If shapes differ or neither depth nor pressure is given.

    Examples
    --------
    >>> ds = make_profile(depth=[0.0, 1.0, 2.0], temperature=[20.0, 19.5, 18.0], latitude=41.0)
    >>> ds.sizes["sample"], ds.attrs["latitude"]
    (3, 41.0)
    """
    t = as_float_array(temperature, "temperature", ndim=1)
    n = t.size
    data: dict[str, Any] = {"temperature": t}
    if pressure is not None:
        data["pressure"] = as_float_array(pressure, "pressure", ndim=1)
    if depth is not None:
        data["depth"] = as_float_array(depth, "depth", ndim=1)
    for name, value in (("conductivity", conductivity), ("salinity", salinity)):
        if value is not None:
            data[name] = as_float_array(value, name, ndim=1)
    if time is not None:
        data["time"] = np.asarray(pd.to_datetime(np.asarray(time)), dtype="datetime64[ns]")
    for name, value in (extra or {}).items():
        data[name] = np.asarray(value)
    for name, arr in data.items():
        if np.shape(arr) != (n,):
            raise ValueError(
                f"{name} must have the same shape as temperature {t.shape}; found {np.shape(arr)}"
            )
    meta: dict[str, Any] = dict(attrs or {})
    history = None
    if "depth" not in data:
        if "pressure" not in data:
            raise ValueError("make_profile needs depth [m] or pressure [dbar]; found neither")
        lat = latitude
        if lat is None:
            lat = ASSUMED_LATITUDE
            warnings.warn(
                f"{source_file or 'profile'}: latitude unknown; depth computed from pressure "
                f"assuming latitude {ASSUMED_LATITUDE}°N (pass latitude= to set it)",
                MissingLatitudeWarning,
                stacklevel=2,
            )
            meta["depth_latitude_assumed"] = ASSUMED_LATITUDE
        data["depth"] = pressure_to_depth(data["pressure"], lat)
        history = f"depth from pressure with gsw.z_from_p at latitude {float(lat)}"
    ds = xr.Dataset({k: ((SAMPLE_DIM,), v, cf_attrs(k)) for k, v in data.items()})
    for key, value in (
        ("latitude", latitude),
        ("longitude", longitude),
        ("instrument", instrument),
        ("source_file", source_file),
    ):
        if value is not None:
            meta[key] = float(value) if key in ("latitude", "longitude") else str(value)
    if start_time is not None:
        meta["start_time"] = pd.Timestamp(start_time).strftime("%Y-%m-%dT%H:%M:%SZ")
    meta.setdefault("Conventions", "CF-1.8")
    ds.attrs = meta
    if history:
        ds = add_history(ds, history)
    if validate:
        validate_profile(ds)
    return ds


def profile_arrays(ds: xr.Dataset, variable: str) -> tuple[np.ndarray, np.ndarray, tuple]:
    """Validated ``(values, depth, dims)`` of ``variable``, depth broadcast to the values.

    The one way the Dataset layer hands a variable to an array kernel: the
    profile is validated, ``variable`` must exist and have the vertical
    dimension last.

    Parameters
    ----------
    ds : xarray.Dataset
        Profile (see :func:`validate_profile`).
    variable : str
        Name of the data variable, e.g. ``'temperature'``.

    Returns
    -------
    values, depth : numpy.ndarray
        float64 arrays of the same shape, vertical axis last; depth [m].
    dims : tuple of str
        Dimension names of ``values``.

    Raises
    ------
    ProfileSchemaError
        ``variable`` is missing or its last dimension is not the vertical one.

    Examples
    --------
    >>> ds = make_profile(depth=[0.0, 1.0], temperature=[20.0, 19.0])
    >>> values, depth, dims = profile_arrays(ds, "temperature")
    >>> values.tolist(), depth.tolist(), dims
    ([20.0, 19.0], [0.0, 1.0], ('sample',))
    """
    validate_profile(ds)
    if variable not in ds.variables:
        found = sorted(map(str, ds.data_vars))
        raise ProfileSchemaError(f"profile has no variable {variable!r}; found {found}")
    da = ds[variable]
    vdim = vertical_dim(ds)
    if not da.dims or da.dims[-1] != vdim:
        raise ProfileSchemaError(
            f"{variable} must have '{vdim}' as its last dimension; found dims {da.dims}"
        )
    depth = ds["depth"].broadcast_like(da).transpose(*da.dims)
    return np.asarray(da.values, dtype=np.float64), np.asarray(depth.values, np.float64), da.dims


def split_legs(ds: xr.Dataset, *, min_span: float = 2.0) -> xr.Dataset:
    """Label the down- and up-legs of a raw cast by its depth reversals.

    Parameters
    ----------
    ds : xarray.Dataset
        A raw cast (dimension ``sample``).
    min_span : float, default 2.0
        Smallest vertical excursion that counts as a leg [m]; see
        :func:`ctdkit.legs.find_legs`.

    Returns
    -------
    xarray.Dataset
        A copy of ``ds`` with ``leg`` (leg number per sample, ``-1`` = in no
        leg, i.e. the mask of unused samples) and ``leg_direction`` (``'down'``
        or ``'up'`` per leg, dimension ``legs``).  No sample is removed.

    Examples
    --------
    >>> import numpy as np
    >>> z = np.r_[np.linspace(0, 20, 21), np.linspace(19, 0, 20)]
    >>> out = split_legs(make_profile(depth=z, temperature=20 - 0.1 * z))
    >>> out["leg_direction"].values.tolist()
    ['down', 'up']
    """
    if vertical_dim(ds) != SAMPLE_DIM or ds["depth"].ndim != 1:
        raise ProfileSchemaError("split_legs needs one raw cast with dimension 'sample'")
    labels = find_legs(ds["depth"].values, min_span=min_span)
    out = ds.copy()
    out["leg"] = ((SAMPLE_DIM,), labels.leg, {"long_name": "Leg number (-1: in no leg)"})
    names = np.where(labels.direction > 0, "down", "up").astype(object)
    out["leg_direction"] = (("legs",), names, {"long_name": "Direction of each leg"})
    return add_history(out, f"split_legs(min_span={min_span}): {labels.n_legs} legs")


def select_leg(
    ds: xr.Dataset, leg: LegDirection | int = "down", *, min_span: float = 2.0
) -> xr.Dataset:
    """Return one leg of a raw cast: the first down/up leg, or leg number ``leg``.

    Parameters
    ----------
    ds : xarray.Dataset
        A raw cast; :func:`split_legs` is applied when it has no ``leg`` variable.
    leg : {'down', 'up'} or int, default 'down'
        Which leg.
    min_span : float, default 2.0
        Passed to :func:`split_legs`.

    Returns
    -------
    xarray.Dataset
        The samples of that leg (a sub-Dataset along ``sample``).

    Raises
    ------
    ValueError
        If the cast has no such leg.

    Examples
    --------
    >>> import numpy as np
    >>> z = np.r_[np.linspace(0, 20, 21), np.linspace(19, 0, 20)]
    >>> up = select_leg(make_profile(depth=z, temperature=20 - 0.1 * z), "up")
    >>> float(up["depth"][0]), float(up["depth"][-1])
    (19.0, 0.0)
    """
    if "leg" not in ds.variables:
        ds = split_legs(ds, min_span=min_span)
    directions = list(ds["leg_direction"].values)
    labels = ds["leg"].values
    where = ds.attrs.get("source_file", "cast")
    if isinstance(leg, str):
        check_choice(leg, "leg", ("down", "up"))
        # the first such leg with samples here (labels survive a subset of the samples)
        have = np.bincount(labels[labels >= 0], minlength=len(directions)) > 0  # one pass
        present = [i for i, d in enumerate(directions) if d == leg and have[i]]
        if not present:
            raise ValueError(
                f"{where}: no {leg} leg (a leg spans at least min_span={min_span} m); "
                f"legs found: {directions}"
            )
        number = present[0]
    else:
        number = int(leg)
        if not 0 <= number < len(directions):
            raise ValueError(f"leg must be in 0…{len(directions) - 1}; found {leg!r}")
        if not (labels == number).any():
            raise ValueError(
                f"{where}: leg {number} has no samples here; found legs "
                f"{sorted(set(labels[labels >= 0].tolist()))}"
            )
    mask = labels == number
    out = ds.isel({SAMPLE_DIM: np.flatnonzero(mask)}).drop_vars(["leg", "leg_direction"])
    out.attrs = {**out.attrs, "leg": number, "leg_direction": directions[number]}
    return add_history(out, f"select_leg({leg!r}) -> leg {number} ({directions[number]})")


def bin_average(
    ds: xr.Dataset,
    spacing: float = 1.0,
    *,
    start: float | None = None,
    stop: float | None = None,
    variables: Sequence[str] | None = None,
) -> xr.Dataset:
    """Bin-average a cast (or a stack of casts) onto a regular depth grid.

    Parameters
    ----------
    ds : xarray.Dataset
        Raw cast(s) with dimension ``sample`` (optionally ``cast`` first).
    spacing : float, default 1.0
        Bin width Δ [m].
    start, stop : float, optional
        First and last bin edge [m]; default: multiples of ``spacing`` around
        every finite depth, so no sample is dropped (see :mod:`ctdkit.binning`).
    variables : sequence of str, optional
        Variables to average; default every numeric variable along ``sample``
        except ``depth`` and flags.

    Returns
    -------
    xarray.Dataset
        Dimension ``depth`` with bin centres as coordinate, ``depth_bounds``,
        the NaN-aware mean of each variable and ``count`` (samples of
        temperature per bin).  Empty bins are NaN.

    Examples
    --------
    >>> ds = make_profile(depth=[0.2, 0.7, 1.1, 2.9], temperature=[20, 19, 18, 15])
    >>> b = bin_average(ds, 1.0)
    >>> b["depth"].values, b["temperature"].values
    (array([0.5, 1.5, 2.5]), array([19.5, 18. , 15. ]))
    """
    validate_profile(ds)
    if vertical_dim(ds) != SAMPLE_DIM:
        raise ProfileSchemaError("bin_average needs raw samples (dimension 'sample')")
    spacing = check_positive(spacing, "spacing")
    z = np.broadcast_to(ds["depth"].values, ds["temperature"].shape).astype(np.float64)
    edges = bin_edges(z, spacing, start=start, stop=stop)
    idx = bin_index(z, edges)
    centers = 0.5 * (edges[:-1] + edges[1:])
    if variables is None:
        variables = [
            str(k)
            for k, v in ds.data_vars.items()
            if v.dims
            and v.dims[-1] == SAMPLE_DIM
            and k != "depth"
            and np.issubdtype(v.dtype, np.number)
            and not str(k).endswith(("_qc", "flag", "leg"))
        ]
    lead = ds["temperature"].dims[:-1]
    out_vars: dict[str, Any] = {}
    count = None
    for name in variables:
        v = np.broadcast_to(ds[name].values.astype(np.float64), z.shape)
        mean, cnt = bin_mean(idx, v, centers.size)
        out_vars[name] = ((*lead, DEPTH_DIM), mean, dict(ds[name].attrs))
        if name == "temperature":
            count = cnt
    if count is not None:
        out_vars["count"] = ((*lead, DEPTH_DIM), count, {"long_name": "Samples averaged per bin"})
    coords = {
        DEPTH_DIM: ((DEPTH_DIM,), centers, {**cf_attrs("depth"), "bounds": "depth_bounds"}),
        "depth_bounds": ((DEPTH_DIM, "nv"), np.stack([edges[:-1], edges[1:]], axis=1)),
    }
    for cname, c in ds.coords.items():
        if SAMPLE_DIM not in c.dims:
            coords[str(cname)] = c
    out = xr.Dataset(out_vars, coords=coords, attrs=dict(ds.attrs))
    out.attrs["bin_spacing_m"] = spacing
    return add_history(out, f"bin_average(spacing={spacing} m): {centers.size} bins")


def stack_casts(casts: Sequence[xr.Dataset]) -> xr.Dataset:
    """Stack casts along a new ``cast`` dimension, padding shorter ones with NaN.

    Per-cast metadata (``latitude``, ``longitude``, ``start_time``,
    ``source_file``) become variables along ``cast``; the global attributes of
    the first cast are kept.

    Parameters
    ----------
    casts : sequence of xarray.Dataset
        Casts with the same vertical dimension.

    Returns
    -------
    xarray.Dataset
        Dims ``('cast', <vertical>)``.

    Examples
    --------
    >>> a = make_profile(depth=[0, 1, 2], temperature=[3, 2, 1], latitude=10.0)
    >>> b = make_profile(depth=[0, 1], temperature=[4, 3], latitude=11.0)
    >>> s = stack_casts([a, b])
    >>> dict(s.sizes), s["latitude"].values.tolist()
    ({'cast': 2, 'sample': 3}, [10.0, 11.0])
    """
    casts = list(casts)
    if not casts:
        raise ValueError("stack_casts needs at least one cast; found none")
    dims = {vertical_dim(c) for c in casts}
    if len(dims) > 1:
        raise ProfileSchemaError(f"casts mix vertical dimensions {sorted(dims)}")
    per_cast = ("latitude", "longitude", "start_time", "source_file")
    vdim = dims.pop()
    if vdim == SAMPLE_DIM:
        n = max(c.sizes[SAMPLE_DIM] for c in casts)
        casts_padded = [c.pad({SAMPLE_DIM: (0, n - c.sizes[SAMPLE_DIM])}) for c in casts]
    else:
        casts_padded = casts
    stacked = xr.concat(
        casts_padded,
        dim=CAST_DIM,
        join="outer",
        combine_attrs="drop",
        data_vars="all",
        coords="different",
        compat="equals",
    )
    for key in per_cast:
        values = [c.attrs.get(key) for c in casts]
        if any(v is not None for v in values):
            if key in ("latitude", "longitude"):
                arr = np.array([np.nan if v is None else float(v) for v in values])
            else:
                arr = np.array(["" if v is None else str(v) for v in values], dtype=object)
            stacked[key] = ((CAST_DIM,), arr, {"long_name": f"{key} of each cast"})
    stacked.attrs = {k: v for k, v in casts[0].attrs.items() if k not in per_cast}
    for name in stacked.data_vars:
        if name in VARIABLES:
            stacked[name].attrs = {**cf_attrs(str(name)), **stacked[name].attrs}
    return stacked
