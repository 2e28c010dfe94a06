r"""Parametric thermocline models and a batched least-squares fitter (numpy kernel).

Every model is a continuous temperature profile T(z) [°C] of depth z [m,
positive down] whose gradient G = −dT/dz [°C/m] (positive where temperature
falls with depth, the thesis's sign) separates the water column into a mixed
layer, a thermocline and a deep layer (thesis §2.1, fig. 4.1, §4.2.2).

===================  ==========================================================  ===========
model                parameters                                                  thesis
===================  ==========================================================  ===========
``three-layer``      T₀, z_top, z_bottom, G_mixed, G_thermocline, G_deep          fig. 4.1a
``six-parameter``    T₀, G_above, G_max, G_below, z_top, z_max, z_bottom          fig. 4.1b
``three-parameter``  a, b, c of G = −(a z² + b z + c)/1000 (plus T₀)              eq. 6.2, 7.1
``tanh``             T₀, G_mixed, G_deep, ΔT, z₀, h (tanh sigmoid)                ch. 4
``logistic``         T₀, G_mixed, G_deep, ΔT, z₀, h (logistic sigmoid)            ch. 4
===================  ==========================================================  ===========

The three-parameter model *is* the cubic of fig. 2.6: T(z) fitted by a
third-degree polynomial between the thermocline top and bottom, whose
derivative gives the maximum-gradient point algebraically
(:func:`cubic_max_gradient`).

:func:`fit_arrays` fits any model to many casts at once: arrays of shape
``(n_casts, n_levels)`` with NaN where a cast has no data, a Levenberg–Marquardt
iteration vectorised across casts (per-cast damping, bounds, optional robust
loss and weights), initial guesses from the binned gradient, standard errors
from the Jacobian.  The classical descriptors :func:`mixed_layer_depth` and
:func:`thermocline_depth` are provided for comparison.


The package, by layer (each module imports only those above it):

==========================================  =============================================
:mod:`~ctdkit.thermocline.rows`             row-wise sort, interpolation, noise level
:mod:`~ctdkit.thermocline.descriptors`      :func:`mixed_layer_depth`, :func:`thermocline_depth`
:mod:`~ctdkit.thermocline.models`           the models, :data:`MODELS`, :func:`get_model`
:mod:`~ctdkit.thermocline.guess`            :func:`initial_guess` (:class:`Guess`)
:mod:`~ctdkit.thermocline.solver`           the batched Levenberg–Marquardt
:mod:`~ctdkit.thermocline.cubic`            :func:`cubic_max_gradient` (fig. 2.6)
:mod:`~ctdkit.thermocline.batch`            :func:`fit_arrays` (:class:`BatchFit`)
:mod:`~ctdkit.thermocline.api`              the Dataset layer :func:`fit_thermocline`
==========================================  =============================================

The kernel modules take and return numpy arrays; only :mod:`~ctdkit.thermocline.api`
(xarray) is loaded on first use of its names.
"""

from __future__ import annotations

from typing import Any

from ctdkit.thermocline.batch import (
    MAX_RMSE,
    STATUS_MESSAGES,
    SUCCESS_CODES,
    BatchFit,
    fit_arrays,
)
from ctdkit.thermocline.cubic import cubic_max_gradient
from ctdkit.thermocline.descriptors import mixed_layer_depth, thermocline_depth
from ctdkit.thermocline.guess import STEP_RISE, Guess, initial_guess
from ctdkit.thermocline.models import (
    DERIVED,
    MODELS,
    ModelName,
    SigmoidModel,
    SixParameterModel,
    ThermoclineModel,
    ThreeLayerModel,
    ThreeParameterModel,
    get_model,
)
from ctdkit.thermocline.solver import HOLD, MISFIT, Loss

__all__ = [
    "DERIVED",
    "HOLD",
    "JSON_KEYS",
    "MAX_RMSE",
    "MISFIT",
    "MODELS",
    "STATUS_MESSAGES",
    "STEP_RISE",
    "SUCCESS_CODES",
    "BatchFit",
    "Guess",
    "Loss",
    "ModelName",
    "SigmoidModel",
    "SixParameterModel",
    "ThermoclineFit",
    "ThermoclineModel",
    "ThreeLayerModel",
    "ThreeParameterModel",
    "cubic_max_gradient",
    "fit_arrays",
    "fit_thermocline",
    "fitted_dataset",
    "get_model",
    "initial_guess",
    "mixed_layer_depth",
    "thermocline_depth",
]

#: Names of the Dataset layer (xarray), imported on first use.
_API = ("JSON_KEYS", "ThermoclineFit", "fit_thermocline", "fitted_dataset")


def __getattr__(name: str) -> Any:
    if name in _API:
        from ctdkit.thermocline import api

        return getattr(api, name)
    raise AttributeError(f"module 'ctdkit.thermocline' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_API))
