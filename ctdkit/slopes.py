"""Former home of the multi-sensor slopes and vehicle sampling, now :mod:`ctdkit.sensors.slopes`.

Kept so user scripts keep working: it re-exports the public names.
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

__all__ = [
    "slope_weights",
    "TABLE_5_1",
    "SlopeResult",
    "VehicleRecord",
    "array_slopes",
    "fit_sensor_slopes",
    "lsq_slope",
    "profile_function",
    "sensor_offsets",
    "simulate_vehicle",
    "vehicle_track",
]
