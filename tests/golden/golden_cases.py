"""The golden cases: functions returning plain JSON-able summaries of reviewed outputs.

Each summary is small (scalars and short lists) so a diff is readable in review. Regenerate with
`make golden-update` (scripts/regen_golden.py).

Every case must hold on any CPU at its tolerance in test_golden.py (last bits of NumPy's SIMD loops, OpenBLAS
kernels and glibc's libm differ between CPUs; scripts/golden_spread.py measures how far each quantity moves
under those differences, emulated). So a time integration is pinned only where the dynamics are not chaotic,
i.e. no mesh loses contact (:func:`sensor_paper_4p`, which records that premise); the preset's own light load,
where the planets rattle, is compared by averages that the rattle does not scramble (:func:`rattle_paper_4p`).
"""
from __future__ import annotations

import dataclasses

import numpy as np

#: Carrier load of the sensor case, N m (the preset's speed, 132 rpm). Not the preset's 100 N m: there the
#: grade-6 runout lifts the planets off their meshes (out of contact in 37 % of the solver steps, all meshes
#: pooled, in this 0.25 s run), the rattle is chaotic and the last-bit differences between CPUs grow to 0.7 % in the mean DTE,
#: 4 % in the sensor RMS, 6 % in its peak and a factor 8 in single mesh-harmonic lines (scripts/golden_spread.py,
#: native against the emulated CPUs). 0.12 % still separate at 1000 N m, none at 1500 N m (seed 0), where the
#: smallest instantaneous mesh force is 561 N (24 % of that mesh's mean): a linear time-varying system, in which
#: the same differences stay below 3e-9. The summary records the premise (``separated_fraction`` 0 on every
#: mesh, ``min_mesh_force_n``), so a change that brings back contact loss fails on it by name.
SENSOR_LOAD_N_M = 1500.0


def _config(load_torque_n_m: float | None = None, **solver):
    from gearfaultgen import load_config

    cfg = load_config("paper-4p")
    if solver:
        cfg = cfg.replace(solver=dataclasses.replace(cfg.solver, **solver))
    if load_torque_n_m is not None:
        cfg = cfg.replace(operating=dataclasses.replace(cfg.operating, load_torque_n_m=load_torque_n_m))
    return cfg


def _step_mesh_forces(cfg, seed: int) -> np.ndarray:
    """Mesh forces (2N, n) at every solver step (no anti-alias filter): exactly 0 where a mesh is out of contact.

    The same excitation as :func:`gearfaultgen.simulation.simulate` with ``seed`` (the transmission-error phases
    are drawn from the run generator's child); meshes 0..N-1 are sun-planet, N..2N-1 ring-planet.
    """
    from gearfaultgen.dynamics import simulate_dynamics
    from gearfaultgen.simulation import excitation_generator

    d = simulate_dynamics(cfg, record_rate_hz=float(round(1.0 / cfg.solver.time_step_s)), antialias=False,
                          store_states=False, rng=excitation_generator(np.random.default_rng(seed)))
    return np.asarray(d.mesh_force_n, dtype=float)


def modes_paper_4p() -> dict:
    from gearfaultgen.dynamics import modal_analysis

    m = modal_analysis(_config())
    return {"frequencies_hz": [float(f) for f in m.frequencies_hz], "mode_types": list(m.mode_types)}


def stiffness_paper_4p() -> dict:
    from gearfaultgen.mesh import build_mesh_stiffness
    from gearfaultgen.simulation import with_crack_depth

    out = {}
    for depth in (0.0, 1.5):
        ms = build_mesh_stiffness(with_crack_depth(_config(), depth))
        out[f"crack_{depth}mm"] = {
            "contact_ratio": [float(c) for c in ms.contact_ratio],
            "period_cycles": [int(p) for p in ms.period_cycles],
            "phase_cycles": [float(p) for p in ms.phase_cycles],
            "mean_n_per_m": [float(v) for v in ms.mean()],
            "min_n_per_m": [float(ms.pair_table(p).min()) for p in range(ms.n_pairs)],
            "max_n_per_m": [float(ms.pair_table(p).max()) for p in range(ms.n_pairs)],
        }
    return out


def sensor_paper_4p() -> dict:
    """A short run at the preset's speed and :data:`SENSOR_LOAD_N_M`, healthy and cracked: sensor RMS and peak, the
    amplitudes at mesh harmonics 11-15, mean DTE and mesh-force spread, and the mesh contact (none separates)."""
    from gearfaultgen.kinematics import kinematics_from_config
    from gearfaultgen.simulation import simulate, with_crack_depth

    cfg = _config(SENSOR_LOAD_N_M, duration_s=0.25, warmup_s=0.1)
    f_m = kinematics_from_config(cfg).mesh_hz
    out = {}
    for depth in (0.0, 2.0):
        r = simulate(with_crack_depth(cfg, depth), seed=0, store_states=False)
        x = r.sensor.clean[0]
        spec = np.abs(np.fft.rfft(x)) * 2 / x.size
        f = np.fft.rfftfreq(x.size, 1 / r.sensor.fs_hz)
        out[f"crack_{depth}mm"] = {
            "rms_m_s2": float(np.sqrt(np.mean(x ** 2))),
            "peak_m_s2": float(np.abs(x).max()),
            "mesh_harmonic_amplitudes": [float(spec[np.argmin(np.abs(f - k * f_m))]) for k in range(11, 16)],
            "dte_mean_m": [float(v) for v in r.dynamics.dte_m.mean(axis=1)],
            "mesh_force_std_n": [float(v) for v in r.dynamics.mesh_force_n.std(axis=1)],
        }
        f = _step_mesh_forces(with_crack_depth(cfg, depth), seed=0)
        out[f"crack_{depth}mm"]["separated_fraction"] = [float(v) for v in np.mean(f == 0.0, axis=1)]
        out[f"crack_{depth}mm"]["min_mesh_force_n"] = [float(v) for v in f.min(axis=1)]
    return out


def rattle_paper_4p() -> dict:
    """The preset's own operating point (132 rpm, 100 N m), where the planets rattle, by averages over 1 s.

    The trajectory there is chaotic (see :data:`SENSOR_LOAD_N_M`): its waveform, peaks and spectral lines differ
    between CPUs, so only averages are kept, each with its own tolerance in test_golden.py: the share of solver
    steps a mesh is out of contact (all meshes pooled), the mean force of each mesh (the load sharing) and the sum of
    the sun-planet mean forces (set by the torque balance, the sun torque over its base radius).
    """
    cfg = _config(duration_s=1.0, warmup_s=0.1)
    f = _step_mesh_forces(cfg, seed=0)
    n_pl = cfg.planets
    return {"separated_fraction": float(np.mean(f == 0.0)),
            "mean_mesh_force_n": [float(v) for v in f.mean(axis=1)],
            "sun_planet_mean_force_sum_n": float(f[:n_pl].mean(axis=1).sum())}


CASES = {"modes_paper_4p": modes_paper_4p, "stiffness_paper_4p": stiffness_paper_4p,
         "sensor_paper_4p": sensor_paper_4p, "rattle_paper_4p": rattle_paper_4p}
