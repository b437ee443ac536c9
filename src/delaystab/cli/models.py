"""Options that choose a linear model: ``--model``, ``--param``, ``--model-file``.

Without them a command runs the paper's scalar path unchanged. With them the
command works on a :class:`~delaystab.model.system.DelaySystem`: ``--tau-b``,
``--kpb``, ``--kdb`` keep their meaning where the model has them (``tau_b``,
``Kpb``, ``Kdb``; a model file has none, the double pendulum has no scalar reflex
gains), ``--tau-e`` is the plane delay (for a model file it overrides
``plane.tau``) and ``--kpe``/``--kde`` are the plane gains.
"""

from __future__ import annotations

import argparse
import json

import numpy as np

from ..model.bodies import MODELS, build_model
from ..model.modelfile import read_model_file
from ..model.system import DelaySystem
from ..spectrum.system import rightmost_system, verify_system
from .args import MAX_EXO_GAIN, UsageError, bounded, delay_or_zero

__all__ = [
    "add_model_options",
    "add_plane_options",
    "bench_models",
    "chart_model",
    "convergence_model",
    "model_chosen",
    "model_description",
    "model_option",
    "model_system",
    "param",
    "plane_delay",
    "plane_search_system",
    "region_model",
    "require_plane_delay",
    "require_reflex",
    "rightmost_model",
    "rightmost_payload",
]

#: CLI options that map onto named model parameters.
REFLEX_OPTIONS = (("tau_b", "--tau-b", "tau_b"), ("kpb", "--kpb", "Kpb"),
                  ("kdb", "--kdb", "Kdb"))  # fmt: skip


def param(text: str) -> tuple[str, object]:
    """``NAME=VALUE`` with a JSON value (numbers, or lists for matrices)."""
    name, sep, value = text.partition("=")
    name = name.strip()
    if not sep or not name:
        raise argparse.ArgumentTypeError(
            f"expected NAME=VALUE (a JSON value), got {text!r}"
        )
    try:
        return name, json.loads(value)
    except json.JSONDecodeError:
        raise argparse.ArgumentTypeError(
            f"{name}: the value {value!r} is not JSON (numbers, or lists of "
            "lists for matrices, e.g. 'K_P=[[834.4, 154.3], [160.0, 137.8]]')"
        ) from None


def require_reflex(args: argparse.Namespace, *, required: bool = True) -> None:
    """On the scalar path: ``--param`` needs a model, and (``required``) the reflex
    options must be given (argparse's message)."""
    if args.param:
        raise UsageError("--param: needs --model")
    missing = [opt for attr, opt, _ in REFLEX_OPTIONS if getattr(args, attr) is None]
    if required and missing:
        raise UsageError(f"the following arguments are required: {', '.join(missing)}")


def require_plane_delay(args: argparse.Namespace) -> None:
    """On the scalar path ``--tau-e`` must be given (argparse's message)."""
    if args.tau_e is None:
        raise UsageError("the following arguments are required: --tau-e")


def plane_delay(args: argparse.Namespace) -> float:
    """The plane delay of a chosen model: ``--tau-e``, else the model file's
    ``plane.tau``."""
    if args.tau_e is not None:
        return float(args.tau_e)
    if args.model_file is not None:
        plane = read_model_file(args.model_file).system.plane
        if plane is not None:
            return float(plane.tau)
        raise UsageError("--tau-e: the model file has no plane")
    raise UsageError("--tau-e: the gain plane needs its delay")


def add_model_options(p: argparse.ArgumentParser) -> None:
    """``--model NAME``, repeatable ``--param NAME=VALUE``, ``--model-file``."""
    g = p.add_mutually_exclusive_group()
    g.add_argument(
        "--model",
        choices=sorted(MODELS),
        help="a built-in linear model (docs/model.md); without it and without "
        "--model-file: the paper's eq. 27 on its scalar path",
    )
    g.add_argument(
        "--model-file",
        metavar="FILE.yaml",
        help="a linear model written as YAML (docs/model.md, 'Model files')",
    )
    p.add_argument(
        "--param",
        type=param,
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="a parameter of --model (repeatable; JSON values, e.g. "
        "'K_P=[[834.4, 154.3], [160.0, 137.8]]')",
    )


def model_chosen(args: argparse.Namespace) -> bool:
    """Whether the command runs on a model of ``--model``/``--model-file``."""
    return args.model is not None or args.model_file is not None


def _plane_args(args: argparse.Namespace) -> tuple[float | None, tuple]:
    gains = (getattr(args, "kpe", 0.0), getattr(args, "kde", 0.0))
    return getattr(args, "tau_e", None), gains


def model_system(args: argparse.Namespace, *, plane: bool = False) -> DelaySystem:
    """The system chosen by ``--model``/``--model-file`` and the shared options.

    ``plane=True``: the gains are set later (a chart), the plane is needed anyway.
    """
    if plane:
        tau_e, gains = getattr(args, "tau_e", None), (0.0, 0.0)
    else:
        tau_e, gains = _plane_args(args)
    exo = plane or bool(np.any(gains[0]) or np.any(gains[1]))
    if args.model_file is not None:
        if args.param:
            raise UsageError("--param: a model file has no named parameters")
        for attr, opt, _ in REFLEX_OPTIONS:
            if getattr(args, attr, None) is not None:
                raise UsageError(
                    f"{opt}: a model file has no named reflex parameters; write "
                    "them into the file"
                )
        system = read_model_file(args.model_file).system
        if tau_e is not None:
            if system.plane is None:
                raise UsageError("--tau-e: the model file has no plane")
            system = system.with_plane_tau(tau_e)
        if exo:
            if system.plane is None:
                raise UsageError("--kpe/--kde: the model file has no plane")
            if not plane:
                system = system.with_gains(*gains)
        return system
    params: dict[str, object] = {}
    for name, value in args.param:
        if name in params:
            raise UsageError(f"--param: {name} given twice")
        params[name] = value
    names = {p.name for p in MODELS[args.model]}
    for attr, opt, name in REFLEX_OPTIONS:
        value = getattr(args, attr, None)
        if value is None:
            continue
        if name not in names:
            raise UsageError(
                f"{opt}: the {args.model} model has no parameter {name} "
                f"(its parameters: {', '.join(sorted(names))})"
            )
        if name in params:
            raise UsageError(f"{opt}: given twice (also as --param {name}=...)")
        params[name] = value
    if exo and tau_e is None:
        raise UsageError("--tau-e: the chart needs the plane delay" if plane
                         else "--kpe/--kde need --tau-e")  # fmt: skip
    try:
        return build_model(
            args.model, params, tau_e=tau_e if exo else None, gains=gains
        )
    except ValueError as err:
        raise UsageError(f"--param: {err}") from None


def rightmost_model(args: argparse.Namespace, emit, text_of) -> int:
    """``rightmost`` on a chosen model; the JSON keys of the scalar path."""
    system = model_system(args)
    r = rightmost_system(system, args.modes)
    check = verify_system(system, r)
    payload = rightmost_payload(r, check, args.modes)
    lam = complex(r.root)
    emit(args, payload, text_of(r, check, lam, args.modes, payload["verdict"]))
    return 0


def rightmost_payload(r, check, modes: int) -> dict:
    """The JSON of ``rightmost`` (either path): the root, its residual, and the
    verdict, which is ``unverified`` unless the root count confirmed it."""
    lam = complex(r.root)
    verified = bool(check.verified)
    verdict = ("stable" if r.stable else "unstable") if verified else "unverified"
    return {
        "real": float(r.spectral_abscissa),
        "imag": lam.imag,
        "residual": float(r.residual),
        "modes": modes,
        "stable": bool(r.stable),
        "flagged": bool(r.flagged),
        "verified": verified,
        "verdict": verdict,
        "unstable_roots": int(check.unstable_roots),
    }


def add_plane_options(p: argparse.ArgumentParser, *, exoskeleton: bool = False) -> None:
    """``--tau-e``, ``--kpe``, ``--kde``: the exoskeleton of eq. 27 and the plane of
    a chosen model (``exoskeleton=True``, as ``rightmost`` and ``sway-stats``), or
    only the plane of a chosen model (a command that has no exoskeleton)."""
    if exoskeleton:
        tau_help = "exoskeleton delay tau_e in s (0: no delay, else 0.001 to 2)"
        gain_help = [
            f"exoskeleton gain {unit} (within +-{MAX_EXO_GAIN:g})"
            for unit in ("K_pe in N m/rad", "K_de in N m s/rad")
        ]
    else:
        tau_help = "with --model/--model-file: the plane (exoskeleton) delay in s"
        gain_help = [
            f"with --model/--model-file: the plane gain {g}" for g in ("kpe", "kde")
        ]
    p.add_argument("--tau-e", type=delay_or_zero, metavar="S", help=tau_help)
    for name, help_ in zip(("--kpe", "--kde"), gain_help, strict=True):
        p.add_argument(
            name, type=bounded(MAX_EXO_GAIN), default=0.0, metavar="K", help=help_
        )


def convergence_model(args: argparse.Namespace, emit) -> int:
    """``convergence`` on a chosen model: error and rate per even N."""
    from ..spectrum.systemcheck import convergence_rows

    system = model_system(args)
    rows = convergence_rows(system, range(2, args.max_modes + 1, 2))
    payload = [
        {"modes": r["nodes"], "size": r["size"], "error": r["error"],
         "rate": r["rate"] if np.isfinite(r["rate"]) else None}
        for r in rows
    ]  # fmt: skip
    root = complex(rows[0]["root_real"], rows[0]["root_imag"])
    lines = [f"reference root {root.real:.12g} {root.imag:+.12g}j (Newton on det)"]
    lines.append(
        f"{'N':>3} {'size':>5} {'|lambda_N - lambda*|':>21} {'digits/node':>12}"
    )
    for r in rows:
        lines.append(
            f"{r['nodes']:3d} {r['size']:5d} {r['error']:21.3e} {r['rate']:12.2f}"
        )
    emit(args, payload, "\n".join(lines))
    return 0


def bench_models(args: argparse.Namespace, emit) -> int:
    """``bench-models``: rightmost roots per second of every built-in model."""
    from ..bench.models import bench_model

    rows = [
        bench_model(name, points=args.points, nodes=args.modes, repeat=args.repeat,
                    chart_side=args.chart_side)
        for name in sorted(MODELS)
    ]  # fmt: skip
    lines = []
    for r in rows:
        lines += [
            f"{r['model']:>16}: {r['points_per_second']:9.0f} points/s "
            f"({r['points_per_cpu_second']:.0f} per CPU second; {r['states']} "
            f"states, N = {r['nodes']}, {r['points']} points, {r['seconds']:.3f} s; "
            "reference)",
            f"{'':>16}  {r['fast_points_per_second']:9.0f} points/s "
            f"({r['fast_points_per_cpu_second']:.0f} per CPU second; certified "
            f"tracking, {100 * r['fast_certified']:.1f} % certified)",
            f"{'':>16}  chart of {r['chart_points']} points: "
            f"{r['chart_cpu_seconds']:.2f} CPU s ({r['chart_seconds']:.2f} s wall, "
            f"{100 * r['chart_certified']:.1f} % certified)",
        ]
    emit(args, rows, "\n".join(lines))
    return 0


def chart_model(args: argparse.Namespace, emit, write_fields) -> int:
    """``chart`` on a chosen model: rightmost root over its gain plane."""
    from ..study.model_chart import CHART_METHODS, model_chart_fields

    method = getattr(args, "method", "fast")
    if method not in CHART_METHODS:
        raise UsageError(
            f"--method {method}: with --model/--model-file must be one of "
            f"{', '.join(CHART_METHODS)}"
        )
    system = model_system(args, plane=True)
    what = model_description(args)
    fields = model_chart_fields(
        system, args.kpe, args.kde, nodes=args.modes, description=what, method=method
    )
    write_fields(fields, args.out)
    alpha = fields.data_vars["spectral_abscissa"][1]
    certified = fields.data_vars["certified"][1].astype(bool)
    stable = float((alpha < 0).mean())
    share = float(certified.mean())
    emit(
        args,
        {"out": str(args.out), "points": int(alpha.size), "stable_fraction": stable,
         "certified_fraction": share},
        f"wrote {args.out}: {alpha.size} points, {100 * stable:.1f} % with a "
        f"negative rightmost root, {100 * share:.1f} % of all points certified "
        "by a root count",
    )  # fmt: skip
    return 0


def region_model(args: argparse.Namespace):
    """The exact stable set of a chosen model's gain plane (``area``,
    ``boundary``), in (K_pe, K_de): the plane gains of the built-in models."""
    from ..geometry.axes import GainAxes, exoskeleton_scale
    from ..geometry.regions import stable_region

    system = model_system(args, plane=True)
    base = exoskeleton_scale()
    axes = GainAxes((1.0, 1.0), names=base.names, units=base.units)
    rtol = getattr(args, "rtol", 1e-6)
    return stable_region(system, None, window=args.window, axes=axes, rtol=rtol)


def model_description(args: argparse.Namespace) -> dict[str, str]:
    """Dataset attributes naming the chosen model."""
    if args.model_file is not None:
        return {"model": "model file", "model_file": str(args.model_file)}
    return {"model": args.model, "model_params": json.dumps(dict(args.param))}


def model_option(args: argparse.Namespace) -> str:
    """The option that chose the model, for a message: ``--model NAME`` or
    ``--model-file``."""
    return "--model-file" if args.model_file is not None else f"--model {args.model}"


def plane_search_system(args: argparse.Namespace) -> DelaySystem:
    """The chosen model with its gain plane, for a search over the plane delay
    (``tau-e-max``): the delay it is built with is replaced by the search (the
    shortest delay searched, ``--tau-min``, for a built-in model; a model file's
    ``plane.tau``). A model file without ``plane`` is refused."""
    if args.model_file is not None:
        system = model_system(args)
        if system.plane is None:
            raise UsageError(
                "--model-file: the model file has no plane (the key plane: {tau, b, "
                "c1, c2}); tau-e-max searches the plane delay"
            )
        return system
    at = argparse.Namespace(**vars(args))
    at.tau_e = args.tau_min
    return model_system(at, plane=True)
