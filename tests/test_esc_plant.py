"""The one closed loop (ctdkit.esc.Plant) shared by replay, batch_replay and the trackers."""

from __future__ import annotations

import numpy as np
import pytest

from ctdkit.esc import ESCConfig, Plant, make_field, replay, sensor_gradient
from ctdkit.esc.plant import P, measured_gradient, parameter_vector, sample_field
from ctdkit.slopes import slope_weights
from ctdkit.trackers import TRACKERS, NewtonESC, ThesisESC, make_tracker, track

CFG = ESCConfig(dt=0.01)


def test_named_slots_match_the_config():
    p = parameter_vector(CFG.replace(a1=0.1, a2=1.25, k_zeta=3.0))
    assert (p[P.A1], p[P.A2], p[P.KZETA], p[P.KP]) == (0.1, 1.25, 3.0, 25.0)
    assert p[P.DT] == 0.01 and p.size == P.SIZE


def test_plant_gradient_is_the_least_squares_slope():
    field = make_field("gaussian", CFG)
    for n_sensors in (2, 3, 5):
        cfg = CFG.replace(n_sensors=n_sensors)
        w = cfg.sensor_weights()
        np.testing.assert_allclose(w[1], slope_weights(w[0]), rtol=0, atol=0)
        temps = field(12.3 + w[0])
        y = measured_gradient(12.3, 0.0, field.z0, 1 / field.dz, field.temperature, field.times,
                              w, np.zeros(0), 0)  # fmt: skip
        assert y == pytest.approx(float(sensor_gradient(temps, w[0])), abs=1e-12)
    t = sample_field(15.0, 0.0, field.z0, 1 / field.dz, field.temperature, field.times)
    assert t == pytest.approx(float(field(15.0)), abs=1e-12)


def test_plant_follow_ramps_without_a_step():
    field = make_field("gaussian", CFG)
    plant = Plant(field, CFG, n_total=3000, start=10.0)
    for _ in range(30):
        plant.follow(plant.zref + 0.05, 10)
    zref = plant.out[2, : plant.row]
    assert np.abs(np.diff(zref)).max() == pytest.approx(0.005, rel=1e-9)  # 0.05 m per 10 steps
    assert plant.t == pytest.approx(3.0) and plant.remaining == 2700


def test_thesis_esc_track_is_the_replay_kernel():
    r = track("gaussian", ThesisESC(CFG), CFG, duration=200.0, start_depth=12.0)
    e = replay("gaussian", CFG, duration=200.0, start_depth=12.0)
    np.testing.assert_array_equal(r.series["z"].values, e.series["z"].values)
    assert r.metrics.energy_J == e.metrics.energy_J and r.metrics.crossings == e.metrics.crossings


def test_sample_dt_changes_little():
    # the tracker called at 10 Hz (default) or at every 10 ms step: the same convergence
    a = track("gaussian", NewtonESC(), CFG, duration=200.0, start_depth=10.0).metrics
    b = track("gaussian", NewtonESC(), CFG, duration=200.0, start_depth=10.0, sample_dt=0.01)
    assert abs(a.estimate_final - b.metrics.estimate_final) < 0.05
    assert a.energy_J == pytest.approx(b.metrics.energy_J, rel=0.05)
    with pytest.raises(ValueError, match="sample_dt must be > 0"):
        track("gaussian", NewtonESC(), CFG, duration=10.0, sample_dt=0.0)


@pytest.mark.parametrize("name", TRACKERS)
def test_step_before_reset_is_a_clear_error(name):
    trk = make_tracker(name, CFG)
    with pytest.raises(RuntimeError, match=r"call reset\(t, z\) first"):
        trk.step(0.0, 5.0, 0.1)
    trk.reset(0.0, 5.0)
    assert np.isfinite(trk.step(0.01, 5.0, 0.1))
