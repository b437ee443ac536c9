"""Argument types and option groups shared by the commands.

Every type raises :class:`argparse.ArgumentTypeError` with a message that says what
is allowed, so a bad value ends the run with one line naming the option and exit
status 2.
"""

from __future__ import annotations

import argparse
import json
import math
import tempfile
from pathlib import Path

import numpy as np

from ..geometry.axes import WINDOWS
from ..spectrum.rightmost import METHODS
from ..workflow.schema import Range, default, schema_range

__all__ = [
    "MAX_MODES",
    "Parser",
    "UsageError",
    "add_json",
    "add_method",
    "add_modes",
    "add_reflex",
    "add_window",
    "bounded",
    "check_delay_ratio",
    "delay",
    "delay_or_zero",
    "emit",
    "finite",
    "from_schema",
    "integer",
    "linspace",
    "output_file",
    "positive",
    "positive_in",
    "within",
]

#: Largest Galerkin order accepted (the config's ``galerkin.modes`` maximum).
MAX_MODES = int(schema_range("galerkin.modes").hi)

#: Largest number of points on one gain axis of a chart (the config's
#: ``charts.resolution`` maximum).
MAX_AXIS = int(schema_range("charts.resolution").hi)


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


#: Delays accepted, in s (the config schema's range).
DELAYS = (schema_range("$defs.delay").lo, schema_range("$defs.delay").hi)
#: Largest |activation gain| K̄ (1/rad, s/rad; the schema's) and |exoskeleton
#: gain| K (N m/rad, N m s/rad; no config twin) accepted.
MAX_REFLEX_GAIN, MAX_EXO_GAIN = schema_range("$defs.gains.items").hi, 1e9


def from_schema(key: str, unit: str = "", *, twin: str | None = None):
    """An argument type taking its range from the config schema's ``key``.

    The option then refuses exactly what the config refuses at its twin key
    (``twin``, default ``key``; named in the message). Integers for the schema
    type ``integer``, finite numbers otherwise.
    """
    rng: Range = schema_range(key)
    twin = twin or key

    def parse(text: str) -> float | int:
        if rng.integer:
            try:
                value: float | int = int(text)
            except ValueError:
                raise argparse.ArgumentTypeError(
                    f"expected {rng.describe()}, got {text!r}"
                ) from None
        else:
            value = finite(text)
        if not rng.contains(value):
            raise argparse.ArgumentTypeError(
                f"must be {rng.describe(unit)} (the range of the config's {twin}), "
                f"got {text!r}"
            )
        return value

    parse.__name__ = f"schema_{key}"
    return parse


def delay(text: str) -> float:
    """A delay in s within :data:`DELAYS`."""
    value = finite(text)
    lo, hi = DELAYS
    if not lo <= value <= hi:
        raise argparse.ArgumentTypeError(
            f"must be in [{lo:g}, {hi:g}] s, got {text!r} (delays are in seconds: "
            "200 ms is 0.2)"
        )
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


def delay_or_zero(text: str) -> float:
    """0 (no delay) or a delay within :data:`DELAYS`."""
    return 0.0 if finite(text) == 0 else delay(text)


def bounded(limit: float):
    """An argument type: a finite number of magnitude at most ``limit``."""

    def parse(text: str) -> float:
        value = finite(text)
        if abs(value) > limit:
            raise argparse.ArgumentTypeError(
                f"must be within +-{limit:g}, got {text!r}"
            )
        return value

    parse.__name__ = f"bounded_{limit:g}"
    return parse


def check_delay_ratio(*delays: float) -> None:
    """Refuse delays whose ratio the boundary computations cannot resolve."""
    limit = default("limits.max_delay_ratio")
    nonzero = [d for d in delays if d > 0]
    if nonzero and max(nonzero) / min(nonzero) > limit:
        raise UsageError(
            f"delays {', '.join(f'{d:g}' for d in nonzero)} s: the longer is "
            f"{max(nonzero) / min(nonzero):.3g} times the shorter; at most {limit:g}"
        )


def within(lo: float, hi: float):
    """An argument type: a finite number in [lo, hi]."""

    def parse(text: str) -> float:
        value = finite(text)
        if not lo <= value <= hi:
            raise argparse.ArgumentTypeError(
                f"must be in [{lo:g}, {hi:g}], got {text!r}"
            )
        return value

    parse.__name__ = f"within_{lo:g}_{hi:g}"
    return parse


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
    if not 1 <= num <= MAX_AXIS:
        raise argparse.ArgumentTypeError(f"NUM must be in 1..{MAX_AXIS}, got {num}")
    if stop < start:
        raise argparse.ArgumentTypeError(f"STOP must be >= START, got {text!r}")
    if num == 1 and stop != start:
        raise argparse.ArgumentTypeError(
            f"NUM must be >= 2 when STOP differs from START, got {text!r}"
        )
    return np.linspace(start, stop, num)


def output_file(text: str) -> Path:
    """A file that can be written: a name, not a folder, in a writable place."""
    if not text.strip():
        raise argparse.ArgumentTypeError(f"expected a file name, got {text!r}")
    path = Path(text)
    if path.is_dir():
        raise argparse.ArgumentTypeError(f"{text!r} is a directory, not a file name")
    where = path.absolute().parent
    while not where.exists():
        where = where.parent
    if not where.is_dir():
        raise argparse.ArgumentTypeError(f"cannot create {text!r}: {where} is a file")
    try:
        with tempfile.TemporaryFile(dir=where):
            pass
    except OSError as err:
        raise argparse.ArgumentTypeError(
            f"cannot write {text!r}: {err.strerror} ({where})"
        ) from None
    return path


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
        help="fast (default): continuation along the grid certified by "
        "Routh-Hurwitz counts; reduced: eigenvalues of the (N+1)-matrices; eig: "
        "eigenvalues of the full 2N-matrices (the reference). Same results",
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
    lo, hi = DELAYS
    p.add_argument(
        "--tau-b",
        type=delay,
        required=required,
        metavar="S",
        default=tb,
        help=f"reflex delay tau_b in s ({lo:g} to {hi:g})",
    )
    p.add_argument(
        "--kpb",
        type=bounded(MAX_REFLEX_GAIN),
        required=required,
        metavar="X",
        default=kp,
        help=f"reflex activation gain K̄_pb in 1/rad (within +-{MAX_REFLEX_GAIN:g})",
    )
    p.add_argument(
        "--kdb",
        type=bounded(MAX_REFLEX_GAIN),
        required=required,
        metavar="Y",
        default=kd,
        help=f"reflex activation gain K̄_db in s/rad (within +-{MAX_REFLEX_GAIN:g})",
    )


def add_exo_delay(p: argparse.ArgumentParser, *, required: bool = True) -> None:
    """``--tau-e``; ``required=False`` where a model file's ``plane.tau`` may give
    it (the command then checks it on the scalar path)."""
    lo, hi = DELAYS
    extra = "" if required else "; a --model-file's plane.tau without it"
    p.add_argument(
        "--tau-e",
        type=delay,
        required=required,
        metavar="S",
        help=f"exoskeleton delay tau_e in s ({lo:g} to {hi:g}{extra})",
    )


#: The options of the ``limits`` keys a command is held to, by key.
LIMIT_OPTIONS = {
    "max_cpu_hours": "--max-cpu-hours",
    "max_job_memory_mb": "--max-job-memory-mb",
}


def add_limits(p: argparse.ArgumentParser) -> None:
    """``--max-cpu-hours`` and ``--max-job-memory-mb``: the config's ``limits``."""
    for key, unit, what in (
        ("max_cpu_hours", "h", "largest estimated CPU time of the call in hours"),
        ("max_job_memory_mb", "MB", "largest estimated memory of the call in MB"),
    ):
        d = default(f"limits.{key}")
        p.add_argument(
            LIMIT_OPTIONS[key],
            type=from_schema(f"limits.{key}", unit),
            default=d,
            metavar=unit.upper(),
            help=f"{what} (default {d:g}, the config's limits.{key}); the call is "
            "estimated before it computes and refused beyond it",
        )


def check_limits(args: argparse.Namespace, cost, options: str) -> None:
    """Refuse a call whose estimated ``cost`` is beyond ``--max-cpu-hours`` or
    ``--max-job-memory-mb``, naming ``options`` (those that drive it)."""
    from ..workflow.budget import check_command

    limits = {key: getattr(args, key) for key in LIMIT_OPTIONS}
    why = check_command(cost, limits, options, LIMIT_OPTIONS)
    if why is not None:
        raise UsageError(f"argument {why}")
