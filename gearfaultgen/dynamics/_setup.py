"""From a config to the arrays the kernels take: model, stiffness tables, loads, static state.

:func:`prepare` builds the model, tables and loads (:class:`Prepared`); :func:`kernel_inputs` turns them into
the kernel's named tuples (:class:`._kernels.KernelInputs`); :func:`initial_state` and
:func:`initial_acceleration` give the state at ``t = 0``.

Loads (ring fixed, sun input, carrier output): a tangential force ``F_s`` on ``u_s`` and ``-T_c / r_c``
on ``u_c``, with ``F_s`` chosen so that the load does no work on the kinematic rigid-body motion ``n``
(:func:`.model.rigid_mode`). For standard gears this is the torque balance ``T_c = T_s (1 + Z_r/Z_s)``
with ``T_s = F_s r_bs``; the tests check it independently. A varying speed adds the inertial load of
the nominal motion ``-r_c dOmega/dt M n``, its rigid-body part supplied by the drive on the sun.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._validation import ConfigError
from ..bearing_defects import BearingDefect, DefectTable, bearing_defect_from_fault, defect_stiffness_table
from ..bearings import cage_speed_ratio, needle_stiffness_table
from . import _kernels
from .dofs import CARRIER_U, SUN_U
from .excitation import build_transmission_error
from .model import PlanetaryModel, build_model, rigid_mode

__all__ = ["Prepared", "bearing_stiffness_at", "default_stiffness", "initial_acceleration", "initial_pair_contact",
           "initial_state", "kernel_inputs", "mesh_arrays", "motion", "prepare"]

BEARING_TABLE_SAMPLES = 32


@dataclass(frozen=True, eq=False)
class Prepared:
    """Everything the drivers need; see :func:`prepare`."""

    model: PlanetaryModel
    stiffness: object
    bearing_tab: np.ndarray          # (N, 3, S) rows k_rr, k_rt, k_tt in the planet (radial, tangential) axes
    k_mean_matrix: np.ndarray        # mean mesh and bearing stiffness, no rotation
    f0: np.ndarray                   # static load vector
    f_acc: np.ndarray                # load per unit carrier angular acceleration
    rigid: np.ndarray                # rigid-body mode, u_c = 1
    carrier_speed: float             # rad/s, nominal
    mesh_per_rad: float              # mesh cycles per radian of carrier rotation (Z_r / 2 pi)
    cage_per_rad: float              # roller passes per radian of carrier rotation
    sun_torque_n_m: float
    carrier_torque_n_m: float
    r_bs: float
    r_c: float
    excitation: object = None        # :class:`.excitation.TransmissionError` (None without the dynamics)
    bearing_defect: BearingDefect | None = None
    defect_table: DefectTable | None = None   # stiffness of the defective bearing (kernel: BearingArrays.defect_*)
    pairs: object = None             # :class:`gearfaultgen.mesh.pairs.PairTables` (tooth-pair contact), else None
    pair_gap: np.ndarray | None = None  # (M, L) unloaded separation of each slot's pair (relief, pit), m


def default_stiffness(config):
    """Mesh stiffness for ``config``: constant lumped values, or :func:`gearfaultgen.mesh.build_mesh_stiffness`."""
    from ..mesh import build_mesh_stiffness, constant_mesh_stiffness

    if config.lumped is not None:
        lp = config.lumped
        return constant_mesh_stiffness(lp.sun_planet_mesh_stiffness_n_per_m, lp.ring_planet_mesh_stiffness_n_per_m, config.planets)
    return build_mesh_stiffness(config)


def _radii(config) -> tuple[float, float]:
    if config.geometry is None:
        return math.nan, math.nan
    g = config.geometry
    from .model import _carrier_radius

    return g.base_radius("sun"), _carrier_radius(g)


def _check_stiffness(stiffness, n_pl: int) -> None:
    if stiffness.n_pairs != 2 * n_pl:
        raise ConfigError(f"`stiffness` has {stiffness.n_pairs} mesh pairs but the model has 2N = {2 * n_pl}")
    if not np.all(np.isfinite(stiffness.values)) or np.any(stiffness.values < 0):
        raise ConfigError("`stiffness` tables must be finite and >= 0 N/m")


def _bearing_blocks(tab: np.ndarray) -> np.ndarray:
    m = tab.mean(axis=2)
    return np.stack([np.array([[r[0], r[1]], [r[1], r[2]]]) for r in m])


def prepare(config, *, stiffness=None, need_dynamics: bool = True, rng=None,
            bearing_defect: BearingDefect | None = None) -> Prepared:
    """Assemble the model, bearing tables, loads, rigid mode and transmission error of ``config``.

    ``bearing_defect``: a localised planet-bearing defect (:mod:`gearfaultgen.bearing_defects`); None takes the
    one ``config.fault`` describes (:func:`~gearfaultgen.bearing_defects.bearing_defect_from_fault`), if any.
    Its bearing's stiffness is tabulated over the defect's phases (:attr:`Prepared.defect_table`); the mean
    stiffness (``k_mean_matrix``, used for the natural frequencies and the warm-up) stays the healthy one.

    ``need_dynamics`` requires the gear geometry (radii for the torques, tooth counts for the mesh
    frequency); without it (modal analysis of a lumped config) loads are zero and no transmission error is
    built. ``rng`` draws the random phases of the manufacturing transmission error
    (:func:`.excitation.build_transmission_error`; None: its documented deterministic default).
    """
    n_pl = config.planets
    if stiffness is None:
        stiffness = default_stiffness(config)
    _check_stiffness(stiffness, n_pl)
    k_mean = stiffness.mean()
    model = build_model(config, k_mean)
    n = model.n_dof
    r_bs, r_c = _radii(config)
    rigid = rigid_mode(model)
    if need_dynamics and config.geometry is None:
        raise ConfigError("a dynamic simulation needs the gear geometry (a [gearbox] section) for the radii and the "
                          "mesh frequency; a [lumped]-only config supports `modal_analysis`")
    f0 = np.zeros(n)
    f_acc = np.zeros(n)
    t_c = config.operating.load_torque_n_m
    t_s = 0.0
    carrier_speed = mesh_per_rad = cage_per_rad = 0.0
    if config.geometry is not None:
        g = config.geometry
        zs, zp, zr = g.teeth_sun, g.teeth_planet, g.teeth_ring
        f_s = t_c / (r_c * rigid[SUN_U])
        t_s = f_s * r_bs
        f0[SUN_U] = f_s
        f0[CARRIER_U] = -t_c / r_c
        m_n = model.mass * rigid
        f_acc = -r_c * m_n
        f_acc[SUN_U] += r_c * float(rigid @ m_n) / rigid[SUN_U]
        carrier_speed = config.operating.input_speed_rad_s * zs / (zs + zr)
        mesh_per_rad = zr / (2.0 * math.pi)
        nb = config.bearings.needle
        # roller passes per radian of carrier rotation: Z times the cage speed relative to the pin, which is the
        # kinematic (1 + d/d_m)/2 of the planet's relative speed (Z_r/Z_p per carrier radian) slowed by the slip
        cage_per_rad = nb.roller_count * (zr / zp) * cage_speed_ratio(nb.roller_diameter_m, nb.pitch_diameter_m) * (
            1.0 - nb.cage_slip) / (2.0 * math.pi)
    defect = bearing_defect if bearing_defect is not None else bearing_defect_from_fault(getattr(config, "fault", None))
    defect_tab = None
    if defect is not None:
        defect.check(config.bearings.needle, n_pl)
        if model.bearing_constant:
            raise ConfigError("a planet bearing defect needs `bearings.planet_model = \"needle\"` (the roller load "
                              "distribution it enters)")
        if config.geometry is None:
            raise ConfigError("a planet bearing defect needs the gear geometry (a [gearbox] section)")
    k0 = model.bearing_k0
    iso = np.tile(np.array([k0, 0.0, k0])[None, :, None], (n_pl, 1, 1))
    if model.bearing_constant:
        tab = iso
    else:
        # Bearing loads from a first static solve with the constant stiffness, then the needle tables.
        kq = model.stiffness(k_mean, _bearing_blocks(iso))
        q = np.linalg.lstsq(kq, f0, rcond=None)[0]
        db = model.bearing_vectors()
        tab = np.empty((n_pl, 3, BEARING_TABLE_SAMPLES))
        for p in range(n_pl):
            f_planet = k0 * (db[p] @ q)          # force of the bearing on planet p (radial, tangential)
            load = -f_planet                      # force on the pin
            mag = float(np.hypot(*load))
            if not mag > 0:
                raise ConfigError("the needle bearing model needs a bearing load > 0; raise `load_torque_nm` or use "
                                  "`bearings.planet_model = \"constant\"`")
            t = needle_stiffness_table(config.bearings.needle, mag, math.atan2(load[1], load[0]),
                                       BEARING_TABLE_SAMPLES)
            tab[p] = t.as_array()
            if defect is not None and p == defect.planet_index:
                g = config.geometry
                defect_tab = defect_stiffness_table(config.bearings.needle, defect, mag, math.atan2(load[1], load[0]),
                                                    g.teeth_ring / g.teeth_planet)
                if defect.kind == "inner":  # the cage phase exactly as the healthy tables take it
                    defect_tab.rate[1] = cage_per_rad
    k_mean_matrix = model.stiffness(k_mean, _bearing_blocks(tab))
    excitation = build_transmission_error(config, model, stiffness, rng) if need_dynamics else None
    pairs = gap = None
    if need_dynamics and config.mesh.contact_model == "tooth_pairs":
        pairs, gap = _pair_tables(config, stiffness)
    return Prepared(model=model, stiffness=stiffness, bearing_tab=tab, k_mean_matrix=k_mean_matrix, f0=f0,
                    f_acc=f_acc, rigid=rigid, carrier_speed=carrier_speed, mesh_per_rad=mesh_per_rad,
                    cage_per_rad=cage_per_rad, sun_torque_n_m=t_s, carrier_torque_n_m=t_c, r_bs=r_bs, r_c=r_c,
                    excitation=excitation, bearing_defect=defect, defect_table=defect_tab, pairs=pairs, pair_gap=gap)


def _pair_tables(config, stiffness):
    """The engagement-slot tables of ``config`` (:mod:`gearfaultgen.mesh.pairs`) and each slot's unloaded
    separation: the fault's pit plus the tip relief at the pair's roll position
    (:func:`.excitation.tip_relief_separation`)."""
    from ..mesh.pairs import build_pair_tables
    from .excitation import relief_length_pitches, tip_relief_depth, tip_relief_separation

    if stiffness.samples_per_cycle < 8 or not all(math.isfinite(e) for e in stiffness.contact_ratio):
        raise ConfigError("`mesh.contact_model` = \"tooth_pairs\" needs gear-geometry mesh stiffness tables (the "
                          "single-pair stiffness of each tooth pair); the given stiffness set is constant: use "
                          "`mesh.contact_model = \"lumped\"`")
    pairs = build_pair_tables(config, stiffness)
    gap = pairs.pit.copy()
    depth = {pair: tip_relief_depth(config, pair) for pair in ("sun_planet", "ring_planet")}
    if max(depth.values()) > 0:
        n_pl = config.planets
        for p in range(stiffness.n_pairs):
            sl = slice(int(stiffness.offsets[p]), int(stiffness.offsets[p + 1]))
            pair = "sun_planet" if p < n_pl else "ring_planet"
            eps = pairs.contact_ratio[0 if p < n_pl else 1]
            gap[:, sl] += tip_relief_separation(pairs.roll[:, sl], eps, depth[pair],
                                                relief_length_pitches(config, pair, eps), config.mesh.tip_relief_shape)
    gap.setflags(write=False)
    return pairs, gap


def bearing_stiffness_at(prep: Prepared, phi) -> np.ndarray:
    """Bearing stiffness (N, 3, T) rows k_rr, k_rt, k_tt at carrier angles ``phi`` (T,), as the kernel interpolates
    it (the defective bearing from its defect table)."""
    phi = np.atleast_1d(np.asarray(phi, dtype=float))
    tab = prep.bearing_tab
    out = np.empty((tab.shape[0], 3, phi.size))
    s_b = tab.shape[2]
    for i, ph in enumerate(phi):
        j, j1, fr = _kernels.periodic_interval(prep.cage_per_rad * ph * s_b, s_b)
        out[:, :, i] = tab[:, :, j] * (1.0 - fr) + tab[:, :, j1] * fr
        dt = prep.defect_table
        if dt is not None:
            sa, sb = dt.table.shape[1:]
            ja, ja1, fa = _kernels.periodic_interval((dt.rate[0] * ph + dt.phase0[0]) * sa, sa)
            jb, jb1, fb = _kernels.periodic_interval((dt.rate[1] * ph + dt.phase0[1]) * sb, sb)
            t0 = dt.table[:, ja, jb] * (1.0 - fb) + dt.table[:, ja, jb1] * fb
            t1 = dt.table[:, ja1, jb] * (1.0 - fb) + dt.table[:, ja1, jb1] * fb
            out[prep.bearing_defect.planet_index, :, i] = t0 * (1.0 - fa) + t1 * fa
    return out


def _t0_blocks(prep: Prepared, angle0: float = 0.0) -> np.ndarray:
    """The bearing blocks (N, 2, 2) at t = 0 (carrier angle ``angle0``, rad), as the kernel takes them."""
    if prep.defect_table is None and angle0 == 0.0:
        tab = prep.bearing_tab[:, :, 0]
    else:
        tab = bearing_stiffness_at(prep, angle0)[:, :, 0]
    return np.stack([np.array([[r[0], r[1]], [r[1], r[2]]]) for r in tab])


def motion(config, prep: Prepared, warmup: float, duration: float) -> _kernels.Motion:
    """The speed profile of ``config`` (a ramp runs from the end of the warm-up ``warmup`` over ``duration``)."""
    op = config.operating
    ratio = prep.carrier_speed / op.input_speed_rad_s if op.input_speed_rad_s else 0.0
    w1 = op.ramp_final_speed_rad_s * ratio if op.speed_profile == "ramp" else prep.carrier_speed
    return _kernels.Motion(profile=_kernels.PROFILE_CODES[op.speed_profile], w0=float(prep.carrier_speed),
                           w1=float(w1), t_ramp0=float(warmup), t_ramp1=float(warmup + duration),
                           fluctuation=float(op.fluctuation_fraction), fluctuation_hz=float(op.fluctuation_hz),
                           mesh_per_rad=float(prep.mesh_per_rad), cage_per_rad=float(prep.cage_per_rad),
                           angle0=float(op.initial_carrier_angle_rad))


def mesh_arrays(prep: Prepared) -> _kernels.MeshArrays:
    """Line-of-action vectors, damping, stiffness tables and transmission error of the meshes, for the kernel."""
    model, st = prep.model, prep.stiffness
    if prep.excitation is not None:
        te = prep.excitation.kernel_arrays()
    else:
        n_p = st.n_pairs
        te = dict(te_nu=np.zeros(0), te_a=np.zeros((n_p, 0)), te_b=np.zeros((n_p, 0)), te_values=np.zeros(0))
    if prep.pairs is not None:
        te = dict(te, pair_k=np.ascontiguousarray(prep.pairs.values, dtype=float),
                  pair_gap=np.ascontiguousarray(prep.pair_gap, dtype=float),
                  pair_c_per_k=np.ascontiguousarray(model.mesh_damping / st.mean(), dtype=float),
                  pair_engaged=int(prep.pairs.engaged), pair_roll=np.ascontiguousarray(prep.pairs.roll, dtype=float),
                  pair_eps=_pair_eps(prep))
        exc = prep.excitation
        positions = exc.tooth_position if exc is not None else np.zeros(0)
        slopes = exc.tooth_slope if exc is not None else np.zeros(0)
        if positions.size or slopes.size:
            n_t = max(positions.size, slopes.size)
            te.update(tooth_position=np.ascontiguousarray(positions if positions.size else np.zeros(n_t), dtype=float),
                      tooth_slope=np.ascontiguousarray(slopes if slopes.size else np.zeros(n_t), dtype=float),
                      mesh_driver=np.array([0] * prep.model.planets + [1] * prep.model.planets, dtype=np.int64),
                      tooth_offset=np.ascontiguousarray(prep.pairs.tooth_offset),
                      tooth_shift=np.ascontiguousarray(prep.pairs.tooth_shift),
                      tooth_count=np.ascontiguousarray(prep.pairs.tooth_count))
    return _kernels.MeshArrays(
        idx=model.mesh_idx, val=model.mesh_val, damping=model.mesh_damping.copy(),
        k_values=np.ascontiguousarray(st.values, dtype=float), k_offsets=np.ascontiguousarray(st.offsets, dtype=np.int64),
        k_period=np.ascontiguousarray(st.period_cycles, dtype=np.int64), k_samples=int(st.samples_per_cycle),
        k_phase=np.ascontiguousarray(st.phase_cycles, dtype=float), **te)


def kernel_inputs(config, prep: Prepared, *, warmup: float, duration: float, runaway_m: float
                  ) -> _kernels.KernelInputs:
    """The kernel's constant inputs for ``config`` (copies: the kernel never writes into ``prep``)."""
    s = config.solver
    model = prep.model
    c = _kernels.newmark_constants(s.time_step_s, s.beta, s.gamma)
    sup = list(_kernels.SUPPORT_DOF)
    arrays = _kernels.ModelArrays(
        mass=model.mass.copy(), k_base=model.k_const + c[1] * model.c_const + c[0] * np.diag(model.mass),
        c_const=model.c_const.copy(), gyro=model.gyro.copy(), k_omega=model.k_omega.copy(), f0=prep.f0.copy(),
        f_acc=prep.f_acc.copy(), support_k=model.k_const[sup, sup])
    bearings = _kernels.BearingArrays(idx=model.bearing_idx, val=model.bearing_val,
                                      table=np.ascontiguousarray(prep.bearing_tab), damping=float(model.bearing_damping),
                                      **_defect_arrays(prep))
    options = _kernels.Options(dt=float(s.time_step_s), beta=float(s.beta), gamma=float(s.gamma),
                               runaway_m=float(runaway_m), backlash_m=float(config.mesh.backlash_m),
                               tolerance_m=float(s.backlash_tolerance_m), max_iter=int(s.max_backlash_iterations))
    return _kernels.KernelInputs(model=arrays, mesh=mesh_arrays(prep), bearings=bearings,
                                 motion=motion(config, prep, warmup, duration), options=options)


def _defect_arrays(prep: Prepared) -> dict:
    """The ``defect_*`` fields of :class:`._kernels.BearingArrays` (defaults: no defect)."""
    dt = prep.defect_table
    if dt is None:
        return dict(defect_planet=-1, defect_table=np.zeros((3, 1, 1)), defect_rate=np.zeros(2),
                    defect_phase=np.zeros(2))
    return dict(defect_planet=int(prep.bearing_defect.planet_index), defect_table=np.ascontiguousarray(dt.table),
                defect_rate=np.ascontiguousarray(dt.rate, dtype=float),
                defect_phase=np.ascontiguousarray(dt.phase0, dtype=float))


def _t0_system(config, prep: Prepared):
    """Stiffness at t = 0 and the load including the transmission-error and backlash offsets of the meshes
    (all in drive-side contact) and the damping force of the TE rate (the system starts at rest).

    With tooth-pair contact: the pairs in contact at the static equilibrium (:func:`initial_pair_contact`),
    each with its own separation."""
    model = prep.model
    st = prep.stiffness
    angle0 = float(config.operating.initial_carrier_angle_rad)
    x0 = prep.mesh_per_rad * angle0
    m = config.mesh
    e, edot = _te_at(prep, x0)
    d = model.mesh_vectors()
    _, _, al = _kernels.carrier_motion(0.0, motion(config, prep, 0.0, 1.0))
    blocks = _t0_blocks(prep, angle0)
    if prep.pairs is None:
        k_t0 = st.evaluate(x0)
        k = model.stiffness(k_t0, blocks, omega=prep.carrier_speed)
        offset = d.T @ (k_t0 * (e + m.backlash_m))
        f = prep.f0 + al * prep.f_acc + offset
        return k, f, d.T @ (model.mesh_damping * edot)
    kpm, gpm, gdm = _pair_state_at(prep, x0)
    c_per_k = model.mesh_damping / st.mean()
    on = kpm > 0
    for _ in range(4 * kpm.shape[1] + 4):  # active set: the pairs whose static force pushes
        k_mesh = np.where(on, kpm, 0.0).sum(axis=1)
        offset = np.where(on, kpm * (e[:, None] + m.backlash_m + gpm), 0.0).sum(axis=1)
        k = model.stiffness(k_mesh, blocks, omega=prep.carrier_speed)
        f = prep.f0 + al * prep.f_acc + d.T @ offset
        q = np.linalg.lstsq(k, f, rcond=None)[0]
        delta = d @ q
        new = (kpm > 0) & (kpm * (delta[:, None] - e[:, None] - m.backlash_m - gpm) > 0)
        if np.array_equal(new, on):
            break
        on = new
    fd = np.where(on, c_per_k[:, None] * kpm * (edot[:, None] + gdm), 0.0).sum(axis=1)
    return k, f, d.T @ fd, on.astype(np.int64)


def _pair_eps(prep: Prepared) -> np.ndarray:
    """(P,) contact ratio of each mesh (sun-planet meshes first)."""
    n_pl = prep.model.planets
    return np.array([prep.pairs.contact_ratio[0 if p < n_pl else 1] for p in range(2 * n_pl)], dtype=float)


def initial_pair_contact(config, prep: Prepared) -> np.ndarray:
    """(P, M) int64: the engagement slots in contact at the static equilibrium at t = 0 (tooth-pair contact)."""
    return _t0_system(config, prep)[3]


def _pair_state_at(prep: Prepared, x0: float):
    """Slot stiffness, separation and separation rate (P, M) at mesh position ``x0``, as the kernel takes them."""
    st = prep.stiffness
    n_p, n_slot = st.n_pairs, prep.pairs.n_slots
    kpm, gpm, gdm = np.zeros((n_p, n_slot)), np.zeros((n_p, n_slot)), np.zeros((n_p, n_slot))
    mesh = mesh_arrays(prep)
    _kernels.pair_state(x0, prep.carrier_speed, prep.mesh_per_rad, mesh, kpm, gpm, gdm)
    return kpm, gpm, gdm


def _te_at(prep: Prepared, x0: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Transmission error (m) and its rate (m/s) of every pair at t = 0 (mesh position ``x0`` cycles), the
    kernel's formula in NumPy."""
    exc = prep.excitation
    st = prep.stiffness
    n_p = st.n_pairs
    if exc is None:
        return np.zeros(n_p), np.zeros(n_p)
    kw = exc.kernel_arrays()
    rate = 2.0 * math.pi * prep.mesh_per_rad * prep.carrier_speed
    if x0 == 0.0:  # sin(0) = 0, cos(0) = 1
        e = kw["te_b"].sum(axis=1)
        edot = rate * (kw["te_a"] @ kw["te_nu"])
    else:  # te_a sin(2 pi nu x) + te_b cos(2 pi nu x) and its derivative
        arg = 2.0 * math.pi * kw["te_nu"] * x0
        e = kw["te_a"] @ np.sin(arg) + kw["te_b"] @ np.cos(arg)
        edot = rate * ((kw["te_a"] * np.cos(arg) - kw["te_b"] * np.sin(arg)) @ kw["te_nu"])
    if kw["te_values"].size:
        from ..mesh.tables import periodic_lookup

        rr = np.empty(n_p)
        periodic_lookup(kw["te_values"], st.offsets, st.period_cycles, st.samples_per_cycle, st.phase_cycles, x0, rr)
        e = e + rr
        s = st.samples_per_cycle
        for p in range(n_p):  # slope of the interpolated table at x0, as the kernel takes it
            j, j1, _ = _kernels.periodic_interval((st.phase_cycles[p] + x0) * s, st.period_cycles[p] * s)
            edot[p] += (kw["te_values"][st.offsets[p] + j1] - kw["te_values"][st.offsets[p] + j]) * s * \
                prep.mesh_per_rad * prep.carrier_speed
    return e, edot


def initial_state(prep: Prepared, config=None) -> np.ndarray:
    """Static equilibrium at t = 0 (stiffness at that instant), with the rigid-body part u_c = 0.

    With ``config`` the mesh offsets of transmission error and backlash are included.
    """
    if config is None:
        model = prep.model
        k = model.stiffness(prep.stiffness.evaluate(0.0), _t0_blocks(prep), omega=prep.carrier_speed)
        f = prep.f0
    else:
        k, f = _t0_system(config, prep)[:2]
    q = np.linalg.lstsq(k, f, rcond=None)[0]
    return q - q[CARRIER_U] * prep.rigid


def initial_acceleration(config, prep: Prepared, q: np.ndarray) -> np.ndarray:
    """M^-1 (F - K q + C_mesh e') at t = 0 with the system at rest."""
    k, f, fdamp = _t0_system(config, prep)[:3]
    return (f - k @ q + fdamp) / prep.model.mass
