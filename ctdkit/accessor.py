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

    def prepare(self, **kwargs: Any) -> xr.Dataset:
        """Raw-cast preparation (flags only); see :func:`ctdkit.prepare`."""
        from ctdkit.qc.prepare import prepare

        return prepare(self._ds, **kwargs)

    # -- gradients and thermocline -------------------------------------------------------
    def gradient(self, method: str = "auto", **kwargs: Any) -> xr.Dataset:
        """Vertical gradient −dT/dz; see :func:`ctdkit.vertical_gradient`."""
        from ctdkit.gradient.dataset import vertical_gradient

        return vertical_gradient(self._ds, method, **kwargs)  # type: ignore[arg-type]

    # -- issue #17: TEOS-10, lake descriptors, MLD variants, and the rest of the library --

    def derive(self, **kwargs: Any) -> xr.Dataset:
        """TEOS-10 variables (S_A, Θ, σ0, ρ, N²); see :func:`ctdkit.ocean.derive`."""
        from ctdkit.ocean import derive

        return derive(self._ds, **kwargs)

    def mixed_layer_depth(self, criterion: str = "temperature", **kwargs: Any) -> xr.DataArray:
        """Threshold MLD (temperature or density); see :func:`ctdkit.ocean.mixed_layer`."""
        from ctdkit.ocean import mixed_layer

        return mixed_layer(self._ds, criterion=criterion, **kwargs)  # type: ignore[arg-type]

    def thermocline_depth(
        self, method: str = "gradient", variable: str = "temperature", **kwargs: Any
    ) -> xr.DataArray:
        """Thermocline depth per cast [m].

        ``method="gradient"``: the temperature gradient (:func:`ctdkit.thermocline_depth`);
        ``method="density"``: rLakeAnalyzer's density thermocline
        (:func:`ctdkit.lake.thermocline_depth`, keywords ``seasonal``, ``mixed_cutoff``).
        """
        from ctdkit._validation import check_choice
        from ctdkit.lake import thermocline_depth as density_thermocline
        from ctdkit.profile import profile_arrays, vertical_dim
        from ctdkit.thermocline import thermocline_depth as gradient_thermocline

        check_choice(method, "method", ("gradient", "density"))
        t, z, _ = profile_arrays(self._ds, variable)
        if method == "density":
            value = density_thermocline(z, t, **kwargs)
        else:
            value = gradient_thermocline(z, t, **kwargs)[0]
        vdim = vertical_dim(self._ds)
        dims = [d for d in self._ds[variable].transpose(..., vdim).dims if d != vdim]
        return xr.DataArray(
            value,
            dims=dims,
            name="thermocline_depth",
            attrs={"units": "m", "method": method},
        )

    def lake_descriptors(self, **kwargs: Any) -> xr.Dataset:
        """The rLakeAnalyzer descriptors per profile; see :func:`ctdkit.lake.lake_descriptors`."""
        from ctdkit.lake import lake_descriptors

        return lake_descriptors(self._ds, **kwargs)

    def metalimnion_depths(self, **kwargs: Any) -> xr.Dataset:
        """Metalimnion ``metalimnion_top`` / ``metalimnion_bottom`` [m] per profile."""
        out = self.lake_descriptors(**kwargs)
        return out[["metalimnion_top", "metalimnion_bottom"]]

    def schmidt_stability(self, bathymetry: Any, **kwargs: Any) -> xr.DataArray:
        """Schmidt stability [J m-2] with a :class:`ctdkit.lake.Bathymetry`."""
        return self.lake_descriptors(bathymetry=bathymetry, **kwargs)["schmidt_stability"]

    def center_buoyancy(self, **kwargs: Any) -> xr.DataArray:
        """Centre of buoyancy [m] per profile (rLakeAnalyzer ``center.buoyancy``)."""
        return self.lake_descriptors(**kwargs)["center_buoyancy"]

    def fit_thermocline(self, **kwargs: Any) -> ThermoclineFit:
        """Fit a thermocline model; see :func:`ctdkit.fit_thermocline`."""
        from ctdkit.fit import fit_thermocline

        return fit_thermocline(self._ds, **kwargs)

    def replay(self, config: Any = None, **kwargs: Any) -> Any:
        """ESC replay of thermocline tracking in this cast; see :func:`ctdkit.replay`."""
        from ctdkit.esc import replay

        return replay(self._ds, config, **kwargs)
