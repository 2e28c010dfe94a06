"""The ``ds.ctd`` accessor: thin delegation to ctdkit's Dataset functions.

Importing :mod:`ctdkit` registers it.  Other topics add their methods here.

Examples
--------
>>> import ctdkit
>>> ds = ctdkit.make_profile(depth=[0.0, 0.1, 0.2], temperature=[10.0, 19.0, 10.0])
>>> ds.ctd.despike().ctd.clean()["temperature"].values
array([10., nan, 10.])
"""

from __future__ import annotations

from typing import Any

import xarray as xr

from ctdkit import processing

__all__ = ["CtdAccessor"]


@xr.register_dataset_accessor("ctd")
class CtdAccessor:
    """ctdkit methods on an :class:`xarray.Dataset` (``ds.ctd.<method>``)."""

    def __init__(self, ds: xr.Dataset) -> None:
        self._ds = ds

    def despike(self, variable: str = "temperature", **kwargs: Any) -> xr.Dataset:
        """Thesis despike rule; see :func:`ctdkit.despike`."""
        return processing.despike(self._ds, variable, **kwargs)

    def wild_edit(self, variable: str = "temperature", **kwargs: Any) -> xr.Dataset:
        """Sea-Bird Wild Edit; see :func:`ctdkit.wild_edit`."""
        return processing.wild_edit(self._ds, variable, **kwargs)

    def median_mad(self, variable: str = "temperature", **kwargs: Any) -> xr.Dataset:
        """Running median / MAD filter; see :func:`ctdkit.median_mad`."""
        return processing.median_mad(self._ds, variable, **kwargs)

    def clean(self, variable: str = "temperature", **kwargs: Any) -> xr.Dataset:
        """Flagged samples masked; see :func:`ctdkit.clean`."""
        return processing.clean(self._ds, variable, **kwargs)

    def qc_summary(self, variable: str = "temperature") -> dict[str, Any]:
        """Counts per flag reason; see :func:`ctdkit.qc_summary`."""
        return processing.qc_summary(self._ds, variable)

    def prepare(self, **kwargs: Any) -> xr.Dataset:
        """Raw-cast preparation (flags only); see :func:`ctdkit.prepare`."""
        from ctdkit.qc.prepare import prepare

        return prepare(self._ds, **kwargs)

    def gradient(self, method: str = "auto", **kwargs: Any) -> xr.Dataset:
        """Vertical gradient −dT/dz; see :func:`ctdkit.vertical_gradient`."""
        return processing.vertical_gradient(self._ds, method, **kwargs)  # type: ignore[arg-type]
