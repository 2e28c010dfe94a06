"""Sensor arrays: multi-sensor slopes and the sensor-count and spacing studies (thesis ch. 5).

:mod:`ctdkit.sensors.slopes` holds the least-squares slope of several sensors
(eq. 5.6–5.7) and the vehicle sampling; :mod:`ctdkit.sensors.spacing` the
Monte-Carlo sensor-count and spacing studies built on it.  Both are re-exported here.
"""

from ctdkit.sensors.slopes import (
    TABLE_5_1,
    SlopeResult,
    VehicleRecord,
    array_slopes,
    fit_sensor_slopes,
    lsq_slope,
    profile_function,
    sensor_offsets,
    simulate_vehicle,
    slope_weights,
    vehicle_track,
)
from ctdkit.sensors.spacing import (
    SPACINGS_PROFILE_1,
    SPACINGS_PROFILE_2,
    GaussianNoise,
    GradientNoise,
    NoiseModel,
    OffsetNoise,
    SensorCountResult,
    SpacingResult,
    sensor_count_error,
    spacing_error,
    thesis_spacings,
)

__all__ = [
    # slopes (Dataset-free: arrays in, dataclasses out)
    "fit_sensor_slopes",
    "array_slopes",
    "lsq_slope",
    "slope_weights",
    "sensor_offsets",
    "profile_function",
    "simulate_vehicle",
    "vehicle_track",
    "SlopeResult",
    "VehicleRecord",
    "TABLE_5_1",
    # sensor-count and spacing studies
    "sensor_count_error",
    "spacing_error",
    "thesis_spacings",
    "SensorCountResult",
    "SpacingResult",
    "NoiseModel",
    "GaussianNoise",
    "GradientNoise",
    "OffsetNoise",
    "SPACINGS_PROFILE_1",
    "SPACINGS_PROFILE_2",
]
