"""Lake descriptors of a profile Dataset (a cast, a ``cast`` stack or a thermistor chain)."""

from __future__ import annotations

from typing import Any

import numpy as np
import xarray as xr

from ctdkit._files import names_source
from ctdkit.lake import kernels
from ctdkit.lake.bathymetry import Bathymetry
from ctdkit.profile import add_history, profile_arrays

__all__ = ["DESCRIPTORS", "lake_descriptors", "warn_if_salty"]

#: Output variables of :func:`lake_descriptors` with their units and meaning.
DESCRIPTORS = {
    "thermocline_depth": ("m", "Density-based thermocline depth (rLakeAnalyzer thermo.depth)"),
    "metalimnion_top": ("m", "Top of the metalimnion (rLakeAnalyzer meta.depths)"),
    "metalimnion_bottom": ("m", "Bottom of the metalimnion (rLakeAnalyzer meta.depths)"),
    "schmidt_stability": ("J m-2", "Schmidt stability (rLakeAnalyzer schmidt.stability)"),
    "center_buoyancy": ("m", "Centre of buoyancy (rLakeAnalyzer center.buoyancy)"),
    "max_buoyancy_frequency": ("s-2", "Largest squared buoyancy frequency N2 of the profile"),
}


@names_source
def lake_descriptors(
    ds: xr.Dataset,
    *,
    bathymetry: Bathymetry | None = None,
    variable: str = "temperature",
    seasonal: bool = True,
    mixed_cutoff: float = 1.0,
    slope: float = 0.1,
) -> xr.Dataset:
    """The rLakeAnalyzer descriptors of each profile of ``ds`` (Read et al. 2011).

    Parameters
    ----------
    ds : xarray.Dataset
        A cast, a ``cast`` stack or a thermistor chain (:func:`ctdkit.read_wtr`).
    bathymetry : Bathymetry, optional
        Hypsography (:func:`ctdkit.lake.read_bth`); without it there is no
        ``schmidt_stability``.
    variable : str, default "temperature"
        Water temperature variable [°C].
    seasonal : bool, default True
        Seasonal thermocline (rLakeAnalyzer's default) or the strongest gradient.
    mixed_cutoff : float, default 1.0
        Temperature range under which a profile is mixed (NaN descriptors) [°C].
    slope : float, default 0.1
        Metalimnion density-gradient threshold [kg m-3 m-1].

    Returns
    -------
    xarray.Dataset
        One value per profile of each of :data:`DESCRIPTORS` (CF units in the
        attributes), with ``time`` when ``ds`` has it, and a ``history`` line.

    Warns
    -----
    CtdkitWarning
        The median ``salinity`` of ``ds`` is above 1 (sea or brackish water): the
        descriptors use fresh-water density from temperature alone, so on a
        seawater cast they describe temperature, not the density structure
        (use :func:`ctdkit.ocean.derive` and :func:`ctdkit.ocean.mixed_layer`).

    Notes
    -----
    Every descriptor is the rLakeAnalyzer function of the same name
    (:mod:`ctdkit.lake.kernels`), applied to the valid levels of each profile.
    Density is fresh water's (:func:`ctdkit.lake.water_density`), as in
    rLakeAnalyzer: salinity is not used.

    Examples
    --------
    >>> import ctdkit
    >>> ds = ctdkit.make_profile(depth=[0.0, 2, 4, 6, 8], temperature=[22.0, 21.8, 15, 9, 8.8])
    >>> out = lake_descriptors(ds)
    >>> round(float(out["thermocline_depth"]), 2), round(float(out["metalimnion_bottom"]), 2)
    (3.35, 6.44)
    """
    t, z, tdims = profile_arrays(ds, variable)  # validated; depth broadcast to t
    warn_if_salty(
        ds,
        "the lake descriptors use fresh-water density from temperature alone (rLakeAnalyzer); "
        "for sea water use ctdkit derive / ctdkit.ocean.mixed_layer",
    )
    th = kernels.thermocline_depth(z, t, seasonal=seasonal, mixed_cutoff=mixed_cutoff)
    md = kernels.metalimnion_depths(z, t, slope=slope, seasonal=seasonal, mixed_cutoff=mixed_cutoff)
    values: dict[str, Any] = {
        "thermocline_depth": th,
        "metalimnion_top": md.top,
        "metalimnion_bottom": md.bottom,
        "center_buoyancy": kernels.center_buoyancy(z, t),
        "max_buoyancy_frequency": kernels.max_buoyancy_frequency(z, t),
    }
    if bathymetry is not None:
        values["schmidt_stability"] = kernels.schmidt_stability(
            z, t, bathymetry.depth, bathymetry.area
        )
    dims = tuple(tdims[:-1])
    out = xr.Dataset()
    for name in DESCRIPTORS:
        if name in values:
            units, long_name = DESCRIPTORS[name]
            out[name] = xr.DataArray(
                np.asarray(values[name], float),
                dims=dims,
                attrs={"units": units, "long_name": long_name},
            )
    out["thermocline_depth"].attrs["seasonal"] = int(seasonal)
    out["thermocline_depth"].attrs["mixed_cutoff_degC"] = mixed_cutoff
    out["metalimnion_top"].attrs["slope_kg_m-4"] = slope
    if "time" in ds.variables and set(ds["time"].dims) <= set(dims):
        out = out.assign_coords(time=ds["time"])
    out.attrs = {k: v for k, v in ds.attrs.items() if k != "history"}
    out.attrs["history"] = ds.attrs.get("history", "")
    return add_history(
        out,
        f"lake_descriptors: rLakeAnalyzer parity (seasonal={seasonal}, "
        f"mixed_cutoff={mixed_cutoff} degC, slope={slope} kg m-4"
        + (", with bathymetry)" if bathymetry is not None else ")"),
    )


def warn_if_salty(ds: xr.Dataset, what: str) -> None:
    """Warn, saying ``what``, when the median salinity of ``ds`` exceeds 1 (sea water).

    Parameters
    ----------
    ds : xarray.Dataset
        A profile; nothing happens without a ``salinity`` variable [PSS-78].
    what : str
        What treats the water as fresh, and what to use instead (the message).

    Warns
    -----
    CtdkitWarning
        Median salinity > 1, naming the file ``ds`` was read from.

    Examples
    --------
    >>> import warnings, ctdkit
    >>> ds = ctdkit.make_profile(depth=[0.0, 10.0], temperature=[15.0, 14.0], salinity=[35, 35])
    >>> with warnings.catch_warnings(record=True) as w:
    ...     warnings.simplefilter("always")
    ...     warn_if_salty(ds, "freshwater=True sets S_A = 0")
    >>> str(w[0].message)
    'median salinity 35, sea water: freshwater=True sets S_A = 0'
    """
    if "salinity" not in ds.variables:
        return
    s = np.asarray(ds["salinity"].values, float)
    if not np.isfinite(s).any():
        return
    median = float(np.nanmedian(s))
    if median > 1.0:
        import warnings

        from ctdkit.exceptions import CtdkitWarning

        source = ds.attrs.get("source_file")
        warnings.warn(
            f"{source + ': ' if source else ''}median salinity {median:.4g}, sea water: {what}",
            CtdkitWarning,
            stacklevel=3,
        )
