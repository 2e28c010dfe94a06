"""Raw-cast preparation (``ctdkit.prepare``): each rule on a synthetic cast with a known
answer, then on the real raw casts of ../shared/data (tuning set) and on casts held back
(chosen before any tuning and only run at the end; see HELD_BACK_RAW)."""

from __future__ import annotations

import json
import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import ctdkit
from ctdkit.cli import main
from ctdkit.qc import PREPARE_BITS, is_raw_cast, prepare, prepare_summary, rules

#: Raw casts the rules were tuned on (paths under shared/data).
TUNING_RAW = (
    "ctd/CTD-spiked-unfiltered.cnv.bz2",
    "ctd/small.cnv.bz2",
    "ctd/BED0302.CNV",
    "ctd/SBE19plus.cnv",
    "ctd/missing_whitespace.cnv",
    "ctd/ctd.cnv.gz",
    "zoo/cnv/gapctd_2021_06_24_0001_raw.cnv",
    "zoo/cnv/hyo2_ITF17019_SBE9_Solander.cnv",
)
#: Raw casts held back: never looked at while tuning, run once at the end.
HELD_BACK_RAW = (
    "zoo/cnv/hyo2_SBE_9_Block026WTransect1_Pisces.cnv",
    "zoo/cnv/sbs_19plus_V2_CTD-processing_example.cnv",
    "zoo/cnv/oceissues644_04dk_SBE19.cnv",
    "zoo/cnv/hyo2_tan1802_094_SBE37_NIWA.cnv",
    "zoo/cnv/hyo2_SBE19Plus_PCTSDSv_2013_192_183432.cnv",
)


def raw_cast(
    *,
    hz: float = 24.0,
    soak_depth: float = 5.0,
    bottom: float = 60.0,
    speed: float = 1.0,
    n_air: int = 48,
    seed: int = 0,
):
    """A synthetic SBE 9-like cast: deck, soak, rise, down, up; thermocline at 30 m.

    Returns the Dataset and the index ranges of each phase.
    """
    rng = np.random.default_rng(seed)
    dt = 1.0 / hz
    parts = {
        "air": np.full(n_air, -0.3),
        "to_soak": np.arange(0.0, soak_depth, speed * dt / 2),
        "soak": np.full(int(60 * hz), soak_depth),
        "rise": np.arange(soak_depth, 1.0, -speed * dt / 2),
        "down": np.arange(1.0, bottom, speed * dt),
        "up": np.arange(bottom, 0.5, -speed * dt),
    }
    spans, start = {}, 0
    for k, v in parts.items():
        spans[k] = (start, start + v.size)
        start += v.size
    z = np.concatenate(list(parts.values()))
    z = z + 0.005 * rng.standard_normal(z.size)
    t = 14.0 + 6.0 / (1 + np.exp((z - 30.0) / 2.0)) + 0.001 * rng.standard_normal(z.size)
    a, b = spans["air"]
    t[a:b] = np.linspace(-32.0, -9.0, b - a)  # on deck in the cold: −32…−9 °C
    ds = ctdkit.make_profile(depth=z, temperature=t, validate=False)
    ds["pressure"] = ("sample", z.copy())
    ds.attrs.update(interval=dt, interval_unit="seconds", source_file="synthetic.cnv")
    return ds, spans


def flags_of(ds, name):
    return (ds["prepare_flag"].values & PREPARE_BITS[name]) != 0


def test_each_rule_on_a_synthetic_cast():
    ds, sp = raw_cast()
    glitch = sp["down"][0] + 500
    ds["depth"].values[glitch] = -26730.0  # the −26 730 dbar scan of the issue
    ds["pressure"].values[glitch] = -26730.0
    out = prepare(ds)
    a, b = sp["air"]
    assert np.flatnonzero(flags_of(out, "in_air")).tolist() == list(range(a, b))
    assert np.flatnonzero(flags_of(out, "pressure_glitch")).tolist() == [glitch]
    # the soak, the descent to it and the rise after it are before the down leg
    soak = flags_of(out, "surface_soak")
    assert soak[b : sp["rise"][1] - 30].all()
    d0, d1 = sp["down"]
    used = out["prepare_flag"].values == 0
    assert used[d0 + 24 : d1 - 1].mean() > 0.99  # the down leg, minus the glitch
    assert not used[sp["up"][0] + 1 :].any()  # after the bottom: the up leg
    assert flags_of(out, "not_down_leg")[sp["up"][0] + 1 :].all()
    # nothing deleted, one history line per step
    assert out.sizes["sample"] == ds.sizes["sample"]
    assert "prepare: pressure glitches" in out.attrs["history"]
    assert "soak at 5.0 m" in out.attrs["history"]
    # a gradient of the prepared cast is the thermocline, not the deck or the glitch
    g = ctdkit.vertical_gradient(out)
    assert g.attrs["gradient_method"] == "bin"
    assert float(g["z_max_gradient"]) == pytest.approx(30.0, abs=1.0)
    assert float(g["max_gradient"]) == pytest.approx(6.0 / 8.0, rel=0.05)  # logistic: A/(4s)


def test_loops_are_flagged_as_loop_edit_does():
    ds, sp = raw_cast(n_air=0)
    z = ds["depth"].values.copy()
    d0, d1 = sp["down"]
    k = d0 + 1000  # heave: 1 m back up and down again inside the down leg
    loop = np.r_[np.linspace(0, -1.0, 24), np.linspace(-1.0, 0, 24)]
    z[k : k + 48] = z[k] + loop
    z[k + 48 : d1] = z[k + 48 : d1] - (z[k + 48] - z[k])
    ds = ds.assign(depth=("sample", z), pressure=("sample", z))
    out = prepare(ds)
    loop_flags = flags_of(out, "loop")
    assert loop_flags[k + 1 : k + 48].mean() > 0.9  # going back up and re-crossing
    assert loop_flags[d0 + 24 : k - 24].mean() < 0.01  # a steady descent is kept
    slow = prepare(ds, min_velocity=1.5)  # faster than the winch: every sample too slow
    assert flags_of(slow, "loop")[d0 + 24 : d1 - 24].mean() > 0.95


def test_every_step_can_be_switched_off_and_rerun():
    ds, _ = raw_cast()
    off = prepare(ds, in_air=False, glitches=False, surface_soak=False, down_leg=False, loops=False)
    assert int(off["prepare_flag"].values.astype(bool).sum()) == 0
    twice = prepare(prepare(ds))
    np.testing.assert_array_equal(twice["prepare_flag"].values, prepare(ds)["prepare_flag"].values)


def test_binned_casts_and_chains_are_left_alone(shared_data):
    binned = ctdkit.read(shared_data / "ctd" / "CTD_with_sigma_e00.cnv")
    assert not is_raw_cast(binned)
    out = prepare(binned)
    assert "prepare_flag" not in out and "unchanged" in out.attrs["history"]
    chain = ctdkit.read_wtr(shared_data / "lake" / "Sparkling.daily.wtr")
    assert "prepare_flag" not in prepare(chain)
    g = ctdkit.vertical_gradient(binned)  # binned: first difference stays the default
    assert g.attrs["gradient_method"] == "diff" and not g.attrs["gradient_prepared"]


def test_bad_input_no_water_and_everything_flagged():
    ds, sp = raw_cast()
    a, b = sp["air"]
    air = ds.isel(sample=slice(a, b))
    air = air.assign(depth=("sample", np.linspace(-0.5, -3.0, b - a)))
    air["pressure"] = air["depth"]
    air.attrs["source_file"] = "deck.cnv"
    with pytest.raises(ValueError, match=r"deck.cnv: no sample in water: 48 of 48 samples in air"):
        prepare(air)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        good = ds.copy()
        good["qc_flag"] = ("sample", np.full(ds.sizes["sample"], 2, dtype=np.uint8))  # all spikes
        with pytest.raises(
            ValueError,
            match="synthetic.cnv: no finite gradient of temperature: every sample is flagged",
        ):
            ctdkit.vertical_gradient(good)


@settings(max_examples=15, deadline=None)
@given(
    hz=st.sampled_from([4.0, 8.0, 24.0]),
    soak=st.floats(2.0, 15.0),
    bottom=st.floats(40.0, 120.0),
    speed=st.floats(0.3, 1.5),
)
def test_property_down_leg_is_found_whatever_the_rates(hz, soak, bottom, speed):
    ds, sp = raw_cast(hz=hz, soak_depth=soak, bottom=bottom, speed=speed, n_air=10)
    s = prepare_summary(prepare(ds))
    d0, d1 = sp["down"]
    # 10 on deck, and the first scans of the lowering that the noise puts above the surface
    assert 10 <= s["flags"]["in_air"] <= 12 and s["flags"]["pressure_glitch"] == 0
    assert 0.9 * (d1 - d0) <= s["n_used"] <= d1 - d0 + 2


def test_pressure_glitch_kernel():
    z = np.arange(0.0, 10.0, 0.04)
    z[[3, 100, 101]] = [-26730.0, 163.9, 163.9]  # one scan, and two in a row
    bad = rules.pressure_glitch_array(z, np.arange(z.size) / 24.0)
    assert np.flatnonzero(bad).tolist() == [3, 100, 101]
    # 1 Hz: 5 m/s x 2 s + 1 m allowed; a 2 m heave is not a glitch, a 164 m first scan is
    z1 = np.r_[163.9, np.arange(0.0, 30.0, 0.25)]
    z1[50] += 2.0
    assert np.flatnonzero(rules.pressure_glitch_array(z1, np.arange(z1.size))).tolist() == [0]


# --- real casts ------------------------------------------------------------------------------
def _prepare_real(path):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ds = ctdkit.read(path)
        return ds, prepare(ds)


@pytest.mark.parametrize("name", TUNING_RAW + HELD_BACK_RAW)
def test_real_raw_casts_keep_a_down_leg(shared_data, name):
    """Every real raw cast keeps a down leg from near the surface to near the bottom."""
    ds, out = _prepare_real(shared_data / name)
    z = ds["depth"].values
    used = out["prepare_flag"].values == 0
    s = prepare_summary(out)
    assert s["n_used"] >= 30
    zu = z[used]
    good = ~((out["prepare_flag"].values & 3) != 0)
    # reaches the bottom (a 10 s SBE 37 cast moves 1.5 m between scans there)
    assert zu.max() >= np.nanmax(z[good]) - 2.0
    # starts within the top: at most at the soak depth (the SBE 37 cast pauses at 20 m)
    assert zu.min() <= 21.0
    assert np.all(np.diff(zu) > -0.5)  # a down leg: no reversal left beyond the heave
    if name in ("ctd/BED0302.CNV",):  # MANIFEST: the first scan is garbage (164 dbar)
        assert bool(out["prepare_flag"].values[0] & PREPARE_BITS["pressure_glitch"])
    if name in ("ctd/small.cnv.bz2",):  # MANIFEST: 7 in-air values at p < 0, T1 −90…−37 °C
        cold = ds["temperature"].values < -30
        assert cold.sum() >= 7 and bool(np.all(out["prepare_flag"].values[cold] & 3))


def test_prepare_cli_and_accessor(capsys, shared_data, tmp_path):
    cast = shared_data / "ctd" / "SBE19plus.cnv"
    path = tmp_path / "prepared.nc"
    status = main(["prepare", str(cast), str(path), "--json"])
    out = capsys.readouterr()
    assert status == 0, out.err
    info = json.loads(out.out)
    assert info["prepared"] and info["n_used"] > 150 and info["flags"]["surface_soak"] > 300
    back = ctdkit.read_netcdf(path)
    assert "prepare_flag" in back and back.sizes["sample"] == 982
    assert back["prepare_flag"].attrs["flag_meanings"].split()[0] == "in_air"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ds = ctdkit.read(cast)
    assert int((ds.ctd.prepare()["prepare_flag"] == 0).sum()) == info["n_used"]
    args = ["--no-soak", "--no-loops", "--json", "--overwrite"]  # the output exists now
    status = main(["prepare", str(cast), str(path), *args])
    info2 = json.loads(capsys.readouterr().out)
    assert info2["flags"]["surface_soak"] == 0 and info2["n_used"] > info["n_used"]


def test_gradient_cli_on_raw_casts_says_what_it_used(capsys, shared_data):
    cast = shared_data / "ctd" / "SBE19plus.cnv"
    status = main(["gradient", str(cast), "--json"])
    out = capsys.readouterr()
    assert status == 0, out.err
    info = json.loads(out.out)
    assert info["method"] == "bin" and info["spacing"] == 1.0
    assert info["samples"]["prepared"] and info["samples"]["which"] == "prepared down leg"
    assert 150 < info["samples"]["used"] < 300 and info["samples"]["total"] == 982
    assert info["max_gradient"] == pytest.approx(0.72, abs=0.05)  # MANIFEST: −0.72 °C/m at 6 m
    assert info["z_max_gradient"] == pytest.approx(6.0, abs=1.0)
    status = main(["gradient", str(cast), "--method", "diff", "--no-prepare", "--json"])
    info = json.loads(capsys.readouterr().out)
    assert info["method"] == "diff" and not info["samples"]["prepared"]


def test_gradient_cli_no_water_is_one_line_error(capsys, tmp_path):
    path = tmp_path / "deck.nc"
    z = -np.linspace(0.2, 3.0, 50)
    ds = ctdkit.make_profile(depth=z, temperature=np.full(50, 25.0), validate=False)
    ds.attrs.update(interval=0.25, interval_unit="seconds")
    ctdkit.write_netcdf(ds, path)
    status = main(["gradient", str(path)])
    err = capsys.readouterr().err
    assert status == 1
    line = [x for x in err.splitlines() if "error" in x]
    assert len(line) == 1 and "deck.nc" in line[0] and "no sample in water" in line[0]
