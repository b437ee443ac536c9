# Tiny override of config/examples/activation.yaml for tests: 2 combinations, 2 panels.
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
sway_stats:
  resolution: 7
figures:
  formats: [png]
  dpi: 60
