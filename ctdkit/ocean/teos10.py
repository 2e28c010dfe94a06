"""TEOS-10 derived variables through ``gsw`` (arrays in, arrays out; vertical axis last).

Thin wrappers of the GSW-Python toolbox: ctdkit never re-implements the TEOS-10
equations.  ``gsw`` is imported inside each function (``import ctdkit`` stays fast).

References
----------
IOC, SCOR and IAPSO (2010). *The international thermodynamic equation of seawater –
2010: Calculation and use of thermodynamic properties.* Intergovernmental
Oceanographic Commission, Manuals and Guides No. 56, UNESCO.  https://www.teos-10.org
"""

from __future__ import annotations

from typing import Literal

import numpy as np

from ctdkit._typing import ArrayLike, FloatArray
from ctdkit._validation import as_float_array, check_choice

__all__ = [
    "CONDUCTIVITY_UNITS",
    "FreshwaterMethod",
    "absolute_salinity",
    "conductivity_to_ms_cm",
    "conservative_temperature",
    "freshwater_density",
    "in_situ_density",
    "n_squared",
    "practical_salinity",
    "sigma0",
]

#: Conductivity unit spellings ctdkit accepts, with the factor to mS/cm (gsw's unit).
CONDUCTIVITY_UNITS = {
    "S m-1": 10.0,
    "S/m": 10.0,
    "mS cm-1": 1.0,
    "mS/cm": 1.0,
    "mmho/cm": 1.0,
    "mmho cm-1": 1.0,
    "uS cm-1": 1e-3,
    "uS/cm": 1e-3,
    "µS/cm": 1e-3,
    "µS cm-1": 1e-3,
}

FreshwaterMethod = Literal["teos10", "martin_mccutcheon"]


def conductivity_to_ms_cm(conductivity: ArrayLike, units: str) -> FloatArray:
    """Conductivity in mS/cm from ``units`` (one of :data:`CONDUCTIVITY_UNITS`).

    Parameters
    ----------
    conductivity : array_like
        Conductivity in ``units``.
    units : str
        Its unit, e.g. ``"S m-1"`` (ctdkit's canonical unit) or ``"mS/cm"``.

    Returns
    -------
    numpy.ndarray
        Conductivity [mS cm-1].

    Raises
    ------
    ValueError
        For a unit ctdkit does not know.

    Examples
    --------
    >>> float(conductivity_to_ms_cm(4.2914, "S m-1"))
    42.914
    """
    key = str(units).strip()
    if key not in CONDUCTIVITY_UNITS:
        raise ValueError(
            f"conductivity units {units!r} not understood; expected one of "
            f"{sorted(CONDUCTIVITY_UNITS)}"
        )
    return as_float_array(conductivity, "conductivity") * CONDUCTIVITY_UNITS[key]


def practical_salinity(
    conductivity: ArrayLike, temperature: ArrayLike, pressure: ArrayLike, *, units: str = "S m-1"
) -> FloatArray:
    """Practical salinity (PSS-78) from conductivity, ``gsw.SP_from_C``.

    Parameters
    ----------
    conductivity : array_like
        Conductivity in ``units``.
    temperature : array_like
        In-situ temperature [°C, ITS-90].
    pressure : array_like
        Sea pressure [dbar].
    units : str, default "S m-1"
        Conductivity unit (:data:`CONDUCTIVITY_UNITS`); ctdkit's readers store S m-1.

    Returns
    -------
    numpy.ndarray
        Practical salinity [PSS-78, unitless].

    Notes
    -----
    PSS-78 as coded in GSW (IOC et al. 2010, appendix E); its definition
    C(35, 15 °C IPTS-68, 0) = 42.914 mS/cm gives S_P = 35 (T90 = T68 / 1.00024).

    Examples
    --------
    >>> round(float(practical_salinity(4.2914, 15.0 / 1.00024, 0.0)), 4)
    35.0
    """
    import gsw

    c = conductivity_to_ms_cm(conductivity, units)
    return np.asarray(gsw.SP_from_C(c, as_float_array(temperature, "temperature"), pressure))


def absolute_salinity(
    practical: ArrayLike, pressure: ArrayLike, longitude: ArrayLike, latitude: ArrayLike
) -> FloatArray:
    """Absolute Salinity S_A from practical salinity and position, ``gsw.SA_from_SP``.

    Parameters
    ----------
    practical : array_like
        Practical salinity [PSS-78].
    pressure : array_like
        Sea pressure [dbar].
    longitude, latitude : array_like
        Position of the cast [°E], [°N] (the Absolute Salinity Anomaly depends on it).

    Returns
    -------
    numpy.ndarray
        Absolute Salinity [g kg-1].

    Examples
    --------
    >>> round(float(absolute_salinity(35.0, 0.0, -30.0, 30.0)), 3)
    35.166
    """
    import gsw

    return np.asarray(gsw.SA_from_SP(practical, pressure, longitude, latitude))


def conservative_temperature(
    absolute: ArrayLike, temperature: ArrayLike, pressure: ArrayLike
) -> FloatArray:
    """Conservative Temperature Θ, ``gsw.CT_from_t``.

    Parameters
    ----------
    absolute : array_like
        Absolute Salinity [g kg-1].
    temperature : array_like
        In-situ temperature [°C, ITS-90].
    pressure : array_like
        Sea pressure [dbar].

    Returns
    -------
    numpy.ndarray
        Conservative Temperature [°C].

    Examples
    --------
    >>> round(float(conservative_temperature(35.0, 10.0, 1000.0)), 4)
    9.8723
    """
    import gsw

    return np.asarray(gsw.CT_from_t(absolute, temperature, pressure))


def sigma0(absolute: ArrayLike, conservative: ArrayLike) -> FloatArray:
    """Potential density anomaly σ0 referenced to 0 dbar, ``gsw.sigma0``.

    Parameters
    ----------
    absolute : array_like
        Absolute Salinity [g kg-1].
    conservative : array_like
        Conservative Temperature [°C].

    Returns
    -------
    numpy.ndarray
        σ0 = ρ(S_A, Θ, 0) − 1000 [kg m-3].

    Examples
    --------
    >>> round(float(sigma0(35.0, 10.0)), 3)
    26.825
    """
    import gsw

    return np.asarray(gsw.sigma0(absolute, conservative))


def in_situ_density(
    absolute: ArrayLike, conservative: ArrayLike, pressure: ArrayLike
) -> FloatArray:
    """In-situ density ρ, ``gsw.rho``.

    Parameters
    ----------
    absolute : array_like
        Absolute Salinity [g kg-1].
    conservative : array_like
        Conservative Temperature [°C].
    pressure : array_like
        Sea pressure [dbar].

    Returns
    -------
    numpy.ndarray
        In-situ density [kg m-3].

    Examples
    --------
    >>> round(float(in_situ_density(35.0, 10.0, 1000.0)), 3)
    1031.281
    """
    import gsw

    return np.asarray(gsw.rho(absolute, conservative, pressure))


def n_squared(
    absolute: ArrayLike, conservative: ArrayLike, pressure: ArrayLike, latitude: ArrayLike
) -> tuple[FloatArray, FloatArray]:
    r"""Squared buoyancy frequency between levels, ``gsw.Nsquared`` along the last axis.

    Parameters
    ----------
    absolute : array_like
        Absolute Salinity [g kg-1], shape ``(..., n_levels)``.
    conservative : array_like
        Conservative Temperature [°C], same shape.
    pressure : array_like
        Sea pressure [dbar], same shape (or broadcastable).
    latitude : array_like
        Latitude [°N] (gravity), broadcastable.

    Returns
    -------
    n2 : numpy.ndarray
        N² [s-2], shape ``(..., n_levels - 1)``; NaN next to a NaN level.
    p_mid : numpy.ndarray
        Mid pressures of the intervals [dbar].

    Notes
    -----
    :math:`N^2 = g^2 \rho (\beta \Delta S_A - \alpha \Delta\Theta)/\Delta p`
    at the mid pressure (IOC et al. 2010, eq. 3.10.2).

    Examples
    --------
    >>> n2, pm = n_squared([35.0, 35.0], [20.0, 10.0], [0.0, 100.0], 0.0)
    >>> bool(n2[0] > 0), float(pm[0])
    (True, 50.0)
    """
    import gsw

    sa, ct = np.asarray(absolute, float), np.asarray(conservative, float)
    p = np.broadcast_to(np.asarray(pressure, float), sa.shape)
    lat = np.broadcast_to(np.asarray(latitude, float), sa.shape)
    with np.errstate(divide="ignore", invalid="ignore"):  # repeated pressures: inf/NaN
        n2, pm = gsw.Nsquared(sa, ct, p, lat, axis=-1)
    return np.asarray(n2), np.asarray(pm)


def freshwater_density(
    temperature: ArrayLike,
    pressure: ArrayLike = 0.0,
    *,
    method: FreshwaterMethod = "teos10",
) -> FloatArray:
    """Density of fresh water: TEOS-10 with S_A = 0, or rLakeAnalyzer's equation.

    Parameters
    ----------
    temperature : array_like
        Water temperature [°C]; for ``"teos10"`` it is taken as in-situ.
    pressure : array_like, default 0.0
        Sea pressure [dbar] (``"teos10"`` only; rLakeAnalyzer ignores pressure).
    method : {"teos10", "martin_mccutcheon"}, default "teos10"
        ``"teos10"``: ``gsw.rho(0, CT_from_t(0, T, p), p)``.
        ``"martin_mccutcheon"``: :func:`ctdkit.lake.water_density`, the equation
        of rLakeAnalyzer's ``water.density`` (Martin & McCutcheon 1999).

    Returns
    -------
    numpy.ndarray
        Density [kg m-3].

    Notes
    -----
    TEOS-10 is the default here because it is the international standard and
    consistent with the rest of :func:`ctdkit.ocean.derive`; the lake
    descriptors of :mod:`ctdkit.lake` use Martin & McCutcheon, as
    rLakeAnalyzer does, so that they match it.  At 0 dbar the two differ by an
    almost constant 0.023–0.028 kg m-3 over 0–30 °C (M&M denser); both have
    their maximum near 4 °C.

    Examples
    --------
    >>> round(float(freshwater_density(4.0)), 3)
    999.975
    >>> round(float(freshwater_density(4.0, method="martin_mccutcheon")), 3)
    1000.0
    """
    check_choice(method, "method", ("teos10", "martin_mccutcheon"))
    t = as_float_array(temperature, "temperature")
    if method == "martin_mccutcheon":
        from ctdkit.lake.kernels import water_density

        return water_density(t)
    import gsw

    p = np.asarray(pressure, float)
    return np.asarray(gsw.rho(0.0, gsw.CT_from_t(0.0, t, p), p))
