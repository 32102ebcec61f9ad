"""`gearfaultgen numerics [--export] [--json]`: what numerics this process runs, and how to get portable ones.

Without options: this process's mode (portable or native, and why), the CPU, the kernel of every loaded
OpenBLAS and the library versions (:mod:`gearfaultgen.numerics`). ``--export`` prints the portable variables
as shell ``export`` lines, for ``eval "$(gearfaultgen numerics --export)"`` before starting Python or a remote
Dask worker (``dask worker tcp://...``) whose shards must match everyone's.
"""
from __future__ import annotations

__all__ = ["add_arguments", "run"]


def add_arguments(parser) -> None:
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--export", action="store_true", help="print the portable variables as shell export lines")
    group.add_argument("--json", action="store_true", help="the state as JSON")


def run(args) -> int:
    import json
    import shlex

    from ..numerics import current_state, host_cpu, portable_variables

    if args.export:
        for key, value in portable_variables().items():
            print(f"export {key}={shlex.quote(value)}")
        return 0
    state, cpu = current_state(), host_cpu()
    if args.json:
        print(json.dumps({"mode": state.mode, "level": state.level, "problems": list(state.problems),
                          "openblas": state.openblas, "libraries": state.libraries, "cpu": cpu}, indent=1))
        return 0
    print(f"numerics: {state.mode} ({state.level})")
    for p in state.problems:
        print(f"  not pinned: {p}")
    print(f"cpu: {cpu['model']}, {cpu['level']}, {cpu['cores']} cores; NumPy SIMD in use: {cpu['numpy_simd']}")
    print(f"openblas: {', '.join(f'{k}: {v}' for k, v in state.openblas.items()) or 'not loaded'}")
    print(f"libraries: {', '.join(f'{k} {v}' for k, v in sorted(state.libraries.items()))}")
    if state.mode != "portable":
        print("datasets are built portable anyway (generate --numerics portable, the default); for this shell: "
              'eval "$(gearfaultgen numerics --export)"')
    return 0
