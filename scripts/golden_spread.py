"""Measure how far the golden outputs move between CPUs, emulated on one machine (tolerance evidence).

Last bits of floating-point results differ between CPUs: NumPy dispatches its SIMD ufunc loops (np.tanh,
np.exp, ...) per CPU, OpenBLAS picks its kernels per CPU (gemm, solve, eigh), glibc's libm picks FMA or
non-FMA variants of exp/sin/pow. Each of these can be forced down at process start, which emulates an older
CPU's last bits here (:data:`EMULATIONS`). This script runs every golden case (tests/golden/golden_cases.py)
in a fresh interpreter under the native setting, under every combination of the emulations and under
gearfaultgen's portable numerics (all of them plus numba compiled for x86-64-v2, what `make test-lowered` uses),
and prints, per golden quantity, the largest relative difference from the native run; the golden tolerances in
tests/golden/test_golden.py are chosen from these numbers.

With ``--override KEY=VALUE`` (config TOML keys, e.g. ``material.youngs_modulus_gpa=208.06``) it runs the
native setting with that change to every config the golden cases build and reports which golden
comparisons would fail: the check that a tolerance is still tight enough to see a real physics change.

    .venv/bin/python scripts/golden_spread.py                    # spreads across the emulated CPUs
    .venv/bin/python scripts/golden_spread.py --override operating.load_torque_nm=1515
"""
from __future__ import annotations

import argparse
import itertools
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
GOLDEN = ROOT / "tests" / "golden"

#: Environment variables that lower one source of CPU-dependent rounding (set at process start).
EMULATIONS = {
    # NumPy's SIMD dispatch down to its baseline (numpy 2.4 feature-group names)
    "numpy-baseline": {"NPY_DISABLE_CPU_FEATURES": "X86_V3 X86_V4 AVX512_ICL AVX512_SPR"},
    # OpenBLAS kernels of an older core (the default here is Haswell)
    "openblas-nehalem": {"OPENBLAS_CORETYPE": "Nehalem"},
    # glibc's libm without its FMA/AVX2 variants
    "libm-nofma": {"GLIBC_TUNABLES": "glibc.cpu.hwcaps=-AVX2,-FMA,-AVX512F"},
}

#: Runs in the child interpreter: every golden case (with optional config overrides), as JSON on stdout.
_CHILD = r"""
import json, sys
sys.path.insert(0, sys.argv[1])
overrides = json.loads(sys.argv[2])
if overrides:
    import gearfaultgen
    _load = gearfaultgen.load_config
    gearfaultgen.load_config = lambda *a, **k: _load(*a, **k).with_overrides(overrides)
from golden_cases import CASES
print(json.dumps({name: fn() for name, fn in CASES.items()}))
"""


def combinations() -> dict[str, dict[str, str]]:
    """Every non-empty combination of :data:`EMULATIONS`, by name ("a+b"), and "portable" (gearfaultgen.numerics)."""
    from gearfaultgen.numerics import portable_variables

    out = {}
    names = list(EMULATIONS)
    for r in range(1, len(names) + 1):
        for combo in itertools.combinations(names, r):
            env = {}
            for n in combo:
                env.update(EMULATIONS[n])
            out["+".join(combo)] = env
    out["portable"] = portable_variables()
    return out


def run_cases(env_extra: dict[str, str], overrides: dict | None = None) -> dict:
    env = {k: v for k, v in os.environ.items() if k not in ("NPY_DISABLE_CPU_FEATURES", "OPENBLAS_CORETYPE",
                                                             "GLIBC_TUNABLES", "NUMBA_CPU_NAME", "NUMBA_CPU_FEATURES")}
    env.update(env_extra)
    out = subprocess.run([sys.executable, "-c", _CHILD, str(GOLDEN), json.dumps(overrides or {})], env=env,
                         check=True, capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def leaves(tree, path=""):
    """(path, numeric array) of every numeric leaf (strings and string lists are compared exactly)."""
    if isinstance(tree, dict):
        for k in sorted(tree):
            yield from leaves(tree[k], f"{path}.{k}" if path else k)
    elif isinstance(tree, list) and tree and isinstance(tree[0], str):
        yield path, tree
    else:
        yield path, np.asarray(tree, dtype=float)


def rel_diff(a, b) -> float:
    """Largest |a - b| / max|b| over the entries (the scale the golden comparison uses)."""
    if isinstance(b, list):
        return 0.0 if a == b else float("inf")
    scale = float(np.max(np.abs(b))) if b.size else 1.0
    return float(np.max(np.abs(a - b)) / scale) if scale else float(np.max(np.abs(a - b)))


def rel_diff_each(a, b) -> float:
    """Largest |a - b| / |b| entry by entry (zeros of b skipped)."""
    if isinstance(b, list):
        return 0.0 if a == b else float("inf")
    nz = b != 0
    return float(np.max(np.abs(a[nz] - b[nz]) / np.abs(b[nz]))) if nz.any() else 0.0


def spreads() -> None:
    native = run_cases({})
    runs = {name: run_cases(env) for name, env in combinations().items()}
    stored = {p.stem: json.loads(p.read_text()) for p in sorted((GOLDEN / "data").glob("*.json"))}
    ref = dict(leaves(native))
    cols = list(runs)
    print("largest relative difference from the native run, entry by entry (|a-b|/|b|), per golden quantity")
    print("columns: " + ", ".join(f"[{i}] {c}" for i, c in enumerate(cols)) + ", [max], [stored]")
    for path, want in ref.items():
        row = [rel_diff_each(dict(leaves(runs[c]))[path], want) for c in cols]
        st = dict(leaves(stored)).get(path)
        st_d = rel_diff_each(want, np.asarray(st, dtype=float) if not isinstance(want, list) else st) \
            if st is not None and np.shape(st) == np.shape(want) else float("nan")
        print(f"{path:58s} " + " ".join(f"{v:8.1e}" for v in row) + f" | {max(row):8.1e} | {st_d:8.1e}")


def perturbed(overrides: dict) -> None:
    sys.path.insert(0, str(GOLDEN))
    from test_golden import RTOL, _compare

    got = run_cases({}, overrides)
    for name, value in got.items():
        want = json.loads((GOLDEN / "data" / f"{name}.json").read_text())
        try:
            _compare(value, want, RTOL[name], name)
            verdict = "passes (the change is not seen)"
        except AssertionError as e:
            verdict = "FAILS: " + str(e).strip().splitlines()[0]
        worst = max(((rel_diff_each(a, b), p) for (p, a), (_, b) in zip(leaves(value), leaves(want))
                     if np.shape(a) == np.shape(b)), default=(0.0, ""))
        print(f"{name}: {verdict}; largest relative change {worst[0]:.2e} at {worst[1]}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--override", action="append", default=[], metavar="KEY=VALUE",
                    help="config TOML key (dotted) and a value (TOML/JSON literal); repeatable")
    args = ap.parse_args()
    if args.override:
        ov = {}
        for item in args.override:
            k, v = item.split("=", 1)
            ov[k] = json.loads(v)
        perturbed(ov)
    else:
        spreads()


if __name__ == "__main__":
    main()
