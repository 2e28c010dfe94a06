"""The ESC update of the closed loop: named parameter and state slots, and :func:`esc_step`.

The lowest layer of :mod:`ctdkit.esc.plant` (which compiles :func:`esc_step`
into its loop) and of :class:`ctdkit.esc.ESCController` (which calls it one
step at a time): the parameter vector (:func:`parameter_vector`) is indexed by
the named slots of :class:`P` (module constants such as ``OMEGA`` inside the
compiled code), the ESC state vector by :class:`S`.  Plain Python on numpy
arrays and scalars, compiled with numba when it is available.
"""

from __future__ import annotations

import math

import numpy as np

from ctdkit._numba import jit
from ctdkit._typing import FloatArray
from ctdkit.esc.config import ESCConfig
from ctdkit.esc.energy import T100_MAX_THRUST, coefficient_vector
from ctdkit.esc.vehicle import PLANT_A, VehicleModel

__all__ = ["P", "S", "esc_step", "jit_inline", "parameter_vector"]


# Named slots of the parameter vector (compile-time constants in the kernel).
OMEGA, PHI, KZETA, A1, A2, ZTOP, ZBOT, HPDECAY, HPGAIN, OMEGAH = range(10)
DIST, DT, MAFFB, KP, AD00, AD01, AD10, AD11, BD0, BD1 = range(10, 20)
PA, K, NOISE = range(20, 23)
PWR = 23  # 8 power coefficients follow: forward c0..c3, reverse c0..c3
NSHARE = 31  # number of thrusters sharing the force
FMAX = 32  # largest thrust of the power table (forward, reverse) [N]
TSTART = 34  # time the ESC started (phase origin of the sines) [s]
INVSHARE = 35  # 1 / NSHARE
INVN = 36  # 1 / length of the moving-average buffer
PSIZE = 37

# Named slots of the ESC state vector.
ZHAT, HPX, MAFSUM, MAFIDX, ZMAF, ZREF, TLAST, HP, XI = range(9)
SSIZE = 9


class P:
    """Named slots of the parameter vector (:func:`parameter_vector`)."""

    OMEGA, PHI, KZETA, A1, A2, ZTOP, ZBOT = OMEGA, PHI, KZETA, A1, A2, ZTOP, ZBOT
    HPDECAY, HPGAIN, OMEGAH, DIST, DT, MAFFB, KP = HPDECAY, HPGAIN, OMEGAH, DIST, DT, MAFFB, KP
    AD00, AD01, AD10, AD11, BD0, BD1 = AD00, AD01, AD10, AD11, BD0, BD1
    PA, K, NOISE, PWR, NSHARE, FMAX = PA, K, NOISE, PWR, NSHARE, FMAX
    TSTART, INVSHARE, INVN, SIZE = TSTART, INVSHARE, INVN, PSIZE


class S:
    """Named slots of the ESC state vector."""

    ZHAT, HPX, MAFSUM, MAFIDX, ZMAF, ZREF, T, HP, XI = (
        ZHAT,
        HPX,
        MAFSUM,
        MAFIDX,
        ZMAF,
        ZREF,
        TLAST,
        HP,
        XI,
    )
    SIZE = SSIZE


def parameter_vector(config: ESCConfig) -> FloatArray:
    """Pack ``config`` (and the vehicle and energy models) into the kernel's vector.

    Examples
    --------
    >>> p = parameter_vector(ESCConfig())
    >>> float(p[P.KP]), float(p[P.A1]), p.size == P.SIZE
    (25.0, 0.5, True)
    """
    p = np.zeros(PSIZE)
    wh = config.cutoff
    p[OMEGA], p[PHI], p[KZETA] = config.omega, config.phi, config.k_zeta
    p[A1], p[A2], p[ZTOP], p[ZBOT] = config.a1, config.a2, config.z_top, config.z_bottom
    p[HPDECAY] = math.exp(-wh * config.dt)
    p[HPGAIN] = -math.expm1(-wh * config.dt) / wh
    p[OMEGAH], p[DIST], p[DT] = wh, config.dist, config.dt
    p[MAFFB] = 1.0 if config.maf_feedback else 0.0
    vehicle = VehicleModel(config.kp, config.dt)
    a_d, b_d = vehicle.discrete()
    p[KP] = config.kp
    p[AD00], p[AD01], p[AD10], p[AD11] = a_d.ravel()
    p[BD0], p[BD1] = b_d
    p[PA], p[K], p[NOISE] = PLANT_A, vehicle.k, config.noise
    p[PWR : PWR + 8] = coefficient_vector()
    p[NSHARE] = config.thrusters
    p[INVSHARE] = 1.0 / config.thrusters
    p[INVN] = 1.0 / config.maf_length
    p[FMAX], p[FMAX + 1] = T100_MAX_THRUST
    return p


def jit_inline(func):  # noqa: ANN001, ANN202
    """``jit(func, inline=True)``: the decorator of the loop's small kernels."""
    return jit(func, inline=True)


@jit_inline
def esc_step(s, buf, y, t, p):  # noqa: ANN001, ANN201
    """One ESC update with the gradient sample ``y`` taken at time ``t``.

    High-pass (exact ZOH of s/(s+ω_h), zero initial state), demodulation by
    A1·sin(ωt − Φ), integration Ẑ += K_ζ·ξ·Δt clipped to [z_top, z_bottom]
    (anti-windup), moving average of Ẑ over N samples, reference
    sat(Ẑ + A2·sin ωτ), τ = t − t_start.  Updates ``s`` and ``buf`` in place
    (``s[HP]``, ``s[XI]``: the high-pass output and the demodulated signal ξ of
    this step); returns Zref.
    """
    hp = y - p[OMEGAH] * s[HPX]
    s[HPX] = p[HPDECAY] * s[HPX] + p[HPGAIN] * y
    tau = t - p[TSTART]
    sn = math.sin(p[OMEGA] * tau)
    xi = hp * p[A1] * (sn if p[PHI] == 0.0 else math.sin(p[OMEGA] * tau - p[PHI]))
    s[HP] = hp
    s[XI] = xi
    z = s[ZHAT] + p[KZETA] * xi * p[DT]
    if z < p[ZTOP]:
        z = p[ZTOP]
    elif z > p[ZBOT]:
        z = p[ZBOT]
    s[ZHAT] = z
    n = buf.shape[0]
    i = int(s[MAFIDX])
    s[MAFSUM] += z - buf[i]
    buf[i] = z
    i += 1
    s[MAFIDX] = 0 if i >= n else i
    zm = s[MAFSUM] * p[INVN]  # a running sum: rounding may step a few ulp past the limits
    s[ZMAF] = p[ZTOP] if zm < p[ZTOP] else (p[ZBOT] if zm > p[ZBOT] else zm)
    base = s[ZMAF] if p[MAFFB] > 0.5 else z
    r = base + p[A2] * sn
    if r < p[ZTOP]:
        r = p[ZTOP]
    elif r > p[ZBOT]:
        r = p[ZBOT]
    s[ZREF] = r
    s[TLAST] = t
    return r
