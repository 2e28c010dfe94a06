import numpy as np
import pytest
import xarray as xr

from ctdkit import datasets
from ctdkit.analytic import ParabolaProfile, SigmoidProfile, TimeVaryingParabolaProfile


@pytest.mark.parametrize("name", datasets.names())
def test_shipped_file_equals_regeneration(name):
    shipped = datasets.load(name)
    fresh = datasets.generate(name)
    xr.testing.assert_allclose(shipped, fresh, rtol=1e-12, atol=1e-12)
    assert shipped.attrs["profile_name"] == name


@pytest.mark.parametrize("name", datasets.names())
def test_gradient_true_is_minus_dTdz(name):
    ds = datasets.load(name)
    t = ds["temperature"].values
    z = ds["depth"].values
    numeric = -np.gradient(t, z, axis=-1)
    inner = slice(2, -2)
    # central differences err by h²/6·T''': up to 1.2e-3 °C/m on the sharp tanh, 7e-4 on the
    # asymmetric parabola's kink, 2.5e-4 on the logistic, < 4e-6 elsewhere
    atol = {"tanh": 1.5e-3, "asymmetric": 1e-3, "logistic": 3e-4}.get(name, 5e-6)
    np.testing.assert_allclose(
        numeric[..., inner], ds["gradient_true"].values[..., inner], atol=atol
    )


def test_thesis_parabola_eq_6_2_6_3():
    # thesis eq. 6.2-6.3: peak 0.225 °C/m at 15 m, T = (Z^3/3 - 15 Z^2)/1000 + 30
    p = ParabolaProfile()
    z = np.linspace(0, 30, 31)
    np.testing.assert_allclose(p.temperature(z), (z**3 / 3 - 15 * z**2) / 1000 + 30, atol=1e-12)
    np.testing.assert_allclose(p.gradient(z), -((z - 15) ** 2 - 15**2) / 1000, atol=1e-12)
    ds = datasets.load("thesis-parabola")
    assert ds.attrs["true_z_max_gradient"] == 15.0
    assert ds.attrs["true_max_gradient"] == pytest.approx(0.225, abs=1e-12)


def test_time_varying_passes_through_three_profiles():
    p = TimeVaryingParabolaProfile()
    assert float(p.z_max_gradient(1500.0)) == pytest.approx(15.0)
    assert float(p.max_gradient(1500.0)) == pytest.approx(0.225)
    assert float(p.z_max_gradient(0.0)) == pytest.approx(12.0)
    assert float(p.z_max_gradient(3000.0)) == pytest.approx(18.0)
    assert float(p.z_max_gradient(5000.0)) == pytest.approx(18.0)  # clipped
    ds = datasets.load("time-varying")
    assert ds["temperature"].dims == ("cast", "depth")
    assert ds["elapsed_time"].values[-1] == 3000.0


@pytest.mark.parametrize(("kind", "span"), [("tanh", 3.5), ("logistic", 6.0)])
def test_sigmoid_span(kind, span):
    ds = datasets.load(kind)
    assert ds.attrs["true_span"] == pytest.approx(span)
    p = SigmoidProfile.from_span(kind, span)
    # 5 % .. 95 % of the temperature drop across the span
    s_lo = p._s(np.array(p.z0 - span / 2))[0]
    s_hi = p._s(np.array(p.z0 + span / 2))[0]
    assert float(s_lo) == pytest.approx(0.05, abs=1e-9) and float(s_hi) == pytest.approx(
        0.95, abs=1e-9
    )


def test_unknown_name():
    with pytest.raises(ValueError, match="unknown built-in profile 'nope'; choose one of"):
        datasets.load("nope")
    with pytest.raises(ValueError, match="kind must be"):
        SigmoidProfile(kind="erf")
