"""Thermocline models: T(z), G(z), their internal parameterisation and Jacobians.

Every model is a continuous temperature profile T(z) [°C] of depth z [m,
positive down] whose gradient G = −dT/dz [°C/m] separates the water column into
a mixed layer, a thermocline and a deep layer (thesis §2.1, fig. 4.1, §4.2.2);
see :mod:`ctdkit.thermocline` for the table of models.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Literal

import numpy as np

from ctdkit._numba import njit
from ctdkit._typing import ArrayLike, FloatArray
from ctdkit._validation import as_float_array, check_choice
from ctdkit.analytic import ParabolaProfile, SigmoidProfile, sigmoid
from ctdkit.analytic import parabola_cap_integral as cap

if TYPE_CHECKING:
    from ctdkit.thermocline.guess import Guess

__all__ = [
    "DERIVED",
    "MODELS",
    "SIX_TEMPERATURE",
    "ModelName",
    "SigmoidModel",
    "SixParameterModel",
    "ThermoclineModel",
    "ThreeLayerModel",
    "ThreeParameterModel",
    "get_model",
    "param_names",
]

ModelName = Literal["six-parameter", "three-parameter", "three-layer", "tanh", "logistic"]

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
    #: True when ``theta[peak_index]`` is exactly the depth of the maximum gradient (the
    #: six-parameter model); a sigmoid's centre is not when its layer gradients differ.
    peak_is_max: bool = False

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
        a = ha * (cap(ua) + 2.0 / 3.0)
        b = hb * cap(ub)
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
    peak_is_max = True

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


#: The Jacobian columns of the six-parameter model that are not zero on its upper arc.
_UPPER = (0, 1, 2, 4, 5)


def _six_normal_equations(z, t, w, rows, theta, cost, a, g):
    """Cost, JᵀWJ and JᵀWr of the six-parameter model, one pass per cast (no Jacobian stored).

    The same Jacobian as :meth:`SixParameterModel.evaluate` (whose numpy code is
    the reference the tests compare this with), for the casts ``rows`` of
    ``z``/``t``/``w`` at parameters ``theta`` (len(rows), 7); levels with
    ``w == 0`` are skipped.  In the mixed layer (z ≤ z_t) the Jacobian is
    (1, −z, 0, …) and in the deep layer (z ≥ z_b) every column but dT/dG_b is a
    constant, so those levels only add to a few sums (five per layer) and the full
    7×7 update is made for the thermocline's levels only (the same sums, in another
    order: equal to rounding).  Compiled with numba when available (``nogil``, so
    threads over blocks of casts run in parallel).
    """
    jj = np.empty(7)
    cd = np.empty(7)
    for k in range(rows.size):
        i = rows[k]
        t0, ga, gm, gb, zm = theta[k, 0], theta[k, 1], theta[k, 2], theta[k, 3], theta[k, 4]
        ha, hb = np.exp(theta[k, 5]), np.exp(theta[k, 6])
        c = 0.0
        for u in range(7):
            g[k, u] = 0.0
            for v in range(7):
                a[k, u, v] = 0.0
        # the deep layer (u_b = 1): every Jacobian column but dT/dG_b is a constant
        ad, bd = ha * (2.0 / 3.0), hb * (1.0 - 1.0 / 3.0)
        cd[0] = 1.0
        cd[1] = ad - zm
        cd[2] = -(ad + bd)
        cd[3] = 0.0
        cd[4] = (gm - ga) - (gm - gb)
        cd[5] = -(2.0 / 3.0) * (gm - ga) * ha
        cd[6] = -(2.0 / 3.0) * (gm - gb) * hb
        tdeep = t0 + ga * cd[1] + gm * cd[2]
        # sums over the mixed layer (u_a = -1: T = T0 - G_a z) and the deep layer
        m_w = m_z = m_zz = m_r = m_zr = 0.0
        d_w = d_3 = d_33 = d_r = d_3r = 0.0
        for m in range(z.shape[1]):
            wm = w[i, m]
            if wm == 0.0:
                continue
            zz = z[i, m]
            d = zz - zm
            if d <= -ha:
                r = t0 - ga * zz - t[i, m]
                c += wm * r * r
                m_w += wm
                m_z += wm * zz
                m_zz += wm * zz * zz
                m_r += wm * r
                m_zr += wm * zz * r
                continue
            if d >= hb:
                j3 = bd - d
                r = tdeep + gb * j3 - t[i, m]
                c += wm * r * r
                d_w += wm
                d_3 += wm * j3
                d_33 += wm * j3 * j3
                d_r += wm * r
                d_3r += wm * j3 * r
                continue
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
            if d <= 0.0:
                # the upper arc (u_b = 0): dT/dG_b = dT/dlog h_b = 0, whose products
                # would add zeros: the other five columns only (the same sums)
                for ui in range(5):
                    u = _UPPER[ui]
                    wj = wm * jj[u]
                    g[k, u] += wj * r
                    for vi in range(ui + 1):
                        a[k, u, _UPPER[vi]] += wj * jj[_UPPER[vi]]
                continue
            for u in range(7):
                wj = wm * jj[u]
                g[k, u] += wj * r
                for v in range(u + 1):
                    a[k, u, v] += wj * jj[v]
        # mixed layer: Jacobian (1, -z, 0, ...)
        g[k, 0] += m_r
        g[k, 1] -= m_zr
        a[k, 0, 0] += m_w
        a[k, 1, 0] -= m_z
        a[k, 1, 1] += m_zz
        # deep layer: constant columns cd, and dT/dG_b = b_d - (z - z_m)
        for u in range(7):
            if u == 3:
                g[k, 3] += d_3r
                for v in range(3):
                    a[k, 3, v] += cd[v] * d_3
                a[k, 3, 3] += d_33
                continue
            g[k, u] += cd[u] * d_r
            for v in range(u + 1):
                if v == 3:
                    a[k, u, 3] += cd[u] * d_3
                else:
                    a[k, u, v] += cd[u] * cd[v] * d_w
        cost[k] = c
        for u in range(7):
            for v in range(u):
                a[k, v, u] = a[k, u, v]


def _six_temperature_rows(z, pub, out):
    """:meth:`SixParameterModel.temperature` of each cast ``i`` (``pub[i]``) at the depths ``z[i]``.

    The numpy expression term by term, compiled (numba, one pass, no temporaries):
    equal to rounding (``u³`` is ``u·u·u`` here and a ``pow`` in numpy, ≤ 1 ulp apart).
    """
    n, m = z.shape
    for i in range(n):
        t0, ga, gm, gb = pub[i, 0], pub[i, 1], pub[i, 2], pub[i, 3]
        zm = pub[i, 5]
        ha, hb = zm - pub[i, 4], pub[i, 6] - zm
        for j in range(m):
            zz = z[i, j]
            d = zz - zm
            # d / 0 as numpy: ±inf or NaN, never ZeroDivisionError
            xa = d / ha if ha != 0.0 else d * np.inf
            xb = d / hb if hb != 0.0 else d * np.inf
            ua = min(max(xa, -1.0), 0.0) if xa == xa else xa
            ub = min(max(xb, 0.0), 1.0) if xb == xb else xb
            a = ha * ((ua - ua * ua * ua / 3.0) + 2.0 / 3.0)
            b = hb * (ub - ub * ub * ub / 3.0)
            out[i, j] = t0 - ga * min(zz, zm) - gb * max(d, 0.0) - (gm - ga) * a - (gm - gb) * b
    return out


def _tanh_normal_equations(z, t, w, rows, theta, cost, a, g):
    """Cost, JᵀWJ and JᵀWr of the ``tanh`` model, one pass per cast (no Jacobian stored).

    The Jacobian of :meth:`SigmoidModel.evaluate` (``theta`` = T0, G_m, G_d, ΔT, z0,
    ln h), for the casts ``rows`` of ``z``/``t``/``w``; levels with ``w == 0`` are
    skipped.  Compiled with numba when available, as :func:`_six_normal_equations`.
    """
    jj = np.empty(6)
    for k in range(rows.size):
        i = rows[k]
        t0, gm, gd, dt, z0 = theta[k, 0], theta[k, 1], theta[k, 2], theta[k, 3], theta[k, 4]
        h = np.exp(theta[k, 5])
        c = 0.0
        for u in range(6):
            g[k, u] = 0.0
            for v in range(6):
                a[k, u, v] = 0.0
        for m in range(z.shape[1]):
            wm = w[i, m]
            if wm == 0.0:
                continue
            zz = z[i, m]
            x = (zz - z0) / h
            th = np.tanh(x)
            sv = 0.5 * (1.0 + th)
            ds = 0.5 * (1.0 - th * th)
            dfds = (gm - gd) * zz - dt
            r = t0 - ((1.0 - sv) * gm + sv * gd) * zz - dt * sv - t[i, m]
            jj[0] = 1.0
            jj[1] = -(1.0 - sv) * zz
            jj[2] = -sv * zz
            jj[3] = -sv
            jj[4] = -dfds * ds / h
            jj[5] = -dfds * ds * x
            c += wm * r * r
            for u in range(6):
                wj = wm * jj[u]
                g[k, u] += wj * r
                for v in range(u + 1):
                    a[k, u, v] += wj * jj[v]
        cost[k] = c
        for u in range(6):
            for v in range(u):
                a[k, v, u] = a[k, u, v]


_six_normal_equations_numba = njit(_six_normal_equations)
_tanh_normal_equations_numba = njit(_tanh_normal_equations)
#: Compiled :meth:`SixParameterModel.temperature` by cast (``z`` (n, m), ``pub`` (n, 7),
#: ``out`` (n, m)); None without numba.
SIX_TEMPERATURE = njit(_six_temperature_rows)
#: Fused cost/normal-equation kernels by model (linear loss; numpy path otherwise).
FUSED = {
    k: f
    for k, f in (
        ("six-parameter", _six_normal_equations_numba),
        ("tanh", _tanh_normal_equations_numba),
    )
    if f is not None
}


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
        # maximum of G on a grid of 0.1 h over z0 ± 3 h, then of 0.01 h around the best
        # point (the 601 points of a 0.01 h grid over z0 ± 3 h where G has one maximum),
        # refined by a parabola through 3 points
        rows = np.arange(pub.shape[0])
        coarse = np.linspace(-3.0, 3.0, 61)
        k = np.argmax(self.gradient(z0 + h * coarse, **kw), axis=-1)
        u = coarse[k][:, None] + np.linspace(-0.1, 0.1, 21)
        g = self.gradient(z0 + h * u, **kw)
        k = np.clip(np.argmax(g, axis=-1), 1, u.shape[1] - 2)
        g0, g1, g2 = g[rows, k - 1], g[rows, k], g[rows, k + 1]
        den = g0 - 2 * g1 + g2
        with np.errstate(invalid="ignore", divide="ignore"):
            off = np.where(den < 0, 0.5 * (g0 - g2) / den, 0.0)
        du = 0.01
        zmax = z0[:, 0] + h[:, 0] * (u[rows, k] + off * du)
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


def param_names(model: ThermoclineModel) -> tuple[str, ...]:
    """Names of a fit's columns: the model's parameters, then :data:`DERIVED`."""
    return model.params + tuple(d for d in DERIVED if d not in model.params)
