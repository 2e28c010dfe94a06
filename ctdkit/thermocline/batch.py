"""The batch driver :func:`fit_arrays`: guess, fit window, fit, status and result per cast."""

from __future__ import annotations

import warnings
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field

import numpy as np

from ctdkit._numba import njit
from ctdkit._typing import ArrayLike, FloatArray
from ctdkit._validation import as_float_array, check_choice, check_positive
from ctdkit.thermocline.cubic import cubic_fit, cubic_max_gradient, vertex_stderr
from ctdkit.thermocline.guess import EDGE_FRACTION, Guess, guess_sorted
from ctdkit.thermocline.models import (
    SIX_TEMPERATURE,
    ModelName,
    ThermoclineModel,
    get_model,
    param_names,
)
from ctdkit.thermocline.rows import sort_rows
from ctdkit.thermocline.solver import (
    HOLD,
    LOSSES,
    MISFIT,
    Loss,
    cast_noise,
    has_peak,
    hold_peak,
    nonlinear_fit,
    width_pairs,
)

__all__ = [
    "COLD_SURFACE",
    "COLUMN_NOTES",
    "COLUMN_SHAPE",
    "LAYER_EXTENT",
    "LAYER_LEVELS",
    "LAYER_PARAMS",
    "MAX_RMSE",
    "AIC_TIE",
    "PEAK_MODELS",
    "PEAK_STAGE",
    "SETTLE",
    "NO_PEAK_REASONS",
    "STATUS_MESSAGES",
    "SUCCESS_CODES",
    "BatchFit",
    "GATHER_LOOP",
    "fit_arrays",
    "gather_window",
    "cold_surface",
    "min_levels",
    "n_params",
    "peak_fits",
    "refine_peak",
    "settled_casts",
    "status_messages",
    "succeeded",
]

#: Status codes of a fit and their messages (``{…}`` filled by the xarray layer).
STATUS_MESSAGES = {
    0: "converged",
    1: "too few points: {n} valid levels in the fit window, need at least {need} (a fit of no "
    "more levels than its {p} parameters is exactly determined: a zero residual, not a fit)",
    2: "no thermocline: temperature drop across the strongest gradient is {delta_t:.3g} °C, "
    "below min_delta_t={min_delta_t} °C",
    3: "did not converge: no downhill step left at damping >= 1e12 (a stall, not a verified "
    "minimum) or {max_iter} iterations used",
    4: "no maximum gradient inside the thermocline: {no_peak}",
    5: "poor fit: RMSE {rmse:.3g} °C exceeds max_rmse={max_rmse} °C (the model does not "
    "describe this cast; too coarse or stepped?)",
    6: "converged with the peak held at the binned gradient maximum (within one bin): "
    "the model does not fit this cast to its noise, so the free peak was not trusted",
}
_OK, _FEW, _FLAT, _NOCONV, _NOPEAK, _POOR, _HELD = 0, 1, 2, 3, 4, 5, 6
#: ``BatchFit.column_status`` of a cast whose column stage did not run (its peak fit
#: failed, ``column=False`` or the three-parameter model, which describes the thermocline only).
_SKIPPED = -1
#: Status codes that count as a successful fit.
SUCCESS_CODES = (_OK, _HELD)


#: The reason of status 4 (no peak) by model: what :func:`~ctdkit.thermocline.solver.has_peak`
#: (and the cubic's maximum) checks for it; other models check the first clause only.
NO_PEAK_REASONS = {
    "six-parameter": "the fitted peak lies outside [z_top, z_bottom] or the six-parameter "
    "gradient does not peak there (max_gradient not above both gradient_above and "
    "gradient_below)",
    "three-parameter": "the fitted peak lies outside [z_top, z_bottom] or the quadratic "
    "gradient has no maximum (a <= 0)",
}
_NO_PEAK_WINDOW = "the fitted peak lies outside [z_top, z_bottom]"


#: Note appended to the message of a cast whose column stage ran (``{…}`` filled in).
COLUMN_NOTES = {
    _OK: "",
    _NOCONV: "did not converge",
    _NOPEAK: "no peak inside its thermocline",
    _POOR: "poor fit: its RMSE exceeds max_rmse={max_rmse} °C",
}


def status_messages(fit: BatchFit) -> np.ndarray:
    """Each cast's message: :data:`STATUS_MESSAGES` filled in, and a column stage's failure.

    Examples
    --------
    >>> import numpy as np
    >>> z = np.arange(0.0, 40.0, 0.5)
    >>> status_messages(fit_arrays(z, np.full(z.size, 10.0))).tolist()[0][:15]
    'no thermocline:'
    """
    mdl = get_model(fit.model)
    o = fit.options
    need = min_levels(mdl, o.get("min_points"))
    out = np.empty(fit.status.shape, dtype=object)
    bad = np.isnan(fit.values)
    for i in range(fit.status.size):
        st, cs = int(fit.status[i]), int(fit.column_status[i])
        msg = STATUS_MESSAGES[st].format(
            n=int(fit.n[i]),
            need=need,
            p=n_params(mdl),
            delta_t=float(fit.delta_t[i]),
            min_delta_t=o.get("min_delta_t"),
            max_iter=o.get("max_iter"),
            rmse=float(fit.rmse[i]),
            max_rmse=o.get("max_rmse"),
            no_peak=NO_PEAK_REASONS.get(mdl.name, _NO_PEAK_WINDOW),
        )
        if cs == _OK:
            gone = [k for j, k in enumerate(fit.names) if k in LAYER_PARAMS and bad[i, j]]
            if gone:
                msg += (
                    f"; {', '.join(gone)} not reported (fewer than {LAYER_LEVELS} levels of "
                    "the column in that layer: extrapolated, not measured)"
                )
        if cs == _OK and np.isfinite(fit.cold_surface[i]):
            msg += (
                f"; the levels above {fit.depth_min[i]:.2f} m are left out of the column (a "
                f"cold surface layer, {fit.cold_surface[i]:.2f} °C colder than the mixed layer: "
                "a soak or a skin)"
            )
        if cs > 0:
            note = COLUMN_NOTES[cs].format(max_rmse=o.get("max_rmse"))
            msg += (
                f"; the column fit failed ({note}): the layer parameters are not reported, the "
                "thermocline's are from the window around the strongest gradient"
            )
        out[i] = msg
    return out


def succeeded(status: ArrayLike) -> np.ndarray:
    """True where a status code (:data:`STATUS_MESSAGES`) counts as a successful fit."""
    return np.isin(status, SUCCESS_CODES)


#: Default ``max_rmse`` of :func:`fit_arrays` [°C]: a converged fit with a larger RMSE is refused.
MAX_RMSE = 0.5


@dataclass(frozen=True)
class BatchFit:
    """Result of :func:`fit_arrays` (arrays over casts).

    Attributes
    ----------
    model : str
        Model name.
    names : tuple of str
        Names of the columns of ``values``/``stderr``: the model's parameters
        then :data:`DERIVED` (those that are not parameters already).
    values, stderr : numpy.ndarray
        Shape ``(n_casts, len(names))``; NaN where a fit failed.
    rmse : numpy.ndarray
        Root-mean-square residual over the levels fitted [°C]: the column fit's
        where it succeeded, else the peak fit's window.
    n : numpy.ndarray
        Number of levels used.
    status : numpy.ndarray
        Codes of :data:`STATUS_MESSAGES` (0 = success).
    delta_t : numpy.ndarray
        Temperature drop across the strongest gradient of the data [°C].
    n_iter : numpy.ndarray
        Iterations used (both stages).
    rmse_peak : numpy.ndarray
        RMS residual over its window [°C] of the peak (window) fit that gave
        ``z_max_gradient`` and ``max_gradient`` (``peak_model``'s).
    peak_model : numpy.ndarray of str
        The model whose window fit gave ``z_max_gradient`` and ``max_gradient``:
        of a six-parameter fit the least-RSS window fit of the six-parameter model
        and :data:`PEAK_MODELS` (:func:`refine_peak`); else ``model``.
    model_values : numpy.ndarray
        Parameters (``names``) of the model that is drawn: the column fit's own
        (its ``z_max_gradient`` within :data:`COLUMN_HOLD` of the reported one), or
        the peak fit's where the column stage did not succeed.
    column_status : numpy.ndarray
        Status code of the column stage (-1: not run).
    rmse_column : numpy.ndarray
        RMS difference between the drawn model and the 1 m-binned cast from the
        shallowest level the column fit used (``depth_range``/``depth_min``: below a
        cold surface layer, :func:`~ctdkit.thermocline.batch.cold_surface`) to
        ``z_bottom + (z_bottom - z_top)`` [°C].
    depth_min, depth_max : numpy.ndarray
        Depth range of the levels the column fit used [m] (NaN without one).
    cold_surface : numpy.ndarray
        How much colder [°C] the shallowest level is than the mixed layer where the
        column fit starts below a cold surface layer (:func:`cold_surface`; from
        ``depth_min``), NaN elsewhere.
    """

    model: str
    names: tuple[str, ...]
    values: FloatArray
    stderr: FloatArray
    rmse: FloatArray
    n: np.ndarray
    status: np.ndarray
    delta_t: FloatArray
    n_iter: np.ndarray
    rmse_peak: FloatArray
    peak_model: np.ndarray
    model_values: FloatArray
    column_status: np.ndarray
    rmse_column: FloatArray
    depth_min: FloatArray
    depth_max: FloatArray
    cold_surface: FloatArray
    options: dict = field(default_factory=dict)

    @property
    def success(self) -> np.ndarray:
        """True where the fit succeeded."""
        return succeeded(self.status)


def n_params(model: ThermoclineModel) -> int:
    """Number of fitted parameters (4 for the cubic of the three-parameter model)."""
    return 4 if model.linear else len(model.params)


def min_levels(model: ThermoclineModel, min_points: int | None) -> int:
    """Fewest valid levels a fit must hold: more than its parameters, whatever ``min_points`` says.

    A fit of as many levels as parameters is exactly determined (zero residual,
    no standard error): it is refused.  Default ``p + 1``; a fit window with
    fewer than ``2 p`` levels is widened to the whole cast (see :func:`fit_arrays`).
    """
    p = n_params(model)
    return p + 1 if min_points is None else max(int(min_points), p + 1)


def _window(zs, g: Guess, depth_range, window, need=0, steps=True) -> tuple[FloatArray, ...]:
    zlo = np.nanmin(np.where(np.isfinite(zs), zs, np.nan), axis=-1, initial=np.inf)
    zhi = np.nanmax(np.where(np.isfinite(zs), zs, -np.inf), axis=-1, initial=-np.inf)
    if window is not None:
        pad = window * (g.z_bottom - g.z_top) + 8 * g.spacing
        zlo = np.maximum(zlo, g.z_top - pad)
        zhi = np.minimum(zhi, g.z_bottom + pad)
    if window is not None and steps:
        # a staircase: stop at the valleys next to the strongest step, where that leaves
        # three levels or more for the layer (and ``need`` in all)
        with np.errstate(invalid="ignore"):

            def levels(a, b):
                return ((zs >= a[:, None]) & (zs <= b[:, None])).sum(-1)

            slo = np.where(levels(g.step_top, g.z_top) >= 3, np.maximum(zlo, g.step_top), zlo)
            shi = np.where(
                levels(g.z_bottom, g.step_bottom) >= 3, np.minimum(zhi, g.step_bottom), zhi
            )
            cut = levels(slo, shi) >= need
        zlo, zhi = np.where(cut, slo, zlo), np.where(cut, shi, zhi)
    if depth_range is not None:
        zlo = np.maximum(zlo, depth_range[0])
        zhi = np.minimum(zhi, depth_range[1])
    return zlo, zhi


def fit_arrays(
    depth: ArrayLike,
    temperature: ArrayLike,
    model: ModelName = "six-parameter",
    *,
    weights: ArrayLike | None = None,
    loss: Loss = "linear",
    f_scale: float = 0.05,
    depth_range: tuple[float, float] | None = None,
    window: float | None = 1.0,
    z_top: ArrayLike | None = None,
    z_bottom: ArrayLike | None = None,
    min_points: int | None = None,
    min_delta_t: float = 0.5,
    max_iter: int = 300,
    ftol: float = 1e-8,
    xtol: float = 1e-8,
    starts: tuple[float, ...] = (1.0, 0.5, 2.0, 0.25, 4.0),
    restart: float | None = 2.0,
    anchor: float | None = 0.1,
    max_rmse: float | None = MAX_RMSE,
    column: bool = True,
    peak_models: tuple[str, ...] | None = None,
    chunk_size: int | None = None,
    workers: int | None = None,
) -> BatchFit:
    r"""Fit a thermocline model to many casts at once (batched, vectorised across casts).

    Parameters
    ----------
    depth : array_like
        Depth [m, positive down], shape ``(n_casts, n_levels)``, ``(n_levels,)``
        (shared by every cast) or ``(n_levels,)`` for one cast.  NaN = no data, so
        casts of different lengths share one batch.
    temperature : array_like
        Temperature [°C], shape ``(n_casts, n_levels)`` or ``(n_levels,)``.
    model : {'six-parameter', 'three-parameter', 'three-layer', 'tanh', 'logistic'}
        The model (see :data:`MODELS`).
    weights : array_like, optional
        Per-level weights (e.g. bin counts or 1/σ²); broadcast to ``temperature``.
    loss : {'linear', 'soft_l1', 'huber', 'cauchy'}, default 'linear'
        Robust loss ρ of the squared residual scaled by ``f_scale``, minimised by
        iteratively reweighted Gauss–Newton (as ``scipy.optimize.least_squares``);
        ``soft_l1``/``huber`` tame spikes.  Not used by the linear
        three-parameter fit.
    f_scale : float, default 0.05
        Residual scale of the robust loss [°C].
    depth_range : (float, float), optional
        Only fit levels within this depth range [m].
    window : float or None, default 1.0
        Fit only the levels within ``window`` thermocline thicknesses (plus
        eight level spacings) above the top and below the bottom of the
        thermocline found in the data (:func:`initial_guess`): the layers are
        linear only near the thermocline; ``None`` uses the whole cast.  In a
        staircase the window also stops at the gradient minimum before a
        neighbouring step (``Guess.step_top``/``step_bottom``) when that leaves
        ``min_points`` levels; not with a robust ``loss`` (spikes cannot be
        told from fine structure).
    starts : tuple of float, default (1.0, 0.5, 2.0, 0.25, 4.0)
        Multi-start: the guessed upper and lower thermocline widths are scaled
        by every pair of these factors (25 starts for five factors) and the
        lowest-cost fit is kept.  The first pair ``(starts[0], starts[0])`` is
        fitted for every cast; the others (in one batch) only for the casts
        that need them, see ``restart``.  ``(1.0,)`` fits one start.
    restart : float or None, default 2.0
        Run the further ``starts`` for a cast when the RMSE of its first fit
        exceeds ``restart`` times the noise of the cast (``Guess.noise``, all its
        levels; the fit window's when the cast has fewer than three)
        (1.4826·median|Δ²T|/√6, robust to the thermocline itself) and also
        exceeds the noise plus the misfit of the model's shape
        (:data:`~ctdkit.thermocline.solver.SHAPE` × the drop across the
        thermocline, in quadrature) or its peak lies more
        than one bin from the binned gradient maximum
        (:func:`~ctdkit.thermocline.solver.restart_cases`): a smooth cast costs
        one start whether or not the model's shape is the cast's, a stepped or
        spiky one gets every start.  A six-parameter cast that a peak model's
        window fit describes to its noise is restarted only for its RMSE, not for
        its peak's distance from the binned maximum, and is not held
        (:func:`settled_casts`: its peak is that model's wherever its AIC is the
        better).  ``None`` runs every start for every cast.
    anchor : float or None, default 0.1
        When the fit of a cast leaves residuals above twice its noise (the
        model does not describe it: a staircase, a curved layer) and its peak is
        more than one bin (1 m, or the level spacing when coarser) from the
        maximum of the binned gradient (``Guess.z_anchor``), the cast is fitted
        again with the peak held within one bin of that maximum (:data:`HOLD`,
        the resolution of a binned maximum: the midpoint of a pair of bins);
        the held fit is kept if its RMSE exceeds the free one
        by at most this fraction (status 6, a success).  On such casts the
        least-squares peak is set by the misfit, not by the data (the RMSE is
        nearly flat across the steps), and the observed maximum is the better
        answer to "where is the strongest gradient".  ``None``: never.
    z_top, z_bottom : array_like, optional
        Thermocline top and bottom for the ``three-parameter`` fit window [m];
        default from :func:`initial_guess`.
    min_points : int, optional
        Fewest valid levels in the window; default ``2·p`` (two per parameter)
        for ``p`` parameters (14 for the six-parameter model).
    min_delta_t : float, default 0.5
        A cast whose temperature drop across its strongest gradient (between the
        half-height points) is below this [°C] has no thermocline.
    max_iter : int, default 300
        Levenberg–Marquardt iterations.
    ftol, xtol : float
        Stop when the relative decrease of the cost or the relative step is below these.
    max_rmse : float or None, default 0.5
        A converged least-squares fit whose RMSE exceeds this [°C] is refused
        (status 5, "poor fit"): its parameters are NaN and its RMSE is kept so the
        reason can be read.  None accepts any RMSE.  Not applied with a robust
        ``loss``, whose outliers inflate the RMSE by design.
    peak_models : tuple of str, optional
        Of a six-parameter fit: the models (default :data:`PEAK_MODELS`, the
        sigmoid ``("tanh",)``) whose window fit may give ``z_max_gradient`` and
        ``max_gradient`` instead (:func:`refine_peak`: model selection by the AIC
        of the window fits, which have as many parameters; ``BatchFit.peak_model``
        says which gave each peak); ``()``: the six-parameter peak.
    chunk_size : int, optional
        Casts per vectorised block; default: the batch split evenly over
        ``workers``, at most 2500 casts (memory ~ ``chunk_size · n_levels · 8``
        bytes per work array).  Large blocks keep numpy's loops long, so that
        they release the GIL and the threads run in parallel.
    workers : int, optional
        Threads over blocks (numpy and the compiled kernel release the GIL);
        default 2 (the blocks of a batch smaller than 1000 casts are not split).

    Returns
    -------
    BatchFit
        Parameters, standard errors, RMSE, counts and status per cast.

    Raises
    ------
    ValueError
        For an unknown model or loss, or shapes that do not match.

    Notes
    -----
    The Levenberg–Marquardt step solves
    :math:`(J^\top W J + \lambda\,\mathrm{diag}(J^\top W J))\,\delta = -J^\top W r`
    for every cast at once (``numpy.linalg.solve`` on stacked p×p systems;
    for the six-parameter model the cost, :math:`J^\top W J` and
    :math:`J^\top W r` come from one compiled pass per cast when numba is
    installed).  The start takes the depths and widths from
    :func:`initial_guess` and solves the parameters in which T is linear
    (surface temperature and gradients) exactly by linear least squares;
    the damping λ is per cast (÷5 after an accepted step, ×8 after a rejected
    one), the bounds keep the peak inside the fit window and widths positive
    (log-parameterised, so ``z_top < z_max_gradient < z_bottom``), and casts
    leave the batch when they converge.  Standard errors are
    :math:`\sqrt{\mathrm{diag}(s^2 (J^\top W J)^{-1})}` with
    :math:`s^2 = \sum w r^2/(n - p)`, carried to derived quantities by the
    delta method.

    Examples
    --------
    >>> import numpy as np
    >>> from ctdkit.analytic import AsymmetricParabolaProfile
    >>> z = np.arange(0.0, 30.0, 0.25)
    >>> fit = fit_arrays(z, AsymmetricParabolaProfile().temperature(z), window=None)
    >>> i = fit.names.index("z_max_gradient")
    >>> round(float(fit.values[0, i]), 4), bool(fit.success[0])
    (12.0, True)
    """
    mdl = get_model(model)
    check_choice(loss, "loss", tuple(LOSSES))
    f_scale = check_positive(f_scale, "f_scale")
    t = np.atleast_2d(as_float_array(temperature, "temperature"))
    z = as_float_array(depth, "depth")
    if z.shape[-1] != t.shape[-1]:
        raise ValueError(
            f"depth and temperature must have the same number of levels; found depth "
            f"{z.shape} and temperature {t.shape}"
        )
    z = np.broadcast_to(np.atleast_2d(z), t.shape)
    with np.errstate(invalid="ignore"):
        zmax = np.nanmax(np.where(np.isfinite(z), z, np.nan)) if np.isfinite(z).any() else 0.0
    if zmax <= 0 and (np.nan_to_num(z) < 0).any():
        raise ValueError(
            f"depth must be positive down [m]; found every depth <= 0 (deepest {zmax + 0.0:g} m): "
            "pass -z for heights"
        )
    if t.shape[-1] == 0:  # no level at all: one empty level, so every cast has too few points
        t, z = np.full((t.shape[0], 1), np.nan), np.full((t.shape[0], 1), np.nan)
        weights = None if weights is None else np.zeros((t.shape[0], 1))
    w = (
        np.ones_like(t)
        if weights is None
        else np.broadcast_to(as_float_array(weights, "weights"), t.shape)
    )
    n = t.shape[0]
    names = param_names(mdl)
    opts = dict(
        mdl=mdl,
        w=w,
        loss=loss,
        f_scale=f_scale,
        depth_range=depth_range,
        window=window,
        z_top=z_top,
        z_bottom=z_bottom,
        min_points=min_points,
        min_delta_t=min_delta_t,
        max_iter=max_iter,
        ftol=ftol,
        xtol=xtol,
        starts=width_pairs(starts),
        restart=restart,
        anchor=None if anchor is None else check_positive(anchor, "anchor"),
        max_rmse=None if max_rmse is None else check_positive(max_rmse, "max_rmse"),
        column=bool(column),
        peak_models=_peak_models(peak_models),
    )
    if chunk_size is None:
        split = 2 if workers is None else max(int(workers), 1)
        chunk_size = n if n < 1000 else min(2500, -(-n // split))
    chunk_size = max(int(chunk_size), 1)
    blocks = [slice(i, min(i + chunk_size, n)) for i in range(0, n, chunk_size)]
    if workers is None:
        workers = min(2, len(blocks))
    if workers > 1:
        with ThreadPoolExecutor(workers) as ex:
            parts = list(ex.map(lambda s: _fit_block(z[s], t[s], s, **opts), blocks))
    else:
        parts = [_fit_block(z[s], t[s], s, **opts) for s in blocks]
    if not parts:
        parts = [_fit_block(z, t, slice(0, 0), **opts)]
    cat = {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}
    return BatchFit(
        model=mdl.name,
        names=names,
        **cat,
        options={
            "min_delta_t": min_delta_t,
            "max_iter": max_iter,
            "window": window,
            "max_rmse": max_rmse,
            "min_points": min_points,
            "column": bool(column),
        },
    )


def _fit_block(
    z,
    t,
    sl,
    *,
    mdl,
    w,
    loss,
    f_scale,
    depth_range,
    window,
    z_top,
    z_bottom,
    min_points,
    min_delta_t,
    max_iter,
    ftol,
    xtol,
    starts,
    restart,
    anchor,
    max_rmse,
    column,
    peak_models,
):
    w = w[sl]
    n = t.shape[0]
    names = param_names(mdl)
    zs, ts, valid = sort_rows(z, t)
    order = np.argsort(np.where(np.isfinite(z) & np.isfinite(t), z, np.inf), axis=-1, kind="stable")
    ws = np.take_along_axis(w, order, axis=-1)
    nvalid = valid.sum(-1)
    g = guess_sorted(zs, ts, nvalid)
    need = min_levels(mdl, min_points)
    # a window should hold two levels per parameter; a coarser cast is fitted whole
    wide = 2 * n_params(mdl) if min_points is None else max(int(min_points), need)
    # with a robust loss the cast is spiky: fine structure is not told from spikes
    zlo, zhi = _window(zs, g, depth_range, window, wide, steps=loss == "linear")
    full_lo, full_hi = _window(zs, g, depth_range, None)
    with np.errstate(invalid="ignore"):
        inwin = valid & (zs >= zlo[:, None]) & (zs <= zhi[:, None]) & (ws > 0)
        sparse = inwin.sum(-1) < wide
        zlo, zhi = np.where(sparse, full_lo, zlo), np.where(sparse, full_hi, zhi)
        inwin = valid & (zs >= zlo[:, None]) & (zs <= zhi[:, None]) & (ws > 0)
    zs_all, ts_all, ws_all = zs, ts, np.where(valid, ws, 0.0)
    zfit, tfit, wfit, inwin = gather_window(zs, ts, ws, inwin)
    nn = inwin.sum(-1)
    status = np.zeros(n, dtype=np.int64)
    with np.errstate(invalid="ignore"):
        flat = ~(g.delta_t >= min_delta_t)
    status[nvalid < need] = _FEW
    status[(status == _OK) & flat] = _FLAT
    status[(status == _OK) & (nn < need)] = _FEW
    go = np.flatnonzero(status == _OK)
    values = np.full((n, len(names)), np.nan)
    stderr = np.full((n, len(names)), np.nan)
    rmse = np.full(n, np.nan)
    iters = np.zeros(n, dtype=np.int64)
    peak_model = np.full(n, mdl.name, dtype=object)
    rmse_pk = np.full(n, np.nan)
    refine = bool(peak_models) and mdl.name == "six-parameter" and loss == "linear"
    if go.size:
        held = np.zeros(go.size, dtype=bool)
        gg = g.take(go)
        if mdl.linear:
            val, se, rm, nc = cubic_fit(
                zfit[go],
                np.where(inwin[go], tfit[go], np.nan),
                wfit[go],
                gg,
                zlo[go],
                zhi[go],
                None if z_top is None else np.broadcast_to(z_top, (n,))[sl][go],
                None if z_bottom is None else np.broadcast_to(z_bottom, (n,))[sl][go],
            )
            conv = np.isfinite(val[:, 0])
            nn[go] = nc
            it = np.ones(go.size, dtype=np.int64)
        else:
            lm = dict(loss=loss, f_scale=f_scale, max_iter=max_iter, ftol=ftol, xtol=xtol)
            args = (mdl, zfit[go], tfit[go], wfit[go], gg, zlo[go], zhi[go], lm, starts, restart)
            cands, settled = None, None
            if refine:
                # the peak models' window fits first: where one describes the cast, the
                # six-parameter fit is not restarted for its peak's distance nor held
                # (SETTLE; restart=None: every cast gets every start)
                cands = peak_fits(*args[1:8], peak_models)
                if restart is not None:
                    settled = settled_casts(cands, gg, *args[2:4])
            free = nonlinear_fit(*args, settled=settled)
            if anchor is not None and mdl.peak_index is not None and loss == "linear":
                val, se, rss, conv, it, held = hold_peak(*args, anchor, free, settled)
            else:
                val, se, rss, conv, it = free
            sw = np.maximum(wfit[go].sum(-1), 1e-300)
            rm = np.sqrt(rss / sw)
        values[go], stderr[go], rmse[go], iters[go] = val, se, rm, it
        st = np.where(conv, _OK, _FEW if mdl.linear else _NOCONV)
        i_t, i_b = names.index("z_top"), names.index("z_bottom")
        i_m = names.index("z_max_gradient")
        st = np.where((st == _OK) & ~has_peak(mdl, val), _NOPEAK, st)
        st = np.where((st == _OK) & held, _HELD, st)
        status[go] = st
        if refine:
            ok = np.flatnonzero(succeeded(st))
            rmse_pk[go[ok]], peak_model[go[ok]] = refine_peak(
                names,
                zfit[go],
                tfit[go],
                wfit[go],
                gg,
                zlo[go],
                zhi[go],
                lm,
                rss,
                val,
                se,
                ok,
                peak_models,
                cands,
            )
            # a peak of another model's free fit is not held
            st[ok[peak_model[go[ok]] != mdl.name]] = _OK
            status[go] = st
            values[go], stderr[go] = val, se
        if mdl.name == "three-layer":
            # maximum-gradient point: the cubic of fig. 2.6 between the fitted top and bottom
            good = go[st == _OK]
            if good.size:
                coef, cov, _, _ = cubic_max_gradient(
                    zfit[good],
                    np.where(inwin[good], tfit[good], np.nan),
                    values[good, i_t],
                    values[good, i_b],
                    weights=wfit[good],
                )
                zmc, gmc, sez, seg = vertex_stderr(coef, cov)
                i_g = names.index("max_gradient")
                values[good, i_m], values[good, i_g] = zmc, gmc
                stderr[good, i_m], stderr[good, i_g] = sez, seg
        if max_rmse is not None and loss == "linear":
            with np.errstate(invalid="ignore"):
                status[succeeded(status) & (rmse > max_rmse)] = _POOR
        failed = ~succeeded(status)
        values[failed] = np.nan
        stderr[failed] = np.nan
        rmse[failed & (status != _POOR)] = np.nan  # a poor fit keeps its RMSE: the reason
    out = {
        "values": values,
        "stderr": stderr,
        "rmse": rmse,
        "n": nn,
        "status": status,
        "delta_t": g.delta_t,
        "n_iter": iters,
        "rmse_peak": np.where(np.isnan(rmse_pk), rmse, rmse_pk),
        "peak_model": peak_model,
        "model_values": values.copy(),
        "column_status": np.full(n, _SKIPPED),
        "rmse_column": np.full(n, np.nan),
        "depth_min": np.full(n, np.nan),
        "depth_max": np.full(n, np.nan),
        "cold_surface": np.full(n, np.nan),
    }
    if go.size:
        dmin, dmax = _fitted_range(zfit, wfit)
        ok = succeeded(status)
        out["depth_min"][ok], out["depth_max"][ok] = dmin[ok], dmax[ok]
    ok = np.flatnonzero(succeeded(status))
    if column and not mdl.linear and ok.size:
        lm = dict(loss=loss, f_scale=f_scale, max_iter=max_iter, ftol=ftol, xtol=xtol)
        _column_stage(
            out,
            ok,
            mdl,
            zs_all[ok],
            ts_all[ok],
            ws_all[ok],
            g.take(ok),
            full_lo[ok],
            full_hi[ok],
            lm=lm,
            starts=starts,
            restart=restart,
            max_rmse=max_rmse,
        )
    return out


#: Models whose window fit may give the reported peak of a six-parameter fit
#: (:func:`refine_peak`); the sigmoids of :class:`SigmoidModel` (``tanh`` and ``logistic``
#: are one family: ``1/(1 + exp(-x)) = (1 + tanh(x/2))/2``, so one of them).
PEAK_MODELS = ("tanh",)
#: AIC difference [-] by which another model's window fit must beat the six-parameter one
#: to give the peak (Burnham & Anderson 2002, sect. 2.6: models within 2 of the best have
#: "substantial support": the data do not tell them apart, the default model is kept).
AIC_TIE = 2.0


def _peak_models(models) -> tuple[str, ...]:
    """``peak_models`` of :func:`fit_arrays` checked (a name alone: that model)."""
    models = PEAK_MODELS if models is None else (models,) if isinstance(models, str) else models
    for k in models:
        check_choice(k, "peak_models", ("tanh", "logistic"))
    return tuple(models)


#: Settle the casts that a peak model's window fit describes to their noise
#: (:func:`settled_casts`): their six-parameter fit is restarted only for its RMSE, not for
#: its peak's distance from the binned maximum, and not held.  False: no cast is settled.
SETTLE = True


def peak_fits(z, t, w, g, zlo, zhi, lm, models=PEAK_MODELS) -> list[tuple]:
    """The window fits (one start, the data's guess ``g``) of ``models``: ``(name, v, e, r, c)``.

    ``v``/``e``: values and standard errors (the model's :func:`param_names` columns),
    ``r``: RSS, ``c``: converged, per cast (:func:`refine_peak` compares them).

    Examples
    --------
    >>> import numpy as np
    >>> from ctdkit.analytic import SigmoidProfile
    >>> from ctdkit.thermocline.guess import guess_sorted
    >>> z = np.broadcast_to(np.arange(100.0), (1, 100))
    >>> prof = SigmoidProfile(kind="tanh", z0=40.0, h=4.0, t0=20.0, delta_t=5.0, g_deep=0.01)
    >>> t = prof.temperature(z) + np.random.default_rng(0).normal(0.0, 0.01, z.shape)
    >>> g, w = guess_sorted(z, t, np.array([100])), np.ones_like(t)
    >>> lm = dict(loss="linear", f_scale=0.05, max_iter=300, ftol=1e-8, xtol=1e-8)
    >>> fits = peak_fits(z, t, w, g, np.zeros(1), np.full(1, 99.0), lm)
    >>> name, v, e, r, c = fits[0]
    >>> name, round(float(v[0, 4]), 1), settled_casts(fits, g, t, w).tolist()
    ('tanh', 40.0, [True])
    """
    out = []
    for name in models:
        sm = get_model(name)
        v, e, r, c, _ = nonlinear_fit(sm, z, t, w, g, zlo, zhi, lm, ((1.0, 1.0),), None)
        out.append((name, v, e, r, c))
    return out


def settled_casts(fits, g: Guess, t, w) -> np.ndarray | None:
    """Casts that a peak model's window fit (:func:`peak_fits`) describes to their noise.

    The fit converged with its peak inside its thermocline and a temperature drop across
    it (``delta_t > 0``: a weak six-parameter thermocline can be fitted to its noise by a
    rising sigmoid on a steep deep layer), and its RMSE is within :data:`MISFIT` noise
    levels (:func:`~ctdkit.thermocline.solver.cast_noise`).  Their peak is that model's
    whenever its AIC beats the six-parameter fit's (:func:`refine_peak`), so the
    six-parameter fit's further starts do not run for its peak's distance from the binned
    maximum (only for an RMSE beyond the noise and the shape's misfit,
    :func:`~ctdkit.thermocline.solver.restart_cases`) and its held refit not at all.

    Parameters
    ----------
    fits : list of tuple
        The window fits ``(name, v, e, r, c)`` of :func:`peak_fits`: values, standard
        errors, RSS [°C²] and convergence per cast.
    g : Guess
        The casts' starting guess (its ``noise`` [°C]).
    t, w : numpy.ndarray
        Temperatures [°C] and weights of the fit windows, shape ``(n_casts, n_levels)``.

    Returns
    -------
    numpy.ndarray of bool or None
        Shape ``(n_casts,)``: True where a peak model settles the cast; None where the
        rule is switched off (:data:`SETTLE` False) or there are no peak fits.

    Examples
    --------
    A tanh thermocline at 40 m with σ = 0.01 °C noise, which the tanh model fits to
    its noise:

    >>> import numpy as np
    >>> from ctdkit.thermocline.guess import guess_sorted
    >>> lm = dict(loss="linear", f_scale=0.05, max_iter=300, ftol=1e-8, xtol=1e-8)
    >>> z = np.arange(100.0)[None, :]
    >>> t = 20 - 2.5 * (1 + np.tanh((z - 40) / 4)) - 0.01 * z
    >>> t = t + np.random.default_rng(0).normal(0.0, 0.01, z.shape)
    >>> w, g = np.ones_like(t), guess_sorted(z, t, np.array([100]))
    >>> fits = peak_fits(z, t, w, g, np.zeros(1), np.full(1, 99.0), lm, ("tanh",))
    >>> settled_casts(fits, g, t, w).tolist(), settled_casts([], g, t, w)
    ([True], None)
    """
    if not SETTLE or not fits:
        return None
    nw = np.maximum(w.sum(-1), 1e-300)
    noise = (MISFIT * cast_noise(g, t, w)) ** 2 * nw
    out = np.zeros(t.shape[0], dtype=bool)
    for name, v, _, r, c in fits:
        sm = get_model(name)
        with np.errstate(invalid="ignore"):
            drop = v[:, param_names(sm).index("delta_t")] > 0
            out |= c & has_peak(sm, v) & drop & (r <= noise)
    return out


def refine_peak(names, z, t, w, g, zlo, zhi, lm, rss, val, se, rows, models=PEAK_MODELS, fits=None):
    r"""The peak of the best-supported window fit: the six-parameter model's or a sigmoid's.

    Each of ``models`` (:data:`PEAK_MODELS`) is fitted (one start, the data's guess ``g``) to the
    window of the casts ``rows`` whose six-parameter fit (``val``, ``se``: columns
    ``names``; ``rss``) succeeded.  Equal parameter counts: the Akaike criterion
    compares :math:`n \ln \mathrm{RSS}`.  A candidate must have converged with its
    peak inside its thermocline and either lie no farther from the binned gradient
    maximum (``Guess.z_anchor``) than the six-parameter peak (or within :data:`HOLD`
    bins of it) or fit to the noise (RMSE within :data:`MISFIT` noise levels): a
    model whose shape the cast has.  The least AIC wins, the six-parameter fit's less
    :data:`AIC_TIE` (kept unless another is clearly better).  ``val``/``se`` get its
    ``z_max_gradient`` and ``max_gradient`` (in place); returns the RMSE of its
    window fit and its model's name per row.  ``fits``: the models' window fits of every
    cast (:func:`peak_fits`), else fitted here.
    """
    i_m, i_g = names.index("z_max_gradient"), names.index("max_gradient")
    z, t, w, g, zlo, zhi = z[rows], t[rows], w[rows], g.take(rows), zlo[rows], zhi[rows]
    nw = np.maximum(w.sum(-1), 1e-300)
    cand = [("six-parameter", rss[rows], val[rows, i_m], val[rows, i_g], se[rows][:, [i_m, i_g]])]
    ok = [np.ones(rows.size, dtype=bool)]
    h = HOLD * np.maximum(g.spacing, 1.0)
    za = np.clip(g.z_anchor, zlo, zhi)
    with np.errstate(invalid="ignore"):
        near = np.maximum(np.abs(cand[0][2] - za), h)
        noise = (MISFIT * cast_noise(g, t, w)) ** 2 * nw
    if fits is None:
        fits = peak_fits(z, t, w, g, zlo, zhi, lm, models) if rows.size else []
    else:
        fits = [(k, v[rows], e[rows], r[rows], c[rows]) for k, v, e, r, c in fits]
    for name, v, e, r, c in fits:
        sm = get_model(name)
        sn = param_names(sm)
        j_m, j_g = sn.index("z_max_gradient"), sn.index("max_gradient")
        cand.append((name, r, v[:, j_m], v[:, j_g], e[:, [j_m, j_g]]))
        with np.errstate(invalid="ignore"):
            ok.append(c & has_peak(sm, v) & ((np.abs(v[:, j_m] - za) <= near) | (r <= noise)))
    n = (w > 0).sum(-1)
    with np.errstate(invalid="ignore", divide="ignore"):
        aic = np.stack(
            [np.where(k, n * np.log(c[1]), np.inf) for c, k in zip(cand, ok, strict=True)]
        )
    aic[0] -= AIC_TIE  # another model must be better by more than AIC_TIE
    best = np.argmin(np.where(np.isnan(aic), np.inf, aic), axis=0)
    pick = np.arange(rows.size)
    stack = [np.stack([c[i] for c in cand]) for i in range(1, 5)]
    r, zm, gm, e = (a[best, pick] for a in stack)
    val[rows, i_m], val[rows, i_g] = zm, gm
    se[rows, i_m], se[rows, i_g] = e[:, 0], e[:, 1]
    who = np.array([c[0] for c in cand], dtype=object)[best]
    return np.sqrt(r / nw), who


#: Depth [m] below the thermocline bottom that the column fit reaches: the larger of
#: this many thermocline thicknesses and :data:`COLUMN_PAD`.
COLUMN_SPAN = 3.0
#: Least depth [m] the column fit reaches below the thermocline bottom.
COLUMN_PAD = 10.0
#: Least half-width [m] of the interval in which the column fit holds its peak (around
#: the peak fit's ``z_max_gradient``); the interval is the peak fit's thermocline
#: ``[z_top, z_bottom]`` when wider: a sharp step inside a wide metalimnion sets the
#: reported peak (:data:`PEAK_STAGE`), not the shape of the column.
COLUMN_HOLD = 0.05
#: Times the column stage extends its column to cover the range it describes (see
#: :func:`_column_stage`).
COLUMN_EXTEND = 2
#: Width pairs of ``starts`` the column stage tries (None: all; its start is the peak fit's peak
#: with the data's half-height widths, and the data's 10 % edges are a second start): the
#: first five (the guessed upper width with the lower one scaled by each factor; the cost
#: of the column stage on the tanh benchmark casts 0.6 -> 0.15 s per 1000, the tuning
#: table's column figures within two profiles of all 25).
COLUMN_STARTS = 5
#: The column stage's restarts allow the misfit of the model's shape
#: (:func:`~ctdkit.thermocline.solver.restart_cases` with ``shape=True``), as the peak stage's.
COLUMN_SHAPE = True
#: Parameters the two-stage fit takes from the peak (window) stage; all others come
#: from the column stage.
PEAK_STAGE = ("z_max_gradient", "max_gradient")
#: Parameters that describe the layers above and below the thermocline: only a column
#: fit reports them (a window's are extrapolations: NaN where the column fit fails).
LAYER_PARAMS = (
    "surface_temperature",
    "gradient_above",
    "gradient_below",
    "gradient_mixed",
    "gradient_deep",
)
#: Least number of levels [count] a layer thicker than :data:`LAYER_EXTENT` needs in the
#: column fit for its parameters to be reported (none is never enough): with one level
#: (an Argo profile's 10 m levels over a thin mixed layer) its gradient, and so the
#: surface temperature, are extrapolations with standard errors of 10⁵–10⁸ (NaN and a
#: note instead).
LAYER_LEVELS = 2
#: Thickness [m] of a layer below which one level is enough (:data:`LAYER_LEVELS`): a mixed
#: layer of zero thickness (``z_top`` at the surface) has nothing to extrapolate.
LAYER_EXTENT = 1.0
#: The layer parameters of the mixed layer (above ``z_top``); the others are the deep layer's.
_ABOVE = ("surface_temperature", "gradient_above", "gradient_mixed")


def gather_window(zs, ts, ws, inwin):
    """Each cast's levels in ``inwin`` packed into the first columns (weights 0 elsewhere).

    The batch is then only as wide as the widest window, not as the longest cast.
    Compiled (:data:`GATHER_LOOP`) when numba is available: the same copies.
    """
    if GATHER_LOOP is not None and inwin.shape[-1]:
        return GATHER_LOOP(zs, ts, ws, inwin)
    m = inwin.shape[-1]
    has = inwin.any(-1)
    first = np.where(has, np.argmax(inwin, axis=-1), 0)
    last = np.where(has, m - 1 - np.argmax(inwin[:, ::-1], axis=-1), 0)
    width = max(int((last - first).max(initial=0)) + 1, 1)
    cols = np.minimum(first[:, None] + np.arange(width)[None, :], m - 1)
    inside = np.arange(width)[None, :] <= (last - first)[:, None]
    zs, ts, ws = (np.take_along_axis(a, cols, axis=-1) for a in (zs, ts, ws))
    inwin = np.take_along_axis(inwin, cols, axis=-1) & inside
    return np.where(inwin, zs, 0.0), np.where(inwin, ts, 0.0), np.where(inwin, ws, 0.0), inwin


def _gather_loop(zs, ts, ws, inwin):
    """The loop of :func:`gather_window` (numba): two passes per cast, no index arrays."""
    n, m = inwin.shape
    first = np.zeros(n, dtype=np.int64)
    span = np.zeros(n, dtype=np.int64)
    width = 1
    for i in range(n):
        lo, hi = -1, -1
        for j in range(m):
            if inwin[i, j]:
                if lo < 0:
                    lo = j
                hi = j
        if lo >= 0:
            first[i], span[i] = lo, hi - lo
            width = max(width, hi - lo + 1)
    zo, to, wo = np.zeros((n, width)), np.zeros((n, width)), np.zeros((n, width))
    io = np.zeros((n, width), dtype=np.bool_)
    for i in range(n):
        for c in range(span[i] + 1):
            j = min(first[i] + c, m - 1)
            if inwin[i, j]:
                io[i, c] = True
                zo[i, c], to[i, c], wo[i, c] = zs[i, j], ts[i, j], ws[i, j]
    return zo, to, wo, io


#: The compiled loop of :func:`gather_window` (None without numba: the numpy path).
GATHER_LOOP = njit(_gather_loop)


def _fitted_range(z, w):
    """Shallowest and deepest depth [m] of the levels with weight > 0 of each cast."""
    fitted = np.where(w > 0, z, np.nan)
    with np.errstate(invalid="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return np.nanmin(fitted, axis=-1), np.nanmax(fitted, axis=-1)


def _binned_rmse(mdl, pub, zs, ts, lo, hi):
    """RMS difference [°C] between the model and the 1 m-binned cast over [lo, hi] per cast."""
    from ctdkit.binning import bin_edges, bin_index, bin_mean

    if not np.isfinite(zs).any():
        return np.full(zs.shape[0], np.nan)
    edges = bin_edges(zs, 1.0)
    idx = bin_index(zs, edges)
    tb, cnt = bin_mean(idx, ts, edges.size - 1)
    zb, _ = bin_mean(idx, zs, edges.size - 1)
    # the model at each bin's mean sample depth (not its centre: a bin's mean
    # temperature belongs to the mean depth of its samples)
    zb0 = np.where(cnt > 0, zb, 0.0)
    if mdl.name == "six-parameter" and SIX_TEMPERATURE is not None:
        model = SIX_TEMPERATURE(zb0, np.ascontiguousarray(pub), np.empty(zb0.shape))
    else:
        model = mdl.temperature(zb0, **mdl._kw(pub))
    with np.errstate(invalid="ignore"):
        use = (cnt > 0) & (zb >= lo[:, None] - 0.5) & (zb <= hi[:, None] + 0.5)
        d2 = np.where(use, (model - tb) ** 2, 0.0)
        return np.sqrt(d2.sum(-1) / np.maximum(use.sum(-1), 1)) + np.where(use.any(-1), 0, np.nan)


def _edge_guess(g: Guess, centre: FloatArray) -> Guess:
    """The guess whose half-height points put the model's thermocline ends at the data's edges.

    ``Guess.edge_top``/``edge_bottom`` (:data:`EDGE_FRACTION` of the peak) are where a
    parabolic arc of the six-parameter model ends; its half height is at
    ``1/sqrt(2)`` of the arc from the peak (as :meth:`SixParameterModel.guess` assumes).
    """
    et = np.minimum(g.edge_top, centre - 0.5 * g.spacing)
    eb = np.maximum(g.edge_bottom, centre + 0.5 * g.spacing)
    top = centre - (centre - et) / np.sqrt(2.0)
    bottom = centre + (eb - centre) / np.sqrt(2.0)
    return Guess(**{**g.__dict__, "z_max": centre, "z_top": top, "z_bottom": bottom})


#: A cold surface layer: the shallowest level is more than this [°C] colder than the
#: warmest level above the thermocline (the ΔT of :func:`ctdkit.mixed_layer_depth`, de
#: Boyer Montégut et al. 2004: a layer that differs by more is not the mixed layer).
COLD_SURFACE = 0.2


def cold_surface(zs, ts, ws, zlo, ztop, noise):
    """Where the column starts below a cold surface layer, and how much colder that layer is.

    A down cast whose first levels are colder than the mixed layer below them (a soak
    at the surface, a sensor still equilibrating, a cold skin) is not described by a
    straight mixed layer: the column fit bends its mixed layer up to them and
    ``surface_temperature`` is theirs.  Where the shallowest level (of ``zs``/``ts``
    with weight ``ws`` > 0, from ``zlo`` [m]) is more than :data:`COLD_SURFACE` colder
    than the warmest level above ``ztop`` [m] (the peak fit's thermocline top; and by
    more than twice the tolerance below), the column starts at the first level within
    ``max(COLD_SURFACE / 4, 3 noise)`` of that warmest one — when that level is not
    the shallowest and lies in the upper half of the layer above
    ``ztop`` (a layer warming with depth all the way to the thermocline, an Arctic
    cast, has no mixed layer to start at, and is left as it is).

    Parameters
    ----------
    zs, ts : numpy.ndarray
        Depths [m] (positive down, increasing along the last axis) and temperatures
        [°C] of the sorted levels, shape ``(n_casts, n_levels)``.
    ws : numpy.ndarray
        Weights of the levels (0: not a level of the cast), the shape of ``zs``.
    zlo : numpy.ndarray
        Where each cast's column would start [m], shape ``(n_casts,)``.
    ztop : numpy.ndarray
        Top of each cast's thermocline from its peak fit [m], shape ``(n_casts,)``.
    noise : numpy.ndarray
        Noise of each cast's temperatures [°C] (NaN: none known), shape ``(n_casts,)``.

    Returns
    -------
    start : numpy.ndarray
        Depth [m] where the column starts (``zlo`` where there is no cold layer).
    deficit : numpy.ndarray
        Warmest minus shallowest temperature [°C] where there is one, else NaN.

    Examples
    --------
    >>> import numpy as np
    >>> z = np.arange(0.0, 30.0, 0.25)[None, :]
    >>> t = np.where(z < 0.75, 25.3 + 1.8 * z, 26.7) - 3 * (z > 10)
    >>> ztop, noise = np.full(1, 9.0), np.zeros(1)
    >>> start, deficit = cold_surface(z, t, np.ones_like(z), np.zeros(1), ztop, noise)
    >>> float(start[0]), round(float(deficit[0]), 2)
    (0.75, 1.4)
    """
    n, m = zs.shape
    rows = np.arange(n)
    with np.errstate(invalid="ignore"):
        above = (ws > 0) & (zs >= zlo[:, None]) & (zs < ztop[:, None])
        tm = np.where(above, ts, -np.inf)
        tmax = tm.max(axis=-1, initial=-np.inf)
        first = np.argmax(above, axis=-1)
        deficit = tmax - np.where(above.any(-1), ts[rows, first], np.inf)
        tol = np.maximum(0.25 * COLD_SURFACE, 3 * np.nan_to_num(noise))
        warm = above & (tm >= (tmax - tol)[:, None])
        start = zs[rows, np.argmax(warm, axis=-1)]
        upper = (start > zlo) & (start - zlo < 0.5 * (ztop - zlo))
        cold = (deficit > np.maximum(COLD_SURFACE, 2 * tol)) & upper
    return np.where(cold, start, zlo), np.where(cold, deficit, np.nan)


def _column_fit(mdl, zs, ts, ws, guesses, zlo, hi, lm, starts, restart, held):
    """The lowest-cost fit over ``[zlo, hi]`` of the starts of each guess of ``guesses``.

    The first guess gets the first :data:`COLUMN_STARTS` width pairs of ``starts``
    (those after the first only where its first fit leaves residuals above ``restart``
    noise levels); the others one start each.  Returns values, errors, RSS, status,
    iterations, the number of levels, the depth range of the levels fitted and the RMSE.
    """
    with np.errstate(invalid="ignore"):
        inwin = (ws > 0) & (zs >= zlo[:, None]) & (zs <= hi[:, None])
    zc, tc, wc, _ = gather_window(zs, ts, ws, inwin)
    best = None
    for k, g in enumerate(guesses):
        sub = starts[:COLUMN_STARTS] if k == 0 else starts[:1]
        fit = nonlinear_fit(
            mdl, zc, tc, wc, g, zlo, hi, lm, sub, restart, peak=held, shape=COLUMN_SHAPE
        )
        if best is None:
            best = list(fit)
            continue
        with np.errstate(invalid="ignore"):
            take = fit[3] & (~best[3] | (fit[2] < best[2]))
        for i in range(4):
            best[i][take] = fit[i][take]
        best[4] = best[4] + fit[4]
    dmin, dmax = _fitted_range(zc, wc)
    rm = np.sqrt(best[2] / np.maximum(wc.sum(-1), 1e-300))
    return (*best, (wc > 0).sum(-1), dmin, dmax, rm)


def _column_status(mdl, names, fit, zm, lm, max_rmse):
    """Status codes of column fits (``fit`` from :func:`_column_fit`; ``zm``: reported peaks)."""
    val, conv, rm = fit[0], fit[3], fit[8]
    i_t, i_b = names.index("z_top"), names.index("z_bottom")
    st = np.where(conv, _OK, _NOCONV)
    st = np.where((st == _OK) & ~has_peak(mdl, val), _NOPEAK, st)
    # the reported peak is the peak stage's: a column whose layers do not bracket it
    # (a sigmoid's free centre can leave it) describes another thermocline
    with np.errstate(invalid="ignore"):
        brackets = (val[:, i_t] < zm) & (zm < val[:, i_b])
    st = np.where((st == _OK) & ~brackets, _NOPEAK, st)
    if max_rmse is not None and lm["loss"] == "linear":
        with np.errstate(invalid="ignore"):
            st = np.where((st == _OK) & (rm > max_rmse), _POOR, st)
    return st


def _column_stage(out, rows, mdl, zs, ts, ws, g, zlo, zhi, *, lm, starts, restart, max_rmse):
    """Fit the model to the whole column of the casts ``rows`` whose peak fit succeeded.

    The column runs from the shallowest level (below a cold surface layer,
    :func:`cold_surface`) to :data:`COLUMN_SPAN` thermocline
    thicknesses (at least :data:`COLUMN_PAD` m) below the peak fit's bottom; the peak
    is held inside the peak fit's thermocline (at least :data:`COLUMN_HOLD` around
    the peak fit's peak; for a model whose peak parameter is the maximum-gradient
    depth, ``peak_is_max``; a sigmoid starts there), so the drawn model's own peak
    (``model_values``) may differ from the reported one.  Two guesses start it: the
    data's half-height widths (:data:`COLUMN_STARTS` width pairs of ``starts``) and the data's
    thermocline edges (:func:`_edge_guess`, one start); the lower cost wins.
    Where the range the fit describes, down to ``z_bottom + (z_bottom - z_top)``,
    reaches below the levels it was fitted to, or where its "deep layer" is still
    thermocline (``gradient_below`` above :data:`EDGE_FRACTION` of its own peak), and
    the cast goes deeper, the column is extended (to :data:`COLUMN_SPAN` of the column
    fit's own thicknesses below its bottom, and at least :data:`COLUMN_PAD` m below the
    last column) and refitted, up to :data:`COLUMN_EXTEND` times; a longer column that
    no longer fits (status not 0) keeps the shorter one.  A layer that holds no level of
    the column (its ``z_bottom`` below its deepest level, or ``z_top`` above its
    shallowest), or fewer than :data:`LAYER_LEVELS` over more than :data:`LAYER_EXTENT`,
    reports no parameters.
    Where the column fit succeeds its parameters replace those of the peak fit except
    :data:`PEAK_STAGE`.
    """
    names = param_names(mdl)
    i_t, i_b, i_m = (names.index(k) for k in ("z_top", "z_bottom", "z_max_gradient"))
    peak = out["values"][rows]
    zt, zb, zm = peak[:, i_t], peak[:, i_b], peak[:, i_m]
    zlo, cold = cold_surface(zs, ts, ws, zlo, zt, g.noise)
    thick = np.maximum(zb - zt, np.maximum(2 * g.spacing, 1.0))
    hi = np.minimum(zhi, zb + np.maximum(COLUMN_SPAN * thick, COLUMN_PAD))
    centre = np.where(np.isfinite(zm), zm, g.z_max)
    guesses = [Guess(**{**g.__dict__, "z_max": centre}), _edge_guess(g, centre)]
    held = None
    if mdl.peak_is_max:
        held = (np.minimum(zt, centre - COLUMN_HOLD), np.maximum(zb, centre + COLUMN_HOLD))
    fit = list(_column_fit(mdl, zs, ts, ws, guesses, zlo, hi, lm, starts, restart, held))
    st = _column_status(mdl, names, fit, zm, lm, max_rmse)
    val, dmax = fit[0], fit[7]
    i_g = names.index("max_gradient")
    i_d = next(i for i, k in enumerate(names) if k in ("gradient_below", "gradient_deep"))
    stop = np.zeros(rows.size, dtype=bool)  # an extension that did not fit: not again
    for _ in range(COLUMN_EXTEND):
        vt, vb = val[:, i_t], val[:, i_b]
        with np.errstate(invalid="ignore"):
            # the described range below the levels, or a "deep layer" that is still
            # thermocline (its gradient above EDGE_FRACTION of the peak)
            short = (vb + (vb - vt) > dmax + g.spacing) | (
                val[:, i_d] > EDGE_FRACTION * val[:, i_g]
            )
            short &= (st == _OK) & (zhi > dmax + g.spacing) & ~stop
        idx = np.flatnonzero(short)
        if not idx.size:
            break
        thick = np.maximum(vb[idx] - vt[idx], np.maximum(2 * g.spacing[idx], 1.0))
        deeper = np.maximum(vb[idx] + COLUMN_SPAN * thick, dmax[idx]) + COLUMN_PAD
        hi[idx] = np.minimum(zhi[idx], deeper)
        part = _column_fit(
            mdl,
            zs[idx],
            ts[idx],
            ws[idx],
            [x.take(idx) for x in guesses],
            zlo[idx],
            hi[idx],
            lm,
            starts,
            restart,
            None if held is None else (held[0][idx], held[1][idx]),
        )
        fit[4][idx] += part[4]
        # a longer column that no longer fits keeps the shorter one
        take = _column_status(mdl, names, part, zm[idx], lm, max_rmse) == _OK
        for i, v in enumerate(part):
            if i != 4:
                fit[i][idx[take]] = v[take]
        stop[idx[~take]] = True
    val, se, _, conv, it, nlev, dmin, dmax, rm = fit
    out["column_status"][rows] = st
    out["n_iter"][rows] += it
    good = st == _OK
    r = rows[good]
    keep = [i for i, k in enumerate(names) if k not in PEAK_STAGE]
    layer = [i for i, k in enumerate(names) if k in LAYER_PARAMS]
    vg, lo, hi = val[good], dmin[good], dmax[good]
    out["model_values"][r] = vg
    out["values"][np.ix_(r, keep)] = vg[:, keep]
    out["stderr"][np.ix_(r, keep)] = se[good][:, keep]
    out["rmse"][r] = rm[good]
    out["n"][r] = nlev[good]
    # the range the model describes: the column it was fitted to
    out["depth_min"][r], out["depth_max"][r] = lo, hi
    out["cold_surface"][r] = cold[good]
    # a failed column: the layer parameters would be the window's extrapolations
    bad = rows[~good]
    out["values"][np.ix_(bad, layer)] = np.nan
    out["stderr"][np.ix_(bad, layer)] = np.nan
    # a layer with fewer than LAYER_LEVELS levels fitted in it (the cast ends inside the
    # thermocline, or one coarse level above z_top): its gradient is not determined and its
    # parameters are the thermocline's extrapolation, not measured (the drawn model keeps them)
    zg, tg = zs[good], ts[good]
    vt, vb = vg[:, i_t], vg[:, i_b]
    with np.errstate(invalid="ignore"):
        used = (ws[good] > 0) & np.isfinite(tg)
        n_above = (used & (zg >= lo[:, None] - 1e-6) & (zg < vt[:, None])).sum(-1)
        n_below = (used & (zg > vb[:, None]) & (zg <= hi[:, None] + 1e-6)).sum(-1)
        # no level in the layer, or fewer than LAYER_LEVELS over a layer thicker than
        # LAYER_EXTENT (the mixed layer from the surface, where surface_temperature is
        # given, to z_top; the deep layer from z_bottom to the deepest level)
        beyond = (
            (vt < lo - 1e-6) | ((n_above < LAYER_LEVELS) & (vt > LAYER_EXTENT)),
            (vb > hi + 1e-6) | ((n_below < LAYER_LEVELS) & (hi - vb > LAYER_EXTENT)),
        )
    for side, names_ in ((0, _ABOVE), (1, tuple(k for k in LAYER_PARAMS if k not in _ABOVE))):
        cols = [i for i, k in enumerate(names) if k in names_]
        thin = r[beyond[side]]
        out["values"][np.ix_(thin, cols)] = np.nan
        out["stderr"][np.ix_(thin, cols)] = np.nan
    # described range: the surface (shallowest level) to z_bottom + (z_bottom - z_top)
    out["rmse_column"][r] = _binned_rmse(mdl, vg[:, : len(mdl.params)], zg, tg, lo, vb + (vb - vt))
