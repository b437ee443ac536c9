"""The ``kernels`` command: which form of the compiled kernels runs; build them."""

from __future__ import annotations

import argparse
import sys

from .args import add_json, emit

__all__ = ["register"]


def _sets():
    from ..design.native import KERNELS as DESIGN
    from ..spectrum.native import KERNELS as SPECTRUM

    return SPECTRUM, DESIGN


def _kernels(args: argparse.Namespace) -> int:
    sets = _sets()
    if args.build:
        for s in sets:
            s.build(log=lambda msg: print(msg, file=sys.stderr))
    # after a build: whether the build is valid, whatever DELAYSTAB_KERNELS says
    rows = [s.status("auto" if args.build else None) for s in sets]
    payload = {
        "kernel_sets": [
            {
                "extension": r.extension,
                "path": r.path,
                "compiled": r.compiled,
                "reason": r.reason,
            }
            for r in rows
        ]
    }
    text = "\n".join(
        f"{r.extension}: {'compiled' if r.compiled else 'numba JIT'} ({r.reason})"
        for r in rows
    )
    emit(args, payload, text)
    return 0


def register(sub) -> None:
    """Add the commands of this module to the subparsers ``sub``."""
    p = sub.add_parser(
        "kernels",
        help="compiled kernels: which form runs; --build compiles them",
        description="Reports, per kernel set, whether the ahead-of-time compiled "
        "extension is used (it must match the kernel sources, Python, numpy and "
        "this CPU) or the numba kernels are (compiled on first use and cached). "
        "--build compiles the extensions for this machine (numba.pycc and a C "
        "compiler; about 20 s). The environment variable DELAYSTAB_KERNELS "
        "chooses: auto (default), jit, aot.",
    )
    p.add_argument(
        "--build",
        action="store_true",
        help="compile the extensions for this machine first",
    )
    add_json(p)
    p.set_defaults(func=_kernels)
