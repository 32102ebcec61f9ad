"""Simulated runs written as a data-acquisition system writes a recording (``gearfaultgen export``).

The inverse of :mod:`gearfaultgen.measured.importer`: a run file (``gearfaultgen simulate --out RUN.h5``) or the
runs of a dataset folder become CSV, WAV or MAT files that ``gearfaultgen import`` reads back
(``docs/measured-data.md``):

- **Acceleration channels** ``accel_0``, ``accel_1``, ... (one per sensor), in ``units``: ``m/s2``, ``g``
  (divided by 9.80665) or ``mV`` (``g`` times the sensitivity in mV/g), the conversions of
  :mod:`gearfaultgen.measured.units` reversed.
- **Tachometer** ``tacho``: a 0-5 V pulse train built from the stored input (sun) shaft angle, ``pulses_per_rev``
  rising edges per revolution, the first at angle 0 (then ``2 pi k / P``), high for half a pulse period. The
  edges are ``tanh`` steps with a time constant of :data:`EDGE_SAMPLES` samples (an analog front end's finite
  rise time), so the importer's mid-level crossing places them to a small fraction of a sample. A run without
  a known input angle (NaN: an import without tacho) gets no tacho channel.
- **Sample rate and operating point**: CSV preamble lines ``Sample rate: 20480 Hz``, ``Input speed: 1500 rpm``,
  ``Load torque: 80 N m`` (and a time column ``Time (s)``); MAT scalars ``fs``, ``input_speed_rpm``,
  ``load_torque_nm`` (and a vector ``t``); WAV keeps the sample rate in its header only (the operating point
  and the full scale are then stated at import: ``--speed-rpm``, ``--load-nm``, ``--full-scale``).

Formats and their precision (the round trip, ``tests/datasets/test_export.py``):

- ``csv``: comma-separated, 9 significant digits per value (a float32 value survives exactly; the relative
  error is below 5e-9 of a float64 one).
- ``wav``: integer PCM, 16 or 32 bits; ``full_scale`` is the value (in ``units``) of digital full scale, so
  the error is half a step, ``full_scale / 2^bits``. A peak above full scale is refused (a DAQ would clip).
  The tacho is the last channel, its 5 V pulses at half of full scale.
- ``mat``: :func:`scipy.io.savemat` (v5), float64 vectors, exact.

Each file is written atomically (a temporary name, renamed when complete); an existing file is refused unless
``overwrite``. Exporting several runs checks every target before the first is written, and an error removes
the files this call created.
"""
from __future__ import annotations

import math
import os
import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .._validation import ConfigError
from .units import STANDARD_GRAVITY, check_units

__all__ = ["EDGE_SAMPLES", "FORMATS", "ExportOptions", "RunSignals", "export_runs", "export_signals",
           "import_command", "read_runs", "tacho_pulses"]

FORMATS = ("csv", "wav", "mat")
_EXTENSIONS = {"csv": ".csv", "wav": ".wav", "mat": ".mat"}
_FILE_SUFFIXES = (".csv", ".tsv", ".txt", ".dat", ".asc", ".wav", ".mat", ".h5", ".hdf5")
#: Time constant of the tacho pulse edges, samples (10-90 % rise in about 2.2 time constants).
EDGE_SAMPLES = 2.0
TACHO_HIGH_V = 5.0
TACHO = "tacho"


@dataclass(frozen=True)
class RunSignals:
    """One run to export, SI units.

    ``signals`` (channels, samples) m/s^2; ``sun_angle_rad`` (samples,) the unwrapped input shaft angle (None or
    NaN: not known); ``speed_rpm`` / ``load_nm`` the operating point (None: not known); ``source`` names the run.
    """

    signals: np.ndarray
    fs_hz: float
    sun_angle_rad: np.ndarray | None
    speed_rpm: float | None
    load_nm: float | None
    source: str
    run_id: int | None = None
    label: str | None = None

    @property
    def has_tacho(self) -> bool:
        return self.sun_angle_rad is not None and bool(np.all(np.isfinite(self.sun_angle_rad)))


@dataclass(frozen=True)
class ExportOptions:
    """What ``gearfaultgen export`` was told (its ``--help``)."""

    format: str = "csv"
    units: str = "m/s2"
    sensitivity_mv_per_g: float | None = None
    pulses_per_rev: int = 1
    tacho: bool = True
    full_scale: float | None = None
    bits: int = 32
    overwrite: bool = False


def _number(v) -> float | None:
    try:
        x = float(np.asarray(v).reshape(()))
    except (TypeError, ValueError):
        return None
    return x if math.isfinite(x) else None


# ------------------------------------------------------------------------------------------- read
def _read_run_file(path: Path) -> RunSignals:
    import h5py

    with h5py.File(path, "r") as f:
        s = f["sensor"]
        x = np.asarray(s["acceleration"][()], dtype=np.float64)
        sun = np.asarray(s["tachometer/sun_angle_rad"][()], dtype=np.float64) if "tachometer/sun_angle_rad" in s \
            else None
        return RunSignals(x, float(s.attrs["fs_hz"]), sun, _number(f.attrs.get("operating.input_speed_rpm")),
                          _number(f.attrs.get("operating.load_torque_nm")), str(path))


def _read_dataset(folder: Path, run_ids: Sequence[int] | None) -> list[RunSignals]:
    from ..io import read_manifest
    from ..io.shards import read_shard

    m = read_manifest(folder)
    ids = [int(r) for r in m["run_id"]]
    if run_ids:
        missing = [r for r in run_ids if r not in ids]
        if missing:
            raise ConfigError(f"`--run` {missing[0]}: no such run in {folder} (run ids {min(ids)}..{max(ids)}, "
                              f"{len(ids)} runs); pass run ids of its manifest.csv")
        m = m.set_index("run_id").loc[list(dict.fromkeys(run_ids))].reset_index()
    out, cache = [], {}
    for r in m.to_dict("records"):
        shard = str(r["shard"])
        if shard not in cache:
            cache = {shard: read_shard(folder / shard)}  # keep one shard in memory at a time
        d = cache[shard]
        i = int(r["row"])
        out.append(RunSignals(np.asarray(d.signals[i], dtype=np.float64), float(d.attrs["fs_hz"]),
                              np.asarray(d.tachometer[i, 0], dtype=np.float64), _number(r.get("input_speed_rpm")),
                              _number(r.get("load_torque_nm")), f"{folder} run {int(r['run_id'])}",
                              int(r["run_id"]), str(r["label_name"])))
    return out


def read_runs(path: str | os.PathLike, run_ids: Sequence[int] | None = None) -> list[RunSignals]:
    """The runs of a run file (``simulate --out RUN.h5``) or of a dataset folder (``run_ids``: those, else all)."""
    path = Path(path)
    if path.is_dir():
        if not (path / "manifest.csv").is_file():
            raise ConfigError(f"{path}: a folder without manifest.csv; give a dataset folder (`gearfaultgen generate` "
                              "or `import`) or a run file (`gearfaultgen simulate --out RUN.h5`)")
        return _read_dataset(path, run_ids)
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no such run file or dataset folder")
    import h5py

    try:
        with h5py.File(path, "r") as f:
            is_run = "sensor" in f and "acceleration" in f["sensor"]
    except OSError:
        is_run = False
    if not is_run:
        raise ConfigError(f"{path}: not a run file (no /sensor/acceleration); give a file written by `gearfaultgen "
                          "simulate --out RUN.h5` or a dataset folder")
    if run_ids:
        raise ConfigError(f"`--run` selects runs of a dataset folder; {path} is a single run file, drop --run")
    return [_read_run_file(path)]


# ------------------------------------------------------------------------------------------ build
def tacho_pulses(sun_angle_rad: np.ndarray, fs_hz: float, pulses_per_rev: int = 1) -> np.ndarray:
    """A 0-5 V pulse train of ``pulses_per_rev`` pulses per revolution of the shaft whose unwrapped angle is
    ``sun_angle_rad``: rising edges where the angle passes ``2 pi k / P``, falling edges half a pulse period
    later, each a ``tanh`` step of time constant :data:`EDGE_SAMPLES` samples at the mean speed."""
    theta = np.asarray(sun_angle_rad, dtype=np.float64)
    u = pulses_per_rev * theta / (2.0 * np.pi)  # pulse periods
    span = abs(u[-1] - u[0]) if u.size > 1 else 0.0
    rate = span / (u.size - 1) if u.size > 1 else 0.0  # pulse periods per sample
    w = max(EDGE_SAMPLES * rate, 1e-9)
    frac = u - np.floor(u)
    rise = np.where(frac < 0.75, frac, frac - 1.0)  # signed distance to the nearest rising edge
    fall = frac - 0.5  # ... to the falling edge
    level = np.where(np.abs(rise) < np.abs(fall), 0.5 * (1.0 + np.tanh(rise / w)), 0.5 * (1.0 - np.tanh(fall / w)))
    return TACHO_HIGH_V * level


def _check_options(o: ExportOptions) -> None:
    if o.format not in FORMATS:
        raise ConfigError(f"`--format` must be one of {list(FORMATS)}, got {o.format!r}")
    check_units(o.units, o.sensitivity_mv_per_g)
    if isinstance(o.pulses_per_rev, bool) or not isinstance(o.pulses_per_rev, int) or o.pulses_per_rev < 1:
        raise ConfigError(f"`--pulses-per-rev` must be an integer >= 1, got {o.pulses_per_rev!r}")
    if o.format == "wav":
        if o.full_scale is None:
            raise ConfigError(f"`--format wav` needs `--full-scale X`, the value in --units ({o.units}) of digital "
                              "full scale (WAV holds no unit)")
        if not math.isfinite(o.full_scale) or o.full_scale <= 0:
            raise ConfigError(f"`--full-scale` must be a finite number > 0, got {o.full_scale!r}")
        if o.bits not in (16, 32):
            raise ConfigError(f"`--bits` must be 16 or 32 (integer PCM), got {o.bits!r}")
    elif o.full_scale is not None:
        raise ConfigError(f"`--full-scale` applies to `--format wav` only; drop it for {o.format}")


def _in_units(x: np.ndarray, o: ExportOptions) -> np.ndarray:
    if o.units == "m/s2":
        return x
    g = x / STANDARD_GRAVITY
    return g if o.units == "g" else g * float(o.sensitivity_mv_per_g)


_UNIT_LABEL = {"m/s2": "m/s^2", "g": "g", "mV": "mV"}


def _preamble(run: RunSignals, o: ExportOptions, tacho: bool) -> list[str]:
    lines = [f"Sample rate: {run.fs_hz:.10g} Hz"]  # first: the importer takes the first rate it finds
    if run.speed_rpm is not None:
        lines.append(f"Input speed: {run.speed_rpm:.10g} rpm")
    if run.load_nm is not None:
        lines.append(f"Load torque: {run.load_nm:.10g} N m")
    unit = _UNIT_LABEL[o.units] + (f" ({o.sensitivity_mv_per_g:g} mV/g)" if o.units == "mV" else "")
    lines.append(f"Acceleration unit: {unit}")
    if tacho:
        lines.append(f"Tacho: {TACHO_HIGH_V:g} V pulses; {o.pulses_per_rev} per input shaft revolution; "
                     "first rising edge at angle 0")
    if run.label:
        lines.append(f"Class: {run.label}")
    lines.append(f"Source: gearfaultgen export of {run.source}")
    return [ln.replace(",", ";") for ln in lines]  # a comma would make a preamble line look like a table row


def _write_csv(fh, run: RunSignals, x: np.ndarray, tacho: np.ndarray | None, o: ExportOptions) -> None:
    n_ch, n = x.shape
    names = ["Time (s)"] + [f"accel_{k}" for k in range(n_ch)] + ([TACHO] if tacho is not None else [])
    fh.write("\n".join(_preamble(run, o, tacho is not None)) + "\n")
    fh.write(",".join(names) + "\n")
    t = np.arange(n) / run.fs_hz
    cols = [t, *x] + ([tacho] if tacho is not None else [])
    fmt = ",".join(["%.10g"] + ["%.9g"] * n_ch + (["%.6g"] if tacho is not None else []))
    block = 65536
    for a in range(0, n, block):
        np.savetxt(fh, np.column_stack([c[a:a + block] for c in cols]), fmt=fmt)


def _pcm(v: np.ndarray, bits: int) -> np.ndarray:
    top = 2 ** (bits - 1)
    q = np.clip(np.round(v * top), -top, top - 1)
    return q.astype(np.int16 if bits == 16 else np.int32)


def _write_wav(fh, run: RunSignals, x: np.ndarray, tacho: np.ndarray | None, o: ExportOptions) -> None:
    import scipy.io.wavfile

    peak = float(np.max(np.abs(x))) if x.size else 0.0
    if peak > o.full_scale:
        raise ConfigError(f"{run.source}: the signal peaks at {peak:.4g} {o.units}, above `--full-scale` "
                          f"{o.full_scale:g}; raise --full-scale (e.g. {_nice_above(peak):g}) or a DAQ would clip")
    if not float(run.fs_hz).is_integer():
        raise ConfigError(f"{run.source}: sample rate {run.fs_hz:g} Hz is not a whole number of Hz, which WAV "
                          "headers need; export as csv or mat")
    rows = [_pcm(c / o.full_scale, o.bits) for c in x]
    if tacho is not None:
        rows.append(_pcm(0.5 * tacho / TACHO_HIGH_V, o.bits))  # 0 .. half of digital full scale
    scipy.io.wavfile.write(fh, int(run.fs_hz), np.stack(rows, axis=1))


def _write_mat(fh, run: RunSignals, x: np.ndarray, tacho: np.ndarray | None, o: ExportOptions) -> None:
    import scipy.io

    data = {"fs": float(run.fs_hz), "t": np.arange(x.shape[1]) / run.fs_hz, "units": _UNIT_LABEL[o.units]}
    for k, c in enumerate(x):
        data[f"accel_{k}"] = np.asarray(c, dtype=np.float64)
    if tacho is not None:
        data[TACHO] = tacho
    if run.speed_rpm is not None:
        data["input_speed_rpm"] = float(run.speed_rpm)
    if run.load_nm is not None:
        data["load_torque_nm"] = float(run.load_nm)
    if o.units == "mV":
        data["sensitivity_mv_per_g"] = float(o.sensitivity_mv_per_g)
    scipy.io.savemat(fh, data, oned_as="column")


def _nice_above(v: float) -> float:
    """The smallest of 1, 2, 5 times a power of ten that is >= v."""
    if v <= 0:
        return 1.0
    e = math.floor(math.log10(v))
    for m in (1.0, 2.0, 5.0, 10.0):
        if m * 10.0 ** e >= v:
            return m * 10.0 ** e
    return 10.0 ** (e + 1)  # pragma: no cover


def export_signals(run: RunSignals, path: str | os.PathLike, options: ExportOptions) -> Path:
    """Write one run to ``path`` in ``options.format`` (atomically; an existing file needs ``overwrite``)."""
    from ..io.atomic import atomic_path

    o = options
    _check_options(o)
    path = Path(path)
    if path.exists() and not o.overwrite:
        raise FileExistsError(f"`--out` {str(path)!r} exists; pass --overwrite to replace it")
    if path.is_dir():
        raise IsADirectoryError(f"`--out` {str(path)!r} is a folder; give a file name")
    x = _in_units(np.asarray(run.signals, dtype=np.float64), o)
    tacho = None
    if o.tacho and run.has_tacho:
        u = o.pulses_per_rev * np.asarray(run.sun_angle_rad) / (2 * np.pi)
        if u.size < 2 or math.floor(max(u[0], u[-1])) - math.ceil(min(u[0], u[-1])) + 1 < 2:
            raise ConfigError(f"{run.source}: fewer than 2 tacho pulses in the record (the shaft turns too little); "
                              "export a longer run, raise --pulses-per-rev, or pass --no-tacho")
        tacho = tacho_pulses(run.sun_angle_rad, run.fs_hz, o.pulses_per_rev)
    writer = {"csv": _write_csv, "wav": _write_wav, "mat": _write_mat}[o.format]
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(path) as tmp:
        if o.format == "csv":
            with open(tmp, "w", encoding="utf-8", newline="\n") as fh:
                writer(fh, run, x, tacho, o)
        else:
            with open(tmp, "wb") as fh:
                writer(fh, run, x, tacho, o)
    return path


def _safe(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.+-]+", "_", name).strip("_") or "run"


def _targets(runs: list[RunSignals], out: Path, fmt: str) -> list[Path]:
    ext = _EXTENSIONS[fmt]
    if out.suffix.lower() == ext:
        if len(runs) != 1:
            raise ConfigError(f"`--out` {str(out)!r} is one file but {len(runs)} runs are selected; give a folder "
                              "(one file per run) or select one run with --run ID")
        return [out]
    if out.suffix.lower() in _FILE_SUFFIXES:
        raise ConfigError(f"`--out` {str(out)!r} does not end in {ext}, the extension of --format {fmt}; give "
                          f"FILE{ext}, a folder, or the matching --format")
    if out.exists() and not out.is_dir():
        raise ConfigError(f"`--out` {str(out)!r} is neither a {ext} file name nor a folder; give FILE{ext} or a "
                          "folder")
    return [out / (f"{_safe(r.label or 'run')}_run{r.run_id:06d}{ext}" if r.run_id is not None
                   else Path(r.source).stem + ext) for r in runs]


def export_runs(source: str | os.PathLike, out: str | os.PathLike, options: ExportOptions,
                run_ids: Sequence[int] | None = None) -> list[tuple[Path, RunSignals]]:
    """Export the runs of ``source`` (a run file or a dataset folder, see :func:`read_runs`) to ``out``: a file
    (one run) or a folder (one file per run, ``LABEL_runRUNID.EXT``). Returns (path, run) per file written.

    Raises ``ConfigError`` (bad options or input, nothing written), ``FileExistsError`` (a target exists and
    ``overwrite`` is off, nothing written) or ``OSError`` (writing failed: the files of this call are removed).
    """
    o = options
    _check_options(o)
    out = Path(out)
    runs = read_runs(source, run_ids)
    targets = _targets(runs, out, o.format)
    if not o.overwrite:
        for p in targets:
            if p.exists():
                raise FileExistsError(f"`--out`: {str(p)!r} exists; pass --overwrite to replace it")
    written: list[tuple[Path, RunSignals]] = []
    created: list[Path] = []
    try:
        for p, r in zip(targets, runs):
            existed = p.exists()
            export_signals(r, p, o)
            written.append((p, r))
            if not existed:
                created.append(p)
    except BaseException:
        for p in created:
            p.unlink(missing_ok=True)
        raise
    return written


def import_command(path: Path, run: RunSignals, o: ExportOptions) -> str:
    """The ``gearfaultgen import`` command that reads ``path`` back (the label and folder are placeholders)."""
    parts = ["gearfaultgen import", str(path), "--out DIR --label LABEL", f"--units {o.units}"]
    if o.units == "mV":
        parts.append(f"--sensitivity-mv-per-g {o.sensitivity_mv_per_g:g}")
    if o.format == "wav":
        parts.append(f"--full-scale {o.full_scale:g}")
    if o.tacho and run.has_tacho:
        ch = f"ch{run.signals.shape[0]}" if o.format == "wav" else TACHO
        parts.append(f"--tacho-channel {ch}")
        if o.pulses_per_rev != 1:
            parts.append(f"--pulses-per-rev {o.pulses_per_rev}")
    if o.format == "wav":  # the header holds the sample rate only
        if run.speed_rpm is not None:
            parts.append(f"--speed-rpm {run.speed_rpm:.10g}")
        if run.load_nm is not None:
            parts.append(f"--load-nm {run.load_nm:.10g}")
    return " ".join(parts)
