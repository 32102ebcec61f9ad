"""Tooth-pair contact (``mesh.contact_model = "tooth_pairs"``): each pair in unilateral contact with its own
separation.

Truths:

- the quasi-static loaded transmission error of one mesh with linear tip relief is the root of the pairs' static
  equilibrium ``sum_m k_m max(0, delta - g_m) = W`` (solved here by Brent's method with the relief written out
  from its definition: a linear long relief of depth C_a over ``L = eps - 1`` base pitches from each tip;
  Velex & Maatar, J. Sound Vib. 191(5), 1996, eq. 6-9, the unilateral pair contact with profile deviations);
- the Harris map (Harris, Proc. IMechE 172, 1958): relief designed for a load minimises the peak-to-peak loaded
  TE at that load, so it is larger at half and at twice the load;
- the engagement slots of a mesh sum to its lumped stiffness table (the same pairs, summed in the other order);
- a pair's force never pulls: the least force of a pair in contact over a run is >= 0.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from gearfaultgen import load_config
from gearfaultgen.config import ConfigError
from gearfaultgen.dynamics import _kernels
from gearfaultgen.dynamics.excitation import tip_relief_separation
from gearfaultgen.dynamics.simulate import run_kernel, simulate_dynamics
from gearfaultgen.mesh import build_mesh_stiffness, get_mesh_model
from gearfaultgen.mesh.pairs import build_pair_tables, design_tip_relief

PAIR = "sun_planet"
W_DESIGN = 2000.0  # N along the line of action


@pytest.fixture(scope="module")
def paper():
    cfg = load_config("paper-4p")
    st = build_mesh_stiffness(cfg)
    return cfg, st, build_pair_tables(cfg, st)


def _static_te(cfg, load, c_a, x):
    """Root of sum_m k_m max(0, delta - g_m) = W at mesh position x (cycles) of a healthy sun-planet mesh."""
    model = get_mesh_model("potential_energy")(cfg.geometry, cfg.material)
    eps = model.contact_ratio(PAIR)
    length = eps - 1.0
    s = np.array([x + m for m in range(math.ceil(eps))])
    s = s[s < eps]
    k = model.single_pair(PAIR, s)
    g = c_a * (np.maximum(0.0, 1.0 - s / length) + np.maximum(0.0, 1.0 - (eps - s) / length))
    return brentq(lambda d: float(np.sum(k * np.maximum(0.0, d - g))) - load, 0.0, 1e-3, xtol=1e-15)


def _quasi_static_kernel(paper, load, c_a, cycles=1.0, per_cycle=4000):
    """The kernel on one DOF (the mesh deflection) with the mesh's engagement slots, a heavy mass and strong
    damping, driven slowly through ``cycles`` mesh cycles: mesh positions, deflection, the pairs' summed force
    plus the inertial force, and the final state."""
    cfg, st, pt = paper
    s_per = int(st.samples_per_cycle)
    eps = pt.contact_ratio[0]
    k_slots = np.ascontiguousarray(pt.values[:, :s_per])    # planet 1's sun-planet mesh, healthy: one cycle
    gap = np.ascontiguousarray(tip_relief_separation(pt.roll[:, :s_per], eps, c_a))
    mass, f_mesh = 200.0, 0.5  # kg, Hz: natural frequency ~200 Hz, 400 times the mesh frequency
    k_mean = float(k_slots.sum(axis=0).mean())
    c = 2 * 0.7 * math.sqrt(k_mean * mass)
    dt = 1.0 / (f_mesh * per_cycle)
    consts = _kernels.newmark_constants(dt, 0.25, 0.5)
    warm = per_cycle // 4
    n_steps = warm + int(cycles * per_cycle)
    inputs = _kernels.KernelInputs(
        model=_kernels.ModelArrays(mass=np.array([mass]), k_base=np.array([[consts[0] * mass]]),
                                   c_const=np.zeros((1, 1)), gyro=np.zeros((1, 1)), k_omega=np.zeros((1, 1)),
                                   f0=np.array([load]), f_acc=np.zeros(1), support_k=np.zeros(4)),
        mesh=_kernels.MeshArrays(idx=np.zeros((1, 6), dtype=np.int64), val=np.array([[1.0, 0, 0, 0, 0, 0]]),
                                 damping=np.array([c]), k_values=k_slots.sum(axis=0), k_offsets=np.array([0, s_per]),
                                 k_period=np.array([1]), k_samples=s_per, k_phase=np.zeros(1), te_values=np.zeros(0),
                                 te_nu=np.zeros(0), te_a=np.zeros((1, 0)), te_b=np.zeros((1, 0)),
                                 pair_k=k_slots, pair_gap=gap, pair_c_per_k=np.array([c / k_mean]),
                                 pair_engaged=pt.engaged, pair_roll=np.ascontiguousarray(pt.roll[:, :s_per]),
                                 pair_eps=np.array([eps])),
        bearings=_kernels.BearingArrays(idx=np.zeros((0, 2, 4), dtype=np.int64), val=np.zeros((0, 2, 4)),
                                        table=np.zeros((0, 3, 1)), damping=0.0),
        # one mesh cycle per carrier radian; the run starts a quarter cycle early to settle
        motion=_kernels.Motion(profile=_kernels.PROFILE_CONSTANT, w0=2 * math.pi * f_mesh, w1=0.0, t_ramp0=0.0,
                               t_ramp1=1.0, fluctuation=0.0, fluctuation_hz=1.0, mesh_per_rad=1 / (2 * math.pi),
                               cage_per_rad=0.0, angle0=-2 * math.pi * warm / per_cycle),
        options=_kernels.Options(dt=dt, beta=0.25, gamma=0.5, runaway_m=np.inf, backlash_m=0.0, tolerance_m=1e-15,
                                 max_iter=20))
    q0 = load / k_mean
    state = _kernels.State(q=np.array([q0]), v=np.zeros(1), a=np.zeros(1), contact=np.ones(1, dtype=np.int64),
                           pair_on=np.ones((1, k_slots.shape[0]), dtype=np.int64),
                           contact_stats=np.array([[0.0, np.inf, 0.0]]),
                           pair_engagement=np.array([int(math.floor(-warm / per_cycle))], dtype=np.int64))
    rec = _kernels.Records(q=np.empty((n_steps, 1)), v=np.empty((n_steps, 1)), a=np.empty((n_steps, 1)),
                           dte=np.empty((1, n_steps)),
                           force=np.empty((1, n_steps)), bearing=np.empty((0, 2, n_steps)),
                           support=np.empty((2, 2, 0)), angles=np.empty((4, n_steps)))
    status, _, n_bad = run_kernel(True, n_steps, 1, 0, inputs, state, rec)
    assert status == 0 and n_bad == 0
    x = rec.angles[_kernels.ANGLE_MESH, warm:]
    inertia = mass * rec.a[warm:, 0]
    return x, rec.dte[0, warm:], rec.force[0, warm:] + inertia, state


def test_slots_sum_to_the_lumped_tables(paper):
    cfg, st, pt = paper
    np.testing.assert_allclose(np.where(pt.in_contact(), pt.values, 0.0).sum(axis=0), st.values, rtol=1e-12)
    for overrides in ({"fault.type": "missing_tooth"},
                      {"fault.type": "crack", "fault.depth_mm": 2.0}):
        c = cfg.with_overrides(overrides)
        s = build_mesh_stiffness(c)
        p = build_pair_tables(c, s)
        np.testing.assert_allclose(np.where(p.in_contact(), p.values, 0.0).sum(axis=0), s.values, rtol=1e-9, atol=1.0)


def test_a_spall_pit_is_a_separated_strip(paper):
    """The pit's strip is its own slot: stiffness k_healthy - k_faulted, separated by the pit depth; the other
    slots hold the lumped table of a pit out of contact."""
    cfg, _, _ = paper
    c = cfg.with_overrides({"fault.type": "spall", "fault.length_mm": 2.0, "fault.width_mm": 15.0,
                            "fault.depth_mm": 0.2})
    st = build_mesh_stiffness(c)  # 0.2 mm is deeper than the static deflection: the lumped strip carries nothing
    pt = build_pair_tables(c, st)
    assert pt.n_slots == 3
    strip = pt.values[-1]
    assert strip.max() > 0
    np.testing.assert_allclose(pt.pit[-1][strip > 0], 2e-4)
    np.testing.assert_allclose(np.where(pt.in_contact(), pt.values, 0.0)[:-1].sum(axis=0), st.values, rtol=1e-9,
                               atol=1.0)


@pytest.mark.parametrize("load", [0.5 * W_DESIGN, W_DESIGN, 2.0 * W_DESIGN])
def test_loaded_static_te_against_root_finding(paper, load):
    cfg = paper[0]
    c_a = design_tip_relief(cfg.geometry, cfg.material, PAIR, W_DESIGN)
    x, dte, force, state = _quasi_static_kernel(paper, load, c_a)
    frac = np.mod(x, 1.0)
    # above the design load a pair enters already overlapping its mate (delta > C_a at s = 0) and leaves still
    # loaded at its tip: the static TE jumps at the cycle start and at s = eps, and the kernel's damped mass needs
    # ~1 natural period (0.003 cycles here) to follow; positions within 0.01 cycles after a jump are left out
    exit_at = paper[2].contact_ratio[0] - 1.0
    pick = np.linspace(0, x.size - 1, 100).astype(int)
    after_jump = (frac[pick] < 0.01) | ((frac[pick] >= exit_at) & (frac[pick] < exit_at + 0.01))
    pick = pick[~after_jump & (frac[pick] < 0.999)]
    truth = np.array([_static_te(cfg, load, c_a, frac[i]) for i in pick])
    err = np.abs(dte[pick] - truth)
    assert err.max() <= 0.02 * truth.mean(), (err.max(), truth.mean())
    np.testing.assert_allclose(np.ptp(dte[pick]), np.ptp(truth), rtol=0.05, atol=0.01 * truth.mean())
    np.testing.assert_allclose(force, load, rtol=1e-6)  # balance: pair forces + inertia = load at every step
    assert state.contact_stats[0, 1] >= 0.0             # no pair in contact pulls


def test_harris_map(paper):
    """Relief designed for W: the loaded TE's peak to peak is least at W (half and twice W give more)."""
    cfg = paper[0]
    c_a = design_tip_relief(cfg.geometry, cfg.material, PAIR, W_DESIGN)
    pp = {f: np.ptp(_quasi_static_kernel(paper, f * W_DESIGN, c_a)[1]) for f in (0.5, 1.0, 2.0)}
    assert pp[1.0] < 0.5 * pp[0.5] and pp[1.0] < 0.5 * pp[2.0], pp


def test_unrelieved_pairs_carry_the_load_alone_in_single_contact(paper):
    """Without relief, at a position of single contact the deflection is W / k_1 exactly."""
    cfg = paper[0]
    x, dte, _, _ = _quasi_static_kernel(paper, W_DESIGN, 0.0)
    model = get_mesh_model("potential_energy")(cfg.geometry, cfg.material)
    eps = model.contact_ratio(PAIR)
    frac = np.mod(x, 1.0)
    single = (frac > eps - 1 + 0.05) & (frac < 0.95)
    k1 = model.single_pair(PAIR, frac[single])
    np.testing.assert_allclose(dte[single], W_DESIGN / k1, rtol=0.01)


def test_a_run_never_pulls_and_reports_contact():
    cfg = load_config("paper-4p").with_overrides({"mesh.contact_model": "tooth_pairs", "mesh.tip_relief_um": 8.0,
                                                  "operating.load_torque_nm": 1500.0})
    res = simulate_dynamics(cfg, duration_s=0.05, store_states=False)
    info = res.contact
    assert info["model"] == "tooth_pairs" and info["steps"] > 0
    assert all(v is None or v >= 0.0 for v in info["min_pair_force_n"])
    assert all(0.0 <= v <= 1.0 for v in info["loss_fraction"])
    lumped = simulate_dynamics(cfg.with_overrides({"mesh.contact_model": "lumped"}), duration_s=0.05,
                               store_states=False)
    assert lumped.contact is None
    # the same mean load passes through the meshes (torque balance), whichever contact model
    np.testing.assert_allclose(np.mean(res.mesh_force_n, axis=1).sum(), np.mean(lumped.mesh_force_n, axis=1).sum(),
                               rtol=0.02)


def test_bad_contact_model():
    with pytest.raises(ConfigError, match="contact_model"):
        load_config("paper-4p").with_overrides({"mesh.contact_model": "pairs"})


def test_lumped_is_the_default_and_not_written():
    cfg = load_config("paper-4p")
    assert cfg.mesh.contact_model == "lumped"
    assert "contact_model" not in cfg.to_dict()["mesh"]
    assert cfg.with_overrides({"mesh.contact_model": "tooth_pairs"}).to_dict()["mesh"]["contact_model"] == "tooth_pairs"


def _slot_sweep(cfg, mesh_index, cycles):
    """pair_state over ``cycles`` mesh cycles, sampled at mid-cycle: (engagement-slot stiffness, separation)."""
    from gearfaultgen.dynamics._setup import mesh_arrays, prepare

    prep = prepare(cfg)
    mesh = mesh_arrays(prep)
    n_p, n_slot = 2 * cfg.planets, prep.pairs.n_slots
    kpm, gpm, gdm = np.zeros((n_p, n_slot)), np.zeros((n_p, n_slot)), np.zeros((n_p, n_slot))
    ks, gs = [], []
    for c in range(cycles):
        x = c + 0.5 - mesh.k_phase[mesh_index]  # table position c + 0.5 of this mesh
        _kernels.pair_state(x, prep.carrier_speed, prep.mesh_per_rad, mesh, kpm, gpm, gdm)
        ks.append(kpm[mesh_index].copy())
        gs.append(gpm[mesh_index].copy())
    return prep, np.array(ks), np.array(gs)


PITCH = {"mesh.contact_model": "tooth_pairs", "mesh.pitch_deviation_fraction": 0.4, "mesh.manufacturing_errors": False}


def test_pitch_deviations_follow_the_teeth():
    """Each pair's pitch separation is -(c_a + c_b) of the two teeth it meets: over one planet revolution of
    engagements the ring-planet sequence of slot 0 repeats with the planet's and ring's tooth counts, and its
    spectrum (in cycles^-1 of the engagement index) holds only the hunting-tooth lines k / Z_p and k / Z_r."""
    cfg = load_config("paper-4p").with_overrides(PITCH)
    zp, zr = cfg.geometry.teeth_planet, cfg.geometry.teeth_ring
    n_h = math.lcm(zp, zr)
    mesh = cfg.planets  # planet 1's ring-planet mesh
    prep, _, g = _slot_sweep(cfg, mesh, n_h)
    seq = -g[:, 0]
    spec = np.abs(np.fft.rfft(seq)) ** 2
    f = np.fft.rfftfreq(n_h)
    on_line = np.isclose(np.mod(f * zp, 1.0), 0.0, atol=1e-9) | np.isclose(np.mod(f * zp, 1.0), 1.0, atol=1e-9) | \
        np.isclose(np.mod(f * zr, 1.0), 0.0, atol=1e-9) | np.isclose(np.mod(f * zr, 1.0), 1.0, atol=1e-9)
    assert spec[~on_line].sum() <= 1e-20 * spec.sum()
    # the planet's ring-side flank alone (ring teeth held ideal): its single pitch deviations' RMS is the setting
    pos = prep.excitation.tooth_position.copy()
    o_r, z_r = 0 + cfg.geometry.teeth_sun, zr
    pos[o_r:o_r + z_r] = 0.0
    object.__setattr__(prep.excitation, "tooth_position", pos)
    from gearfaultgen.dynamics._setup import mesh_arrays
    from gearfaultgen.dynamics.excitation import iso1328_tolerances

    m = mesh_arrays(prep)
    kpm = np.zeros((2 * cfg.planets, prep.pairs.n_slots))
    gpm, gdm = np.zeros_like(kpm), np.zeros_like(kpm)
    planet_seq = []
    for c in range(zp):
        _kernels.pair_state(c + 0.5 - m.k_phase[mesh], prep.carrier_speed, prep.mesh_per_rad, m, kpm, gpm, gdm)
        planet_seq.append(-gpm[mesh, 0])
    planet_seq = np.array(planet_seq)
    f_pt = iso1328_tolerances(cfg.mesh.accuracy_grade, cfg.geometry.module_m * 1e3,
                              zp * cfg.geometry.module_m * 1e3)["f_pT"] * 1e-6
    rms = math.sqrt(np.mean((planet_seq - np.roll(planet_seq, 1)) ** 2))
    assert rms == pytest.approx(0.4 * f_pt, rel=0.05)


def test_pitch_deviation_and_crack_meet_the_same_tooth():
    """A crack on planet 1's ring-side tooth k and that tooth's pitch deviation arrive at the same engagements."""
    k = 7
    cfg = load_config("paper-4p").with_overrides({**PITCH, "fault.type": "crack", "fault.depth_mm": 2.0,
                                                  "fault.gear": "planet", "fault.planet_index": 0,
                                                  "fault.flank": "ring_side", "fault.tooth_index": k})
    healthy = load_config("paper-4p").with_overrides(PITCH)
    zp = cfg.geometry.teeth_planet
    mesh = cfg.planets
    prep, kc, g = _slot_sweep(cfg, mesh, zp)
    _, kh, _ = _slot_sweep(healthy, mesh, zp)
    cracked = np.argwhere(kc[:, 0] < kh[:, 0] * (1 - 1e-6))[:, 0]  # cycles at which slot 0 holds tooth k's pair
    assert cracked.size == 1
    layout_ring_side = cfg.geometry.teeth_sun + cfg.geometry.teeth_ring  # planet0_sun_side follows, then ring side
    c_tooth = prep.excitation.tooth_position[layout_ring_side + zp + k]
    ring_part = -g[cracked[0], 0] - c_tooth
    ring_teeth = prep.excitation.tooth_position[cfg.geometry.teeth_sun:layout_ring_side]
    assert np.min(np.abs(ring_teeth - ring_part)) < 1e-15


def test_pitch_deviation_needs_tooth_pairs():
    with pytest.raises(ConfigError, match="pitch_deviation_fraction"):
        load_config("paper-4p").with_overrides({"mesh.pitch_deviation_fraction": 0.3})
    with pytest.raises(ConfigError, match="pitch_deviation_fraction"):
        load_config("paper-4p").with_overrides({**PITCH, "mesh.pitch_deviation_fraction": 1.5})


def test_profile_slope_closes_the_pair_towards_each_tip():
    """A driver tooth with material added towards its tip (slope deviation h > 0) meets its mate early near its tip
    (s = eps, where the driver's tip leaves): the separation falls linearly by h over the path of contact; the
    driven tooth's slope acts the other way (its tip enters at s = 0)."""
    cfg = load_config("paper-4p").with_overrides({"mesh.contact_model": "tooth_pairs", "mesh.tolerance_fraction": 0.5})
    from gearfaultgen.dynamics._setup import mesh_arrays, prepare

    prep = prepare(cfg)
    m = mesh_arrays(prep)
    mesh = 0  # planet 1's sun-planet mesh: the sun drives
    kpm = np.zeros((2 * cfg.planets, prep.pairs.n_slots))
    gpm, gdm = np.zeros_like(kpm), np.zeros_like(kpm)
    fr = np.linspace(0.05, 0.6, 12)
    gaps = []
    for f in fr:
        _kernels.pair_state(3 + f - m.k_phase[mesh], prep.carrier_speed, prep.mesh_per_rad, m, kpm, gpm, gdm)
        gaps.append(gpm[mesh, 0])
    slope = np.polyfit(fr, gaps, 1)[0]
    eng = 3  # slot 0 at table cycle 3
    ts, tp = prep.pairs.tooth_shift[mesh], prep.pairs.tooth_count[mesh]
    o = prep.pairs.tooth_offset[mesh]
    h_sun = prep.excitation.tooth_slope[o[0] + (eng + ts[0]) % tp[0]]
    h_planet = prep.excitation.tooth_slope[o[1] + (eng + ts[1]) % tp[1]]
    assert slope == pytest.approx(-(h_sun - h_planet) / prep.pairs.contact_ratio[0], rel=1e-6)
    assert np.all(np.abs(prep.excitation.tooth_slope) <= 0.5 * 1e-6 * 10.0)  # inside half of any f_HalphaT here


def test_tolerance_fraction_scales_the_runout_and_keeps_the_lumped_default():
    from gearfaultgen.dynamics._setup import prepare

    full = prepare(load_config("paper-4p")).excitation
    half = prepare(load_config("paper-4p").with_overrides({"mesh.tolerance_fraction": 0.5})).excitation
    np.testing.assert_allclose(half.amplitude_m, 0.5 * full.amplitude_m, rtol=1e-15)
    np.testing.assert_array_equal(half.phase_rad, full.phase_rad)
    pairs = prepare(load_config("paper-4p").with_overrides({"mesh.contact_model": "tooth_pairs"})).excitation
    assert not any(label.startswith("profile_") for label in pairs.labels)  # per pair instead
    assert "profile_slope" in pairs.info


@pytest.mark.parametrize("overrides, message", [
    ({"mesh.tip_relief_um": 5.0, "mesh.tip_relief_length_mm": 50.0}, r"`mesh.tip_relief_length_mm` = 50 is longer"),
    ({"mesh.pitch_deviation_fraction": -0.1}, r"pitch_deviation_fraction"),
    ({"mesh.tolerance_fraction": 1.2}, r"tolerance_fraction"),
    ({"bearings.support_stiffness_n_per_m.sun": 0.0}, r"`bearings.support_stiffness_n_per_m.sun` must be > 0"),
])
def test_bad_input_names_the_key_and_the_limit(overrides, message):
    with pytest.raises(ConfigError, match=message):
        cfg = load_config("paper-4p").with_overrides({"mesh.contact_model": "tooth_pairs", **overrides})
        simulate_dynamics(cfg, duration_s=0.001, store_states=False)


def test_a_short_relief_separates_only_near_the_tips(paper):
    """Relief over 0.2 base pitches: no separation in the middle of the path of contact; C_a at each tip."""
    from gearfaultgen.dynamics.excitation import relief_length_pitches

    cfg, _, pt = paper
    eps = pt.contact_ratio[0]
    c = cfg.with_overrides({"mesh.tip_relief_length_mm": 0.2 * math.pi * 2.0 * math.cos(cfg.geometry.pressure_angle_rad)})
    length = relief_length_pitches(c, PAIR, eps)
    assert length == pytest.approx(0.2, rel=1e-9)
    s = np.array([0.0, 0.1, 0.2, 0.5 * eps, eps - 0.2, eps - 1e-9])
    np.testing.assert_allclose(tip_relief_separation(s, eps, 5e-6, length), [5e-6, 2.5e-6, 0, 0, 0, 5e-6], atol=1e-12)


def _against_solve_ivp(load, relief_um, step_us, t_end):
    """DTE against the reference over ``t_end`` from rest: max and RMS error and fluctuation, the run's contact."""
    from gearfaultgen.dynamics._setup import prepare
    from gearfaultgen.dynamics.reference import solve_reference
    from gearfaultgen.mesh import build_mesh_stiffness

    cfg = load_config("paper-4p").with_overrides({
        "mesh.contact_model": "tooth_pairs", "operating.load_torque_nm": load, "mesh.tip_relief_um": relief_um,
        "solver.time_step_us": step_us, "solver.beta": 1 / 12, "solver.warmup_s": 0.0, "mesh.tolerance_fraction": 0.5})
    st = build_mesh_stiffness(cfg)
    res = simulate_dynamics(cfg, stiffness=st, duration_s=t_end, record_rate_hz=100_000, antialias=False,
                            store_states=False)
    prep = prepare(cfg, stiffness=st)
    sol = solve_reference(cfg, prep, t_end, res.time_s, rtol=1e-8)
    assert sol.status == 0
    ref = prep.model.mesh_vectors() @ sol.y[:prep.model.n_dof]
    fluct = ref - ref.mean(axis=1, keepdims=True)
    return dict(max_err=float(np.abs(res.dte_m - ref).max()), max_fluct=float(np.abs(fluct).max()),
                rms_err=float(np.sqrt(np.mean((res.dte_m - ref) ** 2))), rms_fluct=float(np.sqrt(np.mean(fluct ** 2))),
                contact=res.contact)


@pytest.mark.slow
def test_newmark_tooth_pairs_match_solve_ivp_in_full_contact():
    """The kernel's active-set iteration against an independent integrator (scipy RK45) of the same equations with
    each pair's force evaluated directly as max(0, spring + damper): 1500 N m, 8 um relief, pairs entering and
    leaving as the mesh turns."""
    r = _against_solve_ivp(1500.0, 8.0, 2.5, 0.004)
    assert max(r["contact"]["loss_fraction"]) == 0.0
    assert r["rms_err"] < 0.02 * r["rms_fluct"], r
    assert r["max_err"] < 0.06 * r["max_fluct"], r


@pytest.mark.slow
def test_newmark_tooth_pairs_converge_to_solve_ivp_while_rattling():
    """At the preset's 100 N m the runout unloads pairs and meshes (contact lost in 16-85 % of the steps): the
    impacts make the step error first order, and the kernel converges to the reference as the step shrinks."""
    coarse = _against_solve_ivp(100.0, 0.7, 2.5, 0.001)
    fine = _against_solve_ivp(100.0, 0.7, 1.0, 0.001)
    assert max(fine["contact"]["loss_fraction"]) > 0.1   # the case does rattle
    assert fine["max_err"] < 0.5 * coarse["max_err"], (fine, coarse)
    assert fine["max_err"] < 0.05 * fine["max_fluct"], fine


def test_relief_designed_for_a_torque():
    """`tip_relief_design_torque_nm` = T gives the relief designed for T's sun-planet mesh force, W = T_sun /
    (N r_b,sun) with T_sun = T / (1 + Z_r / Z_s) (fixed ring, torque balance)."""
    from gearfaultgen.dynamics._setup import prepare
    from gearfaultgen.dynamics.excitation import tip_relief_depth

    cfg = load_config("paper-4p").with_overrides({"mesh.contact_model": "tooth_pairs",
                                                  "mesh.tip_relief_design_torque_nm": 800.0})
    g = cfg.geometry
    w = 800.0 / (1 + g.teeth_ring / g.teeth_sun) / (cfg.planets * g.base_radius("sun"))
    c_a = design_tip_relief(g, cfg.material, PAIR, w)
    assert tip_relief_depth(cfg) == pytest.approx(c_a, rel=1e-12)
    c_ring = design_tip_relief(g, cfg.material, "ring_planet", w)   # the same force, the ring mesh's own stiffness
    assert tip_relief_depth(cfg, "ring_planet") == pytest.approx(c_ring, rel=1e-12) and c_ring != pytest.approx(c_a)
    prep = prepare(cfg)
    assert prep.excitation.info["tip_relief_m"] == pytest.approx(c_a)
    half = prep.stiffness.offsets[cfg.planets]  # sun-planet tables first
    inside = prep.pairs.in_contact()
    assert prep.pair_gap[:, :half][inside[:, :half]].max() == pytest.approx(c_a, rel=1e-9)  # full depth at the tips
    assert prep.pair_gap[:, half:][inside[:, half:]].max() == pytest.approx(c_ring, rel=1e-9)
    with pytest.raises(ConfigError, match="both set the tip relief"):
        cfg.with_overrides({"mesh.tip_relief_um": 5.0})


def test_parabolic_relief_starts_without_a_kink():
    """A parabolic relief: C_a at each tip, 0 from where it starts, and no slope change there (the linear one
    changes slope by C_a / L)."""
    eps, c_a, length = 1.665, 5e-6, 0.665
    h = 1e-6
    for shape, kink in (("parabolic", 0.0), ("linear", c_a / length)):
        d = lambda s, shape=shape: tip_relief_separation(np.array([s]), eps, c_a, length, shape)[0]  # noqa: E731
        assert d(0.0) == pytest.approx(c_a) and d(eps - 1e-12) == pytest.approx(c_a)
        slope_in = (d(length) - d(length - h)) / h
        slope_out = (d(length + h) - d(length)) / h
        assert abs(slope_out - slope_in) == pytest.approx(kink, abs=1e-3 * c_a / length)
    with pytest.raises(ConfigError, match="tip_relief_shape"):
        load_config("paper-4p").with_overrides({"mesh.tip_relief_shape": "circular"})


def test_simulate_reports_contact_and_load_sharing(tmp_path, capsys):
    from gearfaultgen.cli import main

    code = main(["simulate", "paper-4p", "--out", str(tmp_path / "r.h5"), "--duration", "0.05", "--load-nm", "1500",
                 "--set", "mesh.contact_model=tooth_pairs", "--set", "mesh.tip_relief_design_torque_nm=1500",
                 "--set", "sensor.sensitivity_mv_per_g=5", "--numerics", "native"])  # in this process: no compile
    assert code == 0
    out = capsys.readouterr().out
    line = [x for x in out.splitlines() if x.startswith("wrote ") and "rms_m_s2" in x][0]
    import json

    summary = json.loads(line.split(": ", 1)[1])
    assert summary["min_pair_force_n"] >= 0.0 and summary["load_sharing_factor"] >= 1.0
    assert 0.0 <= summary["contact_loss_fraction"] <= 1.0


def test_loaded_te_closed_form_against_root_finding_and_the_kernel(paper):
    """mesh.relief.loaded_transmission_error (the active set of the piecewise-linear equilibrium, exact) against
    Brent's method on the same equilibrium and against the kernel driven quasi-statically."""
    from gearfaultgen.mesh.relief import harris_map, loaded_transmission_error

    cfg = paper[0]
    c_a = design_tip_relief(cfg.geometry, cfg.material, PAIR, W_DESIGN)
    c = cfg.with_overrides({"mesh.tip_relief_um": c_a * 1e6})
    x, delta = loaded_transmission_error(c, PAIR, W_DESIGN)
    for i in range(0, x.size, 16):
        assert delta[i] == pytest.approx(_static_te(cfg, W_DESIGN, c_a, x[i]), rel=1e-9, abs=1e-15)
    xk, dk, _, _ = _quasi_static_kernel(paper, W_DESIGN, c_a)
    np.testing.assert_allclose(np.interp(np.mod(xk, 1.0), x, delta), dk, rtol=0.02)
    pp = harris_map(c, PAIR, [0.5 * W_DESIGN, W_DESIGN, 2 * W_DESIGN])
    assert pp[1] < 0.5 * pp[0] and pp[1] < 0.5 * pp[2]


def test_loaded_te_command(tmp_path, capsys):
    import json

    from gearfaultgen.cli import main

    png = tmp_path / "harris.png"
    assert main(["loaded-te", "paper-4p", "--set", "mesh.tip_relief_design_torque_nm=500", "--json",
                 "--plot", str(png)]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["torque_nm"] == [125.0, 250.0, 500.0, 1000.0, 2000.0] and out["design_torque_nm"] == 500.0
    pp = out["peak_to_peak_m"]
    assert pp[2] == min(pp)                                   # least at the design torque
    assert png.stat().st_size > 10_000
    assert main(["loaded-te", "paper-4p", "--torque-nm", "-5"]) == 2
    assert "`--torque-nm` must be > 0" in capsys.readouterr().err
