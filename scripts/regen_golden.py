"""Regenerate the golden reference outputs in tests/golden/data/ (`make golden-update`).

Golden files pin reviewed outputs of the whole chain on the `paper-4p` preset, so that any change of
the physics shows up as a diff to review. After regenerating: `git diff tests/golden/data`, check that
every change is intended and explained in the commit message, then commit.

A case whose stored file still matches the new output within the tolerance of tests/golden/test_golden.py
is kept as it is (the last bits differ between CPUs: rewriting it would only churn them); a new case, a changed
summary or one outside its tolerance is written. `--all` rewrites every file, `--case NAME` (repeatable) only
those cases. Where a tolerance comes from, and how to re-measure it when a case changes:
scripts/golden_spread.py.

    .venv/bin/python scripts/regen_golden.py                 # = make golden-update
    .venv/bin/python scripts/regen_golden.py --case sensor_paper_4p --all
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests" / "golden"))

from golden_cases import CASES  # noqa: E402
from test_golden import RTOL, _compare  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--case", action="append", choices=sorted(CASES), help="only this case (repeatable)")
    ap.add_argument("--all", action="store_true", help="rewrite the files even where they still match")
    args = ap.parse_args()
    out = ROOT / "tests" / "golden" / "data"
    out.mkdir(parents=True, exist_ok=True)
    for name in args.case or list(CASES):
        path = out / f"{name}.json"
        value = CASES[name]()
        if path.exists() and not args.all:
            try:
                _compare(value, json.loads(path.read_text()), RTOL[name], name)
            except AssertionError:
                pass
            else:
                print(f"kept {path.relative_to(ROOT)} (matches within its tolerance)")
                continue
        path.write_text(json.dumps(value, indent=1, sort_keys=True) + "\n")
        print(f"wrote {path.relative_to(ROOT)}")


if __name__ == "__main__":
    main()
