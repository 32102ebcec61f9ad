"""Record a finished build as the reference build of its shipped recipe in ``datasets/reference_ids.json``.

``python scripts/record_reference.py datasets/default [--command "make dataset"]``

The build must verify (every shard's SHA-256, the manifest), be made by the physics driver from a recipe
that is shipped in ``datasets/`` with the same recipe digest, and with portable numerics (so that any x86-64
machine rebuilds the same bytes). The entry holds the dataset id (``gearfaultgen verify DIR --against NAME``
compares with it), the recipe digest, the numerics record, run and shard counts, and where and when it was
built. The leaderboard lists only results scored on these ids (``scripts/make_leaderboard.py``).
"""
from __future__ import annotations

import argparse
import datetime as dt
import json
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("dataset", type=Path)
    p.add_argument("--command", default=None, help="how the build was made (default: gearfaultgen generate ...)")
    p.add_argument("--references", type=Path, default=REPO / "datasets" / "reference_ids.json")
    args = p.parse_args(argv)

    from gearfaultgen.generation import load_recipe
    from gearfaultgen.io import DatasetIndex, verify_dataset
    from gearfaultgen.numerics import host_cpu

    problems = verify_dataset(args.dataset)
    if problems:
        print(f"{args.dataset} does not verify: {problems[0]}", file=sys.stderr)
        return 1
    index = DatasetIndex.open(args.dataset)
    attrs = index.shard_attributes()
    recorded = json.loads((args.dataset / "recipe.json").read_text())
    name = recorded["name"]
    shipped = REPO / "datasets" / f"{name}.toml"
    if not shipped.is_file() or load_recipe(shipped).digest != recorded["recipe_sha256"]:
        print(f"{args.dataset} was built from recipe {name!r} digest {recorded['recipe_sha256'][:12]}, which is not "
              f"the shipped {shipped.relative_to(REPO)}", file=sys.stderr)
        return 1
    if not attrs["simulator"].endswith("simulate_run") or attrs["numerics"].get("mode") != "portable":
        print(f"{args.dataset}: a reference build needs the physics driver and portable numerics (has "
              f"{attrs['simulator']}, {attrs['numerics'].get('mode')})", file=sys.stderr)
        return 1
    refs = json.loads(args.references.read_text()) if args.references.is_file() else {}
    cpu = host_cpu()
    refs[name] = {"recipe": f"datasets/{name}.toml", "recipe_sha256": recorded["recipe_sha256"],
                  "dataset_id": index.dataset_id, "n_runs": len(index), "n_shards": len(index.shards),
                  "numerics": attrs["numerics"], "package_version": recorded.get("package_version"),
                  "command": args.command or f"gearfaultgen generate datasets/{name}.toml --out DIR",
                  "built_on": f"{cpu['model']} ({cpu['level']}, {cpu['cores']} cores)",
                  "built": dt.date.today().isoformat()}
    args.references.write_text(json.dumps(dict(sorted(refs.items())), indent=1) + "\n")
    print(f"{args.references.relative_to(REPO) if args.references.is_relative_to(REPO) else args.references}: "
          f"{name} -> {index.dataset_id[:12]}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
