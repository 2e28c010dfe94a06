"""The plant: field sampling, sensors, vehicle step and energy of the closed loop, compiled once.

This module is the one closed loop of ctdkit.  :func:`simulate` advances the
vehicle (exact ZOH of G(s) = 0.086/(s(s + 0.1029)) with the PD controller),
samples the field (:func:`sample_field`), measures the sensor gradient
(:func:`measured_gradient`), integrates the T100 power and counts the
crossings of the true max-gradient depth; the depth reference comes either from
a given array (mission profiles, transits, any tracker through
:class:`Plant`) or from the compiled ESC update :func:`esc_step`.
:class:`Plant` wraps it for Python callers: :func:`ctdkit.esc.replay`,
:func:`ctdkit.esc.batch_replay` and :func:`ctdkit.trackers.track` all run
through it.

Every function here is plain Python on numpy arrays and scalars.  When numba is
installed they are compiled with ``@njit(cache=True)``; otherwise (or with
``CTDKIT_DISABLE_NUMBA=1``) the very same source runs in the interpreter, the
pure-Python fallback, so both give the same numbers.

The parameter vector (:func:`parameter_vector`) is indexed by the named slots
of :class:`P` (module constants such as ``OMEGA`` inside the compiled code);
the ESC state vector by :class:`S`.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ctdkit._numba import jit, njit
from ctdkit._typing import FloatArray, SeedLike
from ctdkit._validation import make_rng
from ctdkit.esc.config import ESCConfig
from ctdkit.esc.environment import Field
from ctdkit.esc.update import (  # noqa: F401  (slot constants are globals of the kernel)
    A1,
    A2,
    AD00,
    AD01,
    AD10,
    AD11,
    BD0,
    BD1,
    DIST,
    DT,
    FMAX,
    HP,
    HPDECAY,
    HPGAIN,
    HPX,
    INVN,
    INVSHARE,
    KP,
    KZETA,
    MAFFB,
    MAFIDX,
    MAFSUM,
    NOISE,
    NSHARE,
    OMEGA,
    OMEGAH,
    PA,
    PHI,
    PSIZE,
    PWR,
    SSIZE,
    TLAST,
    TSTART,
    XI,
    ZBOT,
    ZHAT,
    ZMAF,
    ZREF,
    ZTOP,
    K,
    P,
    S,
    esc_step,
    parameter_vector,
)
from ctdkit.esc.update import jit_inline as _jit_inline
from ctdkit.esc.vehicle import VehicleModel

__all__ = [
    "HAVE_NUMBA",
    "P",
    "S",
    "Plant",
    "esc_step",
    "measured_gradient",
    "parameter_vector",
    "sample_field",
    "simulate",
]


def _probe() -> None:  # pragma: no cover - only compiled lazily, never called
    return None


#: True when the kernel is compiled (numba installed and not disabled).
HAVE_NUMBA = njit(_probe) is not None

# Slots of the accumulator vector of :func:`simulate`.
ENERGY, CROSSINGS, SIDE, Y_NEXT = range(4)


@_jit_inline
def _interp_z(zq, z0, inv_dz, row):  # noqa: ANN001, ANN202
    """Linear interpolation in a regular depth row, holding the end values outside."""
    nz = row.shape[0]
    f = (zq - z0) * inv_dz
    if f <= 0.0:
        return row[0]
    if f >= nz - 1:
        return row[nz - 1]
    j = int(f)
    return row[j] + (f - j) * (row[j + 1] - row[j])


@_jit_inline
def sample_field(zq, tq, z0, inv_dz, table, times):  # noqa: ANN001, ANN201
    """Temperature [°C] of the tabulated field at depth ``zq`` [m], time ``tq`` [s].

    Bilinear in (depth, time) on the table of a :class:`~ctdkit.esc.Field`
    (``z0``, ``1/dz``, ``temperature``, ``times``), holding the edge values
    outside the table (the same numbers as ``Field.__call__``).
    """
    nt = times.shape[0]
    if nt == 1 or tq <= times[0]:
        return _interp_z(zq, z0, inv_dz, table[0])
    if tq >= times[nt - 1]:
        return _interp_z(zq, z0, inv_dz, table[nt - 1])
    i = np.searchsorted(times, tq) - 1
    u = (tq - times[i]) / (times[i + 1] - times[i])
    ta = _interp_z(zq, z0, inv_dz, table[i])
    tb = _interp_z(zq, z0, inv_dz, table[i + 1])
    return ta + u * (tb - ta)


@_jit_inline
def measured_gradient(z, t, z0, inv_dz, table, times, sensors, noise, k):  # noqa: ANN001, ANN201
    """Sensor gradient y [°C/m] of the vehicle with its CM at depth ``z`` at time ``t``.

    ``sensors`` holds the offsets [m] and least-squares weights [1/m] of the
    sensors (``ESCConfig.sensor_weights``; the weights are
    :func:`ctdkit.slopes.slope_weights`): y = −Σ wᵢ Tᵢ; for two sensors at
    ∓dist this is −(T2 − T1)/(2·dist).  ``noise[ns·k + i]`` [°C] is added to
    sensor ``i`` (``noise`` empty: no noise).
    """
    ns = sensors.shape[1]
    has_noise = noise.shape[0] > 0
    y = 0.0
    for i in range(ns):
        ti = sample_field(z + sensors[0, i], t, z0, inv_dz, table, times)
        if has_noise:
            ti += noise[ns * k + i]
        y -= sensors[1, i] * ti
    return y


@_jit_inline
def _interp_t(tq, times, values):  # noqa: ANN001, ANN202
    nt = times.shape[0]
    if nt == 1 or tq <= times[0]:
        return values[0]
    if tq >= times[nt - 1]:
        return values[nt - 1]
    i = np.searchsorted(times, tq) - 1
    u = (tq - times[i]) / (times[i + 1] - times[i])
    return values[i] + u * (values[i + 1] - values[i])


@_jit_inline
def _power(f, p):  # noqa: ANN001, ANN202
    """Electrical power [W] of ``p[NSHARE]`` thrusters sharing the force ``f`` equally.

    The thrust per thruster is capped at the largest thrust of the T100 table.
    """
    m = p[NSHARE]
    o = PWR if f >= 0.0 else PWR + 4
    g = min(abs(f) * p[INVSHARE], p[FMAX] if f >= 0.0 else p[FMAX + 1])
    return m * (p[o] + g * (p[o + 1] + g * (p[o + 2] + g * p[o + 3])))


@jit
def simulate(
    n,
    t0,
    ref_in,
    code,
    vs,
    s,
    buf,
    p,
    z0,
    dz,
    table,
    times,
    ztrue,
    noise,
    stride,
    out,
    acc,
    first,
    sensors,
):  # noqa: ANN001, ANN201, E501
    """Advance the closed loop ``n`` steps from time ``t0``.

    At step k (time t = t0 + kΔt) the sensors give y (:func:`measured_gradient`);
    the reference is ``ref_in[k]`` when ``ref_in`` is not empty (mission
    profiles/transits, trackers) or the ESC update :func:`esc_step` otherwise;
    the vehicle then advances one exact step.  Every ``stride``-th step (from
    step ``first``) is written to ``out`` (rows: t, z, zref, ẑ, ẑ_MAF, y, F, P,
    state, high-pass output, ξ).  ``acc`` accumulates energy [J], the
    crossings of the true max-gradient depth and the side of the last sample;
    ``acc[Y_NEXT]`` receives the noise-free gradient at the final state (the
    next sample a tracker sees).  ``vs`` (z, m, previous reference) and
    ``s``/``buf`` are updated in place.  Returns the number of rows written.
    """
    dt = p[DT]
    inv_dt = 1.0 / dt
    inv_dz = 1.0 / dz
    use_ref = ref_in.shape[0] > 0
    static = times.shape[0] == 1
    two = sensors.shape[1] == 2
    has_noise = noise.shape[0] > 0
    dist = p[DIST]
    inv2d = 1.0 / (2.0 * dist)
    row0 = table[0]
    zt_static = ztrue[0]
    kp, fa = p[KP], p[PA] - p[K]
    a00, a01, a10, a11, b0, b1 = p[AD00], p[AD01], p[AD10], p[AD11], p[BD0], p[BD1]
    zv, mv, rprev = vs[0], vs[1], vs[2]
    energy, cross, last = acc[ENERGY], acc[CROSSINGS], acc[SIDE]
    row = 0
    countdown = (first - 0) % stride
    for k in range(n):
        t = t0 + k * dt
        z = zv
        if two:  # measured_gradient for two sensors at ∓dist, with the constants hoisted
            if static:
                t1 = _interp_z(z - dist, z0, inv_dz, row0)
                t2 = _interp_z(z + dist, z0, inv_dz, row0)
            else:
                t1 = sample_field(z - dist, t, z0, inv_dz, table, times)
                t2 = sample_field(z + dist, t, z0, inv_dz, table, times)
            if has_noise:
                t1 += noise[2 * k]
                t2 += noise[2 * k + 1]
            y = -(t2 - t1) * inv2d
        else:
            y = measured_gradient(z, t, z0, inv_dz, table, times, sensors, noise, k)
        if use_ref:
            r = ref_in[k]
        else:
            r = esc_step(s, buf, y, t, p)
        f = kp * (fa * r - mv) + kp * (r - rprev) * inv_dt
        pw = _power(f, p)
        energy += pw * dt
        zt = zt_static if static else _interp_t(t, times, ztrue)
        side = 1.0 if z > zt else -1.0
        if last != 0.0 and side != last:
            cross += 1.0
        last = side
        if countdown == 0:
            out[0, row] = t
            out[1, row] = z
            out[2, row] = r
            out[3, row] = s[ZHAT]
            out[4, row] = s[ZMAF]
            out[5, row] = y
            out[6, row] = f
            out[7, row] = pw
            out[8, row] = code
            out[9, row] = s[HP]
            out[10, row] = s[XI]
            row += 1
            countdown = stride
        countdown -= 1
        zv, mv = a00 * zv + a01 * mv + b0 * r, a10 * z + a11 * mv + b1 * r
        rprev = r
    vs[0], vs[1], vs[2] = zv, mv, rprev
    acc[ENERGY], acc[CROSSINGS], acc[SIDE] = energy, cross, last
    acc[Y_NEXT] = measured_gradient(
        zv, t0 + n * dt, z0, inv_dz, table, times, sensors, ref_in[:0], 0
    )
    return row


#: Rows of the output buffer of :func:`simulate` / :class:`Plant`.
OUT_ROWS = ("time", "z", "zref", "z_hat", "z_hat_maf", "y", "F", "P", "state", "hpf", "xi")


class Plant:
    """The vehicle, its sensors and the field, advanced through the compiled :func:`simulate`.

    One object per run: it owns the vehicle state, the ESC state (when the
    reference is the built-in ESC), the energy and crossing counters and the
    decimated output buffer :attr:`out` (rows :data:`OUT_ROWS`).

    Parameters
    ----------
    field : Field
        The environment T(z, t).
    config : ESCConfig
        Vehicle gain, sensors (``dist``, ``n_sensors``, ``noise``), limits,
        step Δt, thrusters and the ESC parameters.
    n_total : int
        Number of steps Δt of the whole run.
    start : float
        Depth of the centre of mass at t = 0 [m] (at rest).
    rng : int or Generator, optional
        Seed of the sensor noise (``config.noise``).
    stride : int, default 1
        Keep every ``stride``-th step in :attr:`out`.
    fast : bool, default True
        Use the compiled kernel (False: the same code interpreted).

    Examples
    --------
    >>> from ctdkit.esc import make_field
    >>> cfg = ESCConfig(dt=0.01)
    >>> plant = Plant(make_field("gaussian", cfg), cfg, n_total=1000, start=10.0)
    >>> _ = plant.follow(12.0, 1000)            # ramp the reference 10 → 12 m over 10 s
    >>> round(plant.t, 2), 11.5 < plant.z < 12.0, plant.energy > 0
    (10.0, True, True)
    """

    def __init__(
        self,
        field: Field,
        config: ESCConfig,
        n_total: int,
        start: float,
        *,
        rng: SeedLike = None,
        stride: int = 1,
        fast: bool = True,
    ) -> None:
        from ctdkit.esc.controller import ESCController

        self.field, self.config, self.stride = field, config, int(stride)
        v = VehicleModel(config.kp, config.dt)
        z0 = float(start)
        self.vs = np.array([*v.initial_state(z0), z0])
        self.ctrl = ESCController(config, z0)
        self.out = np.empty((len(OUT_ROWS), int(n_total) // self.stride + 2))
        self.acc = np.zeros(4)
        self.k = 0
        self.n_total = int(n_total)
        self.row = 0
        self.rng = make_rng(rng) if config.noise > 0 else None
        self.sim: Any = simulate if fast else getattr(simulate, "py_func", simulate)
        self._zt = np.ascontiguousarray(field.z_true, dtype=np.float64)
        self._empty = np.zeros(0)
        self._sensors = config.sensor_weights()
        self._ramp = np.empty(0)
        self._frac = np.empty(0)
        self.acc[Y_NEXT] = measured_gradient(
            z0,
            0.0,
            field.z0,
            1.0 / field.dz,
            field.temperature,
            field.times,
            self._sensors,
            self._empty,
            0,
        )

    @property
    def remaining(self) -> int:
        """Steps left in the run."""
        return self.n_total - self.k

    @property
    def t(self) -> float:
        """Current time [s]."""
        return self.k * self.config.dt

    @property
    def z(self) -> float:
        """Current depth of the centre of mass [m]."""
        return float(self.vs[0])

    @property
    def zref(self) -> float:
        """Last depth reference [m]."""
        return float(self.vs[2])

    @property
    def energy(self) -> float:
        """Thruster energy so far [J]."""
        return float(self.acc[ENERGY])

    @property
    def crossings(self) -> int:
        """Crossings of the true max-gradient depth so far."""
        return int(self.acc[CROSSINGS])

    @property
    def gradient(self) -> float:
        """Noise-free sensor gradient at the current state [°C/m] (:meth:`noise` adds noise)."""
        return float(self.acc[Y_NEXT])

    def noise(self, size: int) -> FloatArray:
        """Gradient noise of ``size`` samples: −Σ wᵢ·N(0, σ²) per sample [°C/m] (zeros without)."""
        if self.rng is None:
            return np.zeros(size)
        e = self.rng.normal(0.0, self.config.noise, (size, self.config.n_sensors))
        return -(e @ self._sensors[1])

    def sensor_noise(self, n: int) -> FloatArray:
        """Noise [°C] of each sensor at each of the next ``n`` steps, flat (empty without noise).

        The draw :meth:`run` makes for ``n`` steps; one draw for the whole run
        gives the same numbers as one draw per call.
        """
        if self.rng is None:
            return self._empty
        return self.rng.normal(0.0, self.config.noise, self.config.n_sensors * int(n))

    def state_arrays(self) -> tuple[Any, ...]:
        """The arguments of :func:`simulate` this plant owns, in its order.

        Vehicle state (z, m, previous reference), ESC state, ESC buffer,
        parameter vector, the field's ``z0``, ``dz``, table and times and the
        true max-gradient depth; a compiled caller (a tracker's loop,
        :func:`ctdkit.trackers.kernels.run_tracker`) passes them on with
        :attr:`sensors` (updated in place, as by :meth:`run`).
        """
        f = self.field
        c = self.ctrl
        return (self.vs, c.state, c.buffer, c.params, f.z0, f.dz, f.temperature, f.times, self._zt)

    @property
    def sensors(self) -> FloatArray:
        """Sensor offsets [m] and least-squares weights [1/m] (``ESCConfig.sensor_weights``)."""
        return self._sensors

    def advanced(self, steps: int, rows: int) -> None:
        """Count ``steps`` steps and ``rows`` rows of :attr:`out` run by a compiled caller."""
        self.k += int(steps)
        self.row += int(rows)

    def run(self, n: int, ref: FloatArray | None, code: int) -> tuple[int, int]:
        """Advance ``n`` steps with the reference ``ref`` (None: the built-in ESC).

        Returns the first and last-plus-one rows of :attr:`out` written.
        """
        n = int(min(n, self.remaining))
        if n <= 0:
            return self.row, self.row
        # keep the stride phase global: first sample of this phase index k
        first = (-self.k) % self.stride
        vs, es, buf, p, z0, dz, table, times, ztrue = self.state_arrays()
        rows = self.sim(
            n,
            self.k * self.config.dt,
            self._empty if ref is None else ref[:n],
            float(code),
            vs,
            es,
            buf,
            p,
            z0,
            dz,
            table,
            times,
            ztrue,
            self.sensor_noise(n),
            self.stride,
            self.out[:, self.row :],
            self.acc,
            first,
            self._sensors,
        )
        start = self.row
        self.row += int(rows)
        self.k += n
        return start, self.row

    def follow(self, target: float, n: int, code: int = 2) -> tuple[int, int]:
        """Advance ``n`` steps with the reference ramped linearly from its last value to ``target``.

        A tracker updated every ``n`` steps drives the vehicle this way
        (first-order hold: no step in the reference, so no derivative kick).
        """
        n = int(min(n, self.remaining))
        if n <= 0:
            return self.row, self.row
        if self._frac.size != n:
            self._frac = np.arange(1, n + 1, dtype=np.float64) / n
            self._ramp = np.empty(n)
        r0 = float(self.vs[2])
        np.multiply(self._frac, float(target) - r0, out=self._ramp)
        self._ramp += r0
        return self.run(n, self._ramp, code)

    def restart_esc(self, z_hat: float) -> None:
        """Start the built-in ESC afresh at estimate ``z_hat`` [m] (phase origin: now)."""
        from ctdkit.esc.controller import ESCController

        self.ctrl = ESCController(self.config, z_hat, t_start=self.k * self.config.dt)
