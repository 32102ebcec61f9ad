"""The whole run: dynamics, then transfer path and sensor, as one results object.

``simulate(config)`` is the thin driver the CLI and the dataset runner call: it validates, runs the
dynamic model (:mod:`gearfaultgen.dynamics`) at a record rate suited to the sensor, synthesises the
housing accelerometer signal (:mod:`gearfaultgen.transmission`) and returns a
:class:`SimulationResult` that writes itself to HDF5 (layout in ``docs/architecture.md``).
"""
from __future__ import annotations

import dataclasses
import json
import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ._validation import ConfigError
from .config import GearboxConfig
from .io.atomic import atomic_hdf5

__all__ = ["SimulationResult", "simulate", "simulate_to_hdf5", "with_crack_depth", "flatten_config"]


@dataclass(eq=False)
class SimulationResult:
    """One simulated run: the config it came from, the dynamics and the sensor signals."""

    config: GearboxConfig
    dynamics: Any
    sensor: Any
    seed: int | None = None

    def to_hdf5(self, path: str | os.PathLike) -> Path:
        """Write RUN.h5 atomically (a temporary name, renamed when complete)."""

        path = _output_path(path)
        with atomic_hdf5(path) as f:
            _write_root_attrs(f, self.config, self.seed)
            self.dynamics.to_hdf5(f.create_group("dynamics"))
            self.sensor.to_hdf5(f.create_group("sensor"))
        return path


def _output_path(path) -> Path:
    """``path`` as a Path, refused if it is a folder; its parent folder is created."""
    path = Path(path)
    if path.is_dir():
        raise IsADirectoryError(f"`--out` {str(path)!r} is a directory; give a file name like run.h5")
    for parent in reversed(path.parents):
        if parent.exists() and not parent.is_dir():
            raise NotADirectoryError(f"`--out` {str(path)!r}: {str(parent)!r} is a file, not a folder")
    path.parent.mkdir(parents=True, exist_ok=True)
    return path


def _write_root_attrs(f, config: GearboxConfig, seed: int | None) -> None:
    from . import __version__
    from .numerics import current_state

    f.attrs["package_version"] = __version__
    f.attrs["numerics"] = current_state().record()  # mode, x86-64 level, library versions (gearfaultgen.numerics)
    f.attrs["config_toml"] = config.to_toml()
    if seed is not None:
        f.attrs["seed"] = int(seed)
    for key, value in flatten_config(config).items():
        f.attrs[key] = value


def flatten_config(config: GearboxConfig) -> dict[str, Any]:
    """Every scenario parameter as ``section.key`` -> scalar or 1-D list (TOML units), for HDF5 attributes."""
    out: dict[str, Any] = {}

    def walk(prefix: str, value: Any) -> None:
        if isinstance(value, dict):
            for k, v in value.items():
                walk(f"{prefix}.{k}" if prefix else k, v)
        elif isinstance(value, list):
            out[prefix] = np.asarray(value, dtype=float) if value else np.zeros(0)
        else:
            out[prefix] = value

    walk("", config.to_dict())
    return out


def with_crack_depth(config: GearboxConfig, depth_mm: float) -> GearboxConfig:
    """The config with a crack of ``depth_mm`` at the config's fault location (0 = healthy)."""
    if not math.isfinite(depth_mm) or depth_mm < 0:
        raise ConfigError(f"`--crack-depth-mm` must be >= 0, got {depth_mm!r}")
    if depth_mm == 0:
        return config.replace(fault=dataclasses.replace(config.fault, type="none", depth_m=0.0))
    return config.replace(fault=dataclasses.replace(config.fault, type="crack", depth_m=depth_mm * 1e-3))


def simulate(config: GearboxConfig, *, rng: np.random.Generator | None = None, seed: int | None = None,
             duration_s: float | None = None, progress: bool = False,
             store_states: bool = True) -> SimulationResult:
    """Simulate one run of ``config``: dynamics, transfer path and the housing sensor signals.

    Parameters
    ----------
    config : GearboxConfig
        The scenario.
    rng : numpy.random.Generator, optional
        Source of the randomness of the run: a child (:func:`excitation_generator`, derived before the noise is
        drawn) draws the manufacturing transmission-error phases, then ``rng`` itself the measurement noise.
        Default: ``numpy.random.default_rng(seed)``.
    seed : int, optional
        Seed for the default generator (ignored when ``rng`` is given).
    duration_s : float, optional
        Recorded duration (after the warm-up); default ``config.solver.duration_s``.
    progress : bool
        Show a progress bar.
    store_states : bool
        Keep displacements, velocities and accelerations of every DOF in ``result.dynamics`` (the
        sensor needs only mesh forces and angles; ``False`` saves memory in dataset runs).

    The dynamics record at their own default rate (at least the sensor rate and the sensor band's top
    over 0.4; without a band the top is 0.45 of the sensor rate) through an 80 dB anti-alias decimation filter,
    with the warm-up the transfer path needs before time 0 (``preroll_s``); the sensor resamples from there.
    """
    rng = _check_inputs(config, rng, seed)
    from .dynamics import simulate_dynamics
    from .transmission import synthesize_sensor
    from .transmission.modal import required_preroll_s

    dynamics = simulate_dynamics(config, duration_s=duration_s, progress=progress, store_states=store_states,
                                 preroll_s=required_preroll_s(config.sensor), rng=excitation_generator(rng))
    sensor = synthesize_sensor(dynamics, config.sensor, rng)
    return SimulationResult(config=config, dynamics=dynamics, sensor=sensor, seed=seed)


def excitation_generator(rng: np.random.Generator) -> np.random.Generator:
    """The generator of the run's manufacturing transmission-error phases: a child of the run's generator.

    ``rng.spawn(1)[0]`` (an independent stream from the generator's SeedSequence) leaves ``rng``'s own stream
    untouched, so the sensor noise drawn from ``rng`` afterwards is what it was before this child existed
    (same seed -> same data, and the same noise as earlier versions). A generator without a SeedSequence
    (built from a bare bit-generator state) gives instead a child seeded by one draw from ``rng``.
    """
    try:
        return rng.spawn(1)[0]
    except (TypeError, ValueError, AttributeError):
        return np.random.default_rng(int(rng.integers(0, 2 ** 63 - 1)))


def _check_inputs(config, rng, seed) -> np.random.Generator:
    if not isinstance(config, GearboxConfig):
        raise TypeError(f"`config` must be a GearboxConfig, got {type(config).__name__}")
    from .transmission.modal import check_sensor_spec

    check_sensor_spec(config.sensor)  # a sensor off the housing fails before the dynamics run
    if rng is not None and not isinstance(rng, np.random.Generator):
        raise TypeError(f"`rng` must be a numpy.random.Generator, got {type(rng).__name__}")
    return np.random.default_rng(seed) if rng is None else rng


#: What the sensor step reads from the dynamics (read back into memory when the dynamics are streamed).
_SENSOR_INPUTS = ("time_s", "mesh_force_n", "mesh_cycles", "sun_angle_rad", "carrier_angle_rad", "support_force_n")


def simulate_to_hdf5(config: GearboxConfig, path: str | os.PathLike, *, rng: np.random.Generator | None = None,
                     seed: int | None = None, duration_s: float | None = None, progress: bool = False,
                     store_states: bool = True) -> SimulationResult:
    """:func:`simulate` and write RUN.h5, with the dynamics streamed into ``/dynamics`` as they are computed.

    The same file as ``simulate(...).to_hdf5(path)`` (same layout and values; the ``/dynamics`` datasets
    are chunked), written atomically (a temporary name, renamed when complete), but the per-DOF states
    never sit in memory: a 10 s ``paper-4p`` run stays near the interpreter's baseline (see
    ``scripts/bench_solver.py``). The sensor step reads back only its inputs (mesh forces, time, angles).

    Returns the result; its ``dynamics`` holds those inputs in memory, the other recorded arrays are the
    datasets of the now closed file (read ``/dynamics`` of ``path`` with ``DynamicsResult.from_hdf5``).
    """

    rng = _check_inputs(config, rng, seed)
    from .dynamics import simulate_dynamics
    from .transmission import synthesize_sensor
    from .transmission.modal import required_preroll_s

    path = _output_path(path)
    with atomic_hdf5(path) as f:
        _write_root_attrs(f, config, seed)
        dynamics = simulate_dynamics(config, duration_s=duration_s, progress=progress, store_states=store_states,
                                     out=f.create_group("dynamics"), preroll_s=required_preroll_s(config.sensor),
                                     rng=excitation_generator(rng))
        dynamics = dynamics.load(_SENSOR_INPUTS)
        sensor = synthesize_sensor(dynamics, config.sensor, rng)
        sensor.to_hdf5(f.create_group("sensor"))
    return SimulationResult(config=config, dynamics=dynamics, sensor=sensor, seed=seed)


def _json_default(x: Any) -> Any:  # pragma: no cover - helper for debugging dumps
    return x.tolist() if hasattr(x, "tolist") else str(x)


def describe(result: SimulationResult) -> str:
    """A one-line summary for the CLI."""
    s = result.sensor
    return json.dumps({"n_sensors": int(s.acceleration.shape[0]), "n_samples": int(s.acceleration.shape[1]),
                       "fs_hz": float(s.fs_hz), "warmup_s": float(getattr(result.dynamics, "warmup_s", 0.0)),
                       "rms_m_s2": [float(v) for v in np.sqrt(np.mean(s.acceleration ** 2, axis=1))],
                       **(result.dynamics.contact_summary() if hasattr(result.dynamics, "contact_summary") else {})},
                      default=_json_default)
