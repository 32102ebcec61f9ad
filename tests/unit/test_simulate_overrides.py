"""`simulate --speed-rpm --load-nm --set KEY=VALUE` and its ADC-clipping warning."""
from __future__ import annotations

import h5py
import pytest

from gearfaultgen.cli import main
from gearfaultgen.cli._overrides import parse_sets


def test_set_values_are_toml_literals():
    got = parse_sets(["mesh.accuracy_grade=5", "sensor.sensitivity_mv_per_g=10.0", "sensor.path=modal",
                      'sensor.direction="horizontal"', "sensor.band_hz={low=0.0, high=4500.0}",
                      "sensor.angles_deg=[0.0, 90.0]", "solver.use_numba=false", "mesh.accuracy_grade=6"])
    assert got == {"mesh.accuracy_grade": 6, "sensor.sensitivity_mv_per_g": 10.0, "sensor.path": "modal",
                   "sensor.direction": "horizontal", "sensor.band_hz": {"low": 0.0, "high": 4500.0},
                   "sensor.angles_deg": [0.0, 90.0], "solver.use_numba": False}
    assert isinstance(got["mesh.accuracy_grade"], int)  # 6, not 6.0: the config's integer check applies
    for bad in ("mesh.accuracy_grade", "=5", "mesh..grade=5", "sensor.band_hz={low=1.0"):
        with pytest.raises(ValueError, match="--set"):
            parse_sets([bad])


def _cli_error(capsys, argv):
    code = main(argv)
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1, err
    return err[0]


def test_bad_overrides_are_one_line_and_simulate_nothing(tmp_path, capsys):
    out = tmp_path / "run.h5"
    msg = _cli_error(capsys, ["simulate", "paper-4p", "--out", str(out), "--set", "mesh.accuracy_grad=5"])
    assert "mesh.accuracy_grad=5" in msg and "unknown key" in msg and "accuracy_grade" in msg  # the valid keys
    msg = _cli_error(capsys, ["simulate", "paper-4p", "--out", str(out), "--set", "sensr.fs_hz=1.0"])
    assert "sensr" in msg and "sensor" in msg
    msg = _cli_error(capsys, ["simulate", "paper-4p", "--out", str(out), "--set", "mesh.accuracy_grade=five"])
    assert "mesh.accuracy_grade" in msg and "integer" in msg
    msg = _cli_error(capsys, ["simulate", "paper-4p", "--out", str(out), "--speed-rpm", "-5"])
    assert msg.count("--speed-rpm") == 1 and "> 0" in msg and "-5" in msg
    msg = _cli_error(capsys, ["simulate", "paper-4p", "--out", str(out), "--load-nm", "90",
                              "--set", "operating.load_torque_nm=80"])
    assert "--load-nm" in msg and "operating.load_torque_nm" in msg
    assert not out.exists()


def test_operating_point_and_clipping_warning(tmp_path, capsys):
    """At 1500 rpm and 80 N m paper-4p's 100 mV/g accelerometer saturates its +-5 V ADC (peaks above 50 g): one
    warning line with the run's own clipped fraction and the fix; at 10 mV/g (range +-500 g) none is clipped."""
    run = tmp_path / "run.h5"
    assert main(["simulate", "paper-4p", "--speed-rpm", "1500", "--load-nm", "80", "--duration", "0.05", "--quiet",
                 "--out", str(run)]) == 0
    err = capsys.readouterr().err.strip().splitlines()
    with h5py.File(run, "r") as f:
        assert f.attrs["operating.input_speed_rpm"] == 1500.0 and f.attrs["operating.load_torque_nm"] == 80.0
        fraction = float(f["sensor"].attrs["clipped_fraction"])
    assert fraction > 0.01
    assert len(err) == 1 and err[0].startswith("warning: the ADC clipped")
    assert f"{100 * fraction:.3g} %" in err[0] and "sensor.sensitivity_mv_per_g" in err[0]
    assert "sensor.adc.range_v" in err[0]
    quiet = tmp_path / "quiet.h5"
    assert main(["simulate", "paper-4p", "--speed-rpm", "1500", "--load-nm", "80", "--duration", "0.05", "--quiet",
                 "--set", "sensor.sensitivity_mv_per_g=10", "--out", str(quiet)]) == 0
    assert capsys.readouterr().err == ""
    with h5py.File(quiet, "r") as f:
        assert float(f["sensor"].attrs["clipped_fraction"]) == 0.0
        assert f.attrs["sensor.sensitivity_mv_per_g"] == pytest.approx(10.0)
