"""The design's kernels that Python calls, compiled ahead of time where valid
(:mod:`delaystab.native`), else the numba functions of :mod:`.kernels`.

``python -m delaystab kernels`` says which form runs; both give bit-identical
results (``tests/unit/native``).
"""

from __future__ import annotations

from pathlib import Path

from ..native.aot import Export, KernelSet

__all__ = [
    "KERNELS",
    "STATUS",
    "active_equations",
    "delta_derivatives",
    "real_pair_trace",
    "solve_active",
]

_HERE = Path(__file__).parent
_KERNELS = f"{__package__}.kernels"
_F1, _C1, _C2, _I1 = "f8[::1]", "c16[::1]", "c16[:, ::1]", "i8[::1]"
#: One equation of the kernels on Δ: c0, c1 (scalars), P, D, A, taus.
_EQ = ("f8", "f8", _F1, _F1, _F1, _F1)

#: The design's kernel set (:func:`.kernels.delta_derivatives` and the others
#: build on :func:`delaystab.spectrum.deltakernels.delta_d`).
KERNELS = KernelSet(
    package=__package__,
    extension="_native_design",
    directory=str(_HERE),
    sources=(
        str(_HERE / "kernels.py"),
        str(_HERE.parent / "spectrum" / "deltakernels.py"),
    ),
    exports=(
        Export(
            "real_pair_trace",
            _KERNELS,
            (*_EQ, "f8", _F1, "f8", "i8"),
            f"Tuple((i8, {_F1}, {_F1}, {_F1}))",
        ),
        Export("delta_derivatives", _KERNELS, (*_EQ, _C1, "i8"), _C2),
        Export(
            "active_equations",
            _KERNELS,
            (*_EQ, "f8", "f8", "f8", "f8", _F1, "i8", _I1),
            _F1,
        ),
        Export(
            "solve_active",
            _KERNELS,
            (*_EQ, "f8", "f8", "f8", "f8", "f8", _F1, "f8", "i8", "i8", _I1, _I1, "i8"),
            f"Tuple(({_F1}, f8))",
        ),
    ),
)

_K = KERNELS.load()
#: Which form runs (:class:`~delaystab.native.aot.KernelStatus`).
STATUS = _K.status
real_pair_trace = _K.real_pair_trace
delta_derivatives = _K.delta_derivatives
active_equations = _K.active_equations
solve_active = _K.solve_active
