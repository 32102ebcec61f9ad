"""`simulate --plot`: the figures show what they are for (both traces visible, sun-planet beside ring-planet,
the scale set by the recorded part, not the start-up)."""
from __future__ import annotations

import numpy as np
import pytest


@pytest.fixture(scope="module")
def result():
    pytest.importorskip("matplotlib")
    from gearfaultgen import load_config
    from gearfaultgen.simulation import simulate

    cfg = load_config("paper-4p").with_overrides({"operating.input_speed_rpm": 1500.0,
                                                  "operating.load_torque_nm": 80.0})  # 100 mV/g: the ADC clips
    return simulate(cfg, seed=0, duration_s=0.05, store_states=False)


def test_steady_limits_ignore_the_warm_up():
    from gearfaultgen.plotting.run import steady_limits

    t = np.linspace(-1.0, 1.0, 201)
    y = np.where(t < 0, 1e6, np.sin(7 * t))
    lo, hi = steady_limits(t, [y])
    assert -1.2 < lo < -0.9 and 0.9 < hi < 1.2


def test_figures(result):
    from gearfaultgen.plotting.run import run_figures

    dyn = result.dynamics
    assert dyn.time_s[0] < 0  # a warm-up is recorded before time 0
    dyn.mesh_force_n[:, :5] = 1e7  # a start-up spike far above the steady forces
    dyn.dte_m[:, :5] = 1.0
    figs = run_figures(result)
    for name, unit in (("mesh_forces.png", 1.0), ("dte.png", 1e6)):
        sun, ring = figs[name].axes[:2]
        assert all(ln.get_label().startswith("sun-planet") for ln in sun.lines)
        assert all(ln.get_label().startswith("ring-planet") for ln in ring.lines)
        values = dyn.mesh_force_n if name == "mesh_forces.png" else dyn.dte_m
        steady = values[:, dyn.time_s >= 0] * unit
        n = values.shape[0] // 2
        for ax, rows in ((sun, steady[:n]), (ring, steady[n:])):
            lo, hi = ax.get_ylim()
            assert lo <= rows.min() and hi >= rows.max()  # every recorded value is inside
            assert hi < 1.2 * rows.max() + 0.2 * abs(rows.min())  # and the spike does not set the scale
    top_whole, top_zoom = figs["sensor_time.png"].axes[0], figs["sensor_time.png"].axes[1]
    for ax, measured_on_top in ((top_whole, True), (top_zoom, False)):
        lines = {ln.get_label(): ln for ln in ax.lines}
        m, c = lines["measured (noise, ADC)"], lines["clean (no noise)"]
        assert (m.get_zorder() > c.get_zorder()) == measured_on_top
        if not measured_on_top:  # the clean line thin on top of a wider measured one
            assert c.get_linewidth() < m.get_linewidth()
        assert {"measured (noise, ADC)", "clean (no noise)"} <= {t.get_text() for t in
                                                                 (top_whole.get_legend().get_texts())}
    assert "ADC range" in {ln.get_label() for ln in top_whole.lines}  # the run clipped
    import matplotlib.pyplot as plt

    for fig in figs.values():
        plt.close(fig)
