"""docs/measured-data.md's walk-through runs as written: every command of its fenced `sh` block, in order, in an
empty folder laid out like the repository root (the `baselines` package, `scripts/make_leaderboard.py` and
`docs/examples/rig.toml` copied in), `gearfaultgen` as `python -m gearfaultgen` and `python` as this interpreter.
Each must exit 0; then the files the walk-through promises are checked against what it says about them (no ADC
clipping, the recordings' operating point in the calibrated config, a transfer score, a leaderboard of its own),
and the copied `baselines/` (the tracked results and LEADERBOARD.md) must be left as they were."""
from __future__ import annotations

import glob
import hashlib
import json
import os
import re
import resource
import shlex
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
DOC = REPO / "docs" / "measured-data.md"
HEADING = "## Walk-through"
ALLOWED = {"gearfaultgen", "python", "cp"}
CPU_BUDGET_S = 90.0  # the brief: under about a minute on one core; measured about 40 s


def walkthrough_commands(text: str) -> list[list[str]]:
    """The commands of the first ```sh block after the walk-through heading: continuation lines joined,
    comments dropped, split as the shell splits them (no variables, pipes or redirections are used)."""
    start = text.index(HEADING)
    m = re.search(r"^```sh\n(.*?)^```", text[start:], re.S | re.M)
    assert m, f"no ```sh block after {HEADING!r} in {DOC}"
    joined = re.sub(r"\\\n", " ", m.group(1))
    commands = [shlex.split(line, comments=True) for line in joined.splitlines()]
    return [c for c in commands if c]


def _argv(words: list[str], cwd: Path) -> list[str]:
    head, rest = words[0], words[1:]
    assert head in ALLOWED, f"the walk-through uses {head!r}; the test runs only {sorted(ALLOWED)}"
    expanded = []
    for w in rest:  # glob like the shell (sorted; a pattern without match stays as written)
        hits = sorted(glob.glob(w, root_dir=cwd)) if any(ch in w for ch in "*?[") else []
        expanded += hits or [w]
    if head == "gearfaultgen":
        return [sys.executable, "-m", "gearfaultgen", *expanded]
    if head == "python":
        return [sys.executable, *expanded]
    return ["cp", *expanded]


def _digests(folder: Path) -> dict[str, str]:
    return {str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(folder.rglob("*")) if p.is_file() and "__pycache__" not in p.parts}


def test_commands_are_extracted():
    cmds = walkthrough_commands(DOC.read_text())
    assert [c[0] for c in cmds].count("gearfaultgen") >= 8
    tools = {c[1] for c in cmds if c[0] == "gearfaultgen"}
    assert {"simulate", "export", "import", "calibrate", "generate"} <= tools
    assert not any(c[:2] == ["make", "leaderboard"] for c in cmds)
    # the leaderboard is rendered for the walk-through's own results, not into the tracked baselines/
    board = [c for c in cmds if c[:2] == ["python", "scripts/make_leaderboard.py"]]
    assert board and "--results" in board[0] and "--out" in board[0]
    assert all("baselines/" not in " ".join(c[2:]) for c in cmds if c[0] == "python")


@pytest.mark.slow
def test_walkthrough_runs_as_written(tmp_path):
    work = tmp_path / "clone"
    work.mkdir()
    shutil.copytree(REPO / "baselines", work / "baselines", ignore=shutil.ignore_patterns("__pycache__"))
    (work / "scripts").mkdir()
    shutil.copy2(REPO / "scripts" / "make_leaderboard.py", work / "scripts")
    (work / "docs" / "examples").mkdir(parents=True)
    shutil.copy2(REPO / "docs" / "examples" / "rig.toml", work / "docs" / "examples")
    tracked = _digests(work / "baselines")
    env = {**os.environ, "PYTHONHASHSEED": "0", "OMP_NUM_THREADS": "1", "MPLBACKEND": "Agg"}
    env.pop("PYTHONPATH", None)  # `python -m baselines.train` must find the package in the working folder
    cpu0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    wall0 = time.perf_counter()
    stderr = []
    for words in walkthrough_commands(DOC.read_text()):
        argv = _argv(words, work)
        t0 = time.perf_counter()
        p = subprocess.run(argv, cwd=work, env=env, capture_output=True, text=True, timeout=600)
        print(f"{time.perf_counter() - t0:6.1f} s  {shlex.join(words)[:110]}")
        assert p.returncode == 0, f"`{shlex.join(words)}` exited {p.returncode}:\n{p.stdout[-2000:]}\n{p.stderr[-2000:]}"
        stderr.append(p.stderr)
    cpu1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (cpu1.ru_utime - cpu0.ru_utime) + (cpu1.ru_stime - cpu0.ru_stime)
    print(f"walk-through: {cpu:.1f} s CPU, {time.perf_counter() - wall0:.1f} s wall")

    import h5py

    from gearfaultgen import load_config
    from gearfaultgen.io import read_manifest, verify_dataset

    # step 0: the recordings are not clipped (the doc says so), and no command warned about clipping
    raw = sorted((work / "data" / "rig-raw").glob("*.h5"))
    assert len(raw) == 2
    for f in raw:
        with h5py.File(f, "r") as h:
            assert float(h["sensor"].attrs["clipped_fraction"]) == 0.0
            assert h.attrs["operating.input_speed_rpm"] == 1500.0 and h.attrs["operating.load_torque_nm"] == 80.0
    assert not any("clipped" in e for e in stderr)
    # step 1: the measured dataset, with the operating point read from the CSV preamble
    rig = work / "data" / "rig"
    assert verify_dataset(rig) == []
    m = read_manifest(rig)
    assert list(m["label_name"]) == ["healthy", "crack_1mm"] and set(m["source"]) == {"measured"}
    assert set(m["input_speed_rpm"]) == {1500.0} and set(m["load_torque_nm"]) == {80.0}
    # step 2: the calibrated config is at the recording's point, not the preset's 132 rpm / 100 N m
    cal = load_config(work / "data" / "calibrated.toml")
    assert cal.operating.input_speed_hz * 60 == pytest.approx(1500.0) and cal.operating.load_torque_n_m == 80.0
    assert abs(cal.mesh.accuracy_grade - 7) <= 1  # the recordings' hidden grade, within the documented +-1
    assert (work / "data" / "calibration.png").stat().st_size > 1000
    # step 3: the training set, unclipped, at the rig's rate and point
    sim = read_manifest(work / "data" / "rig-sim")
    assert set(sim["label_name"]) == {"healthy", "crack_1mm"} and len(sim) == 8
    assert (sim["clipped_fraction"].astype(float) == 0).all()
    assert set(sim["input_speed_rpm"].round(6)) == {1500.0}
    # step 4: a transfer score, in a leaderboard of the walk-through's own
    metrics = json.loads((work / "runs" / "rig_wdcnn_s0" / "metrics.json").read_text())
    assert metrics["transfer"]["n_runs"] == 2 and 0.0 <= metrics["transfer"]["macro_f1"] <= 1.0
    results = list((work / "runs" / "rig-results").glob("*_transfer-rig_seed0.json"))
    assert len(results) == 1
    board = (work / "runs" / "rig-results" / "LEADERBOARD.md").read_text()
    assert "Transfer (train on simulation, test on measurement)" in board
    assert any(line.startswith("| wdcnn") and "rig-sim" in line for line in board.splitlines())  # the transfer row
    # nothing written into the tracked baselines/ (its results and LEADERBOARD.md)
    assert _digests(work / "baselines") == tracked
    assert cpu < CPU_BUDGET_S, f"the walk-through took {cpu:.0f} s of CPU; keep it under {CPU_BUDGET_S:g} s"
