"""Planet load sharing under a planet position error, fixed and floating sun.

Truths: a planet whose pin is displaced tangentially takes a different share of the load; a floating sun (low radial
support stiffness) equalises the shares of three planets completely, since the sun finds the one position at which
all three meshes carry the same force (Kahraman, "Load sharing characteristics of planetary transmissions", Mech.
Mach. Theory 29(8), 1994; the trend of ISO 6336-1:2019 / AGMA 6123-C16 load-sharing factors, 1.0 for three planets
with a floating member). With four planets one floating member cannot: the two planets opposite each other share as
a pair (Kahraman 1994; Ligata, Kahraman & Singh, J. Mech. Des. 130, 2008).
"""
from __future__ import annotations

import pytest

from gearfaultgen import load_config
from gearfaultgen.config import ConfigError
from gearfaultgen.dynamics.simulate import simulate_dynamics

ERROR = {"mesh.contact_model": "tooth_pairs", "operating.load_torque_nm": 1500.0, "mesh.manufacturing_errors": False,
         "mesh.planet_position_error_um": 20.0}


def _k_gamma(preset, sun_support, error=ERROR):
    cfg = load_config(preset).with_overrides({**error, "bearings.support_stiffness_n_per_m.sun": sun_support})
    return simulate_dynamics(cfg, duration_s=0.1, store_states=False).load_sharing()


def test_exact_planets_share_equally():
    ls = _k_gamma("planet-3p", 1e9, {**ERROR, "mesh.planet_position_error_um": 0.0})
    assert ls["ring_planet"] == pytest.approx(1.0, abs=2e-3)


def test_a_floating_sun_equalises_three_planets():
    fixed, compliant, floating = (_k_gamma("planet-3p", k)["ring_planet"] for k in (1e9, 1e7, 1e5))
    assert fixed > 1.02                      # the displaced planet's share differs
    assert fixed > compliant > floating
    assert floating == pytest.approx(1.0, abs=5e-3)


def test_four_planets_share_in_diagonal_pairs():
    ls = _k_gamma("paper-4p", 1e5)
    share = ls["ring_planet_per_planet"]
    assert share[1] == pytest.approx(share[3], rel=1e-3) and share[0] == pytest.approx(share[2], rel=1e-2)
    assert ls["ring_planet"] > 1.2           # a floating sun cannot equalise the two pairs
    assert sum(share) == pytest.approx(4.0)


def test_position_error_must_be_finite():
    with pytest.raises(ConfigError, match="planet_position_error_um"):
        load_config("paper-4p").with_overrides({"mesh.planet_position_error_um": float("nan")})
