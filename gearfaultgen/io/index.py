"""The read side of a dataset folder: :class:`DatasetIndex` (manifest, schema, checksums, leakage, subsets).

A dataset folder (``docs/architecture.md``, "Shards and manifest") holds HDF5 shards, ``manifest.csv``
(one row per run) and ``SHA256SUMS``. Everything that reads one goes through a ``DatasetIndex``: the
PyTorch Dataset (:mod:`gearfaultgen.torch.dataset`), the data card (:mod:`gearfaultgen.generation.card`),
``gearfaultgen verify`` (:meth:`DatasetIndex.verify`) and ``gearfaultgen inspect``. The index reads only
the manifest and the checksum file; shard files are opened by :meth:`~DatasetIndex.shard_attributes`,
:meth:`~DatasetIndex.check_shards`, :meth:`~DatasetIndex.verify` and :meth:`~DatasetIndex.verify_checksums` only.

Trust: ``SHA256SUMS`` holds the SHA-256 of every shard and of ``manifest.csv``; :meth:`DatasetIndex.open`
refuses a manifest that does not match it (a dataset written before the manifest was checksummed has no
such line: readers warn, and rerunning ``gearfaultgen generate`` adds it). Every shard path must resolve
(symbolic links included) inside the root, and a shard must be self-contained
(:func:`~gearfaultgen.io.shards.containment_problems`). :meth:`~DatasetIndex.check_shards` cross-checks
the manifest rows against each shard's ``/run_id``, ``/labels``, ``class_names`` and length, and returns
the identity of each file it checked, so a reader can tell later that a file was replaced;
:class:`GenerationGuard` tells that the folder was regenerated (its generation id,
:func:`~gearfaultgen.io.manifest.generation_id`, changed).

Splits are assigned per run, so a protocol's train, val and test sides are disjoint sets of runs and of
simulation seeds (two rows with one seed are the same simulated recording): :func:`check_leakage` checks
both, and, for a domain-shift protocol, that the train and test parameter ranges do not overlap.

pandas and h5py are imported inside the functions, so importing this module is cheap.
"""
from __future__ import annotations

import difflib
import json
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from .._validation import ConfigError
from .manifest import (
    METADATA_FILES,
    REQUIRED_COLUMNS,
    generation_id,
    load_manifest,
    protocol_columns,
    read_sha256sums,
    sha256_file,
)
from .manifest import _fix_hint as _regenerate_hint
from .shards import SCHEMA_VERSION, _attr, _open_problems, unreadable_structure

__all__ = ["SPLITS", "DatasetChangedError", "DatasetIndex", "GenerationGuard", "ShardChecksumError", "check_leakage",
           "file_identity", "manifest_values", "protocol_columns", "unknown_protocol_message", "verify_dataset",
           "verify_shard"]

SPLITS = ("train", "val", "test")
# one entry per (realpath, size, mtime_ns, expected digest) that passed: verified once per process
_VERIFIED: set[tuple[str, int, int, str]] = set()


class ShardChecksumError(RuntimeError):
    """A shard's SHA-256 does not match the manifest (the file is corrupt or was changed)."""


class DatasetChangedError(RuntimeError):
    """The dataset folder changed under a running reader: regenerated, or a shard replaced."""


def file_identity(st: os.stat_result) -> tuple[int, int, int]:
    """``(inode, size, mtime_ns)`` of a ``stat`` result: which file a path named when it was checked. The
    writers replace files by rename, so a replaced file gets another inode (the device number is left out,
    it can differ between the clients of one network file system)."""
    return (int(st.st_ino), int(st.st_size), int(st.st_mtime_ns))


class GenerationGuard:
    """A cheap check that a dataset folder still is the generation a reader started with.

    The generation id (:func:`~gearfaultgen.io.manifest.generation_id`) is derived from ``SHA256SUMS`` (from
    ``manifest.csv`` for a folder without one). :meth:`check` stats that file and re-reads it only when the
    file was replaced, so it costs one ``stat`` per call. Picklable (plain data), for DataLoader workers.
    """

    def __init__(self, root: Path, source: str, expected: str, identity: tuple[int, int, int] | None) -> None:
        self.root, self.source, self.expected, self.identity = Path(root), source, expected, identity

    def _current(self) -> str:
        path = self.root / self.source
        if self.source == "SHA256SUMS":
            return generation_id(read_sha256sums(path))
        return load_manifest(self.root)[1]

    def check(self) -> None:
        """Raise :class:`DatasetChangedError` if the folder's generation id is no longer the expected one."""
        path = self.root / self.source
        again = ("create the dataset reader (GearFaultDataset and its DataLoader) again once the folder is "
                 "complete")
        try:
            ident = file_identity(os.stat(path))
        except FileNotFoundError:
            raise DatasetChangedError(f"dataset '{self.root}' changed while it was being read: {self.source} is "
                                      f"gone (being regenerated, or deleted); {again}") from None
        if ident == self.identity:
            return
        try:
            now = self._current()
        except (OSError, ValueError) as exc:
            raise DatasetChangedError(f"dataset '{self.root}' changed while it was being read: {self.source} "
                                      f"cannot be read ({str(exc).splitlines()[0]}); {again}") from None
        if now != self.expected:
            raise DatasetChangedError(f"dataset '{self.root}' was regenerated while it was being read (generation "
                                      f"id {self.expected[:12]} -> {now[:12]}, from {self.source}): its files no "
                                      f"longer match the manifest read at the start; {again}")
        self.identity = ident  # rewritten with the same content (e.g. a resume that changed nothing)


def manifest_values(column) -> list[Any]:
    """The cells of a manifest column, with JSON lists (e.g. several sensor angles) parsed."""
    return [json.loads(v) if isinstance(v, str) and v.startswith("[") else v for v in column]


def check_leakage(table, column: str = "split", *, parameter: str | None = None) -> None:
    """Raise :class:`~gearfaultgen.ConfigError` (a ``ValueError``) if any run sits in two splits of
    ``column``, if two splits share a simulation ``seed``, or (with ``parameter``) if the train and test
    sides share a parameter value.

    Parameters
    ----------
    table : pandas.DataFrame
        One row per run (or per window, with a ``run_id`` column).
    column : str
        Split column (``split`` or ``split_unseen_*``).
    parameter : str, optional
        For a domain-shift protocol, the parameter whose train and test ranges must not overlap.
    """
    if column not in table.columns:
        raise ConfigError(f"`column` {column!r} is not in the manifest; split columns: "
                          f"{[c for c in table.columns if c.startswith('split')]}")
    used = table[table[column].isin(SPLITS)]
    per_run = used.groupby("run_id")[column].nunique()
    leaked = per_run[per_run > 1]
    if len(leaked):
        raise ConfigError(f"runs {leaked.index.tolist()[:10]} appear in more than one split of `{column}`")
    if "seed" in table.columns:
        by_split = {s: set(used.loc[used[column] == s, "seed"]) for s in SPLITS}
        for a in range(3):
            for b in range(a + 1, 3):
                common = by_split[SPLITS[a]] & by_split[SPLITS[b]]
                if common:
                    raise ConfigError(f"leakage in `{column}`: seed {sorted(common)[:5]} in both "
                                      f"{SPLITS[a]!r} and {SPLITS[b]!r}")
    if parameter is not None:
        vals = {s: manifest_values(used.loc[used[column] == s, parameter]) for s in SPLITS}
        fit = vals["train"] + vals["val"]
        if fit and vals["test"]:
            if all(isinstance(v, (int, float)) for v in fit + vals["test"]):
                lo_fit, hi_fit = min(fit), max(fit)
                lo_t, hi_t = min(vals["test"]), max(vals["test"])
                if max(lo_fit, lo_t) <= min(hi_fit, hi_t):
                    raise ConfigError(f"`{column}`: {parameter} of train/val [{lo_fit:g}, {hi_fit:g}] overlaps "
                                      f"test [{lo_t:g}, {hi_t:g}]")
            else:
                common = {json.dumps(v) for v in fit} & {json.dumps(v) for v in vals["test"]}
                if common:
                    raise ConfigError(f"`{column}`: {parameter} values {sorted(common)} are on both sides")


def unknown_protocol_message(protocol, protocols, manifest=None) -> str:
    """The one-line error for a protocol that is not among ``protocols`` (the manifest's split columns),
    with "did you mean" for the same name with the ``split_`` prefix (or another case, ``-`` for ``_``, a typo)."""
    near: list[str] = []
    if isinstance(protocol, str):
        p = protocol.strip().lower().replace("-", "_")
        near = [c for c in protocols if c.lower() in (p, f"split_{p}")]
        if not near:
            near = difflib.get_close_matches(p if p.startswith("split") else f"split_{p}", protocols, n=1, cutoff=0.8)
    where = f" of '{manifest}'" if manifest is not None else ""
    hint = f"; did you mean {near[0]!r}? (protocol names are exact)" if near else ""
    return f"`protocol` must be one of {tuple(protocols)}, got {protocol!r} (not a split column{where}){hint}"


def verify_shard(path: str | os.PathLike, expected: str, name: str | None = None) -> None:
    """Check a shard file's SHA-256 against ``expected``; cached per (file, size, mtime) in this process.

    Raises
    ------
    FileNotFoundError
        The shard is missing (named).
    ShardChecksumError
        The digest differs (the shard is named, with both digests).
    """
    path = Path(path)
    name = name or path.name
    if not path.is_file():
        raise FileNotFoundError(f"shard '{name}' listed in the manifest is missing ({path}); regenerate the dataset "
                                "with `gearfaultgen generate` (it resumes and rewrites missing shards)")
    st = path.stat()
    key = (str(path.resolve()), st.st_size, st.st_mtime_ns, str(expected).lower())
    if key in _VERIFIED:
        return
    got = sha256_file(path)
    if got != key[3]:
        raise ShardChecksumError(f"shard '{name}' failed its SHA-256 check: manifest says {expected}, file has {got}; "
                                 "the file is corrupt or was modified. Check with `gearfaultgen verify DIR` and "
                                 "regenerate it with `gearfaultgen generate`")
    _VERIFIED.add(key)


class DatasetIndex:
    """The runs of a dataset folder (or a subset of them) with the folder's checksums.

    Parameters
    ----------
    root : path
        Dataset directory.
    runs : pandas.DataFrame
        Manifest rows (as :func:`~gearfaultgen.io.read_manifest` returns them).
    checksums : mapping of file name -> SHA-256, optional
        ``SHA256SUMS`` of the folder (``None`` when the folder has none): its shards and ``manifest.csv``.
    manifest_sha256 : str, optional
        SHA-256 of the manifest bytes ``runs`` was parsed from (set by :meth:`open`).

    Use :meth:`open` to read a folder; :meth:`filter` returns a new index over a subset of the runs that
    shares the root and checksums.
    """

    def __init__(self, root: str | os.PathLike, runs, checksums: Mapping[str, str] | None = None, *,
                 manifest_sha256: str | None = None, _source_identity: tuple[int, int, int] | None = None) -> None:
        self.root = Path(root)
        self._runs = runs
        self.checksums = None if checksums is None else dict(checksums)
        self.manifest_sha256 = manifest_sha256
        self._source_identity = _source_identity

    @classmethod
    def open(cls, root: str | os.PathLike, *, check_manifest: bool = True) -> DatasetIndex:
        """Read ``root/manifest.csv`` (and ``root/SHA256SUMS`` when present).

        Parameters
        ----------
        check_manifest : bool
            Refuse a manifest whose SHA-256 differs from its ``SHA256SUMS`` line (:meth:`check_manifest`).

        Raises
        ------
        FileNotFoundError
            If the directory or its manifest is missing; the message names ``gearfaultgen generate``.
        ConfigError
            (a ``ValueError``) ``SHA256SUMS`` or the manifest cannot be read or parsed, the manifest lacks a
            required column or holds a bad cell, or (``check_manifest``) it does not match its checksum. One
            line naming the file and the fix.
        """
        root = Path(root)
        sums_path = root / "SHA256SUMS"
        source = "SHA256SUMS" if sums_path.is_file() else "manifest.csv"
        try:  # stat before reading: a change after this point shows as another identity at the next check
            ident = file_identity(os.stat(root / source))
        except OSError:
            ident = None
        sums = read_sha256sums(sums_path) if source == "SHA256SUMS" else None
        runs, digest = load_manifest(root)
        _check_manifest_table(root / "manifest.csv", runs)
        index = cls(root, runs, sums, manifest_sha256=digest, _source_identity=ident)
        if check_manifest:
            index.check_manifest()
        return index

    # ------------------------------------------------------------------------------- provenance
    @property
    def generation_id(self) -> str | None:
        """The dataset's generation id: :func:`~gearfaultgen.io.manifest.generation_id` of ``SHA256SUMS`` (the
        manifest's SHA-256 for a folder without one; ``None`` for an index not made by :meth:`open`)."""
        if self.checksums is not None:
            return generation_id(self.checksums)
        return self.manifest_sha256

    def generation_guard(self) -> GenerationGuard:
        """A :class:`GenerationGuard` expecting this index's generation id."""
        if self.generation_id is None:
            raise ConfigError("this DatasetIndex was not read with DatasetIndex.open: it has no generation id")
        source = "SHA256SUMS" if self.checksums is not None else "manifest.csv"
        return GenerationGuard(self.root, source, self.generation_id, self._source_identity)

    def manifest_status(self) -> str:
        """``"ok"`` (the manifest matches its ``SHA256SUMS`` line), ``"mismatch"``, ``"unchecked"`` (no
        ``SHA256SUMS``, or no ``manifest.csv`` line in it: written by an older gearfaultgen) or ``"unknown"``
        (the manifest bytes were not read by :meth:`open`)."""
        if self.checksums is None or "manifest.csv" not in self.checksums:
            return "unchecked"
        if self.manifest_sha256 is None:
            return "unknown"
        return "ok" if self.checksums["manifest.csv"] == self.manifest_sha256 else "mismatch"

    def manifest_warning(self) -> str | None:
        """The one-line warning for an ``"unchecked"`` manifest (``None`` otherwise)."""
        if self.manifest_status() != "unchecked":
            return None
        if self.checksums is None:
            return (f"'{self.root}' has no SHA256SUMS (not completed by `gearfaultgen generate`): manifest.csv and "
                    f"the shards cannot be checked; {_regenerate_hint(self.root)}")
        return (f"{self.root / 'SHA256SUMS'} has no line for manifest.csv (written by an older gearfaultgen): edits "
                f"to the manifest beyond run ids, rows and labels go unnoticed; to add the line, "
                f"{_regenerate_hint(self.root)}")

    def check_manifest(self) -> str:
        """Raise ``ConfigError`` if the manifest's SHA-256 differs from its ``SHA256SUMS`` line; return
        :meth:`manifest_status` otherwise."""
        status = self.manifest_status()
        if status == "mismatch":
            raise ConfigError(f"manifest '{self.root / 'manifest.csv'}' does not match its SHA-256 in SHA256SUMS "
                              f"(edited or corrupted): restore it, or {_regenerate_hint(self.root)}")
        return status

    # ------------------------------------------------------------------------------------ contents
    @property
    def runs(self):
        """The manifest rows of this index (a pandas DataFrame, index 0..n-1; do not modify)."""
        return self._runs

    def __len__(self) -> int:
        return len(self._runs)

    def __repr__(self) -> str:
        return f"DatasetIndex('{self.root}', {len(self)} runs, {len(self.shards)} shards)"

    @property
    def protocols(self) -> tuple[str, ...]:
        """Split-protocol columns: ``split`` first, then ``split_*`` in file order."""
        return protocol_columns(self._runs.columns)

    @property
    def shards(self) -> list[str]:
        """Names (relative to the root) of the shards holding these runs, sorted."""
        return sorted(set(self._runs["shard"]))

    @property
    def classes(self) -> list[str]:
        """Class names indexed by label; labels and names must be one-to-one and 0..K-1."""
        pairs = self._runs[["label", "label_name"]].drop_duplicates().sort_values("label")
        if pairs["label"].duplicated().any() or pairs["label_name"].duplicated().any():
            raise ConfigError(f"manifest labels and label names are not one-to-one: {pairs.values.tolist()}")
        labels = pairs["label"].astype(int).tolist()
        if labels != list(range(len(labels))):
            raise ConfigError(f"manifest labels must be 0..K-1, got {labels}")
        return [str(n) for n in pairs["label_name"]]

    def filter(self, **conditions) -> DatasetIndex:
        """A new index over the runs matching every condition ``column=value``.

        A value that is a list, tuple, set, range or array matches any of its members; any other value
        matches by equality. A protocol column is a column: ``filter(split="train")``,
        ``filter(**{"split_unseen_speed": "test"}, label_name="healthy")``, ``filter(run_id=[3, 5])``.
        """
        runs = self._runs
        mask = np.ones(len(runs), dtype=bool)
        for col, value in conditions.items():
            if col not in runs.columns:
                raise ConfigError(f"`{col}` is not a manifest column; columns: {list(runs.columns)}")
            if isinstance(value, (list, tuple, set, frozenset, range, np.ndarray)):
                mask &= runs[col].isin(list(value)).to_numpy()
            else:
                mask &= (runs[col] == value).to_numpy()
        return DatasetIndex(self.root, runs[mask].reset_index(drop=True), self.checksums,
                            manifest_sha256=self.manifest_sha256, _source_identity=self._source_identity)

    # ------------------------------------------------------------------------------------- checks
    def check_runs(self) -> None:
        """Raise ``ConfigError`` if a run id repeats (a run must be one manifest row)."""
        dup = self._runs["run_id"].duplicated()
        if dup.any():
            raise ConfigError(f"manifest has duplicate run ids {self._runs.loc[dup, 'run_id'].tolist()[:5]}: a run "
                              "must be one row")

    def check_protocol(self, protocol: str) -> None:
        """Raise ``ConfigError`` if ``protocol`` is not a split column of the manifest (the message lists them
        and names a near miss: ``unseen_speed`` -> ``split_unseen_speed``; names are never corrected
        silently), or if its cells hold anything but train, val, test or empty."""
        if not isinstance(protocol, str) or protocol not in self.protocols:
            raise ConfigError(unknown_protocol_message(protocol, self.protocols, self.root / "manifest.csv"))
        bad = sorted(set(self._runs[protocol]) - set(SPLITS) - {""})
        if bad:
            raise ConfigError(f"manifest column `{protocol}` has values {bad}; allowed: {SPLITS} or empty")

    def check_leakage(self, protocol: str = "split", *, parameter: str | None = None) -> None:
        """:func:`check_leakage` of these runs."""
        check_leakage(self._runs, protocol, parameter=parameter)

    # ------------------------------------------------------------------------------------- shards
    def shard_path(self, shard) -> Path:
        """Path of a shard (its manifest name, or a manifest row with a ``shard`` field): ``root/NAME``, or
        ``root/shards/NAME`` when only that exists. A name that leads outside the root (absolute, or with
        ``..``), or a symbolic link that resolves outside it, is refused with ``ConfigError``."""
        if isinstance(shard, (str, os.PathLike)):
            name = str(shard)
        else:
            name = str(shard["shard"] if isinstance(shard, Mapping) else shard.shard)
        if "\x00" in name or not name.strip():
            raise ConfigError(f"shard {name!r} of the manifest is not a file name (an edited or damaged manifest); "
                              "regenerate the dataset with `gearfaultgen generate`")
        root = os.path.normpath(os.path.abspath(self.root))
        p = self.root / name
        if not p.exists() and (self.root / "shards" / name).exists():
            p = self.root / "shards" / name
        full = os.path.normpath(os.path.abspath(p))
        if os.path.commonpath([root, full]) != root or full == root:
            raise ConfigError(f"shard '{name}' of the manifest lies outside the dataset root '{self.root}'; a "
                              "manifest names shards by paths inside the dataset folder")
        real_root, real = os.path.realpath(root), os.path.realpath(full)
        if os.path.commonpath([real_root, real]) != real_root or real == real_root:
            raise ConfigError(f"shard '{name}' resolves to '{real}', outside the dataset root '{self.root}' (a "
                              "symbolic link); copy the file into the dataset folder instead of linking it")
        return p

    def shard_digest(self, shard: str) -> str:
        """The SHA-256 the manifest (column ``shard_sha256``) gives a shard."""
        if "shard_sha256" not in self._runs.columns:
            raise ConfigError("manifest has no `shard_sha256` column; pass verify=False to skip the check")
        digests = set(self._runs.loc[self._runs["shard"] == shard, "shard_sha256"].astype(str))
        if len(digests) != 1:
            raise ConfigError(f"manifest gives shard '{shard}' several checksums {sorted(digests)}")
        return digests.pop()

    def verify_checksums(self) -> None:
        """:func:`verify_shard` every shard of these runs against the manifest's ``shard_sha256`` (cached per
        process); raises ``FileNotFoundError`` or :class:`ShardChecksumError` naming the shard."""
        for s in self.shards:
            verify_shard(self.shard_path(s), self.shard_digest(s), name=s)

    def check_files(self) -> None:
        """Raise ``FileNotFoundError`` naming the first shard of these runs that does not exist."""
        for s in self.shards:
            if not self.shard_path(s).is_file():
                raise FileNotFoundError(f"shard '{s}' listed in the manifest is missing; regenerate the dataset with "
                                        "`gearfaultgen generate`")

    def expected_digest(self, shard: str) -> str | None:
        """The SHA-256 a shard should have: its ``SHA256SUMS`` line, else the manifest's ``shard_sha256``."""
        if self.checksums is not None and shard in self.checksums:
            return self.checksums[shard]
        if "shard_sha256" in self._runs.columns:
            try:
                return self.shard_digest(shard)
            except ConfigError:
                return None
        return None

    def _row_problems(self, name: str, f, rows=None) -> list[str]:
        """Where the manifest rows of shard ``name`` disagree with the open shard ``f``: the row exists and
        holds that run id, that label, that label name (the shard's ``class_names``) and that length."""
        rows = self._runs[self._runs["shard"] == name] if rows is None else rows
        run_id, labels = f["run_id"][()], f["labels"][()]
        n_samples = int(f["signals"].shape[2])
        try:
            class_names = json.loads(_attr(f.attrs.get("class_names", "null")))
        except (TypeError, ValueError):
            class_names = None
        if not isinstance(class_names, list):
            class_names = None
        row = rows["row"].to_numpy(dtype=np.int64)
        rid = rows["run_id"].to_numpy(dtype=np.int64)
        label = rows["label"].to_numpy(dtype=np.int64)
        names = rows["label_name"].astype(str).to_numpy()
        length = rows["n_samples"].to_numpy(dtype=np.int64)
        inside = (row >= 0) & (row < len(run_id))
        at = np.where(inside, row, 0)
        held_id = run_id[at] if len(run_id) else np.zeros(len(row), dtype=np.int64)
        held_label = labels[at] if len(labels) else np.zeros(len(row), dtype=np.int64)
        if class_names is not None:
            known = (label >= 0) & (label < len(class_names))
            shard_names = np.array([str(class_names[k]) if ok else n for k, ok, n in zip(label, known, names)],
                                   dtype=object)
        else:
            shard_names = names
        checks = [
            (~inside, lambda i: f"manifest puts run {rid[i]} at row {row[i]}, the shard holds {len(run_id)} runs"),
            (held_id != rid, lambda i: f"manifest puts run {rid[i]} at row {row[i]}, the shard's /run_id has run "
                                       f"{int(held_id[i])} there"),
            (held_label != label, lambda i: f"manifest gives run {rid[i]} label {label[i]}, the shard's /labels says "
                                            f"{int(held_label[i])}"),
            (shard_names != names, lambda i: f"manifest names label {label[i]} {names[i]!r}, the shard's "
                                             f"class_names say {shard_names[i]!r}"),
            (length != n_samples, lambda i: f"manifest gives run {rid[i]} {length[i]} samples, the shard holds "
                                            f"{n_samples}"),
        ]
        bad = np.zeros(len(row), dtype=bool)
        for mask, _ in checks:
            bad |= mask
        if not bad.any():
            return []
        i0 = int(np.flatnonzero(bad)[0])  # the first bad row, told by the first check it fails
        msg = next(message(i0) for mask, message in checks if mask[i0])
        more = int(bad.sum()) - 1
        return [msg + (f" (and {more} more row(s))" if more else "")]

    def check_shards(self) -> dict[str, tuple[int, int, int]]:
        """Open each shard of these runs once and check it: inside the root, self-contained, the schema, and
        the manifest rows of this index against the shard (:meth:`verify` does the same as a list).

        Returns each shard's :func:`file_identity` as opened, so a reader can tell later that the path now
        names another file.

        Raises
        ------
        FileNotFoundError
            A shard is missing.
        ConfigError
            The first problem, naming the shard and the fix.
        """
        import h5py

        out: dict[str, tuple[int, int, int]] = {}
        by_shard = dict(tuple(self._runs.groupby("shard", sort=False)))
        for name in self.shards:
            path = self.shard_path(name)
            if not path.is_file():
                raise FileNotFoundError(f"shard '{name}' listed in the manifest is missing ({path}); regenerate the "
                                        "dataset with `gearfaultgen generate` (it resumes and rewrites missing shards)")
            try:
                with h5py.File(path, "r") as f:
                    ident = _handle_identity(f, path)
                    bad = _open_problems(f)
                    if bad:
                        raise ConfigError(f"shard '{name}' is not a valid gearfaultgen shard: {bad[0]}; delete it "
                                          f"and {_regenerate_hint(self.root)}")
                    rows = self._row_problems(name, f, by_shard[name])
                    if rows:
                        raise ConfigError(f"shard '{name}' does not match manifest.csv: {rows[0]}; the manifest was "
                                          f"edited or belongs to another dataset: restore it, or "
                                          f"{_regenerate_hint(self.root)}")
            except ConfigError:
                raise
            except OSError as exc:
                raise ConfigError(f"shard '{name}' cannot be read as HDF5 ({str(exc).splitlines()[0]}); delete it "
                                  f"and {_regenerate_hint(self.root)}") from None
            except Exception as exc:  # noqa: BLE001 - a damaged file makes h5py raise about anything
                raise ConfigError(f"shard '{name}' has an {unreadable_structure(exc)}; delete it and "
                                  f"{_regenerate_hint(self.root)}") from None
            out[name] = ident
        return out

    def shard_attributes(self, shard: str | None = None) -> dict[str, Any]:
        """A shard's (by default the first one's) attributes: ``schema_version`` (checked), ``fs_hz``,
        ``n_channels``, ``n_samples``, ``channel_names`` (list) and ``simulator``. Opens and closes the file."""
        import h5py

        shard = self.shards[0] if shard is None else shard
        with h5py.File(self.shard_path(shard), "r") as f:
            schema = int(f.attrs.get("schema_version", -1))
            if schema != SCHEMA_VERSION:
                raise ConfigError(f"shard '{shard}' has schema_version {schema}; this reader understands "
                                  f"{SCHEMA_VERSION}")
            n_channels, n_samples = int(f["signals"].shape[1]), int(f["signals"].shape[2])
            names = _attr(f.attrs.get("channel_names"))
            if isinstance(names, str):
                names = json.loads(names)
            return {"schema_version": schema, "fs_hz": float(f.attrs["fs_hz"]), "n_channels": n_channels,
                    "n_samples": n_samples,
                    "channel_names": [str(c) for c in names] if names is not None else
                    [f"ch{c}" for c in range(n_channels)],
                    "simulator": _attr(f.attrs.get("simulator", "")),
                    "numerics": _numerics_record(_attr(f.attrs.get("numerics")))}

    @property
    def dataset_id(self) -> str | None:
        """The dataset id users compare (``gearfaultgen verify DIR --against ID``): the generation id."""
        return self.generation_id

    def verify(self, *, read_data: bool = False, hash_shards: bool = True) -> list[str]:
        """Problems with the folder (empty list = verified).

        Checks that ``SHA256SUMS`` was read and the manifest matches its line there, that the manifest lists
        at least one run, no run twice, only train/val/test/empty split cells and no leakage, and that every
        shard the manifest or the checksum file names lies inside the root, exists, matches its SHA-256
        (unless ``hash_shards`` is false), is self-contained and follows the schema
        (:func:`~gearfaultgen.io.shards.shard_problems`), and agrees with the manifest rows (run id, label,
        label name, length, row count). Each problem names its file. ``read_data`` also decompresses every
        chunk. An ``"unchecked"`` manifest (:meth:`manifest_status`) is not a problem: see
        :meth:`manifest_warning`.
        """
        import h5py

        manifest_path = self.root / "manifest.csv"
        if self.checksums is None:
            return [f"{self.root / 'SHA256SUMS'} is missing (the dataset was not completed by `gearfaultgen "
                    f"generate`); {_regenerate_hint(self.root)}"]
        sums, manifest = self.checksums, self._runs
        problems: list[str] = []
        if self.manifest_status() == "mismatch":
            problems.append(f"{manifest_path}: SHA-256 mismatch with SHA256SUMS (edited or corrupted); restore it, "
                            f"or {_regenerate_hint(self.root)}")
        if len(manifest) == 0:
            problems.append(f"{manifest_path} lists no runs: the dataset is empty (did every run fail? see "
                            "failures.csv); fix the recipe and run `gearfaultgen generate` again")
        for check in (self.check_runs, *[lambda p=p: (self.check_protocol(p), self.check_leakage(p))
                                         for p in self.protocols]):
            try:
                check()
            except ValueError as exc:
                problems.append(f"{manifest_path}: {exc}")
        by_shard = dict(tuple(manifest.groupby("shard", sort=False)))
        for name in sorted((set(sums) - set(METADATA_FILES)) | set(manifest["shard"])):
            try:
                path = self.shard_path(name)
            except ConfigError as exc:
                problems.append(f"{name}: {exc}")
                continue
            if not path.is_file():
                problems.append(f"{name}: missing")
                continue
            if name not in sums:
                problems.append(f"{name}: listed in manifest.csv but not in SHA256SUMS")
            elif hash_shards and sha256_file(path) != sums[name]:
                problems.append(f"{name}: SHA-256 mismatch (file changed or corrupted)")
                continue
            rows = by_shard.get(name, manifest.iloc[:0])
            try:
                with h5py.File(path, "r") as f:
                    bad = _open_problems(f, read_data=read_data)
                    if not bad:
                        bad = self._row_problems(name, f, rows)
                        if len(rows) != len(f["run_id"]):
                            bad.append(f"holds {len(f['run_id'])} runs but manifest.csv lists {len(rows)}")
            except OSError as exc:
                bad = [f"cannot be opened or read as HDF5: {str(exc).splitlines()[0] if str(exc) else exc!r}"]
            except Exception as exc:  # noqa: BLE001 - a damaged file makes h5py raise about anything
                bad = [unreadable_structure(exc)]
            problems.extend(f"{name}: {p}" for p in bad)
            if "shard_sha256" in rows and len(rows) and name in sums and (rows["shard_sha256"] != sums[name]).any():
                problems.append(f"{name}: manifest `shard_sha256` differs from SHA256SUMS")
        return problems


def _handle_identity(f, path: Path) -> tuple[int, int, int]:
    """:func:`file_identity` of the file an open ``h5py.File`` reads (its descriptor; the path's if the
    driver has none)."""
    try:
        return file_identity(os.fstat(f.id.get_vfd_handle()))
    except (TypeError, ValueError, OSError, RuntimeError):  # pragma: no cover - a driver without a descriptor
        return file_identity(os.stat(path))


_INT_COLUMNS = ("run_id", "row", "label", "n_samples")


def _check_manifest_table(path: Path, runs) -> None:
    """Required columns present, integer columns integral, names non-empty: ``ConfigError`` naming the file."""
    import pandas as pd

    fix = f"the manifest was edited or damaged: restore it, or {_regenerate_hint(path.parent)}"
    missing = [c for c in REQUIRED_COLUMNS if c not in runs.columns]
    if missing:
        raise ConfigError(f"manifest '{path}' lacks required column(s) {missing}; has {list(runs.columns)[:12]}; "
                          f"{fix}")
    if not len(runs):
        return
    for c in _INT_COLUMNS:
        col = runs[c]
        if not pd.api.types.is_integer_dtype(col) or pd.api.types.is_bool_dtype(col):
            num = pd.to_numeric(col, errors="coerce")
            bad = col[num.isna() | (num != num.round())]
            cell = bad.iloc[0] if len(bad) else col.iloc[0]
            raise ConfigError(f"manifest '{path}' column `{c}` must hold integers, row {int(bad.index[0]) + 2 if len(bad) else 2} "
                              f"has {cell!r}; {fix}")
        if (col < 0).any():
            raise ConfigError(f"manifest '{path}' column `{c}` has negative values; {fix}")
    for c in ("shard", "label_name"):
        empty = runs[c].isna() | (runs[c].astype(str).str.strip() == "")
        if empty.any():
            raise ConfigError(f"manifest '{path}' column `{c}` is empty in line {int(empty.idxmax()) + 2}; {fix}")


def verify_dataset(out_dir: str | Path, *, read_data: bool = False, hash_shards: bool = True) -> list[str]:
    """Problems with a dataset folder (empty list = verified): :meth:`.DatasetIndex.verify` of the folder,
    or the reason it cannot be opened (no directory, no ``SHA256SUMS``, no or unreadable manifest or
    checksum file). Never raises for a bad folder."""
    out_dir = Path(out_dir)
    sums_path = out_dir / "SHA256SUMS"
    if not out_dir.is_dir():
        return [f"{out_dir} is not a directory"]
    if not sums_path.is_file():
        return [f"{sums_path} is missing (the dataset was not completed by `gearfaultgen generate`); "
                f"{_regenerate_hint(out_dir)}"]
    try:
        index = DatasetIndex.open(out_dir, check_manifest=False)
    except (ValueError, OSError) as exc:
        return [str(exc).splitlines()[0] if str(exc) else type(exc).__name__]
    return index.verify(read_data=read_data, hash_shards=hash_shards)


def _numerics_record(value) -> dict[str, Any]:
    """A shard's ``numerics`` attribute as a dict (``{"mode": "unrecorded"}`` for shards written before it)."""
    if not value:
        return {"mode": "unrecorded"}
    try:
        record = json.loads(value)
    except (TypeError, ValueError):
        return {"mode": "unreadable"}
    return record if isinstance(record, dict) else {"mode": "unreadable"}
