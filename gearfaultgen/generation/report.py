"""The summary of a dataset generation (what :func:`gearfaultgen.generation.generate` returns)."""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

__all__ = ["GenerationReport"]


@dataclass
class GenerationReport:
    """Summary of a :func:`~gearfaultgen.generation.generate` call."""

    out_dir: Path
    n_runs: int
    n_stored: int
    n_failed: int
    n_shards: int
    n_resumed_shards: int
    seconds: float
    failures: list[dict[str, Any]] = field(default_factory=list)
    shard_stats: list[dict[str, Any]] = field(default_factory=list)
    #: shards found on resume that could not be kept and were made again: ``{"shard": name, "reason": why}``
    rebuilt_shards: list[dict[str, Any]] = field(default_factory=list)
    #: the estimated cost checked before the first run (:class:`~gearfaultgen.generation.budget.Budget`)
    budget: Any = None
    #: the estimates against what was spent: ``{"plan": ..., "measured": ..., "spent": ...}``
    #: (:meth:`~gearfaultgen.generation.progress.EstimateTracker.record`; ``measured`` is what was printed as
    #: "measured on the first shards", None when no shard was made)
    estimates: dict[str, Any] = field(default_factory=dict)
