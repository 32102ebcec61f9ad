"""Generation benchmark: runs per second, simulated seconds per wall second, 1 -> 2 worker scaling, peak memory
per worker, shard write throughput and compression ratio.

Uses ``datasets/default.toml`` with one run per class (4 runs of 1 s, 2 runs per shard; more with
``--runs-per-class``) so it finishes in
about a minute on two idle cores; every number is measured in this run, the scaling as a ratio of two
timings taken here. Numba compilation is warmed (and cached) first, in this process and in the two reused
loky workers, so the timings are of the simulation and storage themselves.

Run: ``python scripts/bench_generate.py [--runs-per-class 4] [--synthetic]``.
"""
from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs-per-class", type=int, default=1, help="of datasets/default.toml (4 classes)")
    ap.add_argument("--synthetic", action="store_true", help="time the pipeline with the synthetic run function")
    args = ap.parse_args()

    from _bench_recipes import default_subset

    from gearfaultgen.generation import generate, sample_scenarios
    from gearfaultgen.generation.runner import simulate_run
    from gearfaultgen.generation.synthetic import synthetic_run
    from gearfaultgen.io.shards import write_shard

    recipe, warm_recipe = default_subset(args.runs_per_class, warm_classes=2)
    run_fn = synthetic_run if args.synthetic else simulate_run
    spec = sample_scenarios(recipe)[0]
    run_fn(spec, spec.build_config(recipe.gearbox_config()))  # warm numba caches in this process and on disk
    with tempfile.TemporaryDirectory() as tmp:  # start and warm the two loky workers (reused below)
        generate(warm_recipe, Path(tmp) / "warm", jobs=2, run_fn=run_fn, progress=False, write_card=False)

    sim_s = recipe.n_runs * recipe.run.duration_s
    rows = {}
    with tempfile.TemporaryDirectory() as tmp:
        for jobs in (1, 2):
            t0 = time.perf_counter()
            rep = generate(recipe, Path(tmp) / f"j{jobs}", jobs=jobs, run_fn=run_fn, progress=False, write_card=False)
            wall = time.perf_counter() - t0
            rows[jobs] = (wall, rep)
        out = Path(tmp) / "j2"
        sizes = sum(p.stat().st_size for p in (out / "shards").glob("*.h5"))
        raw = recipe.n_runs * int(round(recipe.run.duration_s * recipe.run.fs_hz)) * (4 * 1 + 8 * 2)
        # write throughput of one default-sized shard (4 runs x 1 ch x 20 000 samples)
        rng = np.random.default_rng(0)
        sig = rng.standard_normal((4, 1, 20000)).astype(np.float32)
        tach = np.cumsum(np.full((4, 2, 20000), 1e-3), axis=2)
        attrs = {"fs_hz": 2e4, "recipe": "{}", "package_version": "bench", "channel_names": ["accel_0"],
                 "class_names": ["a"]}
        t0 = time.perf_counter()
        n_w = 10
        for i in range(n_w):
            write_shard(Path(tmp) / f"w{i}.h5", signals=sig, labels=[0] * 4, run_ids=list(range(4)), tachometer=tach,
                        meta={}, attrs=attrs)
        write_mb_s = n_w * (sig.nbytes + tach.nbytes) / 1e6 / (time.perf_counter() - t0)
    w1, rep1 = rows[1]
    w2, rep2 = rows[2]
    peak = max(s["peak_rss_mb"] for s in rep2.shard_stats)
    print(f"recipe: default x {args.runs_per_class} runs/class = {recipe.n_runs} runs of {recipe.run.duration_s:g} s "
          f"(+{recipe.run.warmup_s:g} s warm-up), run function {run_fn.__name__}")
    print(f"1 worker : {w1:7.2f} s wall, {recipe.n_runs / w1:6.3f} runs/s, {sim_s / w1:6.3f} simulated s per wall s")
    print(f"2 workers: {w2:7.2f} s wall, {recipe.n_runs / w2:6.3f} runs/s, {sim_s / w2:6.3f} simulated s per wall s")
    print(f"scaling 1 -> 2 workers: {w1 / w2:.2f}x (target >= 1.8x; the machine is shared, so this is a lower bound)")
    busy = sum(st["seconds"] for st in rep2.shard_stats)
    cpu = sum(st["cpu_seconds"] for st in rep2.shard_stats)
    print(f"2 workers: busy {busy:.2f} worker-s in {w2:.2f} s wall = {busy / w2:.2f} workers busy on average; "
          f"{cpu / recipe.n_runs:.2f} CPU-s per run, and the workers got {cpu / busy:.0%} of a core while busy "
          f"(load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores: a share below ~95 % means other "
          "processes took the CPU and the scaling above understates the pipeline)")
    print(f"peak RSS of a worker process: {peak:.0f} MB (target <= 1024 MB)")
    print(f"shard write throughput (gzip-4 + shuffle): {write_mb_s:.1f} MB/s of raw data")
    print(f"compression ratio of the generated shards: {raw / sizes:.2f} (raw signals + tachometer / file bytes)")


if __name__ == "__main__":
    main()
