"""Leaderboard generation from hand-made result files, and the imbalance experiment's run selection."""
from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import pytest

from gearfaultgen.torch import GearFaultDataset

REPO = Path(__file__).resolve().parents[2]


def _load(name):
    spec = importlib.util.spec_from_file_location(name, REPO / "scripts" / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _result(model, seed, acc, f1):
    return {"model": model, "protocol": "split", "seed": seed, "window": 2048, "hop": None, "tag": "",
            "dataset": {"name": "hand", "manifest_sha256": "abc", "n_runs": 9},
            "test": {"accuracy": acc, "macro_f1": f1, "n": 10, "per_class_recall": {"a": acc, "b": 1.0},
                     "accuracy_by_snr_db": [{"low": None, "high": 0.0, "n": 4, "accuracy": acc}]},
            "val": None, "train_seconds": 1.0}


def test_mean_and_sample_std_over_seeds(tmp_path):
    """Accuracies 0.5, 0.6, 0.7: mean 0.6, sample std sqrt(((0.1)^2 + 0 + (0.1)^2) / 2) = 0.1."""
    res = tmp_path / "results"
    res.mkdir()
    for s, a in enumerate((0.5, 0.6, 0.7)):
        (res / f"w{s}.json").write_text(json.dumps(_result("wdcnn", s, a, a / 2)))
    (res / "m0.json").write_text(json.dumps(_result("majority", 0, 0.4, 0.2)))
    text = _load("make_leaderboard").build(res, all_datasets=True)
    row = next(line for line in text.splitlines() if line.startswith("| wdcnn |"))
    assert "| 0,1,2 | 0.600 ± 0.100 | 0.300 ± 0.050 |" in row
    assert "| majority (< 3 seeds) | 0 | 0.400 | 0.200 |" in text
    assert "< 0 dB" in text


def test_only_results_on_a_reference_build_are_listed(tmp_path):
    """A result is ranked when its dataset's name and dataset id are a shipped recipe's reference build; results on
    another build of it (another id), without an id (scored before ids) or on a private dataset are counted in
    'Not listed' only, and --all-datasets lists them all."""
    ref_id = "ab" * 32
    res = tmp_path / "results"
    res.mkdir()
    rows = {"ref": ("hand", ref_id, 0.9), "other": ("hand", "cd" * 32, 0.5), "old": ("hand", None, 0.4),
            "private": ("mine", ref_id, 0.3)}
    for name, (ds_name, ident, acc) in rows.items():
        r = _result("features_lr", 0, acc, acc)
        r["dataset"] = {"name": ds_name, "manifest_sha256": "abc", "n_runs": 9, "dataset_id": ident}
        (res / f"{name}.json").write_text(json.dumps(r))
    lb = _load("make_leaderboard")
    text = lb.build(res, references={"hand": {"dataset_id": ref_id}})
    ranked = [line for line in text.splitlines() if line.startswith("| features_lr (< 3 seeds) | 0 |")]
    assert len(ranked) == 1 and "| 0.900 | 0.900 |" in ranked[0]
    assert f"## hand (dataset id {ref_id[:12]}, 9 runs)" in text
    assert "3 results in `results/` were scored on builds that are not" in text
    assert f"- hand: dataset id {'cd' * 6}, not the reference {ref_id[:12]}: 1" in text
    assert f"- hand: manifest abc, not the reference {ref_id[:12]}: 1" in text
    assert "- mine: not a shipped recipe: 1" in text
    everything = lb.build(res, references={"hand": {"dataset_id": ref_id}}, all_datasets=True)
    assert len([line for line in everything.splitlines() if line.startswith("| features_lr (< 3 seeds) | 0 |")]) == 4
    assert "## Not listed" not in everything


def test_imbalance_run_selection(tmp_path):
    from gearfaultgen.io._fakedata import write_fake_dataset

    root = write_fake_dataset(tmp_path / "ds", runs_per_class=20, n_samples=2048)
    imb, bal, counts = _load("imbalance_experiment").choose_runs(root, "split", ratio=10, seed=0)
    ds = GearFaultDataset(root, split="train", verify=False)
    label = dict(zip(ds.runs_table["run_id"], ds.runs_table["label_name"]))
    n_h = counts["healthy_runs"]
    assert n_h == sum(v == "healthy" for v in label.values()) == 12
    for c in ("crack_1.0mm", "crack_2.0mm"):
        assert sum(label[r] == c for r in imb) == 1  # round(12 / 10)
        assert sum(label[r] == c for r in bal) == 12
    assert set(imb) <= set(bal) and sum(label[r] == "healthy" for r in imb) == n_h
    with pytest.raises(ValueError, match="healthy"):
        _load("imbalance_experiment").choose_runs(root, "split", ratio=10, seed=0, healthy="normal")


def test_readme_table_and_leaderboard_are_generated_from_the_results():
    """README's reference-benchmark table and LEADERBOARD.md are what scripts/make_leaderboard.py makes of the
    committed results (no hand-copied number): regenerate with `make leaderboard` after adding results."""
    lb = _load("make_leaderboard")
    results = REPO / "baselines" / "results"
    readme = (REPO / "README.md").read_text()
    assert readme == lb.with_readme_table(readme, lb.readme_table(results))
    assert (REPO / "baselines" / "LEADERBOARD.md").read_text() == lb.build(results)
    assert "| `split` (in-distribution) | 0.825 |" in lb.readme_table(results)  # physics_lr on the reference build
