"""Time–depth (or cast–depth) section of a chain or cast stack, with thermocline and metalimnion."""

from __future__ import annotations

from typing import Any

import matplotlib.pyplot as plt
import numpy as np
import xarray as xr

from ctdkit._files import names_source
from ctdkit.exceptions import ProfileSchemaError

__all__ = ["plot_section"]


@names_source
def plot_section(
    ds: xr.Dataset,
    variable: str = "temperature",
    *,
    descriptors: xr.Dataset | None = None,
    thermocline: bool = True,
    metalimnion: bool = True,
    cmap: str = "RdYlBu_r",
    ax: Any = None,
    **lake_kwargs: Any,
) -> Any:
    """Draw ``variable`` as a time–depth section with the thermocline and metalimnion on it.

    Parameters
    ----------
    ds : xarray.Dataset
        A thermistor chain (:func:`ctdkit.read_wtr`) or a binned ``cast`` stack
        (dimension ``depth`` last).  The x axis is ``time`` when present, else
        the cast number.
    variable : str, default "temperature"
        The variable to colour [its units label the colour bar].
    descriptors : xarray.Dataset, optional
        Output of :func:`ctdkit.lake.lake_descriptors`; computed when None.
    thermocline, metalimnion : bool, default True
        Draw the density thermocline (black) and the metalimnion top/bottom
        (dashed white).
    cmap : str, default "RdYlBu_r"
        Colour map.
    ax : matplotlib.axes.Axes, optional
        Where to draw; a new figure if None.
    **lake_kwargs
        Passed to :func:`ctdkit.lake.lake_descriptors` (``seasonal``, ...).

    Returns
    -------
    matplotlib.axes.Axes

    Raises
    ------
    ValueError
        No ``depth`` dimension (raw casts: bin them first), or not 2-D.
    ProfileSchemaError
        No ``variable`` (a :class:`ValueError`); the message names the file
        ``ds`` was read from.

    Notes
    -----
    Descriptors follow rLakeAnalyzer (Read et al. 2011); mixed profiles have
    none, so the lines break there.

    Examples
    --------
    >>> import numpy as np, xarray as xr, ctdkit.plot
    >>> z = np.arange(0.0, 12.0)
    >>> t = 8 + 12 / (1 + np.exp(z - np.linspace(3, 7, 5)[:, None]))
    >>> ds = xr.Dataset({"temperature": (("cast", "depth"), t)}, coords={"depth": z})
    >>> ax = ctdkit.plot.plot_section(ds)
    >>> ax.get_ylabel()
    'depth [m]'
    """
    from ctdkit.lake import lake_descriptors

    if "depth" not in ds.dims:
        raise ValueError(
            "plot_section needs binned data with a 'depth' dimension (a chain or "
            "ctdkit.bin_average of the casts); found dimensions "
            f"{dict(ds.sizes)}"
        )
    if variable not in ds.data_vars:
        raise ProfileSchemaError(
            f"plot_section: no variable {variable!r}; found {sorted(map(str, ds.data_vars))}"
        )
    da = ds[variable].transpose(..., "depth")
    if da.ndim != 2:
        raise ValueError(f"plot_section needs 2-D (profile, depth) data; found {da.dims}")
    if ax is None:
        _, ax = plt.subplots(figsize=(9, 4))
    if "time" in ds.variables and ds["time"].dims == da.dims[:1]:
        x = ds["time"].values
        xlabel = "time"
    else:
        x = np.arange(da.shape[0])
        xlabel = str(da.dims[0])
    z = ds["depth"].values
    mesh = ax.pcolormesh(x, z, da.values.T, shading="nearest", cmap=cmap)
    unit = da.attrs.get("units", "")
    label = {"degree_Celsius": "°C"}.get(unit, unit)
    ax.figure.colorbar(mesh, ax=ax, label=f"{variable} [{label}]" if label else variable)
    if thermocline or metalimnion:
        out = descriptors if descriptors is not None else lake_descriptors(ds, **lake_kwargs)
        if thermocline:
            ax.plot(x, out["thermocline_depth"].values, "k-", lw=1.2, label="thermocline")
        if metalimnion:
            ax.plot(x, out["metalimnion_top"].values, "w--", lw=0.9, label="metalimnion top/bottom")
            ax.plot(x, out["metalimnion_bottom"].values, "w--", lw=0.9)
        ax.legend(loc="lower left", fontsize=8, framealpha=0.6)
    ax.set_ylim(z.max(), z.min())
    ax.set_ylabel("depth [m]")
    ax.set_xlabel(xlabel)
    return ax
