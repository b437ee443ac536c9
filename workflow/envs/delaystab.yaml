# Software environment of every rule, for `snakemake --sdm conda`. Without it the
# rules run in the environment Snakemake runs in (the project's .venv).
channels:
  - conda-forge
dependencies:
  - python=3.11
  - numpy>=1.26,<3
  - scipy>=1.11,<2
  - h5py>=3.10,<4
  - xarray>=2024.1
  - h5netcdf>=1.3,<2
  - matplotlib>=3.8,<4
  - shapely>=2.0,<3
  - contourpy>=1.2
  - threadpoolctl>=3
  - numba>=0.60
  - pip
  - pip:
      - -e ../..
