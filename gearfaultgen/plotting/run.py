"""Figures of one simulated run (`gearfaultgen simulate --plot DIR`): composes the dynamics and sensor plots.

Readability rules of these figures: the dynamics (DTE, mesh forces) are drawn in two panels, sun-planet and
ring-planet pairs apart (the ring-planet lines would hide the sun-planet ones), with the warm-up before time 0
shaded and the y-axis scaled to the recorded, steady part (time >= 0), so the start-up transient does not set
the scale. The sensor time figure shows both the measured and the clean signal: over the whole record the clean
one as a band behind and the measured one translucent on top; in the zoom the measured one wide behind and the
clean one thin on top; the ADC range is marked when the run clipped, and the noise (measured - clean) has its
own panel. The spectrum draws the noise spectrum behind, the clean one, and the measured one translucent on top.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from . import require_matplotlib, save_figure

__all__ = ["plot_run", "run_figures", "steady_limits"]

MEASURED = {"color": "0.7", "lw": 2.4, "zorder": 2}  # behind, wide: a halo around the clean line
CLEAN = {"color": "C3", "lw": 0.5, "zorder": 3}  # thin, on top
# a whole record is denser than the pixels: the clean trace as a band behind, the measured one translucent on top
CLEAN_DENSE = {"color": "C3", "lw": 0.6, "zorder": 2}
MEASURED_DENSE = {"color": "0.15", "lw": 0.5, "alpha": 0.55, "zorder": 3}
NOISE = {"color": "C0", "lw": 0.5, "zorder": 2}


def steady_limits(t: np.ndarray, ys, *, t_start: float = 0.0, margin: float = 0.05) -> tuple[float, float]:
    """(low, high) y-limits covering every row of ``ys`` at times ``t >= t_start`` (all times if none are), with
    ``margin`` of the range added on both sides."""
    t = np.asarray(t)
    sel = t >= t_start
    if not sel.any():
        sel = np.ones_like(t, dtype=bool)
    parts = [np.asarray(y)[..., sel] for y in ys]
    lo = min(float(np.min(p)) for p in parts)
    hi = max(float(np.max(p)) for p in parts)
    pad = margin * (hi - lo) if hi > lo else max(abs(hi), 1.0) * margin
    return lo - pad, hi + pad


def _pairs_figure(plt, t, values, scale: float, ylabel: str, title: str):
    """Two panels, sun-planet pairs (rows 0..N-1) and ring-planet pairs (N..2N-1), warm-up shaded, y from t >= 0."""
    n = values.shape[0] // 2
    fig, axes = plt.subplots(2, 1, figsize=(11.5, 5.6), sharex=True)
    for ax, kind, rows in ((axes[0], "sun-planet", range(n)), (axes[1], "ring-planet", range(n, 2 * n))):
        y = values[list(rows)] * scale
        for k, row in enumerate(y):
            ax.plot(t, row, lw=0.6, alpha=0.85, color=f"C{k}", label=f"{kind} {k + 1}")
        if t[0] < 0:
            ax.axvspan(t[0], 0.0, color="0.9", zorder=0, label="warm-up (not recorded)")
        ax.set_ylim(*steady_limits(t, y))
        ax.set_ylabel(ylabel)
        ax.set_title(f"{title}: {kind} meshes (y-scale from the recorded part, t >= 0)", fontsize=9)
        ax.grid(alpha=0.3)
        ax.legend(fontsize="small", loc="upper left", bbox_to_anchor=(1.005, 1.0))  # beside: the data fill the axes
    axes[1].set_xlabel("time (s)")
    return fig


def _adc_range_m_s2(sensor) -> float | None:
    m = sensor.measurement if isinstance(sensor.measurement, dict) else {}
    sens = m.get("sensitivity_mv_per_g")
    rng = m.get("adc_range_v")
    if not sens or not rng:
        return None
    return float(rng) / (float(sens) * 1e-3) * 9.80665


def run_figures(result) -> dict[str, object]:
    """The figures of ``result`` by file name (``dte.png``, ``mesh_forces.png``, ``dte_spectrum.png``,
    ``sensor_time.png``, ``sensor_spectrum.png``); the caller saves and closes them."""
    from ..kinematics import kinematics_from_config
    from ..transmission.spectrum import amplitude_spectrum
    from .dynamics import plot_spectrum as plot_dynamics_spectrum
    from .sensor import plot_spectrum, plot_time, spectrum_markers

    plt = require_matplotlib()
    dyn, sensor = result.dynamics, result.sensor
    mesh_hz = kinematics_from_config(result.config).mesh_hz if result.config.geometry is not None else None
    figs: dict[str, object] = {}
    t = np.asarray(dyn.time_s)
    figs["dte.png"] = _pairs_figure(plt, t, np.asarray(dyn.dte_m), 1e6, "DTE (µm)", "Dynamic transmission error")
    figs["mesh_forces.png"] = _pairs_figure(plt, t, np.asarray(dyn.mesh_force_n), 1.0, "mesh force (N)",
                                            "Dynamic mesh forces")
    n = dyn.dte_m.shape[0] // 2
    fig, ax = plt.subplots(figsize=(9, 3.5))
    plot_dynamics_spectrum(dyn, "dte_m", pair=n, ax=ax, max_hz=20 * mesh_hz if mesh_hz else None, mesh_hz=mesh_hz)
    figs["dte_spectrum.png"] = fig

    n_s = sensor.acceleration.shape[0]
    ts = np.asarray(sensor.time_s)
    zoom = (float(ts[0]), float(ts[0]) + (5.0 / mesh_hz if mesh_hz else 0.02))
    clipped = sensor.clipped_samples is not None and bool(np.any(np.asarray(sensor.clipped_samples) > 0))
    adc = _adc_range_m_s2(sensor) if clipped else None
    fig, axes = plt.subplots(2 * n_s, 2, figsize=(11, 4.6 * n_s), squeeze=False,
                             gridspec_kw={"width_ratios": [2, 1], "height_ratios": [2, 1] * n_s})
    for i in range(n_s):
        meas, clean = sensor.acceleration[i], sensor.clean[i]
        noise = meas - clean
        for col, t_range in ((0, None), (1, zoom)):
            top, bottom = axes[2 * i, col], axes[2 * i + 1, col]
            style_m, style_c = (MEASURED_DENSE, CLEAN_DENSE) if t_range is None else (MEASURED, CLEAN)
            plot_time(ts, meas, ax=top, label="measured (noise, ADC)", ylabel="acceleration (m/s²)",
                      t_range=t_range, **style_m)
            plot_time(ts, clean, ax=top, label="clean (no noise)", t_range=t_range, **style_c)
            if adc is not None:
                for sign in (1, -1):
                    top.axhline(sign * adc, color="k", ls="--", lw=0.7, zorder=4,
                                label="ADC range" if sign > 0 else None)
            plot_time(ts, noise, ax=bottom, label="measured - clean (noise)", ylabel="noise (m/s²)",
                      t_range=t_range, **NOISE)
            sel = slice(None) if t_range is None else (ts >= t_range[0]) & (ts <= t_range[1])
            top.set_ylim(*steady_limits(ts[sel], [meas[sel], clean[sel]], t_start=-np.inf))
            bottom.set_ylim(*steady_limits(ts[sel], [noise[sel]], t_start=-np.inf))
        what = f"sensor at {sensor.angles_deg[i]:g} deg ({sensor.direction})"
        if clipped:
            what += f", ADC clipped {100 * float(sensor.clipped_fraction):.3g} % of the samples"
        axes[2 * i, 0].set_title(f"{what}: whole record", fontsize=9)
        axes[2 * i, 1].set_title("zoom: 5 mesh periods" if mesh_hz else "zoom", fontsize=9)
        axes[2 * i, 0].legend(fontsize="small", loc="upper right", ncol=3)
        axes[2 * i + 1, 0].legend(fontsize="small", loc="upper right")
    figs["sensor_time.png"] = fig

    natural = sensor.path.get("path_natural_hz") if isinstance(sensor.path, dict) else None
    fig, axes = plt.subplots(n_s, 1, figsize=(11, 3.2 * n_s), squeeze=False)
    for i, ax in enumerate(axes[:, 0]):
        f, a = amplitude_spectrum(sensor.acceleration[i] - sensor.clean[i], sensor.fs_hz, "hann")
        if np.any(a > 0):
            plot_spectrum(f, a, ax=ax, label="measured - clean (noise)", logy=True, color="C0", lw=0.5, alpha=0.6,
                          zorder=1)
        f, a = amplitude_spectrum(sensor.clean[i], sensor.fs_hz, "hann")
        plot_spectrum(f, a, ax=ax, label="clean", logy=True, ylabel="amplitude (m/s²)",
                      f_range=(0.0, sensor.fs_hz / 2), **CLEAN_DENSE)
        f, a = amplitude_spectrum(sensor.acceleration[i], sensor.fs_hz, "hann")
        plot_spectrum(f, a, ax=ax, label="measured", logy=True, **MEASURED_DENSE)
        if mesh_hz and sensor.fs_hz / 2 / mesh_hz <= 40:
            spectrum_markers(ax, [k * mesh_hz for k in range(1, int(sensor.fs_hz / 2 / mesh_hz) + 1)], lw=0.4)
        if natural:
            for fn in natural:
                if fn < sensor.fs_hz / 2:
                    ax.axvline(fn, color="C2", ls="--", lw=0.8, zorder=0)
            ax.plot([], [], color="C2", ls="--", lw=0.8, label="housing modes")
        marks = " (dotted: mesh harmonics)" if mesh_hz and sensor.fs_hz / 2 / mesh_hz <= 40 else ""
        ax.set_title(f"sensor spectrum at {sensor.angles_deg[i]:g} deg, 0 to fs/2{marks}", fontsize=9)
        ax.legend(fontsize="small", loc="upper right")
    figs["sensor_spectrum.png"] = fig
    return figs


def plot_run(result, directory) -> list[Path]:
    """Write DTE, mesh-force, DTE-spectrum, sensor time and sensor spectrum PNGs of ``result`` into
    ``directory``; return their paths."""
    plt = require_matplotlib()
    out = Path(directory)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for name, fig in run_figures(result).items():
        path = out / name
        fig.tight_layout()
        save_figure(fig, path, dpi=120)
        plt.close(fig)
        written.append(path)
    return written
