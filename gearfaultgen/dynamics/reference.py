"""Reference integrator: the same equations of motion as first-order ODEs for ``scipy.integrate.solve_ivp``.

Used by the tests and the benchmark to cross-check the Newmark kernels. The backlash dead zone is
evaluated directly (``g(d) = d - b`` above ``b``, ``d + b`` below ``-b``, 0 between; mesh damping only in
contact), so no contact-state iteration is involved. With tooth-pair contact each pair's force is evaluated
directly as ``max(0, k_m (delta - e - b - g_m) + c_m (delta' - e' - g_m'))`` (the back side, when no pair pushes
and ``delta - e < -b``, as the lumped mesh), again without the kernel's active-set iteration.

References
----------
P. Virtanen et al., "SciPy 1.0", Nat. Methods 17, 261-272, 2020 (``solve_ivp``, RK45 of Dormand & Prince).
"""
from __future__ import annotations

import numpy as np

from . import _kernels
from ._setup import initial_state, kernel_inputs

__all__ = ["reference_rhs", "solve_reference"]


def reference_rhs(config, prep, *, warmup: float = 0.0, duration: float = 1.0):
    """``f(t, y)`` with ``y = [q, v]`` for the model prepared in ``prep`` (see :func:`._setup.prepare`)."""
    inp = kernel_inputs(config, prep, warmup=warmup, duration=duration, runaway_m=np.inf)
    model = prep.model
    d = model.mesh_vectors()
    db = model.bearing_vectors()
    minv = 1.0 / model.mass
    motion, mesh = inp.motion, inp.mesh
    mpr, cpr, bl = motion.mesh_per_rad, motion.cage_per_rad, inp.options.backlash_m
    te_sc = np.empty((2, mesh.te_nu.size))
    tab = inp.bearings.table
    s_b = tab.shape[2]
    kp, e, edot = np.empty(d.shape[0]), np.empty(d.shape[0]), np.empty(d.shape[0])
    pairs = mesh.pair_k.shape[0] > 0
    kpm, gpm, gdm = (np.zeros((d.shape[0], max(1, mesh.pair_k.shape[0]))) for _ in range(3))
    n = model.n_dof
    kc, cc, gyro, kom = model.k_const, model.c_const, model.gyro, model.k_omega
    mc, cb = model.mesh_damping, model.bearing_damping

    def rhs(t, y):
        q, v = y[:n], y[n:]
        phi, om, al = _kernels.carrier_motion(t, motion)
        x = mpr * phi
        _kernels.mesh_state(x, om, mpr, mesh, te_sc, kp, e, edot)
        delta = d @ q - e
        ddot = d @ v - edot
        if bl > 0:
            g = np.where(delta > bl, delta - bl, np.where(delta < -bl, delta + bl, 0.0))
            on = np.abs(delta) > bl
        else:
            g, on = delta, np.ones_like(delta, dtype=bool)
        fm = kp * g + np.where(on, mc * ddot, 0.0)
        if pairs:
            _kernels.pair_state(x, om, mpr, mesh, kpm, gpm, gdm)
            cpm = mesh.pair_c_per_k[:, None] * kpm
            f_pair = kpm * (delta[:, None] - bl - gpm) + cpm * (ddot[:, None] - gdm)
            drive = np.where((kpm > 0) & (f_pair > 0), f_pair, 0.0).sum(axis=1)
            pushing = ((kpm > 0) & (f_pair > 0)).any(axis=1)
            back = ~pushing & (delta < -bl)
            fm = np.where(pushing, drive, np.where(back, kp * (delta + bl) + mc * ddot, 0.0))
        force = prep.f0 + al * prep.f_acc - (cc + om * gyro) @ v - (kc - om * om * kom) @ q - d.T @ fm
        j, j1, fr = _kernels.periodic_interval(cpr * phi * s_b, s_b)
        for p in range(model.planets):
            k3 = tab[p, :, j] * (1.0 - fr) + tab[p, :, j1] * fr
            dq, dv = db[p] @ q, db[p] @ v
            fb = np.array([k3[0] * dq[0] + k3[1] * dq[1], k3[1] * dq[0] + k3[2] * dq[1]]) + cb * dv
            force -= db[p].T @ fb
        return np.concatenate([v, minv * force])

    return rhs


def solve_reference(config, prep, t_end: float, t_eval, *, method: str = "RK45", rtol: float = 1e-6,
                    atol: float | None = None, warmup: float = 0.0, duration: float = 1.0):
    """Integrate from the static initial state to ``t_end``; returns the ``solve_ivp`` solution.

    ``atol`` defaults to ``rtol`` times the largest static mesh deflection (displacements) and the same
    over 1 ms for velocities.
    """
    from scipy.integrate import solve_ivp

    q0 = initial_state(prep, config)
    n = prep.model.n_dof
    y0 = np.concatenate([q0, np.zeros(n)])
    if atol is None:
        scale = float(np.abs(prep.model.mesh_vectors() @ q0).max())
        atol = np.concatenate([np.full(n, rtol * scale), np.full(n, rtol * scale / 1e-3)])
    rhs = reference_rhs(config, prep, warmup=warmup, duration=duration)
    return solve_ivp(rhs, (0.0, t_end), y0, method=method, rtol=rtol, atol=atol, t_eval=t_eval)
