"""The numba kernels' one setting: the ``DELAYSTAB_KERNELS`` environment variable.

Every kernel of the package is a numba function compiled on first use with
``cache=True`` (machine code stored beside its source, or under
``NUMBA_CACHE_DIR``; later processes load it) and ``nogil=True``; there is no
other form. ``auto`` (the default) and ``jit`` run them; ``aot`` is deprecated
and runs them too, after one notice on stderr; any other value is an error
naming the variable and its values. The kernel modules call :func:`check` when
they are imported.
"""

from __future__ import annotations

import os
import sys
from functools import lru_cache

__all__ = ["ENV", "MODES", "check", "kernel_mode"]

#: The environment variable.
ENV = "DELAYSTAB_KERNELS"

#: Its accepted values (all run the numba kernels; ``aot`` is deprecated).
MODES = ("auto", "jit", "aot")


def kernel_mode() -> str:
    """The value of :data:`ENV` (``auto`` if unset or empty), lower case.

    Raises
    ------
    ValueError
        If it is not one of :data:`MODES`.
    """
    raw = os.environ.get(ENV, "")
    mode = raw.strip().lower() or "auto"
    if mode not in MODES:
        raise ValueError(
            f"{ENV}={raw!r} is not one of {', '.join(MODES)} (all run the numba "
            "kernels; aot is deprecated)"
        )
    return mode


@lru_cache(maxsize=1)
def check() -> str:
    """:func:`kernel_mode`, and for ``aot`` one notice on stderr per process."""
    mode = kernel_mode()
    if mode == "aot":
        print(
            f"DeprecationWarning: {ENV}=aot is deprecated and ignored: the "
            "ahead-of-time kernels were removed; the numba kernels run (compiled "
            "on first use, cached on disk). Unset it or use jit.",
            file=sys.stderr,
        )
    return mode
