"""ctdkit: CTD profiles to thermocline knowledge, and ESC replay of thermocline tracking.

The public API is re-exported here; :mod:`ctdkit.plot` is imported explicitly.
"""

from __future__ import annotations

from ctdkit import accessor as _accessor  # noqa: F401  (registers ds.ctd)
from ctdkit import datasets, gradient, qc
from ctdkit.binning import bin_average_array
from ctdkit.exceptions import (
    CtdkitError,
    CtdkitWarning,
    FileFormatError,
    ProfileSchemaError,
)
from ctdkit.fit import ThermoclineFit, fit_thermocline
from ctdkit.gradient import (
    GradientResult,
    bin_gradient,
    first_difference,
    moving_average_gradient,
)
from ctdkit.io import read, read_cnv, read_csv, read_edf, read_netcdf, read_wtr, write_netcdf
from ctdkit.legs import find_legs
from ctdkit.processing import (
    clean,
    despike,
    median_mad,
    qc_summary,
    stuck_value,
    vertical_gradient,
    wild_edit,
)
from ctdkit.profile import (
    bin_average,
    depth_to_pressure,
    make_profile,
    pressure_to_depth,
    select_leg,
    split_legs,
    stack_casts,
    validate_profile,
)
from ctdkit.qc import (
    FLAG_BITS,
    QCResult,
    despike_array,
    median_mad_array,
    stuck_value_array,
    wild_edit_array,
)
from ctdkit.slopes import (
    SlopeResult,
    VehicleRecord,
    array_slopes,
    fit_sensor_slopes,
    sensor_offsets,
    simulate_vehicle,
)
from ctdkit.spacing import (
    GaussianNoise,
    GradientNoise,
    OffsetNoise,
    SensorCountResult,
    SpacingResult,
    sensor_count_error,
    spacing_error,
)
from ctdkit.thermocline import mixed_layer_depth, thermocline_depth
from ctdkit.trackers import (
    AverageGradientBandTracker,
    GradientThresholdTracker,
    NewtonESC,
    PeakGradientTracker,
    ProfiledNewtonESC,
    Tracker,
)

__version__ = "0.1.0"

__all__ = [
    "array_slopes",
    "AverageGradientBandTracker",
    "batch_replay",
    "bin_average",
    "bin_average_array",
    "bin_gradient",
    "clean",
    "compare",
    "compare_suite",
    "compare_trackers",
    "Comparison",
    "CtdkitError",
    "CtdkitWarning",
    "datasets",
    "depth_to_pressure",
    "despike",
    "despike_array",
    "ESCConfig",
    "ESCController",
    "ESCMetrics",
    "FileFormatError",
    "find_legs",
    "first_difference",
    "fit_sensor_slopes",
    "fit_thermocline",
    "FLAG_BITS",
    "GaussianNoise",
    "gradient",
    "GradientNoise",
    "GradientResult",
    "GradientThresholdTracker",
    "make_profile",
    "make_tracker",
    "median_mad",
    "median_mad_array",
    "mixed_layer_depth",
    "moving_average_gradient",
    "NewtonESC",
    "OffsetNoise",
    "PeakGradientTracker",
    "pressure_to_depth",
    "ProfiledNewtonESC",
    "ProfileSchemaError",
    "qc",
    "qc_summary",
    "QCResult",
    "read",
    "read_cnv",
    "read_csv",
    "read_edf",
    "read_netcdf",
    "read_wtr",
    "replay",
    "ReplayResult",
    "select_leg",
    "sensor_count_error",
    "sensor_offsets",
    "SensorCountResult",
    "simulate_vehicle",
    "SlopeResult",
    "spacing_error",
    "SpacingResult",
    "split_legs",
    "stack_casts",
    "stuck_value",
    "stuck_value_array",
    "thermocline_depth",
    "ThermoclineFit",
    "ThesisESC",
    "track",
    "Tracker",
    "TrackMetrics",
    "TrackResult",
    "validate_profile",
    "VehicleRecord",
    "vertical_gradient",
    "wild_edit",
    "wild_edit_array",
    "write_netcdf",
    "__version__",
]

#: Public names of :mod:`ctdkit.esc`, imported on first use (numba loads lazily).
_ESC_NAMES = ("ESCConfig", "ESCController", "ESCMetrics", "ReplayResult", "batch_replay", "replay")
#: Public names of :mod:`ctdkit.trackers` that need the ESC replay (loaded on first use).
_TRACKER_NAMES = (
    "Comparison",
    "ThesisESC",
    "TrackMetrics",
    "TrackResult",
    "compare",
    "compare_suite",
    "compare_trackers",
    "make_tracker",
    "track",
)


def __getattr__(name: str):  # noqa: ANN202 - PEP 562 lazy re-exports
    if name in _ESC_NAMES:
        from ctdkit import esc

        return getattr(esc, name)
    if name in _TRACKER_NAMES:
        from ctdkit import trackers

        return getattr(trackers, name)
    raise AttributeError(f"module 'ctdkit' has no attribute {name!r}")
