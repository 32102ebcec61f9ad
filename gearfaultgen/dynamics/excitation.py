"""Manufacturing transmission error (TE) of the meshes: ISO 1328-1 accuracy grade, runout, tip relief.

The kernel's unloaded transmission error of mesh pair ``p`` (m, along the line of action; it enters the
mesh force as ``k (delta - e) + c (delta' - e')``) at ``x`` mesh cycles is::

    e_p(x) = r_p(x + phase_p) + sum_j A_pj sin(2 pi nu_j x + phi_pj)

with ``r_p`` the periodic tip-relief shape (a table on the mesh-stiffness grid, see below) and the sum
over the terms of :class:`TransmissionError` (orders ``nu_j`` in mesh cycles):

``legacy``
    ``transmission_error_um`` and ``transmission_error_phase_deg``: ``nu = 1``, ``phi_p = 2 pi phase_p +
    phase`` (the single sinusoid of earlier versions; unchanged behaviour).
``profile_k`` (k = 1, 2, 3)
    Mesh harmonics from the profile deviations. Every tooth of a gear carries the same (systematic)
    profile deviation, so the pair's unloaded TE repeats every mesh cycle. Model: a sawtooth of
    peak-to-valley ``F_alpha,pair`` per mesh cycle (the slope deviation that dominates a ground or hobbed
    profile, seen once per base pitch of roll), whose Fourier amplitudes are ``F / (pi k)``;
    ``F_alpha,pair = sqrt(F_alphaT,1^2 + F_alphaT,2^2)`` (root sum square of the two gears' total
    profile tolerances: independent errors). Gears at the limit of their grade: the amplitudes are the
    tolerance values (an assumption, the worst gear the grade admits; real gears lie below). Phase:
    ``phi_pk = 2 pi k phase_p + theta_{type,k}``, one random ``theta`` per mesh type (sun-planet,
    ring-planet) and harmonic, because the deviation is in the pair's own mesh cycle (which leads by
    ``phase_p``, as the stiffness tables) and the planets are made by the same process.
``sun_runout``, ``planet_runout``, ``ring_runout``
    Once-per-revolution eccentricity ``e = F_rT / 2`` of each gear (runout is the range of the radial
    probe position, twice the eccentricity of a purely eccentric gear). In the carrier frame the sun turns
    by ``2 pi x / Z_s`` per ``x`` mesh cycles, each planet by ``-2 pi x / Z_p`` and the ring by ``-2 pi x / Z_r``.
    An eccentricity vector ``e (cos a, sin a)`` of a body moves that body's flank along the mesh's line of
    action by its projection on the body's line-of-action coefficients ``(l_x, l_y)`` of
    :mod:`.model` (the involute property: a translation ``d`` of a base circle changes the mesh separation by
    ``d . l``), which raises the mesh force as a deflection would, so ``e_TE = -(e cos a, e sin a) . (l_x, l_y)``:

    * sun (``l = (-sin psi_sn, cos psi_sn)``, ``psi_sn = psi_n - alpha_s``, ``a = 2 pi x / Z_s + beta_s``):
      ``e_sn = e_s sin(2 pi x / Z_s + beta_s - psi_n + alpha_s + pi)`` -- the planets see the same line
      with phases ``-psi_n`` apart;
    * planet n in its (radial, tangential) axes, ``a = -2 pi x / Z_p + beta_n``: sun-planet mesh
      (``l = (-sin alpha_s, -cos alpha_s)``) ``e_p sin(2 pi x / Z_p - beta_n - alpha_s + pi)``, ring-planet
      mesh (``l = (sin alpha_r, -cos alpha_r)``) ``e_p sin(2 pi x / Z_p - beta_n + alpha_r + pi)``: one line
      of order ``1 / Z_p`` on both meshes of that planet, ``alpha_s + alpha_r`` apart;
    * ring (``l = (-sin psi_rn, cos psi_rn)``, ``psi_rn = psi_n + alpha_r``, ``a = -2 pi x / Z_r + beta_r``):
      ``e_rn = e_r sin(2 pi x / Z_r - beta_r + psi_n + alpha_r)``.

Random angles (``theta``, ``beta``) are drawn, uniform on [0, 2 pi), from the run's generator in this order:
``theta`` for (sun-planet k = 1, 2, 3, ring-planet k = 1, 2, 3), ``beta_s``, ``beta_1 .. beta_N``, ``beta_r``.
Without a generator they come from ``numpy.random.default_rng(DEFAULT_SEED)`` (deterministic).

ISO 1328-1:2013 flank tolerances (clause 5.3, equations for the tolerance class ``A``; m_n, d in mm,
results in um, ``s = sqrt(2)^(A - 5)``), rounded as the standard rounds tolerance values (above 10 um to
the integer, 5 to 10 um to 0.5 um, below 5 um to 0.1 um):

* single pitch ``f_pT = (0.001 d + 0.4 m_n + 5) s``;
* cumulative pitch ``F_pT = (0.002 d + 0.55 sqrt(d) + 0.7 m_n + 12) s``;
* profile slope ``f_HalphaT = (0.4 m_n + 0.001 d + 4) s``; profile form ``f_falphaT = (0.55 m_n + 5) s``;
* total profile ``F_alphaT = sqrt(f_HalphaT^2 + f_falphaT^2)``;
* runout ``F_rT = 0.9 F_pT`` (the standard's informative runout tolerance; runout is otherwise a
  separate agreement).

Validity: 0.5 <= m_n <= 70 mm, 5 <= d <= 15000 mm (outside, a ``ConfigError``). The formulas were taken
from the standard's text as reproduced by several independent public implementations that agree; the
single pitch and cumulative pitch values are recorded for reference (single pitch deviations are
tooth-to-tooth and random, a broadband excitation this model leaves out).

Tip relief (``tip_relief_um = C_a``): a linear relief of depth ``C_a`` on the tip of every tooth of both
gears, starting at the start of single-tooth contact ("long" relief over the double-contact zone, ``L = eps - 1``
mesh cycles of roll from each tip). One tooth pair ``s`` mesh cycles after entering contact (the driven tip
enters, the driver tip leaves at ``s = eps``) is separated by ``d(s) = C_a (max(0, 1 - s/L) + max(0, 1 -
(eps - s)/L))``. With all pairs in contact, the loaded deflection shares the load as ``sum_i k_i (delta - d_i)``,
so the relief acts as the unloaded TE ``r = sum_i k_i d_i / sum_i k_i`` (stiffness-weighted over the
pairs in contact, ``k_i`` the single-pair stiffness of the mesh model). Simplifications: the pairs are taken
to stay in contact (relief below the loaded deflection), the weights are the healthy single-pair stiffness,
and the table has the stiffness grid's period and phase.

References
----------
ISO 1328-1:2013, Cylindrical gears -- ISO system of flank tolerance classification -- Part 1: Definitions
and allowable values of deviations relevant to flanks of gear teeth.
D. B. Welbourn, "Fundamental knowledge of gear noise -- a survey", Proc. IMechE Conf. Noise and Vibration
of Engines and Transmissions, 1979, C117/79 (TE from profile and pitch errors, once-per-revolution runout).
H. N. Oezguven, D. R. Houser, "Dynamic analysis of high speed gears by using loaded static transmission
error", J. Sound Vib. 125(1), 1988 (loaded TE as the stiffness-weighted separation of the pairs in contact).
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass, field

import numpy as np

from .._validation import ConfigError
from ..mesh.relief import relief_length_pitches, tip_relief_depth, tip_relief_separation  # noqa: F401 - re-exported

__all__ = ["DEFAULT_SEED", "TransmissionError", "build_transmission_error", "iso1328_round",
           "iso1328_tolerances", "relief_length_pitches", "tip_relief_depth", "tip_relief_separation"]

#: Seed of the generator used for the random TE phases when no generator is passed.
DEFAULT_SEED = 1328
#: Mesh harmonics of the profile deviation.
PROFILE_ORDERS = (1, 2, 3)
_MODULE_RANGE_MM = (0.5, 70.0)
_DIAMETER_RANGE_MM = (5.0, 15000.0)


def iso1328_round(value_um: float) -> float:
    """ISO 1328-1:2013 rounding of a tolerance value (um): > 10 to 1, 5 to 10 to 0.5, < 5 to 0.1."""
    if value_um > 10.0:
        return float(math.floor(value_um + 0.5))
    if value_um >= 5.0:
        return float(math.floor(2.0 * value_um + 0.5) / 2.0)
    return float(math.floor(10.0 * value_um + 0.5) / 10.0)


def iso1328_tolerances(grade: int, module_mm: float, diameter_mm: float) -> dict[str, float]:
    """ISO 1328-1:2013 flank tolerances (um, rounded) of a gear of tolerance class ``grade``.

    Keys ``f_pT, F_pT, f_HalphaT, f_falphaT, F_alphaT, F_rT`` (see the module docstring).
    """
    if not (_MODULE_RANGE_MM[0] <= module_mm <= _MODULE_RANGE_MM[1]):
        raise ConfigError(f"`gearbox.module_mm` = {module_mm:g} is outside the range of the ISO 1328-1 tolerance "
                          f"formulas ({_MODULE_RANGE_MM[0]:g} to {_MODULE_RANGE_MM[1]:g} mm); set "
                          "`mesh.manufacturing_errors = false`")
    if not (_DIAMETER_RANGE_MM[0] <= diameter_mm <= _DIAMETER_RANGE_MM[1]):
        raise ConfigError(f"a reference diameter of {diameter_mm:g} mm is outside the range of the ISO 1328-1 "
                          f"tolerance formulas ({_DIAMETER_RANGE_MM[0]:g} to {_DIAMETER_RANGE_MM[1]:g} mm); set "
                          "`mesh.manufacturing_errors = false`")
    s = math.sqrt(2.0) ** (grade - 5)
    m, d = module_mm, diameter_mm
    f_pt = (0.001 * d + 0.4 * m + 5.0) * s
    f_cum = (0.002 * d + 0.55 * math.sqrt(d) + 0.7 * m + 12.0) * s
    f_h = (0.4 * m + 0.001 * d + 4.0) * s
    f_f = (0.55 * m + 5.0) * s
    return {"f_pT": iso1328_round(f_pt), "F_pT": iso1328_round(f_cum), "f_HalphaT": iso1328_round(f_h),
            "f_falphaT": iso1328_round(f_f), "F_alphaT": iso1328_round(math.hypot(f_h, f_f)),
            "F_rT": iso1328_round(0.9 * f_cum)}


@dataclass(frozen=True, eq=False)
class TransmissionError:
    """The TE of every mesh pair as a sum of sinusoids in mesh cycles plus a periodic relief table.

    Attributes
    ----------
    labels : tuple of str
        Name of each term j.
    order : ndarray (J,)
        ``nu_j``, cycles of the term per mesh cycle.
    amplitude_m, phase_rad : ndarray (P, J)
        ``A_pj`` (m, >= 0) and ``phi_pj`` (rad).
    relief : ndarray
        Tip-relief TE on the mesh-stiffness table grid (same layout as ``MeshStiffnessSet.values``), m; empty
        when there is no relief.
    tooth_position : ndarray (T,)
        Position deviation of every tooth flank (m; layout :func:`gearfaultgen.mesh.pairs.tooth_layout`) for
        tooth-pair contact; empty without pitch deviations.
    tooth_slope : ndarray (T,)
        Profile slope deviation ``f_Halpha`` of every tooth flank (m; same layout) for tooth-pair contact.
    info : dict
        JSON-able record: grade, ISO tolerances per gear (um), drawn angles (rad), tip relief.
    """

    labels: tuple
    order: np.ndarray
    amplitude_m: np.ndarray
    phase_rad: np.ndarray
    relief: np.ndarray
    info: dict
    tooth_position: np.ndarray = field(default_factory=lambda: np.zeros(0))
    tooth_slope: np.ndarray = field(default_factory=lambda: np.zeros(0))

    @property
    def n_terms(self) -> int:
        return int(self.order.size)

    def kernel_arrays(self) -> dict:
        """``te_nu`` (J,), ``te_a = A cos(phi)`` and ``te_b = A sin(phi)`` (P, J) and ``te_values`` for the kernel."""
        return dict(te_nu=np.ascontiguousarray(self.order, dtype=float),
                    te_a=np.ascontiguousarray(self.amplitude_m * np.cos(self.phase_rad)),
                    te_b=np.ascontiguousarray(self.amplitude_m * np.sin(self.phase_rad)),
                    te_values=np.ascontiguousarray(self.relief, dtype=float))

    def series(self, mesh_cycles) -> np.ndarray:
        """The sinusoidal part ``sum_j A_pj sin(2 pi nu_j x + phi_pj)``, shape (P, n), m (relief excluded)."""
        x = np.atleast_1d(np.asarray(mesh_cycles, dtype=float))
        arg = 2 * np.pi * self.order[None, :, None] * x[None, None, :] + self.phase_rad[:, :, None]
        return np.sum(self.amplitude_m[:, :, None] * np.sin(arg), axis=1)

    def record(self) -> dict:
        """JSON-able description (labels, orders, amplitudes, phases and ``info``) for results and files."""
        return {"labels": list(self.labels), "order": [float(v) for v in self.order],
                "amplitude_m": self.amplitude_m.tolist(), "phase_rad": self.phase_rad.tolist(), **self.info}

    def to_json(self) -> str:
        return json.dumps(self.record(), sort_keys=True)


def _relief_table(config, stiffness, pair_index: int, pair: str, c_a: float) -> np.ndarray:
    """Tip-relief TE of one mesh type over one mesh cycle on the stiffness grid (see the module docstring)."""
    from ..mesh.models import get_mesh_model

    s_per = int(stiffness.samples_per_cycle)
    eps = float(stiffness.contact_ratio[pair_index])
    if s_per < 8 or not math.isfinite(eps):
        raise ConfigError(f"`mesh.tip_relief_um` = {c_a * 1e6:g} needs gear-geometry mesh stiffness tables (contact "
                          "ratio and single-pair stiffness); the given stiffness set is constant")
    model = get_mesh_model(config.mesh.stiffness_model)(config.geometry, config.material)
    n_cyc = int(math.ceil(eps))
    s = np.arange(n_cyc * s_per) / s_per
    k1 = np.where(s < eps - 1e-12, model.single_pair(pair, s), 0.0)
    length = relief_length_pitches(config, pair, eps)
    if config.mesh.tip_relief_shape == "linear":  # written out as before: the lumped tables keep their bits
        d = c_a * (np.maximum(0.0, 1.0 - s / length) + np.maximum(0.0, 1.0 - (eps - s) / length))
    else:
        d = tip_relief_separation(s, eps, c_a, length, config.mesh.tip_relief_shape)
    d = np.where(s < eps - 1e-12, d, 0.0)
    num = (k1 * d).reshape(n_cyc, s_per).sum(axis=0)
    den = k1.reshape(n_cyc, s_per).sum(axis=0)
    return num / np.where(den > 0, den, 1.0)


def build_transmission_error(config, model, stiffness, rng: np.random.Generator | None = None) -> TransmissionError:
    """The TE terms of ``config`` for ``model`` (planet angles, pressure angles) and ``stiffness`` (phases)."""
    default = rng is None
    if default:
        rng = np.random.default_rng(DEFAULT_SEED)
    elif not isinstance(rng, np.random.Generator):
        raise ConfigError(f"`rng` must be a numpy.random.Generator or None, got {type(rng).__name__}")
    ms = config.mesh
    pairs = ms.contact_model == "tooth_pairs"
    n_pl = model.planets
    n_p = 2 * n_pl
    phase_p = np.asarray(stiffness.phase_cycles, dtype=float)
    psi = np.asarray(model.psi, dtype=float)
    a_s, a_r = model.alpha_s, model.alpha_r
    labels, orders, amps, phases = [], [], [], []

    def add(label, order, amp, phase):
        labels.append(label)
        orders.append(float(order))
        amps.append(np.asarray(amp, dtype=float))
        phases.append(np.mod(np.asarray(phase, dtype=float), 2 * np.pi))

    if ms.transmission_error_m > 0:
        add("legacy", 1.0, np.full(n_p, ms.transmission_error_m),
            2 * np.pi * phase_p + ms.transmission_error_phase_rad)
    info: dict = {"accuracy_grade": int(ms.accuracy_grade), "manufacturing_errors": bool(ms.manufacturing_errors),
                  "tip_relief_m": float(ms.tip_relief_m), "default_generator": default}
    c_a = tip_relief_depth(config)
    c_a_ring = tip_relief_depth(config, "ring_planet")
    if ms.tip_relief_design_torque_n_m > 0:
        info.update(tip_relief_m=float(c_a), tip_relief_ring_planet_m=float(c_a_ring),
                    tip_relief_design_torque_nm=float(ms.tip_relief_design_torque_n_m))
    g = config.geometry
    if ms.manufacturing_errors and g is not None:
        m_mm = g.module_m * 1e3
        zs, zp, zr = g.teeth_sun, g.teeth_planet, g.teeth_ring
        tol = {name: iso1328_tolerances(ms.accuracy_grade, m_mm, z * m_mm)
               for name, z in (("sun", zs), ("planet", zp), ("ring", zr))}
        theta = rng.uniform(0.0, 2 * np.pi, size=(2, len(PROFILE_ORDERS)))
        beta_s = float(rng.uniform(0.0, 2 * np.pi))
        beta_p = rng.uniform(0.0, 2 * np.pi, size=n_pl)
        beta_r = float(rng.uniform(0.0, 2 * np.pi))
        f_sp = math.hypot(tol["sun"]["F_alphaT"], tol["planet"]["F_alphaT"]) * 1e-6
        f_rp = math.hypot(tol["ring"]["F_alphaT"], tol["planet"]["F_alphaT"]) * 1e-6
        is_sp = np.arange(n_p) < n_pl
        frac = ms.tolerance_fraction
        if not pairs:  # tooth-pair contact: each pair's own profile slope instead (_tooth_deviations)
            for i, k in enumerate(PROFILE_ORDERS):
                amp = frac * np.where(is_sp, f_sp, f_rp) / (math.pi * k)
                add(f"profile_{k}", k, amp, 2 * np.pi * k * phase_p + np.where(is_sp, theta[0, i], theta[1, i]))
        e_s, e_p, e_r = (frac * 0.5 * tol[name]["F_rT"] * 1e-6 for name in ("sun", "planet", "ring"))
        zero = np.zeros(n_p)
        sun_amp, sun_ph = zero.copy(), zero.copy()
        sun_amp[:n_pl] = e_s
        sun_ph[:n_pl] = beta_s - psi + a_s + np.pi
        add("sun_runout", 1.0 / zs, sun_amp, sun_ph)
        pl_amp, pl_ph = np.full(n_p, e_p), np.concatenate([-beta_p - a_s + np.pi, -beta_p + a_r + np.pi])
        add("planet_runout", 1.0 / zp, pl_amp, pl_ph)
        ring_amp, ring_ph = zero.copy(), zero.copy()
        ring_amp[n_pl:] = e_r
        ring_ph[n_pl:] = -beta_r + psi + a_r
        add("ring_runout", 1.0 / zr, ring_amp, ring_ph)
        info.update(iso1328_um=tol, profile_phase_rad={"sun_planet": theta[0].tolist(), "ring_planet": theta[1].tolist()},
                    runout_angle_rad={"sun": beta_s, "planet": beta_p.tolist(), "ring": beta_r},
                    pair_profile_deviation_m={"sun_planet": f_sp, "ring_planet": f_rp},
                    eccentricity_m={"sun": e_s, "planet": e_p, "ring": e_r})
    relief = np.zeros(0)
    if ms.contact_model == "tooth_pairs":  # relief and pit are each pair's own separation (_setup._pair_tables)
        if c_a > 0 and g is None:
            raise ConfigError(f"`mesh.tip_relief_um` = {c_a * 1e6:g} needs a [gearbox] geometry")
        info["contact_model"] = "tooth_pairs"
    elif c_a > 0:
        if g is None:
            raise ConfigError(f"`mesh.tip_relief_um` = {c_a * 1e6:g} needs a [gearbox] geometry")
        cycle = {0: _relief_table(config, stiffness, 0, "sun_planet", c_a),
                 1: _relief_table(config, stiffness, 1, "ring_planet", c_a_ring)}
        relief = np.concatenate([np.tile(cycle[0 if p < n_pl else 1], int(stiffness.period_cycles[p]))
                                 for p in range(n_p)])
        if relief.size != stiffness.values.size:  # pragma: no cover - same layout by construction
            raise ConfigError("tip relief table does not match the stiffness table layout")
    separation = getattr(stiffness, "fault_separation", np.zeros(0))
    if separation.size and ms.contact_model != "tooth_pairs":  # a shallow spall's pit: a separation of its strip, added like relief
        relief = separation.copy() if relief.size == 0 else relief + separation
        info["fault_separation_max_m"] = float(separation.max())
    if ms.planet_position_error_m != 0.0:
        # a pin displaced by t along planet 1's tangential axis moves both of its flanks by t times the tangential
        # line-of-action coefficient (-cos alpha_s on the sun mesh, -cos alpha_r on the ring mesh; model.py), and
        # e_TE = -(d . l) as for runout: constant terms (order 0) of cos(alpha) t on that planet's two meshes
        t = ms.planet_position_error_m
        amp = np.zeros(n_p)
        amp[0], amp[n_pl] = abs(math.cos(a_s) * t), abs(math.cos(a_r) * t)
        add("planet_position", 0.0, amp, np.full(n_p, math.pi / 2 if t > 0 else -math.pi / 2))
        info["planet_position_error_m"] = t
    positions = slopes = np.zeros(0)
    if pairs and g is not None and (ms.pitch_deviation_fraction > 0 or ms.manufacturing_errors):
        positions, slopes = _tooth_deviations(config, n_pl, rng, info)
    if labels:
        amp_arr, ph_arr = np.stack(amps, axis=1), np.stack(phases, axis=1)
    else:
        amp_arr, ph_arr = np.zeros((n_p, 0)), np.zeros((n_p, 0))
    return TransmissionError(labels=tuple(labels), order=np.asarray(orders, dtype=float), amplitude_m=amp_arr,
                             phase_rad=ph_arr, relief=relief, info=info, tooth_position=positions,
                             tooth_slope=slopes)


#: Profile slope deviation of a tooth: this share of its gear's drawn systematic value, the rest random per tooth.
PROFILE_SYSTEMATIC_SHARE = 0.8


def _tooth_deviations(config, n_pl: int, rng: np.random.Generator, info: dict) -> tuple[np.ndarray, np.ndarray]:
    """Per-tooth flank positions and profile slope deviations (m) for tooth-pair contact, drawn after every other
    term, flank by flank in the order of :func:`gearfaultgen.mesh.pairs.tooth_layout`.

    Positions (``mesh.pitch_deviation_fraction`` > 0): the tooth positions ``c_i`` are independent normal draws,
    made zero-mean and scaled so that the RMS of the single pitch deviations ``f_p,i = c_i - c_{i-1}`` (around the
    gear) is ``fraction * f_pT`` exactly; the cumulative pitch deviation is then that of independent positions
    (range about 3.5 x the RMS single pitch deviation), the once-per-revolution runout a separate term.

    Profile slope (``mesh.manufacturing_errors``): ``f_Halpha,i = tolerance_fraction * f_HalphaT * (0.8 v + 0.2
    w_i)``, ``v`` one uniform draw on [-1, 1] per flank (the systematic slope of its grinding or hobbing) and
    ``w_i`` uniform on [-1, 1] per tooth, so every tooth is inside its class for a fraction <= 1. A pair's
    separation from it is linear along its path of contact (:mod:`gearfaultgen.dynamics._kernels`)."""
    from ..mesh.pairs import tooth_layout

    g = config.geometry
    ms = config.mesh
    m_mm = g.module_m * 1e3
    layout = tooth_layout(g, n_pl)
    positions = np.zeros(sum(z for _, z in layout.values()))
    slopes = np.zeros_like(positions)
    rms, ranges, systematic = {}, {}, {}
    for name, (o, z) in layout.items():
        gear = name if name in ("sun", "ring") else "planet"
        teeth = {"sun": g.teeth_sun, "ring": g.teeth_ring, "planet": g.teeth_planet}[gear]
        tol = iso1328_tolerances(ms.accuracy_grade, m_mm, teeth * m_mm)
        if ms.pitch_deviation_fraction > 0:
            c = rng.standard_normal(z)
            c -= c.mean()
            target = ms.pitch_deviation_fraction * tol["f_pT"] * 1e-6
            c *= target / math.sqrt(np.mean((c - np.roll(c, 1)) ** 2))
            positions[o:o + z] = c
            rms[name] = target
            ranges[name] = float(np.ptp(c))
        if ms.manufacturing_errors:
            v = float(rng.uniform(-1.0, 1.0))
            w = rng.uniform(-1.0, 1.0, size=z)
            share = PROFILE_SYSTEMATIC_SHARE
            slopes[o:o + z] = ms.tolerance_fraction * tol["f_HalphaT"] * 1e-6 * (share * v + (1.0 - share) * w)
            systematic[name] = ms.tolerance_fraction * tol["f_HalphaT"] * 1e-6 * share * v
    if rms:
        info["pitch_deviation"] = {"fraction": ms.pitch_deviation_fraction, "single_pitch_rms_m": rms,
                                   "cumulative_pitch_range_m": ranges,
                                   "distribution": "independent normal tooth positions, single pitch RMS "
                                                   "fraction * f_pT"}
    if systematic:
        info["profile_slope"] = {"tolerance_fraction": ms.tolerance_fraction, "systematic_m": systematic,
                                 "distribution": "fraction * f_HalphaT * (0.8 v + 0.2 w_i), v per flank and w_i "
                                                 "per tooth uniform on [-1, 1]"}
    return positions, slopes
