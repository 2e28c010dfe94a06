"""Fit thermocline models to casts (the Dataset layer): kept for ``ctdkit.fit.X`` imports.

The code lives in :mod:`ctdkit.thermocline.api`; this module re-exports its names.
"""

from ctdkit.thermocline.api import (
    DERIVED,
    JSON_KEYS,
    STATUS_MESSAGES,
    ModelName,
    ThermoclineFit,
    fit_arrays,
    fit_thermocline,
    fitted_dataset,
    get_model,
)

__all__ = ["JSON_KEYS", "ThermoclineFit", "fit_thermocline", "fitted_dataset"]
__all__ += ["DERIVED", "STATUS_MESSAGES", "ModelName", "fit_arrays", "get_model"]
