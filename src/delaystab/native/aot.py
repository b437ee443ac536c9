r"""Ahead-of-time compiled kernel sets: the numba kernels as extension modules.

A :class:`KernelSet` names the numba functions of a package that Python code calls
(the *exports*, each with one numba signature), the source files they are
compiled from, and the extension module that holds their compiled form.
:meth:`KernelSet.build` compiles every export with ``numba.pycc`` for the CPU of
this machine into ``<package>/<extension>.<abi>.so`` and writes beside it a small
JSON record: a SHA-256 fingerprint of the sources and signatures, the CPU flags it
was built for and the numpy major version. :meth:`KernelSet.load` imports the
extension where that record matches (neither numba nor llvmlite is imported) and
the numba kernels otherwise, so a stale or foreign build is never run.

The compiled functions do not check their arguments (a wrong dtype or layout is
read as raw memory), so each one is wrapped: arrays are made C-contiguous with
the declared dtype (a cast that is not ``same_kind``, complex to real say, is a
``TypeError``), the number of dimensions is checked, scalars are converted with
``float``, ``complex``, ``bool`` or ``operator.index``. Each export is compiled
through a one-line entry that calls the numba function, so the function itself
is compiled with its own options (``error_model`` and the rest) exactly as the
JIT compiles it; the tests require bit-identical results of both forms.

The environment variable :data:`ENV` chooses: ``auto`` (default: compiled where
valid), ``jit`` (always numba), ``aot`` (compiled or an error that says why).
"""

from __future__ import annotations

import hashlib
import importlib
import json
import operator
import os
import sys
import sysconfig
import tempfile
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np

__all__ = ["ENV", "MODES", "Export", "KernelSet", "KernelStatus", "kernel_mode"]

#: The environment variable that chooses between compiled and numba kernels.
ENV = "DELAYSTAB_KERNELS"

#: Its values: compiled where valid, always numba, compiled or an error.
MODES = ("auto", "jit", "aot")

#: Bumped when the record or the wrapping changes (invalidates every build).
_FORMAT = 1

_DTYPES = {"f8": np.float64, "c16": np.complex128, "b1": np.bool_, "i8": np.int64}
_SCALARS: dict[str, Callable] = {
    "f8": float,
    "c16": complex,
    "b1": bool,
    "i8": operator.index,
}


def kernel_mode() -> str:
    """The value of :data:`ENV` (``auto`` if unset); a ``ValueError`` naming the
    variable and its allowed values otherwise."""
    mode = os.environ.get(ENV, "auto").strip().lower() or "auto"
    if mode not in MODES:
        raise ValueError(
            f"{ENV}={os.environ[ENV]!r} is not one of {', '.join(MODES)} "
            "(auto: compiled kernels where built and valid, jit: numba, aot: "
            "compiled or an error)"
        )
    return mode


@dataclass(frozen=True)
class Export:
    """One kernel that Python calls: its numba module, argument and result types.

    Types are numba's signature strings: ``f8``, ``i8``, ``b1``, ``c16`` for
    scalars, ``f8[:, ::1]`` and the like for C-contiguous arrays.
    """

    name: str
    module: str
    args: tuple[str, ...]
    result: str

    @property
    def signature(self) -> str:
        """The numba signature, ``result(arg, ...)``."""
        return f"{self.result}({', '.join(self.args)})"


@dataclass(frozen=True)
class KernelStatus:
    """Which form of a kernel set runs, and why."""

    extension: str
    path: str
    compiled: bool
    reason: str


@lru_cache(maxsize=1)
def _cpu_key() -> str:
    """The CPU's instruction-set flags (what a build for this CPU may use); read
    once per process."""
    try:
        with open("/proc/cpuinfo", encoding="ascii", errors="replace") as fh:
            for line in fh:
                if line.startswith(("flags", "Features")):
                    flags = sorted(set(line.split(":", 1)[1].split()))
                    return "cpuinfo:" + " ".join(flags)
    except OSError:
        pass
    import llvmlite.binding as llvm  # elsewhere: llvm's view of the host

    return f"llvm:{llvm.get_host_cpu_name()}:{llvm.get_host_cpu_features().flatten()}"


def _as_array(x, dtype, ndim: int, where: str) -> np.ndarray:
    a = np.asarray(x)
    if not np.can_cast(a.dtype, dtype, "same_kind"):
        raise TypeError(f"{where}: cannot take a {a.dtype} array as {np.dtype(dtype)}")
    if a.ndim != ndim:
        raise TypeError(f"{where}: needs a {ndim}-D array, got {a.ndim}-D")
    return np.ascontiguousarray(a, dtype=dtype)


def _converter(token: str, where: str) -> Callable:
    base, bracket, dims = token.replace(" ", "").partition("[")
    if not bracket:
        return _SCALARS[base]
    dtype, ndim = np.dtype(_DTYPES[base]), dims.count(",") + 1

    def convert(x):
        # the common case first: already what the compiled code reads
        if (
            type(x) is np.ndarray
            and (x.dtype is dtype or x.dtype == dtype)
            and x.ndim == ndim
            and x.flags.c_contiguous
        ):
            return x
        return _as_array(x, dtype, ndim, where)

    return convert


def _forwarder(name: str, fn: Callable, convs: tuple[Callable | None, ...]):
    """A generated ``def name(a0, ..., an)`` that returns ``fn(c0(a0), ...)``,
    with ``ai`` itself where ``ci`` is None: exactly the arguments, so that a
    call costs nothing beyond the conversions."""
    space: dict[str, Any] = {"fn": fn}
    args = []
    for i, c in enumerate(convs):
        space[f"c{i}"] = c
        args.append(f"a{i}" if c is None else f"c{i}(a{i})")
    names = ", ".join(f"a{i}" for i in range(len(convs)))
    exec(f"def {name}({names}):\n    return fn({', '.join(args)})\n", space)
    return space[name]


def _checked(fn: Callable, export: Export) -> Callable:
    """``fn`` behind argument conversion and checks (see module docstring)."""
    convs = tuple(
        _converter(t, f"{export.name}() argument {i}")
        for i, t in enumerate(export.args)
    )
    call = _forwarder(export.name, fn, convs)
    call.__doc__ = f"Compiled form of {export.module}.{export.name}."
    return call


def _entry(kernel, nargs: int):
    """A Python function of ``nargs`` arguments that returns ``kernel(...)``: the
    exported symbol, so that ``kernel`` keeps its own compile options."""
    return _forwarder("entry", kernel, (None,) * nargs)


@dataclass(frozen=True)
class KernelSet:
    """The exports of a package's numba kernels and their compiled extension.

    Parameters
    ----------
    package : str
        Dotted name of the package that holds the extension.
    extension : str
        Module name of the extension (``_native_...``).
    directory : str
        The package's directory (where the extension is written).
    sources : tuple of str
        The source files of the kernels (their bytes enter the fingerprint).
    exports : tuple of Export
    """

    package: str
    extension: str
    directory: str
    sources: tuple[str, ...]
    exports: tuple[Export, ...]

    @property
    def record_path(self) -> Path:
        """The JSON record beside the extension."""
        return Path(self.directory) / f"{self.extension}.json"

    def extension_path(self) -> Path:
        """The extension file for this Python (``<name><EXT_SUFFIX>``)."""
        return Path(self.directory) / (
            self.extension + sysconfig.get_config_var("EXT_SUFFIX")
        )

    def fingerprint(self) -> str:
        """SHA-256 of the record format, the signatures and the source files."""
        h = hashlib.sha256(f"{_FORMAT}\n".encode())
        for e in self.exports:
            h.update(f"{e.module}.{e.name}: {e.signature}\n".encode())
        for src in self.sources:
            h.update(Path(src).read_bytes())
        return h.hexdigest()

    def _record(self) -> dict:
        return {
            "format": _FORMAT,
            "fingerprint": self.fingerprint(),
            "cpu": _cpu_key(),
            "numpy": np.__version__.split(".")[0],
            "python": sys.implementation.cache_tag,
        }

    def status(self, mode: str | None = None) -> KernelStatus:
        """Whether the compiled form is valid here and ``mode`` (default: ``ENV``)
        allows it."""
        path = self.extension_path()

        def result(ok: bool, reason: str) -> KernelStatus:
            return KernelStatus(self.extension, str(path), ok, reason)

        if (mode or kernel_mode()) == "jit":
            return result(False, f"{ENV}=jit")
        if not path.is_file() or not self.record_path.is_file():
            return result(False, "not built (python -m delaystab kernels --build)")
        try:
            built = json.loads(self.record_path.read_text())
        except (OSError, ValueError) as exc:
            return result(False, f"unreadable record {self.record_path.name}: {exc}")
        now = self._record()
        for key, what in (
            ("format", "record format"),
            ("fingerprint", "kernel sources"),
            ("python", "Python version"),
            ("numpy", "numpy major version"),
            ("cpu", "CPU instruction set"),
        ):
            if built.get(key) != now[key]:
                return result(False, f"stale: built for other {what}; rebuild")
        return result(True, "compiled for this machine")

    def load(self) -> SimpleNamespace:
        """Every export by name, compiled where :meth:`status` allows, else numba;
        ``.status`` says which. ``ENV=aot`` and no valid build: a RuntimeError."""
        mode = kernel_mode()
        st = self.status(mode)
        if not st.compiled and mode == "aot":
            raise RuntimeError(
                f"{ENV}=aot but {self.extension}: {st.reason} (build with "
                f"{ENV}=jit python -m delaystab kernels --build)"
            )
        funcs = {}
        if st.compiled:
            try:
                ext = importlib.import_module(f"{self.package}.{self.extension}")
                funcs = {
                    e.name: _checked(getattr(ext, e.name), e) for e in self.exports
                }
            except (ImportError, AttributeError) as exc:
                st = KernelStatus(st.extension, st.path, False, f"import failed: {exc}")
                if mode == "aot":
                    raise RuntimeError(f"{ENV}=aot but {st.reason}") from exc
        if not st.compiled:
            funcs = {
                e.name: getattr(importlib.import_module(e.module), e.name)
                for e in self.exports
            }
        return SimpleNamespace(status=st, **funcs)

    def build(self, *, log: Callable[[str], None] | None = None) -> Path:
        """Compile every export for this CPU (numba.pycc); write the extension,
        then its record (each by an atomic rename). Returns the extension path."""
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # pycc: pending deprecation
            from numba.pycc import CC
        target = self.extension_path()
        record = self._record()  # the sources as they are compiled
        with tempfile.TemporaryDirectory(dir=self.directory) as tmp:
            cc = CC(self.extension)
            cc.output_dir = tmp
            cc.target_cpu = "host"
            cc.verbose = False
            for e in self.exports:
                kernel = getattr(importlib.import_module(e.module), e.name)
                cc.export(e.name, e.signature)(_entry(kernel, len(e.args)))
            if log:
                log(f"compiling {len(self.exports)} kernels into {target.name}")
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                cc.compile()
            built = Path(tmp) / target.name
            os.replace(built, target)
            rec = Path(tmp) / self.record_path.name
            rec.write_text(json.dumps(record, indent=1) + "\n")
            os.replace(rec, self.record_path)
        return target
