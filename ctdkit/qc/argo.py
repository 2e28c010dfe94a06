"""Argo real-time QC tests that apply to one profile, with flags in QARTOD's scale.

:func:`argo_qc` runs the tests of the Argo Quality Control Manual for CTD and
Trajectory Data (Wong et al., Argo Data Management Team) that concern the
levels of one profile — test 6 global range, 8 pressure increasing, 9 spike,
11 gradient, 13 stuck value and 14 density inversion — and writes
``<variable>_argo_<test>`` and the aggregate ``<variable>_argo_flag`` (1 pass,
2 not evaluated, 3 suspect, 4 fail, 9 missing; Argo's "probably bad" 3 and
"bad" 4 keep their codes).  Argo's *own* flags read from a file (``TEMP_QC``
kept by ``read_netcdf(qc='keep')``) are honoured by :func:`ctdkit.apply_flags`
as before.

On a raw cast the tests run over the prepared down leg (:func:`ctdkit.prepare`;
the other samples are "not evaluated"), except pressure increasing, which is
not evaluated there: a raw record reverses within its pressure noise, and the
``loop`` rule of :func:`ctdkit.prepare` (Sea-Bird Loop Edit) does its job.
The thresholds are the manual's, made for a float's levels a few dbar apart.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from ctdkit._validation import check_choice
from ctdkit.profile import profile_arrays
from ctdkit.qc import rules as _rules
from ctdkit.qc.prepare import PREPARE_FLAG
from ctdkit.qc.qartod import potential_density, store_scheme_flags

__all__ = ["ARGO_TESTS", "argo_qc"]

#: Tests run by :func:`argo_qc`, in order.
ARGO_TESTS = (
    "global_range",
    "pressure_increasing",
    "spike",
    "gradient",
    "stuck_value",
    "density_inversion",
)
#: Argo tests 9 and 11: kernel, (shallow, deep) limits for temperature [°C] and salinity [PSU].
THREE_POINT = {
    "spike": (_rules.argo_spike_array, (6.0, 2.0), (0.9, 0.3)),
    "gradient": (_rules.argo_gradient_array, (9.0, 3.0), (1.5, 0.5)),
}
#: Argo test 6 global ranges (temperature [°C], salinity [PSS-78]).
GLOBAL_RANGE = {"temperature": (-2.5, 40.0), "salinity": (2.0, 41.0)}


def argo_qc(
    ds: xr.Dataset, variable: str = "temperature", *, tests: tuple[str, ...] | None = None
) -> xr.Dataset:
    """Run the Argo real-time profile tests; write ``<variable>_argo_*`` flags (QARTOD scale).

    Parameters
    ----------
    ds : xarray.Dataset
        A profile (binned, an Argo profile, or a raw cast after :func:`ctdkit.prepare`)
        or a stack of profiles.
    variable : str, default 'temperature'
        Temperature or ``salinity`` (the limits switch to the manual's salinity values).
    tests : tuple of str, optional
        Subset of :data:`ARGO_TESTS` (default all; density inversion needs salinity).

    Returns
    -------
    xarray.Dataset
        A copy with one flag variable per test and the aggregate ``<variable>_argo_flag``.

    Notes
    -----
    Argo QC manual, tests 6 (global range: −2.5…40 °C, 2…41 PSU), 8 (pressure
    increasing), 9 (spike: 6 °C above / 2 °C below 500 dbar; 0.9 / 0.3 PSU),
    11 (gradient: 9 / 3 °C; 1.5 / 0.5 PSU), 13 (stuck value), 14 (density
    inversion: 0.03 kg/m³).  See :mod:`ctdkit.qc.rules`.

    Examples
    --------
    >>> import numpy as np, ctdkit
    >>> z = np.arange(0.0, 100.0, 2.0)
    >>> t = 20 - 0.1 * z
    >>> t[20] += 8.0
    >>> out = argo_qc(ctdkit.make_profile(depth=z, temperature=t))
    >>> np.flatnonzero(out["temperature_argo_flag"].values == 4).tolist()
    [20]
    """
    chosen = ARGO_TESTS if tests is None else tests
    for t in chosen:
        check_choice(t, "test", ARGO_TESTS)
    values, depth, dims = profile_arrays(ds, variable)
    salt = variable.startswith(("salinity", "psal", "sal"))
    pressure = (
        np.asarray(ds["pressure"].broadcast_like(ds[variable]).values, dtype=np.float64)
        if "pressure" in ds.variables
        else depth
    )
    use = np.ones(values.shape, dtype=bool)
    if PREPARE_FLAG in ds.variables:
        use = np.broadcast_to(np.asarray(ds[PREPARE_FLAG].values) == 0, values.shape)
    v = np.where(use, values, np.nan)
    lo, hi = GLOBAL_RANGE["salinity" if salt else "temperature"]
    flags: dict[str, np.ndarray] = {}
    for test in chosen:
        if test == "global_range":
            with np.errstate(invalid="ignore"):
                f = np.where((values < lo) | (values > hi), _rules.FAIL, _rules.PASS)
            f = f.astype(np.uint8)
        elif test == "pressure_increasing" and PREPARE_FLAG in ds.variables:
            # a raw 24 Hz record reverses within its pressure noise all the time: there
            # Sea-Bird's Loop Edit (prepare's ``loop`` rule) does this test's job
            f = np.full(values.shape, _rules.NOT_EVALUATED, dtype=np.uint8)
        elif test == "pressure_increasing":
            f = _on_levels(use, pressure, _rules.argo_pressure_increasing_array)
        elif test in THREE_POINT:
            kernel, t_lim, s_lim = THREE_POINT[test]
            lim = s_lim if salt else t_lim
            f = _on_levels(
                use,
                v,
                lambda x, p, k=kernel, lim=lim: k(x, p, shallow=lim[0], deep=lim[1]),
                pressure,
            )
        elif test == "stuck_value":
            f = _on_levels(use, v, _rules.argo_stuck_value_array)
        else:
            sigma = potential_density(ds, pressure, variable)
            if sigma is None:
                f = np.full(values.shape, _rules.NOT_EVALUATED, dtype=np.uint8)
            else:
                f = _on_levels(use, sigma, _rules.argo_density_inversion_array, pressure)
        f = np.array(f, dtype=np.uint8)
        f[~np.isfinite(values)] = _rules.MISSING
        flags[test] = f
    return store_scheme_flags(ds, variable, "argo", flags, dims, "argo_qc")


def _on_levels(use, x, fn, pressure=None):  # noqa: ANN001, ANN202
    """Apply a test row by row to the levels in ``use``; the others are not evaluated (2)."""
    x2 = np.asarray(x, dtype=np.float64).reshape(-1, x.shape[-1])
    u2 = np.broadcast_to(use, x.shape).reshape(x2.shape)
    p2 = None if pressure is None else np.asarray(pressure).reshape(x2.shape)
    out = np.full(x2.shape, _rules.NOT_EVALUATED, dtype=np.uint8)
    for r in range(x2.shape[0]):
        i = np.flatnonzero(u2[r])
        if i.size:
            out[r, i] = fn(x2[r, i]) if p2 is None else fn(x2[r, i], p2[r, i])
    return out.reshape(x.shape)
