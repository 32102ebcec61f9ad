"""The recipes the generation benchmarks time: ``datasets/default.toml`` cut to a few runs, and a short warm-up."""
from __future__ import annotations

import copy
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def default_subset(runs_per_class: int, *, warm_classes: int | None = None):
    """``(recipe, warm_recipe)``: the default with ``runs_per_class`` runs per class in shards of 2, and one run
    per class (the first ``warm_classes`` classes) of 0.2 s in shards of 1 to warm numba caches and workers."""
    from gearfaultgen._toml import read_toml
    from gearfaultgen.generation import parse_recipe

    data = read_toml(ROOT / "datasets" / "default.toml")
    data["runs_per_class"] = runs_per_class
    data["run"]["runs_per_shard"] = 2
    warm = copy.deepcopy(data)
    warm["runs_per_class"] = 1
    if warm_classes is not None:
        warm["classes"] = {k: warm["classes"][k] for k in list(warm["classes"])[:warm_classes]}
    warm["run"].update(duration_s=0.2, min_fault_periods=0.0, runs_per_shard=1)
    return parse_recipe(data, root=ROOT / "datasets"), parse_recipe(warm, root=ROOT / "datasets")
