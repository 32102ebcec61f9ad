"""`gearfaultgen simulate CONFIG --out RUN.h5 [--duration S] [--crack-depth-mm Q] [--speed-rpm R] [--load-nm T]
[--set KEY=VALUE ...] [--seed N] [--plot DIR] [--numerics portable|native]`.

``--speed-rpm``, ``--load-nm`` and ``--set`` override the config's keys (``operating.input_speed_rpm``,
``operating.load_torque_nm``, any dotted key; :mod:`gearfaultgen.cli._overrides`). A run whose simulated ADC
saturated gets a one-line warning on stderr with the clipped fraction and the fix. With ``--numerics portable``
(the default) a process without portable numerics runs the same command in a child process that has them
(:mod:`gearfaultgen.numerics`), so the run file is the same on every x86-64 CPU; its ``numerics`` attribute says
which it got.
"""
from __future__ import annotations

import sys

from ._common import add_config_argument, nonnegative_int, number
from ._overrides import add_set_argument, apply_overrides, parse_sets


def add_arguments(parser) -> None:
    add_config_argument(parser)
    parser.add_argument("--out", required=True, metavar="RUN.h5", help="output HDF5 file")
    parser.add_argument("--duration", type=float, default=None, metavar="S",
                        help="recorded duration in s (default: the config's solver.duration_s)")
    parser.add_argument("--crack-depth-mm", type=float, default=None, metavar="Q",
                        help="crack depth in mm at the config's fault location (0 = healthy)")
    parser.add_argument("--speed-rpm", type=number, default=None, metavar="R",
                        help="input (sun) shaft speed, rpm (the config's operating.input_speed_rpm)")
    parser.add_argument("--load-nm", type=number, default=None, metavar="T",
                        help="load torque on the carrier, N m (the config's operating.load_torque_nm)")
    add_set_argument(parser)
    parser.add_argument("--seed", type=nonnegative_int, default=0, help="seed of the measurement noise (default 0)")
    parser.add_argument("--plot", default=None, metavar="DIR", help="write figures of the run into DIR")
    from ..generation.budget import MAX_RUN_DURATION_S

    parser.add_argument("--max-duration", type=float, default=MAX_RUN_DURATION_S, metavar="S",
                        help=f"refuse a run longer than S seconds (default {MAX_RUN_DURATION_S:g})")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    from ..numerics import MODES, PORTABLE_LEVEL

    parser.add_argument("--numerics", choices=MODES, default="portable",
                        help=f"portable (default): the same bits on every x86-64 CPU from {PORTABLE_LEVEL} up (the "
                             "run is computed in a process started with pinned SIMD, BLAS, libm and numba targets); "
                             "native: this CPU's fastest kernels (`gearfaultgen numerics`)")


def needs_portable_numerics(args) -> bool:
    """The run file is data: computed with portable numerics unless ``--numerics native`` (``cli.main``)."""
    return args.numerics == "portable"


def run(args) -> int:
    from pathlib import Path

    from ..config import load_config
    from ..simulation import describe, simulate_to_hdf5, with_crack_depth

    out = Path(args.out)
    if out.is_dir():
        raise IsADirectoryError(f"`--out` {args.out!r} is a directory; give a file name like run.h5")
    if out.suffix not in (".h5", ".hdf5"):
        raise ValueError(f"`--out` must end in .h5 or .hdf5, got {args.out!r}")
    cfg = load_config(args.config)
    cfg = apply_overrides(cfg, parse_sets(args.set),
                          {"operating.input_speed_rpm": ("--speed-rpm", args.speed_rpm),
                           "operating.load_torque_nm": ("--load-nm", args.load_nm)})
    if args.duration is not None and not args.duration > 0:
        raise ValueError(f"`--duration` must be > 0 s, got {args.duration!r}")
    if not args.max_duration > 0:
        raise ValueError(f"`--max-duration` must be > 0 s, got {args.max_duration!r}")
    duration = cfg.solver.duration_s if args.duration is None else args.duration
    if not duration <= args.max_duration:
        which = "`--duration`" if args.duration is not None else "the config's `solver.duration_s`"
        raise ValueError(f"{which} = {duration:g} s is above the per-run cap of {args.max_duration:g} s; shorten "
                         "the run or raise the cap (--max-duration S)")
    if args.crack_depth_mm is not None:
        cfg = with_crack_depth(cfg, args.crack_depth_mm)
    # the dynamics are streamed into /dynamics of the (temporary, then renamed) file as they are computed
    result = simulate_to_hdf5(cfg, out, seed=args.seed, duration_s=args.duration, progress=not args.quiet)
    path = out
    if args.plot:
        import dataclasses

        import h5py

        from ..dynamics import DynamicsResult
        from ..plotting.run import plot_run

        with h5py.File(path, "r") as f:
            result = dataclasses.replace(result, dynamics=DynamicsResult.from_hdf5(f["dynamics"]))

        for p in plot_run(result, args.plot):
            print(f"wrote {p}")
    print(f"wrote {path}: {describe(result)}")
    warn_on_clipping(result.sensor, cfg)
    return 0


def warn_on_clipping(sensor, cfg) -> None:
    """One line on stderr when the simulated ADC saturated (as `generate` warns), with a sensitivity that fits."""
    fraction = float(getattr(sensor, "clipped_fraction", 0.0))
    if not fraction > 0:
        return
    import numpy as np

    hint = ""
    peak_g = float(np.max(np.abs(sensor.clean))) / 9.80665 if sensor.clean is not None else 0.0
    from .._config_sensor import MV_PER_G

    sens = float(cfg.sensor.sensitivity_v_per_m_s2) / MV_PER_G
    if peak_g > 0:
        fit = cfg.sensor.adc_range_v * 1000.0 / peak_g / 1.25  # mV/g with 25 % headroom over the clean peak
        nice = [m * 10.0 ** e for e in range(-3, 5) for m in (1.0, 2.0, 5.0) if m * 10.0 ** e <= fit]
        if nice and nice[-1] < sens:
            hint = (f"; the clean signal peaks at {peak_g:.3g} g, so e.g. --set sensor.sensitivity_mv_per_g="
                    f"{nice[-1]:g}")
    print(f"warning: the ADC clipped {100 * fraction:.3g} % of the samples (/sensor attribute clipped_fraction): "
          f"lower `sensor.sensitivity_mv_per_g` (now {sens:g} mV/g{hint}) or raise `sensor.adc.range_v` "
          f"(now {cfg.sensor.adc_range_v:g} V) for undistorted data", file=sys.stderr)
