"""Golden tier: the chain's outputs on `paper-4p` against reviewed reference files.

These are regression checks, not physics truth (that lives in tests/unit and tests/literature): a
failure means the physics changed. If the change is intended, run `make golden-update`, review the
diff of tests/golden/data/*.json and commit it with the reason.

The references must hold on any CPU. Last bits differ between CPUs (NumPy's SIMD dispatch, OpenBLAS's
per-CPU kernels, glibc's FMA variants of libm), so no tolerance is bitwise: each is set comfortably above
the largest relative difference that scripts/golden_spread.py measures between the native run and every
combination of the emulated older CPUs (NPY_DISABLE_CPU_FEATURES at NumPy's baseline, OPENBLAS_CORETYPE=Nehalem,
GLIBC_TUNABLES without AVX2/FMA) and gearfaultgen's portable numerics (those plus numba for x86-64-v2, under
which `make test-lowered` reruns this tier), and far enough below what a 1 % change of a physical parameter does
(`scripts/golden_spread.py --override KEY=VALUE`). Measured 2026-12-22 on an AMD EPYC (AVX2; numpy 2.4.6,
scipy 1.17.1, numba 0.68.1); entry by entry, |a - b| / |b|.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from golden_cases import CASES

DATA = Path(__file__).with_name("data")
#: Relative tolerance per case, or per quantity (a dict keyed by the summary's keys). Each comment gives the
#: largest measured difference across the emulated CPUs (scripts/golden_spread.py) and what the tolerance still sees.
RTOL = {
    # Deterministic: one eigh of a 21 x 21 system. 1.5e-14 across the emulated CPUs (OpenBLAS Nehalem
    # kernels), 2.2e-14 against the file written on another machine; 1e-9 is 4e4 times that, and a 1 %
    # stiffer steel moves the frequencies by up to 0.5 % (0.01 %: 5e-5). (The rigid-body eigenvalue, +-1e-6 rad^2/s^2 with a CPU-
    # dependent sign, is zeroed by modal_analysis below 1e-9 of the largest, so its 0 Hz is exact everywhere.)
    "modes_paper_4p": 1e-9,
    # Deterministic quadrature of the potential-energy model: bit-identical under every emulation, 2.1e-16
    # against the file written on another machine; 1e-9 as for the modes (1 % steel: 1 % stiffness).
    "stiffness_paper_4p": 1e-9,
    # Time integration where no mesh separates (golden_cases.SENSOR_LOAD_N_M): the dynamics channels (stored
    # float32) are bit-identical under every emulation, the sensor quantities move by at most 2.9e-9 (harmonic
    # amplitudes, through OpenBLAS in the transfer path), 1.1e-10 (RMS), 4.7e-12 (peak). 1e-6 is 340 times the
    # largest and 16 times a float32 rounding flip of every recorded sample (6e-8); the 2 mm crack itself moves
    # the harmonic amplitudes by 6e-6 to 1.3e-4 and the RMS by 1.4e-4; +1 % of steel stiffness, mesh damping,
    # bearing clearance, backlash, speed or this case's load changes some quantity by 3e-3 to 0.8 (0.01 % of
    # steel stiffness: 2e-4).
    "sensor_paper_4p": 1e-6,
    # Chaotic light-load rattle, by averages only (golden_cases.rattle_paper_4p). Spread over 15 trajectories
    # (native, the 3 distinct ones of the 7 emulations and 12 runs with the load nudged by 1-12 ulp, which
    # scrambles the rattle the same way): separated share up to 1.7e-3 (typically 7e-4), per-mesh mean force
    # up to 2.7e-4 (typically 1.2e-4), sun-planet force sum up to 4.5e-7 (torque balance). Tolerances 6, 7 and
    # 11 times the largest of them. A 1 % change of load or speed moves the mean forces by 1.2-1.8 % (fails); a 1 %
    # change of steel stiffness, mesh damping, clearance or backlash stays inside the chaotic spread here (the
    # stiffness, modes and sensor cases see those).
    "rattle_paper_4p": {"separated_fraction": 1e-2, "mean_mesh_force_n": 2e-3, "sun_planet_mean_force_sum_n": 5e-6},
}


def _compare(got, want, rtol, path="") -> None:
    if isinstance(want, dict):
        assert set(got) == set(want), f"{path}: keys differ"
        for k in want:
            sub = rtol[k] if isinstance(rtol, dict) and k in rtol else rtol
            _compare(got[k], want[k], sub, f"{path}.{k}")
    elif isinstance(rtol, dict):
        raise KeyError(f"{path}: no tolerance for this quantity in RTOL")
    elif isinstance(want, list) and want and isinstance(want[0], str):
        assert got == want, path
    elif isinstance(want, (list, float, int)):
        g, w = np.asarray(got, dtype=float), np.asarray(want, dtype=float)
        assert g.shape == w.shape, f"{path}: shape {g.shape} != {w.shape}"
        scale = np.max(np.abs(w)) if w.size else 1.0
        np.testing.assert_allclose(g, w, rtol=rtol, atol=rtol * scale * 1e-3, err_msg=path)
    else:
        assert got == want, path


@pytest.mark.parametrize("name", sorted(CASES))
def test_golden(name):
    path = DATA / f"{name}.json"
    if not path.exists():
        pytest.fail(f"{path} is missing: run `make golden-update` and review the new file")
    _compare(CASES[name](), json.loads(path.read_text()), RTOL[name], name)
