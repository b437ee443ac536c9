"""The one registry of variable names, units and long names.

Every writer (chunk files, ``areas.nc``, chart and boundary datasets, τ_e* files)
and every reader or figure takes a variable's metadata from here, so a name means
the same quantity, in the same units, everywhere. Units are UDUNITS strings as CF
asks; ``symbol`` and ``unit_label`` are what a figure prints.
"""

from __future__ import annotations

from dataclasses import dataclass
from types import MappingProxyType

__all__ = ["AREA_UNITS", "VARIABLES", "Variable", "attrs", "axis_attrs", "label"]

#: Units of an area in the (K_pe, K_de) plane: (N m rad-1)(N m s rad-1).
AREA_UNITS = "N2 m2 s rad-2"


@dataclass(frozen=True)
class Variable:
    """Metadata of one variable.

    Attributes
    ----------
    long_name : str
        CF ``long_name``.
    units : str
        CF ``units`` (UDUNITS syntax; ``"1"`` for counts, flags and ratios).
    symbol : str
        Short name for plot labels (matplotlib mathtext allowed).
    unit_label : str
        Units as a figure prints them (``""``: dimensionless, not printed).
    """

    long_name: str
    units: str
    symbol: str = ""
    unit_label: str = ""

    @property
    def attrs(self) -> dict[str, str]:
        """``{"long_name": ..., "units": ...}`` for a dataset variable."""
        return {"long_name": self.long_name, "units": self.units}

    @property
    def label(self) -> str:
        """Axis or colorbar label: symbol (or long name) and units."""
        text = self.symbol or self.long_name
        return f"{text} ({self.unit_label})" if self.unit_label else text


_AREA = ("N²·m²·s/rad²",)

VARIABLES = MappingProxyType(
    {
        # delays and gain sets
        "tau_b": Variable("reflex delay tau_b", "s", r"reflex delay $\tau_b$", "s"),
        "tau_e": Variable(
            "exoskeleton delay tau_e", "s", r"exoskeleton delay $\tau_e$", "s"
        ),
        "gains": Variable("reflex gain set", "1", "reflex gains"),
        "Kpb_bar": Variable(
            "reflex activation gain Kpb_bar", "rad-1", r"$\bar K_{pb}$", "1/rad"
        ),
        "Kdb_bar": Variable(
            "reflex activation gain Kdb_bar", "s rad-1", r"$\bar K_{db}$", "s/rad"
        ),
        "Kpb": Variable(
            "pendulum proportional gain K_pb", "N m rad-1", "$K_{pb}$", "N·m/rad"
        ),
        "Kdb": Variable(
            "pendulum derivative gain K_db", "N m s rad-1", "$K_{db}$", "N·m·s/rad"
        ),
        "Kab": Variable(
            "pendulum acceleration gain K_ab",
            "N m s2 rad-1",
            "$K_{ab}$",
            "N·m·s²/rad",
        ),
        "P": Variable("delayed position coefficient P_j", "s-2", "$P_j$", "1/s²"),
        "D": Variable("delayed velocity coefficient D_j", "s-1", "$D_j$", "1/s"),
        "Kpe": Variable(
            "exoskeleton proportional gain K_pe", "N m rad-1", "$K_{pe}$", "N·m/rad"
        ),
        "Kde": Variable(
            "exoskeleton derivative gain K_de",
            "N m s rad-1",
            "$K_{de}$",
            "N·m·s/rad",
        ),
        # the rightmost root
        "spectral_abscissa": Variable(
            "real part of the rightmost characteristic root",
            "s-1",
            r"Re $\lambda_{\mathrm{rightmost}}$",
            "1/s",
        ),
        "frequency": Variable(
            "angular frequency |Im| of the rightmost root",
            "rad s-1",
            r"|Im $\lambda_{\mathrm{rightmost}}$|",
            "rad/s",
        ),
        "residual": Variable(
            "|characteristic function| at the polished root",
            "s-2",
            r"$|\Delta(\lambda)|$",
            "1/s²",
        ),
        "relative_residual": Variable(
            "|det Delta| over the product of the row norms of Delta at the "
            "polished root (vector models)",
            "1",
            r"$|\det\Delta| / \prod_i \|\Delta_{i\cdot}\|$",
            "1",
        ),
        "abs_D_lambda_N": Variable(
            "|Delta| at the rightmost Galerkin eigenvalue (no polishing)",
            "s-2",
            r"$|\Delta(\lambda_N)|$",
            "1/s²",
        ),
        "flagged": Variable(
            "rightmost Galerkin eigenvalue spurious (1) or not (0)", "1"
        ),
        "certified": Variable(
            "argument principle: the root count right of a line just left of the "
            "rightmost root equals the roots found there, relative residual below "
            "1e-8 (1), or no such certificate (0)",
            "1",
        ),
        # stable sets and their areas
        "area": Variable(
            "exact area of the stable set in the (Kpe, Kde) window",
            AREA_UNITS,
            "area",
            *_AREA,
        ),
        "area_grid": Variable(
            "area of {spectral_abscissa < 0} on the margin map",
            AREA_UNITS,
            "grid area",
            *_AREA,
        ),
        "area_error": Variable(
            "error estimate of the exact area", AREA_UNITS, "area error", *_AREA
        ),
        "log10_area": Variable(
            "log10 of the exact area (NaN where empty)",
            "1",
            r"$\log_{10}$ area (N²·m²·s/rad²)",
        ),
        "empty": Variable("stable set empty (1) or not (0)", "1"),
        # numerical health
        "max_residual": Variable("largest |Delta| at polished rightmost roots", "s-2"),
        "mode_disagreement": Variable(
            "largest |alpha_N - alpha_N+offset| at sampled points", "s-1"
        ),
        "flagged_points": Variable(
            "margin-map points with a spurious rightmost Galerkin eigenvalue", "1"
        ),
        "unverified_points": Variable(
            "flagged points whose root the argument principle did not confirm "
            "as the rightmost",
            "1",
        ),
        "health": Variable(
            "numerical health: 0 healthy, else bit mask of exceeded tolerances", "1"
        ),
        # largest tolerable exoskeleton delay
        "tau_e_max": Variable(
            "largest tolerable exoskeleton delay tau_e* (NaN: stabilizable on all "
            "of the scanned range)",
            "s",
            r"largest tolerable exoskeleton delay $\tau_e^*$",
            "s",
        ),
        "unbounded": Variable("stable set non-empty for every scanned tau_e (1)", "1"),
        "intervals": Variable("stabilizable tau_e intervals 'start-end;...'", "s"),
        "tau_e_max_certified": Variable(
            "tau_e* and its intervals proven by stable witnesses and empty stable "
            "sets (1), or decided by probes (0)",
            "1",
        ),
        "witness_Kpe": Variable(
            "exoskeleton proportional gain proven stable nearest to tau_e*",
            "N m rad-1",
        ),
        "witness_Kde": Variable(
            "exoskeleton derivative gain proven stable nearest to tau_e*",
            "N m s rad-1",
        ),
        # exoskeleton design: the optimum of each combination
        "Kpe_opt": Variable(
            "exoskeleton proportional gain of smallest spectral abscissa",
            "N m rad-1",
            "$K_{pe}^*$",
            "N·m/rad",
        ),
        "Kde_opt": Variable(
            "exoskeleton derivative gain of smallest spectral abscissa",
            "N m s rad-1",
            "$K_{de}^*$",
            "N·m·s/rad",
        ),
        "alpha_opt": Variable(
            "smallest spectral abscissa over first-quadrant exoskeleton gains",
            "s-1",
            r"$\alpha^* = \min$ Re $\lambda_{\mathrm{rightmost}}$",
            "1/s",
        ),
        "kind": Variable(
            "kind of optimum: the roots sharing the rightmost real part", "1"
        ),
        "verified": Variable(
            "argument principle: no root right of alpha_opt + 1e-6 (1) or could "
            "not decide (0)",
            "1",
        ),
        "verified_margin": Variable(
            "smallest delta with no root right of alpha_opt + delta (NaN: none)",
            "s-1",
        ),
        "equations_residual": Variable(
            "largest residual of the multiple-root equations at the optimum "
            "(NaN: a point of the local search)",
            "s-2",
        ),
        "tau_e_lower": Variable(
            "smallest tau_e down to which the optimum stays stable (NaN: 0)",
            "s",
            r"$\tau_e^-$",
            "s",
        ),
        "tau_e_upper": Variable(
            "largest tau_e up to which the optimum stays stable (NaN: beyond the "
            "searched range)",
            "s",
            r"$\tau_e^+$ at the optimum",
            "s",
        ),
        "tau_b_lower": Variable(
            "smallest tau_b down to which the optimum stays stable (NaN: 0)", "s"
        ),
        "tau_b_upper": Variable(
            "largest tau_b up to which the optimum stays stable (NaN: beyond the "
            "searched range)",
            "s",
        ),
        "gain_lower": Variable(
            "smallest factor k of the optimal gains that stays stable (NaN: 0)", "1"
        ),
        "gain_upper": Variable(
            "largest factor k of the optimal gains that stays stable (NaN: beyond "
            "the searched range)",
            "1",
        ),
        "tau_e_extra": Variable(
            "exoskeleton delay the optimum tolerates beyond tau_e: tau_e_upper - tau_e",
            "s",
            r"tolerated extra delay $\tau_e^+ - \tau_e$",
            "s",
        ),
        # boundary curves (CF ragged arrays)
        "omega": Variable(
            "crossing frequency: roots +-i omega on the boundary", "rad s-1"
        ),
        "branch_size": Variable("number of points of each omega > 0 branch piece", "1"),
        "ring_size": Variable("number of vertices of each stable-set ring", "1"),
        "ring_polygon": Variable("index of the polygon the ring belongs to", "1"),
        "ring_is_hole": Variable("1 for a hole, 0 for an outer ring", "1"),
        # the nonlinear model in the time domain (docs/nonlinear.md)
        "time": Variable("time since the release of the lean", "s", "time $t$", "s"),
        "theta": Variable("lean angle theta", "rad", r"lean $\theta$", "rad"),
        "theta_dot": Variable(
            "angular velocity omega = dtheta/dt", "rad s-1", r"$\omega$", "rad/s"
        ),
        "activation": Variable(
            "muscle activation u (eq. 18, clipped to [-1, 1])", "1", "activation $u$"
        ),
        "exo_torque": Variable(
            "exoskeleton torque T_e", "N m", "exoskeleton torque $T_e$", "N·m"
        ),
        "theta_linear": Variable(
            "lean angle of the linearized model (eq. 27)",
            "rad",
            r"linear prediction $\theta$",
            "rad",
        ),
        "case": Variable("simulated case", "1"),
        "panel": Variable("panel of the figure (the chart's name)", "1"),
        "assisted_rule": Variable(
            "how the assisted case's exoskeleton gains were chosen", "1"
        ),
        "theta0": Variable("initial (held) lean theta_0", "rad", r"$\theta_0$", "rad"),
        "outcome": Variable(
            "outcome: 0 recovers, 1 bounded, 2 falls, 3 undecided", "1", "outcome"
        ),
        "outcome_linear": Variable(
            "outcome of the linearized model: 0 recovers, 1 bounded, 2 falls, "
            "3 undecided",
            "1",
        ),
        "fall_time": Variable(
            "first time |theta| exceeds the fall angle (NaN: no fall)", "s"
        ),
        "torque_limit": Variable(
            "exoskeleton torque limit (inf: none)", "N m", "torque limit", "N·m"
        ),
        "step": Variable("integration step", "s"),
        "point": Variable(
            "flat index of the gain point in its recovery map (torque limit, K_pe, "
            "K_de)",
            "1",
        ),
        "Kpe_grid": Variable(
            "exoskeleton proportional gain K_pe of the grid",
            "N m rad-1",
            "$K_{pe}$",
            "N·m/rad",
        ),
        "Kde_grid": Variable(
            "exoskeleton derivative gain K_de of the grid",
            "N m s rad-1",
            "$K_{de}$",
            "N·m·s/rad",
        ),
        "basin": Variable(
            "recovery basin: largest lean that recovers (NaN unless decided)",
            "rad",
            r"recovery basin: largest recovering lean $\theta_0$",
            "rad",
        ),
        "basin_lower": Variable(
            "end of the first interval of recovering leans from 0", "rad"
        ),
        "basin_status": Variable(
            "basin status: 0 decided, 1 non-monotone, 2 undecided", "1"
        ),
        "outcome_at_fall_angle": Variable(
            "outcome of the lean theta_fall: 0 recovers, 1 bounded, 2 falls, "
            "3 undecided",
            "1",
        ),
        "outcome_at_lean": Variable(
            "outcome of the reference lean: 0 recovers, 1 bounded, 2 falls, "
            "3 undecided",
            "1",
        ),
        "cycle_amplitude": Variable(
            "limit-cycle amplitude (half peak-to-peak lean; NaN: none settled)",
            "rad",
            "limit-cycle amplitude",
            "rad",
        ),
        "cycle_period": Variable(
            "limit-cycle period (NaN: none settled)", "s", "limit-cycle period", "s"
        ),
        # stationary sway under noise (units of the theta output; com and cop
        # outputs write m and m/s)
        "rms": Variable(
            "RMS sway of the output (stationary, under noise)", "rad", "RMS sway", "rad"
        ),
        "velocity_rms": Variable(
            "RMS sway velocity", "rad s-1", "RMS velocity", "rad/s"
        ),
        "mean_distance": Variable(
            "mean distance E|y| (Gaussian)", "rad", "mean distance", "rad"
        ),
        "mean_velocity": Variable(
            "mean velocity E|dy/dt| (Gaussian)", "rad s-1", "mean velocity", "rad/s"
        ),
        "rms_error": Variable("quadrature error estimate of the RMS sway", "rad"),
        "unassisted_rms": Variable(
            "RMS sway without exoskeleton (NaN: unassisted model unstable)",
            "rad",
            "unassisted RMS sway",
            "rad",
        ),
        "unassisted_mean_velocity": Variable(
            "mean velocity without exoskeleton (NaN: unassisted model unstable)",
            "rad s-1",
            "unassisted mean velocity",
            "rad/s",
        ),
        "reduction_ratio": Variable(
            "sway-reduction ratio: RMS sway over the unassisted RMS sway",
            "1",
            "RMS sway / unassisted RMS sway",
            "",
        ),
        "least_rms_on_edge": Variable(
            "1: the least RMS sway lies on the edge of the gain window", "1"
        ),
        "status": Variable(
            "stability status: 0 stable (measures computed), 1 unstable, 2 unverified",
            "1",
        ),
    }
)

#: Long names of variables that hold one coordinate of a curve in a gain plane;
#: ``{axis}`` is the gain's name, the units are the gain's.
_PER_AXIS = MappingProxyType(
    {
        "boundary": "closed-form boundary of the stable set, {axis}",
        "dsubdivision": "D-subdivision curves, {axis}",
        "line": "omega = 0 boundary: the line {axis} = const",
        "region": "stable set polygons, {axis}",
        "gain": "gain {axis}",
    }
)


def attrs(name: str, **extra: object) -> dict[str, object]:
    """CF attributes of registered variable ``name`` (plus ``extra``).

    Raises
    ------
    KeyError
        If ``name`` is not registered (a writer must not invent metadata).
    """
    try:
        var = VARIABLES[name]
    except KeyError:
        raise KeyError(f"variable {name!r} is not in the metadata registry") from None
    return {**var.attrs, **extra}


def axis_attrs(kind: str, axis: str) -> dict[str, str]:
    """Attributes of a curve coordinate along gain ``axis`` (e.g. ``boundary_x``).

    ``kind`` is one of ``boundary``, ``dsubdivision``, ``line``, ``region``,
    ``gain``; the units are those of the registered gain ``axis``.
    """
    return {
        "long_name": _PER_AXIS[kind].format(axis=axis),
        "units": VARIABLES[axis].units,
    }


def label(name: str) -> str:
    """The plot label of registered variable ``name`` (a plain name if unknown)."""
    var = VARIABLES.get(name)
    return var.label if var is not None else name
