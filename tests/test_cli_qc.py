"""``ctdkit qc`` and ``ctdkit gradient`` command lines (mostly in-process via ``main``)."""

from __future__ import annotations

import json

import pytest

import ctdkit
from ctdkit.cli import main


def cli(capsys, *args):
    status = main([str(a) for a in args])
    out = capsys.readouterr()
    return status, out.out, out.err


def test_qc_builtin_json_subprocess(run_cli):
    r = run_cli("qc", "--profile", "thesis-parabola", "--method", "thesis", "--json")
    assert r.returncode == 0, r.stderr
    info = json.loads(r.stdout)
    assert info["n_samples"] == 601 and info["n_flagged"] == 0
    assert set(info["flags"]) == set(ctdkit.FLAG_BITS)


def test_qc_real_cast_methods_and_out(capsys, shared_data, tmp_path):
    cast = shared_data / "ctd" / "CTD_with_sigma_e00.cnv"
    args = ("--method", "thesis", "--json", "--max-dt", "none", "--max-dz", "none")
    status, out, err = cli(capsys, "qc", cast, *args)
    assert status == 0, err
    assert json.loads(out)["n_flagged"] == 0
    status, out, _ = cli(capsys, "qc", cast, "--method", "median-mad", "--json")
    assert json.loads(out)["flags"]["median_mad"] == 4  # MANIFEST: 4 tiny spikes
    path = tmp_path / "flagged.nc"
    status, out, err = cli(capsys, "qc", cast, "--method", "thesis", "--out", path)
    assert status == 0, err
    assert "flagged:" in out and path.exists()
    back = ctdkit.read_netcdf(path)
    assert back.sizes["sample"] == 199 and "qc_flag" in back
    assert back["qc_flag"].attrs["flag_meanings"].split()[0] == "missing"


def test_gradient_json_plot_and_methods(capsys, tmp_path):
    png = tmp_path / "g.png"
    args = ("gradient", "--profile", "thesis-parabola", "--method", "bin", "--spacing", "1.6")
    status, out, err = cli(capsys, *args, "--json", "--plot", png)
    assert status == 0, err
    info = json.loads(out)
    assert info["max_gradient"] == pytest.approx(0.225, abs=2e-3)  # eq. 6.2: 0.225 °C/m at 15 m
    assert info["z_max_gradient"] == pytest.approx(15.0, abs=1.0)
    assert png.stat().st_size > 1000
    args = ("gradient", "--profile", "thesis-parabola", "--method", "moving-average")
    status, out, _ = cli(capsys, *args, "--window", "20", "--despike", "--table")
    assert status == 0 and "max gradient:  0.2249 °C/m at 15.00 m" in out
    assert len(out.splitlines()) == 3 + 581  # method, samples, maximum, then the table


def test_gradient_raw_cast_down_leg(capsys, shared_data):
    cast = shared_data / "ctd" / "SBE19plus.cnv"
    status, out, err = cli(capsys, "gradient", cast, "--method", "bin", "--leg", "down", "--json")
    assert status == 0, err
    assert "MissingLatitudeWarning" in err  # main() prints warnings as one line
    info = json.loads(out)
    assert info["max_gradient"] == pytest.approx(0.72, abs=0.03)  # MANIFEST: −0.72 °C/m at 6 m
    assert info["z_max_gradient"] == pytest.approx(6.0, abs=1.0)


def test_cli_error_paths(capsys):
    # out-of-range option values are usage errors, refused by the parser (exit 2, issue #19)
    for argv, msg in (
        (["gradient", "--profile", "thesis-parabola", "--window", "0"], "integer >= 1"),
        (
            ["qc", "--profile", "thesis-parabola", "--method", "thesis", "--max-dt", "-2"],
            "finite number > 0",
        ),
    ):
        with pytest.raises(SystemExit) as exc:
            main(argv)
        assert exc.value.code == 2 and msg in capsys.readouterr().err
    status, _, err = cli(capsys, "qc", "--profile", "thesis-parabola", "--leg", "down")
    assert status == 1 and "split_legs needs one raw cast" in err
    with pytest.raises(SystemExit) as exc:
        main(["qc", "--profile", "thesis-parabola", "--max-dz", "abc"])
    assert exc.value.code == 2 and "or 'none'" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["gradient", "--profile", "thesis-parabola", "--method", "spline"])
