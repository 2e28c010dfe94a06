"""Former home of the sensor-count and spacing studies, now :mod:`ctdkit.sensors.spacing`.

Kept so user scripts keep working: it re-exports the public names.
"""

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
    "SPACINGS_PROFILE_1",
    "SPACINGS_PROFILE_2",
    "GaussianNoise",
    "GradientNoise",
    "NoiseModel",
    "OffsetNoise",
    "SensorCountResult",
    "SpacingResult",
    "sensor_count_error",
    "spacing_error",
    "thesis_spacings",
]
