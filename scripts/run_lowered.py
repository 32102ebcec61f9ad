"""Run pytest with lowered numerics, as an older CPU would compute (`make test-lowered`).

Last bits of floating-point results differ between CPUs, and every tolerance of the numeric test tiers must hold
on any of them. This starts pytest with the environment of gearfaultgen's portable numerics
(:func:`gearfaultgen.numerics.portable_environment`): NumPy's SIMD dispatch at its x86-64-v2 baseline, OpenBLAS's
Nehalem kernels, glibc's libm without its AVX/AVX2/FMA variants and numba compiled for x86-64-v2 (the variables
are read at process start). Before it starts the tests, a child started the same way must report portable
numerics (:func:`gearfaultgen.numerics.require`: NumPy's loops, every loaded OpenBLAS's kernel and numba's
target, as asked from the libraries). The child must also show that the dynamic loader stopped activating the
x86-64-v3 level (`ld.so --list-diagnostics`): glibc ignores a tunable it does not know, without a word.

    .venv/bin/python scripts/run_lowered.py tests/unit tests/golden tests/literature
"""
from __future__ import annotations

import os
import subprocess
import sys

_CHILD = r"""
import subprocess, sys
from gearfaultgen.numerics import require
print("lowered numerics:", require("portable", "the test process").describe())
for ld in ("/lib64/ld-linux-x86-64.so.2", "/lib/ld-linux-x86-64.so.2"):
    try:
        text = subprocess.run([ld, "--list-diagnostics"], capture_output=True, text=True, timeout=10).stdout
    except OSError:
        continue
    d = dict(line.split("=", 1) for line in text.splitlines() if "=" in line)
    if "dl_hwcaps_subdirs_active" in d:
        names = d["dl_hwcaps_subdirs"].strip('"').split(":")  # bit i of the mask: the i-th listed level
        active = [n for i, n in enumerate(names) if int(d["dl_hwcaps_subdirs_active"], 16) >> i & 1]
        print("glibc hwcaps levels active:", ", ".join(active) or "none")
        if "x86-64-v3" in active:
            sys.exit("run_lowered: GLIBC_TUNABLES did not take effect (the loader still activates x86-64-v3)")
    break
"""


def main(argv: list[str]) -> int:
    from gearfaultgen.numerics import portable_environment

    env = portable_environment()
    subprocess.run([sys.executable, "-c", _CHILD], env=env, check=True)
    os.execve(sys.executable, [sys.executable, "-m", "pytest", *argv], env)
    return 0  # not reached


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
