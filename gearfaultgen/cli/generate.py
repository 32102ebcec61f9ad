"""`gearfaultgen generate RECIPE.toml --out DIR [--jobs N] [--backend NAME] [--scheduler ADDR] [--overwrite]`.

Builds (or resumes) the dataset of a recipe: shards, manifest with splits, checksums and data card. The
``--backend`` choices are the registry :data:`gearfaultgen.generation.backends.BACKENDS` (loky, dask).
"""
from __future__ import annotations

import sys

from ._common import positive_int

__all__ = ["add_arguments", "run"]


def add_arguments(parser) -> None:
    parser.add_argument("recipe", metavar="RECIPE", help="a dataset recipe TOML (see datasets/README.md)")
    parser.add_argument("--out", required=True, metavar="DIR", help="dataset folder (created; re-running resumes)")
    parser.add_argument("--jobs", type=positive_int, default=2, metavar="N", help="worker processes (default 2)")
    from ..generation.backends import BACKENDS  # light: no joblib, no dask

    parser.add_argument("--backend", choices=tuple(BACKENDS), default="loky",
                        help="; ".join(f"{name}: {cls.help}" for name, cls in BACKENDS.items()))
    users = " or ".join(name for name, cls in BACKENDS.items() if cls.uses_scheduler)
    parser.add_argument("--scheduler", metavar="ADDR", default=None,
                        help=f"scheduler address (tcp://host:8786) for --backend {users}; without one, dask "
                             "starts a LocalCluster on 127.0.0.1")
    parser.add_argument("--overwrite", action="store_true",
                        help="replace a dataset of another recipe in DIR")
    parser.add_argument("--max-bytes", default=None, metavar="SIZE",
                        help="refuse a dataset estimated above SIZE (20G, 500M or bytes); the free disk space is "
                             "always a cap")
    from ..generation.budget import MAX_RUN_DURATION_S

    parser.add_argument("--max-duration", type=float, default=MAX_RUN_DURATION_S, metavar="S",
                        help=f"refuse runs longer than S seconds (default {MAX_RUN_DURATION_S:g})")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    from ..numerics import MODES, PORTABLE_LEVEL

    parser.add_argument("--numerics", choices=MODES, default="portable",
                        help=f"portable (default): the same bits on every x86-64 CPU from {PORTABLE_LEVEL} up "
                             "(workers started with pinned SIMD, BLAS, libm and numba targets); native: this CPU's "
                             "fastest kernels (`gearfaultgen numerics`)")


# After Ctrl-C, loky's resource tracker (a separate process) may warn about a semaphore the interrupted pool
# already removed; harmless, but it would bury the one line that says how to resume.
_QUIET_TRACKER = "ignore::UserWarning:joblib.externals.loky.backend.resource_tracker"


def run(args) -> int:
    import os

    from ..generation.runner import generate

    warnings_env = os.environ.get("PYTHONWARNINGS", "")
    if _QUIET_TRACKER not in warnings_env:  # read by the worker and tracker processes when they start
        os.environ["PYTHONWARNINGS"] = ",".join(filter(None, (warnings_env, _QUIET_TRACKER)))

    if not args.max_duration > 0:
        raise ValueError(f"`--max-duration` must be > 0 s, got {args.max_duration!r}")
    report = generate(args.recipe, args.out, jobs=args.jobs, backend=args.backend, scheduler=args.scheduler,
                      overwrite=args.overwrite, progress=not args.no_progress, max_bytes=args.max_bytes,
                      max_run_duration_s=args.max_duration, numerics=args.numerics)
    rebuilt = report.rebuilt_shards
    why = sorted({r["reason"].split(":")[0] for r in rebuilt})
    print(f"{report.out_dir}: {report.n_stored} of {report.n_runs} runs in {report.n_shards} shards "
          f"({report.n_resumed_shards} kept from before, {len(rebuilt)} rebuilt{': ' + '; '.join(why) if why else ''}),"
          f" {report.n_failed} failed, {report.seconds:.1f} s")
    if report.n_failed:
        # The dataset is complete and valid without them; the failures are data too (failures.csv, card).
        print(f"warning: {report.n_failed} run(s) failed; see {report.out_dir / 'failures.csv'}", file=sys.stderr)
    _warn_on_clipping(report.out_dir)
    return 0


def _warn_on_clipping(out_dir) -> None:
    """A warning when the simulated ADC saturated: the data are flagged (manifest `clipped_fraction`), but a user
    measuring this would choose a less sensitive accelerometer or a larger ADC range."""
    from ..io import read_manifest

    try:
        m = read_manifest(out_dir)
    except Exception:  # noqa: BLE001 - the summary above already reported what was written
        return
    if "clipped_fraction" not in m or not len(m):
        return
    clipped = m["clipped_fraction"].astype(float)
    n = int((clipped > 0).sum())
    if n:
        print(f"warning: the ADC clipped in {n} of {len(m)} runs (at most {100 * clipped.max():.2g} % of a run's "
              "samples; manifest column clipped_fraction): lower `sensor.sensitivity_mv_per_g` or raise "
              "`sensor.adc.range_v` for undistorted data", file=sys.stderr)
