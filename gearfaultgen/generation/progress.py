"""The estimate of a generation measured on its first shards, and the tqdm bar whose ETA comes from it.

The plan (:func:`.budget.estimate_budget`) is a prior: disk from a probe shard, CPU from a per-step model. Once
shards come back, :class:`EstimateTracker` replaces it by what they cost:

- **disk**: the plan's expected shard sizes times the ratio of the bytes the finished shards hold to what the
  plan expected for them (the actual compression ratio);
- **CPU**: a worker's first shard pays its start-up (imports, numba's kernels: 1-2 CPU-s from a warm cache,
  10-20 s compiling from a cold one) on top of its runs, so the cost per run comes from a worker's *later*
  shards and the start-up from the first ones: ``cpu = workers * start-up + runs * per run``. When no worker
  runs a second shard (as many shards as workers, or a new process per shard) every shard pays the start-up
  and the first shards' cost per run, start-up included, is the estimate;
- the **ETA** is ``remaining runs * wall seconds per run / workers`` from the same model (before a per-run cost
  is measured, the plan's per-run CPU sets the split of the first shard into start-up and runs). tqdm's own
  rate would count one worker's first shard, start-up included, as the rate of all of them: with a cold numba
  cache that gave 3 h 23 min for a 5-minute build.

``generate`` prints the estimate once, when it is measured ("measured on the first shards: ..."), and at the
end what was written and spent against each estimate; ``GenerationReport.estimates`` holds all three.
"""
from __future__ import annotations

import time
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

from .budget import Budget, format_bytes, format_duration

__all__ = ["EstimateTracker"]


class EstimateTracker:
    """Follow the shards of one ``generate`` call (see the module docstring).

    Parameters
    ----------
    budget : Budget
        The plan.
    jobs : int
        Workers asked for.
    todo : mapping of shard index -> run count
        The shards to make in this call.
    out_dir : path
        The dataset folder (the finished shards' sizes are read there).
    kept : iterable of str
        Shard paths (relative to ``out_dir``) kept from before (resume): counted as written, not as work.
    """

    def __init__(self, budget: Budget, jobs: int, todo: Mapping[int, int], out_dir, kept: Iterable[str] = ()):
        self.budget = budget
        self.todo = dict(todo)
        self.workers = max(1, min(int(jobs), len(self.todo) or 1))
        self.out = Path(out_dir)
        self.kept_bytes = sum(_size(self.out / k) for k in kept)
        self.todo_runs = sum(self.todo.values())
        self._t0 = time.perf_counter()
        self._first: dict[Any, tuple[float, float, int]] = {}  # pid -> (cpu s, wall s, runs) of its first shard
        self._warm = [0.0, 0.0, 0]  # cpu s, wall s, runs of the shards after a worker's first
        self._written = 0  # bytes of the shards finished in this call
        self._expected_written = 0.0  # what the plan expected for them
        self._done_runs = 0
        self._done_shards = 0
        self._eta: tuple[float, float] | None = None  # (time of the last shard, wall seconds left then)
        #: the estimate printed once it was measured (None before); keys in :meth:`record`
        self.measured: dict[str, Any] | None = None

    # ------------------------------------------------------------------ model
    def add(self, res: Mapping[str, Any]) -> str | None:
        """Account for a finished shard (a ``_make_shard`` summary); the line to print when this shard makes
        the estimate measured (once), else None."""
        runs = int(self.todo.get(res.get("index"), res.get("n_ok", 0)))
        cpu, wall = float(res.get("cpu_seconds", 0.0)), float(res.get("seconds", 0.0))
        pid = res.get("pid")
        if pid in self._first:
            self._warm[0] += cpu
            self._warm[1] += wall
            self._warm[2] += runs
        else:
            self._first[pid] = (cpu, wall, runs)
        self._written += _size(self.out / str(res.get("shard", "")))
        self._expected_written += self.budget.expected_shard_bytes(int(res.get("n_ok", runs)))
        self._done_runs += runs
        self._done_shards += 1
        est = self.estimate()
        now = time.perf_counter()
        left = max(0, self.todo_runs - self._done_runs)
        self._eta = (now, left * est["wall_seconds_per_run"] / self.workers)
        if self.measured is None and est["basis"] != "plan":
            self.measured = {**est, "after_shards": self._done_shards, "after_seconds": now - self._t0}
            return self._measured_line()
        return None

    def estimate(self) -> dict[str, Any]:
        """The current estimate: per-run CPU and wall seconds, start-up per worker, the CPU seconds of this
        call's runs, the folder's bytes, and its ``basis`` (``"plan"``: the first shard split by the plan's
        per-run CPU; ``"measured"``: later shards of a worker; ``"first shards"``: no worker runs two)."""
        b = self.budget
        firsts = list(self._first.values())
        f_cpu = sum(c for c, _, _ in firsts)
        f_wall = sum(w for _, w, _ in firsts)
        f_runs = sum(k for _, _, k in firsts)
        w_cpu, w_wall, w_runs = self._warm
        if w_runs:
            basis = "measured"
            per_run, wall_per_run = w_cpu / w_runs, w_wall / w_runs
            startup = sum(max(0.0, c - k * per_run) for c, _, k in firsts) / len(firsts)
        elif firsts and (len(self.todo) <= self.workers or len(firsts) > self.workers):
            basis = "first shards"  # every shard pays a start-up: its cost per run includes it
            per_run, wall_per_run, startup = f_cpu / max(f_runs, 1), f_wall / max(f_runs, 1), 0.0
        elif firsts:
            basis = "plan"
            per_run = min(b.cpu_seconds_per_run, f_cpu / max(f_runs, 1))
            startup = max(0.0, f_cpu - f_runs * per_run) / len(firsts)
            wall_per_run = per_run  # a core per worker: a start-up's wall time is mostly waiting (imports, disk)
        else:
            basis = "plan"
            per_run, wall_per_run, startup = b.cpu_seconds_per_run, b.cpu_seconds_per_run, b.startup_cpu_seconds
        cpu = self.todo_runs * per_run + startup * self.workers
        ratio = self._written / self._expected_written if self._written > 0 and self._expected_written > 0 else 1.0
        pending = sum(b.expected_shard_bytes(k) for k in self.todo.values()) - self._expected_written
        shards_planned = b.n_runs * b.expected_bytes_per_run + b.n_shards * b.expected_shard_overhead_bytes
        other = max(0.0, b.expected_dataset_bytes - shards_planned)  # manifest and card
        disk = other + self.kept_bytes + self._written + ratio * max(0.0, pending)
        return {"basis": basis, "cpu_seconds_per_run": per_run, "wall_seconds_per_run": wall_per_run,
                "startup_cpu_seconds": startup, "workers": self.workers, "runs": self.todo_runs,
                "cpu_seconds": cpu, "wall_seconds": cpu / self.workers * (wall_per_run / per_run if per_run else 1.0),
                "compression_vs_plan": ratio, "dataset_bytes": disk,
                "bytes_per_run": ratio * b.expected_bytes_per_run}

    def eta_seconds(self) -> float | None:
        """Wall seconds left: the plan's before the first shard, then the model's at the last shard, less the
        time since (None when nothing is left to estimate)."""
        now = time.perf_counter()
        if self._eta is None:
            b = self.budget
            planned = (b.cpu_seconds_per_run * self.todo_runs + b.startup_cpu_seconds * self.workers) / self.workers
            left = planned - (now - self._t0)
        else:
            left = self._eta[1] - (now - self._eta[0])
        return max(0.0, left) if self.todo_runs > self._done_runs else None

    # ------------------------------------------------------------------ lines and record
    def _measured_line(self) -> str:
        m = self.measured
        assert m is not None
        how = (f"{m['cpu_seconds_per_run']:.2f} CPU-s per run, {m['startup_cpu_seconds']:.1f} CPU-s start-up per worker"
               if m["basis"] == "measured" else
               f"{m['cpu_seconds_per_run']:.2f} CPU-s per run with the start-up (every shard pays one)")
        return (f"measured on the first shards ({m['after_shards']} of {len(self.todo)}): {how}, "
                f"{format_bytes(m['bytes_per_run'])} per run on disk (x{m['compression_vs_plan']:.2f} the plan's) "
                f"-> estimate {format_bytes(m['dataset_bytes'])} on disk, {format_duration(m['cpu_seconds'])} CPU "
                f"time in the workers (about {format_duration(m['wall_seconds'])} on {self.workers} worker(s))")

    def spent(self) -> dict[str, Any]:
        """What the finished shards hold and cost (bytes of the shards, not yet the manifest and card)."""
        return {"shards": self._done_shards, "runs": self._done_runs, "shard_bytes": self._written + self.kept_bytes,
                "cpu_seconds": sum(c for c, _, _ in self._first.values()) + self._warm[0],
                "wall_seconds": time.perf_counter() - self._t0}

    def summary_line(self) -> str:
        """The closing line: what was written and spent against the plan and the measured estimate."""
        s, b, m = self.spent(), self.budget, self.measured
        plan = f"plan {format_bytes(b.expected_dataset_bytes)}, {format_duration(b.cpu_seconds_on(self.workers))}"
        then = (f"; measured on the first shards {format_bytes(m['dataset_bytes'])}, "
                f"{format_duration(m['cpu_seconds'])}" if m else "")
        return (f"spent: {format_bytes(s['shard_bytes'])} of shards, {s['cpu_seconds']:.1f} CPU-s in the workers "
                f"({format_duration(s['cpu_seconds'])}), {format_duration(s['wall_seconds'])} wall ({plan}{then}; "
                "the manifest and data card follow)")

    def record(self) -> dict[str, Any]:
        """``{"plan": ..., "measured": ..., "spent": ...}`` for :attr:`GenerationReport.estimates`."""
        b = self.budget
        plan = {"dataset_bytes": b.expected_dataset_bytes, "bytes_per_run": b.expected_bytes_per_run,
                "cpu_seconds": b.cpu_seconds_on(self.workers), "cpu_seconds_per_run": b.cpu_seconds_per_run,
                "startup_cpu_seconds": b.startup_cpu_seconds, "workers": self.workers}
        return {"plan": plan, "measured": self.measured, "spent": self.spent()}

    # ------------------------------------------------------------------ the bar
    def bar(self, tqdm_class, **kwargs):
        """A ``tqdm_class`` bar (counting runs) whose rate and ETA come from :meth:`eta_seconds`."""
        tracker = self

        class _EstimatedBar(tqdm_class):
            @property
            def format_dict(self):
                d = super().format_dict
                eta = tracker.eta_seconds()
                total, n = d.get("total"), d.get("n")
                if eta and total and n is not None and total > n:
                    d["rate"] = (total - n) / eta  # tqdm shows (total - n) / rate as the time left
                return d

        return _EstimatedBar(**kwargs)


def _size(path: Path) -> int:
    try:
        return path.stat().st_size
    except OSError:
        return 0
