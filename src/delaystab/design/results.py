"""Frozen results of the design computations: optimal gains, margins, witnesses."""

from __future__ import annotations

from dataclasses import dataclass, field

__all__ = ["Interval", "Margins", "Optimum", "TolerantGains", "Verification"]


@dataclass(frozen=True)
class Verification:
    """What the argument principle says about a reported spectral abscissa α.

    Attributes
    ----------
    verified : bool
        The count of roots of the exact Δ right of α + 1e-6 is 0.
    margin : float or None
        The smallest δ tried (1e-6, 1e-5, …, 1e-2) with no root right of α + δ;
        ``None`` when no count decided.
    reason : str
        Why ``verified`` is false (empty when true).
    """

    verified: bool
    margin: float | None
    reason: str = ""


@dataclass(frozen=True)
class Optimum:
    """Exoskeleton gains of fastest decay (smallest spectral abscissa).

    Attributes
    ----------
    Kpe, Kde : float
        The gains in N·m/rad and N·m·s/rad.
    spectral_abscissa : float
        α at those gains (1/s): the largest real part of the exact roots found
        there by both Galerkin paths (Newton-polished), or of the solved multiple
        root when that is larger; never below what the engines find.
    kind : str
        What makes it optimal, e.g. ``"triple real root"``,
        ``"real root + complex pair"``, ``"double real root, edge K_de = 0"``.
    verification : Verification
        The argument-principle check of α.
    window : str
        ``"first-quadrant"`` or ``"plane"``.
    equations_residual : float
        Largest |residual| of the multiple-root equations the point solves
        (Δ, Δ′, … at the active roots, 1/s²); NaN for a point of the search.
    active_roots : tuple of complex
        The roots with real part α (Im ≥ 0), as solved.
    candidates : int
        How many candidate points were compared.
    """

    Kpe: float
    Kde: float
    spectral_abscissa: float
    kind: str
    verification: Verification
    window: str
    equations_residual: float = float("nan")
    active_roots: tuple[complex, ...] = field(default=())
    candidates: int = 0

    @property
    def verified(self) -> bool:
        return self.verification.verified

    @property
    def stable(self) -> bool:
        return self.spectral_abscissa < 0


@dataclass(frozen=True)
class Interval:
    """A stability interval (lower, upper) around a current value.

    ``None`` at an end means stability holds to the end of the searched range.
    """

    lower: float | None
    upper: float | None

    def as_dict(self) -> dict[str, float | None]:
        return {"lower": self.lower, "upper": self.upper}


@dataclass(frozen=True)
class Margins:
    """Delay and gain margins of one stable gain point.

    Attributes
    ----------
    tau_e, tau_b : Interval
        The delays (s) between which the model stays stable when that delay alone
        changes, searched over (0, ``tau_max``].
    gain : Interval
        Factors k with (k K_pe, k K_de) stable, searched over [0, ``gain_max``].
    tau_max, gain_max : float
        The searched ranges.
    tau_b_undefined : str
        Why the τ_b margin is not defined (its ends are then NaN): a vector
        system with several distinct non-plane delays. Empty when defined.
    """

    tau_e: Interval
    tau_b: Interval
    gain: Interval
    tau_max: float
    gain_max: float
    tau_b_undefined: str = ""

    def as_dict(self) -> dict[str, dict[str, float | None]]:
        return {
            "tau_e": self.tau_e.as_dict(),
            "tau_b": self.tau_b.as_dict(),
            "gain": self.gain.as_dict(),
        }


@dataclass(frozen=True)
class TolerantGains:
    """The gains that tolerate the largest exoskeleton delay (witness of τ_e*).

    Attributes
    ----------
    Kpe, Kde : float
        A first-quadrant gain point stable just below τ_e* (where the stable set
        shrinks to a point as τ_e grows to τ_e*).
    tau_e_max : float
        τ_e* (s), from :func:`delaystab.geometry.tau_e_max`.
    tau_e_upper : float or None
        The exact upper τ_e margin at those gains (s): where they stop being
        stable; ≈ τ_e* (within the witness's distance to the vanishing point).
    tau_e_at : float
        The delay at which the witness was taken (s).
    """

    Kpe: float
    Kde: float
    tau_e_max: float
    tau_e_upper: float | None
    tau_e_at: float
