"""Canonical variable names of the ctdkit data model, with their CF attributes.

Every loader maps the columns it finds onto these names; every later module
looks variables up by these names only.  Secondary sensors get the suffix
``_2`` (``temperature_2``, ``conductivity_2``, ``salinity_2``).
"""

from __future__ import annotations

from types import MappingProxyType

__all__ = [
    "SAMPLE_DIM",
    "CAST_DIM",
    "DEPTH_DIM",
    "TIME_DIM",
    "VARIABLES",
    "ARGO_GOOD_FLAGS",
    "cf_attrs",
]

#: Dimension of raw samples in one cast (the vertical axis of unbinned data).
SAMPLE_DIM = "sample"
#: Dimension of bin-averaged data: bin centres [m, positive down].
DEPTH_DIM = "depth"
#: Dimension along which several casts are stacked.
CAST_DIM = "cast"
#: Dimension of a moored time series (one instrument at one nominal depth).
TIME_DIM = "time"
#: Argo QC flags whose values are used (0 no QC, 1 good, 2 probably good, 5 changed, 8 estimated).
#: Here, beside the other data conventions, so that the QC layer and the readers share it
#: without importing each other; :mod:`ctdkit.io.netcdf` re-exports it.
ARGO_GOOD_FLAGS = (0, 1, 2, 5, 8)

_BASE = {
    "temperature": {
        "standard_name": "sea_water_temperature",
        "long_name": "In-situ temperature (ITS-90)",
        "units": "degree_Celsius",
    },
    "depth": {
        "standard_name": "depth",
        "long_name": "Depth below the surface",
        "units": "m",
        "positive": "down",
    },
    "pressure": {
        "standard_name": "sea_water_pressure",
        "long_name": "Sea pressure (absolute minus 10.1325 dbar)",
        "units": "dbar",
    },
    "conductivity": {
        "standard_name": "sea_water_electrical_conductivity",
        "long_name": "Conductivity",
        "units": "S m-1",
    },
    "salinity": {
        "standard_name": "sea_water_practical_salinity",
        "long_name": "Practical salinity (PSS-78)",
        "units": "1",
    },
    "time": {
        "standard_name": "time",
        "long_name": "Time of the sample",
    },
    "flag": {
        "long_name": "Instrument flag as written by the instrument software",
        "units": "1",
    },
}

_SECONDARY = {
    f"{name}_2": {**attrs, "long_name": attrs["long_name"] + ", secondary sensor"}
    for name, attrs in _BASE.items()
    if name in ("temperature", "conductivity", "salinity")
}

#: Read-only mapping: canonical name -> CF attributes.
VARIABLES = MappingProxyType({**_BASE, **_SECONDARY})


def cf_attrs(name: str) -> dict[str, str]:
    """Return a copy of the CF attributes of canonical variable ``name``.

    Parameters
    ----------
    name : str
        A canonical variable name (see :data:`VARIABLES`).

    Returns
    -------
    dict
        ``standard_name``, ``long_name`` and ``units`` where defined; empty for
        a name that is not canonical.

    Examples
    --------
    >>> cf_attrs("temperature")["units"]
    'degree_Celsius'
    """
    return dict(VARIABLES.get(name, {}))
