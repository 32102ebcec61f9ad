"""Newmark-beta step loop of the planetary model: pure functions on arrays, no config objects.

One implementation, :func:`newmark_loop`, written as explicit loops on arrays (sparse mesh and bearing
vectors, preallocated work arrays, nothing allocated inside the loop). :func:`newmark_kernel` returns it

- compiled: ``numba.njit(cache=True)`` applied lazily to the same code, with the linear solve done by
  :func:`solve_arrow` (the arrowhead static condensation of the planets, then an in-place LU of the central
  block; :func:`lu_solve`); or
- as plain Python/NumPy (``solver.use_numba = false``): the same code run by the interpreter, with the one
  genuinely different piece, the linear solve, done densely by ``numpy.linalg.solve``
  (:func:`solve_dense`), which in Python is far faster than the condensation loops and cross-checks them.
  About 1 ms per step: meant for tests and short checks.

Per step (average acceleration by default), at ``t_{n+1}``: speed, mesh position and cage position from
the speed profile; mesh stiffness from the periodic tables; bearing stiffness from its roller-pass
table (a defective bearing: from its 2-D defect table); then the effective system ``(K + a1 C + a0 M) q_{n+1} = r``
with the backlash contact state of every mesh fixed, solved and the states updated until they repeat (or the displacement change is below
the tolerance, or the iteration limit is reached). Mesh force with state s (+1 drive-side contact,
-1 back-side contact, 0 separated): ``k (delta - e - s b) + c (delta' - e')`` if s != 0 else 0, with
``delta`` the mesh deflection and ``e`` the transmission error. The speed-dependent matrices are rebuilt
only when the speed changes.

Inputs are named tuples (numba takes them as typed structs): :class:`KernelInputs` groups the constant
:class:`ModelArrays`, :class:`MeshArrays`, :class:`BearingArrays` and the scalars, :class:`Motion` (speed
profile and kinematics) and :class:`Options` (integrator and contact); :class:`State` is advanced in place and
:class:`Records` receives the recorded steps. Each field is defined once, here; :func:`._setup.kernel_inputs`
builds them by name. DOF indices come from :mod:`.dofs`.

Status codes: :data:`STATUS_OK`, :data:`STATUS_NON_FINITE` (non-finite state), :data:`STATUS_RUNAWAY`
(runaway DTE).

References
----------
N. M. Newmark, "A method of computation for structural dynamics", J. Eng. Mech. Div. ASCE 85(3), 1959.
E. L. Wilson, *Three-Dimensional Static and Dynamic Analysis of Structures*, CSI, 2002, ch. 10 (static
condensation).
"""
from __future__ import annotations

import math
import types
from typing import NamedTuple

import numpy as np

from .dofs import CARRIER_U, CARRIER_X, CARRIER_Y, PER_BODY, SUN_U, SUN_X, SUN_Y

__all__ = ["ANGLE_ROWS", "BearingArrays", "KernelInputs", "MeshArrays", "ModelArrays", "Motion", "Options",
           "PROFILE_CODES", "Records", "STATUS_NON_FINITE", "STATUS_OK", "STATUS_RUNAWAY", "SUPPORT_DOF", "State",
           "carrier_motion", "lu_solve", "mesh_state", "newmark_constants", "newmark_kernel", "newmark_loop",
           "periodic_interval", "solve_arrow", "solve_dense"]

STATUS_OK, STATUS_NON_FINITE, STATUS_RUNAWAY = 0, 1, 2
#: Speed profiles (:attr:`Motion.profile`).
PROFILE_CONSTANT, PROFILE_RAMP, PROFILE_FLUCTUATION = 0, 1, 2
PROFILE_CODES = {"constant": PROFILE_CONSTANT, "ramp": PROFILE_RAMP, "fluctuation": PROFILE_FLUCTUATION}
#: Rows of :attr:`Records.angles` (the last two only if it has them and the model has the sun's DOF).
ANGLE_TIME, ANGLE_CARRIER, ANGLE_MESH, ANGLE_SPEED, ANGLE_SUN_U, ANGLE_CARRIER_U = range(6)
ANGLE_ROWS = ("time", "carrier_angle", "mesh_cycles", "carrier_speed", "sun_u", "carrier_u")
#: DOF of the support reactions :attr:`Records.support` (rows: sun, carrier; columns: x, y), flattened.
SUPPORT_DOF = (SUN_X, SUN_Y, CARRIER_X, CARRIER_Y)


class ModelArrays(NamedTuple):
    """Constant matrices and load vectors of the n-DOF model."""

    mass: np.ndarray        # (n,) diagonal of M
    k_base: np.ndarray      # (n, n) K_const + a1 C_const + a0 M
    c_const: np.ndarray     # (n, n) support damping
    gyro: np.ndarray        # (n, n) G (times the carrier speed)
    k_omega: np.ndarray     # (n, n) K_Omega (times minus the speed squared)
    f0: np.ndarray          # (n,) static load
    f_acc: np.ndarray       # (n,) load per unit carrier angular acceleration
    support_k: np.ndarray   # (4,) support stiffness of the DOF in SUPPORT_DOF


class MeshArrays(NamedTuple):
    """The P meshes: sparse line-of-action vectors, damping, periodic stiffness and transmission-error tables."""

    idx: np.ndarray         # (P, 6) int64 DOF of the line-of-action vector
    val: np.ndarray         # (P, 6) its coefficients
    damping: np.ndarray     # (P,) N s/m
    k_values: np.ndarray    # stiffness tables, concatenated
    k_offsets: np.ndarray   # (P + 1,) int64 start of each pair's table
    k_period: np.ndarray    # (P,) int64 table period, mesh cycles
    k_samples: int          # samples per mesh cycle
    k_phase: np.ndarray     # (P,) lead of each pair, cycles
    te_values: np.ndarray   # relief transmission error on the stiffness grid (empty: none)
    te_nu: np.ndarray       # (J,) orders of the sinusoidal terms, per mesh cycle
    te_a: np.ndarray        # (P, J) A cos(phi)
    te_b: np.ndarray        # (P, J) A sin(phi)
    # tooth-pair contact (empty: the lumped mesh): M engagement slots on the stiffness grid (gearfaultgen.mesh.pairs)
    pair_k: np.ndarray = np.zeros((0, 0))       # (M, L) single-pair stiffness of each slot, N/m
    pair_gap: np.ndarray = np.zeros((0, 0))     # (M, L) unloaded separation of each slot's pair (relief, pit), m
    pair_c_per_k: np.ndarray = np.zeros(0)      # (P,) damping of a pair per unit of its stiffness, s
    pair_engaged: int = 0                       # slots 0 .. pair_engaged-1 move on by one slot at each cycle start
    pair_roll: np.ndarray = np.zeros((0, 0))    # (M, L) roll position of each slot's pair, base pitches (-1: none)
    pair_eps: np.ndarray = np.zeros(0)          # (P,) contact ratio: a pair is in the zone while 0 <= roll < eps
    tooth_position: np.ndarray = np.zeros(0)    # (T,) position deviation of every tooth flank, m (empty: none)
    tooth_offset: np.ndarray = np.zeros((0, 2), dtype=np.int64)  # (P, 2) gear g's teeth start here in tooth_position
    tooth_shift: np.ndarray = np.zeros((0, 2), dtype=np.int64)   # (P, 2) tooth = (E + shift) mod count, E engagement
    tooth_count: np.ndarray = np.zeros((0, 2), dtype=np.int64)   # (P, 2)
    tooth_slope: np.ndarray = np.zeros(0)       # (T,) profile slope deviation f_Halpha of every tooth flank, m
    mesh_driver: np.ndarray = np.zeros(0, dtype=np.int64)  # (P,) which of the two gears drives (0 or 1)


class BearingArrays(NamedTuple):
    """The N planet bearings: sparse (radial, tangential) deflection vectors and roller-pass stiffness tables.

    A localised defect (:mod:`gearfaultgen.bearing_defects`) in the bearing of planet ``defect_planet`` (-1: none)
    replaces that bearing's table by ``defect_table``, periodic in two phases that advance by ``defect_rate``
    periods per carrier radian from ``defect_phase`` (:class:`gearfaultgen.bearing_defects.DefectTable`).
    """

    idx: np.ndarray         # (N, 2, 4) int64
    val: np.ndarray         # (N, 2, 4)
    table: np.ndarray       # (N, 3, S) k_rr, k_rt, k_tt over one roller pass
    damping: float          # N s/m, isotropic
    defect_planet: int = -1                     # planet whose bearing has the defect, -1: none
    defect_table: np.ndarray = np.zeros((3, 1, 1))  # (3, Sa, Sb) k_rr, k_rt, k_tt over the two defect phases
    defect_rate: np.ndarray = np.zeros(2)       # (2,) periods of each phase per carrier radian
    defect_phase: np.ndarray = np.zeros(2)      # (2,) the phases at carrier angle 0, periods


class Motion(NamedTuple):
    """Speed profile of the carrier (:func:`carrier_motion`) and the mesh and cage positions per carrier radian."""

    profile: int            # PROFILE_CONSTANT, PROFILE_RAMP or PROFILE_FLUCTUATION
    w0: float               # rad/s, (initial) speed
    w1: float               # rad/s, final speed of the ramp
    t_ramp0: float          # s, start of the ramp
    t_ramp1: float          # s, end of the ramp
    fluctuation: float      # relative amplitude of the fluctuation
    fluctuation_hz: float
    mesh_per_rad: float     # mesh cycles per carrier radian
    cage_per_rad: float     # roller passes per carrier radian
    angle0: float = 0.0     # rad, carrier angle at t = 0 from the reference assembly position


class Options(NamedTuple):
    """Integrator and contact settings."""

    dt: float               # s
    beta: float
    gamma: float
    runaway_m: float        # |DTE| above this stops the run (STATUS_RUNAWAY)
    backlash_m: float       # half-width of the dead zone (0: always in contact)
    tolerance_m: float      # displacement change that ends the contact-state iteration
    max_iter: int           # contact-state iterations per step


class KernelInputs(NamedTuple):
    """Everything constant over a run."""

    model: ModelArrays
    mesh: MeshArrays
    bearings: BearingArrays
    motion: Motion
    options: Options


class State(NamedTuple):
    """Integrator state, advanced in place."""

    q: np.ndarray           # (n,)
    v: np.ndarray           # (n,)
    a: np.ndarray           # (n,)
    contact: np.ndarray     # (P,) int64 mesh contact state: 1 drive side, -1 back side, 0 separated
    pair_on: np.ndarray = np.zeros((0, 0), dtype=np.int64)  # (P, M) tooth-pair contact: slot in contact (1) or not
    pair_engagement: np.ndarray = np.zeros(0, dtype=np.int64)  # (P,) engagement index of slot 0 at the last step
    contact_stats: np.ndarray = np.zeros((0, 3))  # (P, 3) steps without drive-side contact, min pair force (N),
    #                                               steps in back-side contact; accumulated when it has P rows


class Records(NamedTuple):
    """Buffers the recorded steps go to (column or row ``r`` for the r-th recorded step)."""

    q: np.ndarray           # (R, n) states, while they have rows
    v: np.ndarray           # (R, n)
    a: np.ndarray           # (R, n)
    dte: np.ndarray         # (P, R) mesh deflection
    force: np.ndarray       # (P, R) mesh force
    bearing: np.ndarray     # (N, 2, R) force of each planet on the carrier, carrier frame
    support: np.ndarray     # (2, 2, R) support reactions on the housing, carrier frame (none without columns)
    angles: np.ndarray      # (4 or 6, R) rows ANGLE_ROWS


def carrier_motion(t, motion):
    """Carrier angle (rad), speed (rad/s) and angular acceleration (rad/s^2) at time ``t`` for the
    :class:`Motion` ``motion``.

    Profile constant: ``w0``; ramp: ``w0`` until ``t_ramp0``, linear to ``w1`` at ``t_ramp1``, then ``w1``;
    fluctuation: ``w0 (1 + fluctuation sin(2 pi fluctuation_hz t))``. The angle starts at ``angle0``.
    """
    phi, om, al = _carrier_motion(t, motion.profile, motion.w0, motion.w1, motion.t_ramp0, motion.t_ramp1,
                                  motion.fluctuation, motion.fluctuation_hz)
    return motion.angle0 + phi, om, al


def _carrier_motion(t, profile, w0, w1, t0, t1, frac, f_fl):
    """:func:`carrier_motion` on the fields of the :class:`Motion`, in order (the step loop unpacks them once:
    a named tuple passed into the per-step call costs about 1 % of the step time)."""
    if profile == PROFILE_RAMP:
        if t <= t0:
            return w0 * t, w0, 0.0
        if t >= t1:
            return w0 * t0 + 0.5 * (w0 + w1) * (t1 - t0) + w1 * (t - t1), w1, 0.0
        slope = (w1 - w0) / (t1 - t0)
        tau = t - t0
        return w0 * t0 + w0 * tau + 0.5 * slope * tau * tau, w0 + slope * tau, slope
    if profile == PROFILE_FLUCTUATION:
        om = 2.0 * math.pi * f_fl
        return (w0 * t - w0 * frac / om * (math.cos(om * t) - 1.0), w0 * (1.0 + frac * math.sin(om * t)),
                w0 * frac * om * math.cos(om * t))
    return w0 * t, w0, 0.0


def newmark_constants(dt: float, beta: float, gamma: float) -> np.ndarray:
    """(a0, a1, a2, a3, a4, a5) of the displacement form of Newmark's method."""
    return np.array([1.0 / (beta * dt * dt), gamma / (beta * dt), 1.0 / (beta * dt), 0.5 / beta - 1.0,
                     gamma / beta - 1.0, dt * (0.5 * gamma / beta - 1.0)])


def periodic_interval(pos, nn):
    """Sample ``j``, the next sample ``j1`` (wrapping) and the fraction ``fr`` of position ``pos`` (in samples)
    in a periodic table of ``nn`` samples, for linear interpolation ``t[j] (1 - fr) + t[j1] fr``."""
    pos = pos - math.floor(pos / nn) * nn
    j = int(pos)
    if j >= nn:
        j = nn - 1
    fr = pos - j
    j1 = j + 1 if j + 1 < nn else 0
    return j, j1, fr


def mesh_state(x, om, mpr, mesh, te_sc, kp, e, edot):
    """Mesh stiffness ``kp``, transmission error ``e`` and its rate ``edot`` of every pair, filled in place.

    ``x`` is the mesh position (cycles), ``om`` the carrier speed, ``mpr`` the mesh cycles per carrier radian,
    ``mesh`` the :class:`MeshArrays`; the tables are periodic over
    ``k_period[p]`` cycles with ``k_samples`` samples per cycle, linearly interpolated, pair ``p`` leading by
    ``k_phase[p]`` cycles. ``e_p = r_p + sum_j (te_a[p, j] sin(2 pi nu_j x) + te_b[p, j] cos(2 pi nu_j x))``,
    i.e. ``sum_j A_pj sin(2 pi nu_j x + phi_pj)`` with ``te_a = A cos phi``, ``te_b = A sin phi``
    (:mod:`.excitation`); ``r_p`` is the relief table ``te_values`` (same layout as ``k_values``; empty: none),
    interpolated like the stiffness. ``te_sc`` (2, J) is work space for the J sines and cosines.
    """
    k_values, k_offsets, k_period, k_samples = mesh.k_values, mesh.k_offsets, mesh.k_period, mesh.k_samples
    k_phase, te_values, te_nu, te_a, te_b = mesh.k_phase, mesh.te_values, mesh.te_nu, mesh.te_a, mesh.te_b
    n_t = te_nu.shape[0]
    for jt in range(n_t):
        arg = 2.0 * math.pi * te_nu[jt] * x
        te_sc[0, jt] = math.sin(arg)
        te_sc[1, jt] = math.cos(arg)
    rate = 2.0 * math.pi * mpr * om
    relief = te_values.shape[0] > 0
    for p in range(k_period.shape[0]):
        j, j1, fr = periodic_interval((x + k_phase[p]) * k_samples, k_period[p] * k_samples)
        kp[p] = k_values[k_offsets[p] + j] * (1.0 - fr) + k_values[k_offsets[p] + j1] * fr
        ep = 0.0
        ed = 0.0
        for jt in range(n_t):
            sa = te_a[p, jt]
            sb = te_b[p, jt]
            ep += sa * te_sc[0, jt] + sb * te_sc[1, jt]
            ed += te_nu[jt] * (sa * te_sc[1, jt] - sb * te_sc[0, jt])
        ed *= rate
        if relief:
            r0 = te_values[k_offsets[p] + j]
            r1 = te_values[k_offsets[p] + j1]
            ep += r0 * (1.0 - fr) + r1 * fr
            ed += (r1 - r0) * k_samples * mpr * om
        e[p] = ep
        edot[p] = ed


def pair_state(x, om, mpr, mesh, kpm, gpm, gdm):
    """Stiffness ``kpm``, separation ``gpm`` and separation rate ``gdm`` (P, M) of every engagement slot of every
    mesh at mesh position ``x``, filled in place: :attr:`MeshArrays.pair_k` and ``pair_gap`` interpolated as the
    lumped stiffness (same grid, period and lead ``k_phase``). Between the last sample of a cycle and the first of
    the next, the pair of engagement slot ``m < pair_engaged`` is found in slot ``m + 1`` (it entered one cycle
    earlier than the next cycle's slot m), so each pair is interpolated with itself. A pair outside its contact
    zone (interpolated roll ``< 0`` or ``>= pair_eps``) has no stiffness: it leaves exactly at the tip.

    With tooth positions (``tooth_position``), the pair that entered at engagement ``E = floor(x + k_phase) -
    floor(roll)`` meets tooth ``(E + tooth_shift) mod tooth_count`` of each of its two gears; a flank advanced by
    ``c`` (m, along the line of action, towards its mate) closes the pair's separation by ``c``. Profile slope
    deviations ``h`` (``tooth_slope``; positive: material added towards the tip) of the driver (whose tip leaves at
    ``s = eps``) and the driven tooth (whose tip enters at ``s = 0``) close it by ``(h_drv - h_drn) (s / eps -
    1/2)`` at roll position ``s``, with the matching rate."""
    pair_k, pair_gap, k_offsets, k_period, k_samples = mesh.pair_k, mesh.pair_gap, mesh.k_offsets, mesh.k_period, \
        mesh.k_samples
    n_slot = pair_k.shape[0]
    n_eng = mesh.pair_engaged
    teeth = mesh.tooth_position.shape[0] > 0
    rate = k_samples * mpr * om
    for p in range(k_period.shape[0]):
        j, j1, fr = periodic_interval((x + mesh.k_phase[p]) * k_samples, k_period[p] * k_samples)
        o = k_offsets[p]
        wrap = j1 % k_samples == 0
        e0 = int(math.floor(x + mesh.k_phase[p]))  # engagement index of slot 0's pair
        for m in range(n_slot):
            m1 = m
            if wrap and m < n_eng:
                m1 = m + 1
            k1 = 0.0
            g1 = 0.0
            r1 = -1.0
            if m1 < n_eng or m >= n_eng:
                k1 = pair_k[m1, o + j1]
                g1 = pair_gap[m1, o + j1]
                r1 = mesh.pair_roll[m1, o + j1]
            g0 = pair_gap[m, o + j]
            r0 = mesh.pair_roll[m, o + j]
            roll = r0 * (1.0 - fr) + r1 * fr
            gpm[p, m] = g0 * (1.0 - fr) + g1 * fr
            gdm[p, m] = (g1 - g0) * rate
            if r0 < 0.0 or roll >= mesh.pair_eps[p]:
                kpm[p, m] = 0.0
            else:
                kpm[p, m] = pair_k[m, o + j] * (1.0 - fr) + k1 * fr
                if teeth:
                    eng = e0 - int(math.floor(r0))
                    ta = ((eng + mesh.tooth_shift[p, 0]) % mesh.tooth_count[p, 0] + mesh.tooth_count[p, 0]) % \
                        mesh.tooth_count[p, 0]
                    tb = ((eng + mesh.tooth_shift[p, 1]) % mesh.tooth_count[p, 1] + mesh.tooth_count[p, 1]) % \
                        mesh.tooth_count[p, 1]
                    ia = mesh.tooth_offset[p, 0] + ta
                    ib = mesh.tooth_offset[p, 1] + tb
                    gpm[p, m] -= mesh.tooth_position[ia] + mesh.tooth_position[ib]
                    h = mesh.tooth_slope[ib] - mesh.tooth_slope[ia]
                    if mesh.mesh_driver[p] == 0:
                        h = -h
                    if h != 0.0:
                        gpm[p, m] -= h * (roll / mesh.pair_eps[p] - 0.5)
                        gdm[p, m] -= h / mesh.pair_eps[p] * mpr * om


def lu_solve(A, b, piv, x, n):
    """Solve the leading n x n block A x = b by in-place LU with partial pivoting (A, b overwritten)."""
    for k in range(n):
        p = k
        big = abs(A[k, k])
        for i in range(k + 1, n):
            if abs(A[i, k]) > big:
                big = abs(A[i, k])
                p = i
        piv[k] = p
        if p != k:
            for j in range(n):
                tmp = A[k, j]
                A[k, j] = A[p, j]
                A[p, j] = tmp
            tmp = b[k]
            b[k] = b[p]
            b[p] = tmp
        inv = 1.0 / A[k, k]
        for i in range(k + 1, n):
            f = A[i, k] * inv
            if f != 0.0:
                A[i, k] = f
                for j in range(k + 1, n):
                    A[i, j] -= f * A[k, j]
                b[i] -= f * b[k]
    for i in range(n - 1, -1, -1):
        s = b[i]
        for j in range(i + 1, n):
            s -= A[i, j] * x[j]
        x[i] = s / A[i, i]


def solve_arrow(A, b, nc, npl, x, X, piv):
    """Solve A x = b for the arrowhead structure of the planetary model (A, b overwritten).

    The planets' 3x3 diagonal blocks (rows ``nc + 3p ..``) couple only to the ``nc`` central DOF, never to
    each other, so each planet is condensed out exactly (static condensation, 3x3 inverse), the central
    ``nc x nc`` Schur complement is solved by LU, and the planets are recovered. About 60 % of the work
    of a dense LU for N = 4.
    """
    for p in range(npl):
        o = nc + PER_BODY * p
        a00, a01, a02 = A[o, o], A[o, o + 1], A[o, o + 2]
        a10, a11, a12 = A[o + 1, o], A[o + 1, o + 1], A[o + 1, o + 2]
        a20, a21, a22 = A[o + 2, o], A[o + 2, o + 1], A[o + 2, o + 2]
        c00 = a11 * a22 - a12 * a21
        c01 = a02 * a21 - a01 * a22
        c02 = a01 * a12 - a02 * a11
        c10 = a12 * a20 - a10 * a22
        c11 = a00 * a22 - a02 * a20
        c12 = a02 * a10 - a00 * a12
        c20 = a10 * a21 - a11 * a20
        c21 = a01 * a20 - a00 * a21
        c22 = a00 * a11 - a01 * a10
        idet = 1.0 / (a00 * c00 + a01 * c10 + a02 * c20)
        for j in range(nc + 1):
            if j < nc:
                v0, v1, v2 = A[o, j], A[o + 1, j], A[o + 2, j]
            else:
                v0, v1, v2 = b[o], b[o + 1], b[o + 2]
            X[p, 0, j] = (c00 * v0 + c01 * v1 + c02 * v2) * idet
            X[p, 1, j] = (c10 * v0 + c11 * v1 + c12 * v2) * idet
            X[p, 2, j] = (c20 * v0 + c21 * v1 + c22 * v2) * idet
        for r in range(nc):
            g0, g1, g2 = A[r, o], A[r, o + 1], A[r, o + 2]
            if g0 == 0.0 and g1 == 0.0 and g2 == 0.0:
                continue
            for j in range(nc):
                A[r, j] -= g0 * X[p, 0, j] + g1 * X[p, 1, j] + g2 * X[p, 2, j]
            b[r] -= g0 * X[p, 0, nc] + g1 * X[p, 1, nc] + g2 * X[p, 2, nc]
    lu_solve(A, b, piv, x, nc)
    for p in range(npl):
        o = nc + PER_BODY * p
        for i in range(3):
            s = X[p, i, nc]
            for j in range(nc):
                s -= X[p, i, j] * x[j]
            x[o + i] = s


def solve_dense(A, b, nc, npl, x, X, piv):
    """Same contract as :func:`solve_arrow` by ``numpy.linalg.solve`` (LAPACK gesv) on the whole matrix."""
    x[:] = np.linalg.solve(A, b)


#: The linear solve :func:`newmark_loop` calls (the compiled kernel is built with :func:`solve_arrow`).
_linear_solve = solve_dense
#: Whether :func:`newmark_loop` has the tooth-pair contact branches: the compiled lumped kernel is built with
#: False (numba folds the constant, so the lumped mesh pays nothing for them), the tooth-pair one with True.
PAIR_CONTACT = True


def newmark_loop(n_steps, rec_every, i0, inputs, state, rec):
    """Advance ``n_steps`` steps from step index ``i0``; see the module docstring.

    ``inputs`` is a :class:`KernelInputs`, ``state`` a :class:`State` (updated in place), ``rec`` the
    :class:`Records`: each step whose absolute index ``i0 + i + 1`` is a multiple of ``rec_every`` (none if
    ``rec_every`` is 0) is written to the next row (column) of its arrays (``rec.q, rec.v, rec.a`` only while
    they have rows; ``rec.angles`` rows :data:`ANGLE_ROWS`, u_s and u_c only if it has 6 rows).
    ``rec.support`` (2, 2, rows): force on the housing of the sun (row 0) and carrier (row 1) supports in the
    carrier frame, ``k q + c q'`` of the DOF :data:`SUPPORT_DOF` with ``model.support_k`` and the damping from
    the diagonal of ``model.c_const``. Returns ``(status, step, n_unconverged)``.
    """
    model, mesh, bearings, motion, options = inputs.model, inputs.mesh, inputs.bearings, inputs.motion, inputs.options
    mass, k_base, c_const, gyro, k_omega = model.mass, model.k_base, model.c_const, model.gyro, model.k_omega
    f0, f_acc, support_k = model.f0, model.f_acc, model.support_k
    mesh_idx, mesh_val, mesh_c, te_nu = mesh.idx, mesh.val, mesh.damping, mesh.te_nu
    bearing_idx, bearing_val, bearing_tab, bearing_c = bearings.idx, bearings.val, bearings.table, bearings.damping
    d_planet, d_tab, d_rate, d_phase = (bearings.defect_planet, bearings.defect_table, bearings.defect_rate,
                                        bearings.defect_phase)
    mpr, cpr = motion.mesh_per_rad, motion.cage_per_rad
    prof, w0, w1, tr0, tr1 = motion.profile, motion.w0, motion.w1, motion.t_ramp0, motion.t_ramp1
    frac, ffl, angle0 = motion.fluctuation, motion.fluctuation_hz, motion.angle0
    dt, beta, gamma, runaway = options.dt, options.beta, options.gamma, options.runaway_m
    bl, tol, max_iter = options.backlash_m, options.tolerance_m, options.max_iter
    q, v, a, contact = state.q, state.v, state.a, state.contact
    rec_q, rec_v, rec_a, rec_dte, rec_force = rec.q, rec.v, rec.a, rec.dte, rec.force
    rec_bearing, rec_support, rec_angles = rec.bearing, rec.support, rec.angles
    n = q.shape[0]
    n_p = mesh_idx.shape[0]
    n_pl = bearing_idx.shape[0]
    s_b = bearing_tab.shape[2]
    s_da = d_tab.shape[1]
    s_db = d_tab.shape[2]
    ja, ja1, jb, jb1 = 0, 0, 0, 0
    fa, fb = 0.0, 0.0
    a0 = 1.0 / (beta * dt * dt)
    a1 = gamma / (beta * dt)
    a2 = 1.0 / (beta * dt)
    a3 = 0.5 / beta - 1.0
    a4 = gamma / beta - 1.0
    a5 = dt * (0.5 * gamma / beta - 1.0)
    A0 = np.empty((n, n))
    A = np.empty((n, n))
    Cw = np.empty((n, n))
    nc = n - PER_BODY * n_pl
    X = np.empty((max(n_pl, 1), 3, nc + 1))
    om_prev = np.nan
    r0 = np.empty(n)
    rr = np.empty(n)
    w = np.empty(n)
    qn = np.empty(n)
    qprev = np.empty(n)
    piv = np.empty(n, dtype=np.int64)
    kp = np.empty(n_p)
    e = np.empty(n_p)
    edot = np.empty(n_p)
    te_sc = np.empty((2, te_nu.shape[0]))
    dw = np.empty(n_p)
    new_contact = np.empty(n_p, dtype=np.int64)
    # tooth-pair contact: M slots per mesh (none: the lumped mesh)
    n_slot = mesh.pair_k.shape[0]
    pairs = PAIR_CONTACT and n_slot > 0
    pair_ck = mesh.pair_c_per_k
    pair_on = state.pair_on
    stats = state.contact_stats
    keep_stats = stats.shape[0] == n_p
    kpm = np.zeros((n_p, max(n_slot, 1)))
    gpm = np.zeros((n_p, max(n_slot, 1)))
    gdm = np.zeros((n_p, max(n_slot, 1)))
    new_on = np.zeros((n_p, max(n_slot, 1)), dtype=np.int64)
    n_eng = mesh.pair_engaged
    eng_prev = state.pair_engagement  # engagement index of slot 0 at the previous step, per mesh
    kb = np.empty((n_pl, 3))
    n_bad = 0
    r = 0
    for i in range(n_steps):
        t1 = (i0 + i + 1) * dt
        phi, om, al = _carrier_motion(t1, prof, w0, w1, tr0, tr1, frac, ffl)
        phi = angle0 + phi
        x = mpr * phi
        mesh_state(x, om, mpr, mesh, te_sc, kp, e, edot)
        if pairs:
            pair_state(x, om, mpr, mesh, kpm, gpm, gdm)
            for p in range(n_p):  # at a cycle start each pair moves on by one slot: its contact flag with it;
                eng = int(math.floor(x + mesh.k_phase[p]))  # the entering pair starts from its predecessor's flag
                if eng != eng_prev[p]:
                    for m in range(n_eng - 1, 0, -1):
                        pair_on[p, m] = pair_on[p, m - 1]
                eng_prev[p] = eng
                for m in range(n_slot):  # a pair outside the contact zone is not in contact
                    if kpm[p, m] == 0.0:
                        pair_on[p, m] = 0
        for k in range(n):
            w[k] = a1 * q[k] + a4 * v[k] + a5 * a[k]
        if om != om_prev:  # speed-dependent parts, rebuilt only when the speed changes
            for k in range(n):
                for j in range(n):
                    Cw[k, j] = c_const[k, j] + om * gyro[k, j]
                    A0[k, j] = k_base[k, j] + a1 * om * gyro[k, j] - om * om * k_omega[k, j]
            om_prev = om
        for k in range(n):
            s = f0[k] + al * f_acc[k] + mass[k] * (a0 * q[k] + a2 * v[k] + a3 * a[k])
            for j in range(n):
                s += Cw[k, j] * w[j]
            r0[k] = s
        # planet bearings: roller-pass table at the cage position
        j, j1, fr = periodic_interval(cpr * phi * s_b, s_b)
        if d_planet >= 0:  # the defective bearing: bilinear in its two phases
            ja, ja1, fa = periodic_interval((d_rate[0] * phi + d_phase[0]) * s_da, s_da)
            jb, jb1, fb = periodic_interval((d_rate[1] * phi + d_phase[1]) * s_db, s_db)
        for nb in range(n_pl):
            if nb == d_planet:
                for c3 in range(3):
                    kd0 = d_tab[c3, ja, jb] * (1.0 - fb) + d_tab[c3, ja, jb1] * fb
                    kd1 = d_tab[c3, ja1, jb] * (1.0 - fb) + d_tab[c3, ja1, jb1] * fb
                    kb[nb, c3] = kd0 * (1.0 - fa) + kd1 * fa
            else:
                for c3 in range(3):
                    kb[nb, c3] = bearing_tab[nb, c3, j] * (1.0 - fr) + bearing_tab[nb, c3, j1] * fr
            dw0 = 0.0
            dw1 = 0.0
            for m in range(4):
                dw0 += bearing_val[nb, 0, m] * w[bearing_idx[nb, 0, m]]
                dw1 += bearing_val[nb, 1, m] * w[bearing_idx[nb, 1, m]]
            for mi in range(4):
                r0[bearing_idx[nb, 0, mi]] += bearing_c * bearing_val[nb, 0, mi] * dw0
                r0[bearing_idx[nb, 1, mi]] += bearing_c * bearing_val[nb, 1, mi] * dw1
        for p in range(n_p):
            s = 0.0
            for m in range(6):
                s += mesh_val[p, m] * w[mesh_idx[p, m]]
            dw[p] = s
        # backlash: solve with fixed contact states until they repeat
        for it in range(max_iter):
            for k in range(n):
                rr[k] = r0[k]
                for j2 in range(n):
                    A[k, j2] = A0[k, j2]
            for nb in range(n_pl):
                kab00 = kb[nb, 0] + a1 * bearing_c
                kab01 = kb[nb, 1]
                kab11 = kb[nb, 2] + a1 * bearing_c
                for ai in range(2):
                    for mi in range(4):
                        vi = bearing_val[nb, ai, mi]
                        if vi == 0.0:
                            continue
                        ii = bearing_idx[nb, ai, mi]
                        for bj in range(2):
                            if ai == 0 and bj == 0:
                                kab = kab00
                            elif ai == 1 and bj == 1:
                                kab = kab11
                            else:
                                kab = kab01
                            for mj in range(4):
                                vj = bearing_val[nb, bj, mj]
                                if vj != 0.0:
                                    A[ii, bearing_idx[nb, bj, mj]] += vi * kab * vj
            for p in range(n_p):
                if contact[p] == 0:
                    continue
                if pairs and contact[p] == 1:  # the pairs in contact, each k_m (delta - e - b - g_m) + c_m (...)'
                    kk = 0.0
                    fp = 0.0
                    for m in range(n_slot):
                        if pair_on[p, m] != 0:
                            cm = pair_ck[p] * kpm[p, m]
                            kk += kpm[p, m] + a1 * cm
                            fp += kpm[p, m] * (e[p] + bl + gpm[p, m]) + cm * (edot[p] + gdm[p, m] + dw[p])
                else:
                    kk = kp[p] + a1 * mesh_c[p]
                    fp = kp[p] * (e[p] + contact[p] * bl) + mesh_c[p] * (edot[p] + dw[p])
                for mi in range(6):
                    ii = mesh_idx[p, mi]
                    vi = mesh_val[p, mi]
                    rr[ii] += vi * fp
                    for mj in range(6):
                        A[ii, mesh_idx[p, mj]] += vi * kk * mesh_val[p, mj]
            _linear_solve(A, rr, nc, n_pl, qn, X, piv)
            if bl <= 0.0 and not pairs:
                break
            same = True
            for p in range(n_p):
                s = -e[p]
                for m in range(6):
                    s += mesh_val[p, m] * qn[mesh_idx[p, m]]
                if pairs:  # a pair is in contact while its force (spring and damper) pushes
                    sd = a1 * (s + e[p]) - dw[p] - edot[p]  # rate of delta - e at t_{n+1}
                    drive = 0
                    for m in range(n_slot):
                        on = 0
                        if kpm[p, m] > 0.0:
                            fm = kpm[p, m] * (s - bl - gpm[p, m]) + pair_ck[p] * kpm[p, m] * (sd - gdm[p, m])
                            on = 1 if fm > 0.0 else 0
                        new_on[p, m] = on
                        drive += on
                        if on != pair_on[p, m]:
                            same = False
                    new_contact[p] = 1 if drive > 0 else (-1 if s < -bl else 0)
                else:
                    new_contact[p] = 1 if s > bl else (-1 if s < -bl else 0)
                if new_contact[p] != contact[p]:
                    same = False
            if same:
                break
            small = False
            if it > 0:
                dmax = 0.0
                for k in range(n):
                    dd = abs(qn[k] - qprev[k])
                    if dd > dmax:
                        dmax = dd
                small = dmax <= tol
            for p in range(n_p):
                contact[p] = new_contact[p]
                for m in range(n_slot):
                    pair_on[p, m] = new_on[p, m]
            if small:
                break
            for k in range(n):
                qprev[k] = qn[k]
            if it == max_iter - 1:
                n_bad += 1
        finite = True
        for k in range(n):
            an = a0 * (qn[k] - q[k]) - a2 * v[k] - a3 * a[k]
            v[k] = v[k] + dt * ((1.0 - gamma) * a[k] + gamma * an)
            a[k] = an
            q[k] = qn[k]
            if not math.isfinite(q[k]):
                finite = False
        if not finite:
            return STATUS_NON_FINITE, i0 + i + 1, n_bad
        rec = rec_every > 0 and (i0 + i + 1) % rec_every == 0
        for p in range(n_p):
            s = 0.0
            sv = 0.0
            for m in range(6):
                s += mesh_val[p, m] * q[mesh_idx[p, m]]
                sv += mesh_val[p, m] * v[mesh_idx[p, m]]
            if abs(s) > runaway:
                return STATUS_RUNAWAY, i0 + i + 1, n_bad
            fsum = 0.0
            if pairs and contact[p] == 1:
                for m in range(n_slot):
                    if pair_on[p, m] != 0:
                        fm = kpm[p, m] * (s - e[p] - bl - gpm[p, m]) + pair_ck[p] * kpm[p, m] * (sv - edot[p] - gdm[p, m])
                        fsum += fm
                        if keep_stats and fm < stats[p, 1]:
                            stats[p, 1] = fm
            if keep_stats:
                if contact[p] != 1:
                    stats[p, 0] += 1.0
                if contact[p] == -1:
                    stats[p, 2] += 1.0
            if rec:
                rec_dte[p, r] = s
                if pairs and contact[p] == 1:
                    rec_force[p, r] = fsum
                elif contact[p] != 0:
                    rec_force[p, r] = kp[p] * (s - e[p] - contact[p] * bl) + mesh_c[p] * (sv - edot[p])
                else:
                    rec_force[p, r] = 0.0
        if rec:
            if r < rec_q.shape[0]:
                for k in range(n):
                    rec_q[r, k] = q[k]
                    rec_v[r, k] = v[k]
                    rec_a[r, k] = a[k]
            for nb in range(n_pl):
                d0 = 0.0
                d1 = 0.0
                v0 = 0.0
                v1 = 0.0
                for m in range(4):
                    d0 += bearing_val[nb, 0, m] * q[bearing_idx[nb, 0, m]]
                    d1 += bearing_val[nb, 1, m] * q[bearing_idx[nb, 1, m]]
                    v0 += bearing_val[nb, 0, m] * v[bearing_idx[nb, 0, m]]
                    v1 += bearing_val[nb, 1, m] * v[bearing_idx[nb, 1, m]]
                fb0 = kb[nb, 0] * d0 + kb[nb, 1] * d1 + bearing_c * v0
                fb1 = kb[nb, 1] * d0 + kb[nb, 2] * d1 + bearing_c * v1
                cs = bearing_val[nb, 0, 0]
                sn = bearing_val[nb, 0, 1]
                rec_bearing[nb, 0, r] = -(cs * fb0 - sn * fb1)
                rec_bearing[nb, 1, r] = -(sn * fb0 + cs * fb1)
            for sb in range(2 if r < rec_support.shape[2] else 0):  # support reactions on the housing:
                for c2 in range(2):  # sun, carrier (SUPPORT_DOF); none without columns (e.g. 1-DOF tests)
                    ks = SUPPORT_DOF[0] + c2 if sb == 0 else SUPPORT_DOF[2] + c2  # constant indices: folded
                    rec_support[sb, c2, r] = support_k[2 * sb + c2] * q[ks] + c_const[ks, ks] * v[ks]
            rec_angles[ANGLE_TIME, r] = t1
            rec_angles[ANGLE_CARRIER, r] = phi
            rec_angles[ANGLE_MESH, r] = x
            rec_angles[ANGLE_SPEED, r] = om
            if rec_angles.shape[0] > ANGLE_CARRIER_U and n > SUN_U:
                rec_angles[ANGLE_SUN_U, r] = q[SUN_U]
                rec_angles[ANGLE_CARRIER_U, r] = q[CARRIER_U]
            r += 1
    return STATUS_OK, i0 + n_steps, n_bad


def _compiled_constants():
    """The values of :mod:`.dofs` the compiled kernel has frozen in (checked by :func:`_compile`)."""
    return PER_BODY, SUN_X, SUN_Y, SUN_U, CARRIER_X, CARRIER_Y, CARRIER_U


#: Functions compiled for the numba kernel (each sees the compiled versions of the others).
_COMPILED = ("_carrier_motion", "periodic_interval", "mesh_state", "pair_state", "lu_solve", "solve_arrow",
             "newmark_loop")
#: Small helpers inlined into their callers at numba-IR level (as if written in place).
_INLINED = ("_carrier_motion", "periodic_interval", "mesh_state", "pair_state")
_numba_cache: dict = {}


def _compile(pair_contact: bool = True, retry: bool = True):
    """Build the numba kernel: the functions of :data:`_COMPILED` rebound to a namespace in which the names
    are their ``numba.njit(cache=True)`` versions, ``_linear_solve`` is the compiled :func:`solve_arrow` and
    :data:`PAIR_CONTACT` is ``pair_contact`` (the tooth-pair variant's functions carry a ``__pairs`` suffix in their
    qualified names, so that numba's disk cache keeps the two variants apart).

    numba freezes globals at compile time and invalidates its disk cache only when this file changes, not
    when :mod:`.dofs` does; a cache whose DOF constants differ from the current ones is flushed and rebuilt.
    """
    import numba

    namespace = dict(globals())
    namespace["PAIR_CONTACT"] = bool(pair_contact)
    for name in (*_COMPILED, "_compiled_constants"):
        f = globals()[name]
        opts = dict(inline="always") if name in _INLINED else {}
        fn = types.FunctionType(f.__code__, namespace, name, f.__defaults__)
        fn.__qualname__ = f"{name}__pairs" if pair_contact else name
        namespace[name] = numba.njit(cache=True, **opts)(fn)
    namespace["_linear_solve"] = namespace["solve_arrow"]
    if retry and namespace["_compiled_constants"]() != _compiled_constants():
        for name in (*_COMPILED, "_compiled_constants"):
            namespace[name]._cache.flush()
        return _compile(pair_contact, retry=False)
    return namespace["newmark_loop"]


def newmark_kernel(use_numba: bool, pair_contact: bool = True):
    """:func:`newmark_loop` compiled with numba (built on first use, cached on disk; with the tooth-pair contact
    branches or, ``pair_contact=False``, without them) or as plain Python (always with them)."""
    if not use_numba:
        return newmark_loop
    key = "pairs" if pair_contact else "lumped"
    if key not in _numba_cache:
        _numba_cache[key] = _compile(pair_contact)
    return _numba_cache[key]
