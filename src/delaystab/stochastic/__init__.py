"""Stationary sway of stable linear balance models driven by noise.

The closed-loop transfer function from noise to an output
(:mod:`.transfer`), its spectral integrals with error estimates
(:mod:`.quadrature`), the posturography measures of Prieto et al. (1996)
(:mod:`.measures`), the stability gate over a batch (:mod:`.sway`), and the
time-domain check: an Euler–Maruyama simulation of the delay equation with
batch-means standard errors and Welch spectra (:mod:`.simulate`).
"""
