"""Tip relief of the tooth-pair contact: its depth (set, or designed for a load), length and shape, and the
quasi-static loaded transmission error it gives one mesh (the Harris map).

A linear long relief of depth ``C_a`` on the tips of both gears separates a tooth pair at roll position ``s`` (base
pitches from its entry into contact; the driven tooth's tip enters at ``s = 0``, the driver's leaves at ``s =
eps``) by ``d(s) = C_a (r(1 - s/L) + r(1 - (eps - s)/L))``, ``L = eps - 1`` for the long relief or the given length,
``r(u) = max(0, u)`` (linear) or its square (parabolic). Loaded, the pairs in contact share the mesh force ``W`` as
``sum_m k_m max(0, delta - d_m) = W`` (each pair's single-pair stiffness ``k_m``); the deflection ``delta`` over a
mesh cycle is the loaded static transmission error (Harris, Proc. IMechE 172, 1958; Velex & Maatar, J. Sound Vib.
191(5), 1996).
"""
from __future__ import annotations

import numpy as np

from .._validation import ConfigError, check_choice, check_positive
from .models import get_mesh_model
from .potential_energy import pair_geometry

__all__ = ["design_tip_relief", "equal_share_mesh_force", "harris_map", "loaded_transmission_error", "relief_length_pitches",
           "tip_relief_depth", "tip_relief_separation"]


def design_tip_relief(geometry, material, pair: str, mesh_force_n: float, *, model: str = "potential_energy") -> float:
    """Depth ``C_a`` (m) of the long linear tip relief designed for the mesh force ``mesh_force_n`` (N): the
    deflection of one pair at mid-contact under that force, ``C_a = W / k_1(eps / 2)``.

    With this depth the pair entering and the pair leaving take up the load exactly as the single pair in
    between deflects, so the loaded transmission error's peak to peak is least at the design load and grows
    below and above it (the Harris map: S. L. Harris, "Dynamic loads on the teeth of spur gears", Proc. IMechE
    172 (1958) 87-112; D. R. Houser, "Gear noise sources and their prediction using mathematical models", SAE
    AE-15, 1990).
    """
    check_choice("pair", pair, ("sun_planet", "ring_planet"))
    check_positive("mesh_force_n", mesh_force_n)
    m = get_mesh_model(model)(geometry, material)
    eps = m.contact_ratio(pair)
    return float(mesh_force_n / m.single_pair(pair, np.array([0.5 * eps]))[0])


def tip_relief_depth(config, pair: str = "sun_planet") -> float:
    """The tip relief depth C_a (m) on ``pair``'s teeth: ``mesh.tip_relief_um``, or, with
    ``mesh.tip_relief_design_torque_nm``, the relief designed for that carrier torque
    (:func:`gearfaultgen.mesh.pairs.design_tip_relief` at its mesh force, equal load sharing: the same force on
    the sun-planet and the ring-planet mesh of a planet, each with its own single-pair stiffness)."""
    ms = config.mesh
    if ms.tip_relief_design_torque_n_m <= 0 or config.geometry is None:
        return ms.tip_relief_m
    force = equal_share_mesh_force(config, ms.tip_relief_design_torque_n_m)
    return design_tip_relief(config.geometry, config.material, pair, force, model=ms.stiffness_model)


def equal_share_mesh_force(config, carrier_torque_n_m: float) -> float:
    """Mesh force (N) of a carrier (output) torque with equal load sharing and the ring fixed: ``T_sun / (N
    r_b,sun)``, ``T_sun = T / (1 + Z_r / Z_s)``; the same on the sun-planet and ring-planet mesh of a planet."""
    g = config.geometry
    t_sun = carrier_torque_n_m / (1.0 + g.teeth_ring / g.teeth_sun)
    return t_sun / (config.planets * g.base_radius("sun"))


def relief_length_pitches(config, pair: str, contact_ratio: float) -> float:
    """Roll length of the tip relief in base pitches: ``mesh.tip_relief_length_mm`` over the pair's base pitch, or
    the long relief ``eps - 1``; a ConfigError beyond the path of contact (``eps`` base pitches)."""
    eps = float(contact_ratio)
    length = config.mesh.tip_relief_length_m
    if length <= 0.0:
        return max(eps - 1.0, 1e-6)
    p_b = pair_geometry(config.geometry, pair).base_pitch
    if length / p_b > eps:
        raise ConfigError(f"`mesh.tip_relief_length_mm` = {length * 1e3:g} is longer than the {pair.replace('_', '-')} "
                          f"path of contact ({eps * p_b * 1e3:.3g} mm, eps = {eps:.3f} base pitches of "
                          f"{p_b * 1e3:.3g} mm); allowed: 0 (long relief) to {eps * p_b * 1e3:.3g} mm")
    return length / p_b


def tip_relief_separation(roll, contact_ratio: float, c_a: float, length: float | None = None,
                          shape: str = "linear") -> np.ndarray:
    """Separation (m) that a tip relief of depth ``c_a`` on both gears gives a tooth pair at roll positions ``roll``
    (base pitches from its entry into contact; negative: no pair, 0 returned): ``d(s) = C_a (r(1 - s/L) + r(1 -
    (eps - s)/L))`` with ``L = eps - 1`` (the module docstring) or ``length`` base pitches and ``r(u) = max(0, u)``
    (``shape = "linear"``) or ``max(0, u)^2`` (``"parabolic"``: no slope change where the relief starts, as ground
    reliefs with a blended start); beyond ``eps`` its continuation (the kernel interpolates up to the tip with it)."""
    roll = np.asarray(roll, dtype=float)
    eps = float(contact_ratio)
    length = max(eps - 1.0, 1e-6) if length is None else float(length)
    u_driven = np.maximum(0.0, 1.0 - roll / length)
    u_driver = np.maximum(0.0, 1.0 - (eps - roll) / length)
    if shape == "parabolic":
        u_driven, u_driver = u_driven ** 2, u_driver ** 2
    return np.where(roll >= 0.0, c_a * (u_driven + u_driver), 0.0)


def loaded_transmission_error(config, pair: str, mesh_force_n: float, samples_per_cycle: int = 256):
    """Quasi-static loaded transmission error of one healthy ``pair`` mesh of ``config`` under ``mesh_force_n`` with
    the config's tip relief (:func:`tip_relief_depth`, its length and shape; no other deviations): mesh positions
    ``x`` (cycles from a pair's entry, ``samples_per_cycle`` of them) and the deflection ``delta`` (m) along the line
    of action, the exact root of the pairs' piecewise-linear equilibrium (module docstring) at each position."""
    check_choice("pair", pair, ("sun_planet", "ring_planet"))
    check_positive("mesh_force_n", mesh_force_n)
    m = get_mesh_model(config.mesh.stiffness_model)(config.geometry, config.material)
    eps = m.contact_ratio(pair)
    c_a = tip_relief_depth(config, pair)
    length = relief_length_pitches(config, pair, eps)
    x = np.arange(samples_per_cycle) / samples_per_cycle
    out = np.empty(samples_per_cycle)
    n_pairs = int(np.ceil(eps))
    for i, xi in enumerate(x):
        s = xi + np.arange(n_pairs)
        s = s[s < eps]
        k = m.single_pair(pair, s)
        g = tip_relief_separation(s, eps, c_a, length, config.mesh.tip_relief_shape)
        order = np.argsort(g)
        k, g = k[order], g[order]
        for n in range(1, k.size + 1):  # the n pairs of least separation in contact
            delta = (mesh_force_n + np.dot(k[:n], g[:n])) / k[:n].sum()
            if n == k.size or delta <= g[n]:
                break
        out[i] = delta
    return x, out


def harris_map(config, pair: str, mesh_forces_n) -> np.ndarray:
    """Peak-to-peak loaded transmission error (m) of ``pair`` at each mesh force (:func:`loaded_transmission_error`)."""
    return np.array([float(np.ptp(loaded_transmission_error(config, pair, float(w))[1])) for w in mesh_forces_n])
