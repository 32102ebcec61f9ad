"""Housing signal of paper-4p with the lumped mesh and with tooth-pair contact (issue 23's measurements).

For each case (the preset at 1100 rpm and its own load unless the case says otherwise; seed 1; the clean sensor
signal, no noise): RMS (m/s^2), the energy fraction above 5 kHz and at the first three mesh harmonics (+-3 Hz),
the ADC clipping of the measured signal, the ring-planet load-sharing factor and, for tooth pairs, the fraction of
solver steps without a pair in contact (mean over the meshes). The tip relief of a case marked "design" is
`gearfaultgen.mesh.pairs.design_tip_relief` at the case's sun-planet mesh force. Then the crack contrast of some
cases: a 2.5 mm ring-side crack on planet 1 against the same seed healthy, as the RMS of the difference over the
healthy RMS (near 1: chaotic, the fault's effect is lost in the decorrelation).

    python scripts/measure_contact.py [--duration 1.0] [--json out.json]
"""
from __future__ import annotations

import argparse
import json

import numpy as np

CASES = {
    "lumped, preset": {},
    "tooth pairs, preset": {"mesh.contact_model": "tooth_pairs"},
    "tooth pairs, design relief": {"mesh.contact_model": "tooth_pairs", "relief": "design"},
    "tooth pairs, design relief, ideal gears": {"mesh.contact_model": "tooth_pairs", "relief": "design",
                                                "mesh.manufacturing_errors": False},
    "lumped, design relief, ideal gears": {"relief": "design", "mesh.manufacturing_errors": False},
    "tooth pairs, design relief, tolerance fraction 0.25": {"mesh.contact_model": "tooth_pairs", "relief": "design",
                                                            "mesh.tolerance_fraction": 0.25},
    "tooth pairs, 500 N m, design relief, ideal gears": {"mesh.contact_model": "tooth_pairs", "relief": "design",
                                                         "operating.load_torque_nm": 500.0,
                                                         "mesh.manufacturing_errors": False},
    "tooth pairs, 500 N m, design relief, tolerance fraction 0.5": {
        "mesh.contact_model": "tooth_pairs", "relief": "design", "operating.load_torque_nm": 500.0,
        "mesh.tolerance_fraction": 0.5},
    "lumped, 500 N m, design relief": {"relief": "design", "operating.load_torque_nm": 500.0},
}


#: Crack contrast: the same seed healthy and with a 2.5 mm ring-side root crack on planet 1, tooth 0.
CRACK = {"fault.type": "crack", "fault.depth_mm": 2.5, "fault.gear": "planet", "fault.flank": "ring_side"}
CONTRAST_CASES = ("lumped, preset", "tooth pairs, design relief, tolerance fraction 0.25",
                  "lumped, 500 N m, design relief", "tooth pairs, 500 N m, design relief, tolerance fraction 0.5",
                  "tooth pairs, 500 N m, design relief, ideal gears")


def clean_signal(overrides: dict, duration: float):
    """The clean sensor signal of a case (the run's other results too)."""
    from gearfaultgen import load_config, simulation
    from gearfaultgen.mesh.pairs import design_tip_relief
    from gearfaultgen.mesh.relief import equal_share_mesh_force

    overrides = dict(overrides)
    relief = overrides.pop("relief", None)
    cfg = load_config("paper-4p").with_overrides({"operating.input_speed_rpm": 1100.0, "solver.duration_s": duration,
                                                  **overrides})
    if relief == "design":
        c_a = design_tip_relief(cfg.geometry, cfg.material, "sun_planet", equal_share_mesh_force(cfg, cfg.operating.load_torque_n_m))
        cfg = cfg.with_overrides({"mesh.tip_relief_um": c_a * 1e6})
    run = simulation.simulate(cfg, seed=1, store_states=False)
    return np.asarray(run.sensor.clean, dtype=float).ravel(), run, cfg


def contrast(overrides: dict, duration: float) -> dict:
    """RMS of (cracked - healthy) over the healthy RMS, same seed: small when the fault's effect is deterministic,
    near 1 or above when the response is chaotic (the two runs decorrelate)."""
    healthy = clean_signal(overrides, duration)[0]
    cracked = clean_signal({**overrides, **CRACK}, duration)[0]
    rms = float(np.sqrt(np.mean(healthy ** 2)))
    return dict(healthy_rms=rms, cracked_rms=float(np.sqrt(np.mean(cracked ** 2))),
                residual_ratio=float(np.sqrt(np.mean((cracked - healthy) ** 2)) / rms))


def measure(overrides: dict, duration: float) -> dict:
    x, run, cfg = clean_signal(overrides, duration)
    fs = run.sensor.fs_hz
    power = np.abs(np.fft.rfft((x - x.mean()) * np.hanning(x.size))) ** 2
    f = np.fft.rfftfreq(x.size, 1.0 / fs)
    g = cfg.geometry
    f_mesh = cfg.operating.input_speed_hz * g.teeth_sun * g.teeth_ring / (g.teeth_sun + g.teeth_ring)
    harmonics = [float(power[np.abs(f - k * f_mesh) <= 3.0].sum() / power.sum()) for k in (1, 2, 3)]
    contact = run.dynamics.contact
    return dict(rms_m_s2=float(np.sqrt(np.mean(x ** 2))), above_5khz=float(power[f > 5000.0].sum() / power.sum()),
                mesh_harmonics=harmonics, clipped_fraction=float(run.sensor.clipped_fraction),
                load_sharing=run.dynamics.load_sharing()["ring_planet"], tip_relief_um=cfg.mesh.tip_relief_m * 1e6,
                contact_loss=None if contact is None else float(np.mean(contact["loss_fraction"])),
                min_pair_force_n=None if contact is None else min(v for v in contact["min_pair_force_n"] if v is not None))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=1.0, help="recorded seconds per case (default 1.0)")
    ap.add_argument("--json", help="also write the table as JSON here")
    args = ap.parse_args()
    from tqdm.auto import tqdm

    out = {}
    print("| case | relief um | RMS m/s^2 | > 5 kHz | mesh 1x / 2x / 3x | clipped | K_gamma | contact loss |")
    print("|---|---|---|---|---|---|---|---|")
    for name, overrides in tqdm(CASES.items(), desc="cases", leave=False, disable=None):
        r = out[name] = measure(overrides, args.duration)
        loss = "-" if r["contact_loss"] is None else f"{100 * r['contact_loss']:.1f} %"
        h = " / ".join(f"{100 * v:.2f} %" for v in r["mesh_harmonics"])
        tqdm.write(f"| {name} | {r['tip_relief_um']:.2f} | {r['rms_m_s2']:.1f} | {100 * r['above_5khz']:.0f} % | {h} | "
                   f"{100 * r['clipped_fraction']:.1f} % | {r['load_sharing']:.3f} | {loss} |")
    print("\n| case (crack contrast) | healthy RMS | cracked RMS | residual / healthy |")
    print("|---|---|---|---|")
    crack = {}
    for name in tqdm(CONTRAST_CASES, desc="crack contrast", leave=False, disable=None):
        r = crack[name] = contrast(CASES[name], args.duration)
        tqdm.write(f"| {name} | {r['healthy_rms']:.1f} | {r['cracked_rms']:.1f} | {r['residual_ratio']:.3f} |")
    if args.json:
        with open(args.json, "w") as fh:
            json.dump({"signal": out, "crack_contrast": crack}, fh, indent=1)


if __name__ == "__main__":
    main()
