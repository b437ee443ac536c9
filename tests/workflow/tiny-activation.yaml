# Tiny override of config/examples/activation.yaml for tests: 2 combinations, 2 panels,
# one tau_e* search.
area_map:
  gains: [P0, P1]
  tau_b: [0.2]
  tau_e: [0.1]
  resolution: 31
  chunk_size: 1
charts:
  resolution: 11
  fig4: [{gains: P0, tau_b: 0.2, tau_e: 0.1}]
  fig5: [{gains: P1, tau_b: 0.2, tau_e: 0.1}]
tau_e_max:
  gains: [P3]
  tau_b: [0.2]
  scan_points: 20
sway_stats:
  resolution: 7
figures:
  formats: [png]
  dpi: 60
