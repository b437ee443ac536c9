# Tiny override of config/examples/double-pendulum.yaml for tests.
area_map:
  tau_b: [0.14]
  tau_e: [0.05]
  resolution: 31
  chunk_size: 1
charts:
  resolution: 11
  fig4: [{gains: coupled, tau_b: 0.1, tau_e: 0.1}]
  fig5: [{gains: coupled, tau_b: 0.14, tau_e: 0.05}]
tau_e_max:
  gains: [coupled]
  tau_b: [0.14]
  scan_points: 20
sway_stats:
  resolution: 7
figures:
  formats: [png]
  dpi: 60
