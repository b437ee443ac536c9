# Configuration of the delaystab workflow: the reproduction of Sharafi & Uchida
# (2023) and its extensions. Every key has the paper's value as its default.
#
# Override any subset of keys with your own file:
#     snakemake -j2 --configfile mine.yaml
# (targets, if any, go BEFORE --configfile: it takes several files). Your file is
# merged into this one key by key, so it only needs the keys it changes.
# Units: delays in s, reflex activation gains K̄pb in 1/rad and K̄db in s/rad,
# exoskeleton gains Kpe in N·m/rad and Kde in N·m·s/rad.

galerkin:
  modes: 14            # N, shifted Legendre modes per state (integer >= 2; paper: 14)

model:                 # the linear model studied (docs/model.md, "Your own model in
                       # the pipeline"); examples in config/examples/
  name: paper          # paper (eq. 27) | activation | double-pendulum
  parameters: {}       # named parameters, e.g. {tau_a: 0.04}; not tau_b or gains
  file: null           # or a model file, e.g. config/models/eq27.yaml, instead

constants:             # body of eqs. 19-27
  mass: 60             # m, kg
  length: 1.0          # l, ankle to centre of mass, m
  inertia: 60          # J, kg·m²
  gravity: 9.81        # g, m/s²
  torque_scale: 313.60 # T_θ^P(0) - T_θ^D(0), N·m per unit activation (eqs. 20, 22)

reflex_gains:          # name: [K̄pb, K̄db], activation gains of eq. 18 (Fig. 3b);
                       # for the double-pendulum model name: {K_P: 2x2, K_D: 2x2}
  P0: [2.13, 0.69]     # stable unassisted, largest margin
  P1: [1.8, 1.0]       # unstable unassisted
  P2: [3.5, 1.6]
  P3: [3.5, 0.4]

area_map:              # the Fig. 7 study: stable area in the (Kpe, Kde) plane
  gains: [P0, P1, P2, P3]                          # names from reflex_gains
  tau_b: {start: 0.075, stop: 0.256, num: 15}      # s; or a list, e.g. [0.1, 0.2]
  tau_e: {start: 0.055, stop: 0.124, num: 15}      # s; same
  window: first-quadrant   # first-quadrant (Kpe, Kde >= 0, as the paper) or plane
  resolution: 101          # margin-map points per gain axis (window adapted to the
                           # region found from the closed-form boundary)
  chunk_size: 75           # (tau_b, tau_e) combinations per job; see README
                           # "Running on a cluster" for choosing it
  health_modes_offset: 4   # health check: compare N with N + this at sample points

health:                # tolerances; exceeding one marks the combination unhealthy
  max_residual: 1.0e-6          # |Δ(λ)| at polished rightmost roots (1/s²)
  max_mode_disagreement: 1.0e-6 # |α_N - α_{N+4}| at sampled points (1/s)
  max_unverified_fraction: 0.0  # share of margin-map points whose spurious-root
                                # flag the argument principle did not clear
  max_area_disagreement: 0.02   # |grid area / exact area - 1|

charts:                # stability charts of Figs. 2-5 (shaded by Re λ_rightmost)
  resolution: 201      # points per axis
  fig2:                # PDA inverted pendulum, Sec. II-A (N·m units)
    Kab: 54            # N·m·s²/rad
    tau: 0.2           # s
    Kpb: [0, 3600]     # N·m/rad
    Kdb: [0, 700]      # N·m·s/rad
  fig3b:               # unassisted biomechanical model
    tau_b: 0.2
    Kpb: [0, 4]        # K̄pb, 1/rad
    Kdb: [0, 2]        # K̄db, s/rad
    points: [P0, P1, P2, P3]
  fig4:                # P0 assisted, three exoskeleton delays
    - {gains: P0, tau_b: 0.2, tau_e: 0.1}
    - {gains: P0, tau_b: 0.2, tau_e: 0.067}
    - {gains: P0, tau_b: 0.2, tau_e: 0.05}
  fig5:                # unstable reflex gains stabilized by the exoskeleton
    - {gains: P1, tau_b: 0.2, tau_e: 0.1}
    - {gains: P2, tau_b: 0.2, tau_e: 0.071}
    - {gains: P3, tau_b: 0.2, tau_e: 0.1}

tau_e_max:             # largest tolerable exoskeleton delay against tau_b
  gains: [P0, P1, P2, P3]
  tau_b: {start: 0.075, stop: 0.256, num: 15}
  scan_points: 100     # tau_e scanned on this many points of [1 ms, 1 s], then every
                       # change bisected to 1e-5 s; stabilizable intervals shorter
                       # than the scan step (10 ms) can be missed

design:                # exoskeleton design, computed by the area-map jobs
  enabled: true        # false: no design.nc / design.csv / design figures
  grid: 41             # starting map of the `design` command (points per axis); the
                       # pipeline starts from the area map's margin map
  starts: 3            # local searches from this many local minima of the map
  rounds: 12           # largest number of rounds of each local pattern search
  tau_max: 1.0         # delay margins searched over (0, tau_max] s
  gain_max: 50.0       # gain margins searched over factors [0, gain_max]

figures:
  formats: [png, pdf]
  dpi: 150

limits:                # work the run may ask for, estimated before any job starts;
                       # raise a limit deliberately for a large study on a cluster
  max_combinations: 100000   # gain sets x tau_b x tau_e of the area map
  max_cpu_hours: 100         # estimated CPU time of the whole run
  max_job_memory_mb: 4000    # estimated memory of one job (MB)
  max_delay_ratio: 1000      # longer / shorter delay of one model
nonlinear:             # the nonlinear model of eqs. 17-22 in time (docs/nonlinear.md)
  enabled: true        # false: no nonlinear job (quick runs)
  velocity_model: linear   # linear (eq. 22) or ashby (eq. 21 as printed)
  gravity: linear      # linear (m g l theta, eq. 19) or sin (m g l sin theta)
  max_step: 0.005      # s; the step used divides every delay (and sway.dt_out)
  theta_fall: 0.14     # rad: fall angle = the range of the fits of eqs. 20 (8 deg)
  horizon: 30          # s: T of the recovery definition
  window: 2            # s: recovered = amplitude over the last window < theta0/2
  decision_margin: 1.0e-6  # rad: closer to a threshold than this is undecided
  sway:                # theta(t) after a held lean, every Fig. 4/5 panel
    theta0: 0.05       # rad
    t_end: 10          # s
    dt_out: 0.01       # s
    torque_limit: null # N m for the assisted case; null: none (the paper's)
    gain_resolution: 41  # assisted gains: the stable set's centroid (if inside it),
                         # else the most damped point of this grid
  basin:               # recovery-basin maps over (Kpe, Kde), every Fig. 5 panel
    resolution: 15     # points per gain axis over the panel's chart window
    torque_limits: [null, 20]  # N m; null: none
    scan_points: 7     # scan leans k theta_fall/7 (+ tol, reference_lean)
    tol: 1.0e-4        # rad: width of the final bracket
    refine: 3          # leans per bracket per round (1: bisection)
    reference_lean: 0.05   # rad: its outcome is reported
    step_check_points: 8   # per job: final brackets recomputed at half the step
    chunk_size: 450    # (torque limit, Kpe, Kde) points per job

sway_stats:            # stationary sway under torque noise (docs/sway.md)
  enabled: true        # false: no sway_stats.nc / sway.csv / sway_stats figure
  noise:
    intensity: 1.0     # sigma^2 of the white torque noise at the ankle, N^2 m^2 s
    tau: 0             # s: low-pass time constant of the noise; 0 is white
  output: theta        # theta (rad), com (m) or cop (m; band-limited if white)
  band: [0.15, 5.0]    # Hz: f50, f95, centroidal frequency, dispersion (Prieto 1996)
  resolution: 101      # points per gain axis over each panel's chart window
  panels: null         # null: every Fig. 4/5 panel; else [{gains, tau_b, tau_e}, ...]
