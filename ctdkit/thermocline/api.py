"""Fit thermocline models to casts: one cast, a stack of casts or a dask-backed archive.

This is the xarray layer over the batched kernel :func:`ctdkit.thermocline.fit_arrays`
(also importable as :mod:`ctdkit.fit`).
One code path serves every case: the casts go through
:func:`xarray.apply_ufunc` (``dask="parallelized"``), which hands blocks of casts
to the kernel; for a numpy-backed Dataset or plain arrays the block is the whole
input, for a dask-backed archive each chunk along ``cast`` is fitted where it
lives, out of core and in parallel on whatever scheduler is active (threads,
processes or a ``dask.distributed`` cluster).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import xarray as xr

from ctdkit._typing import ArrayLike, Errors, FloatArray
from ctdkit._validation import as_float_array, check_choice, check_positive
from ctdkit.exceptions import CtdkitError, ProfileSchemaError
from ctdkit.profile import (
    add_history,
    bin_average,
    select_leg,
    validate_profile,
    vertical_dim,
)
from ctdkit.thermocline.batch import (
    PEAK_STAGE,
    fit_arrays,
    status_messages,
    succeeded,
)
from ctdkit.thermocline.models import DERIVED, ModelName, get_model, param_names
from ctdkit.variables import CAST_DIM, DEPTH_DIM

__all__ = [
    "JSON_EXTRA",
    "JSON_KEYS",
    "ThermoclineFit",
    "fit_input",
    "fit_thermocline",
    "fitted_dataset",
]

#: Keys of :meth:`ThermoclineFit.summary` (and of ``ctdkit fit --json``) per model.
JSON_KEYS: dict[str, tuple[str, ...]] = {
    "six-parameter": (
        "z_top",
        "z_bottom",
        "z_max_gradient",
        "max_gradient",
        "gradient_above",
        "gradient_below",
        "surface_temperature",
        "rmse",
        "success",
    ),
    "three-layer": (
        "z_top",
        "z_bottom",
        "gradient_mixed",
        "gradient_thermocline",
        "gradient_deep",
        "surface_temperature",
        "rmse",
        "success",
    ),
    "three-parameter": ("a", "b", "c", "z_max_gradient", "max_gradient", "rmse", "success"),
    "tanh": (
        "z_top",
        "z_bottom",
        "z_max_gradient",
        "max_gradient",
        "gradient_mixed",
        "gradient_deep",
        "delta_t",
        "surface_temperature",
        "rmse",
        "success",
    ),
}
JSON_KEYS["logistic"] = JSON_KEYS["tanh"]
#: Keys every row also carries: the standard error of each parameter, then these.
JSON_EXTRA = ("rmse_column", "n_levels", "peak_model", "message")

_UNITS = {
    "surface_temperature": "degree_Celsius",
    "delta_t": "degree_Celsius",
    "z_top": "m",
    "z_bottom": "m",
    "z_max_gradient": "m",
    "z_center": "m",
    "scale": "m",
    "a": "1e-3 degree_Celsius m-3",
    "b": "1e-3 degree_Celsius m-2",
    "c": "1e-3 degree_Celsius m-1",
}
_LONG = {
    "surface_temperature": "Surface temperature T0 of the model",
    "z_top": "Depth of the top of the thermocline",
    "z_bottom": "Depth of the bottom of the thermocline",
    "z_max_gradient": "Depth of the maximum gradient",
    "max_gradient": "Maximum gradient -dT/dz",
    "gradient_above": "Gradient -dT/dz above the thermocline",
    "gradient_below": "Gradient -dT/dz below the thermocline",
    "gradient_mixed": "Gradient -dT/dz of the mixed layer",
    "gradient_thermocline": "Mean gradient -dT/dz of the thermocline",
    "gradient_deep": "Gradient -dT/dz of the deep layer",
    "delta_t": "Temperature drop across the sigmoid",
    "z_center": "Centre of the sigmoid",
    "scale": "Scale h of the sigmoid",
    "a": "Coefficient a of G = -(a z^2 + b z + c)/1000",
    "b": "Coefficient b of G = -(a z^2 + b z + c)/1000",
    "c": "Coefficient c of G = -(a z^2 + b z + c)/1000",
}


@dataclass(frozen=True)
class ThermoclineFit:
    """Result of :func:`fit_thermocline` for one cast (scalars) or many (arrays along ``cast``).

    Attributes
    ----------
    model : str
        Model name.
    params : dict of str to float or numpy.ndarray
        Fitted parameters by name, then the derived ``z_top``, ``z_bottom``,
        ``z_max_gradient`` [m] and ``max_gradient`` [°C/m] (gradients are
        −dT/dz, positive where temperature falls with depth).  NaN where a fit
        failed or the model does not define the quantity.
    stderr : dict of str to float or numpy.ndarray
        Standard errors (from the Jacobian; NaN where not available).
    rmse : float or numpy.ndarray
        Root-mean-square residual over the fitted levels [°C].
    n : int or numpy.ndarray
        Number of levels used.
    success : bool or numpy.ndarray
        Whether each fit succeeded.
    message : str or numpy.ndarray of str
        ``'converged'`` or the reason of the failure.
    cast : numpy.ndarray or None
        The ``cast`` coordinate of a batch (None for one cast).
    attrs : dict
        Fit options and provenance (copied into :meth:`to_dataset`).
    rmse_peak : float or numpy.ndarray
        RMS residual of the peak (window) fit that gave ``z_max_gradient`` and
        ``max_gradient`` [°C] (``peak_model``'s).
    peak_model : str or numpy.ndarray of str
        The model whose window fit gave ``z_max_gradient`` and ``max_gradient``:
        of the default six-parameter fit, ``'tanh'`` where a sigmoid's window fit is
        clearly better supported (AIC, :func:`~ctdkit.thermocline.batch.refine_peak`),
        else the model's own name.
    rmse_column : float or numpy.ndarray
        RMS difference between the drawn model and the 1 m-binned cast from the
        shallowest level the column fit used (``depth_range``/``depth_min``: below a
        cold surface layer, :func:`~ctdkit.thermocline.batch.cold_surface`) to
        ``z_bottom + (z_bottom - z_top)`` [°C].
    column : bool or numpy.ndarray
        True where the column stage succeeded: every parameter but
        ``z_max_gradient`` and ``max_gradient`` (from the peak stage) is the column
        fit's, and ``rmse``/``n`` are over the column.  False: every parameter is
        the peak window fit's.
    model_params : dict, optional
        Parameters of the model that :meth:`predict` and :meth:`gradient` evaluate
        (the column fit's own; default ``params``).
    depth_range : (float, float) or (numpy.ndarray, numpy.ndarray)
        Depths [m] of the shallowest and deepest level the drawn model was fitted
        to (the column, else the peak window): the range it describes.
    status : int or numpy.ndarray
        Status code (:data:`~ctdkit.thermocline.STATUS_MESSAGES`).
    """

    model: str
    params: Mapping[str, Any]
    stderr: Mapping[str, Any]
    rmse: Any
    n: Any
    success: Any
    message: Any
    cast: np.ndarray | None = None
    attrs: dict = field(default_factory=dict)
    rmse_peak: Any = np.nan
    peak_model: Any = ""
    rmse_column: Any = np.nan
    column: Any = False
    model_params: Mapping[str, Any] | None = None
    depth_range: tuple[Any, Any] = (np.nan, np.nan)
    status: Any = None

    @classmethod
    def concat(cls, fits: list[ThermoclineFit]) -> ThermoclineFit:
        """One batch result from the results of consecutive batches (same model and options).

        Examples
        --------
        >>> import numpy as np
        >>> z = np.arange(0.0, 60.0, 0.5)
        >>> t = np.stack([20 - 4 * np.tanh((z - c) / 3) for c in (15.0, 25.0, 35.0)])
        >>> fits = [fit_thermocline(z, t[i:j], model="tanh") for i, j in ((0, 2), (2, 3))]
        >>> both = ThermoclineFit.concat(fits)
        >>> np.round(both.params["z_max_gradient"], 3).tolist(), both.cast.tolist()
        ([15.0, 25.0, 35.0], [0, 1, 2])
        """
        first = fits[0]

        def cat(get):
            return np.concatenate([np.atleast_1d(get(f)) for f in fits])

        def cat_dict(get):
            return {k: cat(lambda f, k=k: get(f)[k]) for k in get(first)}

        casts = [f.cast for f in fits if f.cast is not None]
        cast: np.ndarray | None = None
        if len(casts) == len(fits):
            cast = np.concatenate(casts)
            if all(np.array_equal(c, np.arange(np.size(c))) for c in casts):
                cast = np.arange(cast.size)  # positions within each part: renumber
        return cls(
            model=first.model,
            params=cat_dict(lambda f: f.params),
            stderr=cat_dict(lambda f: f.stderr),
            rmse=cat(lambda f: f.rmse),
            n=cat(lambda f: f.n),
            success=cat(lambda f: f.success),
            message=cat(lambda f: np.asarray(f.message, dtype=object)),
            cast=cast,
            attrs=first.attrs,
            rmse_peak=cat(lambda f: f.rmse_peak),
            peak_model=cat(lambda f: np.asarray(f.peak_model, dtype=object)),
            rmse_column=cat(lambda f: f.rmse_column),
            column=cat(lambda f: f.column),
            model_params=cat_dict(lambda f: f.model_params or f.params),
            depth_range=(cat(lambda f: f.depth_range[0]), cat(lambda f: f.depth_range[1])),
            status=cat(lambda f: f.status),
        )

    @property
    def is_batch(self) -> bool:
        """True when the result holds several casts."""
        return np.ndim(self.rmse) > 0

    def _pub(self) -> FloatArray:
        mdl = get_model(self.model)
        drawn = self.params if self.model_params is None else self.model_params
        cols = [np.atleast_1d(np.asarray(drawn[k], dtype=np.float64)) for k in mdl.params]
        return np.stack(cols, axis=-1)

    def _call(self, what: str, z: ArrayLike) -> FloatArray:
        mdl = get_model(self.model)
        zz = as_float_array(z, "z")
        kw = mdl._kw(self._pub())
        out = getattr(mdl, what)(np.atleast_1d(zz)[None, :] if zz.ndim <= 1 else zz, **kw)
        out = np.asarray(out, dtype=np.float64)
        if not self.is_batch:
            out = out[0]
            return out if zz.ndim else out[0]
        return out

    def predict(self, z: ArrayLike) -> FloatArray:
        """Fitted temperature T(z) [°C] at depths ``z`` [m].

        Shape ``z.shape`` for one cast, ``(n_casts, z.size)`` for a batch.
        """
        return self._call("temperature", z)

    def gradient(self, z: ArrayLike) -> FloatArray:
        """Fitted gradient G = −dT/dz [°C/m] at depths ``z`` [m]."""
        return self._call("gradient", z)

    def summary(self) -> dict[str, Any] | list[dict[str, Any]]:
        """The values of :data:`JSON_KEYS`, ``<param>_stderr`` and :data:`JSON_EXTRA` per cast.

        A dict, or a list of dicts for a batch (what ``ctdkit fit --json`` prints).
        """
        keys = JSON_KEYS[self.model]
        pars = [k for k in keys if k not in ("rmse", "success")]
        extra = {
            "rmse": self.rmse,
            "success": self.success,
            "rmse_column": self.rmse_column,
            "n_levels": self.n,
            "peak_model": self.peak_model,
            "message": self.message,
        }
        cast: dict[str, Any] = {
            **{k: extra.get(k, self.params.get(k)) for k in keys},
            **{f"{k}_stderr": self.stderr[k] for k in pars},
            **{k: extra[k] for k in JSON_EXTRA},
        }
        kinds = {"success": bool, "n_levels": int, "message": str, "peak_model": str}

        def one(i: int | None) -> dict[str, Any]:
            return {
                k: kinds.get(k, float)(v if i is None else np.asarray(v)[i])
                for k, v in cast.items()
            }

        if not self.is_batch:
            return one(None)
        return [one(i) for i in range(np.size(self.rmse))]

    def to_dataset(self) -> xr.Dataset:
        """The result as an :class:`xarray.Dataset` (dimension ``cast`` for a batch).

        Each parameter ``p`` has ``p_stderr`` beside it, plus ``rmse``, ``n``,
        ``success`` and ``message``; CF-style units and long names; the model
        and fit options in ``attrs``.  Each parameter's ``fit_stage`` attribute says
        which stage of the two-stage fit it comes from (:data:`PEAK_STAGE`).

        Examples
        --------
        >>> import numpy as np
        >>> from ctdkit.analytic import SigmoidProfile
        >>> z = np.arange(0.0, 60.0, 0.5)
        >>> ds = fit_thermocline(z, SigmoidProfile(z0=20.0, h=2.0).temperature(z)).to_dataset()
        >>> ds["max_gradient"].attrs["fit_stage"]
        'peak (window) stage'
        """
        dims: tuple[str, ...] = (CAST_DIM,) if self.is_batch else ()
        data: dict[str, Any] = {}
        for k, v in self.params.items():
            units = _UNITS.get(k, "degree_Celsius m-1")
            attrs = {"long_name": _LONG.get(k, k), "units": units}
            if self.attrs.get("column", True) and self.model != "three-parameter":
                attrs["fit_stage"] = (
                    "peak (window) stage"
                    if k in PEAK_STAGE
                    else "column stage where the column fit succeeded, else the peak window"
                )
            data[k] = (dims, np.asarray(v, dtype=np.float64), attrs)
            data[f"{k}_stderr"] = (
                dims,
                np.asarray(self.stderr[k], dtype=np.float64),
                {"long_name": f"Standard error of {k}", "units": units},
            )
        data["rmse"] = (
            dims,
            np.asarray(self.rmse),
            {"long_name": "RMS residual", "units": "degree_Celsius"},
        )
        data["n"] = (dims, np.asarray(self.n), {"long_name": "Levels used by the fit"})
        for k, long in (
            ("rmse_peak", "RMS residual of the peak (window) fit"),
            ("rmse_column", "RMS difference of the model and the 1 m-binned cast"),
        ):
            data[k] = (
                dims,
                np.asarray(getattr(self, k)),
                {"long_name": long, "units": "degree_Celsius"},
            )
        data["peak_model"] = (
            dims,
            np.asarray(self.peak_model, dtype=object),
            {"long_name": "Model whose window fit gave z_max_gradient and max_gradient"},
        )
        data["success"] = (dims, np.asarray(self.success), {"long_name": "Fit succeeded"})
        data["message"] = (
            dims,
            np.asarray(self.message, dtype=object),
            {"long_name": "Fit status"},
        )
        coords = {CAST_DIM: self.cast} if self.is_batch and self.cast is not None else {}
        attrs = {"thermocline_model": self.model, **{k: str(v) for k, v in self.attrs.items()}}
        return xr.Dataset(data, coords=coords, attrs=attrs)


# ------------------------------------------------------------------------------ inputs
def _prepare_raw(ds: xr.Dataset, bin_size: float) -> xr.Dataset:
    """Down leg (when the cast has one) of a raw cast, in water, bin-averaged."""
    try:
        ds = select_leg(ds, "down")
    except (ValueError, ProfileSchemaError):
        pass  # no detectable down leg: use every sample
    # samples above the sea surface (depth < 0: in air, on deck) are not water
    depth = ds["depth"]
    if depth.ndim == 1 and bool((depth.values < 0).any()):
        ds = ds.isel({depth.dims[0]: ~(depth.values < 0)})
    z = ds["depth"].values
    if ds["depth"].ndim == 1 and bool((np.diff(z[np.isfinite(z)]) >= bin_size).all()):
        # already levels at least a bin apart (a binned .cnv, an Argo profile): no
        # sample would share a bin, so keep the levels rather than snap them to centres;
        # also no sample or one in water (no level: "too few points")
        dim = ds["depth"].dims[0]
        return ds.isel({dim: np.isfinite(z)}).swap_dims({dim: DEPTH_DIM})
    return bin_average(ds, bin_size)


def fit_input(ds: xr.Dataset, bin_size: float = 0.25) -> xr.Dataset:
    """The binned cast(s) that :func:`fit_thermocline` fits (``depth`` last, optional ``cast``).

    A binned Dataset as it is; a raw one per cast: the down leg when there is one,
    samples above the surface left out, levels a bin apart or more kept, else
    bin-averaged every ``bin_size`` [m].

    Examples
    --------
    >>> from ctdkit import datasets
    >>> fit_input(datasets.load("tanh")).sizes["depth"] > 0
    True
    """
    validate_profile(ds)
    if vertical_dim(ds) == DEPTH_DIM:
        return ds
    if CAST_DIM in ds["temperature"].dims:
        casts = [_prepare_raw(ds.isel({CAST_DIM: i}), bin_size) for i in range(ds.sizes[CAST_DIM])]
        # each cast has its own levels (and bins): variables of the depth axis and another,
        # such as depth_bounds, differ between casts and do not belong to the stack
        casts = [
            c.drop_vars([k for k, v in c.variables.items() if DEPTH_DIM in v.dims and v.ndim > 1])
            for c in casts
        ]
        out = xr.concat(casts, dim=CAST_DIM, join="outer", combine_attrs="drop_conflicts")
        if CAST_DIM in ds.coords:
            out = out.assign_coords({CAST_DIM: ds[CAST_DIM].values})
        return out
    return _prepare_raw(ds, bin_size)


def _kernel(depth, temperature, weights, *, model, **kw):
    """apply_ufunc kernel: leading dims flattened, fitted by fit_arrays, reshaped back."""
    lead = temperature.shape[:-1]
    t2 = temperature.reshape(int(np.prod(lead)), temperature.shape[-1])  # also 0 levels
    z2 = np.broadcast_to(depth, temperature.shape).reshape(t2.shape)
    w2 = None if weights is None else np.broadcast_to(weights, temperature.shape).reshape(t2.shape)
    res = fit_arrays(z2, t2, model, weights=w2, **kw)
    msg = status_messages(res)
    out = []
    for k, _, _ in _FIELDS:
        a = msg if k == "message" else getattr(res, k)
        out.append(a.reshape(lead + a.shape[1:]))
    return tuple(out)


#: Per-cast outputs of the kernel: name, has a ``parameter`` axis, dtype.
_FIELDS = (
    ("values", True, np.float64),
    ("stderr", True, np.float64),
    ("model_values", True, np.float64),
    ("rmse", False, np.float64),
    ("rmse_peak", False, np.float64),
    ("peak_model", False, object),
    ("rmse_column", False, np.float64),
    ("n", False, np.int64),
    ("status", False, np.int64),
    ("column_status", False, np.int64),
    ("depth_min", False, np.float64),
    ("depth_max", False, np.float64),
    ("message", False, object),
)


def fit_thermocline(
    data: xr.Dataset | ArrayLike,
    temperature: ArrayLike | None = None,
    *,
    model: ModelName = "six-parameter",
    variable: str = "temperature",
    bin_size: float = 0.25,
    weights: str | ArrayLike | None = None,
    errors: Errors = "ignore",
    min_points: int | None = None,
    min_delta_t: float = 0.5,
    max_iter: int = 300,
    prepare: bool = True,
    **options: Any,
) -> ThermoclineFit:
    """Fit a parametric thermocline model to one cast or to many.

    Parameters
    ----------
    data : xarray.Dataset or array_like
        A cast or a stack of casts following :mod:`ctdkit.profile` — raw
        (dimension ``sample``: the down leg is selected with
        :func:`~ctdkit.profile.select_leg` when there is one, samples above the
        surface are left out, and it is bin-averaged every ``bin_size`` metres,
        per cast — unless its samples are already levels a bin apart or more,
        which are kept as they are), or binned (dimension ``depth``),
        with an optional leading ``cast`` dimension; may be dask-backed (fitted
        chunk by chunk along ``cast``, which must hold the whole ``depth`` axis
        in one chunk).  Or the depths [m, positive down], shape ``(n_levels,)``
        or ``(n_casts, n_levels)``, with ``temperature`` given.
    temperature : array_like, optional
        Temperature [°C] when ``data`` is an array of depths; NaN = no data.
    model : {'six-parameter', 'three-parameter', 'three-layer', 'tanh', 'logistic'}
        The model (see :mod:`ctdkit.thermocline`).
    variable : str, default 'temperature'
        Temperature variable of a Dataset (e.g. ``'temperature_2'``).
    bin_size : float, default 0.25
        Bin width for raw casts [m]: fine enough to give a 1 m step four
        levels, coarse enough to average several scans of a 24 Hz CTD (about
        six at 1 m/s); a 4 Hz profiler descending at 1 m/s keeps one scan a bin.
    weights : str or array_like, optional
        Per-level weights: the name of a Dataset variable (e.g. ``'count'``) or
        an array broadcastable to the temperatures.
    errors : {'ignore', 'raise'}, default 'ignore'
        ``'ignore'``: a failed cast gets NaNs, ``success=False`` and the reason
        in ``message``; ``'raise'``: raise :class:`~ctdkit.exceptions.CtdkitError`
        for the first failed cast.
    prepare : bool, default True
        Run :func:`ctdkit.prepare` on a raw Dataset first with its bad-sample
        rules (in air, pressure glitches, stuck values), which are then left
        out; the leg is chosen by the fit itself (the down leg, above), so an
        up leg or a glider yo still fits.  A binned cast, a stack or a chain is
        left alone.  ``False`` fits the raw samples as they are (after their QC
        flags).
    min_points, min_delta_t, max_iter
        See :func:`ctdkit.thermocline.fit_arrays` (``min_delta_t`` [°C]: a cast
        whose drop across its strongest gradient is smaller has no thermocline).
    **options
        Further options of :func:`~ctdkit.thermocline.fit_arrays` (``loss``,
        ``f_scale``, ``depth_range``, ``window``, ``z_top``, ``z_bottom``, …).

    Returns
    -------
    ThermoclineFit
        Scalars for one cast; arrays along ``cast`` for several.

    Raises
    ------
    ValueError
        Invalid model/option, missing variables or shapes that do not match;
        with ``errors='raise'`` also a failed fit (:class:`CtdkitError`).

    Notes
    -----
    Every cast of a batch is independent: one cast that is too short, has no
    thermocline or does not converge never stops the others.  For a dask
    archive only the small per-cast results are brought into memory.

    Examples
    --------
    >>> from ctdkit import datasets
    >>> fit = fit_thermocline(datasets.load("asymmetric"))
    >>> round(fit.params["z_max_gradient"], 3), round(fit.params["max_gradient"], 3)
    (12.0, 0.225)
    >>> fit.success, fit.message
    (True, 'converged')
    """
    check_choice(errors, "errors", ("ignore", "raise"))
    mdl = get_model(model)
    bin_size = check_positive(bin_size, "bin_size")
    kw = dict(min_points=min_points, min_delta_t=min_delta_t, max_iter=max_iter, **options)
    cast_coord = None
    history = None
    if isinstance(data, xr.Dataset):
        from ctdkit.qc.dataset import apply_flags  # flagged samples (QC, Argo) are left out

        if prepare:  # bad samples only: the fit selects its own leg (select_leg), and a
            # glider's up leg has no down leg for prepare to keep
            from ctdkit.qc.prepare import prepare as prepare_cast

            data = prepare_cast(data, surface_soak=False, down_leg=False, loops=False)
        ds = fit_input(apply_flags(data, variable) if variable in data else data, bin_size)
        if variable not in ds.variables:
            raise ProfileSchemaError(
                f"no variable {variable!r} to fit; found {sorted(map(str, ds.data_vars))}"
            )
        temp = ds[variable]
        if temp.dims[-1] != DEPTH_DIM:
            raise ProfileSchemaError(f"{variable} must have '{DEPTH_DIM}' last; found {temp.dims}")
        depth = ds[DEPTH_DIM]
        w = ds[weights] if isinstance(weights, str) else weights
        if w is not None and not isinstance(w, xr.DataArray):
            w = xr.DataArray(
                np.broadcast_to(as_float_array(w, "weights"), temp.shape), dims=temp.dims
            )
        ins = [depth, temp] + ([w] if w is not None else [])
        p = len(mdl.params) + sum(d not in mdl.params for d in DERIVED)

        def func(z, t, *wt):
            return _kernel(z, t, wt[0] if wt else None, model=model, **kw)

        outs = xr.apply_ufunc(
            func,
            *ins,
            input_core_dims=[[DEPTH_DIM]] * len(ins),
            output_core_dims=[["parameter"] if par else [] for _, par, _ in _FIELDS],
            dask="parallelized",
            output_dtypes=[dt for _, _, dt in _FIELDS],
            dask_gufunc_kwargs={"output_sizes": {"parameter": p}},
        )
        packed = xr.Dataset(dict(zip([k for k, _, _ in _FIELDS], outs, strict=True)))
        packed = packed.compute()
        vals = {k: np.asarray(packed[k].values) for k, _, _ in _FIELDS}
        if CAST_DIM in packed.dims and CAST_DIM in ds.coords:
            cast_coord = ds[CAST_DIM].values
        elif CAST_DIM in packed.dims:
            cast_coord = np.arange(packed.sizes[CAST_DIM])
        history = ds.attrs.get("source_file")
    else:
        if temperature is None:
            raise TypeError("fit_thermocline(depth, temperature): temperature is missing")
        t = as_float_array(temperature, "temperature", min_size=1)
        z = as_float_array(data, "depth")
        if z.shape[-1:] != t.shape[-1:]:
            raise ValueError(
                f"depth and temperature must have the same number of levels; found depth "
                f"{z.shape} and temperature {t.shape}"
            )
        wt = None if weights is None else as_float_array(weights, "weights")
        vals = dict(
            zip([k for k, _, _ in _FIELDS], _kernel(z, t, wt, model=model, **kw), strict=True)
        )
        if t.ndim > 1:
            cast_coord = np.arange(t.shape[0])
    names = param_names(mdl)
    status, msg = vals["status"], vals["message"]
    scalar = np.ndim(status) == 0

    def conv(a):
        return a.item() if scalar else a

    params = {k: conv(vals["values"][..., i]) for i, k in enumerate(names)}
    errs = {k: conv(vals["stderr"][..., i]) for i, k in enumerate(names)}
    drawn = {k: conv(vals["model_values"][..., i]) for i, k in enumerate(names)}
    success = succeeded(status)
    column = vals["column_status"] == 0
    attrs = {
        "min_delta_t": min_delta_t,
        "max_iter": max_iter,
        **{k: v for k, v in options.items() if v is not None},
    }
    if history:
        attrs["source_file"] = history
    res = ThermoclineFit(
        model=mdl.name,
        params=params,
        stderr=errs,
        rmse=conv(vals["rmse"]),
        n=int(vals["n"]) if scalar else vals["n"],
        success=bool(success) if scalar else success,
        message=str(msg[()]) if scalar else msg,
        cast=cast_coord,
        attrs=attrs,
        rmse_peak=conv(vals["rmse_peak"]),
        peak_model=str(vals["peak_model"][()]) if scalar else vals["peak_model"],
        rmse_column=conv(vals["rmse_column"]),
        column=bool(column) if scalar else column,
        model_params=drawn,
        depth_range=(conv(vals["depth_min"]), conv(vals["depth_max"])),
        status=int(status) if scalar else status,
    )
    if errors == "raise" and not np.all(success):
        first = int(np.flatnonzero(np.ravel(~success))[0])
        where = "" if scalar else f"cast {first}: "
        raise CtdkitError(f"fit_thermocline({mdl.name!r}) failed: {where}{np.ravel(msg)[first]}")
    return res


def fitted_dataset(ds: xr.Dataset, fit: ThermoclineFit, *, bin_size: float = 0.25) -> xr.Dataset:
    """The binned cast(s) of ``ds`` with the fit: parameters, ``temperature_fit``, ``gradient_fit``.

    A valid ctdkit profile (dimension ``depth``, optional ``cast``) that
    :func:`ctdkit.io.write_netcdf` can write; the fit step is appended to the
    history.

    Examples
    --------
    >>> from ctdkit import datasets
    >>> ds = datasets.load("tanh")
    >>> out = fitted_dataset(ds, fit_thermocline(ds, model="tanh"))
    >>> float(out["z_max_gradient"]), out.attrs["history"].endswith("model='tanh')")
    (15.0, True)
    """
    b = fit_input(ds, bin_size)
    z = b[DEPTH_DIM].values
    dims = (CAST_DIM, DEPTH_DIM) if fit.is_batch else (DEPTH_DIM,)
    params = fit.to_dataset()
    if fit.is_batch and CAST_DIM in b.coords:
        params = params.assign_coords({CAST_DIM: b[CAST_DIM].values})
    out = b.merge(params.drop_vars("message"), compat="override")
    out["temperature_fit"] = (
        dims,
        fit.predict(z),
        {"long_name": f"Temperature of the fitted {fit.model} model", "units": "degree_Celsius"},
    )
    out["gradient_fit"] = (
        dims,
        fit.gradient(z),
        {"long_name": "Gradient -dT/dz of the fitted model", "units": "degree_Celsius m-1"},
    )
    out.attrs = {**b.attrs, **params.attrs}
    out.attrs["fit_message"] = "; ".join(map(str, np.atleast_1d(fit.message)))
    return add_history(out, f"fit_thermocline(model={fit.model!r})")
