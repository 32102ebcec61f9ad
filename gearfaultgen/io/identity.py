"""Dataset identity: is a local build the benchmark's dataset?

A dataset's id is its generation id (:func:`gearfaultgen.io.manifest.generation_id`, the SHA-256 of
``SHA256SUMS``): the same id means the same bytes in every shard and in the manifest. The reference build of
each shipped recipe is recorded in ``datasets/reference_ids.json`` (name -> recipe SHA-256, dataset id,
numerics, how and where it was built); ``gearfaultgen verify DIR --against ID|NAME`` compares a build with it
and the leaderboard lists only results scored on a reference build.
"""
from __future__ import annotations

import json
import string
from pathlib import Path
from typing import Any

from .._validation import ConfigError

__all__ = ["MIN_ID_DIGITS", "REFERENCE_FILE", "find_reference_file", "load_reference_ids", "resolve_reference",
           "same_dataset"]

REFERENCE_FILE = "reference_ids.json"
MIN_ID_DIGITS = 12  # an id prefix shorter than this could match another dataset by chance


def find_reference_file(start: str | Path | None = None) -> Path | None:
    """``datasets/reference_ids.json`` of the checkout: under ``start`` (default: the current folder) or one
    of its parents, else beside the package source (an editable install); None if there is none."""
    here = Path.cwd() if start is None else Path(start)
    for folder in (here, *here.resolve().parents, Path(__file__).resolve().parents[2]):
        candidate = folder / "datasets" / REFERENCE_FILE
        if candidate.is_file():
            return candidate
    return None


def load_reference_ids(path: str | Path | None = None) -> dict[str, dict[str, Any]]:
    """Name -> reference record of ``path`` (default :func:`find_reference_file`; empty when there is none)."""
    path = find_reference_file() if path is None else Path(path)
    if path is None:
        return {}
    try:
        data = json.loads(Path(path).read_text())
    except (OSError, ValueError) as exc:
        raise ConfigError(f"reference ids '{path}' cannot be read ({exc})") from None
    if not isinstance(data, dict) or not all(isinstance(v, dict) and "dataset_id" in v for v in data.values()):
        raise ConfigError(f"reference ids '{path}' must map names to records with a `dataset_id`")
    return data


def resolve_reference(against: str, references: dict[str, dict[str, Any]] | None = None) -> tuple[str, str]:
    """``(id, what)`` for ``--against``: a dataset id (at least :data:`MIN_ID_DIGITS` hex digits, a prefix is
    enough) or the name of a shipped recipe's reference build."""
    refs = load_reference_ids() if references is None else references
    text = against.strip()
    if text in refs:
        return str(refs[text]["dataset_id"]).lower(), f"the reference build of `{text}`"
    if len(text) >= MIN_ID_DIGITS and all(c in string.hexdigits for c in text):
        return text.lower(), f"id {text.lower()[:MIN_ID_DIGITS]}"
    names = ", ".join(sorted(refs)) or "none found (datasets/reference_ids.json)"
    raise ConfigError(f"`--against` must be a dataset id of at least {MIN_ID_DIGITS} hex digits or a shipped "
                      f"recipe's name ({names}), got {against!r}")


def same_dataset(dataset_id: str | None, expected: str) -> bool:
    """Whether ``dataset_id`` is ``expected`` (a full id or a prefix of one)."""
    return bool(dataset_id) and str(dataset_id).lower().startswith(expected.lower())
