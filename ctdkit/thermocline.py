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
"""

from __future__ import annotations

import warnings
from collections.abc import Callable, Mapping
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from ctdkit._numba import njit
from ctdkit._typing import ArrayLike, FloatArray
from ctdkit._validation import as_float_array, check_choice, check_positive
from ctdkit.analytic import ParabolaProfile, SigmoidProfile, _cap, sigmoid

__all__ = [
    "MODELS",
    "STATUS_MESSAGES",
    "BatchFit",
    "ThermoclineModel",
    "cubic_max_gradient",
    "fit_arrays",
    "get_model",
    "initial_guess",
    "mixed_layer_depth",
    "thermocline_depth",
]

ModelName = Literal["six-parameter", "three-parameter", "three-layer", "tanh", "logistic"]
Loss = Literal["linear", "soft_l1", "huber", "cauchy"]

#: Status codes of a fit and their messages (``{…}`` filled by the xarray layer).
STATUS_MESSAGES = {
    0: "converged",
    1: "too few points: {n} valid levels in the fit window, need at least {need}",
    2: "no thermocline: temperature drop across the strongest gradient is {delta_t:.3g} °C, "
    "below min_delta_t={min_delta_t} °C",
    3: "did not converge in {max_iter} iterations",
    4: "no maximum gradient inside the thermocline: the fitted peak lies outside "
    "[z_top, z_bottom], the six-parameter gradient does not peak there (max_gradient "
    "not above both gradient_above and gradient_below) or the quadratic gradient has "
    "no maximum (a <= 0)",
    5: "poor fit: RMSE {rmse:.3g} °C exceeds max_rmse={max_rmse} °C (the model does not "
    "describe this cast; too coarse or stepped?)",
    6: "converged with the peak held at the binned gradient maximum (within one bin): "
    "the model does not fit this cast to its noise, so the free peak was not trusted",
}
_OK, _FEW, _FLAT, _NOCONV, _NOPEAK, _POOR, _HELD = 0, 1, 2, 3, 4, 5, 6
#: Status codes that count as a successful fit.
SUCCESS_CODES = (_OK, _HELD)


def _succeeded(status: ArrayLike) -> np.ndarray:
    return np.isin(status, SUCCESS_CODES)


#: Derived quantities every fit reports (NaN where a model does not define them).
DERIVED = ("z_top", "z_bottom", "z_max_gradient", "max_gradient")


# --------------------------------------------------------------------------- models
class ThermoclineModel:
    """A parametric temperature profile T(z) with its gradient and Jacobian.

    Subclasses define ``params`` (public names, in order), ``temperature`` and
    ``gradient`` of the public parameters, and for the fitter an internal
    parameterisation ``theta`` (positive widths as logarithms so that the
    bounds ``z_top < z_max_gradient < z_bottom`` hold by construction).
    """

    name: str = ""
    params: tuple[str, ...] = ()
    #: Internal parameters that are log-widths (their bounds are in metres).
    linear: bool = False
    #: Indices of ``theta`` in which T(z) is linear (solved exactly for the start).
    amplitudes: tuple[int, ...] = ()
    #: Index of ``theta`` that is the depth of the gradient peak (None: no such parameter).
    peak_index: int | None = None

    def temperature(self, z: ArrayLike, **params: ArrayLike) -> FloatArray:
        """Temperature T(z) [°C] of the public parameters (broadcasting)."""
        raise NotImplementedError

    def gradient(self, z: ArrayLike, **params: ArrayLike) -> FloatArray:
        """Gradient G = −dT/dz [°C/m] of the public parameters (broadcasting)."""
        raise NotImplementedError

    # internal parameterisation used by the fitter ---------------------------
    def evaluate(self, z: FloatArray, theta: FloatArray) -> tuple[FloatArray, FloatArray]:
        """T(z) and dT/dθ for internal parameters ``theta`` of shape (n, p)."""
        raise NotImplementedError

    def to_public(self, theta: FloatArray) -> FloatArray:
        """Public parameters (n, p) from internal ones."""
        raise NotImplementedError

    def from_public(self, pub: FloatArray) -> FloatArray:
        """Internal parameters from public ones."""
        raise NotImplementedError

    def bounds(self, zlo: FloatArray, zhi: FloatArray, dz: FloatArray) -> tuple[FloatArray, ...]:
        """Lower and upper bounds (n, p) of ``theta`` for fit windows [zlo, zhi]."""
        raise NotImplementedError

    def guess(self, g: Guess) -> FloatArray:
        """Internal starting parameters from an :class:`Guess`."""
        raise NotImplementedError

    def project(self, theta: FloatArray, zlo: FloatArray) -> FloatArray:
        """Keep ``theta`` feasible beyond its box bounds (default: unchanged)."""
        return theta

    def derived(self, pub: FloatArray) -> FloatArray:
        """``z_top, z_bottom, z_max_gradient, max_gradient`` (n, 4) from public parameters."""
        raise NotImplementedError

    def _kw(self, pub: FloatArray) -> dict[str, FloatArray]:
        return {k: pub[..., i : i + 1] for i, k in enumerate(self.params)}

    def __repr__(self) -> str:
        return f"<ThermoclineModel {self.name!r}: {', '.join(self.params)}>"


def _log_bounds(dz: FloatArray, zlo: FloatArray, zhi: FloatArray) -> tuple[FloatArray, FloatArray]:
    lo = np.log(np.maximum(0.25 * dz, 1e-3))
    hi = np.log(np.maximum(zhi - zlo, 1e-2) * 2.0)
    return lo, hi


class ThreeLayerModel(ThermoclineModel):
    r"""Three-layer piecewise-linear profile (thesis fig. 4.1a, Fiedler's 3-layer model).

    .. math::

        T(z) = T_0 - G_m \min(z, z_t) - G_{th}\,\mathrm{clip}(z - z_t, 0, z_b - z_t)
               - G_d \max(z - z_b, 0)

    Three straight layers — mixed layer (gradient :math:`G_m`), thermocline
    (:math:`G_{th}`, the mean gradient between the break depths) and deep layer
    (:math:`G_d`) — joined continuously at the thermocline top :math:`z_t`
    and bottom :math:`z_b`: five shape parameters plus the surface temperature.
    The gradient is a step function, so the maximum gradient is a *segment*; the
    thesis (§4.2.2) locates the maximum-gradient point with the cubic of fig. 2.6
    fitted between :math:`z_t` and :math:`z_b` (see :func:`cubic_max_gradient`).
    """

    name = "three-layer"
    params = (
        "surface_temperature",
        "z_top",
        "z_bottom",
        "gradient_mixed",
        "gradient_thermocline",
        "gradient_deep",
    )

    def temperature(self, z, **p):  # noqa: D102
        z = as_float_array(z, "z")
        zt, zb = np.asarray(p["z_top"]), np.asarray(p["z_bottom"])
        return (
            p["surface_temperature"]
            - p["gradient_mixed"] * np.minimum(z, zt)
            - p["gradient_thermocline"] * np.clip(z - zt, 0.0, zb - zt)
            - p["gradient_deep"] * np.maximum(z - zb, 0.0)
        )

    def gradient(self, z, **p):  # noqa: D102
        z = as_float_array(z, "z")
        return np.where(
            z < p["z_top"],
            p["gradient_mixed"],
            np.where(z < p["z_bottom"], p["gradient_thermocline"], p["gradient_deep"]),
        ).astype(np.float64)

    amplitudes = (0, 3, 4, 5)

    # theta = t0, z_top, log(width), g_m, g_th, g_d
    def evaluate(self, z, theta):  # noqa: D102
        t0, zt, lw, gm, gt, gd = (theta[:, i : i + 1] for i in range(6))
        w = np.exp(lw)
        zb = zt + w
        above = z < zt
        below = z > zb
        seg = np.clip(z - zt, 0.0, w)
        f = t0 - gm * np.minimum(z, zt) - gt * seg - gd * np.maximum(z - zb, 0.0)
        jac = np.empty((z.shape[0], 6, z.shape[1]))
        jac[:, 0] = 1.0
        jac[:, 1] = np.where(above, 0.0, gt - gm) + np.where(below, gd - gt, 0.0)
        jac[:, 2] = np.where(below, (gd - gt) * w, 0.0)
        jac[:, 3] = -np.minimum(z, zt)
        jac[:, 4] = -seg
        jac[:, 5] = -np.maximum(z - zb, 0.0)
        return f, jac

    def to_public(self, theta):  # noqa: D102
        t0, zt, lw, gm, gt, gd = theta.T
        return np.stack([t0, zt, zt + np.exp(lw), gm, gt, gd], axis=-1)

    def from_public(self, pub):  # noqa: D102
        t0, zt, zb, gm, gt, gd = pub.T
        return np.stack([t0, zt, np.log(np.maximum(zb - zt, 1e-6)), gm, gt, gd], axis=-1)

    def bounds(self, zlo, zhi, dz):  # noqa: D102
        llo, lhi = _log_bounds(dz, zlo, zhi)
        inf = np.full_like(zlo, np.inf)
        return (
            np.stack([-inf, zlo, llo, -inf, -inf, -inf], axis=-1),
            np.stack([inf, zhi, lhi, inf, inf, inf], axis=-1),
        )

    def guess(self, g):  # noqa: D102
        zt, zb = g.z_top, g.z_bottom
        gt = g.delta_t / np.maximum(zb - zt, 1e-6)
        pub = np.stack([g.t0, zt, zb, g.g_above, gt, g.g_below], axis=-1)
        return self.from_public(pub)

    def derived(self, pub):  # noqa: D102
        # the maximum-gradient point comes from the cubic between top and bottom
        nan = np.full(pub.shape[0], np.nan)
        return np.stack([pub[:, 1], pub[:, 2], nan, nan], axis=-1)


class SixParameterModel(ThermoclineModel):
    r"""Six-parameter thermocline with a single gradient peak (thesis fig. 4.1b).

    .. math::

        G(z) = -\frac{dT}{dz} = \begin{cases}
          G_a & z \le z_t \\
          G_a + (G_{max} - G_a)\,(1 - u^2),\ u = \dfrac{z - z_m}{z_m - z_t} & z_t < z \le z_m \\
          G_b + (G_{max} - G_b)\,(1 - u^2),\ u = \dfrac{z - z_m}{z_b - z_m} & z_m < z \le z_b \\
          G_b & z > z_b
        \end{cases}

    and :math:`T(z) = T_0 - \int_0^z G\,dz'` (continuous, piecewise cubic).
    The six shape parameters are the gradient above (:math:`G_a`, mixed layer)
    and below (:math:`G_b`, deep layer) the thermocline, the **maximum gradient**
    :math:`G_{max}` and its **depth** :math:`z_m`, and the thermocline top
    :math:`z_t` and bottom :math:`z_b`; :math:`T_0` is the surface temperature.
    The gradient rises along a parabolic arc from the top to a smooth peak at
    :math:`z_m` (a point, not a segment, which is what an ESC vehicle tracks)
    and falls along another to the bottom; the two arcs may have different
    widths.  With :math:`G_a = G_b = 0` it is
    :class:`ctdkit.analytic.AsymmetricParabolaProfile` (§7.1.3), and with equal
    widths the thesis parabola (eq. 6.2) between its zeros.
    """

    name = "six-parameter"
    params = (
        "surface_temperature",
        "gradient_above",
        "max_gradient",
        "gradient_below",
        "z_top",
        "z_max_gradient",
        "z_bottom",
    )

    @staticmethod
    def _parts(z, zm, ha, hb):
        ua = np.clip((z - zm) / ha, -1.0, 0.0)
        ub = np.clip((z - zm) / hb, 0.0, 1.0)
        a = ha * (_cap(ua) + 2.0 / 3.0)
        b = hb * _cap(ub)
        return ua, ub, a, b

    def temperature(self, z, **p):  # noqa: D102
        z = as_float_array(z, "z")
        zm = np.asarray(p["z_max_gradient"], dtype=np.float64)
        ha, hb = zm - p["z_top"], p["z_bottom"] - zm
        _, _, a, b = self._parts(z, zm, ha, hb)
        ga, gm, gb = p["gradient_above"], p["max_gradient"], p["gradient_below"]
        return (
            p["surface_temperature"]
            - ga * np.minimum(z, zm)
            - gb * np.maximum(z - zm, 0.0)
            - (gm - ga) * a
            - (gm - gb) * b
        )

    def gradient(self, z, **p):  # noqa: D102
        z = as_float_array(z, "z")
        zm = np.asarray(p["z_max_gradient"], dtype=np.float64)
        ha, hb = zm - p["z_top"], p["z_bottom"] - zm
        ua, ub, _, _ = self._parts(z, zm, ha, hb)
        ga, gm, gb = p["gradient_above"], p["max_gradient"], p["gradient_below"]
        return np.where(z <= zm, ga + (gm - ga) * (1 - ua**2), gb + (gm - gb) * (1 - ub**2))

    amplitudes = (0, 1, 2, 3)
    peak_index = 4

    # theta = t0, ga, gm, gb, zm, log ha, log hb
    def evaluate(self, z, theta):  # noqa: D102
        t0, ga, gm, gb, zm, la, lb = (theta[:, i : i + 1] for i in range(7))
        ha, hb = np.exp(la), np.exp(lb)
        jac = np.empty((z.shape[0], 7, z.shape[1]))
        j = [jac[:, k] for k in range(7)]
        d = z - zm
        ua = np.clip(np.divide(d, ha), -1.0, 0.0)
        ub = np.divide(d, hb, out=d)
        np.clip(ub, 0.0, 1.0, out=ub)
        ua2, ub2 = ua * ua, ub * ub
        # A = ha (ua - ua³/3 + 2/3), B = hb (ub - ub³/3)
        ua3 = np.multiply(ua2, ua, out=j[5])
        a = ha * (ua - ua3 / 3.0 + 2.0 / 3.0)
        ua3 += 1.0
        ua3 *= -(2.0 / 3.0) * (gm - ga) * ha  # jac 5 = dT/dlog ha
        ub3 = np.multiply(ub2, ub, out=j[6])
        b = hb * (ub - ub3 / 3.0)
        ub3 *= -(2.0 / 3.0) * (gm - gb) * hb  # jac 6 = dT/dlog hb
        dm = np.minimum(z, zm)
        j[0].fill(1.0)
        np.subtract(a, dm, out=j[1])
        np.add(a, b, out=j[2])
        np.negative(j[2], out=j[2])
        np.subtract(dm, z, out=j[3])
        j[3] += b  # b - (z - dm)
        f = t0 + ga * j[1]
        f += gm * j[2]
        f += gb * j[3]
        # dT/dzm = (gm - ga)(1 - ua²) - (gm - gb) ub²
        np.subtract(1.0, ua2, out=j[4])
        j[4] *= gm - ga
        ub2 *= gm - gb
        j[4] -= ub2
        return f, jac

    def to_public(self, theta):  # noqa: D102
        t0, ga, gm, gb, zm, la, lb = theta.T
        return np.stack([t0, ga, gm, gb, zm - np.exp(la), zm, zm + np.exp(lb)], axis=-1)

    def from_public(self, pub):  # noqa: D102
        t0, ga, gm, gb, zt, zm, zb = pub.T
        la = np.log(np.maximum(zm - zt, 1e-6))
        lb = np.log(np.maximum(zb - zm, 1e-6))
        return np.stack([t0, ga, gm, gb, zm, la, lb], axis=-1)

    def project(self, theta, zlo):  # noqa: D102
        # the thermocline top stays at or below the shallowest level fitted
        out = theta.copy()
        room = np.maximum(theta[:, 4] - zlo, 1e-3)
        out[:, 5] = np.minimum(theta[:, 5], np.log(room))
        return out

    def bounds(self, zlo, zhi, dz):  # noqa: D102
        llo, lhi = _log_bounds(dz, zlo, zhi)
        inf = np.full_like(zlo, np.inf)
        return (
            np.stack([-inf, -inf, -inf, -inf, zlo, llo, llo], axis=-1),
            np.stack([inf, inf, inf, inf, zhi, lhi, lhi], axis=-1),
        )

    def guess(self, g):  # noqa: D102
        # a parabolic arc is at half height at u = 1/sqrt(2)
        zt = g.z_max - np.sqrt(2.0) * (g.z_max - g.z_top)
        zb = g.z_max + np.sqrt(2.0) * (g.z_bottom - g.z_max)
        pub = np.stack([g.t0, g.g_above, g.g_max, g.g_below, zt, g.z_max, zb], axis=-1)
        return self.from_public(pub)

    def derived(self, pub):  # noqa: D102
        return pub[:, [4, 6, 5, 2]]


def _six_normal_equations(z, t, w, rows, theta, cost, a, g):
    """Cost, JᵀWJ and JᵀWr of the six-parameter model, one pass per cast (no Jacobian stored).

    The same Jacobian as :meth:`SixParameterModel.evaluate` (whose numpy code is
    the reference the tests compare this with), for the casts ``rows`` of
    ``z``/``t``/``w`` at parameters ``theta`` (len(rows), 7); levels with
    ``w == 0`` are skipped.  Compiled with numba when available (``nogil``, so
    threads over blocks of casts run in parallel).
    """
    jj = np.empty(7)
    for k in range(rows.size):
        i = rows[k]
        t0, ga, gm, gb, zm = theta[k, 0], theta[k, 1], theta[k, 2], theta[k, 3], theta[k, 4]
        ha, hb = np.exp(theta[k, 5]), np.exp(theta[k, 6])
        c = 0.0
        for u in range(7):
            g[k, u] = 0.0
            for v in range(7):
                a[k, u, v] = 0.0
        for m in range(z.shape[1]):
            wm = w[i, m]
            if wm == 0.0:
                continue
            zz = z[i, m]
            d = zz - zm
            ua = min(max(d / ha, -1.0), 0.0)
            ub = min(max(d / hb, 0.0), 1.0)
            ua2, ub2 = ua * ua, ub * ub
            ua3, ub3 = ua2 * ua, ub2 * ub
            aa = ha * (ua - ua3 / 3.0 + 2.0 / 3.0)
            bb = hb * (ub - ub3 / 3.0)
            dm = min(zz, zm)
            jj[0] = 1.0
            jj[1] = aa - dm
            jj[2] = -(aa + bb)
            jj[3] = bb - (zz - dm)
            jj[4] = (gm - ga) * (1.0 - ua2) - (gm - gb) * ub2
            jj[5] = -(2.0 / 3.0) * (gm - ga) * ha * (ua3 + 1.0)
            jj[6] = -(2.0 / 3.0) * (gm - gb) * hb * ub3
            r = t0 + ga * jj[1] + gm * jj[2] + gb * jj[3] - t[i, m]
            c += wm * r * r
            for u in range(7):
                wj = wm * jj[u]
                g[k, u] += wj * r
                for v in range(u + 1):
                    a[k, u, v] += wj * jj[v]
        cost[k] = c
        for u in range(7):
            for v in range(u):
                a[k, v, u] = a[k, u, v]


_six_normal_equations_numba = njit(_six_normal_equations)
#: Fused cost/normal-equation kernels by model (linear loss; numpy path otherwise).
_FUSED = (
    {} if _six_normal_equations_numba is None else {"six-parameter": _six_normal_equations_numba}
)


class SigmoidModel(ThermoclineModel):
    r"""Ideal profile: two linear layers joined by a tanh or logistic sigmoid (thesis ch. 4).

    .. math::

        T(z) = T_0 - \left[(1-s)\,G_m + s\,G_d\right] z - \Delta T\, s(z),\qquad
        s = \tfrac12\left(1 + \tanh\tfrac{z - z_0}{h}\right)
        \ \text{or}\ s = \frac{1}{1 + e^{-(z - z_0)/h}}

    the formula of :class:`ctdkit.analytic.SigmoidProfile` (whose code this
    model calls): mixed layer of gradient :math:`G_m` above, deep layer of
    gradient :math:`G_d` below, a thermocline of temperature drop
    :math:`\Delta T` centred at :math:`z_0` with scale :math:`h`.  The reported
    ``z_top``/``z_bottom`` are the 5 % and 95 % points of ``s``
    (span 2.944·h for tanh, 5.889·h for logistic, as in ``SigmoidProfile.span``).
    """

    params = (
        "surface_temperature",
        "gradient_mixed",
        "gradient_deep",
        "delta_t",
        "z_center",
        "scale",
    )

    def __init__(self, kind: str) -> None:
        self.kind = kind
        self.name = kind
        self.factor = SigmoidProfile.span_factor(kind)
        #: x at which s'(x) is half its maximum
        self.x_half = 0.881373587 if kind == "tanh" else 1.762747174
        #: maximum of s'(x)
        self.ds_max = 0.5 if kind == "tanh" else 0.25

    def _profile(self, p: Mapping[str, ArrayLike]) -> SigmoidProfile:
        return SigmoidProfile(
            kind=self.kind,
            z0=p["z_center"],
            h=p["scale"],
            delta_t=p["delta_t"],
            t0=p["surface_temperature"],
            g_mixed=p["gradient_mixed"],
            g_deep=p["gradient_deep"],
        )

    def temperature(self, z, **p):  # noqa: D102
        return self._profile(p).temperature(z)

    def gradient(self, z, **p):  # noqa: D102
        return self._profile(p).gradient(z)

    amplitudes = (0, 1, 2, 3)

    peak_index = 4

    # theta = t0, g_m, g_d, delta_t, z0, log h
    def evaluate(self, z, theta):  # noqa: D102
        t0, gm, gd, dt, z0, lh = (theta[:, i : i + 1] for i in range(6))
        h = np.exp(lh)
        x = (z - z0) / h
        s, ds = sigmoid(x, self.kind)
        f = t0 - ((1 - s) * gm + s * gd) * z - dt * s
        dfds = (gm - gd) * z - dt
        jac = np.empty((z.shape[0], 6, z.shape[1]))
        jac[:, 0] = 1.0
        jac[:, 1] = -(1 - s) * z
        jac[:, 2] = -s * z
        jac[:, 3] = -s
        jac[:, 4] = -dfds * ds / h
        jac[:, 5] = -dfds * ds * x
        return f, jac

    def to_public(self, theta):  # noqa: D102
        out = theta.copy()
        out[:, 5] = np.exp(theta[:, 5])
        return out

    def from_public(self, pub):  # noqa: D102
        out = pub.copy()
        out[:, 5] = np.log(np.maximum(pub[:, 5], 1e-6))
        return out

    def bounds(self, zlo, zhi, dz):  # noqa: D102
        llo, lhi = _log_bounds(dz, zlo, zhi)
        inf = np.full_like(zlo, np.inf)
        return (
            np.stack([-inf, -inf, -inf, -inf, zlo, llo], axis=-1),
            np.stack([inf, inf, inf, inf, zhi, lhi], axis=-1),
        )

    def guess(self, g):  # noqa: D102
        h = 0.5 * (g.z_bottom - g.z_top) / self.x_half
        dt = np.maximum(g.g_max - 0.5 * (g.g_above + g.g_below), 1e-6) * h / self.ds_max
        pub = np.stack([g.t0, g.g_above, g.g_below, dt, g.z_max, h], axis=-1)
        return self.from_public(pub)

    def derived(self, pub):  # noqa: D102
        kw = self._kw(pub)
        z0, h = pub[:, 4:5], pub[:, 5:6]
        # maximum of G on a fine grid around z0, refined by a parabola through 3 points
        u = np.linspace(-3.0, 3.0, 601)
        zz = z0 + h * u
        g = self.gradient(zz, **kw)
        k = np.clip(np.argmax(g, axis=-1), 1, u.size - 2)
        rows = np.arange(pub.shape[0])
        g0, g1, g2 = g[rows, k - 1], g[rows, k], g[rows, k + 1]
        den = g0 - 2 * g1 + g2
        with np.errstate(invalid="ignore", divide="ignore"):
            off = np.where(den < 0, 0.5 * (g0 - g2) / den, 0.0)
        du = u[1] - u[0]
        zmax = z0[:, 0] + h[:, 0] * (u[k] + off * du)
        gmax = g1 - 0.25 * (g0 - g2) * off
        half = 0.5 * self.factor * h[:, 0]
        return np.stack([z0[:, 0] - half, z0[:, 0] + half, zmax, gmax], axis=-1)


class ThreeParameterModel(ThermoclineModel):
    r"""The thesis's quadratic gradient model (eq. 6.2, 7.1): the cubic of fig. 2.6.

    .. math::

        G(z) = -\frac{dT}{dz} = -\frac{a z^2 + b z + c}{1000},\qquad
        T(z) = T_0 + \frac{a z^3/3 + b z^2/2 + c z}{1000}

    (the formula of :class:`ctdkit.analytic.ParabolaProfile`, whose code this
    model calls; the thesis profile is ``a = 1, b = −30, c = 0``).  The
    vertex gives the depth and value of the maximum gradient directly:

    .. math::

        z_{max} = -\frac{b}{2a},\qquad G_{max} = \frac{b^2/(4a) - c}{1000}
        \quad (a > 0)

    It describes the thermocline only: it is fitted, as a cubic in T (linear
    least squares), to the points between the thermocline top and bottom (from
    the data, see :func:`initial_guess`, or given), which is the thesis's
    fig. 2.6 construction.
    """

    name = "three-parameter"
    params = ("a", "b", "c", "surface_temperature", "z_top", "z_bottom")
    linear = True

    def _profile(self, p):
        return ParabolaProfile(a=p["a"], b=p["b"], c=p["c"], t0=p["surface_temperature"])

    def temperature(self, z, **p):  # noqa: D102
        return self._profile(p).temperature(z)

    def gradient(self, z, **p):  # noqa: D102
        return self._profile(p).gradient(z)

    def derived(self, pub):  # noqa: D102
        a, b, c = pub[:, 0], pub[:, 1], pub[:, 2]
        with np.errstate(invalid="ignore", divide="ignore"):
            zm = np.where(a > 0, -b / (2 * a), np.nan)
            gm = np.where(a > 0, (b**2 / (4 * a) - c) / 1000.0, np.nan)
        return np.stack([pub[:, 4], pub[:, 5], zm, gm], axis=-1)


#: The models by name.
MODELS: dict[str, ThermoclineModel] = {
    m.name: m
    for m in (
        SixParameterModel(),
        ThreeParameterModel(),
        ThreeLayerModel(),
        SigmoidModel("tanh"),
        SigmoidModel("logistic"),
    )
}


def get_model(name: str) -> ThermoclineModel:
    """The model called ``name`` (one of :data:`MODELS`).

    Examples
    --------
    >>> get_model("six-parameter").params[:3]
    ('surface_temperature', 'gradient_above', 'max_gradient')
    """
    check_choice(name, "model", tuple(MODELS))
    return MODELS[name]


# --------------------------------------------------------------------------- helpers
def _sort_rows(z: FloatArray, t: FloatArray) -> tuple[FloatArray, FloatArray, np.ndarray]:
    """Sort each cast by depth, invalid samples last (as NaN)."""
    valid = np.isfinite(z) & np.isfinite(t)
    if valid.all() and (z.shape[-1] < 2 or bool((z[:, 1:] > z[:, :-1]).all())):
        return z, t, valid
    key = np.where(valid, z, np.inf)
    order = np.argsort(key, axis=-1, kind="stable")
    zs = np.take_along_axis(np.where(valid, z, np.nan), order, axis=-1)
    ts = np.take_along_axis(np.where(valid, t, np.nan), order, axis=-1)
    return zs, ts, np.take_along_axis(valid, order, axis=-1)


def _interp_rows(zq: FloatArray, z: FloatArray, t: FloatArray, nvalid: np.ndarray) -> FloatArray:
    """Linear interpolation of each row (sorted, valid first) at depths ``zq`` (n, q).

    NaN outside each row's depth range.
    """
    n, m = z.shape
    fz = np.isfinite(z)
    if n == 0 or m < 2 or not fz.any():  # fewer than two levels: nothing to interpolate
        return np.full(zq.shape, np.nan)
    z_min = float(z[fz].min())
    span = float(z[fz].max()) - z_min
    big = span + 4.0
    # searchsorted on all rows at once: row i lives in [i·big, (i+1)·big)
    key = np.where(fz, z - z_min + 1.0, span + 3.0) + big * np.arange(n)[:, None]
    with np.errstate(invalid="ignore"):
        qk = np.clip(np.where(np.isfinite(zq), zq - z_min + 1.0, 0.0), 0.0, span + 2.0)
    qk = qk + big * np.arange(n)[:, None]
    k = np.searchsorted(key.ravel(), qk.ravel(), side="right").reshape(zq.shape)
    k = k - m * np.arange(n)[:, None]
    k = np.clip(k, 1, np.maximum(nvalid - 1, 1)[:, None])
    z0 = np.take_along_axis(z, k - 1, axis=-1)
    z1 = np.take_along_axis(z, k, axis=-1)
    t0 = np.take_along_axis(t, k - 1, axis=-1)
    t1 = np.take_along_axis(t, k, axis=-1)
    with np.errstate(invalid="ignore", divide="ignore"):
        w = (zq - z0) / (z1 - z0)
        out = t0 + w * (t1 - t0)
    lo = z[:, :1]
    hi = np.take_along_axis(z, np.maximum(nvalid - 1, 0)[:, None], axis=-1)
    return np.where((zq >= lo) & (zq <= hi), out, np.nan)


@dataclass(frozen=True)
class Guess:
    """Starting values from the binned gradient (arrays of shape ``(n_casts,)``).

    Attributes
    ----------
    z_max, g_max : numpy.ndarray
        Depth [m] and value [°C/m] of the peak of the smoothed gradient over the
        step that holds the maximum of the 1 m-binned gradient
        (:func:`thermocline_depth`): which step of a staircase is "the" thermocline.
    z_top, z_bottom : numpy.ndarray
        Depths where the gradient falls to half its peak (above the background) [m].
    g_above, g_below : numpy.ndarray
        Mean gradient of the mixed layer above / the layer below [°C/m] (the plateaus).
    t0 : numpy.ndarray
        Surface temperature extrapolated along the mixed layer [°C].
    delta_t : numpy.ndarray
        Temperature drop between ``z_top`` and ``z_bottom`` [°C].
    spacing : numpy.ndarray
        Median level spacing [m].
    noise : numpy.ndarray
        Noise of the cast's temperatures, 1.4826·median|Δ²T|/√6 over all its
        levels [°C] (robust to the thermocline and to the steps of a staircase).
    z_anchor : numpy.ndarray
        Depth of the maximum of the 1 m-binned gradient of the median-filtered
        cast (:func:`thermocline_depth`; the levels themselves when they are 1 m
        apart or more) [m], where a stepped cast's fit may hold its peak.
    step_top, step_bottom : numpy.ndarray
        Depths of the gradient minima that separate the strongest step from a
        neighbouring step above / below it (a staircase) [m]; −inf / +inf when
        there is none.  The default fit window stops there (see :func:`fit_arrays`).
    """

    z_max: FloatArray
    g_max: FloatArray
    z_top: FloatArray
    z_bottom: FloatArray
    g_above: FloatArray
    g_below: FloatArray
    t0: FloatArray
    delta_t: FloatArray
    spacing: FloatArray
    noise: FloatArray
    z_anchor: FloatArray
    step_top: FloatArray
    step_bottom: FloatArray


#: A neighbouring step of a staircase: its smoothed gradient rises above the
#: valley between it and the strongest step by this fraction of the strongest
#: step's height above the background (and by 4 noise levels of the gradient).
STEP_RISE = 0.2


def initial_guess(depth: ArrayLike, temperature: ArrayLike) -> Guess:
    """Robust starting values for the thermocline fit, vectorised across casts.

    The casts are resampled on a regular grid of their median level spacing;
    the gradient G = −dT/dz is a centred difference over two grid steps smoothed
    by a 1-2-1 filter (the binned gradient of thesis §4.2.1, fig. 4.7).  Its
    peak gives ``z_max``/``g_max``; walking up and down from the peak to where
    G falls to half way between the peak and the column's median gradient gives
    the thermocline top and bottom; the mean gradient above the top (the
    mixed-layer plateau) and below the bottom give the layer gradients.

    Parameters
    ----------
    depth, temperature : array_like
        Shape ``(n_casts, n_levels)`` or ``(n_levels,)`` [m], [°C]; NaN = no data.

    Returns
    -------
    Guess
        Arrays of shape ``(n_casts,)`` (NaN for casts with fewer than 4 levels).

    Examples
    --------
    >>> import numpy as np
    >>> from ctdkit.analytic import SigmoidProfile
    >>> z = np.arange(0, 60, 0.5)
    >>> g = initial_guess(z, SigmoidProfile(z0=20.0, h=2.0).temperature(z))
    >>> float(g.z_max[0])
    20.0
    """
    z = np.atleast_2d(as_float_array(depth, "depth"))
    t = np.atleast_2d(as_float_array(temperature, "temperature"))
    z = np.broadcast_to(z, t.shape)
    zs, ts, valid = _sort_rows(z, t)
    return _guess_sorted(zs, ts, valid.sum(axis=-1))


def _guess_sorted(zs: FloatArray, ts: FloatArray, nvalid: np.ndarray) -> Guess:
    n = zs.shape[0]
    dz_all = np.diff(zs, axis=-1)
    # a regular grid (the usual binned archive) needs neither a median spacing nor resampling
    regular = bool(
        n
        and dz_all.size
        and (dz_all[:, 0] > 0).all()
        and (np.abs(dz_all - dz_all[:, :1]) <= 1e-9 * dz_all[:, :1]).all()
    )
    if regular:
        dz = dz_all[:, 0].copy()
    else:
        with np.errstate(invalid="ignore"), warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)  # casts with < 2 levels: NaN
            dz = np.nanmedian(np.where(dz_all > 0, dz_all, np.nan), axis=-1) if n else np.zeros(0)
    dz = np.where(np.isfinite(dz), dz, 1.0)
    zlo = zs[:, 0]
    zhi = np.take_along_axis(zs, np.maximum(nvalid - 1, 0)[:, None], axis=-1)[:, 0]
    # common number of grid steps: the longest cast
    with np.errstate(invalid="ignore"):
        nsteps = np.where(nvalid >= 4, np.floor((zhi - zlo) / dz), 0)
    q = int(np.nanmax(nsteps, initial=0)) + 1
    q = max(q, 3)
    zq = zlo[:, None] + dz[:, None] * np.arange(q)[None, :]
    if zs.shape == zq.shape and (regular or np.allclose(zs, zq, rtol=0, atol=1e-9)):
        tq = ts  # already on a regular grid
    else:
        tq = _interp_rows(zq, zs, ts, nvalid)
    if q >= 5:  # 5-level running median: spikes must not make the peak
        a, b, c, d, e = (tq[:, k : q - 4 + k] for k in range(5))
        f = np.maximum(np.minimum(a, b), np.minimum(c, d))
        g5 = np.minimum(np.maximum(a, b), np.maximum(c, d))
        core = np.maximum(np.minimum(e, f), np.minimum(np.maximum(e, f), g5))  # median of 5
        tq = np.concatenate(
            [tq[:, :2], np.where(np.isfinite(core), core, tq[:, 2:-2]), tq[:, -2:]], 1
        )
    g = np.full_like(tq, np.nan)
    g[:, 1:-1] = -(tq[:, 2:] - tq[:, :-2]) / (2 * dz[:, None])
    gs = np.full_like(g, np.nan)
    gs[:, 1:-1] = 0.25 * g[:, :-2] + 0.5 * g[:, 1:-1] + 0.25 * g[:, 2:]
    gs = np.where(np.isfinite(gs), gs, g)
    ok = np.isfinite(gs).any(axis=-1)
    fill = np.where(np.isfinite(gs), gs, -np.inf)
    # which step of a staircase: the one holding the maximum of the 1 m-binned
    # gradient (:func:`thermocline_depth`); its peak is that of the smoothed gradient
    # over the step (robust to spikes): the levels around it above half the largest
    # smoothed gradient, or within a bin of it
    with np.errstate(invalid="ignore"):
        # background gradient: median over the column (levels without data count as 0)
        bg = np.median(np.where(np.isfinite(gs), gs, 0.0), axis=-1) if n else np.zeros(0)
    p, zpk = _step_peak(zq, tq, fill, bg, dz)
    rows = np.arange(n)
    gmax = np.where(ok, fill[rows, p], np.nan)
    with np.errstate(invalid="ignore"):
        thr = bg + 0.5 * (gmax - bg)
        low = ~(gs >= thr[:, None])  # NaN counts as low
    up, dn = _nearest(low, p)

    def crossing(k: np.ndarray, side: int) -> FloatArray:
        # linear interpolation of the threshold crossing between k and its neighbour
        kk = np.clip(k, 0, q - 1)
        kn = np.clip(kk - side, 0, q - 1)
        g0, g1 = gs[rows, kk], gs[rows, kn]
        with np.errstate(invalid="ignore", divide="ignore"):
            w = np.clip((thr - g0) / (g1 - g0), 0.0, 1.0)
        w = np.where(np.isfinite(w), w, 0.0)
        return zq[rows, kk] - side * w * dz

    zmax = zq[rows, p]
    noise = (
        _noise(ts, np.isfinite(ts).astype(np.float64)) if ts.shape[-1] > 2 else np.full(n, np.nan)
    )
    step_top, step_bottom = _step_edges(zq, gs, noise, up, dn, gmax, bg, dz)
    ztop = np.where(up >= 0, crossing(up, -1), zlo)
    zbot = np.where(dn < q, crossing(dn, 1), zhi)
    ztop = np.minimum(ztop, zmax - 0.5 * dz)
    zbot = np.maximum(zbot, zmax + 0.5 * dz)
    width = zbot - ztop
    with np.errstate(invalid="ignore"):
        above = np.isfinite(gs) & (zq < (ztop - 0.5 * width)[:, None])
        below = (
            np.isfinite(gs)
            & (zq > (zbot + 0.5 * width)[:, None])
            & (zq < (zbot + 2.5 * width)[:, None])
        )
    g0 = np.where(np.isfinite(gs), gs, 0.0)
    with np.errstate(invalid="ignore", divide="ignore"):
        ga = np.where(above.any(-1), (g0 * above).sum(-1) / above.sum(-1), 0.0)
        gb = np.where(below.any(-1), (g0 * below).sum(-1) / below.sum(-1), 0.0)
    ga = np.where(ga < gmax, ga, 0.0)
    gb = np.where(gb < gmax, gb, 0.0)
    tt = _interp_rows(np.stack([ztop, zbot], axis=-1), zs, ts, nvalid)
    t0 = ts[:, 0] + ga * zlo
    bad = nvalid < 4
    nan = np.where(bad, np.nan, 0.0)
    return Guess(
        z_max=zmax + nan,
        g_max=gmax + nan,
        z_top=ztop + nan,
        z_bottom=zbot + nan,
        g_above=ga + nan,
        g_below=gb + nan,
        t0=t0 + nan,
        delta_t=tt[:, 0] - tt[:, 1] + nan,
        spacing=dz,
        noise=noise + nan,
        z_anchor=zpk + nan,
        step_top=step_top,
        step_bottom=step_bottom,
    )


def _nearest(mask: np.ndarray, k: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per row, the nearest index above and below ``k`` where ``mask`` holds (−1 / q if none)."""
    q = mask.shape[-1]
    j = np.arange(q)[None, :]
    above = np.where(mask & (j < k[:, None]), j, -1).max(axis=-1, initial=-1)
    below = np.where(mask & (j > k[:, None]), j, q).min(axis=-1, initial=q)
    return above, below


def _step_peak(zq, tq, fill, bg, dz) -> tuple[np.ndarray, FloatArray]:
    """Grid index of the smoothed-gradient peak of the step holding the binned maximum."""
    n, q = fill.shape
    rows = np.arange(n)
    zpk, _ = thermocline_depth(zq, tq, spacing=1.0 if (dz < 1.0).any() else None)
    zpk = np.atleast_1d(zpk)
    ok = np.isfinite(zpk)
    k = np.argmin(np.abs(zq - np.where(ok, zpk, 0.0)[:, None]), axis=-1)
    top = np.max(fill, axis=-1, initial=-np.inf)
    with np.errstate(invalid="ignore"):
        high = fill >= (bg + 0.5 * (top - bg))[:, None]
    j = np.arange(q)[None, :]
    lo, hi = _nearest(~high, k)
    step = (j > lo[:, None]) & (j < hi[:, None]) & high[rows, k][:, None]
    near = np.abs(zq - zq[rows, k][:, None]) <= np.maximum(dz, 1.0)[:, None]
    p = np.argmax(np.where(step | near, fill, -np.inf), axis=-1)
    return np.where(ok, p, np.argmax(fill, axis=-1)), zpk


def _step_edges(zq, gs, noise, up, dn, gmax, bg, dz) -> tuple[FloatArray, FloatArray]:
    """Valleys of the smoothed gradient between the strongest step and its neighbours.

    Vectorised over casts: from three levels beyond the half-height crossings
    ``up``/``dn`` of the peak (the layer keeps at least three), the nearest
    level whose G stands :data:`STEP_RISE` of the peak's height (and four
    gradient noise levels) above the running minimum of G towards the peak is
    a neighbouring step; the depth of that minimum is the edge.  −inf/+inf where there is none.
    """
    n, q = gs.shape
    rows = np.arange(n)
    j = np.arange(q)[None, :]
    fin = np.isfinite(gs)
    # noise of the 1-2-1 smoothed centred difference: ~0.43 σ_T / Δz
    rise = np.maximum(STEP_RISE * (gmax - bg), 4 * 0.43 * np.nan_to_num(noise) / dz)
    out = []
    for side, start in ((-1, up), (1, dn)):
        # flip so that "away from the peak" is increasing j, starting at the crossing
        g_, f_ = (gs, fin) if side > 0 else (gs[:, ::-1], fin[:, ::-1])
        s0 = start if side > 0 else q - 1 - start
        # the layer keeps three levels or more; levels without a gradient take no part
        beyond = (j >= s0[:, None] + 3) & f_
        r = np.where(beyond, g_, np.inf)
        rmin = np.minimum.accumulate(r, axis=-1)
        with np.errstate(invalid="ignore"):
            step = beyond & (g_ - rmin >= rise[:, None])
        has = step.any(-1) & (s0 >= 0) & (s0 < q)
        k = np.where(has, np.argmax(step, axis=-1), 0)
        # the valley: where the running minimum was set, last time before k
        seg = np.where(beyond & (j <= k[:, None]), g_, np.inf)
        v = np.argmin(seg, axis=-1)
        v = v if side > 0 else q - 1 - v
        edge = np.where(has, zq[rows, np.clip(v, 0, q - 1)], side * np.inf)
        out.append(edge)
    return out[0], out[1]


# --------------------------------------------------------------------------- fitter
_LOSSES: dict[str, Callable[[FloatArray], tuple[FloatArray, FloatArray]]] = {
    # rho(s), rho'(s) of the squared scaled residual s (as scipy.optimize.least_squares)
    "linear": lambda s: (s, np.ones_like(s)),
    "soft_l1": lambda s: (2 * (np.sqrt(1 + s) - 1), 1 / np.sqrt(1 + s)),
    "huber": lambda s: (
        np.where(s <= 1, s, 2 * np.sqrt(s) - 1),
        np.where(s <= 1, 1.0, 1 / np.sqrt(np.maximum(s, 1))),
    ),
    "cauchy": lambda s: (np.log1p(s), 1 / (1 + s)),
}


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
        Root-mean-square residual over the fit window [°C].
    n : numpy.ndarray
        Number of levels used.
    status : numpy.ndarray
        Codes of :data:`STATUS_MESSAGES` (0 = success).
    delta_t : numpy.ndarray
        Temperature drop across the strongest gradient of the data [°C].
    n_iter : numpy.ndarray
        Iterations used.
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
    options: dict = field(default_factory=dict)

    @property
    def success(self) -> np.ndarray:
        """True where the fit succeeded."""
        return _succeeded(self.status)


def _names(model: ThermoclineModel) -> tuple[str, ...]:
    return model.params + tuple(d for d in DERIVED if d not in model.params)


def _need(model: ThermoclineModel, min_points: int | None) -> int:
    """Fewest valid levels a fit window must hold: two per parameter unless given."""
    return 2 * (4 if model.linear else len(model.params)) if min_points is None else int(min_points)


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
) -> tuple[FloatArray, ...]:
    """Batched Levenberg–Marquardt with per-cast damping and box bounds (projection)."""
    rho = _LOSSES[loss]
    n, p = theta.shape
    theta = model.project(np.clip(theta, lo, hi), zlo)
    lam = np.full(n, 1e-3)
    done = np.zeros(n, dtype=bool)
    conv = np.zeros(n, dtype=bool)
    iters = np.zeros(n, dtype=np.int64)

    fused = _FUSED.get(model.name) if loss == "linear" else None

    def state(rows, th):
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
        stuck = worse[lam[worse] > 1e12]
        flat_idx = act[flat & ~better]
        conv[flat_idx] = True
        done[flat_idx] = True
        conv[idx[small]] = True
        conv[stuck] = True  # no downhill step left: a (local) minimum
        done[idx[small]] = True
        done[stuck] = True
        act = act[~done[act]]
    return theta, conv, iters, a, cost


#: The model "fits to the noise" when its RMSE is at most this many noise levels.
MISFIT = 2.0
#: A held peak stays within this many bins (1 m, or the level spacing when coarser)
#: of the binned gradient maximum.
HOLD = 1.0


def _has_peak(model: ThermoclineModel, val: FloatArray) -> np.ndarray:
    """Rows of fitted values (:func:`_names` columns) whose gradient peaks inside the thermocline.

    ``z_top < z_max_gradient < z_bottom`` (the three-layer model takes its peak from
    the cubic later), and for the six-parameter model ``max_gradient`` above both
    layer gradients.
    """
    if model.name == "three-layer":
        return np.ones(val.shape[0], dtype=bool)
    names = _names(model)
    col = {k: val[:, names.index(k)] for k in names}
    with np.errstate(invalid="ignore"):
        ok = (col["z_top"] < col["z_max_gradient"]) & (col["z_max_gradient"] < col["z_bottom"])
        if model.name == "six-parameter":
            ok &= (col["max_gradient"] > col["gradient_above"]) & (
                col["max_gradient"] > col["gradient_below"]
            )
    return ok


def _hold_peak(model, z, t, w, g, zlo, zhi, opts, starts, restart, anchor, free):
    """Refit the casts whose free fit is misfit-dominated with the peak held at ``g.z_anchor``."""
    val, se, rss, conv, it = free
    n = z.shape[0]
    held = np.zeros(n, dtype=bool)
    k = model.peak_index
    zm = model.from_public(val[:, : len(model.params)])[:, k]
    h = HOLD * np.maximum(g.spacing, 1.0)
    za = np.clip(g.z_anchor, zlo, zhi)
    with np.errstate(invalid="ignore", divide="ignore"):
        ms = rss / np.maximum(w.sum(-1), 1e-300)
        misfit = ~(ms <= (MISFIT * _cast_noise(g, t, w)) ** 2)
        away = ~(np.abs(zm - za) <= h)
    idx = np.flatnonzero(misfit & away & np.isfinite(za))
    if not idx.size:
        return val, se, rss, conv, it, held
    sub = _take(g, idx)
    a = za[idx]
    sub = Guess(
        **{
            **sub.__dict__,
            "z_max": a,
            "z_top": np.minimum(sub.z_top, a - 0.5 * sub.spacing),
            "z_bottom": np.maximum(sub.z_bottom, a + 0.5 * sub.spacing),
        }
    )
    v2, s2, r2, c2, i2 = _nonlinear_fit(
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
        take = c2 & (r2 <= (1.0 + anchor) ** 2 * rss[idx]) & _has_peak(model, v2)
    it = it.copy()
    it[idx] += i2
    val, se, rss, conv = val.copy(), se.copy(), rss.copy(), conv.copy()
    pick = idx[take]
    val[pick], se[pick], rss[pick], conv[pick] = v2[take], s2[take], r2[take], c2[take]
    held[pick] = True
    return val, se, rss, conv, it, held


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


def _noise(t: FloatArray, w: FloatArray) -> FloatArray:
    """Robust noise level of each windowed cast: 1.4826·median|Δ²T|/√6 [°C] (NaN if < 3 levels)."""
    d2 = np.abs(t[:, 2:] - 2.0 * t[:, 1:-1] + t[:, :-2])
    ok = (w[:, 2:] > 0) & (w[:, 1:-1] > 0) & (w[:, :-2] > 0)
    # median of the valid values of each row: sort with the invalid ones last (as inf)
    a = np.sort(np.where(ok, d2, np.inf), axis=-1)
    c = ok.sum(-1)[:, None]
    if a.shape[-1] == 0:
        return np.full(t.shape[0], np.nan)
    lo = np.take_along_axis(a, np.maximum((c - 1) // 2, 0), axis=-1)[:, 0]
    hi = np.take_along_axis(a, np.maximum(c // 2, 0), axis=-1)[:, 0]
    return np.where(c[:, 0] > 0, 1.4826 / np.sqrt(6.0) * 0.5 * (lo + hi), np.nan)


def _width_pairs(starts) -> tuple[tuple[float, float], ...]:
    """Every (upper, lower) pair of the width factors, the first factor's pair first."""
    f = [float(x) for x in starts]
    if not f:
        raise ValueError("starts must hold at least one width factor; found ()")
    return ((f[0], f[0]), *((a, b) for a in f for b in f if (a, b) != (f[0], f[0])))


def _take(g: Guess, rows: np.ndarray) -> Guess:
    """The guess of some casts only."""
    return Guess(*(np.asarray(getattr(g, f))[rows] for f in Guess.__dataclass_fields__))


def _cast_noise(g: Guess, t: FloatArray, w: FloatArray) -> FloatArray:
    """The noise of each whole cast, else (fewer than 3 levels) of its fit window."""
    return np.where(np.isfinite(g.noise), g.noise, _noise(t, w))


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


def _nonlinear_fit(model, z, t, w, g, zlo, zhi, opts, starts, restart, peak=None):
    n = z.shape[0]
    lo, hi = model.bounds(zlo, zhi, g.spacing)
    if peak is not None:  # the gradient peak held in [peak[0], peak[1]]
        k = model.peak_index
        lo[:, k], hi[:, k] = np.maximum(lo[:, k], peak[0]), np.minimum(hi[:, k], peak[1])
    theta, conv, iters, a, cost = _lm(
        model, z, t, w, _start_thetas(model, g, starts[:1]), lo, hi, zlo, **opts
    )
    if len(starts) > 1:
        # multi-start (one batch) for the casts whose first fit leaves residuals well above
        # the noise of the data (restart=None: every cast)
        again = np.arange(n)
        if restart is not None:
            with np.errstate(invalid="ignore", divide="ignore"):
                ms = cost / np.maximum(w.sum(-1), 1e-300)
                again = np.flatnonzero(~(ms <= (restart * _cast_noise(g, t, w)) ** 2))
        if again.size:
            k = len(starts) - 1
            sub = _take(g, again)

            def rep(x):
                return np.concatenate([x[again]] * k)

            th2, cv2, it2, a2, c2 = _lm(
                model,
                rep(z),
                rep(t),
                rep(w),
                _start_thetas(model, sub, starts[1:]),
                rep(lo),
                rep(hi),
                rep(zlo),
                **opts,
            )
            allc = np.concatenate([cost[again][None], c2.reshape(k, again.size)])
            best = np.argmin(np.where(np.isfinite(allc), allc, np.inf), axis=0)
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
    try:
        inv = np.linalg.inv(a)
    except np.linalg.LinAlgError:
        inv = np.linalg.pinv(a)
    cov = inv * s2[:, None, None]
    val, se = _stderr_delta(model, theta, cov)
    return val, se, rss, conv, iters


def cubic_max_gradient(
    depth: ArrayLike,
    temperature: ArrayLike,
    z_top: ArrayLike,
    z_bottom: ArrayLike,
    *,
    weights: ArrayLike | None = None,
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    r"""Fit the cubic of thesis fig. 2.6 to (T, z) between ``z_top`` and ``z_bottom``.

    T(z) = T₀ + (a z³/3 + b z²/2 + c z)/1000 is fitted by weighted linear least
    squares to the levels with ``z_top <= z <= z_bottom`` (batched over casts; the
    powers are of a centred, scaled depth so the normal equations stay well
    conditioned).  Its derivative G = −(a z² + b z + c)/1000 peaks at
    z = −b/(2a) with value (b²/(4a) − c)/1000 (§4.2.2).

    Parameters
    ----------
    depth, temperature : array_like
        Shape ``(n_casts, n_levels)`` or ``(n_levels,)`` [m], [°C].
    z_top, z_bottom : array_like
        Window per cast [m].
    weights : array_like, optional
        Per-level weights (default 1).

    Returns
    -------
    coef : numpy.ndarray
        ``(n_casts, 4)``: ``a, b, c, T₀`` of eq. 6.2.
    cov : numpy.ndarray
        ``(n_casts, 4, 4)`` covariance of ``coef`` (residual variance × (XᵀWX)⁻¹).
    rmse : numpy.ndarray
        RMS residual in the window [°C].
    n : numpy.ndarray
        Levels used.

    Examples
    --------
    >>> import numpy as np
    >>> from ctdkit.analytic import ParabolaProfile
    >>> z = np.arange(0.0, 30.5, 0.5)
    >>> coef, cov, rmse, n = cubic_max_gradient(z, ParabolaProfile().temperature(z), 5, 25)
    >>> np.round(coef[0], 6).tolist()
    [1.0, -30.0, 0.0, 30.0]
    """
    t = np.atleast_2d(as_float_array(temperature, "temperature"))
    z = np.broadcast_to(np.atleast_2d(as_float_array(depth, "depth")), t.shape)
    wt = (
        np.ones_like(t)
        if weights is None
        else np.broadcast_to(as_float_array(weights, "weights"), t.shape)
    )
    zt = np.broadcast_to(as_float_array(z_top, "z_top"), t.shape[:1])[:, None]
    zb = np.broadcast_to(as_float_array(z_bottom, "z_bottom"), t.shape[:1])[:, None]
    with np.errstate(invalid="ignore"):
        inside = np.isfinite(z) & np.isfinite(t) & (z >= zt) & (z <= zb) & (wt > 0)
    w = np.where(inside, wt, 0.0)
    zc = 0.5 * (zt + zb)
    hs = np.maximum(0.5 * (zb - zt), 1e-6)
    x = np.where(inside, (z - zc) / hs, 0.0)
    tv = np.where(inside, t, 0.0)
    xp = np.stack([np.ones_like(x), x, x**2, x**3], axis=-1)  # (n, m, 4)
    xw = xp * w[..., None]
    ata = np.einsum("nmi,nmj->nij", xw, xp)
    atb = np.einsum("nmi,nm->ni", xw, tv)
    nn = inside.sum(-1)
    ok = nn >= 4
    ata = np.where(ok[:, None, None], ata, np.eye(4))
    pcoef = np.linalg.solve(ata, atb[..., None])[..., 0]
    res = np.where(inside, (xp * pcoef[:, None, :]).sum(-1) - tv, 0.0)
    sw = np.maximum(w.sum(-1), 1e-300)
    rmse = np.sqrt((w * res**2).sum(-1) / sw)
    s2 = (w * res**2).sum(-1) / np.maximum(nn - 4, 1) * nn / sw
    covp = np.linalg.inv(ata) * s2[:, None, None]
    # map p (powers of x) to (a, b, c, T0): a linear map M
    h, c0 = hs[:, 0], zc[:, 0]
    m = np.zeros((t.shape[0], 4, 4))
    m[:, 0, 3] = 3000.0 / h**3
    m[:, 1, 2] = 2000.0 / h**2
    m[:, 1, 3] = -6000.0 * c0 / h**3
    m[:, 2, 1] = 1000.0 / h
    m[:, 2, 2] = -2000.0 * c0 / h**2
    m[:, 2, 3] = 3000.0 * c0**2 / h**3
    u = -c0 / h
    m[:, 3] = np.stack([np.ones_like(u), u, u**2, u**3], axis=-1)
    coef = np.einsum("nij,nj->ni", m, pcoef)
    cov = np.einsum("nij,njk,nlk->nil", m, covp, m)
    bad = ~ok
    coef[bad] = np.nan
    cov[bad] = np.nan
    rmse = np.where(ok, rmse, np.nan)
    return coef, cov, rmse, nn


def _vertex_stderr(coef: FloatArray, cov: FloatArray) -> tuple[FloatArray, ...]:
    a, b, c = coef[:, 0], coef[:, 1], coef[:, 2]
    with np.errstate(invalid="ignore", divide="ignore"):
        zm = -b / (2 * a)
        gm = (b**2 / (4 * a) - c) / 1000.0
        dz = np.stack([b / (2 * a**2), -1 / (2 * a), 0 * a, 0 * a], axis=-1)
        dg = np.stack([-(b**2) / (4 * a**2), b / (2 * a), -np.ones_like(a), 0 * a], -1) / 1000
        se_z = np.sqrt(np.einsum("ni,nij,nj->n", dz, cov, dz))
        se_g = np.sqrt(np.einsum("ni,nij,nj->n", dg, cov, dg))
    return zm, gm, se_z, se_g


def _cubic_fit(z, t, w, g: Guess, zlo, zhi, z_top, z_bottom):
    zt = g.z_top if z_top is None else np.broadcast_to(np.asarray(z_top, float), g.z_top.shape)
    zb = g.z_bottom if z_bottom is None else np.broadcast_to(np.asarray(z_bottom, float), zt.shape)
    zt = np.maximum(zt, zlo)
    zb = np.minimum(zb, zhi)
    coef, cov, rmse, nn = cubic_max_gradient(z, t, zt, zb, weights=w)
    zm, gm, se_z, se_g = _vertex_stderr(coef, cov)
    se = np.sqrt(np.maximum(np.einsum("nii->ni", cov), 0.0))
    val = np.stack([coef[:, 0], coef[:, 1], coef[:, 2], coef[:, 3], zt, zb, zm, gm], axis=-1)
    nan = np.full_like(zm, np.nan)
    err = np.stack([se[:, 0], se[:, 1], se[:, 2], se[:, 3], nan, nan, se_z, se_g], axis=-1)
    return val, err, rmse, nn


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
    max_rmse: float | None = 0.5,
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
        (1.4826·median|Δ²T|/√6, robust to the thermocline itself); a smooth
        cast that fits to its noise costs one start, a stepped or spiky one
        gets every start.  ``None`` runs every start for every cast.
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
    check_choice(loss, "loss", tuple(_LOSSES))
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
    names = _names(mdl)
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
        starts=_width_pairs(starts),
        restart=restart,
        anchor=None if anchor is None else check_positive(anchor, "anchor"),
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
    cat = [np.concatenate([p[k] for p in parts]) for k in range(7)]
    if max_rmse is not None and loss == "linear":
        with np.errstate(invalid="ignore"):
            poor = _succeeded(cat[4]) & (cat[2] > check_positive(max_rmse, "max_rmse"))
        cat[4] = np.where(poor, _POOR, cat[4])
        cat[0][poor] = np.nan
        cat[1][poor] = np.nan
    return BatchFit(
        model=mdl.name,
        names=names,
        values=cat[0],
        stderr=cat[1],
        rmse=cat[2],
        n=cat[3],
        status=cat[4],
        delta_t=cat[5],
        n_iter=cat[6],
        options={
            "min_delta_t": min_delta_t,
            "max_iter": max_iter,
            "window": window,
            "max_rmse": max_rmse,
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
):
    w = w[sl]
    n = t.shape[0]
    names = _names(mdl)
    zs, ts, valid = _sort_rows(z, t)
    order = np.argsort(np.where(np.isfinite(z) & np.isfinite(t), z, np.inf), axis=-1, kind="stable")
    ws = np.take_along_axis(w, order, axis=-1)
    nvalid = valid.sum(-1)
    g = _guess_sorted(zs, ts, nvalid)
    need = _need(mdl, min_points)
    # with a robust loss the cast is spiky: fine structure is not told from spikes
    zlo, zhi = _window(zs, g, depth_range, window, need, steps=loss == "linear")
    with np.errstate(invalid="ignore"):
        inwin = valid & (zs >= zlo[:, None]) & (zs <= zhi[:, None]) & (ws > 0)
    # gather each cast's fit window into the first columns: the batch is only as wide
    # as the widest window, not as the longest cast
    m = inwin.shape[-1]
    has = inwin.any(-1)
    first = np.where(has, np.argmax(inwin, axis=-1), 0)
    last = np.where(has, m - 1 - np.argmax(inwin[:, ::-1], axis=-1), 0)
    width = max(int((last - first).max(initial=0)) + 1, 1)
    cols = np.minimum(first[:, None] + np.arange(width)[None, :], m - 1)
    inside = np.arange(width)[None, :] <= (last - first)[:, None]
    zs, ts, ws = (np.take_along_axis(a, cols, axis=-1) for a in (zs, ts, ws))
    inwin = np.take_along_axis(inwin, cols, axis=-1) & inside
    wfit = np.where(inwin, ws, 0.0)
    zfit = np.where(inwin, zs, 0.0)
    tfit = np.where(inwin, ts, 0.0)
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
    if go.size:
        held = np.zeros(go.size, dtype=bool)
        gg = _take(g, go)
        if mdl.linear:
            val, se, rm, _ = _cubic_fit(
                zfit[go],
                np.where(inwin[go], tfit[go], np.nan),
                wfit[go],
                gg,
                zlo[go],
                zhi[go],
                None if z_top is None else np.broadcast_to(z_top, (n,))[sl][go],
                None if z_bottom is None else np.broadcast_to(z_bottom, (n,))[sl][go],
            )
            conv = np.ones(go.size, dtype=bool)
            it = np.ones(go.size, dtype=np.int64)
        else:
            lm = dict(loss=loss, f_scale=f_scale, max_iter=max_iter, ftol=ftol, xtol=xtol)
            args = (mdl, zfit[go], tfit[go], wfit[go], gg, zlo[go], zhi[go], lm, starts, restart)
            free = _nonlinear_fit(*args)
            if anchor is not None and mdl.peak_index is not None and loss == "linear":
                val, se, rss, conv, it, held = _hold_peak(*args, anchor, free)
            else:
                val, se, rss, conv, it = free
            sw = np.maximum(wfit[go].sum(-1), 1e-300)
            rm = np.sqrt(rss / sw)
        values[go], stderr[go], rmse[go], iters[go] = val, se, rm, it
        st = np.where(conv, _OK, _NOCONV)
        i_t, i_b = names.index("z_top"), names.index("z_bottom")
        i_m = names.index("z_max_gradient")
        st = np.where((st == _OK) & ~_has_peak(mdl, val), _NOPEAK, st)
        st = np.where((st == _OK) & held, _HELD, st)
        status[go] = st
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
                zmc, gmc, sez, seg = _vertex_stderr(coef, cov)
                i_g = names.index("max_gradient")
                values[good, i_m], values[good, i_g] = zmc, gmc
                stderr[good, i_m], stderr[good, i_g] = sez, seg
        failed = ~_succeeded(status)
        values[failed] = np.nan
        stderr[failed] = np.nan
        rmse[failed] = np.nan
    return values, stderr, rmse, nn, status, g.delta_t, iters


# --------------------------------------------------------------------------- descriptors
def mixed_layer_depth(
    depth: ArrayLike,
    temperature: ArrayLike,
    *,
    threshold: float = 0.2,
    reference_depth: float = 10.0,
) -> FloatArray:
    r"""Mixed-layer depth by a temperature threshold (de Boyer Montégut et al. 2004).

    The MLD is the shallowest depth below ``reference_depth`` where
    :math:`|T(z) - T(z_{ref})| = \Delta T`, linearly interpolated between levels,
    with :math:`\Delta T = 0.2` °C and :math:`z_{ref} = 10` m as in de Boyer
    Montégut et al. (2004).  T(z_ref) is interpolated.

    Parameters
    ----------
    depth, temperature : array_like
        Shape ``(..., n_levels)`` (``depth`` may be 1-D and shared) [m], [°C].
    threshold : float, default 0.2
        ΔT [°C].
    reference_depth : float, default 10.0
        z_ref [m].

    Returns
    -------
    numpy.ndarray
        MLD [m], shape ``(...)``; NaN when the cast does not reach z_ref or never
        departs from T(z_ref) by ΔT.

    References
    ----------
    de Boyer Montégut, C., Madec, G., Fischer, A. S., Lazar, A. and Iudicone, D.
    (2004). Mixed layer depth over the global ocean: an examination of profile
    data and a profile-based climatology. *J. Geophys. Res.* 109, C12003.
    https://doi.org/10.1029/2004JC002378

    Examples
    --------
    >>> import numpy as np
    >>> z = np.arange(0.0, 50.0)
    >>> t = np.where(z < 20, 20.0, 20.0 - 0.1 * (z - 20))
    >>> float(mixed_layer_depth(z, t))
    22.0
    """
    threshold = check_positive(threshold, "threshold")
    t = as_float_array(temperature, "temperature")
    shape = t.shape[:-1]
    t2 = np.atleast_2d(t).reshape(-1, t.shape[-1])
    z2 = np.broadcast_to(as_float_array(depth, "depth"), t.shape).reshape(t2.shape)
    zs, ts, valid = _sort_rows(z2, t2)
    nv = valid.sum(-1)
    tref = _interp_rows(np.full((t2.shape[0], 1), float(reference_depth)), zs, ts, nv)[:, 0]
    with np.errstate(invalid="ignore"):
        dev = np.abs(ts - tref[:, None]) - threshold
        hit = (dev >= 0) & (zs > reference_depth)
    k = np.where(hit.any(-1), np.argmax(hit, axis=-1), -1)
    rows = np.arange(t2.shape[0])
    kk = np.maximum(k, 1)
    z1, z0 = zs[rows, kk], zs[rows, kk - 1]
    d1, d0 = dev[rows, kk], dev[rows, kk - 1]
    with np.errstate(invalid="ignore", divide="ignore"):
        frac = np.where(z0 >= reference_depth, -d0 / (d1 - d0), np.nan)
        zref_side = reference_depth + (z1 - reference_depth) * (
            (threshold - 0) / np.maximum(np.abs(ts[rows, kk] - tref), 1e-300)
        )
    out = np.where(z0 >= reference_depth, z0 + frac * (z1 - z0), zref_side)
    out = np.where((k >= 0) & np.isfinite(tref), out, np.nan)
    return out.reshape(shape) if shape else np.asarray(out[0])


def thermocline_depth(
    depth: ArrayLike,
    temperature: ArrayLike,
    *,
    spacing: float | None = 1.0,
    refine: bool = False,
) -> tuple[FloatArray, FloatArray]:
    r"""Thermocline depth as the maximum of the binned gradient (rLakeAnalyzer ``thermo.depth``).

    The cast is averaged in bins ``[k·Δ, (k+1)·Δ)``; G = −dT/dz is taken
    between consecutive non-empty bins; the thermocline depth is the midpoint of
    the bin pair with the largest G — the definition of ``thermo.depth`` in
    rLakeAnalyzer (Read et al. 2011), applied to temperature instead of density.
    With ``refine=True`` the depth is moved between the two bins by the slopes
    of G on either side, as ``thermo.depth`` does.

    Parameters
    ----------
    depth, temperature : array_like
        Shape ``(..., n_levels)`` [m], [°C].
    spacing : float or None, default 1.0
        Bin width Δ [m]; ``None`` uses the levels as they are.
    refine : bool, default False
        Apply rLakeAnalyzer's interpolation between the two levels.

    Returns
    -------
    depth : numpy.ndarray
        Thermocline depth [m].
    gradient : numpy.ndarray
        The maximum binned G [°C/m].

    References
    ----------
    Read, J. S., Hamilton, D. P., Jones, I. D., Muraoka, K., Winslow, L. A.,
    Kroiss, R., Wu, C. H. and Gaiser, E. (2011). Derivation of lake mixing and
    stratification indices from high-resolution lake buoy data. *Environmental
    Modelling & Software* 26, 1325–1336. https://doi.org/10.1016/j.envsoft.2011.05.006

    Examples
    --------
    >>> import numpy as np
    >>> z = np.arange(0.0, 30.0, 0.1)
    >>> zt, g = thermocline_depth(z, 20 - 5 * np.tanh((z - 12.0) / 2))
    >>> float(zt), round(float(g), 2)
    (12.0, 2.4)
    """
    from ctdkit.binning import bin_edges, bin_index, bin_mean

    t = as_float_array(temperature, "temperature")
    shape = t.shape[:-1]
    if t.ndim == 0 or t.shape[-1] < 2:  # no pair of levels: no gradient
        nan = np.full(shape, np.nan)
        return nan, nan.copy()
    t2 = np.atleast_2d(t).reshape(-1, t.shape[-1])
    z2 = np.broadcast_to(as_float_array(depth, "depth"), t.shape).reshape(t2.shape)
    if spacing is not None:
        spacing = check_positive(spacing, "spacing")
        edges = bin_edges(z2, spacing)
        zb, _ = bin_mean(bin_index(z2, edges), z2, edges.size - 1)
        centers = 0.5 * (edges[:-1] + edges[1:])
        tb, cnt = bin_mean(bin_index(z2, edges), t2, edges.size - 1)
        zb = np.where(cnt > 0, centers, np.nan)
    else:
        zb, tb = z2, t2
    zs, ts, valid = _sort_rows(zb, tb)
    if zs.shape[-1] < 2:  # one bin: no gradient
        nan = np.full(shape, np.nan)
        return nan, nan.copy()
    with np.errstate(invalid="ignore", divide="ignore"):
        g = -(ts[:, 1:] - ts[:, :-1]) / (zs[:, 1:] - zs[:, :-1])
    fill = np.where(np.isfinite(g), g, -np.inf)
    k = np.argmax(fill, axis=-1)
    rows = np.arange(t2.shape[0])
    gmax = fill[rows, k]
    zmid = 0.5 * (zs[rows, k] + zs[rows, k + 1])
    if refine:
        km, kp = np.maximum(k - 1, 0), np.minimum(k + 1, g.shape[-1] - 1)
        zmid_all = 0.5 * (zs[:, 1:] + zs[:, :-1])
        with np.errstate(invalid="ignore", divide="ignore"):
            sdn = -(zmid_all[rows, kp] - zmid_all[rows, k]) / (g[rows, kp] - g[rows, k])
            sup = (zmid_all[rows, k] - zmid_all[rows, km]) / (g[rows, k] - g[rows, km])
            up, dn = zs[rows, k], zs[rows, k + 1]
            ref = dn * (sdn / (sdn + sup)) + up * (sup / (sdn + sup))
        use = (k > 0) & (k < g.shape[-1] - 1) & np.isfinite(ref)
        zmid = np.where(use, ref, zmid)
    bad = ~np.isfinite(gmax)
    zmid = np.where(bad, np.nan, zmid)
    gmax = np.where(bad, np.nan, gmax)
    if shape:
        return zmid.reshape(shape), gmax.reshape(shape)
    return np.asarray(zmid[0]), np.asarray(gmax[0])
