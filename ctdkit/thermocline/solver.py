"""Batched Levenberg–Marquardt for the thermocline models (per-cast damping, bounds, losses)."""

from __future__ import annotations

from collections.abc import Callable
from typing import Literal

import numpy as np

from ctdkit._numba import LazyKernel, jit
from ctdkit._typing import FloatArray
from ctdkit.thermocline.guess import Guess
from ctdkit.thermocline.models import DERIVED, FUSED, ThermoclineModel, param_names
from ctdkit.thermocline.rows import noise_level

__all__ = [
    "HOLD",
    "LOSSES",
    "MISFIT",
    "SHAPE",
    "STALL",
    "Loss",
    "cast_loop",
    "cast_noise",
    "cholesky_solver",
    "has_peak",
    "hold_peak",
    "nonlinear_fit",
    "restart_cases",
    "small_solver",
    "width_pairs",
]

Loss = Literal["linear", "soft_l1", "huber", "cauchy"]
#: Damping at which the Levenberg–Marquardt iteration of a cast has stalled (no downhill
#: step left): it stops, not converged.
STALL = 1e12
#: Use the compiled per-cast loop (:data:`CAST_LOOP`) where a model has one; False: the
#: batched numpy loop (the reference the tests compare it with).
COMPILED_LOOP = True

#: Robust losses: rho(s), rho'(s) of the squared scaled residual s.
LOSSES: dict[str, Callable[[FloatArray], tuple[FloatArray, FloatArray]]] = {
    # rho(s), rho'(s) of the squared scaled residual s (as scipy.optimize.least_squares)
    "linear": lambda s: (s, np.ones_like(s)),
    "soft_l1": lambda s: (2 * (np.sqrt(1 + s) - 1), 1 / np.sqrt(1 + s)),
    "huber": lambda s: (
        np.where(s <= 1, s, 2 * np.sqrt(s) - 1),
        np.where(s <= 1, 1.0, 1 / np.sqrt(np.maximum(s, 1))),
    ),
    "cauchy": lambda s: (np.log1p(s), 1 / (1 + s)),
}


def _solve(a: FloatArray, g: FloatArray) -> FloatArray:
    """Solve the batch of small systems ``a x = g`` (singular ones by least squares)."""
    try:
        return np.linalg.solve(a, g[..., None])[..., 0]
    except np.linalg.LinAlgError:
        return np.einsum("nij,nj->ni", np.linalg.pinv(a), g)


def _lm(
    model: ThermoclineModel,
    z: FloatArray,
    t: FloatArray,
    w: FloatArray,
    theta: FloatArray,
    lo: FloatArray,
    hi: FloatArray,
    zlo: FloatArray,
    *,
    loss: str,
    f_scale: float,
    max_iter: int,
    ftol: float,
    xtol: float,
    src: np.ndarray | None = None,
) -> tuple[FloatArray, ...]:
    """Batched Levenberg–Marquardt with per-cast damping and box bounds (projection).

    Row ``i`` of ``theta`` (and of ``lo``, ``hi``, ``zlo``) fits the cast ``src[i]`` of
    ``z``/``t``/``w`` (default: cast ``i``): several starts of one cast share its data.
    """
    rho = LOSSES[loss]
    n, p = theta.shape
    src = np.arange(n) if src is None else src
    theta = model.project(np.clip(theta, lo, hi), zlo)
    # the compiled loop calls the model's fused kernel: only where the model has one
    fused_loop = loss == "linear" and COMPILED_LOOP and model.name in FUSED
    loop = CAST_LOOP.get(model.name) if fused_loop else None
    if loop is not None:
        return loop(
            z,
            t,
            w,
            src.astype(np.int64),
            np.ascontiguousarray(theta),
            lo,
            hi,
            zlo,
            np.array(model.amplitudes, dtype=np.int64),
            max_iter,
            ftol,
            xtol,
        )
    lam = np.full(n, 1e-3)
    done = np.zeros(n, dtype=bool)
    conv = np.zeros(n, dtype=bool)
    iters = np.zeros(n, dtype=np.int64)

    fused = FUSED.get(model.name) if loss == "linear" else None

    def state(rows, th):
        rows = src[rows]
        if fused is not None:
            cost = np.empty(rows.size)
            a = np.empty((rows.size, p, p))
            grad = np.empty((rows.size, p))
            fused(z, t, w, rows, np.ascontiguousarray(th), cost, a, grad)
            return cost, a, grad
        ww = w[rows]
        f, jac = model.evaluate(z[rows], th)
        r = f - t[rows]
        if loss == "linear":
            sw = np.sqrt(ww)
            rw = r * sw
            cost = (rw * rw).sum(-1)
        else:
            s = (r / f_scale) ** 2
            rs, drs = rho(s)
            cost = (ww * rs).sum(-1) * f_scale**2
            sw = np.sqrt(ww * drs)
            rw = r * sw
        jac *= sw[:, None, :]
        a = np.matmul(jac, jac.transpose(0, 2, 1))
        grad = np.matmul(jac, rw[:, :, None])[:, :, 0]
        return cost, a, grad

    cost, a, grad = state(np.arange(n), theta)
    lin = list(model.amplitudes)
    if lin:
        # T is linear in the amplitudes: solve them exactly at the starting depths and widths
        # (one Gauss-Newton step restricted to them), a start consistent with the data
        ok = np.flatnonzero(np.isfinite(cost))
        sub = a[ok][:, lin][:, :, lin]
        sub = (
            sub
            + 1e-12 * np.eye(len(lin)) * np.maximum(np.einsum("nii->ni", sub), 1e-300)[:, :, None]
        )
        th = theta[ok].copy()
        th[:, lin] -= _solve(sub, grad[ok][:, lin])
        c1, a1, g1 = state(ok, th)
        keep = np.isfinite(c1) & (c1 < cost[ok])
        idx = ok[keep]
        theta[idx], cost[idx], a[idx], grad[idx] = th[keep], c1[keep], a1[keep], g1[keep]
    act = np.flatnonzero(np.isfinite(cost))
    done[~np.isfinite(cost)] = True
    eye = np.eye(p)
    for _ in range(max_iter):
        if act.size == 0:
            break
        iters[act] += 1
        aa, gg = a[act], grad[act]
        diag = np.einsum("nii->ni", aa)
        damp = aa + (lam[act, None] * np.maximum(diag, 1e-12))[:, :, None] * eye
        step = -_solve(damp, gg)
        new = model.project(np.clip(theta[act] + step, lo[act], hi[act]), zlo[act])
        step = new - theta[act]
        # reduction of the cost predicted by the linearised model for this step
        pred = -(2 * (gg * step).sum(-1) + np.einsum("ni,nij,nj->n", step, aa, step))
        flat = pred <= ftol * np.maximum(cost[act], 1e-300)
        c_new, a_new, g_new = state(act, new)
        better = np.isfinite(c_new) & (c_new <= cost[act])
        idx = act[better]
        dx = np.abs(new[better] - theta[idx]).max(-1) / (1 + np.abs(theta[idx]).max(-1))
        df = cost[idx] - c_new[better]
        theta[idx] = new[better]
        a[idx], grad[idx] = a_new[better], g_new[better]
        small = (df <= ftol * np.maximum(cost[idx], 1e-300)) | (dx <= xtol) | (c_new[better] == 0)
        cost[idx] = c_new[better]
        lam[idx] = np.maximum(lam[idx] / 5.0, 1e-12)
        worse = act[~better]
        lam[worse] *= 8.0
        stuck = worse[lam[worse] > STALL]
        # a step predicted to gain nothing is a minimum, unless only a damping of 1e12 or
        # more made it so small (a stall)
        flat = flat & ~better & (lam[act] < STALL)
        flat_idx = act[flat]
        conv[flat_idx] = True
        done[flat_idx] = True
        conv[idx[small]] = True
        # a stall (no downhill step left at damping >= 1e12) is not a verified minimum: the cast
        # leaves the batch unconverged
        done[idx[small]] = True
        done[stuck] = True
        act = act[~done[act]]
    return theta, conv, iters, a, cost


def small_solver(p: int) -> Callable[..., bool]:
    """A solver of one ``p``×``p`` system ``a x = b``: Gaussian elimination with partial pivoting.

    The returned ``solve(a, b, m, x)`` takes work arrays ``m`` and ``x`` of the shapes
    of ``a`` and ``b`` (``x`` holds the solution) and returns True; a singular system
    (a zero or NaN pivot) is solved by least squares (``pinv``, as :func:`_solve`) and
    returns False.  Compiled with numba when available, with ``p`` a constant of the
    compiled code (its loops unrolled: a 7×7 system in ~230 ns instead of ~370 ns for
    the same loop over a run-time size, every operation the same and in the same order,
    so the same bits).

    Examples
    --------
    >>> import numpy as np
    >>> solve = small_solver(2)
    >>> a, b = np.array([[2.0, 1.0], [1.0, 3.0]]), np.array([3.0, 5.0])
    >>> x = np.empty(2)
    >>> bool(solve(a, b, np.empty((2, 2)), x)), x.round(12).tolist()
    (True, [0.8, 1.4])
    """

    def solve(a, b, m, x):
        for r in range(p):
            for k in range(p):
                m[r, k] = a[r, k]
            x[r] = b[r]
        for c in range(p):
            piv = c
            big = abs(m[c, c])
            for r in range(c + 1, p):
                v = abs(m[r, c])
                if v > big:
                    piv, big = r, v
            if not m[piv, c] != 0.0:  # zero or NaN pivot: singular
                x[:] = np.linalg.pinv(a) @ b
                return False
            if piv != c:
                for k in range(p):
                    tmp = m[c, k]
                    m[c, k] = m[piv, k]
                    m[piv, k] = tmp
                tmp = x[c]
                x[c] = x[piv]
                x[piv] = tmp
            mcc, xc = m[c, c], x[c]
            for r in range(c + 1, p):
                f = m[r, c] / mcc
                for k in range(c, p):
                    m[r, k] -= f * m[c, k]
                x[r] -= f * xc
        for c in range(p - 1, -1, -1):
            acc = x[c]
            for k in range(c + 1, p):
                acc -= m[c, k] * x[k]
            x[c] = acc / m[c, c]
        return True

    return jit(solve)


def cholesky_solver(p: int) -> Callable[..., bool]:
    r"""A solver of one symmetric positive definite ``p``×``p`` system ``a x = b`` (Cholesky).

    As :func:`small_solver` (work arrays ``m``, ``x``; ``p`` a constant of the compiled
    code), for the damped normal equations of a Levenberg–Marquardt step, which are
    positive definite (:math:`J^\top W J` plus a positive diagonal): the factor
    :math:`a = L L^\top` and two triangular solves, about half the operations of the
    elimination (a 7×7 system in ~155 ns instead of ~230 ns; the solutions agree to
    rounding: median 5·10⁻¹⁴ relative on the restart batch of the resampled real casts).
    A pivot that is not positive (``a`` not positive definite to rounding, or NaN) stops
    it: it returns False and ``x`` is not the solution (solve with :func:`small_solver`).

    Examples
    --------
    >>> import numpy as np
    >>> solve = cholesky_solver(2)
    >>> a, b = np.array([[2.0, 1.0], [1.0, 3.0]]), np.array([3.0, 5.0])
    >>> x = np.empty(2)
    >>> bool(solve(a, b, np.empty((2, 2)), x)), x.round(12).tolist()
    (True, [0.8, 1.4])
    """

    def solve(a, b, m, x):
        for j in range(p):
            s = a[j, j]
            for k in range(j):
                s -= m[j, k] * m[j, k]
            if not s > 0.0:  # not positive definite (or NaN)
                return False
            d = np.sqrt(s)
            m[j, j] = d
            inv = 1.0 / d
            for i in range(j + 1, p):
                s = a[i, j]
                for k in range(j):
                    s -= m[i, k] * m[j, k]
                m[i, j] = s * inv
        for i in range(p):
            s = b[i]
            for k in range(i):
                s -= m[i, k] * x[k]
            x[i] = s / m[i, i]
        for i in range(p - 1, -1, -1):
            s = x[i]
            for k in range(i + 1, p):
                s -= m[k, i] * x[k]
            x[i] = s / m[i, i]
        return True

    return jit(solve)


def _take(cur, a, grad, th, a1, g1, p):
    """The trial state (``th``, ``a1``, ``g1``: the kernel's output) made the current one.

    Element by element: numba's slice assignments cost more than the copies.
    """
    for u in range(p):
        cur[u] = th[0, u]
        grad[u] = g1[0, u]
        for v in range(p):
            a[u, v] = a1[0, u, v]


_take = jit(_take, inline=True)


#: The compiled loop's solvers and kernels, globals: numba's disk cache keys a closure by
#: its cells, and a dispatcher pickles with an id of its process (a loop that captured
#: them was compiled again in every process, ~5 s).  The kernels are swapped for their
#: dispatchers before the loop is compiled (:class:`_CastLoop`).
_chol7, _ge7, _chol6, _ge6, _ge4 = (
    cholesky_solver(7),
    small_solver(7),
    cholesky_solver(6),
    small_solver(6),
    small_solver(4),
)
_six_kernel, _tanh_kernel = FUSED.get("six-parameter"), FUSED.get("tanh")


def cast_loop(p: int, six: bool) -> Callable[..., tuple]:
    """:func:`_lm` (linear loss) of the six-parameter (``six``) or the tanh model, cast by cast.

    Returns the loop to compile, ``loop(z, t, w, src, theta, lo, hi, zlo, lin, max_iter,
    ftol, xtol)`` → ``theta, conv, iters, a, cost``, for ``p`` parameters (7 or 6): the
    same iteration as the batched numpy loop (amplitudes solved first, damping /5 on a
    downhill step and ×8 otherwise, the same stops), compiled: no per-iteration array
    bookkeeping.  The normal equations are the model's fused kernel's
    (:data:`~ctdkit.thermocline.models.FUSED`); the damped step is solved by
    :func:`cholesky_solver` (:func:`small_solver` where it fails), the four amplitudes
    by :func:`small_solver`; the six-parameter model's projection is
    :meth:`SixParameterModel.project`.  ``p`` and ``six`` are constants of the compiled
    code (its loops unrolled, the other model's branches gone): closed over as numbers
    only, so that numba's disk cache, which keys a closure by its cells, finds it again
    in the next process.
    """

    def loop(z, t, w, src, theta, lo, hi, zlo, lin, max_iter, ftol, xtol):
        n = theta.shape[0]
        nl = lin.size
        conv = np.zeros(n, dtype=np.bool_)
        iters = np.zeros(n, dtype=np.int64)
        a_out = np.zeros((n, p, p))
        cost_out = np.empty(n)
        row = np.empty(1, dtype=np.int64)
        th = np.empty((1, p))
        c1 = np.empty(1)
        a1 = np.empty((1, p, p))
        g1 = np.empty((1, p))
        a = np.empty((p, p))
        grad = np.empty(p)
        cur = np.empty(p)
        damp = np.empty((p, p))
        work = np.empty((p, p))
        step = np.empty(p)
        sub = np.empty((nl, nl))
        rhs = np.empty(nl)
        wsub = np.empty((nl, nl))
        d = np.empty(nl)
        for i in range(n):
            row[0] = src[i]
            for u in range(p):
                cur[u] = th[0, u] = theta[i, u]
            if six:  # the model's kernel (a constant: the other branch is compiled out)
                _six_kernel(z, t, w, row, th, c1, a1, g1)
            else:
                _tanh_kernel(z, t, w, row, th, c1, a1, g1)
            cost = c1[0]
            _take(cur, a, grad, th, a1, g1, p)
            if np.isfinite(cost) and nl:
                for u in range(nl):
                    rhs[u] = grad[lin[u]]
                    for v in range(nl):
                        sub[u, v] = a[lin[u], lin[v]]
                for u in range(nl):
                    sub[u, u] += 1e-12 * max(sub[u, u], 1e-300)
                _ge4(sub, rhs, wsub, d)
                for u in range(p):
                    th[0, u] = cur[u]
                for u in range(nl):
                    th[0, lin[u]] -= d[u]
                if six:  # the model's kernel (a constant: the other branch is compiled out)
                    _six_kernel(z, t, w, row, th, c1, a1, g1)
                else:
                    _tanh_kernel(z, t, w, row, th, c1, a1, g1)
                if np.isfinite(c1[0]) and c1[0] < cost:
                    cost = c1[0]
                    _take(cur, a, grad, th, a1, g1, p)
            lam = 1e-3
            if np.isfinite(cost):
                for _ in range(max_iter):
                    iters[i] += 1
                    for u in range(p):
                        for v in range(p):
                            damp[u, v] = a[u, v]
                        damp[u, u] += lam * max(a[u, u], 1e-12)
                    # the damped step: Cholesky, the elimination where it fails
                    if six:
                        if not _chol7(damp, grad, work, step):
                            _ge7(damp, grad, work, step)
                    elif not _chol6(damp, grad, work, step):
                        _ge6(damp, grad, work, step)
                    for u in range(p):
                        th[0, u] = min(max(cur[u] - step[u], lo[i, u]), hi[i, u])
                    if six:  # SixParameterModel.project
                        th[0, 5] = min(th[0, 5], np.log(max(th[0, 4] - zlo[i], 1e-3)))
                    # reduction of the cost predicted by the linearised model for this step
                    pred = 0.0
                    for u in range(p):
                        step[u] = th[0, u] - cur[u]
                    for u in range(p):
                        q = 0.0
                        for v in range(p):
                            q += a[u, v] * step[v]
                        pred -= 2.0 * grad[u] * step[u] + step[u] * q
                    flat = pred <= ftol * max(cost, 1e-300)
                    if six:  # the model's kernel (a constant: the other branch is compiled out)
                        _six_kernel(z, t, w, row, th, c1, a1, g1)
                    else:
                        _tanh_kernel(z, t, w, row, th, c1, a1, g1)
                    if np.isfinite(c1[0]) and c1[0] <= cost:
                        dmax, tmax = 0.0, 0.0
                        for u in range(p):
                            dmax = max(dmax, abs(step[u]))
                            tmax = max(tmax, abs(cur[u]))
                        small = (
                            cost - c1[0] <= ftol * max(cost, 1e-300)
                            or dmax / (1.0 + tmax) <= xtol
                            or c1[0] == 0.0
                        )
                        cost = c1[0]
                        _take(cur, a, grad, th, a1, g1, p)
                        lam = max(lam / 5.0, 1e-12)
                        if small:
                            conv[i] = True
                            break
                    else:
                        lam *= 8.0
                        if lam > STALL:
                            break  # a stall: not converged
                        if flat:
                            conv[i] = True
                            break
            for u in range(p):
                theta[i, u] = cur[u]
                for v in range(p):
                    a_out[i, u, v] = a[u, v]
            cost_out[i] = cost
        return theta, conv, iters, a_out, cost_out

    return loop


class _CastLoop(LazyKernel):
    """The lazily compiled cast loop: its global kernels are compiled first.

    numba types the globals of a function when it compiles it, and a
    :class:`~ctdkit._numba.LazyKernel` is no numba type: the fused kernels are
    swapped for their dispatchers just before the loop is compiled.
    """

    def compiled(self):  # noqa: ANN201
        global _six_kernel, _tanh_kernel
        if isinstance(_six_kernel, LazyKernel):
            _six_kernel = _six_kernel.compiled()
        if isinstance(_tanh_kernel, LazyKernel):
            _tanh_kernel = _tanh_kernel.compiled()
        return super().compiled()


#: Compiled per-cast Levenberg–Marquardt by model (linear loss; the batched loop otherwise).
CAST_LOOP = (
    {"six-parameter": _CastLoop(cast_loop(7, True)), "tanh": _CastLoop(cast_loop(6, False))}
    if {"six-parameter", "tanh"} <= set(FUSED)
    else {}
)


#: Relative cost difference below which two starts' fits count as equally good (the
#: one whose peak is nearest the data's is kept): rounding (a few hundred units in the
#: last place of a sum over the levels), not the data.
TIE = 1e-13

#: Misfit of the six-parameter shape on a smooth thermocline of another shape, as a
#: fraction of the temperature drop across it: a free fit whose RMSE is within the noise
#: and this misfit (in quadrature) is not restarted (:func:`restart_cases`).  On the
#: tanh/logistic benchmark casts the first fit's RMSE is 1.2-1.8 % of the drop (median 1.2 %)
#: and 25 starts move 4 peaks of 4050 by more than 0.25 m; chosen on those and the tuning
#: half of ``docs/user/bench_real_casts.txt`` (1 %: linear sum, one glider leg's peak RMSE
#: doubled; 1.5 % in quadrature: the table unchanged).
SHAPE = 0.015

#: The model "fits to the noise" when its RMSE is at most this many noise levels.
MISFIT = 2.0
#: A held peak stays within this many bins (1 m, or the level spacing when coarser)
#: of the binned gradient maximum.
HOLD = 1.0


def has_peak(model: ThermoclineModel, val: FloatArray) -> np.ndarray:
    """Rows of fitted values (:func:`param_names` columns) whose gradient peaks in the thermocline.

    ``z_top < z_max_gradient < z_bottom`` (the three-layer model takes its peak from
    the cubic later), and for the six-parameter model ``max_gradient`` above both
    layer gradients.
    """
    if model.name == "three-layer":
        return np.ones(val.shape[0], dtype=bool)
    names = param_names(model)
    col = {k: val[:, names.index(k)] for k in names}
    with np.errstate(invalid="ignore"):
        ok = (col["z_top"] < col["z_max_gradient"]) & (col["z_max_gradient"] < col["z_bottom"])
        if model.name == "six-parameter":
            ok &= (col["max_gradient"] > col["gradient_above"]) & (
                col["max_gradient"] > col["gradient_below"]
            )
    return ok


def hold_peak(model, z, t, w, g, zlo, zhi, opts, starts, restart, anchor, free, settled=None):
    """Refit the casts whose free fit is misfit-dominated with the peak held at ``g.z_anchor``.

    ``settled``: casts not refitted (their peak comes from another model, see
    :func:`restart_cases`).
    """
    val, se, rss, conv, it = free
    n = z.shape[0]
    held = np.zeros(n, dtype=bool)
    k = model.peak_index
    zm = model.from_public(val[:, : len(model.params)])[:, k]
    h = HOLD * np.maximum(g.spacing, 1.0)
    za = np.clip(g.z_anchor, zlo, zhi)
    with np.errstate(invalid="ignore", divide="ignore"):
        ms = rss / np.maximum(w.sum(-1), 1e-300)
        misfit = ~(ms <= (MISFIT * cast_noise(g, t, w)) ** 2)
        away = ~(np.abs(zm - za) <= h)
    idx = np.flatnonzero(misfit & away & np.isfinite(za) & ~_mask(settled, n))
    if not idx.size:
        return val, se, rss, conv, it, held
    sub = g.take(idx)
    a = za[idx]
    sub = Guess(
        **{
            **sub.__dict__,
            "z_max": a,
            "z_top": np.minimum(sub.z_top, a - 0.5 * sub.spacing),
            "z_bottom": np.maximum(sub.z_bottom, a + 0.5 * sub.spacing),
        }
    )
    v2, s2, r2, c2, i2 = nonlinear_fit(
        model,
        z[idx],
        t[idx],
        w[idx],
        sub,
        zlo[idx],
        zhi[idx],
        opts,
        starts,
        restart,
        peak=(a - h[idx], a + h[idx]),
    )
    with np.errstate(invalid="ignore"):
        take = c2 & (r2 <= (1.0 + anchor) ** 2 * rss[idx]) & has_peak(model, v2)
    it = it.copy()
    it[idx] += i2
    val, se, rss, conv = val.copy(), se.copy(), rss.copy(), conv.copy()
    pick = idx[take]
    val[pick], se[pick], rss[pick], conv[pick] = v2[take], s2[take], r2[take], c2[take]
    held[pick] = True
    return val, se, rss, conv, it, held


def _inverse(a: FloatArray) -> FloatArray:
    """Inverses of a stack of matrices; if one is singular, by least squares (``pinv``).

    A stack with a singular matrix (zero determinant: ``inv`` refuses the stack): the
    inverse of each regular matrix that it reproduces to 1e-9 (``|a·inv - I|``), ``pinv``
    for the others, so that a singular cast costs its own ``pinv``, not the whole stack's.
    """
    try:
        return np.linalg.inv(a)
    except np.linalg.LinAlgError:
        pass
    with np.errstate(invalid="ignore", over="ignore"):
        det = np.linalg.det(a)
    good = np.flatnonzero(np.isfinite(det) & (det != 0))
    inv = np.empty_like(a)
    pinv = np.ones(a.shape[0], dtype=bool)
    if good.size:
        inv[good] = np.linalg.inv(a[good])
        with np.errstate(invalid="ignore", over="ignore"):
            off = np.abs(np.matmul(a[good], inv[good]) - np.eye(a.shape[-1])).max(axis=(-2, -1))
        pinv[good[off <= 1e-9]] = False
    if pinv.any():
        inv[pinv] = np.linalg.pinv(a[pinv])
    return inv


def _stderr_delta(
    model: ThermoclineModel, theta: FloatArray, cov: FloatArray
) -> tuple[FloatArray, FloatArray]:
    """Public+derived values and their standard errors by the delta method."""

    def full(th):
        pub = model.to_public(th)
        der = model.derived(pub)
        keep = [i for i, d in enumerate(DERIVED) if d not in model.params]
        return np.concatenate([pub, der[:, keep]], axis=-1)

    val = full(theta)
    p = theta.shape[1]
    eps = 1e-6 * np.maximum(np.abs(theta), 1.0)
    d = np.empty((theta.shape[0], val.shape[1], p))
    for j in range(p):
        tp, tm = theta.copy(), theta.copy()
        tp[:, j] += eps[:, j]
        tm[:, j] -= eps[:, j]
        d[:, :, j] = (full(tp) - full(tm)) / (2 * eps[:, j : j + 1])
    var = np.einsum("nij,njk,nik->ni", d, cov, d)
    return val, np.sqrt(np.maximum(var, 0.0))


def width_pairs(starts) -> tuple[tuple[float, float], ...]:
    """Every (upper, lower) pair of the width factors, the first factor's pair first."""
    f = [float(x) for x in starts]
    if not f:
        raise ValueError("starts must hold at least one width factor; found ()")
    return ((f[0], f[0]), *((a, b) for a in f for b in f if (a, b) != (f[0], f[0])))


def cast_noise(g: Guess, t: FloatArray, w: FloatArray) -> FloatArray:
    """The noise of each whole cast, else (fewer than 3 levels) of its fit window."""
    out = np.array(g.noise, dtype=np.float64)
    few = np.flatnonzero(~np.isfinite(out))
    if few.size:  # only these (the noise of every window: ~60 ms per 2000 casts and stage)
        out[few] = noise_level(t[few], w[few])
    return out


def _start_thetas(model, g: Guess, factors) -> FloatArray:
    """Starting parameters, one block per factor: the guessed widths scaled by it.

    A factor is a number (both widths) or a pair (upper width, lower width).
    """
    th0 = []
    for f in factors:
        fa, fb = (f, f) if np.ndim(f) == 0 else f
        gs = Guess(
            **{
                **g.__dict__,
                "z_top": g.z_max - fa * (g.z_max - g.z_top),
                "z_bottom": g.z_max + fb * (g.z_bottom - g.z_max),
            }
        )
        th0.append(model.guess(gs))
    theta0 = np.concatenate(th0)
    return np.where(np.isfinite(theta0), theta0, 0.0)


def restart_cases(
    model, g, t, w, cost, theta, zlo, zhi, restart, peak=None, shape=None, settled=None
) -> np.ndarray:
    r"""Casts whose first fit is bad enough to run the further starts (a boolean mask).

    Every fit: the RMSE exceeds ``restart`` noise levels σ (:func:`cast_noise`, from the
    second differences of all the cast's levels).  A free fit (``peak`` None) also needs
    one of the two below; a held fit with ``shape`` True (the column stage, whose peak is
    held inside the peak fit's thermocline) the first:

    * the RMSE exceeds :math:`\sqrt{(\mathrm{restart}\,σ)^2 + (\mathrm{SHAPE}\,ΔT)^2}`:
      the noise plus the misfit of the model's shape (:data:`SHAPE` of the drop ΔT across
      the thermocline, ``Guess.delta_t``), added in quadrature;
    * the fitted peak lies more than :data:`HOLD` bins from the binned gradient maximum
      (``Guess.z_anchor``): the casts :func:`hold_peak` would otherwise hold; not for the
      casts ``settled`` (a mask), whose peak another model gives
      (:func:`~ctdkit.thermocline.batch.settled_casts`).

    A smooth thermocline of another shape than the model's (misfit ≈ 1.3 % of ΔT, peak by
    the binned maximum) keeps its first optimum; a staircase's other step, a wrong width
    or a peak away from the data's maximum is restarted.
    """
    with np.errstate(invalid="ignore", divide="ignore"):
        ms = cost / np.maximum(w.sum(-1), 1e-300)
        lim = (restart * cast_noise(g, t, w)) ** 2
        bad = ~(ms <= lim)
        if peak is None if shape is None else shape:
            far = ~(ms <= lim + (SHAPE * g.delta_t) ** 2)
            if peak is None and model.peak_index is not None:
                zk = theta[:, model.peak_index]
                h = HOLD * np.maximum(g.spacing, 1.0)
                away = ~(np.abs(zk - np.clip(g.z_anchor, zlo, zhi)) <= h)
                far |= away & ~_mask(settled, zk.size)
            bad &= far
    return bad


def _mask(settled, n: int) -> np.ndarray:
    """``settled`` as a boolean mask of ``n`` casts (None: none)."""
    return np.zeros(n, dtype=bool) if settled is None else np.asarray(settled, dtype=bool)


def nonlinear_fit(
    model,
    z,
    t,
    w,
    g,
    zlo,
    zhi,
    opts,
    starts,
    restart,
    peak=None,
    shape=None,
    settled=None,
):
    """Multi-start Levenberg–Marquardt of the casts of a fit window; values, errors, RSS, status.

    ``peak`` (low, high) holds the peak; ``shape`` and ``settled`` are :func:`restart_cases`'.
    """
    n = z.shape[0]
    lo, hi = model.bounds(zlo, zhi, g.spacing)
    if peak is not None:  # the gradient peak held in [peak[0], peak[1]]
        k = model.peak_index
        lo[:, k], hi[:, k] = np.maximum(lo[:, k], peak[0]), np.minimum(hi[:, k], peak[1])
    theta, conv, iters, a, cost = _lm(
        model, z, t, w, _start_thetas(model, g, starts[:1]), lo, hi, zlo, **opts
    )
    if len(starts) > 1:
        # multi-start (one batch) for the casts whose first fit is bad (restart=None: every
        # cast; restart_cases)
        again = np.arange(n)
        if restart is not None:
            again = np.flatnonzero(
                restart_cases(model, g, t, w, cost, theta, zlo, zhi, restart, peak, shape, settled)
            )
        if again.size:
            k = len(starts) - 1
            sub = g.take(again)

            def rep(x):
                return np.concatenate([x[again]] * k)

            th2, cv2, it2, a2, c2 = _lm(
                model,
                z,
                t,
                w,
                _start_thetas(model, sub, starts[1:]),
                rep(lo),
                rep(hi),
                rep(zlo),
                src=np.tile(again, k),
                **opts,
            )
            allc = np.concatenate([cost[again][None], c2.reshape(k, again.size)])
            allc = np.where(np.isfinite(allc), allc, np.inf)
            # of the starts whose cost is the least to rounding (TIE: a peak that is free
            # between two levels), the one whose peak is nearest the data's (g.z_max), else
            # the first: the choice does not depend on rounding
            tied = allc <= allc.min(axis=0) * (1 + TIE)
            if model.peak_index is not None:
                zk = np.concatenate([theta[again][None], th2.reshape(k, again.size, -1)])[
                    :, :, model.peak_index
                ]
                off = np.abs(zk - g.z_max[again])
                tied &= off <= np.where(tied, off, np.inf).min(axis=0)
            best = np.argmax(tied, axis=0)
            pick = (best - 1) * again.size + np.arange(again.size)
            use = best > 0
            iters[again] += it2.reshape(k, again.size).sum(0)
            idx, pk = again[use], pick[use]
            theta[idx], conv[idx], a[idx], cost[idx] = th2[pk], cv2[pk], a2[pk], c2[pk]
    if opts["loss"] == "linear":
        rss = cost  # the cost is the weighted residual sum of squares
    else:
        f, _ = model.evaluate(z, theta)
        rss = (w * np.where(w > 0, f - t, 0.0) ** 2).sum(-1)
    nn = (w > 0).sum(-1)
    dof = np.maximum(nn - theta.shape[1], 1)
    s2 = rss / dof
    cov = _inverse(a) * s2[:, None, None]
    val, se = _stderr_delta(model, theta, cov)
    return val, se, rss, conv, iters
