"""`gearfaultgen export RUN_OR_DATASET --out PATH [--format csv|wav|mat]`: simulated runs as a DAQ writes them.

A run file (``gearfaultgen simulate --out RUN.h5``) or the runs of a dataset folder (``--run ID``, repeatable;
default all, one file per run) become CSV, WAV or MAT recordings that ``gearfaultgen import`` reads back:
acceleration channels in ``--units``, a time column (CSV), a tachometer pulse channel built from the stored
input shaft angle, and the sample rate and operating point in the preamble (CSV) or variables (MAT). Formats,
precision and the pulse shape: :mod:`gearfaultgen.measured.export` and ``docs/measured-data.md``.
"""
from __future__ import annotations

__all__ = ["add_arguments", "run"]


def add_arguments(parser) -> None:
    from ._common import nonnegative_int, number, positive_int

    parser.add_argument("source", metavar="RUN_OR_DATASET",
                        help="a run file (`gearfaultgen simulate --out RUN.h5`) or a dataset folder")
    parser.add_argument("--out", metavar="PATH", required=True,
                        help="output file (one run), or a folder (one file per run: LABEL_runRUNID.EXT)")
    parser.add_argument("--format", choices=("csv", "wav", "mat"), default=None,
                        help="file format (default: from the --out extension; csv for a folder)")
    parser.add_argument("--run", type=nonnegative_int, action="append", default=None, metavar="ID",
                        help="dataset folder: export this run id (repeatable; default: every run)")
    parser.add_argument("--units", choices=("m/s2", "g", "mV"), default="m/s2",
                        help="unit of the acceleration channels (default m/s2)")
    parser.add_argument("--sensitivity-mv-per-g", type=number, default=None, metavar="S",
                        help="accelerometer sensitivity, with --units mV")
    parser.add_argument("--pulses-per-rev", type=positive_int, default=1, metavar="P",
                        help="tacho pulses per input shaft revolution (default 1)")
    parser.add_argument("--no-tacho", action="store_true", help="no tachometer channel")
    parser.add_argument("--full-scale", type=number, default=None, metavar="X",
                        help="WAV: the value (in --units) of digital full scale (required with --format wav)")
    parser.add_argument("--bits", type=int, choices=(16, 32), default=32, help="WAV: PCM bits (default 32)")
    parser.add_argument("--overwrite", action="store_true", help="replace existing output files")


def run(args) -> int:
    from pathlib import Path

    from ..measured.export import ExportOptions, export_runs, import_command

    fmt = args.format
    if fmt is None:  # from the file's extension; a folder (no extension) gets CSV files
        out = Path(args.out)
        suffix = out.suffix.lower().lstrip(".")
        if suffix in ("csv", "wav", "mat"):
            fmt = suffix
        elif not suffix or out.is_dir():
            fmt = "csv"
        else:
            raise ValueError(f"`--out` {args.out!r} has no .csv, .wav or .mat extension; pass --format csv|wav|mat")
    opts = ExportOptions(format=fmt, units=args.units, sensitivity_mv_per_g=args.sensitivity_mv_per_g,
                         pulses_per_rev=args.pulses_per_rev, tacho=not args.no_tacho, full_scale=args.full_scale,
                         bits=args.bits, overwrite=args.overwrite)
    written = export_runs(args.source, args.out, opts, run_ids=args.run)
    for path, r in written:
        n_ch, n = r.signals.shape
        tacho = ", tacho" if opts.tacho and r.has_tacho else ", no tacho (input angle not known)" if opts.tacho else ""
        point = ", ".join(v for v in (f"{r.speed_rpm:.6g} rpm" if r.speed_rpm is not None else "",
                                      f"{r.load_nm:.6g} N m" if r.load_nm is not None else "") if v)
        print(f"wrote {path}: {n_ch} channel(s) in {args.units}{tacho}, {n} samples at {r.fs_hz:g} Hz"
              f"{', ' + point if point else ''}")
    if written:
        print(f"read back with: {import_command(written[0][0], written[0][1], opts)}")
    return 0
