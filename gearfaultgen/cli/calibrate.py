"""`gearfaultgen calibrate CONFIG RECORDING --out CALIBRATED.toml`: fit the simulator to a healthy recording.

Fits the transmission-error level (``mesh.accuracy_grade``) and a rig background floor
(``sensor.background.floor_m_s2_per_rthz``) so that the simulated carrier order spectrum (mesh harmonics,
planet-pass sidebands, the floor between the lines) matches the recording's; reports the match per band and
what is not identifiable (:mod:`gearfaultgen.calibration._fit`, ``docs/measured-data.md``). RECORDING is a
dataset folder (``gearfaultgen import``; ``--run`` picks a run) or a shard file. The calibrated config can be a
recipe's ``base``.

The simulations and the calibrated config take the recording's operating point: ``--speed-rpm`` / ``--load-nm``
(or ``--set operating.input_speed_rpm=...``) when given, else what its import stated (manifest
``input_speed_rpm`` / ``load_torque_nm``), else the tachometer's mean input speed and the config's load (said in
a note). ``--set KEY=VALUE`` changes other config keys first (e.g. the rig's accelerometer sensitivity).
"""
from __future__ import annotations

__all__ = ["add_arguments", "run"]


def _grades(text: str) -> tuple[int, ...]:
    import argparse

    try:
        if "-" in text:
            lo, hi = (int(v) for v in text.split("-", 1))
            out = tuple(range(lo, hi + 1))
        else:
            out = tuple(int(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be LOW-HIGH or a comma list of integers, got {text!r}") from None
    if not out or min(out) < 1 or max(out) > 11:
        raise argparse.ArgumentTypeError(f"ISO 1328-1 grades are 1 to 11, got {text!r}")
    return out


def add_arguments(parser) -> None:
    from ._common import add_config_argument, nonnegative_int, number, positive_int

    add_config_argument(parser)
    parser.add_argument("recording", metavar="RECORDING", help="an imported dataset folder or a shard file")
    parser.add_argument("--out", metavar="CALIBRATED.toml", required=True, help="the calibrated config")
    parser.add_argument("--run", type=nonnegative_int, default=None, help="run id in RECORDING (default: first)")
    parser.add_argument("--channel", type=nonnegative_int, default=0, help="vibration channel (default 0)")
    parser.add_argument("--grades", type=_grades, default=None, metavar="LO-HI",
                        help="accuracy grades searched (default: the config's +-2)")
    parser.add_argument("--seeds", type=positive_int, default=3,
                        help="simulations per grade (the TE phases are random; default 3)")
    parser.add_argument("--revolutions", type=float, default=8.0,
                        help="carrier revolutions simulated per run (default 8, at most the recording's)")
    parser.add_argument("--harmonics", type=positive_int, default=3, help="mesh harmonics compared (default 3)")
    parser.add_argument("--json", action="store_true", help="print the report as JSON")
    parser.add_argument("--plot", metavar="FILE", default=None, help="figure of both order spectra (png, pdf, svg)")
    parser.add_argument("--speed-rpm", type=number, default=None, metavar="R",
                        help="input speed of the recording (default: its import's input_speed_rpm, else the "
                             "tachometer's mean speed)")
    parser.add_argument("--load-nm", type=number, default=None, metavar="T",
                        help="load torque of the recording (default: its import's load_torque_nm, else the config's)")
    from ._overrides import add_set_argument

    add_set_argument(parser)


def _operating_point(config, rec, args, sets) -> tuple[object, dict]:
    """The config at the recording's operating point, and where each value came from."""
    import math

    from ._overrides import apply_overrides

    keys = {"operating.input_speed_rpm": ("--speed-rpm", args.speed_rpm, rec.speed_rpm, "input_speed_rpm"),
            "operating.load_torque_nm": ("--load-nm", args.load_nm, rec.load_nm, "load_torque_nm")}
    named, source = {}, {}
    for key, (flag, given, stated, column) in keys.items():
        if given is not None:
            named[key], source[key] = (flag, given), flag
        elif key in sets:
            source[key] = f"--set {key}"
        elif stated is not None:
            named[key], source[key] = (flag, stated), f"import metadata {column}"
    speed_key = "operating.input_speed_rpm"
    if speed_key not in source:
        g = config.geometry
        ratio = (g.teeth_sun + g.teeth_ring) / g.teeth_sun
        a = rec.carrier_angle_rad
        rpm = (a[-1] - a[0]) / (2 * math.pi) * ratio / ((a.size - 1) / rec.fs_hz) * 60.0
        named[speed_key] = ("--speed-rpm", float(f"{rpm:.6g}"))
        source[speed_key] = "the tachometer's mean speed: no input_speed_rpm in the import metadata"
    config = apply_overrides(config, sets, named)
    if "operating.load_torque_nm" not in source:
        source["operating.load_torque_nm"] = ("the config: no load_torque_nm in the import metadata; pass "
                                              "--load-nm")
    point = {"input_speed_rpm": config.operating.input_speed_hz * 60.0,
             "load_torque_nm": config.operating.load_torque_n_m,
             "source": {k.split(".")[1]: v for k, v in source.items()}}
    return config, point


def run(args) -> int:
    from .. import load_config
    from ..calibration import calibrate, load_recording
    from ..io.atomic import atomic_write_text
    from ._common import print_json
    from ._overrides import parse_sets

    sets = parse_sets(args.set)
    config = load_config(args.config)
    g = config.geometry
    if g is None:
        raise ValueError(f"{args.config}: calibration needs a config with a [gearbox] section (tooth counts)")
    ratio = (g.teeth_sun + g.teeth_ring) / g.teeth_sun
    rec = load_recording(args.recording, run=args.run, channel=args.channel, ratio=ratio)
    config, point = _operating_point(config, rec, args, sets)
    res = calibrate(config, rec, grades=args.grades, seeds=args.seeds, revolutions=args.revolutions,
                    harmonics=args.harmonics, channel=0)
    where = point["source"]
    said = (f"operating point {point['input_speed_rpm']:.6g} rpm (from {where['input_speed_rpm']}), "
            f"{point['load_torque_nm']:.6g} N m (from {where['load_torque_nm']})")
    header = ["# calibrated by `gearfaultgen calibrate` to " + rec.source, "# " + said,
              *[f"# fitted: {k} = {v!r}" for k, v in res.fitted.items()],
              *[f"# not identified: {k}: {v}" for k, v in res.not_identified.items()], ""]
    atomic_write_text(args.out, "\n".join(header) + res.config.to_toml())
    if args.plot:
        from ..plotting.calibration import plot_calibration

        plot_calibration(res, args.plot)
    if args.json:
        print_json({**res.report(), "operating_point": point})
        return 0
    print(f"calibrated {args.config} to {rec.source}: {res.simulations} simulations in {res.runtime_s:.1f} s")
    print(f"  {said}")
    for k, v in res.fitted.items():
        print(f"  fitted {k} = {v:.4g} (nominal {res.nominal.get(k)!r})")
    for k, v in res.not_identified.items():
        print(f"  not identified {k}: {v}")
    print(f"  {'band':34s} {'measured dB':>12s} {'simulated dB':>13s} {'error dB':>9s}")
    for b in res.bands:
        print(f"  {b['band']:34s} {b['measured_db']:12.1f} {b['simulated_db']:13.1f} {b['error_db']:+9.1f}")
    for note in res.notes:
        print(f"  note: {note}")
    print(f"wrote {args.out}")
    return 0
