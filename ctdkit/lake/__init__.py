"""Lake physics: rLakeAnalyzer's descriptors (Read et al. 2011) on profiles, casts and chains."""

from __future__ import annotations

from ctdkit.lake.bathymetry import Bathymetry, read_bth
from ctdkit.lake.dataset import DESCRIPTORS, lake_descriptors, warn_if_salty
from ctdkit.lake.kernels import (
    MetalimnionDepths,
    buoyancy_frequency,
    center_buoyancy,
    max_buoyancy_frequency,
    metalimnion_depths,
    schmidt_stability,
    thermocline_depth,
    thermocline_index,
    water_density,
)

__all__ = [
    "Bathymetry",
    "DESCRIPTORS",
    "lake_descriptors",
    "read_bth",
    "MetalimnionDepths",
    "buoyancy_frequency",
    "center_buoyancy",
    "max_buoyancy_frequency",
    "metalimnion_depths",
    "schmidt_stability",
    "thermocline_depth",
    "thermocline_index",
    "water_density",
    "warn_if_salty",
]
