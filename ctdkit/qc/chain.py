"""QC of a thermistor chain along time (a lake buoy read by :func:`ctdkit.read_wtr`).

A chain is a stack of profiles (dims ``('cast', 'depth')``, one record per
time, one column per sensor).  Its sensors are time series, so the tests run
along time, per sensor: a spike test and a flat-line test (IOOS QARTOD T/S
manual, tests 11 and 13, as for a moored sensor), plus a whole-profile test
that fails a record where (nearly) every sensor is off at once — a logger
fault, a wrong time stamp, a unit error — which per-sensor tests along depth
(``median_mad``) miss.  Flags go to ``<variable>_chain_<test>`` and the
aggregate ``<variable>_chain_flag`` in QARTOD's scale; :func:`ctdkit.apply_flags`
honours the aggregate.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from ctdkit.exceptions import ProfileSchemaError
from ctdkit.profile import profile_arrays
from ctdkit.qc import rules as _rules
from ctdkit.qc.qartod import store_scheme_flags
from ctdkit.variables import CAST_DIM

__all__ = ["CHAIN_TESTS", "chain_qc", "is_chain"]

#: Tests run by :func:`chain_qc`, in order.
CHAIN_TESTS = ("spike", "flat_line", "whole_profile")


def is_chain(ds: xr.Dataset) -> bool:
    """True for a stack of fixed-depth records along time (a thermistor chain).

    Examples
    --------
    >>> import ctdkit
    >>> is_chain(ctdkit.make_profile(depth=[0.0, 1.0], temperature=[2.0, 1.0]))
    False
    """
    t = ds["temperature"] if "temperature" in ds.variables else None
    return (
        t is not None
        and t.ndim == 2
        and t.dims[0] == CAST_DIM
        and "time" in ds.variables
        and ds["time"].dims == (CAST_DIM,)
    )


def chain_qc(
    ds: xr.Dataset,
    variable: str = "temperature",
    *,
    window: int = 5,
    spike: tuple[float, float] = (2.0, 4.0),
    flat: tuple[int, int] = (5, 10),
    row_threshold: float = 1.0,
    row_fraction: float = 0.8,
) -> xr.Dataset:
    """Spike and flat-line tests per sensor along time, and the whole-profile test.

    Parameters
    ----------
    ds : xarray.Dataset
        A thermistor chain (:func:`is_chain`), records in time order.
    variable : str, default 'temperature'
        Variable to test.
    window : int, default 5
        Running-median window along time [records].
    spike : (float, float), default (2.0, 4.0)
        Suspect and fail departures from the running median [°C]
        (:func:`ctdkit.qc.rules.chain_spike_array`).
    flat : (int, int), default (5, 10)
        Records of exactly repeated values flagged suspect and fail.
    row_threshold, row_fraction : float, default 1.0 and 0.8
        A record fails when at least ``row_fraction`` of its sensors are more
        than ``row_threshold`` °C off their running median
        (:func:`ctdkit.qc.rules.chain_row_array`).

    Returns
    -------
    xarray.Dataset
        A copy with ``<variable>_chain_spike``, ``_flat_line``, ``_whole_profile``
        and the aggregate ``<variable>_chain_flag``.

    Raises
    ------
    ProfileSchemaError
        ``ds`` is not a chain.

    Examples
    --------
    >>> import numpy as np, pandas as pd
    >>> t = np.tile(np.linspace(22.0, 6.0, 8), (30, 1)) + np.linspace(0, 1, 30)[:, None]
    >>> t[12] -= 3.0
    >>> days = pd.date_range("2009-06-01", periods=30)
    >>> ds = xr.Dataset(
    ...     {"temperature": (("cast", "depth"), t), "time": ("cast", days)},
    ...     coords={"depth": np.arange(8.0)},
    ... )
    >>> out = chain_qc(ds)
    >>> np.flatnonzero((out["temperature_chain_flag"].values == 4).all(axis=1)).tolist()
    [12]
    """
    if not is_chain(ds):
        raise ProfileSchemaError(
            f"{ds.attrs.get('source_file', 'profile')}: chain_qc needs a chain (dims "
            f"('cast', 'depth') with a 'time' per cast); found dims {ds['temperature'].dims}"
        )
    values, _, dims = profile_arrays(ds, variable)
    order = np.argsort(ds["time"].values, kind="stable")
    v = values[order]
    tests = {
        "spike": _rules.chain_spike_array(v, window=window, suspect=spike[0], fail=spike[1]),
        "flat_line": _rules.chain_flat_line_array(v, suspect=flat[0], fail=flat[1]),
        "whole_profile": _rules.chain_row_array(
            v, window=window, threshold=row_threshold, fraction=row_fraction
        ),
    }
    back = np.argsort(order)
    flags = {k: f[back] for k, f in tests.items()}
    call = (
        f"chain_qc(window={window}, spike={spike}, flat={flat}, row={row_threshold}/{row_fraction})"
    )
    return store_scheme_flags(ds, variable, "chain", flags, dims, call)
