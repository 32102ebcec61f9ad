"""Benchmark of the Newmark-beta dynamics kernel on the paper-4p preset (run by `make bench`).

Setup: paper-4p with the potential-energy mesh stiffness, time-varying needle bearings and 5 um backlash
(half-width), on one core. Measured in the same run:

- ``us_per_step``: CPU time (one core; robust to other jobs on a shared machine) per Newmark step spent
  in the numba step loop at the preset's step, after compilation; whole-call and wall times are printed;
- ``realtime_factor``: simulated seconds per CPU second of the whole ``simulate_dynamics`` call (setup,
  needle-bearing tables and eigen-analysis included) at that step;
- ``antialias_cost_ratio``: CPU time of that whole call with the default anti-aliased recording over the
  same with plain subsampling (``antialias=False``), interleaved in the same run;
- convergence of the default step: RMS difference of the sensor-relevant outputs (mesh forces, band-passed
  to the sensor band) against a run at a quarter of the step, relative to their RMS (target <= 2 %),
  for the preset's beta and for Fox-Goodwin (beta = 1/12);
- ``speedup_vs_solve_ivp``: CPU time per simulated second of scipy's RK45 (rtol 1e-6) on the same
  equations from the same initial state, divided by the Newmark step loop's (the whole-call ratio,
  setup included, is printed too); both DTE errors against a fine reference are printed so the
  accuracies can be compared;
- ``peak_mb``: peak resident memory of a fresh process running a 10 s simulation (default outputs), with
  the same for ``store_states=False`` and, ``peak_mb_streamed``, for the default outputs streamed to a
  temporary HDF5 file (``simulate_dynamics(..., out=group)``: memory stays at the chunk buffers), the part above the same process's baseline (peak after a 1 ms run:
  interpreter, NumPy, numba/LLVM and the kernel's cache load) and the private (anonymous) part at the end;
  ``pipeline_peak_mb``: the same for the whole ``simulate(cfg, store_states=False)`` (dynamics, transfer
  path and sensor), as a dataset worker runs it; ``cli_streamed_peak_mb`` for ``simulate_to_hdf5`` (what
  ``gearfaultgen simulate --out`` runs: default outputs, dynamics streamed into the run file) against
  ``cli_in_memory_peak_mb``, ``simulate(cfg)`` with the default outputs in memory.

- ``pair_contact_cost_ratio``: CPU time per step in the step loop with tooth-pair contact
  (``mesh.contact_model = "tooth_pairs"``) over the lumped mesh, same config otherwise, interleaved, best of 5:
  the preset as shipped (grade-6 errors, its light load) and at 1500 N m with 8 um tip relief (target <= 1.5).

``python scripts/bench_solver.py --memory`` runs only the memory measurements, ``--pairs`` only the tooth-pair
contact cost.

Prints a human-readable summary and, last, one JSON line with ``us_per_step``, ``realtime_factor``,
``speedup_vs_solve_ivp``, ``peak_mb`` (and further details).
"""
from __future__ import annotations

import dataclasses
import json
import subprocess
import sys
import time

import numpy as np

BACKLASH_M = 5e-6


def config(beta=None, dt=None, warmup=None):
    from gearfaultgen import load_config

    cfg = load_config("paper-4p")
    solver = dataclasses.replace(cfg.solver, **{k: v for k, v in (("beta", beta), ("time_step_s", dt),
                                                                  ("warmup_s", warmup)) if v is not None})
    # ideal gears: the step-convergence check compares trajectories point by point, which the default grade-6
    # errors make meaningless at the preset's light load (the planets lose contact and the response is not smooth;
    # 10 us against 2.5 us then differ by 36 %), and the speed numbers stay comparable with earlier runs
    return cfg.replace(mesh=dataclasses.replace(cfg.mesh, backlash_m=BACKLASH_M, manufacturing_errors=False),
                       bearings=dataclasses.replace(cfg.bearings, planet_bearing_model="needle"), solver=solver)


def band_rms_diff(a, b, fs, low, high):
    from scipy.signal import butter, sosfiltfilt

    sos = butter(4, [low, high], btype="band", fs=fs, output="sos")
    fa, fb = sosfiltfilt(sos, a, axis=-1), sosfiltfilt(sos, b, axis=-1)
    return float(np.sqrt(np.mean((fa - fb) ** 2)) / np.sqrt(np.mean(fb ** 2)))


def peak_memory_mb(duration: float, store_states: bool = True, pipeline: bool = False, stream: bool = False) -> dict:
    """Memory (MB) of a fresh process: a short run first (imports, numba cache load or compile), then the run.

    ``pipeline``: the whole ``gearfaultgen.simulation.simulate`` (dynamics, transfer path and sensor; the
    first run 10 ms, the sensor's band filter needs a few samples) instead of ``simulate_dynamics``.
    ``stream``: ``simulate_dynamics`` streams into a new group of a temporary HDF5 file (removed at the end)
    for both runs, so h5py's import is part of the baseline; ``result`` is then the size of the datasets;
    with ``pipeline``, ``simulate_to_hdf5`` (what ``gearfaultgen simulate --out RUN.h5`` runs) writes
    temporary run files and ``result`` counts the arrays held in memory.

    ``baseline``: peak RSS after the 1 ms run; ``peak``: peak RSS after the ``duration`` run (``VmHWM``: the
    process's own high-water mark; ``ru_maxrss`` is not used where ``/proc`` exists, because Linux carries
    the parent's high-water mark over a vfork + exec, so a child of this large process would report at
    least the parent's peak);
    ``above_baseline``: their difference; ``private`` and ``shared_files``: the anonymous and the
    file-backed (shared library pages, shared between worker processes) parts of the RSS at the end,
    with the result still alive (Linux ``/proc/self/status``; NaN elsewhere).
    """
    code = (
        "import json, resource, sys\n"
        "sys.path.insert(0, 'scripts')\n"
        "def status(key):\n"
        "    try:\n"
        "        for line in open('/proc/self/status'):\n"
        "            if line.startswith(key + ':'):\n"
        "                return int(line.split()[1]) / 1024.0\n"
        "    except OSError:\n"
        "        pass\n"
        "    return float('nan')\n"
        "def peak():\n"
        "    hwm = status('VmHWM')\n"
        "    return hwm if hwm == hwm else resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0\n"
        "from bench_solver import config\n"
        + (("import os, tempfile\n"
            "from gearfaultgen.simulation import simulate_to_hdf5\n"
            "tmp = tempfile.mkdtemp()\n"
            "files = iter(range(100))\n"
            f"run = lambda d: simulate_to_hdf5(config(), os.path.join(tmp, f'run{{next(files)}}.h5'), seed=0, "
            f"duration_s=d, store_states={store_states})\n" if stream else
            "from gearfaultgen.simulation import simulate\n"
            f"run = lambda d: simulate(config(), seed=0, duration_s=d, store_states={store_states})\n")
           + "import numpy as np\n"
           "nbytes = lambda r: (sum(getattr(r.dynamics, k).nbytes for k in r.dynamics._ARRAYS\n"
           "                        if isinstance(getattr(r.dynamics, k), np.ndarray))\n"
           "                    + r.sensor.acceleration.nbytes + r.sensor.clean.nbytes)\n"
           "r = run(0.01)\n" if pipeline else
           "from gearfaultgen.dynamics import simulate_dynamics\n"
           + ("import os, tempfile, h5py\n"
              "tmp = tempfile.mkdtemp()\n"
              "f = h5py.File(os.path.join(tmp, 'run.h5'), 'w')\n"
              "groups = iter(range(100))\n"
              "out = lambda: dict(out=f.create_group(f'dynamics{next(groups)}'))\n" if stream else
              "out = lambda: {}\n")
           + f"run = lambda d: simulate_dynamics(config(), duration_s=d, store_states={store_states}, **out())\n"
           "nbytes = lambda r: sum(getattr(r, k).nbytes for k in r._ARRAYS)\n"
           "r = run(0.001)\n")
        + "base = peak()\n"
        "del r\n"
        f"r = run({duration})\n"
        "print(json.dumps(dict(baseline=base, peak=peak(), above_baseline=peak() - base, private=status('RssAnon'),\n"
        "                      shared_files=status('RssFile'), result=nbytes(r) / 2**20)))\n"
        + (("" if pipeline else "f.close()\n") + "import shutil\nshutil.rmtree(tmp)\n" if stream else "")
    )
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def memory() -> dict:
    """Peak memory of 10 s runs (fresh processes): in memory, store_states=False, streamed, whole pipeline."""
    mem = {"default": peak_memory_mb(10.0), "store_states_false": peak_memory_mb(10.0, store_states=False),
           "streamed": peak_memory_mb(10.0, stream=True)}
    for label, m in mem.items():
        print(f"10 s run, {label}: peak RSS {m['peak']:.0f} MB = {m['baseline']:.0f} MB after imports and the "
              f"numba cache load (a 1 ms run in the same process) + {m['above_baseline']:.0f} MB; result arrays "
              f"{m['result']:.0f} MB{' (in the HDF5 file)' if label == 'streamed' else ''}; at the end "
              f"{m['private']:.0f} MB private + {m['shared_files']:.0f} MB shared library pages")
    pipe = peak_memory_mb(10.0, store_states=False, pipeline=True)
    print(f"10 s whole pipeline simulate(cfg, store_states=False): peak RSS {pipe['peak']:.0f} MB = "
          f"{pipe['baseline']:.0f} MB after imports (SciPy's signal module too) and a 10 ms run + "
          f"{pipe['above_baseline']:.0f} MB; result arrays {pipe['result']:.0f} MB")
    cli_mem = peak_memory_mb(10.0, pipeline=True)
    cli = peak_memory_mb(10.0, pipeline=True, stream=True)
    print(f"10 s simulate(cfg) with default outputs in memory (the CLI before streaming): peak RSS "
          f"{cli_mem['peak']:.0f} MB = {cli_mem['baseline']:.0f} MB + {cli_mem['above_baseline']:.0f} MB")
    print(f"10 s simulate_to_hdf5 (the CLI's `simulate --out RUN.h5`, default outputs, dynamics streamed): peak RSS "
          f"{cli['peak']:.0f} MB = {cli['baseline']:.0f} MB after imports and a 10 ms run + "
          f"{cli['above_baseline']:.0f} MB; arrays in memory {cli['result']:.0f} MB (target: a 10 s simulate under 300 MB: "
          f"{'OK' if cli['peak'] < 300 else 'FAIL'})")
    d, lean, st = mem["default"], mem["store_states_false"], mem["streamed"]
    return dict(peak_mb=round(d["peak"], 1), peak_mb_store_states_false=round(lean["peak"], 1),
                peak_mb_streamed=round(st["peak"], 1), baseline_mb=round(lean["baseline"], 1),
                baseline_mb_streamed=round(st["baseline"], 1),
                above_baseline_mb=round(d["above_baseline"], 1),
                above_baseline_mb_store_states_false=round(lean["above_baseline"], 1),
                above_baseline_mb_streamed=round(st["above_baseline"], 1),
                private_mb=round(d["private"], 1), private_mb_store_states_false=round(lean["private"], 1),
                private_mb_streamed=round(st["private"], 1),
                pipeline_peak_mb=round(pipe["peak"], 1), pipeline_baseline_mb=round(pipe["baseline"], 1),
                pipeline_above_baseline_mb=round(pipe["above_baseline"], 1),
                cli_in_memory_peak_mb=round(cli_mem["peak"], 1), cli_streamed_peak_mb=round(cli["peak"], 1), cli_streamed_baseline_mb=round(cli["baseline"], 1),
                cli_streamed_above_baseline_mb=round(cli["above_baseline"], 1))


def pair_contact_cost(repeats: int = 5, span: float = 0.2) -> dict:
    """Step-loop CPU per step, tooth-pair contact over the lumped mesh (best of ``repeats``, interleaved)."""
    import gearfaultgen.dynamics.simulate as sim
    from gearfaultgen import load_config
    from gearfaultgen.dynamics import simulate_dynamics

    run_kernel = sim.run_kernel
    loop = []

    def timed(*args):
        c = time.process_time()
        out = run_kernel(*args)
        loop.append(time.process_time() - c)
        return out

    cases = {"paper-4p": {}, "paper-4p 1500 N m, 8 um relief": {"operating.load_torque_nm": 1500.0,
                                                               "mesh.tip_relief_um": 8.0}}
    out = {}
    for name, overrides in cases.items():
        best = {}
        for model in ("lumped", "tooth_pairs"):  # compile first
            simulate_dynamics(load_config("paper-4p").with_overrides({**overrides, "mesh.contact_model": model,
                                                                       "solver.warmup_s": 0.0}), duration_s=0.001)
        for _ in range(repeats):
            for model in ("lumped", "tooth_pairs"):
                cfg = load_config("paper-4p").with_overrides({**overrides, "mesh.contact_model": model,
                                                              "solver.warmup_s": 0.0})
                loop.clear()
                sim.run_kernel = timed
                try:
                    simulate_dynamics(cfg, duration_s=span, store_states=False)
                finally:
                    sim.run_kernel = run_kernel
                per_step = sum(loop) / (span / cfg.solver.time_step_s) * 1e6
                best[model] = min(best.get(model, np.inf), per_step)
        out[name] = dict(lumped_us_per_step=round(best["lumped"], 3), tooth_pairs_us_per_step=round(best["tooth_pairs"], 3),
                         ratio=round(best["tooth_pairs"] / best["lumped"], 3))
        print(f"tooth-pair contact, {name}: {best['tooth_pairs']:.2f} us/step against {best['lumped']:.2f} lumped "
              f"({out[name]['ratio']:.2f} x; step loop CPU, best of {repeats})")
    return out


def main() -> None:
    if "--pairs" in sys.argv[1:]:
        cost = pair_contact_cost()
        print(json.dumps(dict(pair_contact=cost, targets=dict(pair_contact_cost_ratio=1.5))))
        return
    if "--memory" in sys.argv[1:]:
        mem = memory()
        print(json.dumps(dict(mem, targets=dict(peak_mb=200, cli_streamed_peak_mb=300))))
        if mem["cli_streamed_peak_mb"] >= 300:
            raise SystemExit("bench_solver: a 10 s `simulate --out` peaked at "
                             f"{mem['cli_streamed_peak_mb']:.0f} MB, target < 300 MB")
        return
    from gearfaultgen.dynamics import simulate_dynamics
    from gearfaultgen.dynamics._setup import prepare
    from gearfaultgen.dynamics.reference import solve_reference
    from gearfaultgen.mesh import build_mesh_stiffness

    base = config()
    st = build_mesh_stiffness(base)
    dt = base.solver.time_step_s
    sens = base.sensor
    low, high = sens.band_low_hz or 10.0, sens.band_high_hz or 0.45 * sens.fs_hz

    # 1) speed at the default step (compile first), for the preset's beta and for Fox-Goodwin
    simulate_dynamics(config(warmup=0.0), stiffness=st, duration_s=0.001)
    span = 0.5
    steps = span / dt
    speed = {}
    import gearfaultgen.dynamics.simulate as sim

    kernel_cpu = []
    run_kernel = sim.run_kernel

    def timed(*args):  # CPU time spent inside the step loop, excluding setup
        c = time.process_time()
        out = run_kernel(*args)
        kernel_cpu.append(time.process_time() - c)
        return out

    for beta in (base.solver.beta, 1.0 / 12.0):
        kernel_cpu.clear()
        sim.run_kernel = timed
        c0, t0 = time.process_time(), time.perf_counter()
        try:
            simulate_dynamics(config(beta=beta, warmup=0.0), stiffness=st, duration_s=span)
        finally:
            sim.run_kernel = run_kernel
        cpu, wall = time.process_time() - c0, time.perf_counter() - t0
        loop = sum(kernel_cpu)
        speed[beta] = (loop / steps * 1e6, span / cpu, wall / steps * 1e6, cpu - loop)
        print(f"step {dt * 1e6:g} us, beta {beta:.4g}: {speed[beta][0]:.2f} us/step CPU in the step loop "
              f"(whole call {cpu / steps * 1e6:.2f} us/step CPU incl. {speed[beta][3]:.2f} s setup, "
              f"{speed[beta][2]:.2f} us/step wall), {speed[beta][1]:.2f} x real time per core, whole call "
              f"({steps:.0f} steps)")
    us_per_step, realtime, _, _ = speed[base.solver.beta]

    # 1b) cost of the anti-aliased recording: whole-call CPU time against plain subsampling (antialias=False,
    # its own default rate), interleaved, best of 9, for both store_states settings
    aa_cost = {}
    for states in (True, False):
        best = {True: np.inf, False: np.inf}
        for _ in range(9):
            for aa in (False, True):
                c0 = time.process_time()
                simulate_dynamics(config(warmup=0.0), stiffness=st, duration_s=0.3, antialias=aa, store_states=states)
                best[aa] = min(best[aa], time.process_time() - c0)
        aa_cost[states] = best[True] / best[False]
        print(f"anti-aliased recording (store_states={states}): whole call {aa_cost[states]:.3f} x the CPU time of "
              "plain subsampling (antialias=False)")

    # 2) convergence of the default step against a quarter step (after a common warm-up)
    conv = {}
    for beta in (base.solver.beta, 1.0 / 12.0):
        runs = [simulate_dynamics(config(beta=beta, dt=h, warmup=0.2), stiffness=st, duration_s=0.1,
                                  record_rate_hz=1.0 / dt / 2) for h in (dt, dt / 4)]
        fs = runs[0].record_rate_hz
        conv[beta] = band_rms_diff(runs[0].mesh_force_n, runs[1].mesh_force_n, fs, low, high)
        print(f"beta = {beta:.4g}: band-passed ({low:g}-{high:g} Hz) mesh-force RMS difference, step vs quarter "
              f"step: {100 * conv[beta]:.2f} %")

    # 3) solve_ivp (RK45, rtol 1e-6) on the same equations, same span, from the same initial state
    ivp_span = 0.004
    cfg0 = config(warmup=0.0)
    prep = prepare(cfg0, stiffness=st)
    t_eval = dt * 2 * np.arange(1, int(round(ivp_span / (2 * dt))) + 1)
    t0 = time.process_time()
    sol = solve_reference(cfg0, prep, ivp_span, t_eval, method="RK45", rtol=1e-6)
    ivp_wall = time.process_time() - t0
    t0 = time.process_time()
    # exact samples at the record instants (no anti-alias filter): solve_ivp is evaluated there
    nm = simulate_dynamics(cfg0, stiffness=st, duration_s=ivp_span, record_rate_hz=1.0 / dt / 2, antialias=False)
    nm_wall = time.process_time() - t0
    fine = simulate_dynamics(config(beta=1.0 / 12.0, dt=dt / 8, warmup=0.0), stiffness=st, duration_s=ivp_span,
                             record_rate_hz=1.0 / dt / 2, antialias=False)
    d = prep.model.mesh_vectors()
    dte_ivp = d @ sol.y[:prep.model.n_dof]
    ac = np.sqrt(np.mean((fine.dte_m - fine.dte_m.mean(axis=1, keepdims=True)) ** 2))
    err_ivp = float(np.sqrt(np.mean((dte_ivp - fine.dte_m) ** 2)) / ac)
    err_nm = float(np.sqrt(np.mean((nm.dte_m - fine.dte_m) ** 2)) / ac)
    # integration cost per simulated second: RK45 (its whole solve_ivp call) over the Newmark step loop
    speedup = (ivp_wall / ivp_span) / (us_per_step * 1e-6 / dt)
    speedup_whole = (ivp_wall / ivp_span) / (1.0 / realtime)
    print(f"solve_ivp RK45 rtol 1e-6: {ivp_wall:.2f} s CPU for {ivp_span * 1e3:g} ms ({sol.nfev} evaluations); "
          f"Newmark the same span {nm_wall:.3f} s (incl. setup); speed-up per simulated second {speedup:.0f}x "
          f"(step loop; {speedup_whole:.0f}x against the whole 0.5 s simulate_dynamics call incl. setup)")
    print(f"DTE error vs a Fox-Goodwin dt/8 reference (relative to the fluctuating DTE): RK45 {100 * err_ivp:.2f} %, "
          f"Newmark default {100 * err_nm:.2f} %")

    # 4) peak memory of a 10 s run in a fresh process (default outputs in memory and streamed to HDF5, and the
    # dataset pipeline's store_states=False)
    mem = memory()
    pairs = pair_contact_cost()
    out = dict(us_per_step=round(us_per_step, 3), realtime_factor=round(realtime, 3),
               pair_contact_cost_ratio=max(v["ratio"] for v in pairs.values()), pair_contact=pairs,
               speedup_vs_solve_ivp=round(speedup, 1), speedup_vs_solve_ivp_whole_call=round(speedup_whole, 1),
               **mem,
               antialias_cost_ratio=round(aa_cost[True], 3), antialias_cost_ratio_store_states_false=round(aa_cost[False], 3),
               step_us=dt * 1e6, beta=base.solver.beta,
               fox_goodwin=dict(us_per_step=round(speed[1.0 / 12.0][0], 3),
                                realtime_factor=round(speed[1.0 / 12.0][1], 3),
                                converged_rms_diff=round(conv[1.0 / 12.0], 5)),
               converged_rms_diff={f"{b:.4g}": round(v, 5) for b, v in conv.items()},
               ivp_dte_error=round(err_ivp, 5), newmark_dte_error=round(err_nm, 5),
               targets=dict(us_per_step=10, realtime_factor=1, speedup_vs_solve_ivp=50, peak_mb=200,
                            cli_streamed_peak_mb=300, converged_rms_diff=0.02, pair_contact_cost_ratio=1.5))
    print(json.dumps(out))


if __name__ == "__main__":
    main()
