"""The baseline of the ``chart`` benchmark: a plain script of stacked ``eigvals``.

The rightmost Galerkin eigenvalue of the full matrix L (N = 14) at every point of
the 300 × 300 P0 chart (τ_b = 0.2 s, τ_e = 0.1 s; K_pe 0..1500, K_de 0..300),
by one stacked :func:`numpy.linalg.eigvals` per chunk, written with xarray. Time
it against the command (README, "Performance")::

    export OPENBLAS_NUM_THREADS=1
    time python tests/perf/plain_eigvals_chart.py plain.nc
    time python -m delaystab chart --tau-b 0.2 --kpb 2.13 --kdb 0.69 --tau-e 0.1 \\
        --kpe 0:1500:300 --kde 0:300:300 --out chart.nc
"""

import sys

import numpy as np
import xarray as xr

from delaystab.model.models import BodyConstants, assisted_model
from delaystab.spectrum.galerkin import galerkin_eigenvalues


def main(out: str) -> None:
    """Compute the baseline chart and write it to ``out``."""
    kpe = np.linspace(0, 1500, 300)
    kde = np.linspace(0, 300, 300)
    P, D = np.meshgrid(kpe, kde, indexing="ij")
    dde = assisted_model(2.13, 0.69, 0.2, P, D, 0.1, BodyConstants())
    alpha = galerkin_eigenvalues(dde, 14)[..., 0].real
    ds = xr.Dataset(
        {"spectral_abscissa": (("Kpe", "Kde"), alpha)}, coords={"Kpe": kpe, "Kde": kde}
    )
    ds.to_netcdf(out, engine="h5netcdf")
    print(f"{np.mean(alpha < 0):.4f} of the points stable")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "plain.nc")
