"""`gearfaultgen export`: a simulated run (and the runs of a dataset) written as a DAQ writes a recording, read back
by `gearfaultgen import`. The truth is the run file itself: its `/sensor/acceleration` (m/s^2) and its stored input
shaft angle `/sensor/tachometer/sun_angle_rad`, which the pulse channel is built from; the bounds are the file
formats' own precision (CSV 9 significant digits, WAV half a PCM step, MAT float64) plus the float32 of a shard."""
from __future__ import annotations

import math
from pathlib import Path

import h5py
import numpy as np
import pytest

from gearfaultgen import load_config
from gearfaultgen.cli import main
from gearfaultgen.io import read_manifest, read_shard
from gearfaultgen.measured.export import ExportOptions, export_runs
from gearfaultgen.measured.importer import ImportOptions, import_recordings
from gearfaultgen.simulation import simulate_to_hdf5

G = 9.80665
F32 = 2.0 ** -24  # float32 rounding, relative (half an ulp)
SPEED_RPM, LOAD_NM = 1500.0, 80.0
#: Pulse edges of the exported tacho against the exact crossings of the stored angle, samples (the importer's linear
#: interpolation of a tanh edge of two samples' time constant; measured 0.008 sample = 0.0034 deg at 1500 rpm).
EDGE_TOL_SAMPLES = 0.02
#: Imported input angle against the stored one between the first and the last pulse, degrees. Not the export's
#: error: a spline through once-per-revolution pulses cannot follow the angle's torsional vibration at the mesh
#: frequency (speed +-2 % at 547 Hz: +-0.05 deg; measured 0.059 deg, of which the edges' placement 0.003).
TACHO_TOL_DEG = 0.1
#: ... and over the whole record, the end intervals extrapolated (measured 0.13 deg).
TACHO_TOL_ENDS_DEG = 0.25


@pytest.fixture(scope="module")
def run_file(tmp_path_factory):
    """paper-4p at 1500 rpm and 80 N m for 0.4 s (10 input revolutions; the input angle carries the dynamics'
    torsional vibration), an accelerometer of 10 mV/g (no clipping)."""
    cfg = load_config("paper-4p").with_overrides({
        "operating.input_speed_rpm": SPEED_RPM, "operating.load_torque_nm": LOAD_NM,
        "sensor.sensitivity_mv_per_g": 10.0})
    path = tmp_path_factory.mktemp("export") / "run.h5"
    simulate_to_hdf5(cfg, path, seed=3, duration_s=0.4)
    return path


def _truth(run_file):
    with h5py.File(run_file, "r") as f:
        return (f["sensor/acceleration"][()], f["sensor/tachometer/sun_angle_rad"][()], float(f["sensor"].attrs["fs_hz"]))


def _imported(out):
    m = read_manifest(out)
    return m.iloc[0], read_shard(Path(out) / m["shard"].iloc[0])


def _tacho_errors_deg(imported_angle, sun, fs, pulses_per_rev=1):
    """Max |imported - truth| (deg) between the first and the last pulse, and over the whole record. The importer
    puts angle 0 at the first pulse, which is the first crossing of a multiple of 2 pi / P by the stored angle."""
    k0 = math.ceil(sun[0] * pulses_per_rev / (2 * np.pi))
    truth = sun - 2 * np.pi * k0 / pulses_per_rev
    err = np.degrees(np.abs(imported_angle - truth))
    inside = (truth >= 0) & (truth <= 2 * np.pi * np.floor(truth[-1] * pulses_per_rev / (2 * np.pi)) / pulses_per_rev)
    return float(err[inside].max()), float(err.max())


def _check_tacho(what, imported_angle, sun, fs, pulses_per_rev=1):
    inside, whole = _tacho_errors_deg(imported_angle, sun, fs, pulses_per_rev)
    print(f"{what}: tachometer error {inside:.4f} deg between the pulses, {whole:.4f} deg over the record")
    assert inside < TACHO_TOL_DEG and whole < TACHO_TOL_ENDS_DEG


@pytest.mark.parametrize("units,sens", [("g", None), ("m/s2", None), ("mV", 10.0)])
def test_csv_round_trip(run_file, tmp_path, units, sens, capsys):
    x, sun, fs = _truth(run_file)
    f = tmp_path / "rec.csv"
    argv = ["export", str(run_file), "--out", str(f), "--units", units]
    if sens:
        argv += ["--sensitivity-mv-per-g", str(sens)]
    assert main(argv) == 0
    assert "gearfaultgen import" in capsys.readouterr().out
    import_recordings([str(f)], tmp_path / "ds", ImportOptions(label="healthy", units=units, sensitivity_mv_per_g=sens,
                                                               tacho_channel="tacho", gearbox="paper-4p"))
    row, d = _imported(tmp_path / "ds")
    got = d.signals[0].astype(np.float64)
    err = np.abs(got - x)
    bound = np.abs(x) * (F32 + 1e-8) + 1e-12  # 9 digits (5e-9 relative) then float32
    print(f"csv {units}: max signal error {err.max():.3g} m/s^2 (rms signal {np.sqrt(np.mean(x ** 2)):.3g}), "
          f"max relative {np.max(err / np.maximum(np.abs(x), 1e-30)):.3g}")
    assert np.all(err <= bound)
    _check_tacho(f"csv {units}", d.tachometer[0, 0], sun, fs)
    g = load_config("paper-4p").geometry
    np.testing.assert_allclose(d.tachometer[0, 1] * (g.teeth_sun + g.teeth_ring) / g.teeth_sun, d.tachometer[0, 0],
                               rtol=1e-12, atol=1e-12)
    # the preamble carries the sample rate and the operating point: nothing was stated on the import
    assert d.attrs["fs_hz"] == fs
    assert row["input_speed_rpm"] == SPEED_RPM and row["load_torque_nm"] == LOAD_NM


@pytest.mark.parametrize("bits", [16, 32])
def test_wav_round_trip_within_half_a_step(run_file, tmp_path, bits):
    x, sun, fs = _truth(run_file)
    full_scale = 500.0  # g: above the run's peak
    assert np.max(np.abs(x)) / G < full_scale
    f = tmp_path / "rec.wav"
    assert main(["export", str(run_file), "--out", str(f), "--units", "g", "--full-scale", str(full_scale),
                 "--bits", str(bits)]) == 0
    import_recordings([str(f)], tmp_path / "ds", ImportOptions(label="healthy", units="g", full_scale=full_scale,
                                                               tacho_channel="ch1", speed_rpm=SPEED_RPM))
    _, d = _imported(tmp_path / "ds")
    err = np.abs(d.signals[0].astype(np.float64) - x)
    step = full_scale / 2.0 ** (bits - 1) * G
    print(f"wav {bits}-bit: max signal error {err.max():.3g} m/s^2 (half a step {step / 2:.3g})")
    assert np.all(err <= step / 2 * (1 + 1e-9) + np.abs(x) * F32)
    _check_tacho(f"wav {bits}-bit", d.tachometer[0, 0], sun, fs)


def test_mat_round_trip_and_encoder_pulses(run_file, tmp_path):
    x, sun, fs = _truth(run_file)
    f = tmp_path / "rec.mat"
    assert main(["export", str(run_file), "--out", str(f), "--pulses-per-rev", "8"]) == 0
    import_recordings([str(f)], tmp_path / "ds", ImportOptions(label="healthy", tacho_channel="tacho",
                                                               pulses_per_rev=8))
    row, d = _imported(tmp_path / "ds")
    np.testing.assert_array_equal(d.signals[0], x.astype(np.float32))  # float64 in the file: only float32 rounds
    _check_tacho("mat, 8 pulses/rev", d.tachometer[0, 0], sun, fs, pulses_per_rev=8)
    assert row["tacho_pulses"] > 8 * 9 and row["input_speed_rpm"] == SPEED_RPM and row["load_torque_nm"] == LOAD_NM


def test_pulse_edges_at_the_stored_angle(run_file, tmp_path):
    """The exported pulse train's rising edges (found as the importer finds them) against the exact times at which
    the stored input angle crosses 2 pi k / P (linear interpolation between its samples)."""
    from gearfaultgen.measured.readers import read_recording
    from gearfaultgen.measured.tacho import pulse_times

    _, sun, fs = _truth(run_file)
    t = np.arange(sun.size) / fs
    for p in (1, 8):
        f = tmp_path / f"rec{p}.csv"
        export_runs(run_file, f, ExportOptions(pulses_per_rev=p))
        rec = read_recording(f)
        got = pulse_times(rec.data[rec.names.index("tacho")], fs)
        k = np.arange(math.ceil(sun[0] * p / (2 * np.pi)), math.floor(sun[-1] * p / (2 * np.pi)) + 1)
        exact = np.interp(2 * np.pi * k / p, sun, t)
        assert got.size == exact.size
        err = np.abs(got - exact) * fs
        print(f"{p} pulse(s)/rev: edge error max {err.max():.4f} samples")
        assert err.max() < EDGE_TOL_SAMPLES


def test_dataset_runs_one_file_each(tiny_reference, tmp_path, capsys):
    """Every run of a dataset (m/s^2, float32 shards): 9 significant digits give each float32 value back exactly."""
    out = tmp_path / "csv"
    assert main(["export", str(tiny_reference), "--out", str(out), "--run", "1", "--run", "4"]) == 0
    capsys.readouterr()
    m = read_manifest(tiny_reference).set_index("run_id")
    files = sorted(out.iterdir())
    assert [p.name for p in files] == sorted(f"{m.loc[r, 'label_name']}_run{r:06d}.csv" for r in (1, 4))
    for p in files:
        rid = int(p.stem.rsplit("_run", 1)[1])
        truth = read_shard(tiny_reference / m.loc[rid, "shard"]).signals[int(m.loc[rid, "row"])]
        ds = tmp_path / f"ds{rid}"
        import_recordings([str(p)], ds, ImportOptions(label="x", tacho_channel="tacho"))
        row, d = _imported(ds)
        np.testing.assert_array_equal(d.signals[0], truth)
        assert row["input_speed_rpm"] == pytest.approx(m.loc[rid, "input_speed_rpm"], rel=1e-9)
        assert row["load_torque_nm"] == pytest.approx(m.loc[rid, "load_torque_nm"], rel=1e-9)
    # all runs by default
    assert len(export_runs(tiny_reference, tmp_path / "all", ExportOptions())) == len(m)


def _cli_error(capsys, argv):
    code = main(argv)
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1, err
    return err[0]


def test_refusals_are_one_line_and_write_nothing(run_file, tiny_reference, tmp_path, capsys):
    f = tmp_path / "rec.csv"
    assert main(["export", str(run_file), "--out", str(f)]) == 0
    before = f.read_bytes()
    msg = _cli_error(capsys, ["export", str(run_file), "--out", str(f), "--units", "g"])
    assert "exists" in msg and "--overwrite" in msg
    assert f.read_bytes() == before
    assert main(["export", str(run_file), "--out", str(f), "--units", "g", "--overwrite"]) == 0
    assert f.read_bytes() != before
    msg = _cli_error(capsys, ["export", str(run_file), "--out", str(tmp_path / "r.wav")])
    assert "--full-scale" in msg
    msg = _cli_error(capsys, ["export", str(run_file), "--out", str(tmp_path / "r.wav"), "--units", "g",
                              "--full-scale", "1"])
    assert "peaks at" in msg and "--full-scale" in msg
    msg = _cli_error(capsys, ["export", str(run_file), "--out", str(tmp_path / "r.csv"), "--units", "mV"])
    assert "--sensitivity-mv-per-g" in msg
    msg = _cli_error(capsys, ["export", str(tiny_reference), "--out", str(tmp_path / "d"), "--run", "999"])
    assert "999" in msg and "run ids" in msg
    msg = _cli_error(capsys, ["export", str(tiny_reference), "--out", str(tmp_path / "one.csv")])
    assert "--run" in msg
    msg = _cli_error(capsys, ["export", str(run_file), "--out", str(tmp_path / "r.txt")])
    assert "--format" in msg
    # one existing target of several: refused before any file is written
    out = tmp_path / "several"
    out.mkdir()
    (out / "healthy_run000000.csv").write_text("mine\n")
    msg = _cli_error(capsys, ["export", str(tiny_reference), "--out", str(out)])
    assert "healthy_run000000.csv" in msg and "--overwrite" in msg
    assert sorted(p.name for p in out.iterdir()) == ["healthy_run000000.csv"]
    assert (out / "healthy_run000000.csv").read_text() == "mine\n"
    assert not list(tmp_path.glob("r.*"))


def test_an_error_while_writing_leaves_no_file(run_file, tmp_path, monkeypatch):
    """A disk error half-way (here: np.savetxt fails after the preamble and the first block) leaves neither the
    target nor a temporary file."""
    import gearfaultgen.measured.export as export_mod

    calls = {"n": 0}
    real = np.savetxt

    def fail(fh, *args, **kwargs):
        calls["n"] += 1
        real(fh, *args, **kwargs)
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(export_mod.np, "savetxt", fail)
    with pytest.raises(OSError):
        export_runs(run_file, tmp_path / "rec.csv", ExportOptions())
    assert calls["n"] == 1
    assert list(tmp_path.iterdir()) == []


def test_import_refuses_an_option_that_contradicts_the_file(run_file, tmp_path, capsys):
    f = tmp_path / "rec.csv"
    assert main(["export", str(run_file), "--out", str(f)]) == 0
    msg = _cli_error(capsys, ["import", str(f), "--out", str(tmp_path / "ds"), "--label", "h", "--speed-rpm", "1400"])
    assert "--speed-rpm" in msg and "1500" in msg and "1400" in msg
    assert not (tmp_path / "ds").exists()
    assert main(["import", str(f), "--out", str(tmp_path / "ds"), "--label", "h", "--load-nm", "80.00001"]) == 0


def test_preamble_operating_point_lines(tmp_path):
    """Hand-written preambles: only whole `speed` / `torque` statements count (a `Max speed` line is not the
    operating point); without them the point stays unstated."""
    from gearfaultgen.measured.readers import read_recording

    body = "Time (s),acc\n" + "".join(f"{i / 1000:.3f},{0.1 * i:.3f}\n" for i in range(40))
    f = tmp_path / "a.csv"
    f.write_text("Max speed: 3000 rpm\nSpeed = 1200 rpm\nTorque: 55 Nm\n" + body)
    rec = read_recording(f)
    assert (rec.speed_rpm, rec.load_nm) == (1200.0, 55.0)
    f.write_text("Max speed: 3000 rpm\nRated torque: 300 N m\n" + body)
    rec = read_recording(f)
    assert (rec.speed_rpm, rec.load_nm) == (None, None)
