"""The timings and sizes the docs quote, measured: ``docs/measurements.json``, ``docs/measurements.md`` and the
marked spans of the docs.

Measures, each as its own command in a child process (wall clock, and CPU of the command with all its worker
processes from ``getrusage(RUSAGE_CHILDREN)``):

- ``default``: ``python -m gearfaultgen generate datasets/default.toml --out SCRATCH/default --jobs 2``, the
  command ``make dataset`` runs (into a scratch folder, never ``datasets/default``);
- ``tiny``: the same for ``datasets/tiny.toml`` (``make dataset-tiny``);
- ``hard``, ``cross-gearbox``: the same for their recipes (the leaderboard notes quote their sizes);
- ``physics_lr``: the README's "Reproduce a leaderboard row" training on the ``default`` just built
  (``python -m baselines.train --dataset SCRATCH/default --model physics_lr --protocol split --seed 0 --window
  16384``).

For each generation it also records what the plan line estimated, what the estimate measured on the first
shards said and what the workers spent (parsed from the command's own stderr), so the estimates' accuracy is
measured in the same run. The machine (CPU model, cores, memory, NumPy's SIMD extensions, library versions,
numerics mode of the shards), the date, the commit and the load average before and after go with the numbers.

Usage::

    python scripts/bench_docs.py                        # measure all, write docs/measurements.*, fill the spans
    python scripts/bench_docs.py --only tiny --json /tmp/m.json --md /tmp/m.md --no-docs   # a quick trial
    python scripts/bench_docs.py --render               # only fill the docs' spans from docs/measurements.json

A marked span in a doc is ``<!-- measured:KEY -->TEXT<!-- /measured -->``; ``--render`` replaces TEXT by the
``text`` of ``values[KEY]`` in the JSON (``tests/unit/test_docs_measured.py`` checks that every timing and size in
the docs is such a span and matches). Compare numbers only between measurements of one run on one machine.
"""
from __future__ import annotations

import argparse
import datetime as _dt
import json
import os
import platform
import re
import resource
import shutil
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
JSON_PATH = ROOT / "docs" / "measurements.json"
MD_PATH = ROOT / "docs" / "measurements.md"
#: the docs whose timings and sizes come from the JSON (their spans are filled by --render)
DOCS = ("README.md", "datasets/README.md", "baselines/README.md", "baselines/results/*.notes.md")
SPAN = re.compile(r"<!-- measured:(?P<key>[A-Za-z0-9_.\-]+) -->(?P<text>.*?)<!-- /measured -->", re.S)
GENERATIONS = ("default", "tiny", "hard", "cross-gearbox")
TASKS = GENERATIONS + ("physics_lr",)
_ANSI_CR = re.compile(r"\x1b\[[0-9;]*[A-Za-z]")


# ----------------------------------------------------------------------------- formatting
def fmt_duration(seconds: float) -> str:
    """``42 s``, ``4 min 44 s``, ``1 h 05 min`` (as the plan line prints them)."""
    from gearfaultgen.generation.budget import format_duration

    return format_duration(seconds)


def fmt_bytes(n: float) -> str:
    from gearfaultgen.generation.budget import format_bytes

    return format_bytes(n)


def _value(value, unit: str, text: str) -> dict:
    return {"value": value, "unit": unit, "text": text}


# ----------------------------------------------------------------------------- the machine
def machine() -> dict:
    cpu = "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    mem = None
    try:
        for line in Path("/proc/meminfo").read_text().splitlines():
            if line.startswith("MemTotal:"):
                mem = round(int(line.split()[1]) * 1024 / 2**30, 1)
    except OSError:
        pass
    import numpy as np

    simd = (np.show_config(mode="dicts") or {}).get("SIMD Extensions", {})
    versions = {"python": platform.python_version()}
    for mod in ("numpy", "scipy", "numba", "h5py", "torch", "joblib", "gearfaultgen"):
        try:
            versions[mod] = __import__(mod).__version__
        except Exception:  # noqa: BLE001 - an extra that is not installed
            versions[mod] = None
    commit = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"], capture_output=True,
                            text=True).stdout.strip() or None
    return {"cpu_model": cpu, "cores": os.cpu_count(), "memory_gib": mem, "platform": platform.platform(),
            "numpy_simd": {"baseline": simd.get("baseline"), "found": simd.get("found"),
                           "not_found": simd.get("not found")},
            "versions": versions, "git_commit": commit}


# ----------------------------------------------------------------------------- one measured command
def run_measured(cmd: list[str], log: Path) -> dict:
    """Run ``cmd`` (stderr and stdout to ``log``); wall seconds, CPU seconds of it and its children, code."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    with open(log, "w") as fh:
        code = subprocess.run(cmd, cwd=ROOT, stdout=fh, stderr=subprocess.STDOUT).returncode
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    if code != 0:
        raise SystemExit(f"bench_docs: {' '.join(cmd)} exited {code}; see {log}")
    return {"wall_s": wall, "cpu_s": cpu, "log": log.read_text(errors="replace")}


_NUM = r"([0-9.]+) (B|kB|MB|GB|TB)"


def _bytes(text: str, unit: str) -> float:
    return float(text) * {"B": 1, "kB": 1e3, "MB": 1e6, "GB": 1e9, "TB": 1e12}[unit]


def _seconds(text: str) -> float:
    """``4 min 44 s`` / ``42 s`` / ``1 h 05 min`` -> seconds."""
    total = 0.0
    for number, unit in re.findall(r"([0-9.]+) (h|min|s)\b", text):
        total += float(number) * {"h": 3600, "min": 60, "s": 1}[unit]
    return total


def parse_estimates(log: str) -> dict:
    """The plan line, the "measured on the first shards" line and the "spent" line of a generate log."""
    lines = [ln for chunk in log.split("\n") for ln in chunk.split("\r")]
    lines = [_ANSI_CR.sub("", ln).strip() for ln in lines]
    out: dict = {}
    for ln in lines:
        if ln.startswith("plan: "):
            m = re.search(r"about " + _NUM + r" on disk", ln)
            c = re.search(r"about (.+?) CPU time in the workers", ln)
            out["plan"] = {"line": ln, "bytes": _bytes(*m.groups()) if m else None,
                           "cpu_s": _seconds(c.group(1)) if c else None}
        elif ln.startswith("measured on the first shards"):
            m = re.search(r"estimate " + _NUM + r" on disk", ln)
            c = re.search(r"on disk, (.+?) CPU time in the workers", ln)
            out["measured"] = {"line": ln, "bytes": _bytes(*m.groups()) if m else None,
                               "cpu_s": _seconds(c.group(1)) if c else None}
        elif ln.startswith("spent: "):
            c = re.search(r"([0-9.]+) CPU-s in the workers", ln)
            m = re.search(r"spent: " + _NUM + " of shards", ln)
            out["spent"] = {"line": ln, "worker_cpu_s": float(c.group(1)) if c else None,
                            "shard_bytes": _bytes(*m.groups()) if m else None}
    return out


def _folder(out: Path) -> dict:
    files = [p for p in out.rglob("*") if p.is_file()]
    shards = sorted((out / "shards").glob("*.h5"))
    numerics = None
    if shards:
        import h5py

        with h5py.File(shards[0], "r") as f:
            raw = f.attrs.get("numerics")
        numerics = json.loads(raw) if isinstance(raw, str) else None
    runs = sum(1 for _ in open(out / "manifest.csv")) - 1 if (out / "manifest.csv").is_file() else None
    return {"bytes": sum(p.stat().st_size for p in files), "shard_bytes": sum(p.stat().st_size for p in shards),
            "shards": len(shards), "runs": runs, "numerics": numerics}


def measure_generation(name: str, scratch: Path, jobs: int) -> dict:
    out = scratch / name
    if out.exists():
        shutil.rmtree(out)
    cmd = [sys.executable, "-m", "gearfaultgen", "generate", f"datasets/{name}.toml", "--out", str(out),
           "--jobs", str(jobs)]
    print(f"== {' '.join(cmd[1:])}", flush=True)
    r = run_measured(cmd, scratch / f"{name}.log")
    folder = _folder(out)
    est = parse_estimates(r.pop("log"))
    res = {"command": " ".join(["python"] + cmd[1:]).replace(str(scratch), "SCRATCH"), **r, **folder,
           "estimates": est}
    spent_cpu = (est.get("spent") or {}).get("worker_cpu_s")
    acc = {}
    for which in ("plan", "measured"):
        e = est.get(which) or {}
        if e.get("bytes"):
            acc[f"{which}_bytes_error"] = e["bytes"] / folder["bytes"] - 1
        if e.get("cpu_s") and spent_cpu:
            acc[f"{which}_cpu_error"] = e["cpu_s"] / spent_cpu - 1
    res["accuracy"] = acc
    print(f"   {fmt_duration(r['wall_s'])} wall, {r['cpu_s']:.0f} CPU-s, {fmt_bytes(folder['bytes'])}; "
          + ", ".join(f"{k} {v:+.0%}" for k, v in acc.items()), flush=True)
    return res


def measure_physics_lr(scratch: Path) -> dict:
    dataset = scratch / "default"
    if not (dataset / "manifest.csv").is_file():
        raise SystemExit("bench_docs: physics_lr trains on the default built by this script (run it with default)")
    run_dir = scratch / "runs" / "physics_lr_split_seed0"
    cmd = [sys.executable, "-m", "baselines.train", "--dataset", str(dataset), "--model", "physics_lr", "--protocol",
           "split", "--seed", "0", "--window", "16384", "--out", str(run_dir), "--force"]
    print(f"== {' '.join(cmd[1:])}", flush=True)
    r = run_measured(cmd, scratch / "physics_lr.log")
    r.pop("log")
    result = json.loads((run_dir / "result.json").read_text())
    res = {"command": " ".join(["python"] + cmd[1:]).replace(str(scratch), "SCRATCH"), **r,
           "train_seconds": result.get("train_seconds"), "test_macro_f1": result["test"]["macro_f1"],
           "test_accuracy": result["test"]["accuracy"]}
    print(f"   {fmt_duration(r['wall_s'])} wall, {r['cpu_s']:.0f} CPU-s; test macro-F1 {res['test_macro_f1']:.4f}",
          flush=True)
    return res


# ----------------------------------------------------------------------------- values for the docs
def values(data: dict) -> dict:
    """``key -> {"value", "unit", "text"}``: what the docs' spans show."""
    v: dict = {}
    m = data["machine"]
    v["machine"] = _value(m["cpu_model"], "", f"{m['cores']}-core {m['cpu_model']}")
    v["date"] = _value(data["date"], "", data["date"])
    for name, g in data.get("generation", {}).items():
        v[f"{name}.wall"] = _value(round(g["wall_s"], 1), "s", fmt_duration(g["wall_s"]))
        v[f"{name}.cpu"] = _value(round(g["cpu_s"], 1), "CPU-s", f"{g['cpu_s']:.0f} CPU-s")
        v[f"{name}.bytes"] = _value(g["bytes"], "B", fmt_bytes(g["bytes"]))
        if g.get("runs"):
            v[f"{name}.cpu_per_run"] = _value(round(g["cpu_s"] / g["runs"], 3), "CPU-s",
                                              f"{g['cpu_s'] / g['runs']:.2f} CPU-s")
    if "default" in data.get("generation", {}):
        wall = data["generation"]["default"]["wall_s"]
        v["default.target_3min"] = _value(wall <= 180, "", "met" if wall <= 180 else "not met")
    p = data.get("physics_lr")
    if p:
        v["physics_lr.wall"] = _value(round(p["wall_s"], 1), "s", fmt_duration(p["wall_s"]))
        v["physics_lr.cpu"] = _value(round(p["cpu_s"], 1), "CPU-s", f"{p['cpu_s']:.0f} CPU-s")
        v["physics_lr.test_macro_f1"] = _value(p["test_macro_f1"], "", f"{p['test_macro_f1']:.4f}")
    return v


def render_md(data: dict) -> str:
    m = data["machine"]
    simd = m["numpy_simd"]
    lines = ["# Measurements", "",
             "Generated by `scripts/bench_docs.py` (do not edit by hand): every timing and size the README, "
             "`datasets/README.md`, `baselines/README.md` and the leaderboard notes quote comes from here (their "
             "marked spans are filled from `docs/measurements.json` by `python scripts/bench_docs.py --render`).", "",
             f"Measured {data['date']} at commit `{m.get('git_commit')}` on a {m['cores']}-core {m['cpu_model']} "
             f"({m.get('memory_gib')} GiB; {m['platform']}); NumPy SIMD baseline {', '.join(simd.get('baseline') or [])}"
             f", found {', '.join(simd.get('found') or []) or 'none'}, not found "
             f"{', '.join(simd.get('not_found') or []) or 'none'}. Load average (1 min) "
             f"{data['load_before'][0]:.2f} before, {data['load_after'][0]:.2f} after"
             + (f"; {data['note']}" if data.get("note") else "") + ".", "",
             "Versions: " + ", ".join(f"{k} {v}" for k, v in m["versions"].items() if v) + ".", ""]
    gens = data.get("generation", {})
    if gens:
        lines += ["## Dataset generation", "",
                  "Wall clock and CPU time of the whole command (its worker processes included); bytes of the "
                  "whole dataset folder (shards, manifest, checksums, data card).", "",
                  "| recipe | command | runs | shards | wall | CPU | CPU per run | on disk | numerics |",
                  "|---|---|---|---|---|---|---|---|---|"]
        for name, g in gens.items():
            num = g.get("numerics") or {}
            lines.append(f"| {name} | `{g['command']}` | {g['runs']} | {g['shards']} | {fmt_duration(g['wall_s'])} | "
                         f"{g['cpu_s']:.0f} CPU-s | {g['cpu_s'] / max(g['runs'] or 1, 1):.2f} CPU-s | "
                         f"{fmt_bytes(g['bytes'])} | {num.get('mode', '?')} {num.get('level', '')} |")
        lines += ["", "The estimates `generate` prints, against what was then written (the folder) and spent (CPU "
                  "seconds of the shards in the workers, from its closing `spent:` line):", "",
                  "| recipe | plan: disk | plan: CPU | measured on the first shards: disk | ... CPU | written | "
                  "spent in the workers |", "|---|---|---|---|---|---|---|"]
        for name, g in gens.items():
            e, a = g["estimates"], g["accuracy"]

            def cell(which, what, err, e=e, a=a):
                x = (e.get(which) or {}).get(what)
                if x is None:
                    return "-"
                shown = fmt_bytes(x) if what == "bytes" else fmt_duration(x)
                return f"{shown} ({a[err]:+.0%})" if err in a else shown

            spent = (e.get("spent") or {}).get("worker_cpu_s")
            lines.append(f"| {name} | {cell('plan', 'bytes', 'plan_bytes_error')} | "
                         f"{cell('plan', 'cpu_s', 'plan_cpu_error')} | "
                         f"{cell('measured', 'bytes', 'measured_bytes_error')} | "
                         f"{cell('measured', 'cpu_s', 'measured_cpu_error')} | {fmt_bytes(g['bytes'])} | "
                         f"{f'{spent:.1f} CPU-s' if spent is not None else '-'} |")
        lines.append("")
    p = data.get("physics_lr")
    if p:
        lines += ["## Training", "", "| what | command | wall | CPU | fit (`train_seconds`) | test macro-F1 |",
                  "|---|---|---|---|---|---|",
                  f"| physics_lr, default, `split`, seed 0 | `{p['command']}` | {fmt_duration(p['wall_s'])} | "
                  f"{p['cpu_s']:.0f} CPU-s | {p['train_seconds']:.1f} s | {p['test_macro_f1']:.4f} |", ""]
    lines += ["## Values the docs quote", "", "| key | text |", "|---|---|"]
    lines += [f"| `{k}` | {v['text']} |" for k, v in data["values"].items()]
    return "\n".join(lines) + "\n"


# ----------------------------------------------------------------------------- the docs' spans
def doc_files(root: Path = ROOT) -> list[Path]:
    files = []
    for pattern in DOCS:
        files += sorted(root.glob(pattern))
    return files


def render_docs(data: dict, root: Path = ROOT) -> list[Path]:
    """Fill every marked span of :data:`DOCS` from ``data["values"]``; the files changed."""
    vals = data["values"]
    changed = []
    for path in doc_files(root):
        text = path.read_text()

        def sub(m, path=path):
            key = m.group("key")
            if key not in vals:
                raise SystemExit(f"bench_docs: {path.relative_to(root)} marks `{key}`, which "
                                 f"docs/measurements.json does not hold (keys: {', '.join(sorted(vals))})")
            return f"<!-- measured:{key} -->{vals[key]['text']}<!-- /measured -->"

        new = SPAN.sub(sub, text)
        if new != text:
            path.write_text(new)
            changed.append(path)
    return changed


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", default="default,physics_lr,tiny,hard,cross-gearbox",
                    help=f"comma-separated subset of {', '.join(TASKS)}, measured in that order")
    ap.add_argument("--jobs", type=int, default=2, help="generate --jobs (default 2, as make dataset)")
    ap.add_argument("--scratch", default="/tmp/measure", help="where the datasets are built (default /tmp/measure)")
    ap.add_argument("--json", default=str(JSON_PATH), help="default docs/measurements.json")
    ap.add_argument("--md", default=str(MD_PATH), help="default docs/measurements.md")
    ap.add_argument("--no-docs", action="store_true", help="do not fill the docs' spans")
    ap.add_argument("--render", action="store_true", help="measure nothing: render --md and the spans from --json")
    ap.add_argument("--note", default="", help="a remark kept with the measurement (e.g. how idle the machine was)")
    args = ap.parse_args(argv)
    if args.render:
        data = json.loads(Path(args.json).read_text())
        data["values"] = values(data)
    else:
        only = [t.strip() for t in args.only.split(",") if t.strip()]
        bad = [t for t in only if t not in TASKS]
        if bad:
            ap.error(f"--only {','.join(bad)}: not one of {', '.join(TASKS)}")
        scratch = Path(args.scratch)
        scratch.mkdir(parents=True, exist_ok=True)
        data = {"generated_by": "scripts/bench_docs.py", "date": _dt.date.today().isoformat(),
                "load_before": list(os.getloadavg()), "machine": machine(), "note": args.note, "generation": {}}
        for task in only:  # in the order given (the default first: physics_lr trains on it)
            if task == "physics_lr":
                data["physics_lr"] = measure_physics_lr(scratch)
            else:
                data["generation"][task] = measure_generation(task, scratch, args.jobs)
            data.setdefault("load_during", []).append([task, list(os.getloadavg())])
        data["load_after"] = list(os.getloadavg())
        data["values"] = values(data)
        Path(args.json).write_text(json.dumps(data, indent=1, sort_keys=False) + "\n")
        print(f"wrote {args.json}")
    Path(args.md).write_text(render_md(data))
    print(f"wrote {args.md}")
    if not args.no_docs:
        changed = render_docs(data)
        for p in changed:
            print(f"filled {p.relative_to(ROOT)}")
        if any(p.name.endswith(".notes.md") for p in changed):  # the notes are copied into the leaderboard
            subprocess.run([sys.executable, str(ROOT / "scripts" / "make_leaderboard.py")], cwd=ROOT, check=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
