"""The ``kernels`` command: where the numba kernels are cached; ``--build`` warms it.

Every kernel is a numba function with ``cache=True``: compiled on its first call
in a process that finds no cached machine code for it, then loaded from numba's
on-disk cache (beside the kernel's source, or under ``NUMBA_CACHE_DIR``).
``kernels --build`` calls every kernel once (a few small charts, root counts, a
design and its margins) so that later processes, the pipeline's jobs among them,
only load them.
"""

from __future__ import annotations

import argparse
import importlib
import sys
import time
from pathlib import Path
from types import ModuleType

import numpy as np

from ..workflow.schema import default
from .args import add_json, emit

__all__ = ["KERNEL_MODULES", "register"]

#: The modules that hold the numba kernels, by kernel set.
KERNEL_MODULES = {
    "spectrum": (
        "delaystab.spectrum.polykernels",
        "delaystab.spectrum.deltakernels",
        "delaystab.spectrum.selectkernels",
        "delaystab.spectrum.hqrkernels",
    ),
    "design": ("delaystab.design.kernels",),
}


def _dispatchers(module: ModuleType) -> list:
    """The numba functions defined in ``module`` (not the ones it imports)."""
    from numba.core.registry import CPUDispatcher

    found = {
        id(obj): obj
        for obj in vars(module).values()
        if isinstance(obj, CPUDispatcher) and obj.py_func.__module__ == module.__name__
    }
    return list(found.values())


def _cache_path(dispatcher) -> str:
    return str(getattr(dispatcher._cache, "_cache_path", "") or "")


def _cached(dispatcher) -> bool:
    """Whether numba's cache holds machine code of ``dispatcher``."""
    index = getattr(getattr(dispatcher._cache, "_cache_file", None), "_index_path", "")
    return bool(index) and Path(index).is_file()


def _status() -> list[dict]:
    rows = []
    for name, modules in KERNEL_MODULES.items():
        funcs = [d for m in modules for d in _dispatchers(importlib.import_module(m))]
        paths = sorted({p for p in map(_cache_path, funcs) if p})
        where = ", ".join(paths) or "nowhere (numba found no writable cache)"
        rows.append(
            {
                "extension": name,
                "path": paths[0] if len(paths) == 1 else ", ".join(paths),
                "compiled": False,
                "reason": f"numba JIT, cached in {where}",
                "modules": list(modules),
                "kernels": len(funcs),
                "cached": sum(map(_cached, funcs)),
            }
        )
    return rows


def _warm() -> None:
    """Call every kernel once with the argument types the package uses."""
    from ..design.kernels import real_pair_trace
    from ..design.margins import margins
    from ..design.optimum import optimal_gains
    from ..design.structure import exo_plane
    from ..model.models import assisted_model
    from ..spectrum.rightmost import rightmost
    from ..spectrum.rootcount import count_roots_right_of

    modes = default("galerkin.modes")
    P, D = np.meshgrid(np.linspace(0, 1500, 24), np.linspace(0, 300, 20), indexing="ij")
    for kpb, kdb in ((2.13, 0.69), (1.8, 1.0)):
        dde = assisted_model(kpb, kdb, 0.2, P, D, 0.1)
        for method in ("fast", "reduced"):
            rightmost(dde, modes, method=method)
        count_roots_right_of(dde, -0.5)
    plane = exo_plane(1.8, 1.0, 0.2, 0.1)
    real_pair_trace(*plane.rest_arrays, plane.tau, np.linspace(-0.5, -1.4, 10), 8.0, 30)
    design = {k: default(f"design.{k}") for k in ("grid", "rounds", "starts")}
    optimal_gains(1.8, 1.0, 0.2, 0.1, modes=modes, **design)
    margins(
        2.13,
        0.69,
        0.2,
        0.05,
        500.0,
        300.0,
        tau_max=default("design.tau_max"),
        gain_max=default("design.gain_max"),
    )


def _kernels(args: argparse.Namespace) -> int:
    if args.build:
        t0 = time.perf_counter()
        _warm()
        print(
            f"kernels compiled into numba's cache in {time.perf_counter() - t0:.1f} s",
            file=sys.stderr,
        )
    rows = _status()
    payload = {"form": "numba JIT", "kernel_sets": rows}
    text = "\n".join(
        f"{r['extension']}: {r['reason']} ({r['cached']} of {r['kernels']} kernels "
        "in the cache)"
        for r in rows
    )
    emit(args, payload, text)
    return 0


def register(sub) -> None:
    """Add the commands of this module to the subparsers ``sub``."""
    p = sub.add_parser(
        "kernels",
        help="numba kernels: where they are cached; --build warms the cache",
        description="Reports, per kernel set, numba's cache directory and how many "
        "of its kernels have machine code there (numba compiles a kernel on its "
        "first call in a process that finds none, then every process loads it). "
        "--build calls every kernel once first (about 20 s), so that later "
        "processes only load them. DELAYSTAB_KERNELS=jit or auto (the default) "
        "changes nothing; aot is deprecated (a notice, then the same kernels).",
    )
    p.add_argument(
        "--build",
        action="store_true",
        help="compile every kernel into numba's on-disk cache first",
    )
    add_json(p)
    p.set_defaults(func=_kernels)
