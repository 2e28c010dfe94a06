"""Built-in profiles with known truth, loadable by name.

The files live in the repository's ``datasets/`` folder (shipped inside the
wheel as ``ctdkit/_builtin``) and are written by ``datasets/make_builtin.py``
from the analytic profiles of :mod:`ctdkit.analytic`; the tests check that the
shipped files equal a fresh regeneration.

==================  ===================================================  =================
name                what                                                 dims
==================  ===================================================  =================
thesis-parabola     gradient −((z−15)²−15²)/1000, eq. 6.2–6.3              depth
gaussian            Gaussian gradient peak, §7.1.2                        depth
asymmetric          asymmetric parabola gradient, §7.1.3                  depth
time-varying        T(z, t) of eq. 7.1–7.5 every 60 s over 3000 s          cast, depth
tanh                tanh sigmoid thermocline, span 3.5 m (ch. 5)          depth
logistic            logistic sigmoid thermocline, span 6 m (ch. 5)        depth
==================  ===================================================  =================

Each Dataset carries the true parameters in ``attrs`` (``true_*``) and the
exact gradient −dT/dz as the variable ``gradient_true``.
"""

from __future__ import annotations

from collections.abc import Callable
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from ctdkit.analytic import (
    AnalyticProfile,
    AsymmetricParabolaProfile,
    GaussianProfile,
    ParabolaProfile,
    SigmoidProfile,
    TimeVaryingParabolaProfile,
)
from ctdkit.variables import CAST_DIM, DEPTH_DIM, cf_attrs

__all__ = ["analytic", "generate", "load", "names", "path"]

_PROFILES: dict[str, Callable[[], AnalyticProfile]] = {
    "thesis-parabola": ParabolaProfile,
    "gaussian": GaussianProfile,
    "asymmetric": AsymmetricParabolaProfile,
    "time-varying": TimeVaryingParabolaProfile,
    "tanh": lambda: SigmoidProfile.from_span("tanh", 3.5),
    "logistic": lambda: SigmoidProfile.from_span("logistic", 6.0),
}
#: Vertical grid of the built-in files [m].
GRID_SPACING = 0.05
GRID_BOTTOM = 30.0
#: Time step of the time-varying field [s].
TIME_STEP = 60.0


def names() -> list[str]:
    """Names of the built-in profiles.

    Examples
    --------
    >>> names()[:2]
    ['thesis-parabola', 'gaussian']
    """
    return list(_PROFILES)


def _check_name(name: str) -> None:
    if name not in _PROFILES:
        raise ValueError(f"unknown built-in profile {name!r}; choose one of {', '.join(_PROFILES)}")


def analytic(name: str) -> AnalyticProfile:
    """The exact analytic profile behind built-in dataset ``name``.

    Examples
    --------
    >>> float(analytic("thesis-parabola").max_gradient())
    0.225
    """
    _check_name(name)
    return _PROFILES[name]()


def generate(name: str) -> xr.Dataset:
    """Compute built-in dataset ``name`` from its analytic profile.

    Examples
    --------
    >>> ds = generate("tanh")
    >>> ds.attrs["true_span"]
    3.5
    """
    prof = analytic(name)
    z = np.round(np.arange(0.0, GRID_BOTTOM + GRID_SPACING / 2, GRID_SPACING), 10)
    coords: dict = {DEPTH_DIM: ((DEPTH_DIM,), z, cf_attrs("depth"))}
    if prof.time_varying:
        t = np.arange(0.0, prof.duration + TIME_STEP / 2, TIME_STEP)  # type: ignore[attr-defined]
        temp = prof.temperature(z[None, :], t[:, None])
        grad = prof.gradient(z[None, :], t[:, None])
        dims: tuple[str, ...] = (CAST_DIM, DEPTH_DIM)
        coords["elapsed_time"] = (
            (CAST_DIM,),
            t,
            {"long_name": "Time since the start of the field", "units": "s"},
        )
        truth = {
            "z_max_gradient_true": ((CAST_DIM,), prof.z_max_gradient(t), {"units": "m"}),
            "max_gradient_true": (
                (CAST_DIM,),
                prof.max_gradient(t),
                {"units": "degree_Celsius m-1"},
            ),
        }
    else:
        temp = prof.temperature(z)
        grad = prof.gradient(z)
        dims = (DEPTH_DIM,)
        truth = {}
    ds = xr.Dataset(
        {
            "temperature": (dims, temp, cf_attrs("temperature")),
            "gradient_true": (
                dims,
                grad,
                {
                    "long_name": "Exact vertical temperature gradient -dT/dz",
                    "units": "degree_Celsius m-1",
                },
            ),
            **truth,
        },
        coords=coords,
    )
    attrs: dict[str, Any] = {
        "title": f"ctdkit built-in profile '{name}'",
        "Conventions": "CF-1.8",
        "source": "ctdkit analytic profile (datasets/make_builtin.py)",
        "profile_name": name,
        "formula": (type(prof).__doc__ or "").strip().splitlines()[0],
        "instrument": "synthetic",
    }
    for key, value in prof.parameters().items():
        attrs[f"param_{key}"] = value
    if not prof.time_varying:
        attrs["true_z_max_gradient"] = float(prof.z_max_gradient())
        attrs["true_max_gradient"] = float(prof.max_gradient())
    if isinstance(prof, SigmoidProfile):
        attrs["true_span"] = round(prof.span, 10)
    ds.attrs = attrs
    return ds


def path(name: str) -> Path:
    """Path of the shipped file of built-in dataset ``name``.

    Examples
    --------
    >>> path("tanh").name
    'tanh.nc'
    """
    _check_name(name)
    shipped = resources.files("ctdkit") / "_builtin" / f"{name}.nc"
    if shipped.is_file():
        return Path(str(shipped))
    return Path(__file__).resolve().parent.parent / "datasets" / f"{name}.nc"


def load(name: str) -> xr.Dataset:
    """Load built-in dataset ``name`` (see :func:`names`) into memory.

    Parameters
    ----------
    name : str
        One of :func:`names`.

    Returns
    -------
    xarray.Dataset
        Binned profile(s) on a 0.05 m grid from 0 to 30 m with true parameters
        in ``attrs``.

    Raises
    ------
    ValueError
        For an unknown name.

    Examples
    --------
    >>> ds = load("thesis-parabola")
    >>> ds.attrs["true_z_max_gradient"], ds.attrs["true_max_gradient"]
    (15.0, 0.225)
    """
    p = path(name)
    if not p.is_file():
        raise FileNotFoundError(
            f"built-in dataset file {p} is missing: run datasets/make_builtin.py"
        )
    with xr.open_dataset(p, engine="netcdf4") as ds:
        out = ds.load()
    out.attrs = {k: v.item() if isinstance(v, np.generic) else v for k, v in out.attrs.items()}
    return out
