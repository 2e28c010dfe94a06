"""ctdkit: CTD profiles to thermocline knowledge, and ESC replay of thermocline tracking.

The public API is re-exported here, grouped by concept in :data:`_API`, and
loaded on first use (PEP 562): ``import ctdkit`` imports none of numpy,
xarray, scipy or numba, so the command line starts fast.  :mod:`ctdkit.plot`
is imported explicitly.  The ``ds.ctd`` accessor is registered as soon as
xarray is imported (now, if it already is).
"""

from __future__ import annotations

import importlib
import importlib.abc
import sys
from typing import Any

# ---------------------------------------------------------------------------------------
# The one table of public names: {concept: {module: names}}, in the order of the docs
# (Dataset functions first, then the array kernels).  ``__all__``, ``dir(ctdkit)`` and the
# lazy ``ctdkit.<name>`` lookup are all made from it.
#
# To export a name: add it to the tuple of its home module (add a ``"module": (...)``
# entry, or a new concept, if needed).  Module "ctdkit" lists subpackages/submodules
# exported as themselves (``ctdkit.qc``).  Nothing else to keep in sync; the test
# tests/test_architecture.py::test_lazy_names_resolve imports every name.
# ---------------------------------------------------------------------------------------
_API: dict[str, dict[str, tuple[str, ...]]] = {
    "Reading and writing casts": {
        "ctdkit.io": (
            "read",
            "read_cnv",
            "read_csv",
            "read_edf",
            "read_netcdf",
            "read_wtr",
            "read_btl",
            "read_castaway",
            "read_slocum",
            "read_rsk",
            "read_ios",
            "read_stdin",
            "write_netcdf",
        ),
    },
    "Profiles": {
        "ctdkit.profile": (
            "make_profile",
            "validate_profile",
            "pressure_to_depth",
            "depth_to_pressure",
            "split_legs",
            "select_leg",
            "bin_average",
            "stack_casts",
        ),
    },
    "Quality control": {
        "ctdkit.qc.prepare": ("prepare", "prepare_summary"),
        "ctdkit.qc.qartod": ("qartod", "flag_report"),
        "ctdkit.qc.argo": ("argo_qc",),
        "ctdkit.qc.chain": ("chain_qc",),
        "ctdkit.qc.dataset": (
            "despike",
            "wild_edit",
            "median_mad",
            "stuck_value",
            "clean",
            "qc_summary",
        ),
    },
    "Vertical gradients": {
        "ctdkit.gradient.dataset": ("vertical_gradient",),
    },
    "Thermocline": {
        "ctdkit.fit": ("fit_thermocline", "ThermoclineFit"),
        "ctdkit.thermocline": ("thermocline_depth", "mixed_layer_depth"),
    },
    "Water properties and lakes": {
        "ctdkit.ocean": ("derive",),
    },
    "Sensor arrays: slopes and spacing": {
        "ctdkit.sensors.slopes": (
            "fit_sensor_slopes",
            "array_slopes",
            "sensor_offsets",
            "simulate_vehicle",
            "SlopeResult",
            "VehicleRecord",
        ),
        "ctdkit.sensors.spacing": (
            "sensor_count_error",
            "spacing_error",
            "SensorCountResult",
            "SpacingResult",
            "GaussianNoise",
            "GradientNoise",
            "OffsetNoise",
        ),
    },
    "ESC replay": {
        "ctdkit.esc": (
            "replay",
            "batch_replay",
            "ESCConfig",
            "ESCController",
            "ESCMetrics",
            "ReplayResult",
        ),
    },
    "Thermocline trackers": {
        "ctdkit.trackers": (
            "track",
            "compare_trackers",
            "compare",
            "compare_suite",
            "make_tracker",
            "Tracker",
            "AverageGradientBandTracker",
            "GradientThresholdTracker",
            "PeakGradientTracker",
            "NewtonESC",
            "ProfiledNewtonESC",
            "RescanESC",
            "OracleTracker",
            "ThesisESC",
            "Comparison",
            "TrackMetrics",
            "TrackResult",
        ),
    },
    "Array kernels": {
        "ctdkit.qc.kernels": (
            "despike_array",
            "wild_edit_array",
            "median_mad_array",
            "stuck_value_array",
            "QCResult",
            "FLAG_BITS",
        ),
        "ctdkit.gradient.kernels": (
            "first_difference",
            "moving_average_gradient",
            "bin_gradient",
            "bin_gradient_max",
            "GradientResult",
        ),
        "ctdkit.binning": ("bin_average_array",),
        "ctdkit.legs": ("find_legs",),
    },
    "Errors and warnings": {
        "ctdkit.exceptions": (
            "CtdkitError",
            "CtdkitWarning",
            "FileFormatError",
            "ProfileSchemaError",
            "LimitExceededError",
            "OutputExistsError",
            "UnsafeFileError",
            "WriteError",
            "FileHeaderWarning",
        ),
    },
    "Submodules": {
        "ctdkit": ("datasets", "gradient", "lake", "limits", "ocean", "qc", "sensors", "thesis"),
    },
}

#: Home module of each lazy name.
_HOME = {
    name: module for group in _API.values() for module, names in group.items() for name in names
}

__all__ = [*_HOME, "__version__"]


def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("ctdkit")
    except PackageNotFoundError:  # a source checkout that is not installed
        return "0.1.0"


def __getattr__(name: str) -> Any:
    """PEP 562: load a public name (or ``__version__``) from its home on first use."""
    if name == "__version__":
        value: Any = _version()
    elif name in _HOME:
        module = _HOME[name]
        if module == "ctdkit":
            value = importlib.import_module(f"ctdkit.{name}")
        else:
            value = getattr(importlib.import_module(module), name)
    else:
        raise AttributeError(f"module 'ctdkit' has no attribute {name!r}")
    globals()[name] = value  # later look-ups skip this function
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *__all__})


class _AccessorOnXarrayImport(importlib.abc.MetaPathFinder):
    """Meta-path finder that registers ``ds.ctd`` right after xarray is imported.

    It finds nothing itself: on the import of ``xarray`` it takes itself off
    :data:`sys.meta_path`, lets the normal finders make the module spec and
    wraps that spec's loader so that :mod:`ctdkit.accessor` is imported once
    xarray has run.
    """

    def find_spec(self, fullname: str, path: Any = None, target: Any = None) -> Any:
        if fullname != "xarray":
            return None
        sys.meta_path.remove(self)
        from importlib.util import find_spec

        spec = find_spec("xarray")
        if spec is not None and spec.loader is not None:
            spec.loader = _ThenRegisterAccessor(spec.loader)
        return spec


class _ThenRegisterAccessor(importlib.abc.Loader):
    """Loader wrapper: run xarray's own loader, then import :mod:`ctdkit.accessor`."""

    def __init__(self, loader: Any) -> None:
        self._loader = loader

    def __getattr__(self, name: str) -> Any:  # everything else: xarray's loader
        return getattr(self._loader, name)

    def create_module(self, spec: Any) -> Any:
        return self._loader.create_module(spec)

    def exec_module(self, module: Any) -> None:
        self._loader.exec_module(module)
        importlib.import_module("ctdkit.accessor")


if "xarray" in sys.modules:
    importlib.import_module("ctdkit.accessor")
elif not any(isinstance(f, _AccessorOnXarrayImport) for f in sys.meta_path):
    sys.meta_path.insert(0, _AccessorOnXarrayImport())
