"""The shipped reference builds: each entry of datasets/reference_ids.json belongs to a shipped recipe as it is
now (a recipe edit changes its digest and so its data: the entry must then be re-recorded by building it again,
scripts/record_reference.py), was built with portable numerics, and `verify --against NAME` resolves it."""
from __future__ import annotations

import json
from pathlib import Path

import pytest

from gearfaultgen._validation import ConfigError
from gearfaultgen.generation import load_recipe
from gearfaultgen.io.identity import load_reference_ids, resolve_reference, same_dataset

REPO = Path(__file__).resolve().parents[2]
REFERENCES = REPO / "datasets" / "reference_ids.json"


def test_every_reference_is_a_shipped_recipe_as_it_is_now():
    refs = load_reference_ids(REFERENCES)
    assert "default" in refs  # the benchmark of `make dataset`
    for name, ref in refs.items():
        recipe = load_recipe(REPO / ref["recipe"])
        assert recipe.name == name and recipe.digest == ref["recipe_sha256"], name
        assert ref["numerics"]["mode"] == "portable" and len(ref["dataset_id"]) == 64
        assert recipe.n_runs == ref["n_runs"]


def test_against_resolves_names_and_id_prefixes():
    refs = {"default": {"dataset_id": "0123456789ab" + "0" * 52}}
    assert resolve_reference("default", refs)[0] == refs["default"]["dataset_id"]
    assert resolve_reference("0123456789AB", refs) == ("0123456789ab", "id 0123456789ab")
    assert same_dataset(refs["default"]["dataset_id"], "0123456789ab")
    assert not same_dataset(None, "0123456789ab") and not same_dataset("1" * 64, "0123456789ab")
    for bad in ("0123456789a", "default2", "zz" * 8):
        with pytest.raises(ConfigError, match=f"`--against` must be a dataset id of at least 12 hex digits or a "
                                              f"shipped recipe's name \\(default\\), got '{bad}'"):
            resolve_reference(bad, refs)


def test_a_malformed_reference_file_is_one_line(tmp_path):
    bad = tmp_path / "reference_ids.json"
    bad.write_text(json.dumps({"default": {"id": 1}}))
    with pytest.raises(ConfigError, match="must map names to records with a `dataset_id`"):
        load_reference_ids(bad)


def test_verify_against_says_whether_a_build_is_the_dataset(tmp_path, capsys):
    from _tiny_runs import TINY

    from gearfaultgen.cli import main
    from gearfaultgen.generation import generate
    from gearfaultgen.generation.synthetic import synthetic_run
    from gearfaultgen.io import DatasetIndex

    out = tmp_path / "d"
    generate(load_recipe(TINY), out, run_fn=synthetic_run, progress=False, write_card=False, numerics="native")
    ident = DatasetIndex.open(out).dataset_id
    assert main(["verify", str(out), "--against", ident[:12]]) == 0
    assert f"is id {ident[:12]} (dataset id {ident[:12]}, native numerics" in capsys.readouterr().out
    assert main(["verify", str(out), "--against", "f" * 64]) == 1
    err = capsys.readouterr().err
    assert f"NOT id ffffffffffff: its dataset id is {ident[:12]}, expected ffffffffffff" in err
    assert "built with native numerics" in err and "--numerics portable" in err
    assert main(["verify", str(out), "--against", "default"]) == 1  # tiny is not the default's reference build
    assert "NOT the reference build of `default`" in capsys.readouterr().err
    assert main(["verify", str(out), "--against", "nope"]) == 2
