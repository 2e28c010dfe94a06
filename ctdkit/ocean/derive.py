"""TEOS-10 variables and mixed-layer depths added to a profile Dataset."""

from __future__ import annotations

from typing import Any, Literal

import numpy as np
import xarray as xr

from ctdkit._files import names_source
from ctdkit._validation import check_choice
from ctdkit.ocean import mld as _mld
from ctdkit.ocean import teos10
from ctdkit.profile import add_history, vertical_dim

__all__ = ["DERIVED", "LEG_SPAN", "derive", "mixed_layer"]

#: Vertical excursion [m] above which a raw cast's descent and ascent both count as legs.
LEG_SPAN = 2.0

#: Variables :func:`derive` adds, with their CF attributes.
DERIVED: dict[str, dict[str, str]] = {
    "practical_salinity": {
        "standard_name": "sea_water_practical_salinity",
        "long_name": "Practical salinity (PSS-78), gsw.SP_from_C",
        "units": "1",
    },
    "absolute_salinity": {
        "standard_name": "sea_water_absolute_salinity",
        "long_name": "Absolute Salinity (TEOS-10), gsw.SA_from_SP",
        "units": "g kg-1",
    },
    "conservative_temperature": {
        "standard_name": "sea_water_conservative_temperature",
        "long_name": "Conservative Temperature (TEOS-10), gsw.CT_from_t",
        "units": "degree_Celsius",
    },
    "sigma0": {
        "standard_name": "sea_water_sigma_theta",
        "long_name": "Potential density anomaly referenced to 0 dbar (TEOS-10), gsw.sigma0",
        "units": "kg m-3",
    },
    "density": {
        "standard_name": "sea_water_density",
        "long_name": "In-situ density (TEOS-10), gsw.rho",
        "units": "kg m-3",
    },
    "n_squared": {
        "standard_name": "square_of_brunt_vaisala_frequency_in_sea_water",
        "long_name": "Squared buoyancy frequency between levels, gsw.Nsquared",
        "units": "s-2",
    },
}


def _position(ds: xr.Dataset, name: str, given: float | None, like: xr.DataArray) -> Any:
    """Latitude/longitude: the argument, else a per-cast variable, else the attribute."""
    if given is not None:
        return float(given)
    if name in ds.variables and ds[name].ndim > 0:
        return np.asarray(ds[name].broadcast_like(like).transpose(*like.dims).values, float)
    value = ds[name].item() if name in ds.variables else ds.attrs.get(name)
    if value is None or not np.isfinite(float(value)):
        raise ValueError(
            f"derive needs the cast's {name} [{'°N' if name == 'latitude' else '°E'}] and the "
            f"Dataset has none (no {name!r} variable or attribute): pass {name}=... "
            f"(CLI: --{name}); ctdkit never assumes a position for TEOS-10 (a lake: "
            "freshwater=True, CLI --freshwater)"
        )
    return float(value)


@names_source
def derive(
    ds: xr.Dataset,
    *,
    latitude: float | None = None,
    longitude: float | None = None,
    freshwater: bool = False,
    salinity_from: Literal["auto", "salinity", "conductivity"] = "auto",
) -> xr.Dataset:
    """Add TEOS-10 variables: S_P (from C), S_A, Θ, σ0, in-situ ρ and N² between levels.

    Parameters
    ----------
    ds : xarray.Dataset
        A ctdkit profile (a cast or a ``cast`` stack) with ``temperature`` [°C],
        ``pressure`` [dbar] (or ``depth`` [m], converted with ``gsw.p_from_z``),
        and ``salinity`` [PSS-78] or ``conductivity`` (its ``units`` attribute is
        read: S m-1 from ctdkit's readers, or mS/cm).
    latitude, longitude : float, optional
        Position [°N], [°E]; by default the Dataset's ``latitude``/``longitude``
        (per-cast variables or attributes).  Required: a missing one is an error.
    freshwater : bool, default False
        A lake: S_A = 0 (no salinity or position needed), density from TEOS-10
        at S_A = 0 (:func:`ctdkit.ocean.freshwater_density`), no pressure effect
        in σ0.  The pressure is still used for in-situ density when present.
    salinity_from : {"auto", "salinity", "conductivity"}, default "auto"
        Source of practical salinity: the file's ``salinity``, or
        ``gsw.SP_from_C`` of ``conductivity`` (stored as ``practical_salinity``).
        ``"auto"`` takes ``salinity`` when present, else conductivity.

    Returns
    -------
    xarray.Dataset
        ``ds`` with ``absolute_salinity``, ``conservative_temperature``,
        ``sigma0``, ``density``, and ``n_squared`` on the dimension
        ``<vertical>_interface`` (with ``pressure_interface`` [dbar]);
        ``practical_salinity`` is added when computed from conductivity.  Each has CF
        attributes; ``history`` records the step and gsw's version.

    Raises
    ------
    ValueError
        A missing input, named: salinity/conductivity, pressure/depth,
        latitude/longitude; an unknown conductivity unit.

    Notes
    -----
    Every quantity is a ``gsw`` call (IOC, SCOR & IAPSO 2010, the TEOS-10
    manual): ``SP_from_C``, ``SA_from_SP``, ``CT_from_t``, ``sigma0``, ``rho``,
    ``Nsquared``.

    Examples
    --------
    >>> import ctdkit
    >>> ds = ctdkit.make_profile(
    ...     pressure=[0.0, 50.0, 100.0], temperature=[20.0, 15.0, 10.0],
    ...     salinity=[35.0, 35.0, 35.0], latitude=30.0)
    >>> ds.attrs["longitude"] = -30.0
    >>> out = derive(ds)
    >>> [round(float(v), 3) for v in out["sigma0"].values]
    [24.766, 25.977, 26.956]
    """
    import gsw

    if "temperature" not in ds:
        raise ValueError(f"derive needs 'temperature'; found {sorted(map(str, ds.data_vars))}")
    vdim = vertical_dim(ds)
    t_da = ds["temperature"].transpose(..., vdim)
    dims = t_da.dims
    t = np.asarray(t_da.values, float)
    steps = []

    def values(name: str) -> np.ndarray:
        return np.asarray(ds[name].broadcast_like(t_da).transpose(*dims).values, float)

    if "pressure" in ds.variables:
        p = values("pressure")
    elif "depth" in ds.variables:
        if freshwater:  # a lake: 1 m of fresh water is 0.98 dbar; gsw needs no latitude here
            p = values("depth") * 0.980665 * 999.97 / 1e3
            steps.append("pressure from depth (fresh water, rho g z)")
        else:
            lat = _position(ds, "latitude", latitude, t_da)
            p = np.asarray(gsw.p_from_z(-values("depth"), lat))
            steps.append("pressure from depth (gsw.p_from_z)")
    else:
        raise ValueError("derive needs 'pressure' [dbar] or 'depth' [m]; the Dataset has neither")
    out = ds.copy()
    if freshwater:
        from ctdkit.lake import warn_if_salty

        warn_if_salty(ds, "freshwater=True (--freshwater) sets S_A = 0 and ignores it")
        sa = np.zeros_like(t)
        steps.append("fresh water: SA = 0")
    else:
        check_choice(salinity_from, "salinity_from", ("auto", "salinity", "conductivity"))
        has_s, has_c = "salinity" in ds.variables, "conductivity" in ds.variables
        use_c = salinity_from == "conductivity" or (salinity_from == "auto" and not has_s)
        if use_c and has_c:
            units = ds["conductivity"].attrs.get("units")
            if units is None:
                raise ValueError(
                    "conductivity has no 'units' attribute; set it (e.g. 'S m-1' or 'mS/cm')"
                )
            sp = teos10.practical_salinity(values("conductivity"), t, p, units=units)
            attrs = DERIVED["practical_salinity"]
            out["practical_salinity"] = xr.DataArray(sp, dims=dims, attrs=attrs)
            steps.append(f"SP from conductivity [{units}] (gsw.SP_from_C)")
        elif has_s and salinity_from != "conductivity":
            sp = values("salinity")
            steps.append("SP from the salinity variable")
        else:
            want = (
                "'conductivity'"
                if salinity_from == "conductivity"
                else "'salinity' or 'conductivity'"
            )
            raise ValueError(
                f"derive needs {want} and the Dataset has none "
                f"(variables: {sorted(map(str, ds.data_vars))}); for a lake pass freshwater=True"
            )
        lat = _position(ds, "latitude", latitude, t_da)
        lon = _position(ds, "longitude", longitude, t_da)
        sa = teos10.absolute_salinity(sp, p, lon, lat)
        steps.append("SA (gsw.SA_from_SP with the cast's position)")
    ct = teos10.conservative_temperature(sa, t, p)
    new = {
        "absolute_salinity": sa,
        "conservative_temperature": ct,
        "sigma0": teos10.sigma0(sa, ct),
        "density": teos10.in_situ_density(sa, ct, p),
    }
    for name, arr in new.items():
        out[name] = xr.DataArray(np.asarray(arr, float), dims=dims, attrs=DERIVED[name])
    if t.shape[-1] > 1:
        comment = None
        try:
            lat_n2 = _position(ds, "latitude", latitude, t_da)
        except ValueError:
            if not freshwater:
                raise
            lat_n2, comment = 45.0, "gravity at 45°N (no latitude given): N2 within 0.6 %"
        n2, pm = teos10.n_squared(sa, ct, p, lat_n2)
        idims = (*dims[:-1], f"{vdim}_interface")
        out["n_squared"] = xr.DataArray(n2, dims=idims, attrs=dict(DERIVED["n_squared"]))
        if comment:
            out["n_squared"].attrs["comment"] = comment
        out["pressure_interface"] = xr.DataArray(
            pm,
            dims=idims,
            attrs={
                "standard_name": "sea_water_pressure",
                "long_name": "Pressure between levels (gsw.Nsquared's p_mid)",
                "units": "dbar",
            },
        )
        if vdim in ds.coords and ds[vdim].ndim == 1:  # binned data: the interface depths
            zc = np.asarray(ds[vdim].values, float)
            out = out.assign_coords(
                {
                    idims[-1]: (
                        idims[-1],
                        0.5 * (zc[1:] + zc[:-1]),
                        {
                            "standard_name": "depth",
                            "long_name": "Depth midway between levels (where N2 is)",
                            "units": "m",
                            "positive": "down",
                        },
                    )
                }
            )
    return add_history(
        out,
        f"derive: TEOS-10 with gsw {gsw.__version__}: "
        + "; ".join(steps)
        + "; CT, sigma0, rho, N2",
    )


@names_source
def mixed_layer(
    ds: xr.Dataset,
    *,
    criterion: Literal["density", "temperature"] = "density",
    threshold: float | None = None,
    reference_depth: float = 10.0,
    reference_tolerance: float = _mld.REFERENCE_TOLERANCE,
    **derive_kwargs: Any,
) -> xr.DataArray:
    """Mixed-layer depth of each cast by de Boyer Montégut et al. (2004)'s thresholds.

    Parameters
    ----------
    ds : xarray.Dataset
        A ctdkit profile with ``depth``; for ``criterion="density"`` also what
        :func:`derive` needs (or ``sigma0`` already).
    criterion : {"density", "temperature"}, default "density"
        Δσ0 = 0.03 kg m-3 or a temperature change ΔT = ±0.2 °C from 10 m.
    threshold : float, optional
        Override Δ (kg m-3 or °C).
    reference_depth : float, default 10.0
        z_ref [m].
    reference_tolerance : float, default 5.0
        When the first valid level is below z_ref by at most this [m], it
        serves as the reference (attribute ``reference_rule``).
    **derive_kwargs
        Passed to :func:`derive` (``latitude``, ``longitude``, ``freshwater``).

    Returns
    -------
    xarray.DataArray
        ``mixed_layer_depth`` [m] per cast, with the coordinate
        ``mld_reference_depth`` [m] (the depth that served as reference).

    Raises
    ------
    ValueError
        A raw cast holding both a down- and an up-leg (each over more than
        :data:`LEG_SPAN` m): the two legs' samples would be sorted together
        into one profile.  Pass one leg (:func:`ctdkit.select_leg`) or bin it.

    Examples
    --------
    >>> import ctdkit
    >>> z = np.arange(12.0, 200.0, 4.0)
    >>> ds = ctdkit.make_profile(depth=z, temperature=np.where(z < 50, 18.0, 18 - 0.05 * (z - 50)))
    >>> float(mixed_layer(ds, criterion="temperature"))
    54.0
    """
    check_choice(criterion, "criterion", ("density", "temperature"))
    vdim = vertical_dim(ds)
    if criterion == "density":
        src = ds if "sigma0" in ds else derive(ds, **derive_kwargs)
        var, thr = "sigma0", 0.03 if threshold is None else threshold
    else:
        src, var, thr = ds, "temperature", 0.2 if threshold is None else threshold
    da = src[var].transpose(..., vdim)
    depth = src["depth"] if "depth" in src.variables else None
    if depth is None:
        raise ValueError("mixed_layer needs 'depth' [m]")
    z = np.asarray(depth.broadcast_like(da).transpose(*da.dims).values, float)
    if vdim != "depth":
        _refuse_two_legs(z)
    res = _mld.mld_threshold(
        z,
        da.values,
        threshold=thr,
        reference_depth=reference_depth,
        reference_tolerance=reference_tolerance,
        absolute=criterion == "temperature",
    )
    dims = da.dims[:-1]
    unit = "kg m-3" if criterion == "density" else "degC"
    quantity = "delta sigma0" if criterion == "density" else "|delta T|"
    return xr.DataArray(
        res.depth,
        dims=dims,
        name="mixed_layer_depth",
        coords={"mld_reference_depth": (dims, res.reference_depth, {"units": "m"})},
        attrs={
            "units": "m",
            "long_name": f"Mixed-layer depth ({criterion} threshold, de Boyer Montégut 2004)",
            "criterion": f"{quantity} >= {thr} {unit} from {reference_depth} m",
            "reference_rule": (
                f"value interpolated at {reference_depth} m; when the first valid level is deeper "
                f"by at most {reference_tolerance} m that level is the reference "
                "(mld_reference_depth), else NaN"
            ),
            "n_shallow_reference": int(np.sum(res.shallow_reference)),
        },
    )


def _refuse_two_legs(z: np.ndarray) -> None:
    """Raise if a raw profile (vertical axis last) goes down and back up by > LEG_SPAN m."""
    rows = z.reshape(-1, z.shape[-1]) if z.ndim else z.reshape(1, 1)
    for i, row in enumerate(rows):
        row = row[np.isfinite(row)]
        if row.size < 3:
            continue
        k = int(np.argmax(row))
        down, up = row[k] - row[: k + 1].min(), row[k] - row[k:].min()
        if down > LEG_SPAN and up > LEG_SPAN:
            where = f"profile {i}: " if rows.shape[0] > 1 else ""
            raise ValueError(
                f"mixed_layer: {where}the raw cast goes down {down:.1f} m and back up "
                f"{up:.1f} m (two legs); pass one leg (ctdkit.select_leg(ds, 'down')) or "
                "bin it, else both legs' samples are sorted into one profile"
            )
