"""Tests of ctdkit.trackers: the yo-yo trackers, the improved ESCs and the comparison.

Unit tests feed each tracker a synthetic sensor stream from a vehicle that
follows the reference exactly (``follow``); closed-loop tests use
``ctdkit.trackers.track`` with the ESC replay's vehicle at Δt = 10 ms.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ctdkit.analytic import GaussianProfile, ParabolaProfile
from ctdkit.esc import ESCConfig, replay
from ctdkit.trackers import (
    ROW_KEYS,
    TRACKERS,
    AverageGradientBandTracker,
    BinnedLeg,
    GradientThresholdTracker,
    LegBins,
    NewtonESC,
    PeakGradientTracker,
    ProfiledNewtonESC,
    Ramp,
    RescanESC,
    ThesisESC,
    compare,
    compare_suite,
    make_tracker,
    suite_table,
    to_markdown,
    track,
)
from ctdkit.trackers.base import check_limits

CFG = ESCConfig(dt=0.01)


def follow(trk, gradient, duration, *, z0, dt=0.1):
    """Drive ``trk`` with a vehicle that is always at the last reference; return (t, z, modes)."""
    trk.reset(0.0, z0)
    z, ts, zs, modes = z0, [], [], []
    for k in range(1, int(round(duration / dt)) + 1):
        t = k * dt
        z = trk.step(t, z, float(gradient(z, t)))
        ts.append(t)
        zs.append(z)
        modes.append(trk.mode)
    return np.array(ts), np.array(zs), modes


def static(profile):
    return lambda z, t: profile.gradient(z)


def after_profile(ts, zs, modes):
    i = modes.index("track")
    return ts[i:], zs[i:]


# --- shared parts -----------------------------------------------------------------------------


def test_leg_bins_emit_bin_mean_when_leaving():
    bins = LegBins(0.5)
    assert bins.add(0.1, 1.0) is None
    assert bins.add(0.4, 3.0) is None
    assert bins.add(0.6, 10.0) == (0.25, 2.0)
    leg = bins.leg()
    np.testing.assert_allclose(leg.depth, [0.25, 0.75])
    np.testing.assert_allclose(leg.gradient, [2.0, 10.0])
    bins.clear()
    assert bins.leg().size == 0


def test_binned_leg_peak_and_layer():
    leg = BinnedLeg(np.arange(1.0, 8.0), np.array([0.0, 0.1, 0.3, 0.5, 0.3, 0.1, 0.4]))
    assert leg.peak() == (4.0, 0.5)
    # contiguous run around the peak only: the 0.4 bin at 7 m is not part of the layer
    assert leg.layer(0.2, 0.5) == (2.5, 5.5)
    empty = BinnedLeg(np.zeros(0), np.zeros(0))
    assert all(math.isnan(v) for v in empty.peak() + empty.layer(0.1, 0.5))


def test_ramp_moves_at_speed_and_stops_at_target():
    r = Ramp(0.25, 0.0, 30.0)
    r.reset(0.0, 10.0)
    r.go(11.0)
    assert r.advance(2.0) == pytest.approx(10.5)
    assert r.advance(10.0) == 11.0
    assert r.arrived(11.05, 0.1) and not r.arrived(11.5, 0.1)
    r.go(-5.0)  # clipped to the limit
    assert r.target == 0.0 and r.direction == -1


def test_check_limits_errors():
    with pytest.raises(ValueError, match="z_top must be shallower than z_bottom"):
        check_limits(10.0, 5.0)
    with pytest.raises(ValueError, match="z_bottom must be finite and > 0"):
        check_limits(0.0, 0.0)


# --- gradient-threshold yo-yo (Cruz & Matos) -------------------------------------------------


def test_threshold_turns_past_the_thresholds_plus_span():
    prof = GaussianProfile(g=0.5, sigma=2.0)
    trk = GradientThresholdTracker(g_ref=0.5, thr_tc=0.5, thr_bot=0.25, thr_top=0.25, z_span=1.0)
    ts, zs, _ = follow(trk, static(prof), 400.0, z0=15.0)
    # the gradient falls below 0.25·peak at 15 ± 2σ√(ln 4)·... = 15 ± 3.33 m; then z_span = 1 m
    # more, detected when the 0.5 m bin is left (up to one bin late)
    x = 2.0 * math.sqrt(2 * math.log(4.0))
    late = zs[ts > 100]
    assert 15 + x + 1.0 - 0.1 <= late.max() <= 15 + x + 1.0 + 0.6
    assert 15 - x - 1.0 - 0.6 <= late.min() <= 15 - x - 1.0 + 0.1
    assert trk.estimate == pytest.approx(15.0, abs=0.1)


def test_threshold_span_widens_the_yoyo():
    prof = GaussianProfile(g=0.5, sigma=2.0)
    spans = []
    for z_span in (0.5, 2.0):
        trk = GradientThresholdTracker(g_ref=0.5, z_span=z_span)
        ts, zs, _ = follow(trk, static(prof), 400.0, z0=15.0)
        spans.append(np.ptp(zs[ts > 100]))
    assert spans[1] - spans[0] == pytest.approx(3.0, abs=0.6)


def test_threshold_falls_back_to_full_depth_when_lost():
    flat = ParabolaProfile(a=0.0, b=0.0, c=-10.0)  # constant 0.01 °C/m: never above thr_tc
    trk = GradientThresholdTracker(g_ref=1.0, thr_tc=0.5, z_top=1.0, z_bottom=20.0)
    ts, zs, _ = follow(trk, static(flat), 400.0, z0=10.0)
    assert zs.min() == pytest.approx(1.0, abs=0.01) and zs.max() == pytest.approx(20.0, abs=0.01)
    assert math.isnan(trk.estimate)


def test_threshold_learns_g_ref_from_first_profile():
    prof = GaussianProfile(g=2.0, sigma=2.0)
    trk = GradientThresholdTracker()
    ts, zs, modes = follow(trk, static(prof), 400.0, z0=10.0)
    assert modes[0] == "profile" and "track" in modes
    assert trk._g == pytest.approx(2.0, rel=0.02)  # peak bin (a 0.5 m mean) of the first profile
    # first profile: up to z_top, then down to z_bottom
    i = modes.index("track")
    assert zs[:i].min() == pytest.approx(0.675, abs=0.11)
    assert zs[:i].max() == pytest.approx(30.0, abs=0.11)


# --- peak-gradient yo-yo (Zhang et al.) -------------------------------------------------------


def test_peak_turns_at_half_maximum_bounds_plus_extension():
    prof = GaussianProfile(g=0.5, sigma=2.0)
    trk = PeakGradientTracker(g_ref=0.5, fraction=0.5, extension=1.0)
    ts, zs, _ = follow(trk, static(prof), 600.0, z0=15.0)
    half = 2.0 * math.sqrt(2 * math.log(2.0))  # half width at half maximum
    late = zs[ts > 300]
    # bounds are outer bin edges (≤ half a bin beyond the half-maximum depth)
    assert 15 + half + 1.0 <= late.max() <= 15 + half + 1.0 + 0.55
    assert 15 - half - 1.0 - 0.55 <= late.min() <= 15 - half - 1.0
    assert trk.estimate == pytest.approx(15.0, abs=0.1)


def test_peak_full_depth_without_a_peak():
    flat = ParabolaProfile(a=0.0, b=0.0, c=-10.0)
    trk = PeakGradientTracker(g_ref=1.0, g_min=0.5, z_top=1.0, z_bottom=20.0)
    _, zs, _ = follow(trk, static(flat), 300.0, z0=10.0)
    assert zs.min() == pytest.approx(1.0, abs=0.01) and zs.max() == pytest.approx(20.0, abs=0.01)


def test_peak_follows_a_moving_thermocline():
    def moving(z, t):  # peak moves from 12 m to 18 m over 1500 s
        return GaussianProfile(g=0.5, sigma=2.0, z0=12.0 + 6.0 * min(t, 1500.0) / 1500.0).gradient(
            z
        )

    trk = PeakGradientTracker()
    follow(trk, moving, 1700.0, z0=12.0)
    assert trk.estimate == pytest.approx(18.0, abs=0.5)


# --- average-gradient band (Petillo et al.) ---------------------------------------------------


def test_band_is_where_gradient_exceeds_the_profile_mean():
    prof = GaussianProfile(g=0.5, sigma=2.0)
    trk = AverageGradientBandTracker(z_top=1.0, z_bottom=29.0)
    ts, zs, modes = follow(trk, static(prof), 600.0, z0=1.0)
    mean = (prof.temperature(1.0) - prof.temperature(29.0)) / 28.0  # mean of −dT/dz
    half = 2.0 * math.sqrt(2 * math.log(0.5 / mean))
    t_track, late = after_profile(ts, zs, modes)
    late = late[t_track > t_track[0] + 100]  # after the transit from the end of the profile
    assert late.max() == pytest.approx(15 + half, abs=0.6)
    assert late.min() == pytest.approx(15 - half, abs=0.6)


def test_band_reprofiles_periodically_and_when_lost():
    prof = GaussianProfile(g=0.5, sigma=2.0)
    trk = AverageGradientBandTracker(reprofile_period=300.0)
    _, _, modes = follow(trk, static(prof), 800.0, z0=15.0)
    starts = [i for i in range(1, len(modes)) if modes[i] == "profile" != modes[i - 1]]
    assert len(starts) >= 1

    def jump(z, t):  # the thermocline jumps 10 m down after 400 s
        return GaussianProfile(g=0.5, sigma=1.0, z0=8.0 if t < 400 else 22.0).gradient(z)

    trk = AverageGradientBandTracker(reprofile_period=1e6, min_band=1.0)
    _, _, modes = follow(trk, jump, 900.0, z0=8.0)
    starts = [i for i in range(1, len(modes)) if modes[i] == "profile" != modes[i - 1]]
    assert starts and starts[0] * 0.1 > 400  # lost, so profiled again
    assert trk.estimate == pytest.approx(22.0, abs=0.3)


@pytest.mark.parametrize(
    ("cls", "kwargs", "match"),
    [
        (GradientThresholdTracker, {"thr_tc": 0}, "thr_tc must be finite and > 0"),
        (GradientThresholdTracker, {"z_span": -1}, "z_span must be finite and >= 0"),
        (GradientThresholdTracker, {"speed": 0}, "speed must be finite and > 0"),
        (PeakGradientTracker, {"fraction": 1.5}, "fraction must be in"),
        (PeakGradientTracker, {"g_ref": -1}, "g_ref must be finite and > 0"),
        (AverageGradientBandTracker, {"reprofile_period": 0}, "reprofile_period must be"),
        (AverageGradientBandTracker, {"bin_size": "a"}, "bin_size must be a number"),
        (RescanESC, {"backoff": "2"}, "backoff must be a number"),
        (RescanESC, {"backoff": 2.0}, "backoff=2.0 needs a timer to back off: give every"),
        (NewtonESC, {"a2": 20.0}, "a2 must be less than half the depth range"),
        (NewtonESC, {"k_newton": 0}, "k_newton must be finite and > 0"),
        (ProfiledNewtonESC, {"tolerance": 0}, "tolerance must be finite and > 0"),
    ],
)
def test_parameter_errors(cls, kwargs, match):
    with pytest.raises((ValueError, TypeError), match=match):
        cls(**kwargs)


@settings(max_examples=25, deadline=None)
@given(
    name=st.sampled_from(["threshold", "peak", "band", "esc-newton", "esc-scan", "esc-profile"]),
    z0=st.floats(0.0, 40.0),
    zc=st.floats(-5.0, 35.0),
    sigma=st.floats(0.3, 8.0),
    g=st.floats(1e-3, 3.0),
)
def test_reference_never_leaves_the_limits(name, z0, zc, sigma, g):
    cfg = ESCConfig(z_top=2.0, z_bottom=25.0)
    trk = make_tracker(name, cfg)
    prof = GaussianProfile(g=g, sigma=sigma, z0=zc)
    _, zs, _ = follow(trk, static(prof), 300.0, z0=z0, dt=0.5)
    assert zs.min() >= 2.0 and zs.max() <= 25.0


# --- Newton ESC (perfect-follow stream) -------------------------------------------------------


def _t_converge(ts, est, z_true, tol=0.5):
    bad = np.flatnonzero(~(np.abs(est - z_true) <= tol))
    return ts[bad[-1] + 1] if bad.size else ts[0]


def run_newton(prof, z0, duration=200.0, dt=0.02, **kw):
    trk = NewtonESC(**kw)
    trk.reset(0.0, z0)
    z, ts, est = z0, [], []
    for k in range(1, int(duration / dt) + 1):
        z = trk.step(k * dt, z, float(prof.temperature(z - 0.5) - prof.temperature(z + 0.5)))
        ts.append(k * dt)
        est.append(trk.estimate)
    return np.array(ts), np.array(est), trk


@pytest.mark.parametrize("sigma", [1.0, 5.0])
def test_newton_speed_does_not_depend_on_peak_height(sigma):
    # the fixed-gain thesis ESC speeds up 20× from 0.1 to 2 °C/m; the Newton step does not
    times = []
    for g in (0.1, 2.0):
        ts, est, _ = run_newton(GaussianProfile(g=g, sigma=sigma), 20.0)
        times.append(_t_converge(ts, est, 15.0))
    assert times[0] <= 90 and times[1] <= 90
    assert times[0] == pytest.approx(times[1], abs=2.0)


def test_newton_sweeps_a_flat_mixed_layer():
    flat = ParabolaProfile(a=0.0, b=0.0, c=0.0)  # isothermal: no gradient at all
    ts, est, trk = run_newton(flat, 10.0, duration=60.0)
    assert trk.mode == "sweep" and est[-1] > est[0] + 3.0


def test_newton_climbs_in_the_right_direction_far_from_a_sharp_peak():
    # 5 m above a σ = 1 m peak the gradient is convex and tiny: the straight-line slope decides
    ts, est, _ = run_newton(GaussianProfile(g=2.0, sigma=1.0), 10.0, duration=120.0)
    assert _t_converge(ts, est, 15.0) <= 90 and abs(est[-1] - 15.0) < 0.2


# --- closed loop --------------------------------------------------------------------------


def test_thesis_esc_tracker_reproduces_esc_replay():
    r = track("thesis-parabola", ThesisESC(CFG), CFG, duration=300.0, start_depth=8.0)
    e = replay("thesis-parabola", CFG, duration=300.0, start_depth=8.0)
    n = r.series.sizes["time"]
    np.testing.assert_allclose(r.series["z"].values, e.series["z"].values[:n], atol=1e-9)
    assert r.metrics.crossings == e.metrics.crossings
    assert r.metrics.energy_J == pytest.approx(e.metrics.energy_J, rel=1e-9)


def test_track_series_and_row_keys():
    r = track("gaussian", NewtonESC(), CFG, duration=60.0, start_depth=12.0, record_dt=0.5)
    assert r.series.sizes["time"] == 120
    assert set(r.series.data_vars) >= {"z", "zref", "estimate", "y", "F", "P", "z_true"}
    assert tuple(r.metrics.row()) == ROW_KEYS
    with pytest.raises(ValueError, match="duration must be > 0"):
        track("gaussian", NewtonESC(), CFG, duration=0)


@pytest.fixture(scope="module")
def gaussian_below():
    """All trackers on the Gaussian profile (thesis §7.1.2), from 5 m below its peak."""
    names = [n for n in TRACKERS if n != "esc-profile"]
    return compare("gaussian", names, CFG, duration=400.0, start_depth=20.0)


def test_compare_rows(gaussian_below):
    rows = gaussian_below.rows()
    assert [r["tracker"] for r in rows] == [n for n in TRACKERS if n != "esc-profile"]
    assert all(tuple(r) == ROW_KEYS for r in rows)


def test_newton_beats_thesis_esc_on_the_gaussian(gaussian_below):
    m = {k: v.metrics for k, v in gaussian_below.results.items()}
    # measured: thesis ESC 171 s, Newton ESC 43 s (T = 25 s: < 2 periods)
    assert m["esc-newton"].t_converge_s <= 90
    assert m["esc-newton"].t_converge_s < 0.5 * m["esc"].t_converge_s
    assert m["esc-newton"].steady_state_error_m <= 0.2
    # more crossings for less energy (measured over 400 s: 29 vs 20 crossings, 554 vs 767 J)
    assert m["esc-newton"].crossings >= m["esc"].crossings
    assert m["esc-newton"].energy_J <= m["esc"].energy_J


def test_yoyo_trackers_cost_more_per_crossing(gaussian_below):
    m = {k: v.metrics for k, v in gaussian_below.results.items()}
    for name in ("threshold", "peak", "band"):
        # the yo-yos estimate the depth well from their profile ...
        assert m[name].steady_state_error_m < 0.1
        # ... but spend far more energy per crossing and far less time near the peak
        assert m[name].energy_per_crossing_J > 3 * m["esc-newton"].energy_per_crossing_J
        assert m[name].fraction_within_1m < 0.5 < m["esc-newton"].fraction_within_1m


def test_thesis_esc_fails_where_newton_converges():
    # broad parabola (eq. 6.2) from below: the fixed gain needs > 600 s; sharp tanh (3.5 m
    # span, ≈2.1 °C/m): the thesis ESC's steps are violent and cost several times the energy
    c = compare("thesis-parabola", ["esc", "esc-newton"], CFG, duration=600.0, start_depth=20.0)
    m = {k: v.metrics for k, v in c.results.items()}
    assert m["esc"].t_converge_s is None and m["esc-newton"].t_converge_s <= 90
    c = compare("tanh", ["esc", "esc-newton"], CFG, duration=300.0, start_depth=10.0)
    m = {k: v.metrics for k, v in c.results.items()}
    assert m["esc"].energy_J > 5 * m["esc-newton"].energy_J


def test_hand_over_to_newton_keeps_the_reference_continuous():
    # the perturbation's phase starts at the hand-over, so the PD controller sees no step
    # (a 0.6 m jump would cost a 1500 N force spike at Δt = 10 ms)
    r = track("gaussian", make_tracker("esc-scan", CFG), CFG, duration=80.0, start_depth=20.0,
              record_dt=0.01)  # fmt: skip
    assert float(np.abs(np.diff(r.series["zref"].values)).max()) < 0.01
    assert float(np.abs(r.series["F"]).max()) < 30.0


def test_newton_with_sensor_noise():
    # σ = 0.001 °C per sensor and sample: still converges in ≤ 90 s, steady state ≤ 0.2 m
    cfg = CFG.replace(noise=0.001)
    m = track("gaussian", NewtonESC(), cfg, duration=300.0, start_depth=20.0, rng=1).metrics
    assert m.t_converge_s <= 90 and m.steady_state_error_m <= 0.2


def test_newton_follows_the_time_varying_field():
    r = track("time-varying", NewtonESC(), CFG, duration=800.0, start_depth=7.0)
    s = r.series.sel(time=slice(100, None))
    assert float(np.abs(s["estimate"] - s["z_true"]).max()) < 0.5


def test_profile_first_trackers_find_the_global_peak_of_a_real_cast(shared_data):
    # SBE19plus: two gradient peaks (0.77 °C/m at 6 m, 0.91 °C/m at 9 m, 0.5 m bins); a local
    # seeker started above climbs the upper one; the profile-first trackers find the deeper one
    from ctdkit.esc import field_from_dataset
    from ctdkit.io import read

    with pytest.warns(Warning):
        ds = read(shared_data / "ctd" / "SBE19plus.cnv")
    field = field_from_dataset(ds)
    cfg = CFG.replace(z_bottom=float(field.depth[-1]))
    c = compare(field, ["esc-newton", "esc-scan", "esc-profile"], cfg, duration=300.0)
    m = {k: v.metrics for k, v in c.results.items()}
    assert c.start_depth == pytest.approx(float(field.z_true[0]) - 5.0)
    assert m["esc-newton"].t_converge_s is None
    # measured: scan 27 s (a ±6 m traverse at 0.5 m/s), full profile 126 s
    assert m["esc-scan"].t_converge_s <= 90
    assert m["esc-profile"].t_converge_s is not None
    for name in ("esc-scan", "esc-profile"):
        assert abs(m[name].estimate_final - float(field.z_true[0])) < 0.5


def test_scan_is_local_and_profile_is_full():
    prof = GaussianProfile(g=0.5, sigma=2.0)
    _, zs, modes = follow(make_tracker("esc-scan"), static(prof), 60.0, z0=20.0)
    scan = zs[np.array(modes) == "profile"]
    assert scan.min() == pytest.approx(14.0, abs=0.3) and scan.max() == pytest.approx(26.0, abs=0.3)
    _, zs, modes = follow(make_tracker("esc-profile"), static(prof), 300.0, z0=20.0)
    full = zs[np.array(modes) == "profile"]
    assert full.min() == pytest.approx(0.675, abs=0.3) and full.max() == pytest.approx(
        30.0, abs=0.3
    )
    assert make_tracker("esc-scan").name == "esc-scan"


def test_make_tracker_and_compare_errors():
    with pytest.raises(ValueError, match="tracker must be one of"):
        make_tracker("pid")
    with pytest.raises(ValueError, match="tracker must be one of"):
        compare("gaussian", ["esc", "nope"], CFG, duration=10)
    with pytest.raises(ValueError, match="at least one tracker"):
        compare("gaussian", [], CFG, duration=10)


def test_suite_table_and_markdown():
    df = compare_suite(
        builtins=["gaussian", "time-varying"], trackers=["esc-newton"], config=CFG, duration=30
    )
    assert df["profile"].tolist() == ["gaussian", "gaussian", "time-varying", "time-varying"]
    assert df["start_depth"].tolist() == [10.0, 20.0, 7.0, 17.0]
    md = to_markdown(df)
    assert md.splitlines()[0].startswith("| profile | start_depth | tracker | t_converge_s")
    assert "—" in md  # not converged in 30 s: null shown as a dash
    assert list(suite_table([{"tracker": "x"}]).columns) == list(ROW_KEYS)


# --- CLI ---------------------------------------------------------------------------------------


def test_cli_compare_json(run_cli, tmp_path):
    png = tmp_path / "tracks.png"
    res = run_cli(
        "compare", "--profile", "gaussian", "--duration", "20", "--trackers", "esc",
        "esc-newton", "--json", "--plot", png,
    )  # fmt: skip
    assert res.returncode == 0, res.stderr
    rows = json.loads(res.stdout)
    assert [r["tracker"] for r in rows] == ["esc", "esc-newton"]
    assert all(tuple(r) == ROW_KEYS for r in rows)
    assert png.stat().st_size > 10_000


def test_cli_compare_table_and_suite(capsys, tmp_path):
    from ctdkit.cli import main

    assert main(["compare", "--profile", "tanh", "--duration", "20", "--trackers", "band"]) == 0
    assert "| band |" in capsys.readouterr().out
    out = tmp_path / "suite.csv"
    argv = ["compare", "--suite", "--duration", "10", "--trackers", "esc-newton", "--out", out]
    assert main([str(a) for a in argv]) == 0
    lines = out.read_text().splitlines()
    assert lines[0] == "profile,start_depth," + ",".join(ROW_KEYS)
    assert len(lines) == 1 + 2 * 6  # six built-in fields, two starts each


def test_cli_compare_errors(capsys, tmp_path):
    from ctdkit.cli import main

    with pytest.raises(SystemExit) as exc:
        main(["compare", "--profile", "gaussian", "--trackers", "nope"])
    assert exc.value.code == 2
    assert main(["compare", "--suite", "--profile", "gaussian", "--duration", "1"]) == 1
    assert "--suite takes its files" in capsys.readouterr().err
    argv = ["compare", "--profile", "gaussian", "--duration", "1", "--trackers", "esc"]
    assert main([*argv, "--out", str(tmp_path / "t.txt")]) == 1
    assert "--out must end in .csv or .md" in capsys.readouterr().err
