"""ctdkit.lake: rLakeAnalyzer parity (Read et al. 2011) on the shared Sparkling Lake chain.

Oracle: ``lake/reference/Sparkling.daily_rLakeAnalyzer.csv`` (rLakeAnalyzer e74974f, R 4.2).
The rows are reported in two parts, before 2009-09-01 and the autumn cooling and turnover
from then on.  Honest note: the port was debugged with all rows in view (the one change the
oracle drove, ``>= 1`` in meta.depths' interpolation test, came from the newer R source), so
the split is a report, not a blind check.  The untuned check is the literal, loop-by-loop
port of the R functions (below), compared with the vectorised kernels on seeded random
chains with NaN sensors and irregular depths that the oracle does not cover.
"""

from __future__ import annotations

import warnings

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import ctdkit
from ctdkit import lake
from ctdkit.exceptions import FileFormatError

HELD_BACK = "2009-09-01"
COLUMNS = {
    "thermo_depth": "thermocline_depth",
    "meta_top": "metalimnion_top",
    "meta_bottom": "metalimnion_bottom",
    "schmidt_stability": "schmidt_stability",
    "center_buoyancy": "center_buoyancy",
    "max_buoyancy_freq2": "max_buoyancy_frequency",
}


@pytest.fixture(scope="module")
def sparkling(shared_data):
    ds = ctdkit.read_wtr(shared_data / "lake" / "Sparkling.daily.wtr")
    bth = lake.read_bth(shared_data / "lake" / "Sparkling.bth")
    ref = pd.read_csv(shared_data / "lake" / "reference" / "Sparkling.daily_rLakeAnalyzer.csv")
    return ds, bth, ref


def _check(ours, theirs, name):
    # the contract is 0.01 m for depths and 0.1 % for Schmidt and N2; the port achieves
    # < 1e-13 m and < 2e-10 relative (the CSV's 15 digits), so the test holds it to 1e-9 m / 1e-8:
    # a change that moved a depth by a micrometre would be a change of the algorithm
    np.testing.assert_array_equal(np.isnan(ours), np.isnan(theirs), err_msg=f"{name}: NaN pattern")
    ok = ~np.isnan(theirs)
    if name in ("schmidt_stability", "max_buoyancy_freq2"):
        np.testing.assert_allclose(ours[ok], theirs[ok], rtol=1e-8, err_msg=name)
    else:
        np.testing.assert_allclose(ours[ok], theirs[ok], atol=1e-9, rtol=0, err_msg=name)


@pytest.mark.parametrize("part", ["tuning", "held_back"])
def test_sparkling_matches_rlakeanalyzer(sparkling, part):
    ds, bth, ref = sparkling
    out = lake.lake_descriptors(ds, bathymetry=bth)
    times = pd.to_datetime(ref["datetime"])
    rows = np.asarray(times >= HELD_BACK) if part == "held_back" else np.asarray(times < HELD_BACK)
    assert rows.sum() > 70
    np.testing.assert_array_equal(out["time"].values[rows], times.values[rows])
    for col, name in COLUMNS.items():
        _check(out[name].values[rows], ref[col].values[rows], col)
    z, t = ds["depth"].values, ds["temperature"].values
    nonseasonal = lake.thermocline_depth(z, t, seasonal=False)[rows]
    _check(nonseasonal, ref["thermo_depth_nonseasonal"].values[rows], "thermo_depth_nonseasonal")


def test_mixed_days_are_nan(sparkling):
    ds, _, ref = sparkling
    th = lake.thermocline_depth(ds["depth"].values, ds["temperature"].values)
    rng = np.ptp(ds["temperature"].values, axis=-1)
    assert np.isnan(ref["thermo_depth"]).sum() == 16  # the oracle's mixed days
    np.testing.assert_array_equal(np.isnan(th), rng < 1.0)


# ------------------------------------------------------------ literal port of the R code


def _r_thermo(wtr, depths, smin=0.1, seasonal=True, mixed_cutoff=1.0):
    if np.ptp(wtr) < mixed_cutoff or len(wtr) < 3:
        return np.nan
    rho = lake.water_density(wtr)
    n = len(depths)
    d = [(rho[i + 1] - rho[i]) / (depths[i + 1] - depths[i]) for i in range(n - 1)]

    def refine(k):
        val = 0.5 * (depths[k] + depths[k + 1])
        if 0 < k < n - 2:
            with np.errstate(divide="ignore"):
                sdn = -(depths[k + 1] - depths[k]) / np.float64(d[k + 1] - d[k])
                sup = (depths[k] - depths[k - 1]) / np.float64(d[k] - d[k - 1])
            if np.isfinite(sup) and np.isfinite(sdn):
                val = depths[k + 1] * (sdn / (sdn + sup)) + depths[k] * (sup / (sdn + sup))
        return val

    k = int(np.argmax(d))
    thermo = refine(k)
    cut = max(0.15 * d[k], smin)
    locs = []
    for i in range(1, len(d)):  # R: for (i in 2:varL-1) is 1 … varL-1
        window = d[max(i - 2, 0) : i + 1]
        if int(np.argmax(window)) == 1 and max(window) > cut:
            locs.append(i - 1)
    sthermo = thermo
    if locs and locs[-1] > k + 1:
        sthermo = refine(locs[-1])
    sthermo = max(sthermo, thermo)
    return sthermo if seasonal else thermo


def _r_approx(x, y, xout):
    x, y = np.asarray(x), np.asarray(y)
    ux = np.unique(x)
    uy = np.array([y[x == u].mean() for u in ux])
    if xout < ux[0] or xout > ux[-1]:
        return np.nan
    return float(np.interp(xout, ux, uy)) if len(ux) > 1 else float(uy[0])


def _r_meta(wtr, depths, slope=0.1):
    thermo = _r_thermo(wtr, depths)
    if np.isnan(thermo):
        return np.nan, np.nan
    rho = lake.water_density(wtr)
    d = np.diff(rho) / np.diff(depths)
    bot, top = depths[-1], depths[0]
    mids = 0.5 * (depths[:-1] + depths[1:])
    c = np.concatenate([mids, [thermo]])
    _, first = np.unique(c, return_index=True)
    u = c[np.sort(first)]
    order = np.argsort(u, kind="stable")
    sd = u[order]
    num = len(sd)
    dd = np.array([_r_approx(mids, d, s) for s in sd])
    ti = int(np.flatnonzero(sd == thermo)[0]) + 1  # which(sortDepth == thermoD)
    for i in range(ti, num + 1):
        if dd[i - 1] < slope:
            bot = sd[i - 1]
            break
    if i - ti >= 1 and dd[ti - 1] > slope:
        bot = _r_approx(dd[ti - 1 : i], sd[ti - 1 : i], slope)
    if np.isnan(bot):
        bot = depths[num - 1]
    for i in range(ti, 0, -1):
        if dd[i - 1] < slope:
            top = sd[i - 1]
            break
    if ti - i >= 1 and dd[ti - 1] > slope:
        top = _r_approx(dd[i - 1 : ti], sd[i - 1 : ti], slope)
    if np.isnan(top):
        top = depths[i - 1]
    return top, bot


def _random_chain(rng, n):
    z = np.sort(rng.choice(np.arange(0.0, 25.0, 0.5), 14, replace=False))
    zt = rng.uniform(2, 20, (n, 1))
    w = rng.uniform(0.3, 4, (n, 1))
    t = 6 + rng.uniform(0, 18, (n, 1)) / (1 + np.exp((z - zt) / w)) + rng.normal(0, 0.05, (n, 14))
    t[rng.random(t.shape) < 0.08] = np.nan  # dropped sensors
    return z, t


def test_vectorised_kernels_equal_literal_port_with_nans():
    rng = np.random.default_rng(17)
    z, t = _random_chain(rng, 150)
    th = lake.thermocline_depth(z, t)
    md = lake.metalimnion_depths(z, t)
    for i in range(len(t)):
        ok = np.isfinite(t[i])
        np.testing.assert_allclose(th[i], _r_thermo(t[i, ok], z[ok]), atol=1e-9)
        np.testing.assert_allclose((md.top[i], md.bottom[i]), _r_meta(t[i, ok], z[ok]), atol=1e-9)
    assert np.isfinite(th).mean() > 0.8


@settings(max_examples=30, deadline=None)
@given(shift=st.floats(0.0, 50.0), seed=st.integers(0, 10_000))
def test_thermocline_moves_with_the_depth_axis(shift, seed):
    z, t = _random_chain(np.random.default_rng(seed), 4)
    a = lake.thermocline_depth(z, t)
    b = lake.thermocline_depth(z + shift, t)
    np.testing.assert_allclose(b, a + shift, atol=1e-9 * (1 + shift))
    ma, mb = lake.metalimnion_depths(z, t), lake.metalimnion_depths(z + shift, t)
    np.testing.assert_allclose(mb.top, ma.top + shift, atol=1e-8)
    assert np.all((ma.top <= a + 1e-9) | np.isnan(a))  # top above the thermocline


def test_uniform_lake_is_mixed_and_has_zero_stability():
    z = np.arange(0.0, 10.0)
    t = np.full(10, 12.0)
    assert np.isnan(lake.thermocline_depth(z, t))
    assert np.isnan(lake.metalimnion_depths(z, t).top)
    assert np.isnan(lake.center_buoyancy(z, t))
    st_ = lake.schmidt_stability(z, t, [0.0, 9.0], [1000.0, 0.0])
    assert abs(float(st_)) < 1e-9


def test_schmidt_stability_grows_with_stratification():
    z = np.arange(0.0, 10.0)
    weak = 15 - 0.2 * z
    strong = 20 - 1.0 * z
    s = lake.schmidt_stability(z, np.stack([weak, strong]), [0.0, 10.0], [1e5, 0.0])
    assert 0 < s[0] < s[1]


def test_buoyancy_frequency_matches_definition():
    n2, zm = lake.buoyancy_frequency([0.0, 2.0], [20.0, 10.0])
    rho = lake.water_density(np.array([20.0, 10.0]))
    assert n2[0] == pytest.approx(9.81 / rho[0] * (rho[1] - rho[0]) / 2.0, rel=1e-12)
    assert zm[0] == 1.0


def test_read_bth_and_errors(tmp_path, shared_data):
    bth = lake.read_bth(shared_data / "lake" / "Sparkling.bth")
    assert bth.depth[0] == 0 and bth.max_depth == 19 and bth.surface_area == 583054
    bad = tmp_path / "bad.bth"
    bad.write_text("x,y\n0,1\n")
    with pytest.raises(FileFormatError, match="depth and an area"):
        lake.read_bth(bad)
    bad.write_text("depths,areas\n0,abc\n1,2\n")
    with pytest.raises(FileFormatError, match="line 2"):
        lake.read_bth(bad)
    bad.write_text("depths,areas\n0,-5\n1,2\n")
    with pytest.raises(FileFormatError, match="negative area"):
        lake.read_bth(bad)


def test_bad_input_errors():
    with pytest.raises(ValueError, match="depth must be 1-D"):
        lake.thermocline_depth([0.0, 1.0], [[1.0, 2.0, 3.0]])
    with pytest.raises(ValueError, match="unique"):
        lake.thermocline_depth([0.0, 1.0, 1.0], [10.0, 9.0, 8.0])
    with pytest.raises(ValueError, match="same length"):
        lake.schmidt_stability([0, 1, 2], [10, 9, 8], [0, 1, 2], [3, 2])
    with pytest.raises(ValueError, match="surface area"):
        lake.schmidt_stability([0, 1, 2], [10, 9, 8], [0, 2], [0.0, 0.0])


def test_cast_stack_with_2d_depths():
    # raw casts: each cast has its own depths; the result equals the one-by-one computation
    rng = np.random.default_rng(3)
    z = np.sort(rng.uniform(0, 20, (3, 30)), axis=-1)
    t = 20 - 12 / (1 + np.exp(-(z - 8) / 1.5)) + rng.normal(0, 0.02, z.shape)
    together = lake.thermocline_depth(z, t)
    alone = [float(lake.thermocline_depth(z[i], t[i])) for i in range(3)]
    np.testing.assert_allclose(together, alone)
    s_tog = lake.schmidt_stability(z, t, [0, 20], [1e4, 0])
    s_alone = [float(lake.schmidt_stability(z[i], t[i], [0, 20], [1e4, 0])) for i in range(3)]
    np.testing.assert_allclose(s_tog, s_alone)


def test_pylake_second_oracle(sparkling):
    # pylake (a Python port with its own density, Chen & Millero 1986, and its own sub-sensor
    # weighting) agrees on which days are mixed and on the sensor interval of the strongest
    # gradient; on Sparkling's regular chain its depth is within 1e-3 m (median); on irregular
    # synthetic chains only the interval is common (median difference ~0.1 m)
    import pylake  # in the test extra: a missing pylake fails, never skips

    ds, _, _ = sparkling
    z = ds["depth"].values
    rng = np.random.default_rng(11)
    zs, ts = _random_chain(rng, 200)
    ts = np.sort(np.where(np.isnan(ts), 10.0, ts), axis=-1)[:, ::-1]  # pylake needs full rows
    for zz, tt in ((z, ds["temperature"].values), (zs, ts)):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            theirs = np.asarray(pylake.thermocline(tt, zz, s=0)[0], float)
        ours = lake.thermocline_depth(zz, tt, seasonal=False)
        np.testing.assert_array_equal(np.isnan(theirs), np.isnan(ours))
        ok = np.isfinite(ours)
        k = lake.thermocline_index(zz, tt, seasonal=False)[ok].astype(int)
        assert np.all((theirs[ok] >= zz[k] - 1e-9) & (theirs[ok] <= zz[k + 1] + 1e-9))
    assert np.median(np.abs(theirs[ok] - ours[ok])) < 0.2
    sp = np.asarray(pylake.thermocline(ds["temperature"].values, z, s=0)[0], float)
    th = lake.thermocline_depth(z, ds["temperature"].values, seasonal=False)
    assert np.nanmedian(np.abs(sp - th)) < 1e-3


def test_seawater_cast_warns_that_salinity_is_ignored(shared_data):
    """An Argo cast (S ≈ 35): fresh-water density from T alone, said in a warning naming the file.

    (dPIRX010.cnv got a 'thermocline' at 1004 m and a centre of buoyancy at 963 m unannounced.)
    """
    ds = ctdkit.read(shared_data / "argo" / "D4901079_007.nc")
    with pytest.warns(ctdkit.exceptions.CtdkitWarning, match=r"D4901079_007.nc: median salinity 3"):
        lake.lake_descriptors(ds)
    chain = ctdkit.read_wtr(shared_data / "lake" / "Sparkling.daily.wtr")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        lake.lake_descriptors(chain)  # no salinity: no warning


def test_three_levels_and_empty_profiles():
    """Three levels (R: no sub-sensor step, the midpoint) and an all-NaN profile (NaN).

    Both were IndexErrors ("index 2 is out of bounds", "index -1 is out of bounds ... size 0").
    """
    z = [0.0, 2.0, 5.0]
    t = np.array([[np.nan, np.nan, np.nan], [20.0, 15.0, 6.0], [20.0, 19.0, 6.0]])
    rho = lake.water_density(t[1:])
    steep = np.argmax(np.diff(rho, axis=-1) / np.diff(z), axis=-1)  # 0, then 1
    assert steep.tolist() == [0, 1]
    th = lake.thermocline_depth(z, t, seasonal=False)
    np.testing.assert_allclose(th, [np.nan, 1.0, 3.5])  # mean(depths[thermoInd:(thermoInd+1)])
    for name in ("center_buoyancy", "max_buoyancy_frequency"):
        values = getattr(lake, name)(z, t)
        assert np.isnan(values[0]) and np.all(np.isfinite(values[1:])), name
    md = lake.metalimnion_depths(z, t)
    assert np.isnan(md.top[0]) and np.isnan(md.bottom[0])
    assert np.all(np.isnan(lake.thermocline_depth(z, np.full((2, 3), np.nan))))
