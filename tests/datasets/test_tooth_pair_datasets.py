"""A dataset built with tooth-pair contact records each run's contact in the manifest and on the card, and no pair
force in any run is negative (the contact never pulls); a lumped dataset's manifest has none of these columns."""
from __future__ import annotations

from pathlib import Path

import pandas as pd

from gearfaultgen._toml import read_toml
from gearfaultgen.generation import generate
from gearfaultgen.generation.recipe import parse_recipe

ROOT = Path(__file__).resolve().parents[2]


def _tiny(tmp_path, name, overrides, parameters=None):
    data = read_toml(ROOT / "datasets" / "tiny.toml")
    data["runs_per_class"] = 1
    data.setdefault("overrides", {}).update(overrides)
    data.setdefault("parameters", {}).update(parameters or {})
    recipe = parse_recipe(data, root=ROOT / "datasets", name=name)
    # native numerics: this checks the manifest and card, not bits (and reuses this process's compiled kernel)
    generate(recipe, tmp_path / name, jobs=1, progress=False, numerics="native")
    return pd.read_csv(tmp_path / name / "manifest.csv"), (tmp_path / name / "README.md").read_text()


def test_tooth_pair_runs_record_their_contact(tmp_path):
    manifest, card = _tiny(tmp_path, "pairs", {"mesh": {"contact_model": "tooth_pairs", "tip_relief_um": 1.0}},
                           {"tolerance_fraction": {"dist": "uniform", "low": 0.2, "high": 0.5}})
    for column in ("contact_loss_fraction", "min_pair_force_n", "load_sharing_factor"):
        assert column in manifest
    assert (manifest["min_pair_force_n"] >= 0.0).all()
    assert manifest["contact_loss_fraction"].between(0.0, 1.0).all()
    assert (manifest["load_sharing_factor"] >= 1.0).all()
    assert "Tooth-pair contact: `contact_loss_fraction`" in card
    assert "Mesh contact: tooth pairs" in card and "drawn per run (`tolerance_fraction`" in card
    assert manifest["tolerance_fraction"].between(0.2, 0.5).all()
    lumped, _ = _tiny(tmp_path, "lumped", {})
    assert "contact_loss_fraction" not in lumped
