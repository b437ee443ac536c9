"""The kernels of the spectrum that Python calls, compiled ahead of time where
valid (:mod:`delaystab.native`), else the numba functions of
:mod:`.polykernels`, :mod:`.deltakernels`, :mod:`.selectkernels` and
:mod:`.hqrkernels`.

``python -m delaystab kernels`` says which form runs; both give bit-identical
results (``tests/unit/native``).
"""

from __future__ import annotations

from pathlib import Path

from ..native.aot import Export, KernelSet

__all__ = [
    "KERNELS",
    "STATUS",
    "band_certificate",
    "counts_right",
    "hessenberg_eigenvalues",
    "merge_top",
    "newton_flat",
    "phase_totals",
    "polish_select",
    "track_sweep",
    "upper_top",
]

_HERE = Path(__file__).parent
_MODULES = ("polykernels", "deltakernels", "selectkernels", "hqrkernels")
_POLY, _DELTA, _SELECT, _HQR = (f"{__package__}.{m}" for m in _MODULES)
_F1, _F2, _C1, _C2, _B1, _I1 = (
    "f8[::1]",
    "f8[:, ::1]",
    "c16[::1]",
    "c16[:, ::1]",
    "b1[::1]",
    "i8[::1]",
)
#: One equation batch of the kernels on Δ: c0, c1, P, D, A, taus.
_EQS = (_F1, _F1, _F2, _F2, _F2, _F1)

#: The spectrum's kernel set.
KERNELS = KernelSet(
    package=__package__,
    extension="_native_spectrum",
    directory=str(_HERE),
    sources=tuple(str(_HERE / f"{m}.py") for m in _MODULES),
    exports=(
        Export(
            "track_sweep",
            _POLY,
            (_F2, "i8", _C2, _B1, "f8", "f8"),
            f"Tuple(({_C2}, {_B1}, i8))",
        ),
        Export("band_certificate", _POLY, (_F2, _C2, _F1), _B1),
        Export("counts_right", _POLY, (_F2, _F1), _I1),
        Export(
            "newton_flat",
            _DELTA,
            (*_EQS, _C1, "f8", "i8", "f8"),
            f"Tuple(({_C1}, {_F1}, {_B1}, i8))",
        ),
        Export(
            "phase_totals",
            _DELTA,
            (*_EQS, "f8", _F1, _I1, "i8"),
            f"Tuple(({_F1}, {_C1}))",
        ),
        Export("upper_top", _SELECT, (_C2, "i8"), _C2),
        Export("merge_top", _SELECT, (_C2, _C1, "i8"), _C2),
        Export(
            "polish_select",
            _SELECT,
            (_C2, *_EQS, "f8", "f8", "i8", "f8"),
            f"Tuple(({_C1}, {_F1}, {_C1}, {_B1}, {_B1}))",
        ),
        Export("hessenberg_eigenvalues", _HQR, (_F2, "f8", _F2), _C2),
    ),
)

_K = KERNELS.load()
#: Which form runs (:class:`~delaystab.native.aot.KernelStatus`).
STATUS = _K.status
track_sweep = _K.track_sweep
band_certificate = _K.band_certificate
counts_right = _K.counts_right
newton_flat = _K.newton_flat
phase_totals = _K.phase_totals
upper_top = _K.upper_top
merge_top = _K.merge_top
polish_select = _K.polish_select
hessenberg_eigenvalues = _K.hessenberg_eigenvalues
