"""The installed package's version (``0+unknown`` in a bare checkout)."""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("delaystab")
except PackageNotFoundError:  # pragma: no cover - running from a bare checkout
    __version__ = "0+unknown"

__all__ = ["__version__"]
