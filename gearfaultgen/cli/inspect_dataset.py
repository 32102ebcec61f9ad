"""`gearfaultgen inspect DIR [--plot PNG]`: a summary table of a generated dataset.

Prints runs per class and split (for every split protocol), the parameter ranges and the sample rate,
reading ``manifest.csv`` and the shards' attributes, ``/run_id`` and ``/labels``; ``--plot`` draws the
class-wise mean spectra. It first checks what it reports (:meth:`gearfaultgen.io.DatasetIndex.verify`
without hashing the shards: ``SHA256SUMS`` and the manifest's checksum, at least one run, every shard
present, inside the folder, self-contained, following the schema and holding the runs its manifest rows
say). Exit 0 with the summary; 1 naming each problem (``BAD`` lines; ``gearfaultgen verify`` also hashes
the shards); 2 when the folder cannot be read as a dataset. Never a traceback.
"""
from __future__ import annotations

import sys

__all__ = ["add_arguments", "run"]


def add_arguments(parser) -> None:
    parser.add_argument("dataset", metavar="DIR", help="a dataset folder made by `gearfaultgen generate`")
    parser.add_argument("--plot", metavar="PNG", default=None, help="write the class-wise mean spectra to PNG")


def run(args) -> int:
    from ..io.index import DatasetIndex

    index = DatasetIndex.open(args.dataset, check_manifest=False)  # unreadable: ConfigError, one line, exit 2
    problems = index.verify(hash_shards=False)
    if problems:
        for p in problems:
            print(f"BAD {p}", file=sys.stderr)
        print(f"{args.dataset}: {len(problems)} problem(s); nothing summarised (`gearfaultgen verify "
              f"{args.dataset}` also checks every shard's SHA-256)", file=sys.stderr)
        return 1
    warning = index.manifest_warning()
    if warning:
        print(f"warning: {warning}", file=sys.stderr)
    try:
        _summary(index, args)
    except BrokenPipeError:
        raise  # `| head`: the CLI's handler
    except (OSError, KeyError, ValueError) as exc:  # a file changed or broke after the checks above
        print(f"gearfaultgen inspect: error: reading '{index.root}' failed ({type(exc).__name__}: "
              f"{str(exc).splitlines()[0] if str(exc) else ''}); run `gearfaultgen verify {args.dataset}`",
              file=sys.stderr)
        return 1
    return 0


def _summary(index, args) -> None:
    import pandas as pd

    root, m = index.root, index.runs
    attrs = index.shard_attributes(m["shard"].iloc[0])
    fs, channels, simulator = attrs["fs_hz"], attrs["channel_names"], attrs["simulator"]
    print(f"{root}: {len(m)} runs, {m['shard'].nunique()} shards, {len(channels)} channel(s), fs = {fs:g} Hz, "
          f"{int(m['n_samples'].iloc[0])} samples per run, made by {simulator}; generation "
          f"{index.generation_id[:12]}")
    numerics = attrs.get("numerics", {})
    print(f"dataset id {index.dataset_id} (compare: `gearfaultgen verify DIR --against ID`); numerics "
          f"{numerics.get('mode', 'unrecorded')}{' ' + numerics['level'] if numerics.get('level') else ''}")
    split_cols = index.protocols
    table = pd.DataFrame({"label": m.groupby("label_name")["label"].first(),
                          "runs": m.groupby("label_name").size()})
    for c in split_cols:
        counts = m.groupby(["label_name", c]).size().unstack(fill_value=0)
        cols = [counts[s] if s in counts else pd.Series(0, index=counts.index) for s in ("train", "val", "test")]
        table[c] = [f"{a}/{b}/{t}" for a, b, t in zip(*cols)]
    print("runs per class; split columns give train/val/test")
    print(table.sort_values("label").to_string())
    print()
    skip = {"run_id", "row", "label", "seed", "n_samples"}
    num = [c for c in m.columns if c not in skip and pd.api.types.is_numeric_dtype(m[c])]
    print(m[num].agg(["min", "max"]).T.to_string())
    if args.plot:
        from ..generation.card import class_spectra
        from ..plotting.dataset import plot_class_spectra

        freqs, spectra, orders, order_spectra = class_spectra(root, m)
        plot_class_spectra(freqs, spectra, args.plot, orders=orders, order_spectra=order_spectra,
                           title=f"{root.name}: mean spectrum per class (channel 0)")
        print(f"wrote {args.plot}")
