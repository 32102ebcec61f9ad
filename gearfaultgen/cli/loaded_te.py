"""`gearfaultgen loaded-te CONFIG [--pair ring_planet] [--torque-nm T ...] [--set KEY=VALUE] [--json] [--plot FILE]`.

The quasi-static loaded transmission error of one healthy mesh with the config's tip relief (`[mesh]
tip_relief_um` or `tip_relief_design_torque_nm`, `tip_relief_length_mm`, `tip_relief_shape`) over one mesh cycle,
at each carrier (output) torque, and its peak to peak against the torque: the Harris map (the relief designed
for a torque gives the least peak to peak there). The mesh force of a torque is its equal-sharing value,
``W = T / (1 + Z_r / Z_s) / (N r_b,sun)``, the same on the sun-planet and ring-planet meshes of a planet.
Default torques: 0.25, 0.5, 1, 2 and 4 times the relief's design torque, or the config's load. For example
``gearfaultgen loaded-te paper-4p --set mesh.tip_relief_design_torque_nm=500 --plot harris.png``.
"""
from __future__ import annotations

from ._common import add_config_argument, number, print_json
from ._overrides import add_set_argument, apply_overrides, parse_sets

__all__ = ["add_arguments", "run"]


def add_arguments(parser) -> None:
    add_config_argument(parser)
    parser.add_argument("--pair", choices=("sun_planet", "ring_planet"), default="ring_planet",
                        help="which mesh (default ring_planet)")
    parser.add_argument("--torque-nm", type=number, nargs="+", default=None, metavar="T",
                        help="carrier torques, N m (default: 0.25 to 4 x the design torque or the load)")
    add_set_argument(parser)
    parser.add_argument("--json", action="store_true", help="print JSON instead of a table")
    parser.add_argument("--plot", metavar="FILE.png", default=None, help="write the TE curves and the Harris map")


def run(args) -> int:
    import math

    import numpy as np

    from .._validation import ConfigError
    from ..config import load_config
    from ..mesh.relief import equal_share_mesh_force, loaded_transmission_error, tip_relief_depth

    cfg = apply_overrides(load_config(args.config), parse_sets(args.set))
    if cfg.geometry is None:
        raise ConfigError("`gearfaultgen loaded-te` needs a [gearbox] section (tooth geometry)")
    base = cfg.mesh.tip_relief_design_torque_n_m or cfg.operating.load_torque_n_m
    torques = args.torque_nm or [f * base for f in (0.25, 0.5, 1.0, 2.0, 4.0)]
    for t in torques:
        if not (math.isfinite(t) and t > 0):
            raise ConfigError(f"`--torque-nm` must be > 0, got {t!r}")
    curves = {}
    for t in torques:
        x, delta = loaded_transmission_error(cfg, args.pair, equal_share_mesh_force(cfg, t))
        curves[t] = delta
    out = {"pair": args.pair, "tip_relief_um": tip_relief_depth(cfg, args.pair) * 1e6,
           "tip_relief_shape": cfg.mesh.tip_relief_shape,
           "design_torque_nm": cfg.mesh.tip_relief_design_torque_n_m or None, "mesh_cycle": x,
           "torque_nm": list(torques), "mesh_force_n": [equal_share_mesh_force(cfg, t) for t in torques],
           "loaded_te_m": [curves[t] for t in torques],
           "peak_to_peak_m": [float(np.ptp(curves[t])) for t in torques]}
    if args.plot:
        from ..plotting.stiffness import plot_loaded_te

        plot_loaded_te(out, args.plot, title=f"{cfg.name or args.config}: {args.pair}")
    if args.json:
        print_json(out)
        return 0
    print(f"pair {args.pair}, tip relief {out['tip_relief_um']:.3g} um ({out['tip_relief_shape']})"
          + (f", designed for {out['design_torque_nm']:g} N m" if out["design_torque_nm"] else ""))
    print("| torque N m | mesh force N | mean TE um | peak to peak um |")
    print("|---|---|---|---|")
    for t, w, pp in zip(torques, out["mesh_force_n"], out["peak_to_peak_m"]):
        print(f"| {t:g} | {w:.1f} | {curves[t].mean() * 1e6:.3f} | {pp * 1e6:.3f} |")
    return 0
