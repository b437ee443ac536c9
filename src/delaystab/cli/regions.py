"""Commands on exact stable sets: ``area``, ``tau-e-max``, ``boundary``."""

from __future__ import annotations

import argparse

from ..geometry.regions import exoskeleton_region
from ..geometry.tau_e_max import TAU_SCAN_MIN, plane_tau_max, tau_e_max
from ..store.atomic import write_netcdf
from ..store.registry import AREA_UNITS
from ..workflow.schema import default
from .args import (
    UsageError,
    add_exo_delay,
    add_json,
    add_reflex,
    add_window,
    check_delay_ratio,
    delay,
    emit,
    integer,
    output_file,
    within,
)
from .models import (
    add_model_options,
    model_chosen,
    model_description,
    model_option,
    plane_delay,
    plane_search_system,
    region_model,
    require_plane_delay,
    require_reflex,
)

rtol = within(1e-9, 0.1)
tolerance = within(1e-9, 0.01)

__all__ = ["register"]


def _area(args: argparse.Namespace) -> int:
    if model_chosen(args):
        r = region_model(args)
    else:
        require_reflex(args)
        require_plane_delay(args)
        check_delay_ratio(args.tau_b, args.tau_e)
        r = exoskeleton_region(
            args.kpb,
            args.kdb,
            args.tau_b,
            args.tau_e,
            window=args.window,
            rtol=args.rtol,
        )
    payload, text = area_payload(r)
    emit(args, payload, text)
    return 0


def area_payload(r) -> tuple[dict, str]:
    """The JSON and the text of ``area`` for a stable region ``r``: the area with
    its error estimate, and whether every face of the arrangement was classified
    by an argument-principle root count (``verified``; a face whose count could
    not be decided was classified by its polished rightmost root instead, and is
    counted in ``undetermined_faces``)."""
    undetermined = sum(1 for n in r.unstable_roots if n < 0)
    payload = {
        "area": float(r.area),
        "error_estimate": float(r.error_estimate),
        "window": r.window,
        "empty": bool(r.empty),
        "bbox": [float(b) for b in r.bbox],
        "units": AREA_UNITS,
        "verified": undetermined == 0,
        "faces": int(r.faces),
        "undetermined_faces": int(undetermined),
    }
    if r.empty:
        text = f"no stable exoskeleton gains in the {r.window} window: area 0"
    else:
        text = (
            f"stable area ({r.window}) = {r.area:.10g} N^2 m^2 s/rad^2 "
            f"(error estimate {r.error_estimate:.2g}); "
            f"K_pe in [{r.bbox[0]:.6g}, {r.bbox[1]:.6g}], "
            f"K_de in [{r.bbox[2]:.6g}, {r.bbox[3]:.6g}]"
        )
    if undetermined:
        text += (
            f"; NOT verified: {undetermined} of {r.faces} face(s) classified by "
            "the rightmost root, their root count undecided"
        )
    else:
        text += f"; all {r.faces} face(s) classified by a root count"
    return payload, text


def _tau_e_max(args: argparse.Namespace) -> int:
    if not args.tau_min < args.tau_max:
        raise UsageError(
            f"--tau-min ({args.tau_min:g}) must be smaller than --tau-max "
            f"({args.tau_max:g})"
        )
    if model_chosen(args):
        try:
            r = plane_tau_max(
                plane_search_system(args),
                tau_range=(args.tau_min, args.tau_max),
                tol=args.tol,
                scan_points=args.scan_points,
            )
        except ValueError as err:
            raise UsageError(f"{model_option(args)}: {err}") from None
    else:
        require_reflex(args)
        check_delay_ratio(args.tau_b, args.tau_min, args.tau_max)
        r = tau_e_max(
            args.kpb,
            args.kdb,
            args.tau_b,
            tau_range=(args.tau_min, args.tau_max),
            tol=args.tol,
            scan_points=args.scan_points,
        )
    payload = {
        "tau_e_max": r.tau_e_max,
        "intervals": [[a, b] for a, b in r.intervals],
        "tol": r.tol,
        "tau_range": list(r.tau_range),
        "certified": r.certified,
        "witness": None if r.witness is None else list(r.witness),
    }
    if model_chosen(args):
        payload["model"] = model_description(args)
    spans = ", ".join(f"({a:.6g}, {b:.6g}]" for a, b in r.intervals) or "none"
    if r.tau_e_max is None:
        head = f"stabilizable for every tau_e up to {r.tau_range[1]:g} s"
    else:
        head = f"tau_e* = {r.tau_e_max:.8f} s"
    if r.witness is not None:
        head += (
            f" (K_pe = {r.witness[0]:.6g} N*m/rad, K_de = {r.witness[1]:.6g} "
            "N*m*s/rad stable up to there)"
        )
    note = (
        "every stretch proven by stable witnesses, every end by an empty stable set"
        if r.certified
        else "NOT fully certified: somewhere probes decided "
        f"(ends to {r.tol / 100:.0e} s)"
    )
    emit(args, payload, f"{head}; stabilizable tau_e intervals: {spans}; {note}")
    return 0


def _boundary(args: argparse.Namespace) -> int:
    from ..study.boundaries import region_dataset  # xarray: on first use

    if model_chosen(args):
        r = region_model(args)
        ds = region_dataset(r, **model_description(args), tau_e=plane_delay(args))
    else:
        require_reflex(args)
        require_plane_delay(args)
        check_delay_ratio(args.tau_b, args.tau_e)
        r = exoskeleton_region(
            args.kpb, args.kdb, args.tau_b, args.tau_e, window=args.window
        )
        ds = region_dataset(
            r,
            model="assisted (Sharafi & Uchida 2023, eq. 27)",
            Kpb_bar=float(args.kpb),
            Kdb_bar=float(args.kdb),
            tau_b=float(args.tau_b),
            tau_e=float(args.tau_e),
        )
    write_netcdf(ds, args.out)
    payload = {
        "out": str(args.out),
        "branches": int(ds.sizes["branch"]),
        "points": int(ds.sizes["point"]),
        "area": float(r.area),
        "window": r.window,
    }
    emit(
        args,
        payload,
        f"wrote {args.out}: {payload['branches']} branch piece(s), "
        f"{payload['points']} points, stable area {r.area:.8g}",
    )
    return 0


def register(sub) -> None:
    """Add the commands of this module to the subparsers ``sub``."""
    p = sub.add_parser(
        "area",
        help="exact area of the stable (K_pe, K_de) set",
        description="Exact area of the set of stabilizing exoskeleton gains "
        "(closed-form boundary, faces classified by the argument principle), in "
        "N^2 m^2 s/rad^2, with its error estimate. With --model or --model-file: "
        "of that model's gain plane (faces counted on det Delta).",
    )
    add_reflex(p, defaults=(None, None, None))
    add_model_options(p)
    add_exo_delay(p, required=False)
    add_window(p)
    p.add_argument(
        "--rtol",
        type=rtol,
        default=1e-6,
        metavar="R",
        help="target relative error of the area, 1e-9 to 0.1 (default 1e-6)",
    )
    add_json(p)
    p.set_defaults(func=_area)

    n_scan = default("tau_e_max.scan_points")
    p = sub.add_parser(
        "tau-e-max",
        help="largest tolerable exoskeleton delay",
        description="End of the stabilizable exoskeleton-delay interval that "
        "starts at small tau_e (first quadrant), and every stabilizable interval "
        "in the scanned range. With --model or --model-file: of that model's "
        "plane delay (a model file's plane.tau is replaced by the search).",
    )
    add_reflex(p, defaults=(None, None, None))
    add_model_options(p)
    p.add_argument(
        "--tau-min",
        type=delay,
        default=TAU_SCAN_MIN,
        metavar="S",
        help=f"start of the tau_e scan in s (default {TAU_SCAN_MIN:g})",
    )
    p.add_argument(
        "--tau-max",
        type=delay,
        default=1.0,
        metavar="S",
        help="end of the tau_e scan in s (default 1)",
    )
    p.add_argument(
        "--tol",
        type=tolerance,
        default=1e-5,
        metavar="S",
        help="accuracy in s of an end the witness walk does not reach exactly "
        "(it then bisects to tol / 100), 1e-9 to 0.01 (default 1e-5)",
    )
    p.add_argument(
        "--scan-points",
        type=integer(2, 100_000),
        default=n_scan,
        metavar="N",
        help="uniform delays tested for stabilizable intervals after tau_e*, "
        f"2..100000 (default {n_scan}); tau_e* itself does not depend on them",
    )
    add_json(p)
    p.set_defaults(func=_tau_e_max)

    p = sub.add_parser(
        "boundary",
        help="closed-form stability boundary as NetCDF",
        description="D-subdivision curves in the (K_pe, K_de) plane and the "
        "stable polygons, written as a NetCDF dataset (CF ragged arrays). With "
        "--model or --model-file: of that model's gain plane.",
    )
    add_reflex(p, defaults=(None, None, None))
    add_model_options(p)
    add_exo_delay(p, required=False)
    add_window(p)
    p.add_argument(
        "--out", type=output_file, required=True, metavar="FILE.nc", help="output file"
    )
    add_json(p)
    p.set_defaults(func=_boundary)
