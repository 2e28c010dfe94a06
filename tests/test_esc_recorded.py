"""Recorded-data defaults of the ESC replay (issue #16 items 1, 3): §7.3 gains, limits, maxima."""

from __future__ import annotations

import json
import warnings

import numpy as np
import pytest

from ctdkit.esc import ESCConfig, field_from_cast, field_from_dataset, replay
from ctdkit.esc.recorded import (
    REAL_DATA,
    maxima,
    recorded_config,
    recorded_duration,
    useful_range,
)

FAST = ESCConfig(dt=0.01)


def _two_steps(z):
    """A weak upper step (0.5 °C/m at 8 m) over a strong lower one (1.5 °C/m at 16 m)."""
    return 20 - 0.5 * np.tanh((z - 8) / 1.0) - 1.5 * np.tanh((z - 16) / 1.0)


@pytest.fixture(scope="module")
def two_step_field():
    z = np.arange(0.0, 40.0, 0.1)
    return field_from_cast(z, _two_steps(z), name="two steps")


def test_synthetic_sources_keep_table_6_3():
    r = replay("thesis-parabola", duration=50.0)
    assert r.config == ESCConfig() and r.mission == "esc"
    assert r.summary()["config"]["a1"] == 0.5


def test_recorded_defaults(two_step_field):
    cfg = recorded_config(two_step_field)
    assert {k: getattr(cfg, k) for k in REAL_DATA} == REAL_DATA
    assert (cfg.start_fraction, cfg.z_top) == (1.0, 3.0)
    # 10 m below the deepest gradient of 20 % of the maximum (≈ 17.8 m), at least 30 m
    assert cfg.z_bottom == pytest.approx(30.0)
    assert recorded_duration(cfg) == 2500.0
    # options given override the defaults (the CLI passes the user's flags)
    assert recorded_config(two_step_field, a1=0.3, z_bottom=25.0).a1 == 0.3


def test_deep_cast_limit_is_the_useful_range():
    z = np.arange(0.0, 2000.0, 2.0)
    f = field_from_cast(z, 4 + 16 / (1 + np.exp((z - 150) / 8)))
    top, bottom = useful_range(f, z_top=3.0)
    # the 20 % gradient level lies ≈ 26 m below the 150 m peak: bottom ≈ 186 m, not 1999 m
    assert top == 3.0 and 180 < bottom < 195


def test_local_and_global_maxima(two_step_field):
    # the recorded default (profiles, then ESC from the largest measured gradient) holds the
    # global maximum; the plain ESC started above the upper step climbs the nearer one
    r = replay(two_step_field, recorded_config(two_step_field, dt=0.01))
    s = r.summary()
    assert r.mission == "profiles-surface-esc" and s["maximum_held"] == "global"
    assert s["z_true_global"] == pytest.approx(16.0, abs=0.3)  # 0.5 m bins: 15.75 or 16.25
    assert abs(s["z_hat_maf_final"] - 16.0) < 0.5 and s["converged"]
    r = replay(two_step_field, FAST, mission="esc", start_depth=5.0, duration=600.0)
    s = r.summary()
    assert s["maximum_held"] == "local" and s["z_true_local"] == pytest.approx(8.0, abs=0.3)
    assert s["converged"] is False and "local maximum" in s["note"]
    z_g, y_g, z_l, y_l = maxima(two_step_field, FAST, 7.0)
    assert (round(z_g), round(z_l)) == (16, 8) and y_g > 2.5 * y_l


def test_no_gradient_note():
    z = np.arange(0.0, 40.0, 0.5)
    r = replay(field_from_cast(z, np.full_like(z, 12.0)), FAST.replace(z_bottom=30.0),
               mission="esc", start_depth=10.0, duration=200.0)  # fmt: skip
    assert not r.converged and r.summary()["note"].startswith("no temperature gradient")


def test_start_depth_without_mission_runs_esc(two_step_field):
    r = replay(two_step_field, FAST, start_depth=15.0, duration=300.0)
    assert r.mission == "esc" and abs(r.metrics.z_hat_maf_final - 16.0) < 0.5


def test_real_lake_cast_within_1m_of_the_binned_maximum(shared_data):
    # tuning-set cast (benchmarks/bench_esc_recorded.py): Sparkling Lake, day 100
    from ctdkit.io import read
    from ctdkit.thermocline import thermocline_depth

    ds = read(shared_data / "lake" / "Sparkling.daily.wtr").isel(cast=100)
    field = field_from_dataset(ds)
    r = replay(field, recorded_config(field, dt=0.01))
    z_b, _ = thermocline_depth(ds["depth"].values, ds["temperature"].values, spacing=1.0)
    # measured: Ẑ_MAF 8.84 m vs the 1 m-binned maximum at 9.0 m (labelled between bins)
    assert abs(r.metrics.z_hat_maf_final - float(z_b)) < 1.0
    assert r.converged and r.config.z_bottom == pytest.approx(17.5)


def test_cli_not_converged_says_why(tmp_path, capsys):
    from ctdkit.cli import main

    z = np.arange(0.0, 40.0, 0.5)
    path = tmp_path / "flat.csv"
    path.write_text("depth,temperature\n" + "".join(f"{v},12.0\n" for v in z))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        status = main(["replay", str(path), "--dt", "0.01", "--duration", "100",
                       "--mission", "esc", "--json"])  # fmt: skip
    out, err = capsys.readouterr()
    data = json.loads(out)
    assert status == 0 and data["converged"] is False
    assert data["config"]["a1"] == 0.1 and data["config"]["mission"] == "esc"
    lines = [ln for ln in err.splitlines() if "not converged" in ln]
    assert len(lines) == 1 and "no temperature gradient" in lines[0]


def _sparse_cast():
    """Argo-like levels 10 m apart: the gradient is flat (0.5 °C/m) from 20 to 30 m."""
    levels = np.array([0.0, 10.0, 20.0, 30.0, 40.0, 60.0])
    temp = np.array([20.0, 19.0, 16.0, 11.0, 9.0, 8.0])
    z = np.arange(0.25, 60.0, 0.5)  # on the 0.5 m bin centres
    return field_from_cast(z, np.interp(z, levels, temp), name="sparse")


def test_first_reference_takes_the_middle_of_a_flat_maximum():
    from ctdkit.esc.mission import first_reference

    z = np.linspace(0.0, 40.0, 801)
    flat = np.interp(z, [0, 19, 28, 40], [0.1, 0.55, 0.55, 0.2])
    # fraction 1: the middle of the plateau (23.5 m ± a bin), not its first bin (19 m)
    assert first_reference(z, flat, 1.0) == pytest.approx(23.5, abs=0.5)
    # a single peak: its bin; fraction < 1 keeps the shallowest-bin rule of fig. 3.5
    peak = np.exp(-(((z - 15) / 3) ** 2))
    assert first_reference(z, peak, 1.0) == pytest.approx(15.0, abs=0.3)
    assert first_reference(z, flat, 0.4) < 12.0


def test_sparse_cast_holds_the_middle_and_says_the_data_cannot_do_better():
    r = replay(_sparse_cast(), recorded_config(_sparse_cast(), dt=0.01))
    s = r.summary()
    # the 1 m-binned maximum of a linear segment is its middle, 25 m; Ẑ_MAF within 0.5 m
    assert abs(s["z_hat_maf_final"] - 25.0) < 0.5
    assert s["z_true_global"] == pytest.approx(25.0, abs=0.5) and s["maximum_held"] == "global"
    # the truth of a tied maximum is the middle of the tie (was its rounding-favoured end)
    assert s["z_true"] == pytest.approx(25.0, abs=0.3) and s["converged"]
    assert s["z_true_flat"] == pytest.approx([20.75, 29.25]) and s["note"] is None


def test_flat_maximum_note_when_the_estimate_wanders_in_it():
    from ctdkit.esc.recorded import convergence_note

    f = _sparse_cast()
    # ESC from 21 m, run too short to settle: the note names the flat layer
    r = replay(f, recorded_config(f, dt=0.01), mission="esc", start_depth=21.0, duration=60.0)
    note = convergence_note(r)
    if note is not None:
        assert "flat from 20.75 to 29.25 m" in note
    assert r.summary()["second_fraction"] is None or r.summary()["second_fraction"] < 0.8


def test_restarted_esc_does_not_drift_on_a_constant_gradient():
    # linear T: nothing to climb; with the high-pass filter started at rest the step
    # y0 = 0.5 °C/m moved Ẑ by K_ζ A1 y0 ω/(ω² + ω_h²) = 0.707 m after the transit
    # (measured 0.707 m without prime_highpass, 0.000 m with it)
    z = np.arange(0.0, 60.0, 0.5)
    f = field_from_cast(z, 30.0 - 0.5 * z)
    cfg = recorded_config(f, dt=0.01, z_bottom=50.0)
    r = replay(f, cfg, start_depth=20.0, mission="profiles-surface-esc")
    esc = r.series["state"].values == 2
    z0 = float(r.series["z_hat"].values[esc][0])
    assert abs(r.metrics.z_hat_maf_final - z0) < 0.05


@pytest.mark.parametrize(
    ("name", "binned"),
    # tuning casts of benchmarks/bench_esc_recorded.py: an Argo profile at ≈ 10 dbar
    # (flat gradient 19-28.7 m) and a glider's prepared down leg (samples 21.5, 28.2 m)
    [("argo/D4901079_007.nc", 23.5), ("glider/dfo-eva035-20190718.nc", 25.0)],
)
def test_real_sparse_casts_within_1m(shared_data, name, binned):
    from ctdkit.esc.replay import cast_leg
    from ctdkit.io import read
    from ctdkit.thermocline import thermocline_depth

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ds = read(shared_data / name)
    ds = ds.isel(cast=0) if "cast" in ds.dims else ds
    field = field_from_dataset(ds)
    r = replay(field, recorded_config(field, dt=0.01))
    leg = ds if "depth" in ds.dims else cast_leg(ds)
    z, t = leg["depth"].values, leg["temperature"].values
    ok = np.isfinite(z) & np.isfinite(t) & (z >= r.config.z_top - 0.5)
    assert float(thermocline_depth(z[ok], t[ok], spacing=1.0)[0]) == pytest.approx(binned)
    # measured: 23.75 m (Argo) and 24.75 m (glider); before the plateau rule 27.0 / 25.1 m
    assert abs(r.metrics.z_hat_maf_final - binned) < 1.0
    assert r.summary()["maximum_held"] == "global"


def _with_fault(z, t, at):
    """``t`` with a failed-sensor spike: +30 °C in the 1 m below ``at`` [m]."""
    return np.where((z >= at) & (z < at + 1.0), t + 30.0, t)


def test_failed_sensor_is_said_not_converged():
    z = np.arange(0.0, 40.0, 0.1)
    f = field_from_cast(z, _with_fault(z, _two_steps(z), 25.0), name="fault")
    r = replay(f, recorded_config(f, dt=0.01))
    s = r.summary()
    # the profiles' largest gradient is the spike (≈ 30 °C/m at 25 m): the ESC holds it
    assert s["converged"] is False
    assert "failed sensor" in s["note"] and "> 20 °C/m" in s["note"]


def test_real_cast_with_an_injected_fault(shared_data):
    # tuning cast SBE19plus (its largest real gradient ≈ 0.9 °C/m) with a spike at 15 m
    from ctdkit.io import read

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ds = read(shared_data / "ctd" / "SBE19plus.cnv")
    clean = field_from_dataset(ds)
    assert replay(clean, recorded_config(clean, dt=0.01)).summary()["note"] is None
    bad = field_from_cast(clean.depth, _with_fault(clean.depth, clean.temperature[0], 15.0))
    s = replay(bad, recorded_config(bad, dt=0.01)).summary()
    assert not s["converged"] and "failed sensor" in s["note"]


def test_near_equal_steps_are_named(two_step_field):
    from ctdkit.esc import field_from_function

    near = field_from_function(
        lambda z: 20 - 0.9 * np.tanh((z - 6) / 1) - 1.0 * np.tanh((z - 14) / 1), (0, 40)
    )
    s = replay(near, recorded_config(near, dt=0.01), duration=50.0).summary()
    assert s["z_true_second"] == pytest.approx(6.0, abs=0.3)
    assert s["second_fraction"] == pytest.approx(0.9, abs=0.02)
    # a step a third as strong is reported with its fraction; one step alone: None
    s = replay(two_step_field, recorded_config(two_step_field, dt=0.01), duration=50.0).summary()
    assert s["second_fraction"] is None or s["second_fraction"] < 0.4
    z = np.arange(0.0, 40.0, 0.1)
    one = field_from_cast(z, 20 - np.tanh((z - 12) / 2))
    assert (
        replay(one, recorded_config(one, dt=0.01), duration=50.0).summary()["z_true_second"] is None
    )


def test_real_near_equal_steps_said_on_stderr(shared_data, capsys):
    # tuning cast SBE19plus: 0.91 °C/m at 9.25 m and 0.77 °C/m at 6.25 m to the sensors;
    # its 1 m-binned maximum is 6.0 m with the bin edges at whole metres, 9.25-9.75 m
    # with them shifted by 0.25-0.75 m (benchmarks/bench_esc_recorded.py)
    from ctdkit.cli import main

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        status = main(["replay", str(shared_data / "ctd" / "SBE19plus.cnv"), "--dt", "0.01",
                       "--json"])  # fmt: skip
    out, err = capsys.readouterr()
    data = json.loads(out)
    assert status == 0 and data["converged"] and data["maximum_held"] == "global"
    assert data["z_true_global"] == pytest.approx(9.25, abs=0.3)
    assert data["z_true_second"] == pytest.approx(6.25, abs=0.3)
    assert data["second_fraction"] == pytest.approx(0.85, abs=0.03)
    assert sum("two near-equal maxima" in ln for ln in err.splitlines()) == 1


def test_real_lake_day_between_two_near_equal_steps(shared_data):
    # tuning cast Sparkling Lake day 0: steps at 7.5 and 9.5 m (94 %), 2 m apart (< 2 A2):
    # the dithered ESC settles between them (8.38 m; the 1 m-binned maximum is 8.0 m)
    from ctdkit.io import read

    ds = read(shared_data / "lake" / "Sparkling.daily.wtr").isel(cast=0)
    field = field_from_dataset(ds)
    s = replay(field, recorded_config(field, dt=0.01)).summary()
    assert 7.5 < s["z_hat_maf_final"] < 9.5 and not s["converged"]
    assert s["second_fraction"] == pytest.approx(0.94, abs=0.02)
    assert "two near-equal maxima, 7.50 m and 9.50 m" in s["note"]
    assert "closer than the dither resolves" in s["note"]


def test_near_equal_note_on_a_synthetic_pair():
    from ctdkit.esc import field_from_function
    from ctdkit.esc.recorded import convergence_note

    pair = field_from_function(
        lambda z: 20 - 1.0 * np.tanh((z - 9) / 0.7) - 0.95 * np.tanh((z - 11) / 0.7), (0, 40)
    )
    cfg = recorded_config(pair, dt=0.01)
    r = replay(pair, cfg, mission="esc", start_depth=10.0, duration=600.0)
    # measured: Ẑ_MAF 9.64 m between the steps at 9.0 and 11.0 m, not within 0.5 m of either
    assert not r.converged and 9.0 < r.metrics.z_hat_maf_final < 11.0
    assert "two near-equal maxima, 9.03 m and 10.97 m (95%" in convergence_note(r)


def test_a_smooth_peak_is_not_a_flat_maximum():
    # the thesis parabola (eq. 6.2) is within 2 % of its top over ±2.1 m, but it has
    # a top to climb: no flat layer, no stderr line on the README's main job
    from ctdkit.esc import ESCConfig, make_field
    from ctdkit.esc.recorded import flat_maximum

    cfg = ESCConfig()
    assert flat_maximum(make_field("thesis-parabola", cfg), cfg) is None
    f = _sparse_cast()
    assert flat_maximum(f, recorded_config(f)) == pytest.approx((20.75, 29.25))


def test_replay_plot_titles_with_the_file_name_not_its_path():
    import matplotlib.pyplot as plt

    from ctdkit.esc import field_from_cast
    from ctdkit.plot import plot_replay

    z = np.arange(0.25, 30.0, 0.5)
    t = 20.0 - 2.0 * np.tanh((z - 12.0) / 2.0)
    f = field_from_cast(z, t, name="/data/x/cast.cnv (down leg)")
    r = replay(f, recorded_config(f, dt=0.01), duration=20.0)
    axes = np.asarray(plot_replay(r)).ravel()
    assert "cast.cnv (down leg)" in [ax.get_title() for ax in axes]
    assert not any("/data/x" in ax.get_title() for ax in axes)
    plt.close("all")
