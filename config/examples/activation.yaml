# Example study: the paper's body with a first-order muscle activation lag.
#
#     snakemake -j2 --configfile config/examples/activation.yaml
#
# The model `activation` (docs/model.md) puts a lag tau_a between the delayed
# reflex command and the muscle torque, tau_a T_m' = -T_m + S [Kpb_bar theta +
# Kdb_bar omega](t - tau_b); tau_a -> 0 is the paper's eq. 27. The study is the
# paper's Fig. 7 on this model: for every gain set P0-P3 (the paper's, from
# config/config.yaml) and every (tau_b, tau_e) of a 4 x 4 grid, the exact stable
# set of exoskeleton gains (Kpe, Kde) >= 0, its area, a certified margin map and
# the numerical health; then the Fig. 4/5 panels (the default panels of
# config/config.yaml) on this model, and the largest tolerable exoskeleton delay
# tau_e* of every gain set at four reflex delays. Results: results/areas.nc,
# results/tables/areas.csv, results/tables/health.csv, results/charts/,
# results/tau_e_max/, results/tables/tau_e_max.csv, results/design.nc,
# results/tables/design.csv, results/sway_stats.nc, results/tables/sway.csv,
# results/figures/ (fig4, fig5, fig6, fig7, tau_e_max, design, design_margin,
# sway_stats). Compare the tables with the default run's to see what the lag does
# to the stabilizing set, tau_e*, the best gains and the sway.
#
# This file is merged into config/config.yaml key by key: it only holds what it
# changes. About 7 CPU minutes, 4 minutes on two free cores (measured: see
# docs/model.md, "What the examples show").
model:
  name: activation
  parameters: {tau_a: 0.04}   # s: muscle activation time constant
area_map:
  gains: [P0, P1, P2, P3]     # names from reflex_gains: [Kpb_bar, Kdb_bar]
  tau_b: [0.1, 0.15, 0.2, 0.25]      # s
  tau_e: [0.055, 0.08, 0.1, 0.124]   # s
  resolution: 61              # margin-map points per gain axis
  chunk_size: 8               # combinations per job: 2 jobs per gain set
charts:
  resolution: 101             # points per axis of every Fig. 4/5 panel
tau_e_max:                    # largest tolerable exoskeleton delay tau_e* of the model
  gains: [P0, P1, P2, P3]
  tau_b: [0.1, 0.15, 0.2, 0.25]      # s
  scan_points: 50             # tau_e scanned on 50 points of [1 ms, 1 s] (20 ms apart)
# The sway statistics (docs/sway.md) on this model: for every Fig. 4/5 panel
# (those of config/config.yaml), maps over (Kpe, Kde) of the stationary sway
# under a white torque noise at the ankle (theta: the ankle angle), the
# unassisted reference and the least-RMS gains beside the fastest decay:
# results/sway_stats.nc, results/tables/sway.csv, results/figures/sway_stats.
sway_stats:
  resolution: 41              # points per gain axis of each map (about 40-70 CPU s)
# The nonlinear muscle model (eqs. 17-22) is the paper's body only: a study on
# another model must switch it off. Fig. 2, Fig. 3 and the paper's tables are
# not planned on this model (the run prints a NOTE saying so).
nonlinear:
  enabled: false
