"""ESC replay: track the maximum temperature gradient with a simulated vertical profiler.

Blocks (each its own module, wired in :mod:`ctdkit.esc.replay`):
:mod:`~ctdkit.esc.environment` (T(z, t)), :mod:`~ctdkit.esc.vehicle` (G(s) and
PD controller, exact ZOH), sensors (in the kernel: two sensors at ±dist),
:mod:`~ctdkit.esc.controller` (the ESC loop, step by step),
:mod:`~ctdkit.esc.mission` (fig. 3.5), :mod:`~ctdkit.esc.energy` (T100 power)
and :mod:`~ctdkit.esc.metrics`.  The closed loop (vehicle step, sensors, field
sampling, energy) is :mod:`ctdkit.esc.plant`, compiled once.
"""

from __future__ import annotations

from ctdkit.esc.config import MISSIONS, ESCConfig, Mission
from ctdkit.esc.controller import ESCController, highpass_response
from ctdkit.esc.energy import power
from ctdkit.esc.environment import (
    Field,
    field_from_analytic,
    field_from_cast,
    field_from_function,
    field_from_profiles,
)
from ctdkit.esc.metrics import ESCMetrics
from ctdkit.esc.plant import Plant
from ctdkit.esc.replay import (
    ReplayResult,
    batch_replay,
    field_from_dataset,
    make_field,
    reachable_truth,
    replay,
    resolve_defaults,
    scaled_field,
)
from ctdkit.esc.sensors import sensor_gradient
from ctdkit.esc.vehicle import VehicleModel, closed_loop_phase

__all__ = [
    "MISSIONS",
    "ESCConfig",
    "ESCController",
    "ESCMetrics",
    "Field",
    "Mission",
    "Plant",
    "ReplayResult",
    "VehicleModel",
    "batch_replay",
    "closed_loop_phase",
    "field_from_analytic",
    "field_from_cast",
    "field_from_dataset",
    "field_from_function",
    "field_from_profiles",
    "highpass_response",
    "make_field",
    "power",
    "reachable_truth",
    "replay",
    "resolve_defaults",
    "scaled_field",
    "sensor_gradient",
]
