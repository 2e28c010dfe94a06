"""Tests of ctdkit.esc: blocks, thesis results (ch. 6-7), controller/kernel agreement, CLI."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ctdkit import datasets
from ctdkit.analytic import GaussianProfile, ParabolaProfile
from ctdkit.esc import (
    ESCConfig,
    ESCController,
    Field,
    VehicleModel,
    batch_replay,
    closed_loop_phase,
    field_from_analytic,
    field_from_cast,
    field_from_dataset,
    field_from_function,
    field_from_profiles,
    power,
    replay,
    sensor_gradient,
)
from ctdkit.esc import energy as energy_mod
from ctdkit.esc.metrics import compute_metrics
from ctdkit.esc.mission import STATE_CODES, first_reference, profile_reference
from ctdkit.legs import find_legs

FAST = ESCConfig(dt=0.01)  # Δt = 10 ms except where the test is about Δt
REAL = dict(a1=0.1, a2=1.25, k_zeta=3.0)  # thesis §7.3 real-data settings


@pytest.fixture(scope="module")
def parabola():
    return replay("thesis-parabola", FAST)


# ---------------------------------------------------------------- configuration
def test_config_defaults_table_6_3():
    c = ESCConfig()
    assert (c.omega, c.phi, c.k_zeta, c.k_pid, c.a1, c.a2) == (0.21, 0.0, 10.0, 5.0, 0.5, 1.0)
    assert (c.cm, c.dist, c.z_top, c.z_bottom, c.dt) == (0.675, 0.5, 0.675, 30.0, 1e-3)
    assert c.kp == 25.0 and c.cutoff == pytest.approx(0.021)
    assert c.maf_length == round(2 * np.pi / 0.21 / 1e-3)


@pytest.mark.parametrize(
    ("kw", "match"),
    [
        ({"omega": 0.0}, "omega"),
        ({"dt": -1.0}, "dt"),
        ({"z_top": 5.0, "z_bottom": 4.0}, "z_bottom must be deeper"),
        ({"noise": -0.1}, "noise"),
        ({"a1": float("nan")}, "a1"),
        ({"omega_h": -1.0}, "omega_h"),
        ({"thrusters": 5}, "thrusters"),
        ({"start_fraction": 0.0}, "start_fraction"),
    ],
)
def test_config_errors(kw, match):
    with pytest.raises(ValueError, match=match):
        ESCConfig(**kw)


# ---------------------------------------------------------------- vehicle
def test_closed_loop_lag_eq_6_7():
    # thesis eq. 6.7: -5.59 deg at 0.2094 rad/s for Kp' = 5 Kp = 25 (read off a Bode plot)
    assert closed_loop_phase(25.0, 0.2094) == pytest.approx(-5.59, abs=0.05)
    # §6.3.2: -36 deg for Kp = 5 at T = 20 s
    assert closed_loop_phase(5.0, 2 * np.pi / 20) == pytest.approx(-36.0, abs=0.5)


@pytest.mark.parametrize("dt", [0.001, 0.05])
def test_vehicle_exact_step_response(dt):
    # closed loop Z/Zref = k/(s+k): step response 1 - exp(-k t), exact at any step
    v = VehicleModel(25.0, dt)
    a_d, b_d = v.discrete()
    x = v.initial_state(0.0)
    n = int(round(2.0 / dt))
    for _ in range(n):
        x = a_d @ x + b_d * 1.0
    assert x[0] == pytest.approx(1 - np.exp(-v.k * 2.0), abs=1e-12)


def test_dt_independence():
    # issue: Ẑ after 2500 s at Δt = 1 ms and 10 ms agree within 0.02 m
    a = replay("thesis-parabola", ESCConfig(dt=1e-3), record_dt=1.0).metrics
    b = replay("thesis-parabola", ESCConfig(dt=1e-2), record_dt=1.0).metrics
    assert abs(a.z_hat_final - b.z_hat_final) < 0.02
    assert abs(a.z_hat_maf_final - b.z_hat_maf_final) < 0.02


# ---------------------------------------------------------------- environment and sensors
def test_field_analytic_interpolation_and_hold_policy():
    p = ParabolaProfile()
    f = field_from_analytic(p, (0.0, 30.0))
    z = np.linspace(0.0, 30.0, 997)
    assert np.abs(f(z) - p.temperature(z)).max() < 1e-6
    assert float(f(-3.0)) == pytest.approx(float(p.temperature(0.0)))  # held above the table
    assert float(f(40.0)) == pytest.approx(float(p.temperature(30.0)))  # held below
    assert f.z_true[0] == 15.0 and f.g_true[0] == pytest.approx(0.225)


def test_field_time_varying_and_profiles():
    prof = datasets.analytic("time-varying")
    f = field_from_analytic(prof, (0.0, 30.0), duration=3000)
    assert f.time_varying
    assert float(f(10.0, 700.0)) == pytest.approx(float(prof.temperature(10.0, 700.0)), abs=1e-6)
    np.testing.assert_allclose(f.truth([0.0, 3000.0])[0], [12.0, 18.0])
    z = np.arange(0.0, 20.5, 0.5)
    g = field_from_profiles([0.0, 100.0], z, np.stack([20 - 0.1 * z, 20 - 0.3 * z]))
    assert float(g(10.0, 50.0)) == pytest.approx(20 - 0.2 * 10)
    with pytest.raises(ValueError, match="shape"):
        field_from_profiles([0.0], z, np.zeros((2, z.size)))
    with pytest.raises(ValueError, match="regular"):
        field_from_profiles([0.0], np.r_[0.0, 1.0, 3.0], np.zeros((1, 3)))


def test_field_from_cast_and_function():
    z = np.linspace(0, 20, 801)
    f = field_from_cast(z, 20 - 2 * np.tanh((z - 10) / 2), spacing=0.5)
    assert abs(f.z_true[0] - 10.0) <= 0.25
    h = field_from_function(lambda d: 20 - 0.05 * d**2, (0.0, 10.0))
    assert float(h(4.0)) == pytest.approx(19.2)
    with pytest.raises(ValueError, match="fewer than 2"):
        field_from_cast([1.0, 2.0, 3.0], [np.nan, np.nan, 1.0])
    with pytest.raises(ValueError, match="z_range"):
        field_from_function(lambda d: d, (5.0, 1.0))
    with pytest.raises(ValueError, match="Field.temperature"):
        Field(0.0, 1.0, np.zeros((1, 1)), np.zeros(1), np.zeros(1), np.zeros(1))


def test_field_from_builtin_time_varying_dataset():
    ds = datasets.load("time-varying")
    f = field_from_dataset(ds, time_varying=True)
    assert f.times[-1] == 3000.0
    assert f.truth(3000.0)[0] == pytest.approx(18.0, abs=0.05)
    static = field_from_dataset(datasets.load("thesis-parabola"))
    assert static.z_true[0] == pytest.approx(15.0, abs=0.05)


def test_sensor_gradient():
    # two sensors: y = -(T2 - T1)/(Z2 - Z1) (thesis §6.8)
    assert float(sensor_gradient([20.0, 19.5], [-0.5, 0.5])) == pytest.approx(0.5)
    offs = np.array([-0.5, -0.25, 0.0, 0.25, 0.5])
    assert float(sensor_gradient(10 - 0.3 * offs, offs)) == pytest.approx(0.3)
    a = sensor_gradient([20.0, 19.5], [-0.5, 0.5], noise=0.01, rng=3)
    b = sensor_gradient([20.0, 19.5], [-0.5, 0.5], noise=0.01, rng=3)
    assert a == b and a != 0.5
    with pytest.raises(ValueError, match="sensors"):
        sensor_gradient([20.0, 19.0, 18.0], [-0.5, 0.5])


def test_n_sensor_least_squares_gradient():
    # five sensors over the same 1 m body: same tracking, gradient by least squares
    cfg = FAST.replace(n_sensors=5, noise=0.01)
    r = replay("thesis-parabola", cfg, rng=0)
    assert r.metrics.z_hat_maf_final == pytest.approx(15.0, abs=0.2)
    w = cfg.sensor_weights()
    assert w.shape == (2, 5) and w[1] @ w[0] == pytest.approx(1.0)
    with pytest.raises(ValueError, match="n_sensors"):
        ESCConfig(n_sensors=1)


def test_noise_is_seeded():
    cfg = FAST.replace(noise=0.01)
    a = replay("thesis-parabola", cfg, duration=100, rng=1).series["y"].values
    b = replay("thesis-parabola", cfg, duration=100, rng=1).series["y"].values
    c = replay("thesis-parabola", FAST, duration=100).series["y"].values
    np.testing.assert_array_equal(a, b)
    assert np.abs(a - c).max() > 1e-3


# ---------------------------------------------------------------- energy
def test_t100_coefficients_match_refit(shared_data):
    # §6.7: least-squares fit of the published T100 data, forward and reverse separately
    fwd, rev = energy_mod.fit_t100(*energy_mod.load_t100_table(shared_data / "t100/t100_data.csv"))
    np.testing.assert_allclose(fwd, energy_mod.T100_FORWARD, rtol=1e-4, atol=1e-6)
    np.testing.assert_allclose(rev, energy_mod.T100_REVERSE, rtol=1e-4, atol=1e-6)


def test_power_model():
    f = np.linspace(-60, 80, 141)
    p = power(f)
    assert (p > 0).all()
    assert np.all(np.diff(power(np.linspace(0, 20, 50))) > 0)
    assert float(power(0.0, thrusters=4)) == pytest.approx(4 * energy_mod.T100_FORWARD[0])
    assert energy_mod.energy([0.0, 10.0], [0.0, 0.0]) == pytest.approx(10 * float(power(0.0)))
    with pytest.raises(ValueError, match="thrusters"):
        power(1.0, thrusters=0)


# ---------------------------------------------------------------- thesis results
def test_parabola_fig_7_2(parabola):
    # fig. 7.2 / table 6.3: Ẑ_MAF -> 15 m and measured gradient -> 0.225 °C/m
    m = parabola.metrics
    assert m.z_hat_maf_final == pytest.approx(15.0, abs=0.1)
    assert m.gradient_final == pytest.approx(0.225, abs=0.005)
    assert m.t_converge_s is not None and m.t_converge_s < 1500
    assert m.steady_state_error_m < 0.05
    s = parabola.series
    assert set(s.data_vars) >= {"z", "zref", "z_hat", "z_hat_maf", "y", "F", "P", "state"}
    assert s.sizes["time"] == 25000  # 2500 s stored every 0.1 s


def test_table_6_2_crossings_and_energy(capsys):
    # table 6.2: T = 90, 30, 10 s over 2500 s
    thesis = {90: (4.0114e3, 56), 30: (5.8514e3, 131), 10: (2.992e4, 385)}
    energies = {}
    for period, (e_thesis, cross) in thesis.items():
        m = replay("thesis-parabola", FAST.replace(omega=2 * np.pi / period), record_dt=1.0).metrics
        assert abs(m.crossings - cross) <= 0.15 * cross
        energies[period] = m.energy_J
        with capsys.disabled():
            print(
                f"\nT = {period:2d} s: {m.crossings} crossings (thesis {cross}), "
                f"E = {m.energy_J:.4g} J (thesis {e_thesis:.4g} J)"
            )
    assert energies[90] < energies[30] < energies[10]
    assert 3 < energies[10] / energies[30] < 8  # thesis 5.1


def test_gaussian_fig_7_4():
    m = replay("gaussian", FAST.replace(a2=1.5, k_zeta=15)).metrics
    assert m.z_hat_maf_final == pytest.approx(15.0, abs=0.1)
    assert m.gradient_final == pytest.approx(0.225, abs=0.01)


def test_asymmetric_fig_7_7():
    m = replay("asymmetric", FAST).metrics
    assert m.t_converge_s is not None
    assert abs(m.z_hat_maf_final - 12.0) < 0.5


def test_time_varying_fig_7_9():
    # fig. 7.9: after 500 s the ESC follows the moving thermocline (start at its initial depth)
    s = replay("time-varying", FAST, duration=3000, start_depth=12.0).series
    late = s["time"].values > 500
    err = np.abs(s["z_hat_maf"].values - s["z_true"].values)[late]
    assert err.max() < 0.5


def test_a1_k_zeta_trade_fig_6_18(parabola):
    # fig. 6.18: A1/2 with 2 K_zeta gives the same Ẑ trajectory
    other = replay("thesis-parabola", FAST.replace(a1=0.25, k_zeta=20.0))
    np.testing.assert_allclose(other.series["z_hat"], parabola.series["z_hat"], atol=1e-9)


def test_stability_limit_fig_6_23():
    cfg = FAST.replace(a1=2.75, a2=2.75)
    s = replay("thesis-parabola", cfg).series
    assert s["z"].min() > cfg.z_top - 0.5 and s["z"].max() < cfg.z_bottom + 0.5
    assert abs(float(s["z_hat_maf"][-1]) - 15.0) < 0.5


@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    a1=st.floats(0.0, 5.0),
    a2=st.floats(0.0, 6.0),
    k_zeta=st.floats(-50.0, 200.0),
    omega=st.floats(0.05, 2.0),
    z_top=st.floats(0.0, 10.0),
    span=st.floats(2.0, 40.0),
    z0=st.floats(-10.0, 60.0),
    sigma=st.floats(0.5, 10.0),
    start=st.floats(-5.0, 60.0),
)
def test_reference_never_leaves_limits(a1, a2, k_zeta, omega, z_top, span, z0, sigma, start):
    cfg = ESCConfig(
        dt=0.05, a1=a1, a2=a2, k_zeta=k_zeta, omega=omega, z_top=z_top, z_bottom=z_top + span
    )
    r = replay(
        GaussianProfile(g=0.3, z0=z0, sigma=sigma),
        cfg,
        duration=60,
        start_depth=start,
        record_dt=0.05,
    )
    zref, zhat = r.series["zref"].values, r.series["z_hat"].values
    assert zref.min() >= cfg.z_top and zref.max() <= cfg.z_bottom
    assert zhat.min() >= cfg.z_top and zhat.max() <= cfg.z_bottom


# ---------------------------------------------------------------- controller, kernel, fallback
def test_controller_matches_kernel():
    r = replay("thesis-parabola", FAST, duration=60, start_depth=5.0, record_dt=FAST.dt)
    s = r.series
    c = ESCController(FAST, z_hat=5.0)
    zref = np.array([c.step(y, t) for y, t in zip(s["y"].values, s["time"].values, strict=True)])
    np.testing.assert_array_equal(zref, s["zref"].values)
    assert c.z_hat == s["z_hat"].values[-1] and c.z_hat_maf == s["z_hat_maf"].values[-1]


def test_interpreted_kernel_same_numbers():
    a = replay("gaussian", FAST, duration=20, record_dt=FAST.dt)
    b = replay("gaussian", FAST, duration=20, record_dt=FAST.dt, fast=False)
    np.testing.assert_array_equal(a.series["z"].values, b.series["z"].values)
    assert a.metrics == b.metrics


def test_pure_python_fallback_same_numbers():
    code = (
        "from ctdkit.esc import ESCConfig, replay;"
        "m = replay('gaussian', ESCConfig(dt=0.01), duration=20).metrics;"
        "print(repr((m.z_hat_final, m.z_hat_maf_final, m.energy_J, m.crossings)))"
    )
    env = {**os.environ, "CTDKIT_DISABLE_NUMBA": "1"}
    out = subprocess.run(
        [sys.executable, "-c", code],
        env=env,
        capture_output=True,
        text=True,
        check=True,
        cwd=os.path.dirname(os.path.dirname(__file__)),
    )
    m = replay("gaussian", FAST, duration=20).metrics
    assert eval(out.stdout) == (m.z_hat_final, m.z_hat_maf_final, m.energy_J, m.crossings)


# ---------------------------------------------------------------- mission (fig. 3.5)
def test_mission_profiles_then_esc():
    r = replay("thesis-parabola", FAST, mission="profiles-then-esc")
    assert r.profiles is not None
    legs = find_legs(r.profiles["z"].values)
    assert legs.n_legs == 4 and legs.direction.tolist() == [1, -1, 1, -1]
    assert r.profiles["z"].max() > 29.5
    assert r.metrics.z_hat_maf_final == pytest.approx(15.0, abs=0.1)
    cast = r.profiles_as_cast()
    assert cast.sizes["sample"] == r.profiles.sizes["sample"]


def test_mission_profiles_surface_esc_40_percent():
    r = replay("thesis-parabola", FAST, mission="profiles-surface-esc")
    s = r.series
    esc = s["state"].values == STATE_CODES["esc"]
    assert (s["state"].values == STATE_CODES["transit"]).any()
    # 40 % of 0.225 °C/m is first reached at 15 - sqrt(135) = 3.38 m
    assert float(s["z_hat"].values[esc][0]) == pytest.approx(15 - np.sqrt(135), abs=0.4)
    assert r.metrics.z_hat_maf_final == pytest.approx(15.0, abs=0.1)
    user = replay("thesis-parabola", FAST, mission="profiles-surface-esc", start_depth=10.0)
    esc = user.series["state"].values == STATE_CODES["esc"]
    assert float(user.series["z_hat"].values[esc][0]) == pytest.approx(10.0, abs=0.1)


def test_mission_time_without_track_returns_to_surface():
    r = replay("thesis-parabola", FAST.replace(mission_time=100.0), duration=300)
    s = r.series
    assert s["state"].values[-1] == STATE_CODES["surfacing"]
    assert float(s["z"][-1]) == pytest.approx(FAST.z_top, abs=0.05)
    assert r.metrics.t_converge_s is None
    tracked = replay("thesis-parabola", FAST.replace(mission_time=2000.0), start_depth=15.0)
    assert tracked.series["state"].values[-1] == STATE_CODES["esc"]


def test_first_reference_and_profile_reference():
    z = np.linspace(0, 30, 301)
    g = 0.225 - ((z - 15) ** 2) / 1000
    assert first_reference(z, g) == pytest.approx(15 - np.sqrt(135), abs=0.4)
    with pytest.raises(ValueError, match="no positive gradient"):
        first_reference(z, -np.ones_like(z))
    ref = profile_reference(1.0, 1.0, 11.0, 0.5, 0.1)
    assert ref.max() == 11.0 and ref[-1] == 1.0


def test_replay_errors():
    with pytest.raises(ValueError, match="mission must be one of"):
        replay("thesis-parabola", FAST, mission="dive")
    with pytest.raises(ValueError, match="duration"):
        replay("thesis-parabola", FAST, duration=0)
    with pytest.raises(TypeError, match="source must be"):
        replay(42, FAST)
    with pytest.raises(ValueError, match="unknown built-in profile"):
        replay("nope", FAST)
    with pytest.raises(ValueError, match="unknown ESCConfig parameter"):
        batch_replay("thesis-parabola", {"gain": [1.0]}, FAST, progress=False)


def test_metrics_never_converged():
    t = np.arange(10.0)
    m = compute_metrics(
        t, t, t, t, 0 * t, 0 * t, t >= 0, period=3, crossings=0, energy=0.0, duration=10.0
    )
    assert m.t_converge_s is None


def test_batch_replay_grid():
    ds = batch_replay(
        "tanh",
        {"a1": [0.5, 1.0], "k_zeta": [5.0, 10.0]},
        FAST,
        duration=200,
        start_depth=13.0,
        progress=False,
    )
    assert ds.sizes["run"] == 4
    np.testing.assert_array_equal(ds["a1"].values, [0.5, 0.5, 1.0, 1.0])
    assert np.all(np.abs(ds["z_hat_maf_final"].values - 15.0) < 1.0)


# ---------------------------------------------------------------- real casts (§7.3)
def _binned_max(ds, leg):
    from ctdkit.profile import bin_average, select_leg

    b = bin_average(select_leg(ds, leg), 1.0)
    z, t = b["depth"].values, b["temperature"].values
    ok = np.isfinite(t)
    z, t = z[ok], t[ok]
    g = -np.diff(t) / np.diff(z)
    return float((0.5 * (z[1:] + z[:-1]))[np.argmax(g)])


@pytest.mark.parametrize(
    ("name", "leg"),
    [
        ("ctd/CTD_with_sigma_e00.cnv", "down"),
        ("glider/p5420304.nc", "down"),
        ("glider/p5420304.nc", "up"),
    ],
)
def test_real_casts_track_binned_maximum(shared_data, name, leg):
    from ctdkit.io import read

    ds = read(shared_data / name)
    z_max = _binned_max(ds, leg)
    cfg = FAST.replace(**REAL, z_bottom=100.0)  # deep casts: a sensible mission limit
    m = replay(ds, cfg, leg=leg, start_depth=z_max + 1.0, record_dt=1.0).metrics
    assert abs(m.z_hat_maf_final - z_max) < 1.0


def test_glider_yoyo_time_varying(shared_data):
    from ctdkit.io import read

    f = field_from_dataset(read(shared_data / "glider/p5420304.nc"), time_varying=True)
    # down and up legs, hours apart (8 rows per interval: the blend's truth)
    assert f.times.size == 9 and f.times[-1] > 3600
    # thermistor chain (cast, depth) on irregular levels: regridded, one profile per day
    lake = field_from_dataset(read(shared_data / "lake/Sparkling.daily.wtr"), time_varying=True)
    assert lake.times.size == 199 * 8 + 1 and lake.times[8] == 86400.0
    assert np.allclose(np.diff(lake.depth), lake.dz)


# ---------------------------------------------------------------- CLI
JSON_KEYS = [
    "z_hat_final",
    "z_hat_maf_final",
    "gradient_final",
    "z_true",
    "max_gradient_true",
    "t_converge_s",
    "steady_state_error_m",
    "rms_error_m",
    "crossings",
    "energy_J",
    "duration_s",
    "t_first_lock_s",
    "fraction_within_1m",
    "converged",
    "z_true_global",
    "z_true_local",
    "maximum_held",
    "z_true_second",
    "second_fraction",
    "z_true_flat",
    "note",
    "mission",
    "config",
]


def test_cli_mission_choices_match_api():
    from ctdkit.cli import replay as cli_replay
    from ctdkit.esc import MISSIONS

    assert cli_replay.MISSIONS == MISSIONS


def test_cli_replay_profile(run_cli, tmp_path):
    png, nc = tmp_path / "r.png", tmp_path / "r.nc"
    p = run_cli(
        "replay",
        "--profile",
        "thesis-parabola",
        "--dt",
        "0.01",
        "--json",
        "--plot",
        png,
        "--out",
        nc,
    )
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    assert list(out) == JSON_KEYS
    assert out["z_hat_maf_final"] == pytest.approx(15.0, abs=0.1)
    assert png.stat().st_size > 10_000 and nc.is_file()
    # built-ins keep table 6.3 and the plain ESC mission; every default is in "config"
    assert out["converged"] is True and out["note"] is None and out["mission"] == "esc"
    assert (out["config"]["a1"], out["config"]["k_zeta"], out["config"]["z_bottom"]) == (
        0.5,
        10.0,
        30.0,
    )
    assert out["z_true_global"] == out["z_true_local"] == pytest.approx(15.0, abs=0.01)


@pytest.fixture
def cli(capsys):
    """Run ``ctdkit ARGS`` in-process (faster than a subprocess); return (status, out, err)."""
    from ctdkit.cli import main

    def _run(*args):
        status = main([str(a) for a in args])
        captured = capsys.readouterr()
        return status, captured.out, captured.err

    return _run


def test_cli_replay_file(cli, shared_data):
    status, out_text, err = cli(
        "replay",
        shared_data / "glider/p5420304.nc",
        "--leg",
        "up",
        "--A1",
        "0.1",
        "--A2",
        "1.25",
        "--K-zeta",
        "3",
        "--start-depth",
        "37",
        "--dt",
        "0.01",
        "--duration",
        "500",
        "--json",
    )
    assert status == 0, err
    out = json.loads(out_text)
    assert abs(out["z_hat_maf_final"] - 36.0) < 1.0
    status, text, _ = cli(
        "replay",
        shared_data / "glider/p5420304.nc",
        "--dt",
        "0.01",
        "--duration",
        "50",
        "--time-varying",
    )
    assert status == 0 and "2 legs" in text


def test_cli_replay_mission_noise_default_bottom(cli, shared_data, tmp_path):
    import xarray as xr

    from ctdkit.io import read

    nc = tmp_path / "m.nc"
    args = ["replay", shared_data / "ctd/CTD_with_sigma_e00.cnv", "--dt", "0.01"]
    args += ["--duration", "300", "--noise", "0.005", "--seed", "2", "--out", nc]
    status, _, err = cli(*args, "--mission", "profiles-then-esc")
    assert status == 0, err
    with xr.open_dataset(nc) as ds:
        # --z-bottom defaults to the data's useful range (10 m below the deepest gradient of
        # 20 % of the maximum: 140.25 m on this 200 m cast), not the deepest bin (198.25 m)
        field = field_from_dataset(read(shared_data / "ctd/CTD_with_sigma_e00.cnv"))
        assert ds.attrs["config_z_bottom"] == pytest.approx(140.25)
        assert field.depth[-1] == pytest.approx(198.25)
        assert ds.attrs["config_a1"] == 0.1 and ds.attrs["config_k_zeta"] == 3.0  # §7.3
        assert ds.attrs["config_noise"] == 0.005
        assert (ds["state"].values == STATE_CODES["profiling"]).any()


def test_cli_replay_of_a_file_of_several_casts_says_which_cast(cli, shared_data):
    # a 200-day chain replayed its first day (no thermocline: 0.31 °C) without a word
    chain = shared_data / "lake/Sparkling.daily.wtr"
    status, _, err = cli("compare", chain, "--duration", "20", "--dt", "0.01", "--trackers", "esc")
    assert status == 0 and "200 casts in Sparkling.daily.wtr: cast 0 replayed" in err, err
    status, _, err = cli("replay", chain, "--cast", "120", "--duration", "20", "--dt", "0.01")
    assert status == 0 and "casts in" not in err, err


def test_compare_plot_names_the_field_and_its_replay_time(shared_data):
    # a 200-day chain replayed in a day (×199): the axis said "time [s]", untitled field
    import matplotlib.pyplot as plt

    from ctdkit.io import read
    from ctdkit.plot import plot_tracks
    from ctdkit.trackers import compare

    field = field_from_dataset(read(shared_data / "lake/Sparkling.daily.wtr"), time_varying=True)
    c = compare(field, ["esc"], ESCConfig(dt=0.05), duration=30.0)
    ax = plot_tracks(c)
    assert ax.get_xlabel() == "replay time [s]"
    assert ax.get_title() == "vehicle depth: Sparkling.daily.wtr (×199 faster)"
    plt.close("all")


def test_cli_replay_prints_the_default_start_depth(cli):
    # the text said "start default": the depth where the ESC began is printed instead
    status, out, err = cli("replay", "--profile", "gaussian", "--duration", "50", "--dt", "0.01")
    assert status == 0, err
    assert "start 0.68 m (default)," in out  # the esc mission starts at z_top (0.675 m)
    args = ("--mission", "profiles-surface-esc", "--duration", "1500", "--dt", "0.01")
    status, out, err = cli("replay", "--profile", "gaussian", *args)
    start = re.search(r"start ([0-9.]+) m \(default\)", out)
    assert status == 0 and start, out
    assert 5.0 < float(start.group(1)) < 25.0  # after the profile, nearer the 15 m peak


@pytest.mark.parametrize(
    ("args", "match"),
    [
        ((), "no input"),
        (("x.cnv", "--profile", "gaussian"), "not both"),
        # (--omega 0 is a usage error, exit 2, since #19: tests/test_safety.py)
        (("--profile", "gaussian", "--z-top", "20", "--z-bottom", "10"), "deeper than z_top"),
    ],
)
def test_cli_replay_errors(cli, args, match):
    status, _, err = cli("replay", *args)
    assert status == 1 and match in err


def test_field_lookup_of_a_mesh_equals_point_lookups():
    # a (depth, time) mesh is looked up from the two stored profiles around each time
    # (the lookup once interpolated every stored time for every point: gigabytes for
    # a long record, which killed the docs build on fig. 7.9)
    from ctdkit.esc.environment import field_from_profiles

    rng = np.random.default_rng(3)
    times = np.sort(rng.uniform(0, 1000, 40))
    z = np.linspace(0, 30, 31)
    temp = 20 - np.cumsum(rng.uniform(0, 0.5, (40, 31)), axis=1)
    f = field_from_profiles(times, z, temp)
    zz, tt = np.meshgrid(rng.uniform(-2, 32, 17), rng.uniform(-50, 1050, 13))
    mesh = f(zz, tt)
    points = np.vectorize(lambda a, b: float(f(a, b)))(zz, tt)
    assert mesh.shape == zz.shape
    np.testing.assert_array_equal(mesh, points)
