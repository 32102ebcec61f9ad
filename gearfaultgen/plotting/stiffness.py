"""Plots of mesh stiffness: one pair over a mesh cycle, crack-depth families, all 2N pairs with phases."""
from __future__ import annotations

import numpy as np

from . import require_matplotlib, save_figure

__all__ = ["plot_crack_family", "plot_loaded_te", "plot_mesh_set", "plot_pair_cycle"]


def plot_pair_cycle(pc, path, *, title: str = "") -> None:
    """Healthy (and cracked) stiffness of a :class:`~gearfaultgen.mesh.PairCycle`; writes ``path``."""
    plt = require_matplotlib()
    fig, ax = plt.subplots(figsize=(6.4, 3.6))
    ax.plot(pc.mesh_cycle, pc.stiffness / 1e8, label="healthy")
    if pc.cracked is not None:
        ax.plot(pc.mesh_cycle, pc.cracked / 1e8, label="cracked tooth in mesh")
    if getattr(pc, "faulted", None) is not None:
        nc = pc.faulted.size // pc.stiffness.size
        ax.plot(pc.faulted_mesh_cycle, np.tile(pc.stiffness, nc) / 1e8, color="0.6", lw=0.8,
                label="healthy (faulted tooth's engagement)")
        ax.plot(pc.faulted_mesh_cycle, pc.faulted / 1e8, label="faulted tooth in mesh")
    ax.set_xlabel("mesh cycle")
    ax.set_ylabel("mesh stiffness (1e8 N/m)")
    ax.set_title(title or f"contact ratio {pc.contact_ratio:.3f}")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    save_figure(fig, path, dpi=120)
    plt.close(fig)


def plot_crack_family(x_cycles, curves: dict, path, *, title: str = "") -> None:
    """Stiffness curves (N/m) on a common axis, one per label (e.g. crack depth); writes ``path``."""
    plt = require_matplotlib()
    fig, ax = plt.subplots(figsize=(7.0, 3.8))
    for label, k in curves.items():
        ax.plot(x_cycles, np.asarray(k) / 1e8, label=label, lw=1.2)
    ax.set_xlabel("mesh cycles")
    ax.set_ylabel("mesh stiffness (1e8 N/m)")
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, ncol=2)
    fig.tight_layout()
    save_figure(fig, path, dpi=120)
    plt.close(fig)


def plot_mesh_set(ms, n_cycles: float, path, *, title: str = "", samples: int = 20000,
                  carrier_cycles: float | None = None) -> None:
    """All 2N pair stiffnesses of a :class:`~gearfaultgen.mesh.MeshStiffnessSet` over ``n_cycles`` mesh cycles.

    Panels: the N sun-planet pairs; every ring-planet pair whose table is longer than one cycle (a cracked
    pair) on its own; the remaining ring-planet pairs. Legends give each pair's table phase (mesh cycles).
    With ``carrier_cycles`` (mesh cycles per carrier revolution) the x axis is in carrier revolutions.
    """
    plt = require_matplotlib()
    x = np.linspace(0.0, n_cycles, samples, endpoint=False)
    k = ms.evaluate(x) / 1e8
    n = ms.n_pairs // 2
    xs = x / carrier_cycles if carrier_cycles else x
    special = [p for p in range(ms.n_pairs) if ms.period_cycles[p] > 1]
    groups = [("sun-planet", [p for p in range(n) if p not in special])]
    groups += [(("sun-planet " if p < n else "ring-planet ") + f"{p % n + 1} (cracked)", [p]) for p in special]
    groups.append(("ring-planet", [p for p in range(n, 2 * n) if p not in special]))
    groups = [g for g in groups if g[1]]
    fig, axes = plt.subplots(len(groups), 1, figsize=(8.0, 2.2 * len(groups) + 0.6), sharex=True, squeeze=False)
    for ax, (name, pairs) in zip(axes[:, 0], groups):
        for p in pairs:
            kind = "sun-planet" if p < n else "ring-planet"
            ax.plot(xs, k[p], lw=0.6, label=f"{kind} {p % n + 1}: phase {ms.phase_cycles[p]:.3f}")
        ax.set_ylabel("1e8 N/m")
        ax.set_title(name, fontsize=9)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="lower right", ncol=2)
    axes[-1, 0].set_xlabel("carrier revolutions" if carrier_cycles else "mesh cycles")
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    save_figure(fig, path, dpi=120)
    plt.close(fig)


def plot_loaded_te(out: dict, path, *, title: str = "") -> None:
    """Loaded TE over a mesh cycle per torque and its peak to peak against the torque (the Harris map), from the
    ``gearfaultgen loaded-te`` record ``out``; writes ``path``."""
    plt = require_matplotlib()
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(10.0, 3.8))
    for t, te in zip(out["torque_nm"], out["loaded_te_m"]):
        ax.plot(out["mesh_cycle"], np.asarray(te) * 1e6, label=f"{t:g} N m")
    ax.set_xlabel("mesh cycle (from a pair's entry)")
    ax.set_ylabel("loaded static TE (um)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    bx.plot(out["torque_nm"], np.asarray(out["peak_to_peak_m"]) * 1e6, "o-")
    if out.get("design_torque_nm"):
        bx.axvline(out["design_torque_nm"], color="0.6", ls="--", lw=0.8, label="design torque")
        bx.legend(fontsize=8)
    bx.set_xscale("log")
    bx.minorticks_off()
    bx.set_xticks(out["torque_nm"], [f"{t:g}" for t in out["torque_nm"]])
    bx.set_xlabel("carrier torque (N m)")
    bx.set_ylabel("peak-to-peak loaded TE (um)")
    bx.grid(alpha=0.3, which="both")
    fig.suptitle(title or "loaded transmission error", fontsize=10)
    fig.tight_layout()
    save_figure(fig, path, dpi=120)
    plt.close(fig)
