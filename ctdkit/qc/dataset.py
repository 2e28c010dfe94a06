"""Dataset-level QC: the xarray layer over :mod:`ctdkit.qc.kernels`.

QC functions never drop a sample: they add (or update) a bitmask variable
``qc_flag`` (``<variable>_qc_flag`` for a variable other than ``temperature``)
with CF ``flag_masks``/``flag_values``/``flag_meanings``, link it from the
variable's ``ancillary_variables`` and record the counts per reason in
``attrs['history']``.  :func:`clean` derives the cleaned view (flagged samples
masked with NaN); :func:`qc_summary` gives the counts.  Everything works on one
cast or on a stack of casts (``cast`` dimension first).
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from typing import Any

import numpy as np
import xarray as xr

from ctdkit._validation import check_choice
from ctdkit.exceptions import ProfileSchemaError, ThresholdWarning
from ctdkit.profile import add_history, profile_arrays
from ctdkit.qc import kernels as _qc

__all__ = [
    "apply_flags",
    "clean",
    "despike",
    "flag_name",
    "median_mad",
    "qc_summary",
    "stuck_value",
    "wild_edit",
]


def flag_name(variable: str = "temperature") -> str:
    """Name of the flag variable of ``variable``: ``qc_flag`` for temperature.

    Examples
    --------
    >>> flag_name(), flag_name("temperature_2")
    ('qc_flag', 'temperature_2_qc_flag')
    """
    return "qc_flag" if variable == "temperature" else f"{variable}_qc_flag"


def _store_flags(
    ds: xr.Dataset, variable: str, dims: tuple, result: _qc.QCResult, call: str
) -> xr.Dataset:
    name = flag_name(variable)
    bits = np.uint8(sum(_qc.FLAG_BITS[r] for r in result.tests))
    new = np.asarray(result.flags, dtype=np.uint8)
    if name in ds.variables:  # re-running a test replaces its own bits only
        new = (ds[name].values.astype(np.uint8) & ~bits) | new
    out = ds.copy()
    attrs = _qc.flag_attrs()
    attrs["comment"] = f"{attrs['comment']} Flags of '{variable}'."
    out[name] = (dims, new, attrs)
    out[variable] = ds[variable].copy(deep=False)  # new attrs, same values (never written)
    out[variable].attrs = {**ds[variable].attrs, "ancillary_variables": name}
    counts = ", ".join(f"{k}={v}" for k, v in result.counts.items())
    return add_history(
        out, f"{call} on {variable}: {result.n_flagged} of {result.n_samples} flagged ({counts})"
    )


def despike(
    ds: xr.Dataset,
    variable: str = "temperature",
    *,
    max_dt: float | None = 0.5,
    max_dz: float | None = 0.5,
    max_dtdz: float | None = 2.0,
    max_run: int | None = None,
    engine: _qc.Engine = "auto",
) -> xr.Dataset:
    """Flag spikes with the thesis rule (§4.2.1); add ``qc_flag``, drop nothing.

    Parameters
    ----------
    ds : xarray.Dataset
        A cast or a stack of casts (raw or binned), samples in time order.
    variable : str, default 'temperature'
        Variable to test (e.g. ``'temperature_2'`` for the secondary sensor).
    max_dt, max_dz, max_dtdz, max_run, engine
        See :func:`ctdkit.qc.despike_array`: 0.5 °C, 0.5 m, 2 °C/m by default.

    Returns
    -------
    xarray.Dataset
        A copy with the flag variable (bits ``missing``, ``temperature_jump``,
        ``depth_jump``, ``gradient``) and a ``history`` line with the counts.

    Warns
    -----
    ThresholdWarning
        When more than 20 % of the samples (of a cast of at least 20) are
        flagged: the rule, made for 1 Hz vehicle data, is flagging the
        thermocline.  The flags are unchanged.

    Examples
    --------
    >>> import numpy as np, ctdkit
    >>> z = np.arange(0.0, 10.0, 0.15)
    >>> t = 20 - 0.1 * z
    >>> t[20] += 3.0
    >>> out = ctdkit.despike(ctdkit.make_profile(depth=z, temperature=t))
    >>> np.flatnonzero(out["qc_flag"].values).tolist()
    [20]
    >>> ctdkit.qc_summary(out)["flags"]["temperature_jump"]
    1
    """
    values, depth, dims = profile_arrays(ds, variable)
    result = _qc.despike_array(
        values,
        depth,
        max_dt=max_dt,
        max_dz=max_dz,
        max_dtdz=max_dtdz,
        max_run=max_run,
        engine=engine,
    )
    call = f"despike(max_dt={max_dt}, max_dz={max_dz}, max_dtdz={max_dtdz}, max_run={max_run})"
    warn_if_flags_most(result, ds, DESPIKE_WARN_FRACTION)
    return _store_flags(ds, variable, dims, result, call)


#: Share of a cast above which :func:`despike` warns that the thesis rule is misapplied.
DESPIKE_WARN_FRACTION = 0.2


def warn_if_flags_most(result: _qc.QCResult, ds: xr.Dataset, fraction: float) -> None:
    """Warn (:class:`~ctdkit.exceptions.ThresholdWarning`) when despike flags > ``fraction``.

    The 2 °C/m rule of §4.2.1 was made for 1 Hz samples of a vehicle crossing
    the thermocline slowly; on a lake or a binned cast it flags the thermocline
    itself.  The flags are kept as they are: only a warning says so.
    """
    tested = max(1, result.n_samples)
    share = result.n_flagged / tested
    if share > fraction and tested >= 20:  # a handful of samples is no cast to judge
        warnings.warn(
            f"{ds.attrs.get('source_file', 'profile')}: despike flagged {result.n_flagged} of "
            f"{tested} samples ({100 * share:.0f} %): the 2 °C/m rule flags the thermocline of "
            "this cast: it was made for 1 Hz vehicle data; see method='qartod'",
            ThresholdWarning,
            stacklevel=3,
        )


def wild_edit(
    ds: xr.Dataset,
    variable: str = "temperature",
    *,
    n1: float = 2.0,
    n2: float = 20.0,
    block: int = 100,
    keep: float = 0.0,
) -> xr.Dataset:
    """Flag outliers with Sea-Bird's two-pass Wild Edit (bit ``wild_edit``).

    Parameters are those of :func:`ctdkit.qc.wild_edit_array`.

    Examples
    --------
    >>> import numpy as np, ctdkit
    >>> z = np.linspace(0, 50, 500)
    >>> t = 20 - 0.1 * z + 0.001 * np.sin(z * 40)
    >>> t[123] = 30.0
    >>> out = ctdkit.wild_edit(ctdkit.make_profile(depth=z, temperature=t))
    >>> ctdkit.qc_summary(out)["flags"]["wild_edit"]
    1
    """
    values, _, dims = profile_arrays(ds, variable)
    result = _qc.wild_edit_array(values, n1=n1, n2=n2, block=block, keep=keep)
    return _store_flags(
        ds, variable, dims, result, f"wild_edit(n1={n1}, n2={n2}, block={block}, keep={keep})"
    )


def median_mad(
    ds: xr.Dataset,
    variable: str = "temperature",
    *,
    window: int = 7,
    n_mad: float = 10.0,
    min_residual: float = 0.05,
) -> xr.Dataset:
    """Flag samples far from a running median (bit ``median_mad``).

    Parameters are those of :func:`ctdkit.qc.median_mad_array`.

    Examples
    --------
    >>> import numpy as np, ctdkit
    >>> z = np.linspace(0, 20, 100)
    >>> t = 20 - 0.2 * z
    >>> t[40] -= 1.0
    >>> out = ctdkit.median_mad(ctdkit.make_profile(depth=z, temperature=t))
    >>> np.flatnonzero(out["qc_flag"].values).tolist()
    [40]
    """
    values, _, dims = profile_arrays(ds, variable)
    result = _qc.median_mad_array(values, window=window, n_mad=n_mad, min_residual=min_residual)
    call = f"median_mad(window={window}, n_mad={n_mad}, min_residual={min_residual})"
    return _store_flags(ds, variable, dims, result, call)


def stuck_value(
    ds: xr.Dataset,
    variable: str = "temperature",
    *,
    min_run: int = 10,
    min_span: float = 5.0,
    trailing: bool = True,
) -> xr.Dataset:
    """Flag runs of identical values, a stuck sensor or a broken wire (bit ``stuck_value``).

    Parameters are those of :func:`ctdkit.qc.stuck_value_array` (with the
    cast's depth).

    Examples
    --------
    >>> import numpy as np, ctdkit
    >>> z = np.arange(0.0, 30.0)
    >>> ds = ctdkit.make_profile(depth=z, temperature=np.where(z < 20, 20 - 0.1 * z, -2.53))
    >>> int(ctdkit.stuck_value(ds)["qc_flag"].astype(bool).sum())
    10
    """
    values, depth, dims = profile_arrays(ds, variable)
    result = _qc.stuck_value_array(
        values, depth, min_run=min_run, min_span=min_span, trailing=trailing
    )
    call = f"stuck_value(min_run={min_run}, min_span={min_span}, trailing={trailing})"
    return _store_flags(ds, variable, dims, result, call)


def _flags_of(ds: xr.Dataset, variable: str) -> xr.DataArray:
    name = flag_name(variable)
    if name not in ds.variables:
        raise ProfileSchemaError(
            f"profile has no flag variable {name!r} for {variable!r}: run ctdkit.despike "
            "(or wild_edit / median_mad) first"
        )
    return ds[name]


def _reason_mask(reasons: Sequence[str] | None) -> int:
    if reasons is None:
        return 0xFF
    for r in reasons:
        check_choice(r, "reason", tuple(_qc.FLAG_BITS))
    return sum(_qc.FLAG_BITS[r] for r in set(reasons))


def clean(
    ds: xr.Dataset, variable: str = "temperature", *, reasons: Sequence[str] | None = None
) -> xr.Dataset:
    """The cleaned view: a copy with flagged samples of ``variable`` set to NaN.

    Parameters
    ----------
    ds : xarray.Dataset
        Output of :func:`despike`, :func:`wild_edit` or :func:`median_mad`.
    variable : str, default 'temperature'
        Variable to mask.
    reasons : sequence of str, optional
        Mask only samples flagged for these reasons (default: any flag).

    Returns
    -------
    xarray.Dataset
        Same samples and flags; only ``variable`` changes.

    Examples
    --------
    >>> import numpy as np, ctdkit
    >>> ds = ctdkit.make_profile(depth=[0.0, 0.1, 0.2], temperature=[10.0, 19.0, 10.0])
    >>> ctdkit.clean(ctdkit.despike(ds))["temperature"].values
    array([10., nan, 10.])
    """
    flags = _flags_of(ds, variable)
    mask = _reason_mask(reasons)
    out = ds.copy()
    data = ds[variable]
    if flags.dtype == np.uint8 and isinstance(data.data, np.ndarray) and flags.dims == data.dims:
        bad = (flags.values & np.uint8(mask)) != 0  # in memory: no int64 copy, no alignment
        out[variable] = data.copy(data=np.where(bad, np.nan, data.values))
    else:  # other flag types, dask-backed data: xarray's lazy, aligned path
        out[variable] = data.where((flags.astype(np.int64) & mask) == 0)
    return out


def qc_summary(ds: xr.Dataset, variable: str = "temperature") -> dict[str, Any]:
    """Counts of flagged samples: ``n_samples``, ``n_flagged`` and ``flags`` = {reason: count}.

    Examples
    --------
    >>> import ctdkit
    >>> ds = ctdkit.make_profile(depth=[0.0, 0.1, 0.2], temperature=[10.0, 19.0, 10.0])
    >>> s = ctdkit.qc_summary(ctdkit.despike(ds))
    >>> s["n_samples"], s["n_flagged"], s["flags"]["temperature_jump"], s["flags"]["gradient"]
    (3, 1, 1, 1)
    """
    f = np.asarray(_flags_of(ds, variable).values).astype(np.int64)
    return {
        "n_samples": int(f.size),
        "n_flagged": int(np.count_nonzero(f)),
        "flags": {r: int(np.count_nonzero(f & b)) for r, b in _qc.FLAG_BITS.items()},
    }


def apply_flags(ds: xr.Dataset, variable: str = "temperature") -> xr.Dataset:
    """``ds`` with ``variable`` NaN where a QC flag says the sample is bad.

    Four kinds of flags are honoured: ctdkit's own bitmask (:func:`clean` with
    the flag variable of :func:`despike`, :func:`wild_edit`, :func:`median_mad`,
    :func:`stuck_value`); the ``prepare_flag`` of :func:`ctdkit.prepare` (every
    bit: in air, glitches, soak, loops, the up leg — there the depth is masked
    too, so a glitch cannot stretch a bin grid); the QARTOD-scale aggregates
    ``<variable>_qartod_flag``, ``<variable>_argo_flag`` and
    ``<variable>_chain_flag`` (3 suspect and 4 fail are left out); and Argo's
    own (``<variable>_qc`` and ``pressure_qc`` kept by
    ``read_netcdf(qc='keep')``: only flags in
    :data:`ctdkit.io.netcdf.ARGO_GOOD_FLAGS` are used).  Without flags ``ds``
    is returned as is.  Used by :func:`vertical_gradient` and
    :func:`ctdkit.fit.fit_thermocline`.

    Examples
    --------
    >>> import ctdkit
    >>> ds = ctdkit.make_profile(depth=[0.0, 1.0], temperature=[20.0, 0.0])
    >>> ds["temperature_qc"] = ("sample", [1, 4], {"conventions": "Argo reference table 2"})
    >>> apply_flags(ds)["temperature"].values
    array([20., nan])
    """
    from ctdkit.qc.rules import FLAG_SCHEMES, PREPARE_FLAG, scheme_flag_name
    from ctdkit.variables import ARGO_GOOD_FLAGS

    if flag_name(variable) in ds.variables:
        ds = clean(ds, variable)
    good = None
    for name in (f"{variable}_qc", "pressure_qc"):
        if name in ds.variables and "Argo" in str(ds[name].attrs.get("conventions", "")):
            ok = ds[name].isin(ARGO_GOOD_FLAGS)
            good = ok if good is None else good & ok
    for scheme in FLAG_SCHEMES:
        name = scheme_flag_name(variable, scheme)
        if name in ds.variables:
            ok = ~ds[name].isin([3, 4])
            good = ok if good is None else good & ok
    if PREPARE_FLAG in ds.variables:
        used = ds[PREPARE_FLAG] == 0
        ds = ds.assign(depth=ds["depth"].where(used))
        good = used if good is None else good & used
    if good is None:
        return ds
    out = ds.copy()
    out[variable] = ds[variable].where(good)
    return out
