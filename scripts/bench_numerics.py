"""What portable numerics cost: generation of the same runs with ``numerics="native"`` and ``"portable"``.

Uses ``datasets/default.toml`` with one run per class (4 runs of 1 s, 2 runs per shard, 2 workers; more with
``--runs-per-class``). Both modes are warmed first (their numba caches are separate: one per compile target),
then built alternately ``--repeats`` times, so that a change in the machine's load hits both alike. Reported:
the workers' CPU seconds per run and the wall time per build in each mode, and their ratio portable / native
(the cost of pinning NumPy's SIMD dispatch, the OpenBLAS kernel, glibc's libm variants and numba's target to
x86-64-v2, :mod:`gearfaultgen.numerics`).

Run: ``python scripts/bench_numerics.py [--runs-per-class 1] [--repeats 2]``.
"""
from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs-per-class", type=int, default=1, help="of datasets/default.toml (4 classes)")
    ap.add_argument("--repeats", type=int, default=2, help="builds per mode, alternating")
    args = ap.parse_args()

    from _bench_recipes import default_subset

    from gearfaultgen.generation import generate
    from gearfaultgen.numerics import current_state, host_cpu

    recipe, warm_recipe = default_subset(args.runs_per_class)

    cpu, wall = {"native": [], "portable": []}, {"native": [], "portable": []}
    with tempfile.TemporaryDirectory() as tmp:
        for mode in ("native", "portable"):  # numba caches of both targets, and the portable pool, warmed
            generate(warm_recipe, Path(tmp) / f"warm-{mode}", jobs=2, progress=False, write_card=False, numerics=mode)
        for i in range(args.repeats):
            for mode in ("native", "portable"):
                t0 = time.perf_counter()
                rep = generate(recipe, Path(tmp) / f"{mode}-{i}", jobs=2, progress=False, write_card=False,
                               numerics=mode)
                wall[mode].append(time.perf_counter() - t0)
                cpu[mode].append(sum(s["cpu_seconds"] for s in rep.shard_stats) / rep.n_stored)
    c = host_cpu()
    print(f"machine: {c['model']} ({c['level']}, {c['cores']} cores); this process: {current_state().mode}")
    print(f"recipe: default x {args.runs_per_class} run(s) per class = {recipe.n_runs} runs of "
          f"{recipe.run.duration_s:g} s, 2 workers, {args.repeats} builds per mode (alternating)")
    print("| mode | worker CPU-s per run (median) | wall s per build (median) |")
    print("|---|---|---|")
    for mode in ("native", "portable"):
        print(f"| {mode} | {statistics.median(cpu[mode]):.3f} | {statistics.median(wall[mode]):.2f} |")
    r_cpu = statistics.median(cpu["portable"]) / statistics.median(cpu["native"])
    r_wall = statistics.median(wall["portable"]) / statistics.median(wall["native"])
    print(f"portable / native: CPU per run x{r_cpu:.3f} ({100 * (r_cpu - 1):+.1f} %), wall x{r_wall:.3f} "
          f"({100 * (r_wall - 1):+.1f} %)")


if __name__ == "__main__":
    main()
