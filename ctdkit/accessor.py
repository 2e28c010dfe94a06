"""The ``ds.ctd`` accessor: thin delegation to ctdkit's Dataset functions.

Importing :mod:`ctdkit` registers it (as soon as xarray is imported).  Each
method calls the Dataset function of the same concept with ``ds`` first; the
functions are imported on first call, so registering the accessor stays cheap.
Other topics add their methods here, in the same one-line form.

Examples
--------
>>> import ctdkit
>>> ds = ctdkit.make_profile(depth=[0.0, 0.1, 0.2], temperature=[10.0, 19.0, 10.0])
>>> ds.ctd.despike().ctd.clean()["temperature"].values
array([10., nan, 10.])
"""

from __future__ import annotations

import os
from typing import TYPE_CHECKING, Any

import xarray as xr

if TYPE_CHECKING:
    from ctdkit.fit import ThermoclineFit

__all__ = ["CtdAccessor"]


@xr.register_dataset_accessor("ctd")
class CtdAccessor:
    """ctdkit methods on an :class:`xarray.Dataset` (``ds.ctd.<method>``)."""

    def __init__(self, ds: xr.Dataset) -> None:
        self._ds = ds

    # -- profiles ------------------------------------------------------------------------
    def validate(self, **kwargs: Any) -> xr.Dataset:
        """Check the data model; see :func:`ctdkit.validate_profile`."""
        from ctdkit.profile import validate_profile

        return validate_profile(self._ds, **kwargs)

    def split_legs(self, **kwargs: Any) -> xr.Dataset:
        """Label down- and up-legs; see :func:`ctdkit.split_legs`."""
        from ctdkit.profile import split_legs

        return split_legs(self._ds, **kwargs)

    def select_leg(self, leg: str | int = "down", **kwargs: Any) -> xr.Dataset:
        """One leg of a raw cast; see :func:`ctdkit.select_leg`."""
        from ctdkit.profile import select_leg

        return select_leg(self._ds, leg, **kwargs)  # type: ignore[arg-type]

    def bin_average(self, spacing: float = 1.0, **kwargs: Any) -> xr.Dataset:
        """Average onto a regular depth grid; see :func:`ctdkit.bin_average`."""
        from ctdkit.profile import bin_average

        return bin_average(self._ds, spacing, **kwargs)

    def write_netcdf(self, path: str | os.PathLike[str]) -> None:
        """Write CF netCDF; see :func:`ctdkit.write_netcdf`."""
        from ctdkit.io import write_netcdf

        write_netcdf(self._ds, path)

    # -- quality control -----------------------------------------------------------------
    def despike(self, variable: str = "temperature", **kwargs: Any) -> xr.Dataset:
        """Thesis despike rule; see :func:`ctdkit.despike`."""
        from ctdkit.qc.dataset import despike

        return despike(self._ds, variable, **kwargs)

    def wild_edit(self, variable: str = "temperature", **kwargs: Any) -> xr.Dataset:
        """Sea-Bird Wild Edit; see :func:`ctdkit.wild_edit`."""
        from ctdkit.qc.dataset import wild_edit

        return wild_edit(self._ds, variable, **kwargs)

    def median_mad(self, variable: str = "temperature", **kwargs: Any) -> xr.Dataset:
        """Running median / MAD filter; see :func:`ctdkit.median_mad`."""
        from ctdkit.qc.dataset import median_mad

        return median_mad(self._ds, variable, **kwargs)

    def stuck_value(self, variable: str = "temperature", **kwargs: Any) -> xr.Dataset:
        """Flag runs of a repeated value; see :func:`ctdkit.stuck_value`."""
        from ctdkit.qc.dataset import stuck_value

        return stuck_value(self._ds, variable, **kwargs)

    def clean(self, variable: str = "temperature", **kwargs: Any) -> xr.Dataset:
        """Flagged samples masked; see :func:`ctdkit.clean`."""
        from ctdkit.qc.dataset import clean

        return clean(self._ds, variable, **kwargs)

    def apply_flags(self, variable: str = "temperature") -> xr.Dataset:
        """Mask samples by ctdkit's and Argo's flags; see :func:`ctdkit.qc.apply_flags`."""
        from ctdkit.qc.dataset import apply_flags

        return apply_flags(self._ds, variable)

    def qc_summary(self, variable: str = "temperature") -> dict[str, Any]:
        """Counts per flag reason; see :func:`ctdkit.qc_summary`."""
        from ctdkit.qc.dataset import qc_summary

        return qc_summary(self._ds, variable)

    # -- gradients and thermocline -------------------------------------------------------
    def gradient(self, method: str = "diff", **kwargs: Any) -> xr.Dataset:
        """Vertical gradient −dT/dz; see :func:`ctdkit.vertical_gradient`."""
        from ctdkit.gradient.dataset import vertical_gradient

        return vertical_gradient(self._ds, method, **kwargs)  # type: ignore[arg-type]

    def fit_thermocline(self, **kwargs: Any) -> ThermoclineFit:
        """Fit a thermocline model; see :func:`ctdkit.fit_thermocline`."""
        from ctdkit.fit import fit_thermocline

        return fit_thermocline(self._ds, **kwargs)
