# Example study: a two-segment body (legs and head-arms-trunk, ankle and hip)
# with an ankle exoskeleton.
#
#     snakemake -j2 --configfile config/examples/double-pendulum.yaml
#
# The model `double-pendulum` (docs/model.md): segments from body mass and height
# (Winter 2009, Table 4.1; defaults 60 kg, 1.75 m), joint reflexes K_P phi + K_D
# phi' at delay tau_b with 2 x 2 gain matrices (joint order ankle, hip), and the
# exoskeleton (Kpe, Kde) at the ankle at delay tau_e. Two reflex gain sets:
#
# * coupled: the model's default gains (full matrices). The reflexes alone hold
#   the body for tau_b = 0.1 and 0.12 s and cannot from 0.14 s on (docs/model.md,
#   "The default gains").
# * diagonal: the best decentralized gains (one PD per joint) of a search at
#   tau_b = 0.1 s; the reflexes alone cannot hold the body (spectral abscissa
#   +1.23 1/s there).
#
# The area map asks for every (tau_b, tau_e): which ankle-exoskeleton gains
# (Kpe, Kde) >= 0 make the body stable, and how large that set is (0: the
# exoskeleton cannot rescue it). tau_e* is, per gain set and tau_b, the largest
# exoskeleton delay such that some (Kpe, Kde) >= 0 holds the body at every
# delay up to it. Results: results/areas.nc, results/tables/areas.csv,
# results/tau_e_max/, results/tables/tau_e_max.csv, results/design.nc,
# results/tables/design.csv (the gains of fastest decay and their margins),
# results/sway_stats.nc, results/tables/sway.csv, results/figures/ (fig4, fig5:
# the panels below; fig6, fig7, tau_e_max, design, design_margin, sway_stats).
# About 5 CPU minutes, 3 minutes on two free cores (measured: see docs/model.md).
#
# This file is merged into config/config.yaml key by key: it only holds what it
# changes (reflex_gains P0-P3 of that file stay defined but are not used).
model:
  name: double-pendulum
  parameters: {body_mass: 60, height: 1.75}   # kg, m (the defaults, shown)
reflex_gains:
  coupled:                                  # N m/rad and N m s/rad
    K_P: [[834.4, 154.3], [160.0, 137.8]]
    K_D: [[140.0, 31.0], [42.0, 26.0]]
  diagonal:
    K_P: [[514.58, 0], [0, 173.43]]
    K_D: [[250.55, 0], [0, 0.13]]
area_map:
  gains: [coupled, diagonal]
  tau_b: {start: 0.08, stop: 0.16, num: 5}   # s
  tau_e: {start: 0.05, stop: 0.15, num: 5}   # s
  resolution: 61
  chunk_size: 13              # 2 jobs per gain set
charts:
  resolution: 101
  fig4:                       # reflexes that hold the body, assisted
    - {gains: coupled, tau_b: 0.1, tau_e: 0.1}
  fig5:                       # reflexes that cannot: does the exoskeleton rescue?
    - {gains: coupled, tau_b: 0.14, tau_e: 0.05}
    - {gains: coupled, tau_b: 0.14, tau_e: 0.1}
    - {gains: diagonal, tau_b: 0.08, tau_e: 0.05}
tau_e_max:                    # largest tolerable ankle-exoskeleton delay tau_e*
  gains: [coupled, diagonal]
  tau_b: {start: 0.08, stop: 0.16, num: 5}   # s
  scan_points: 50             # tau_e scanned on 50 points of [1 ms, 1 s] (20 ms apart)
# The sway statistics (docs/sway.md) on this model: for every panel above, maps
# over (Kpe, Kde) of the stationary sway under a white torque noise at the ankle
# (theta: the ankle angle), the unassisted reference and the least-RMS gains
# beside the fastest decay: results/sway_stats.nc, results/tables/sway.csv,
# results/figures/sway_stats.
sway_stats:
  resolution: 41              # points per gain axis of each map (about 40-70 CPU s)
# The nonlinear muscle model (eqs. 17-22) is the paper's body only: a study on
# another model must switch it off. Fig. 2, Fig. 3 and the paper's tables are
# not planned on this model (the run prints a NOTE saying so).
nonlinear:
  enabled: false
