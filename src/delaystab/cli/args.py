"""Argument types and option groups shared by the commands.

Every type raises :class:`argparse.ArgumentTypeError` with a message that says what
is allowed, so a bad value ends the run with one line naming the option and exit
status 2.
"""

from __future__ import annotations

import argparse
import json
import math

import numpy as np

from ..geometry.regions import WINDOWS
from ..spectrum.rightmost import METHODS
from ..workflow.schema import default

__all__ = [
    "MAX_MODES",
    "Parser",
    "UsageError",
    "add_json",
    "add_method",
    "add_modes",
    "add_reflex",
    "add_window",
    "emit",
    "finite",
    "integer",
    "linspace",
    "nonnegative",
    "positive",
    "positive_in",
]

#: Largest Galerkin order accepted (the config's ``galerkin.modes`` maximum).
MAX_MODES = 64


class Parser(argparse.ArgumentParser):
    """ArgumentParser whose errors are one line on stderr and exit status 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {message}\n")


class UsageError(Exception):
    """A combination of options that cannot be used together."""


def finite(text: str) -> float:
    """A finite number."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    return value


def positive(text: str) -> float:
    """A finite number > 0 (delays in s)."""
    value = finite(text)
    if value <= 0:
        raise argparse.ArgumentTypeError(f"must be > 0 s, got {text!r}")
    return value


def positive_in(unit: str):
    """An argument type: a finite number > 0 in ``unit`` (for the message)."""

    def parse(text: str) -> float:
        value = finite(text)
        if value <= 0:
            raise argparse.ArgumentTypeError(f"must be > 0 {unit}, got {text!r}")
        return value

    parse.__name__ = f"positive_{unit}"
    return parse


def nonnegative(text: str) -> float:
    """A finite number >= 0 (delays in s)."""
    value = finite(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0 s, got {text!r}")
    return value


def fraction(text: str) -> float:
    """A number in (0, 1)."""
    value = finite(text)
    if not 0 < value < 1:
        raise argparse.ArgumentTypeError(f"must be in (0, 1), got {text!r}")
    return value


def integer(lo: int, hi: int | None = None):
    """An argument type: an integer in ``lo..hi`` (no upper bound without ``hi``)."""
    allowed = f"an integer in {lo}..{hi}" if hi is not None else f"an integer >= {lo}"

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"expected {allowed}, got {text!r}"
            ) from None
        if value < lo or (hi is not None and value > hi):
            raise argparse.ArgumentTypeError(f"must be {allowed}, got {text!r}")
        return value

    parse.__name__ = f"integer_{lo}_{hi}"
    return parse


def grids(text: str) -> list[int]:
    """Comma-separated grid sizes in 2..4000."""
    try:
        values = [int(t) for t in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected comma-separated integers, got {text!r}"
        ) from None
    if not values or min(values) < 2 or max(values) > 4000:
        raise argparse.ArgumentTypeError(f"grid sizes must be in 2..4000, got {text!r}")
    return values


def linspace(text: str) -> np.ndarray:
    """``START:STOP:NUM``: an inclusive grid axis."""
    parts = text.split(":")
    if len(parts) != 3:
        raise argparse.ArgumentTypeError(f"expected START:STOP:NUM, got {text!r}")
    start, stop = finite(parts[0]), finite(parts[1])
    try:
        num = int(parts[2])
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"NUM must be an integer, got {parts[2]!r}"
        ) from None
    if not 1 <= num <= 10_000:
        raise argparse.ArgumentTypeError(f"NUM must be in 1..10000, got {num}")
    if stop < start:
        raise argparse.ArgumentTypeError(f"STOP must be >= START, got {text!r}")
    return np.linspace(start, stop, num)


def emit(args: argparse.Namespace, payload: object, text: str) -> None:
    """Print ``payload`` as JSON with ``--json``, else ``text``."""
    if args.json:
        print(json.dumps(payload, indent=None))
    else:
        print(text)


def add_json(p: argparse.ArgumentParser) -> None:
    p.add_argument("--json", action="store_true", help="machine-readable output")


def add_modes(p: argparse.ArgumentParser) -> None:
    n = default("galerkin.modes")
    p.add_argument(
        "--modes",
        type=integer(2, MAX_MODES),
        default=n,
        metavar="N",
        help=f"Galerkin modes per state, 2..{MAX_MODES} (default {n})",
    )


def add_method(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--method",
        choices=METHODS,
        default="fast",
        help="Galerkin eigenvalues from the reduced (N+1)-matrices (fast, default) "
        "or the full 2N-matrices (eig, the reference); same results",
    )


def add_window(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--window",
        choices=WINDOWS,
        default=default("area_map.window"),
        help="K_pe, K_de >= 0 (as the paper's Fig. 7; default) or the whole plane",
    )


def add_reflex(p: argparse.ArgumentParser, *, defaults=None) -> None:
    """``--tau-b``, ``--kpb``, ``--kdb``; required unless ``defaults`` are given."""
    required = defaults is None
    tb, kp, kd = defaults or (None, None, None)
    p.add_argument(
        "--tau-b",
        type=positive,
        required=required,
        metavar="S",
        default=tb,
        help="reflex delay tau_b in s (> 0)",
    )
    p.add_argument(
        "--kpb",
        type=finite,
        required=required,
        metavar="X",
        default=kp,
        help="reflex activation gain K̄_pb in 1/rad",
    )
    p.add_argument(
        "--kdb",
        type=finite,
        required=required,
        metavar="Y",
        default=kd,
        help="reflex activation gain K̄_db in s/rad",
    )


def add_exo_delay(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--tau-e",
        type=positive,
        required=True,
        metavar="S",
        help="exoskeleton delay tau_e in s (> 0)",
    )
