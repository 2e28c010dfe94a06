"""Fit thermocline models to casts (the Dataset layer): kept for ``ctdkit.fit.X`` imports.

The code lives in :mod:`ctdkit.thermocline.api`; this module re-exports its names.
"""

from ctdkit.thermocline.api import JSON_KEYS, ThermoclineFit, fit_thermocline, fitted_dataset
from ctdkit.thermocline.batch import STATUS_MESSAGES, fit_arrays
from ctdkit.thermocline.models import DERIVED, ModelName, get_model

__all__ = ["JSON_KEYS", "ThermoclineFit", "fit_thermocline", "fitted_dataset"]
__all__ += ["DERIVED", "STATUS_MESSAGES", "ModelName", "fit_arrays", "get_model"]
