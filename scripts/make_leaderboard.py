"""Generate ``baselines/LEADERBOARD.md`` from the committed ``baselines/results/*.json``.

Each JSON is the ``result.json`` of one run folder (``python -m baselines.train ... --results
baselines/results``). Runs are grouped by dataset (name and manifest hash), protocol and tag; each model's
row gives the mean +- sample standard deviation over its seeds (at least 3 seeds are required for a ranked
row; fewer are listed but flagged). The robustness table gives the test accuracy per SNR bin. A file
``baselines/results/<dataset>.notes.md`` is included verbatim under the dataset's first heading.

A result with a ``transfer`` block (``python -m baselines.train --eval-dataset MEASURED``) is listed in the
section "Transfer (train on simulation, test on measurement)" only, grouped by training dataset, protocol,
tag, window, hop and eval dataset (name and manifest hash) and split; the section is there only when such
results exist.

Only results scored on the reference build of a shipped recipe are listed: the dataset's name and its dataset
id (``dataset.dataset_id`` of the result, the SHA-256 of the build's ``SHA256SUMS``) must match an entry of
``datasets/reference_ids.json`` (``gearfaultgen verify DIR --against NAME`` checks a local build). Results on
other builds (an older or native-numerics build, a private dataset, the measured-data walk-through) are counted
in a closing line, not ranked; ``--all-datasets`` lists them too (for a private leaderboard).

Usage: ``python scripts/make_leaderboard.py [--results DIR] [--out FILE] [--check] [--all-datasets]``
(``--check`` exits 1 if the file on disk differs from what would be generated).
"""
from __future__ import annotations

import argparse
import json
import statistics
import sys
from collections import defaultdict
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
MODEL_ORDER = ("physics_lr", "wdcnn_order", "wdcnn", "features_lr", "majority")
PROTOCOL_NOTES = {
    "split": "in-distribution: train/val/test are disjoint sets of runs, stratified by class",
    "split_unseen_speed": "unseen operating condition: test runs at input speeds outside the training range",
    "split_unseen_load": "unseen operating condition: test runs at load torques outside the training range",
    "split_unseen_sensor": "unseen sensor position: test runs measured at a sensor angle not seen in training",
    "split_unseen_gearbox": "unseen gearbox: test runs of a gearbox geometry (tooth counts, planets) not seen in training",
}
MIN_SEEDS = 3
DATASET_ORDER = ("default", "cross-gearbox", "hard")  # the reference benchmark first


def _ms(values) -> str:
    values = [v for v in values if v is not None]
    if not values:
        return "-"
    if len(values) == 1:
        return f"{values[0]:.3f}"
    return f"{statistics.mean(values):.3f} ± {statistics.stdev(values):.3f}"


def _bin_label(b) -> str:
    lo, hi = b.get("low"), b.get("high")
    if lo is None:
        return f"< {hi:g} dB"
    if hi is None:
        return f">= {lo:g} dB"
    return f"{lo:g}-{hi:g} dB"


def _rank(k):
    return (DATASET_ORDER.index(k[0]) if k[0] in DATASET_ORDER else len(DATASET_ORDER), k[0], k[1], k[3] != "split",
            k[3], k[4])


def _reference_ids() -> dict[str, dict]:
    path = REPO / "datasets" / "reference_ids.json"
    return json.loads(path.read_text()) if path.is_file() else {}


def _short_id(ds: dict) -> str:
    return f"dataset id {ds['dataset_id'][:12]}" if ds.get("dataset_id") else f"manifest {ds.get('manifest_sha256', '?')}"


def _collect(results_dir: Path, refs: dict[str, dict], all_datasets: bool):
    """The listed results grouped by (dataset, id, runs, protocol, tag) and by transfer key, and the count of
    unlisted ones per reason."""
    files = sorted(results_dir.glob("*.json"))
    groups: dict[tuple, dict[str, list[dict]]] = defaultdict(lambda: defaultdict(list))
    transfer: dict[tuple, dict[str, list[dict]]] = defaultdict(lambda: defaultdict(list))
    unlisted: dict[str, int] = defaultdict(int)
    for f in files:
        r = json.loads(f.read_text())
        ds = r.get("dataset", {})
        ref = refs.get(ds.get("name"))
        if not all_datasets and not (ref and ds.get("dataset_id") == ref.get("dataset_id")):
            why = (f"{ds.get('name', '?')}: not a shipped recipe" if ref is None else
                   f"{ds.get('name', '?')}: {_short_id(ds)}, not the reference {ref['dataset_id'][:12]}")
            unlisted[why] += 1
            continue
        if r.get("transfer"):
            ev = r["transfer"].get("dataset", {})
            key = (ds.get("name", "?"), _short_id(ds), r["protocol"], r.get("tag", ""),
                   r.get("window"), r.get("hop"), ev.get("name", "?"), ev.get("manifest_sha256", "?"),
                   ev.get("n_runs"), r["transfer"].get("split"))
            transfer[key][r["model"]].append(r)
            continue
        # one section per dataset, protocol and tag: models with their own windows sit side by side (the window and
        # hop are in each model's settings line)
        key = (ds.get("name", "?"), _short_id(ds), ds.get("n_runs"), r["protocol"], r.get("tag", ""))
        groups[key][r["model"]].append(r)
    return groups, transfer, unlisted


README_START, README_END = "<!-- leaderboard:default:start -->", "<!-- leaderboard:default:end -->"
README_MODELS = {"physics_lr": "physics_lr", "wdcnn_order": "wdcnn_order (order domain)", "wdcnn": "wdcnn (raw windows)",
                 "features_lr": "features_lr", "majority": "majority"}
README_ROWS = (("split", "", "`split` (in-distribution)"), ("split_unseen_load", "", "`split_unseen_load`"),
               ("split_unseen_sensor", "", "`split_unseen_sensor`"), ("split_unseen_speed", "", "`split_unseen_speed`"),
               ("split", "imbalanced_1to10", "`split`, 1:10 faulty:healthy training runs"))


def readme_table(results_dir: Path, *, references: dict[str, dict] | None = None, dataset: str = "default") -> str:
    """The README's table of the reference benchmark: test macro-F1 per protocol and model (mean +- std over
    seeds; one value where every seed gives the same), from the listed results."""
    groups, _, _ = _collect(results_dir, _reference_ids() if references is None else references, False)
    lines = ["| protocol | " + " | ".join(README_MODELS.values()) + " |", "|---|" + "---|" * len(README_MODELS)]
    for protocol, tag, label in README_ROWS:
        runs = next((g for k, g in groups.items() if k[0] == dataset and k[3] == protocol and k[4] == tag), {})
        if not runs:
            continue
        cells = []
        for m in README_MODELS:
            f1 = [r["test"]["macro_f1"] for r in runs.get(m, []) if r.get("test")]
            cells.append("" if not f1 else f"{f1[0]:.3f}" if len(set(f1)) == 1 else _ms(f1))
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def with_readme_table(text: str, table: str) -> str:
    """``text`` (README.md) with the block between the markers replaced by ``table``."""
    if README_START not in text or README_END not in text:
        raise ValueError(f"README has no {README_START} ... {README_END} block")
    head, rest = text.split(README_START, 1)
    return f"{head}{README_START}\n{table}\n{README_END}{rest.split(README_END, 1)[1]}"


def build(results_dir: Path, *, references: dict[str, dict] | None = None, all_datasets: bool = False) -> str:
    refs = _reference_ids() if references is None else references
    groups, transfer, unlisted = _collect(results_dir, refs, all_datasets)
    lines = ["# Leaderboard", "",
             "Scores on the physical signal (dataset generation version 2: modal housing path, manufacturing "
             "transmission error, physical noise; docs/physical-signal.md). Results measured on the former flat-path "
             "signal are kept in `baselines/results/v1/` and are not listed.", "",
             "Generated by `scripts/make_leaderboard.py` from `baselines/results/*.json`; do not edit by hand.",
             "Every number is measured (test split unless stated), mean ± sample standard deviation over seeds.",
             "Splits are by run (no run in two splits); windows are non-overlapping unless `hop` says otherwise.",
             "Submit with `python -m baselines.score` (predictions CSV keyed by `window_id` = `run_id:start`).",
             ("Every result is listed, on whatever build it was scored (`--all-datasets`)." if all_datasets else
              "Only results scored on a shipped recipe's reference build are listed: each section names the dataset "
              "id it was scored on (`datasets/reference_ids.json`); `gearfaultgen verify DIR --against NAME` says "
              "whether a local build is that dataset."), ""]
    noted: set[str] = set()
    if not groups and not transfer:
        lines += ["No results yet.", ""]
    elif groups:
        all_models = sorted({m for g in groups.values() for m in g},
                            key=lambda m: (MODEL_ORDER.index(m) if m in MODEL_ORDER else 99, m))
        lines += ["Summary (test macro-F1):", "", "| dataset | protocol | " + " | ".join(all_models) + " |",
                  "|---|---|" + "---|" * len(all_models)]
        for key in sorted(groups, key=_rank):
            cells = [_ms([r["test"]["macro_f1"] if r.get("test") else None for r in groups[key].get(m, [])])
                     for m in all_models]
            lines.append(f"| {key[0]} | `{key[3]}`{' ' + key[4] if key[4] else ''} | " + " | ".join(cells) + " |")
        lines.append("")
    for key in sorted(groups, key=_rank):
        name, digest, n_runs, protocol, tag = key
        models = groups[key]
        title = f"## {name} ({digest}, {n_runs} runs) · `{protocol}`" + (f" · {tag}" if tag else "")
        lines += [title, ""]
        notes = results_dir / f"{name}.notes.md"
        if notes.is_file() and name not in noted:
            noted.add(name)
            lines += [notes.read_text().strip(), ""]
        lines += [f"{PROTOCOL_NOTES.get(protocol, 'protocol column ' + protocol)}; each model's window in Settings.", "",
                  "| model | seeds | test accuracy | test macro-F1 | val accuracy | val macro-F1 | train s |",
                  "|---|---|---|---|---|---|---|"]
        order = sorted(models, key=lambda m: (MODEL_ORDER.index(m) if m in MODEL_ORDER else 99, m))
        for m in order:
            rs = sorted(models[m], key=lambda r: r["seed"])
            seeds = ",".join(str(r["seed"]) for r in rs)
            flag = "" if len(rs) >= MIN_SEEDS else f" (< {MIN_SEEDS} seeds)"

            def get(split, metric, rs=rs):
                return [r[split][metric] if r.get(split) else None for r in rs]

            tsec = [r.get("train_seconds") for r in rs if r.get("train_seconds") is not None]
            lines.append(f"| {m}{flag} | {seeds} | {_ms(get('test', 'accuracy'))} | {_ms(get('test', 'macro_f1'))} | "
                         f"{_ms(get('val', 'accuracy'))} | {_ms(get('val', 'macro_f1'))} | "
                         f"{statistics.mean(tsec):.1f} |" if tsec else "| - |")
        settings = []
        for m in order:
            seen = set()
            for r in models[m]:
                d = {"window": r.get("window"), **({"hop": r["hop"]} if r.get("hop") not in (None, r.get("window")) else {}),
                     **({"train_hop": r["train_hop"]} if r.get("train_hop") else {}), **r.get("hparams", {})}
                seen.add(", ".join(f"{k}={v}" for k, v in sorted(d.items())) or "defaults")
            settings.append(f"`{m}` {'; '.join(sorted(seen))}")
        lines += ["", "Settings (`window` in samples; `train_hop` = hop of the training windows only): "
                  + ", ".join(settings) + "."]
        # per-class recall (test) and robustness (accuracy per SNR bin)
        classes = []
        for m in order:
            for r in models[m]:
                for c in (r.get("test") or {}).get("per_class_recall", {}):
                    if c not in classes:
                        classes.append(c)
        if classes:
            lines += ["", "Test recall per class:", "", "| model | " + " | ".join(classes) + " |",
                      "|---|" + "---|" * len(classes)]
            for m in order:
                cells = [_ms([(r.get("test") or {}).get("per_class_recall", {}).get(c) for r in models[m]])
                         for c in classes]
                lines.append(f"| {m} | " + " | ".join(cells) + " |")
        bins = []
        for m in order:
            for r in models[m]:
                for b in (r.get("test") or {}).get("accuracy_by_snr_db", []):
                    lab = _bin_label(b)
                    if lab not in [x[0] for x in bins]:
                        bins.append((lab, b.get("low") if b.get("low") is not None else -1e9))
        bins.sort(key=lambda x: x[1])
        if bins:
            lines += ["", "Robustness: test accuracy per SNR bin (windows per bin in brackets):", "",
                      "| model | " + " | ".join(b[0] for b in bins) + " |", "|---|" + "---|" * len(bins)]
            for m in order:
                cells = []
                for lab, _ in bins:
                    vals, ns = [], []
                    for r in models[m]:
                        for b in (r.get("test") or {}).get("accuracy_by_snr_db", []):
                            if _bin_label(b) == lab:
                                vals.append(b["accuracy"])
                                ns.append(b["n"])
                    cells.append(f"{_ms(vals)} [{ns[0]}]" if vals else "-")
                lines.append(f"| {m} | " + " | ".join(cells) + " |")
        lines.append("")
    lines += _transfer_section(transfer)
    if unlisted:
        lines += ["## Not listed", "", f"{sum(unlisted.values())} results in `{results_dir.name}/` were scored on "
                  "builds that are not a shipped recipe's reference build (kept, not ranked):", ""]
        lines += [f"- {why}: {n}" for why, n in sorted(unlisted.items())] + [""]
    return "\n".join(lines)


def _transfer_section(transfer) -> list[str]:
    if not transfer:
        return ["## Transfer (train on simulation, test on measurement)", "",
                "No results yet: gearfaultgen ships no measured recordings. Import a rig's recordings "
                "(`gearfaultgen import`, docs/measured-data.md), then `python -m baselines.train --dataset SIM "
                "--eval-dataset MEASURED --results baselines/results` and `make leaderboard`: the rows appear here.",
                ""]
    lines = ["## Transfer (train on simulation, test on measurement)", "",
             "Trained (and validated) on the simulated dataset, evaluated on every window of the measured one "
             "(`python -m baselines.train --dataset SIM --eval-dataset MEASURED`); classes matched by name. "
             "Macro-F1 over the classes present in the measured truth or the predictions; \"SIM test\" is the "
             "same run's test split of the simulated dataset.", "",
             "| model | SIM dataset | protocol | measured dataset | split | seeds | measured macro-F1 | measured accuracy "
             "| SIM test macro-F1 | windows (runs) | SIM classes not measured |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    order = sorted(transfer, key=lambda k: (DATASET_ORDER.index(k[0]) if k[0] in DATASET_ORDER else len(DATASET_ORDER),
                                            k[0], k[1], k[2] != "split", k[2], k[3], k[6], k[7], str(k[9])))
    for key in order:
        name, digest, protocol, tag, window, hop, ev_name, ev_digest, ev_runs, split = key
        models = transfer[key]
        for m in sorted(models, key=lambda m: (MODEL_ORDER.index(m) if m in MODEL_ORDER else 99, m)):
            rs = sorted(models[m], key=lambda r: r["seed"])
            seeds = ",".join(str(r["seed"]) for r in rs)
            flag = "" if len(rs) >= MIN_SEEDS else f" (< {MIN_SEEDS} seeds)"
            t = [r["transfer"] for r in rs]
            sim_f1 = [r["test"]["macro_f1"] if r.get("test") else None for r in rs]
            missing = sorted({c for x in t for c in x.get("classes_not_in_eval", [])})
            win = f"window {window}" + ("" if hop in (None, window) else f", hop {hop}")
            lines.append(f"| {m}{flag} | {name} ({digest}) | `{protocol}`{' ' + tag if tag else ''}, {win} | "
                         f"{ev_name} ({ev_digest}, {ev_runs} runs) | {split} | {seeds} | "
                         f"{_ms([x.get('macro_f1') for x in t])} | {_ms([x.get('accuracy') for x in t])} | "
                         f"{_ms(sim_f1)} | {t[0].get('n')} ({t[0].get('n_runs')}) | {', '.join(missing) or '-'} |")
    lines.append("")
    return lines


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--results", default=str(REPO / "baselines" / "results"))
    p.add_argument("--out", default=str(REPO / "baselines" / "LEADERBOARD.md"))
    p.add_argument("--check", action="store_true", help="exit 1 if --out is not up to date")
    p.add_argument("--all-datasets", action="store_true",
                   help="also list results on builds that are not a shipped recipe's reference build")
    p.add_argument("--readme", default=None,
                   help="README whose reference-benchmark table (between the leaderboard:default markers) is "
                        "rewritten from the same results (default: the repository's README.md when --results and "
                        "--out are the defaults)")
    args = p.parse_args(argv)
    text = build(Path(args.results), all_datasets=args.all_datasets)
    outputs = {Path(args.out): text}
    if args.readme is None and args.results == p.get_default("results") and args.out == p.get_default("out"):
        args.readme = str(REPO / "README.md")
    if args.readme and not args.all_datasets:
        readme = Path(args.readme)
        outputs[readme] = with_readme_table(readme.read_text(), readme_table(Path(args.results)))
    if args.check:
        stale = [str(path) for path, new in outputs.items() if (path.read_text() if path.is_file() else "") != new]
        if stale:
            print(f"{', '.join(stale)} out of date; run scripts/make_leaderboard.py", file=sys.stderr)
            return 1
        return 0
    for path, new in outputs.items():
        path.write_text(new)
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
