"""`gearfaultgen verify DIR [--read-data] [--against ID]`: the manifest and every shard exist, match their SHA-256
and schema; with ``--against``, the folder is the dataset of that id (``gearfaultgen.io.identity``).

Checks (:meth:`gearfaultgen.io.DatasetIndex.verify`): ``SHA256SUMS`` present; ``manifest.csv`` readable,
matching its checksum, with at least one run, no run twice and no leakage; every shard inside the folder,
self-contained (no links, external storage or virtual datasets), matching its SHA-256 and the schema, and
agreeing with its manifest rows. ``--read-data`` also decompresses every chunk.

Exit 0 when the dataset verifies (and is the one asked for), 1 naming each problem (one ``BAD`` line each) otherwise; a manifest
without a checksum line (an older dataset) is a warning, not a failure. Never a traceback.
"""
from __future__ import annotations

import sys

__all__ = ["add_arguments", "run"]


def add_arguments(parser) -> None:
    parser.add_argument("dataset", metavar="DIR", help="a dataset folder made by `gearfaultgen generate`")
    parser.add_argument("--read-data", action="store_true", help="also decompress every chunk of every shard")
    parser.add_argument("--against", metavar="ID", default=None,
                        help="also check that DIR is the dataset with this id (12+ hex digits, as the card, `inspect` "
                             "and the leaderboard print it) or the reference build of a shipped recipe (a name in "
                             "datasets/reference_ids.json, e.g. default)")


def run(args) -> int:
    from ..io.identity import resolve_reference, same_dataset
    from ..io.index import DatasetIndex, verify_dataset

    expected = resolve_reference(args.against) if args.against is not None else None  # a bad ID before any work
    problems = verify_dataset(args.dataset, read_data=args.read_data)
    if problems:
        for p in problems:
            print(f"BAD {p}", file=sys.stderr)
        print(f"{args.dataset}: {len(problems)} problem(s)", file=sys.stderr)
        return 1
    index = DatasetIndex.open(args.dataset, check_manifest=False)
    warning = index.manifest_warning()
    if warning:
        print(f"warning: {warning}", file=sys.stderr)
    print(f"{args.dataset}: OK ({len(index)} runs in {len(index.shards)} shards, generation "
          f"{index.generation_id[:12]})")
    if expected is None:
        return 0
    ident, what = expected
    numerics = index.shard_attributes().get("numerics", {})
    how = f"{numerics.get('mode', 'unrecorded')} numerics{', ' + numerics['level'] if numerics.get('level') else ''}"
    if same_dataset(index.dataset_id, ident):
        print(f"{args.dataset}: is {what} (dataset id {index.dataset_id[:12]}, {how})")
        return 0
    hint = ("; it was built with native numerics, whose last bits depend on the CPU: rebuild with "
            "`gearfaultgen generate ... --numerics portable` (the default)" if numerics.get("mode") == "native" else
            "; another recipe, seed, gearfaultgen or library version (`gearfaultgen numerics`) gives other bytes")
    print(f"{args.dataset}: NOT {what}: its dataset id is {index.dataset_id[:12]}, expected {ident[:12]} ({how}{hint})",
          file=sys.stderr)
    return 1
