"""The time-domain check: Euler–Maruyama simulation of the noisy scalar DDE.

.. math::

    d\\theta = \\dot\\theta\\,dt,\\qquad
    d\\dot\\theta = \\Bigl(c_0\\theta + c_1\\dot\\theta - \\sum_k
        [P_k\\theta + D_k\\dot\\theta](t-\\tau_k) + b\\,n\\Bigr)dt,

with white noise :math:`n\\,dt = \\sigma\\,dW` (then the noise enters the velocity
step as :math:`b\\sigma\\sqrt h\\,\\xi`), or coloured noise
:math:`\\tau_n\\,dn = -n\\,dt + \\sigma\\,dW`. The step :math:`h` divides every
delay (the delayed states are stored states, no interpolation); the history is
zero; replicates run side by side. After a burn-in, each replicate's record is
cut into batches; the batch means of :math:`y^2`, :math:`\\dot y^2`, :math:`|y|`,
:math:`|\\dot y|` give the estimates and their standard errors (batch means,
Law & Kelton; replicates are independent, so all batches pool). The record is
also what :func:`welch_psd` turns into a one-sided spectrum the way
posturography code does from recordings (:func:`scipy.signal.welch`, Hann
windows, half overlap, mean removed).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..model.dde import LinearDDE

__all__ = [
    "MAX_DURATION",
    "BatchEstimate",
    "SimulatedOutput",
    "SimulatedSway",
    "batch_means",
    "rms_estimate",
    "simulate_sway",
    "simulate_system",
    "step_dividing",
    "welch_psd",
]

#: Longest simulated duration accepted, s.
MAX_DURATION = 3600.0
#: Tolerance on "the step divides the delay".
_DIVIDES = 1e-9


def step_dividing(delays, max_step: float) -> float:
    """The largest :math:`h \\le` ``max_step`` with every delay an integer multiple.

    Tried: :math:`h = \\tau_0/n`, :math:`n = \\lceil\\tau_0/h_{max}\\rceil, \\dots`
    (up to 1000 refinements); a clear error if none divides all delays.
    """
    taus = [float(t) for t in delays]
    n0 = max(1, math.ceil(taus[0] / max_step - 1e-12))
    for n in range(n0, n0 + 1000):
        h = taus[0] / n
        if all(abs(t / h - round(t / h)) <= _DIVIDES * max(1.0, t / h) for t in taus):
            return h
    raise ValueError(
        f"no step <= {max_step:g} s divides the delays {taus} s; give the delays on "
        "a coarser grid (whole milliseconds)"
    )


def _kernel():
    """The compiled step loop (numba, imported on first use)."""
    from numba import njit

    @njit(cache=True)
    def run(c0, c1, P, D, lags, b, h, tau_n, xi, sigma, stride, out_y, out_v, out_a,
            ring_th, ring_om, state, start):  # fmt: skip
        L = ring_th.shape[0]
        R = xi.shape[1]
        sqh = math.sqrt(h)
        K = lags.shape[0]
        for i in range(xi.shape[0]):
            pos = int(state[0, 0]) % L
            for r in range(R):
                th = ring_th[pos, r]
                om = ring_om[pos, r]
                acc = c0 * th + c1 * om
                for k in range(K):
                    j = (pos - lags[k]) % L
                    acc -= P[k] * ring_th[j, r] + D[k] * ring_om[j, r]
                if tau_n > 0:
                    n = state[1, r]
                    acc += b * n
                    state[1, r] = n + (-n * h + sigma * sqh * xi[i, r]) / tau_n
                    dom = acc * h
                else:
                    dom = acc * h + b * sigma * sqh * xi[i, r]
                step = start + i
                if step % stride == 0:
                    o = step // stride
                    if o < out_y.shape[0]:
                        out_y[o, r] = th
                        out_v[o, r] = om
                        out_a[o, r] = acc
                nxt = (pos + 1) % L
                ring_th[nxt, r] = th + h * om
                ring_om[nxt, r] = om + dom
            state[0, 0] = (pos + 1) % L

    return run


@dataclass(frozen=True)
class BatchEstimate:
    """A mean over a stationary record and its batch-means standard error."""

    value: float
    stderr: float


@dataclass(frozen=True, eq=False)
class SimulatedSway:
    """Recorded traces of the simulation and their estimates.

    Attributes
    ----------
    theta, rate, acceleration : ndarray, ``(samples, replicates)``
        θ (rad), θ̇ (rad/s) and the right-hand side without the white-noise
        impulse (rad/s², equal to θ̈ for coloured noise), after burn-in.
    dt : float
        Sample interval of the record, s.
    step : float
        Integration step, s.
    """

    theta: np.ndarray
    rate: np.ndarray
    acceleration: np.ndarray
    dt: float
    step: float


def _check_run(
    duration: float, burn_in: float, replicates: int, intensity: float, noise_tau: float
) -> None:
    """The run options of both simulators, each refused with its range."""
    if not (0 < duration <= MAX_DURATION):
        raise ValueError(
            f"duration must be in (0, {MAX_DURATION:g}] s, got {duration!r}"
        )
    if not (0 <= burn_in <= MAX_DURATION):
        raise ValueError(f"burn_in must be in [0, {MAX_DURATION:g}] s, got {burn_in!r}")
    if not 1 <= replicates <= 64:
        raise ValueError(f"replicates must be in 1..64, got {replicates!r}")
    if not (np.isfinite(intensity) and intensity > 0):
        raise ValueError(f"noise intensity must be > 0 and finite, got {intensity!r}")
    if not (np.isfinite(noise_tau) and noise_tau >= 0):
        raise ValueError(f"noise_tau must be >= 0 s and finite, got {noise_tau!r}")


def simulate_sway(
    dde: LinearDDE,
    *,
    noise_gain: float,
    intensity: float = 1.0,
    noise_tau: float = 0.0,
    duration: float = 600.0,
    burn_in: float = 20.0,
    replicates: int = 4,
    max_step: float = 1e-3,
    sample_interval: float = 0.01,
    seed: int = 0,
) -> SimulatedSway:
    """Euler–Maruyama runs of one scalar DDE (``dde.shape == ()``) driven by noise.

    Parameters
    ----------
    dde : LinearDDE
        One retarded equation.
    noise_gain, intensity, noise_tau
        :math:`b`, :math:`\\sigma^2` and :math:`\\tau_n` (0: white) as in
        :class:`~delaystab.stochastic.transfer.ScalarTransfer`.
    duration : float
        Recorded time per replicate after the burn-in, s (at most
        :data:`MAX_DURATION`).
    burn_in : float
        Discarded start, s.
    replicates : int
        Independent runs side by side.
    max_step : float
        Largest integration step; the step used divides every delay.
    sample_interval : float
        Interval of the record (a multiple of the step is used), s.
    seed : int
        Seed of :func:`numpy.random.default_rng`.
    """
    if dde.shape != ():
        raise ValueError(f"simulate_sway takes one equation, got a batch {dde.shape}")
    if np.any(dde.A != 0):
        raise ValueError("model: the simulation needs a retarded equation (A_k = 0)")
    _check_run(duration, burn_in, replicates, intensity, noise_tau)
    h = step_dividing(dde.delays, max_step)
    lags = np.array([round(t / h) for t in dde.delays], dtype=np.int64)
    stride = max(1, round(sample_interval / h))
    n_burn = math.ceil(burn_in / h / stride) * stride
    n_total = n_burn + math.ceil(duration / h / stride) * stride
    n_out = n_total // stride
    out = np.zeros((3, n_out, replicates))
    ring = np.zeros((2, int(lags.max()) + 1, replicates))
    state = np.zeros((2, replicates))
    run = _kernel()
    rng = np.random.default_rng(seed)
    chunk = 50_000
    P = np.ascontiguousarray(dde.P, float)
    D = np.ascontiguousarray(dde.D, float)
    for start in range(0, n_total, chunk):
        xi = rng.standard_normal((min(chunk, n_total - start), replicates))
        run(float(dde.c0), float(dde.c1), P, D, lags, float(noise_gain), h,
            float(noise_tau), xi, math.sqrt(intensity), stride, out[0], out[1],
            out[2], ring[0], ring[1], state, start)  # fmt: skip
    skip = n_burn // stride
    return SimulatedSway(out[0, skip:], out[1, skip:], out[2, skip:], h * stride, h)


def batch_means(values: np.ndarray, batches: int = 20) -> BatchEstimate:
    """Mean of a stationary record ``(samples, replicates)`` and its standard error.

    Each replicate is cut into ``batches`` equal batches; the standard error is
    the standard deviation of all batch means over the square root of their
    number.
    """
    v = np.asarray(values, float)
    if v.ndim == 1:
        v = v[:, None]
    n = v.shape[0] // batches
    if n < 1:
        raise ValueError(f"a record of {v.shape[0]} samples has fewer than {batches}")
    means = v[: n * batches].reshape(batches, n, v.shape[1]).mean(axis=1).ravel()
    return BatchEstimate(
        float(means.mean()), float(means.std(ddof=1) / math.sqrt(means.size))
    )


def rms_estimate(values: np.ndarray, batches: int = 20) -> BatchEstimate:
    """:math:`\\sqrt{E[y^2]}` (the process has zero mean) with its standard error.

    Delta method: :math:`\\mathrm{SE}(\\sigma) = \\mathrm{SE}(\\sigma^2)/(2\\sigma)`.
    """
    m = batch_means(np.asarray(values) ** 2, batches)
    s = math.sqrt(m.value)
    return BatchEstimate(s, m.stderr / (2 * s))


def welch_psd(
    values: np.ndarray, dt: float, segment: float = 20.0
) -> tuple[np.ndarray, np.ndarray]:
    """One-sided PSD of each replicate (columns) by Welch's method.

    Hann windows of ``segment`` seconds, half overlap, mean removed, density
    scaling (units²/Hz): :func:`scipy.signal.welch` as posturography code applies
    it to a recording. Returns the frequencies (Hz) and the spectra
    ``(frequencies, replicates)``.
    """
    from scipy.signal import welch

    nper = max(8, round(segment / dt))
    f, p = welch(np.asarray(values, float), fs=1.0 / dt, nperseg=nper, axis=0,
                 detrend="constant")  # fmt: skip
    return f, p


def _system_kernel():
    """The compiled step loop of a vector system (numba, imported on first use)."""
    from numba import njit

    @njit(cache=True)
    def run(F0, Fk, lags, g, c, h, tau_n, xi, sigma, stride, out_y, out_v, ring,
            noise, pos0, start):  # fmt: skip
        L = ring.shape[0]
        n = ring.shape[1]
        R = xi.shape[1]
        K = lags.shape[0]
        sqh = math.sqrt(h)
        acc = np.empty(n)
        pos = pos0
        for i in range(xi.shape[0]):
            nxt = (pos + 1) % L
            step = start + i
            o = step // stride
            record = step % stride == 0 and o < out_y.shape[0]
            for r in range(R):
                for a in range(n):
                    s = 0.0
                    for b in range(n):
                        s += F0[a, b] * ring[pos, b, r]
                    for k in range(K):
                        j = (pos - lags[k]) % L
                        for b in range(n):
                            s += Fk[k, a, b] * ring[j, b, r]
                    acc[a] = s
                if tau_n > 0:
                    nz = noise[r]
                    for a in range(n):
                        acc[a] += g[a] * nz
                    noise[r] = nz + (-nz * h + sigma * sqh * xi[i, r]) / tau_n
                    kick = 0.0
                else:
                    kick = sigma * sqh * xi[i, r]
                if record:
                    y = 0.0
                    v = 0.0
                    for a in range(n):
                        y += c[a] * ring[pos, a, r]
                        v += c[a] * acc[a]
                    out_y[o, r] = y
                    out_v[o, r] = v
                for a in range(n):
                    ring[nxt, a, r] = ring[pos, a, r] + h * acc[a] + g[a] * kick
            pos = nxt
        return pos

    return run


@dataclass(frozen=True, eq=False)
class SimulatedOutput:
    """Recorded output of :func:`simulate_system`.

    Attributes
    ----------
    output, rate : ndarray, ``(samples, replicates)``
        :math:`y = c_y^\\mathsf{T}x` and :math:`c_y^\\mathsf{T}E^{-1}f(x)`, the
        rate without the white-noise impulse (equal to :math:`\\dot y` where
        :math:`c_y^\\mathsf{T}E^{-1}b_n = 0` or the noise is coloured), after
        burn-in.
    dt, step : float
        Sample interval of the record and integration step, s.
    """

    output: np.ndarray
    rate: np.ndarray
    dt: float
    step: float


def simulate_system(
    system,
    noise_b,
    output_c,
    *,
    intensity: float = 1.0,
    noise_tau: float = 0.0,
    duration: float = 600.0,
    burn_in: float = 20.0,
    replicates: int = 4,
    max_step: float = 1e-3,
    sample_interval: float = 0.01,
    seed: int = 0,
) -> SimulatedOutput:
    """Euler–Maruyama runs of one retarded vector system driven by noise.

    .. math::

        dx = E^{-1}\\Bigl(A_0x + \\sum_k A_k x(t-\\tau_k) - K x(t-\\tau_p)\\Bigr)dt
            + E^{-1}b_n\\,\\sigma\\,dW

    (white noise; coloured: :math:`+E^{-1}b_n n\\,dt` with
    :math:`\\tau_n\\,dn = -n\\,dt + \\sigma\\,dW`), :math:`K` the gain plane's
    matrix, zero history, the step dividing every delay, replicates side by side.
    Options as :func:`simulate_sway`; ``system`` is one
    :class:`~delaystab.model.system.DelaySystem` (batch shape ``()``) without
    neutral terms.
    """
    if system.shape != ():
        raise ValueError(
            f"simulate_system takes one system, got a batch {system.shape}"
        )
    if system.is_neutral:
        raise ValueError("model: the simulation needs a retarded system (no B)")
    _check_run(duration, burn_in, replicates, intensity, noise_tau)
    E = system.E
    mats = [np.asarray(system.A[k]) for k in range(len(system.delays))]
    taus = list(system.delays)
    if system.plane is not None:
        mats.append(-system.plane_matrix())
        taus.append(system.plane.tau)
    positive = [t for t in taus if t > 0]
    h = step_dividing(positive, max_step) if positive else max_step
    lags = np.array([round(t / h) for t in taus], dtype=np.int64)
    F0 = np.linalg.solve(E, system.A0)
    Fk = (
        np.stack([np.linalg.solve(E, m) for m in mats])
        if mats
        else np.zeros((0, system.n, system.n))
    )
    g = np.linalg.solve(E, np.asarray(noise_b, float))
    c = np.asarray(output_c, float)
    stride = max(1, round(sample_interval / h))
    n_burn = math.ceil(burn_in / h / stride) * stride
    n_total = n_burn + math.ceil(duration / h / stride) * stride
    n_out = n_total // stride
    out = np.zeros((2, n_out, replicates))
    ring = np.zeros((int(lags.max(initial=0)) + 1, system.n, replicates))
    noise = np.zeros(replicates)
    run = _system_kernel()
    rng = np.random.default_rng(seed)
    chunk = 50_000
    pos = 0
    for start in range(0, n_total, chunk):
        xi = rng.standard_normal((min(chunk, n_total - start), replicates))
        pos = run(np.ascontiguousarray(F0), np.ascontiguousarray(Fk), lags, g, c, h,
                  float(noise_tau), xi, math.sqrt(intensity), stride, out[0], out[1],
                  ring, noise, pos, start)  # fmt: skip
    skip = n_burn // stride
    return SimulatedOutput(out[0, skip:], out[1, skip:], h * stride, h)
