"""Command-line interface: ``python -m delaystab COMMAND ...``.

Every command has ``--help``; ``--json`` prints machine-readable output; bad
arguments exit with status 2 and a one-line message that names the option.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence

from .._version import __version__
from ..store.atomic import exit_on_sigterm
from . import benchmarks, design, native, regions, roots, sway, timedomain
from .args import Parser, UsageError

__all__ = ["build_parser", "main"]

#: The modules that add commands, in the order of ``--help``.
COMMANDS = (roots, regions, design, timedomain, sway, benchmarks, native)


def build_parser() -> argparse.ArgumentParser:
    """The parser of every command."""
    parser = Parser(prog="delaystab", description=__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=__version__)
    sub = parser.add_subparsers(dest="command", required=True, parser_class=Parser)
    for module in COMMANDS:
        module.register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run one command; 0 on success, 2 on bad input (one line on stderr)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    func: Callable[[argparse.Namespace], int] = args.func
    try:
        with exit_on_sigterm():
            return func(args)
    except (UsageError, ValueError, TypeError, OSError) as exc:
        print(f"delaystab {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
