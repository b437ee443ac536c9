# A tiny configuration for tests: the whole DAG in well under a minute.
area_map:
  gains: [P0, P2]
  tau_b: [0.15, 0.2]
  tau_e: {start: 0.06, stop: 0.1, num: 2}
  resolution: 31
  chunk_size: 3
charts:
  resolution: 31
tau_e_max:
  gains: [P2]
  tau_b: [0.2]
figures:
  formats: [png, pdf]
  dpi: 80
nonlinear:
  horizon: 6
  sway:
    t_end: 3
    gain_resolution: 9
  basin:
    resolution: 3
    scan_points: 2
    tol: 0.01
    refine: 1
    step_check_points: 2
    chunk_size: 18
design:
  starts: 1
  rounds: 20
sway_stats:
  resolution: 11
