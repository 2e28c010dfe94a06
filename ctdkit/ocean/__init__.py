"""Oceanographic quantities: TEOS-10 variables through gsw and threshold mixed-layer depths."""

from __future__ import annotations

from ctdkit.ocean.derive import DERIVED, LEG_SPAN, derive, mixed_layer
from ctdkit.ocean.mld import MixedLayerDepth, mld_density, mld_temperature, mld_threshold
from ctdkit.ocean.teos10 import (
    CONDUCTIVITY_UNITS,
    absolute_salinity,
    conductivity_to_ms_cm,
    conservative_temperature,
    freshwater_density,
    in_situ_density,
    n_squared,
    practical_salinity,
    sigma0,
)

__all__ = [
    "CONDUCTIVITY_UNITS",
    "DERIVED",
    "LEG_SPAN",
    "MixedLayerDepth",
    "absolute_salinity",
    "conductivity_to_ms_cm",
    "conservative_temperature",
    "derive",
    "freshwater_density",
    "in_situ_density",
    "mixed_layer",
    "mld_density",
    "mld_temperature",
    "mld_threshold",
    "n_squared",
    "practical_salinity",
    "sigma0",
]
