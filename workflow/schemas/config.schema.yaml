$schema: "https://json-schema.org/draft/2020-12/schema"
title: delaystab workflow configuration
description: >
  Configuration of the delaystab workflow (Sharafi & Uchida 2023 and its
  extensions). This schema is the one source of every default: Snakemake applies
  them (validate with set_default=True) before delaystab.workflow.config checks
  what a schema cannot express (ranges between keys, names that must exist).
  Units: delays in s, reflex activation gains Kpb_bar in 1/rad and Kdb_bar in
  s/rad, exoskeleton gains Kpe in N m/rad and Kde in N m s/rad.
type: object
additionalProperties: false
$defs:
  posnum:
    type: number
    exclusiveMinimum: 0
  delay:
    description: >
      A delay in s, from 1 ms to 2 s (0.2 s is 200 ms; reflex and exoskeleton
      delays of human balance lie well inside this range).
    type: number
    minimum: 0.001
    maximum: 2
  axis:
    description: >
      Values of an axis: {start, stop, num} (inclusive linspace) or a list of
      distinct numbers.
    oneOf:
      - type: object
        additionalProperties: false
        required: [start, stop, num]
        properties:
          start: {$ref: "#/$defs/delay", description: first value}
          stop: {$ref: "#/$defs/delay", description: last value (>= start)}
          num: {type: integer, minimum: 1, maximum: 10000, description: number of values}
      - type: array
        minItems: 1
        maxItems: 10000
        items: {$ref: "#/$defs/delay"}
  pair:
    type: array
    minItems: 2
    maxItems: 2
    items: {type: number, minimum: -1000000, maximum: 1000000}
  gains:
    description: >
      [Kpb_bar in 1/rad, Kdb_bar in s/rad], each in [-100, 100] (the paper's are
      below 4; larger ones make the closed-form boundary unboundedly costly).
    type: array
    minItems: 2
    maxItems: 2
    items: {type: number, minimum: -100, maximum: 100}
  joint_matrix:
    description: A 2x2 matrix (joint order ankle, hip), entries within +-10^5.
    type: array
    minItems: 2
    maxItems: 2
    items:
      type: array
      minItems: 2
      maxItems: 2
      items: {type: number, minimum: -100000, maximum: 100000}
  joint_gains:
    description: >
      Reflex gains of the double-pendulum model: K_P in N m/rad and K_D in
      N m s/rad, 2x2 (joint order ankle, hip).
    type: object
    additionalProperties: false
    required: [K_P, K_D]
    properties:
      K_P: {$ref: "#/$defs/joint_matrix"}
      K_D: {$ref: "#/$defs/joint_matrix"}
  reflex_set:
    description: >
      A gain set in the form its model needs: [Kpb_bar, Kdb_bar] (paper,
      activation) or {K_P, K_D} (double-pendulum).
    oneOf:
      - {$ref: "#/$defs/gains"}
      - {$ref: "#/$defs/joint_gains"}
  name:
    description: >
      A gain-set name: an ASCII letter, then ASCII letters, digits or
      underscores (it becomes part of file names and job wildcards).
    type: string
    pattern: "^[A-Za-z][A-Za-z0-9_]*$"
  names:
    type: array
    minItems: 1
    uniqueItems: true
    items: {$ref: "#/$defs/name"}
  panel:
    type: object
    additionalProperties: false
    required: [gains, tau_b, tau_e]
    properties:
      gains: {$ref: "#/$defs/name", description: name of a gain set in reflex_gains}
      tau_b: {$ref: "#/$defs/delay", description: reflex delay (s)}
      tau_e: {$ref: "#/$defs/delay", description: exoskeleton delay (s)}
  panels:
    type: array
    minItems: 1
    maxItems: 12
    items: {$ref: "#/$defs/panel"}
required: [reflex_gains]
properties:
  galerkin:
    description: The Galerkin projection (Sec. II-B).
    type: object
    additionalProperties: false
    default: {}
    properties:
      modes:
        description: N, shifted Legendre modes per state (the paper uses 14).
        type: integer
        minimum: 2
        maximum: 64
        default: 14
  model:
    description: >
      The linear model of the study (docs/model.md, "Your own model in the
      pipeline"): a built-in model by name with named parameters, or a model
      file. The paper's eq. 27 (name paper, no parameters) runs the scalar
      Galerkin path of the paper reproduction; every other model runs the
      vector-system path, which plans the area map (Fig. 7 study, areas,
      health, Figs. 6-7) and the Fig. 4/5 panels only.
    type: object
    additionalProperties: false
    default: {}
    properties:
      name:
        description: >
          A built-in model: paper (eq. 27), activation (a first-order muscle
          activation lag) or double-pendulum (ankle and hip).
        enum: [paper, activation, double-pendulum]
        default: paper
      parameters:
        description: >
          Named parameters of the model (docs/model.md), e.g. {tau_a: 0.04};
          matrices as lists of lists. tau_b and the reflex gains are not given
          here: they come from the study's tau_b axes and reflex_gains.
        type: object
        default: {}
      file:
        description: >
          A model file (YAML, docs/model.md "Model files"), path relative to
          the working directory, instead of name/parameters. Its reflex terms
          are its own (one implicit gain set named after the file's stem); the
          tau_b axes replace its single non-plane delay, the tau_e axes its
          plane delay.
        type: [string, "null"]
        default: null
  constants:
    description: Body of eqs. 19-27.
    type: object
    additionalProperties: false
    default: {}
    properties:
      mass: {$ref: "#/$defs/posnum", maximum: 10000, description: "m, kg (up to 10^4)", default: 60}
      length:
        $ref: "#/$defs/posnum"
        maximum: 100
        description: "l, ankle to centre of mass, m (up to 100)"
        default: 1.0
      inertia: {$ref: "#/$defs/posnum", maximum: 100000, description: "J, kg m2 (up to 10^5)", default: 60}
      gravity: {$ref: "#/$defs/posnum", maximum: 100, description: "g, m/s2 (up to 100)", default: 9.81}
      torque_scale:
        $ref: "#/$defs/posnum"
        maximum: 1000000
        description: >
          T_theta^P(0) - T_theta^D(0), N m per unit activation (eqs. 20, 22; up to
          10^6).
        default: 313.60
  reflex_gains:
    description: >
      Gain sets, name: [Kpb_bar, Kdb_bar] (activation gains of eq. 18; models
      paper and activation) or name: {K_P, K_D} (2x2 joint gain matrices of
      the double-pendulum model). A study uses the sets its keys name; each must
      have its model's form.
    type: object
    minProperties: 1
    propertyNames: {$ref: "#/$defs/name"}
    additionalProperties: {$ref: "#/$defs/reflex_set"}
  area_map:
    description: The Fig. 7 study, the stable area in the (Kpe, Kde) plane.
    type: object
    additionalProperties: false
    default: {}
    properties:
      gains:
        $ref: "#/$defs/names"
        description: Gain sets to study (names from reflex_gains).
        default: [P0, P1, P2, P3]
      tau_b:
        $ref: "#/$defs/axis"
        description: Reflex delays tau_b (s).
        default: {start: 0.075, stop: 0.256, num: 15}
      tau_e:
        $ref: "#/$defs/axis"
        description: Exoskeleton delays tau_e (s).
        default: {start: 0.055, stop: 0.124, num: 15}
      window:
        description: >
          first-quadrant (Kpe, Kde >= 0, as the paper) or plane (the whole gain
          plane).
        enum: [first-quadrant, plane]
        default: first-quadrant
      resolution:
        description: >
          Margin-map points per gain axis (on a window fitted to the stable set
          found from the closed-form boundary).
        type: integer
        minimum: 5
        maximum: 2001
        default: 101
      chunk_size:
        description: (tau_b, tau_e) combinations per job.
        type: integer
        minimum: 1
        maximum: 100000
        default: 75
      health_modes_offset:
        description: The health check compares N with N + this at sample points.
        type: integer
        minimum: 1
        maximum: 32
        default: 4
  health:
    description: Tolerances; exceeding one marks a combination unhealthy.
    type: object
    additionalProperties: false
    default: {}
    properties:
      max_residual:
        description: Largest |Delta(lambda)| at polished rightmost roots (1/s2).
        type: number
        minimum: 0
        default: 1.0e-6
      max_mode_disagreement:
        description: Largest |alpha_N - alpha_(N+offset)| at sampled points (1/s).
        type: number
        minimum: 0
        default: 1.0e-6
      max_unverified_fraction:
        description: >
          Largest share of margin-map points whose spurious-root flag the
          argument principle did not clear.
        type: number
        minimum: 0
        default: 0.0
      max_area_disagreement:
        description: Largest |grid area / exact area - 1|.
        type: number
        minimum: 0
        default: 0.02
  charts:
    description: Stability charts of Figs. 2-5 (shaded by Re lambda_rightmost).
    type: object
    additionalProperties: false
    default: {}
    properties:
      resolution:
        description: Chart points per axis.
        type: integer
        minimum: 5
        maximum: 2001
        default: 201
      fig2:
        description: PDA inverted pendulum, Sec. II-A (N m units).
        type: object
        additionalProperties: false
        default: {}
        properties:
          Kab: {type: number, description: "K_ab, N m s2/rad", default: 54}
          tau: {$ref: "#/$defs/delay", description: feedback delay (s), default: 0.2}
          Kpb:
            $ref: "#/$defs/pair"
            description: "[min, max] of K_pb, N m/rad (within +-10^6)"
            default: [0, 3600]
          Kdb:
            $ref: "#/$defs/pair"
            description: "[min, max] of K_db, N m s/rad (within +-10^6)"
            default: [0, 700]
      fig3b:
        description: Unassisted biomechanical model (eq. 23).
        type: object
        additionalProperties: false
        default: {}
        properties:
          tau_b: {$ref: "#/$defs/delay", description: reflex delay (s), default: 0.2}
          Kpb: {$ref: "#/$defs/gains", description: "[min, max] of Kpb_bar, 1/rad", default: [0, 4]}
          Kdb: {$ref: "#/$defs/gains", description: "[min, max] of Kdb_bar, s/rad", default: [0, 2]}
          points:
            description: Gain sets marked on the chart (names from reflex_gains).
            type: array
            uniqueItems: true
            items: {$ref: "#/$defs/name"}
            default: [P0, P1, P2, P3]
      fig4:
        $ref: "#/$defs/panels"
        description: Panels of Fig. 4 (P0 assisted at three exoskeleton delays).
        default:
          - {gains: P0, tau_b: 0.2, tau_e: 0.1}
          - {gains: P0, tau_b: 0.2, tau_e: 0.067}
          - {gains: P0, tau_b: 0.2, tau_e: 0.05}
      fig5:
        $ref: "#/$defs/panels"
        description: Panels of Fig. 5 (unstable reflex gains stabilized).
        default:
          - {gains: P1, tau_b: 0.2, tau_e: 0.1}
          - {gains: P2, tau_b: 0.2, tau_e: 0.071}
          - {gains: P3, tau_b: 0.2, tau_e: 0.1}
  tau_e_max:
    description: Largest tolerable exoskeleton delay against tau_b.
    type: object
    additionalProperties: false
    default: {}
    properties:
      gains:
        $ref: "#/$defs/names"
        description: Gain sets (names from reflex_gains).
        default: [P0, P1, P2, P3]
      tau_b:
        $ref: "#/$defs/axis"
        description: Reflex delays (s).
        default: {start: 0.075, stop: 0.256, num: 15}
      scan_points:
        description: >
          tau_e is scanned on this many points of [1 ms, 1 s], then every change
          bisected to 1e-5 s; stabilizable intervals shorter than the scan step
          can be missed.
        type: integer
        minimum: 10
        maximum: 2000
        default: 100
  design:
    description: >
      Exoskeleton design: per (gains, tau_b, tau_e) of the area map,
      the first-quadrant gains of smallest spectral abscissa, its kind and
      certificate, and the tau_e, tau_b and gain margins there; computed by the
      area-map jobs from their margin maps (so editing a key here reruns them).
      The design and margins commands take their defaults from here too.
    type: object
    additionalProperties: false
    default: {}
    properties:
      enabled:
        description: >
          Compute the design outputs (results/design.nc, tables/design.csv and
          their figures); false leaves the area-map jobs as they were.
        type: boolean
        default: true
      grid:
        description: >
          Points per gain axis of the starting margin map of the design command
          (the pipeline starts from the area map's own margin map instead).
        type: integer
        minimum: 5
        maximum: 1001
        default: 41
      starts:
        description: >-
          Local searches start from this many local minima of the map (run
          together); one start misses the global optimum in a few per cent of the
          default study's combinations, three in none of 120 sampled.
        type: integer
        minimum: 1
        maximum: 20
        default: 3
      rounds:
        description: >-
          Largest number of rounds of each local pattern search. The exact
          solves at a search's end finish it; over the 900 combinations of the
          default study 12 rounds give the optima of 15 (alpha* within 1e-9
          except 3: one higher by 6e-6, two lower), 10 or 8 end some searches
          in another basin.
        type: integer
        minimum: 1
        maximum: 1000
        default: 12
      tau_max:
        description: Delay margins are searched over (0, tau_max] (s).
        $ref: "#/$defs/posnum"
        default: 1.0
      gain_max:
        description: Gain margins are searched over factors [0, gain_max].
        $ref: "#/$defs/posnum"
        default: 50.0
  figures:
    description: Figure files.
    type: object
    additionalProperties: false
    default: {}
    properties:
      formats:
        description: File formats, each figure is written in all of them.
        type: array
        minItems: 1
        uniqueItems: true
        items: {enum: [png, pdf, svg]}
        default: [png, pdf]
      dpi:
        description: Resolution of raster output (dots per inch).
        type: integer
        minimum: 50
        maximum: 1200
        default: 150
  limits:
    description: >
      Work the run may ask for, estimated before any job starts; a config beyond a
      limit is refused with a message naming the keys that drive it. Raise a limit
      deliberately for a large study on a cluster.
    type: object
    additionalProperties: false
    default: {}
    properties:
      max_combinations:
        description: Largest number of (gain set, tau_b, tau_e) combinations of the area map.
        type: integer
        minimum: 1
        maximum: 100000000
        default: 100000
      max_cpu_hours:
        description: Largest estimated CPU time of the whole run (hours).
        type: number
        exclusiveMinimum: 0
        default: 100
      max_job_memory_mb:
        description: Largest estimated memory of one job (MB).
        type: number
        exclusiveMinimum: 0
        default: 4000
      max_delay_ratio:
        description: >
          Largest ratio of the longer to the shorter delay of one model (the
          closed-form boundary and the Galerkin basis must resolve both delays).
        type: number
        minimum: 1
        default: 1000
  nonlinear:
    description: >
      The nonlinear model of eqs. 17-22 in the time domain (docs/nonlinear.md):
      sway after a held lean for every Fig. 4/5 panel, and recovery-basin maps
      over (Kpe, Kde) for every Fig. 5 panel, with and without torque limits.
    type: object
    additionalProperties: false
    default: {}
    properties:
      enabled:
        description: Off-switch; false plans no nonlinear job (quick runs).
        type: boolean
        default: true
      velocity_model:
        description: >
          Torque-velocity factors: linear (eq. 22, the paper's) or ashby (eq. 21
          as printed, discontinuous at 16 and -5.7 rad/s).
        enum: [linear, ashby]
        default: linear
      gravity:
        description: Gravitational torque m g l theta (linear, eq. 19) or m g l sin(theta).
        enum: [linear, sin]
        default: linear
      max_step:
        description: >
          Largest integration step (s); the step used is the largest one <= this
          on which every delay (and the sway output step) is a whole number of
          steps. At least 1e-5 s: the error of the fourth-order method (about
          h^4) is far below double rounding there, and a 600 s horizon is
          already 6e7 steps.
        $ref: "#/$defs/posnum"
        minimum: 1.0e-5
        maximum: 0.05
        default: 0.005
      theta_fall:
        description: >
          Fall angle (rad); 0.14 rad = 8 degrees is the range over which eqs. 20
          were fitted.
        $ref: "#/$defs/posnum"
        maximum: 1.0
        default: 0.14
      horizon:
        description: Simulated time T of the recovery definition (s).
        $ref: "#/$defs/posnum"
        maximum: 600
        default: 30
      window:
        description: >
          Final window (s) over which the sway amplitude is measured; recovered
          means below half the initial lean there (and no fall).
        $ref: "#/$defs/posnum"
        default: 2
      decision_margin:
        description: >
          An outcome whose deciding quantity (peak lean against theta_fall,
          final amplitude against half the lean) is within this (rad) of its
          threshold is undecided.
        type: number
        minimum: 0
        default: 1.0e-6
      sway:
        description: Sway figures at the settings of every Fig. 4/5 panel.
        type: object
        additionalProperties: false
        default: {}
        properties:
          theta0:
            description: Held lean theta_0 (rad) released at t = 0.
            $ref: "#/$defs/posnum"
            default: 0.05
          t_end:
            description: Simulated time (s); the outcome uses the final window.
            $ref: "#/$defs/posnum"
            maximum: 600
            default: 10
          dt_out:
            description: Output step of the time series (s).
            $ref: "#/$defs/posnum"
            default: 0.01
          torque_limit:
            description: Exoskeleton torque limit of the assisted case (N m); null is none.
            type: [number, "null"]
            exclusiveMinimum: 0
            default: null
          gain_resolution:
            description: >
              The assisted case uses the centroid of the panel's first-quadrant
              stable set; where that lies outside the set, the most damped point
              of a grid of this many points per axis over the chart window.
            type: integer
            minimum: 2
            maximum: 401
            default: 41
      basin:
        description: Recovery-basin maps over (Kpe, Kde) for every Fig. 5 panel.
        type: object
        additionalProperties: false
        default: {}
        properties:
          resolution:
            description: Grid points per gain axis over the panel's chart window.
            type: integer
            minimum: 2
            maximum: 401
            default: 15
          torque_limits:
            description: Exoskeleton torque limits (N m) of the maps; null is none.
            type: array
            minItems: 1
            maxItems: 16
            uniqueItems: true
            items:
              type: [number, "null"]
              exclusiveMinimum: 0
            default: [null, 20]
          scan_points:
            description: >
              Scan leans k theta_fall / n, k = 1..n (plus tol and the reference
              lean) before the bracket of the first failure is refined.
            type: integer
            minimum: 1
            maximum: 100
            default: 7
          tol:
            description: Width (rad) of the final bracket of the basin.
            $ref: "#/$defs/posnum"
            default: 1.0e-4
          refine:
            description: >
              Leans tried inside every bracket per round (1 is bisection; more
              means fewer, larger batches).
            type: integer
            minimum: 1
            maximum: 64
            default: 3
          reference_lean:
            description: A scan lean whose outcome is reported (rad).
            $ref: "#/$defs/posnum"
            default: 0.05
          step_check_points:
            description: >
              Points per job whose final bracket is recomputed with half the
              step (0 skips the check).
            type: integer
            minimum: 0
            maximum: 10000
            default: 8
          chunk_size:
            description: (torque limit, Kpe, Kde) points per job.
            type: integer
            minimum: 1
            maximum: 1000000
            default: 450
  sway_stats:
    description: >
      Stationary sway under noise (docs/sway.md): for every panel, maps over
      (Kpe, Kde) of the RMS sway and mean velocity of the assisted model (eq. 27,
      or the study's model of the model section) driven by a torque noise at the
      ankle, the unassisted values as reference, NaN where
      unstable (results/sway_stats.nc), the sway-reduction figure and
      tables/sway.csv (least RMS sway beside the design's fastest decay). The
      sway-stats command takes its defaults from here too.
    type: object
    additionalProperties: false
    default: {}
    properties:
      enabled:
        description: Off-switch; false plans no sway-statistics job.
        type: boolean
        default: true
      noise:
        description: The torque noise at the ankle.
        type: object
        additionalProperties: false
        default: {}
        properties:
          intensity:
            description: >
              sigma^2 of the white noise, E[n(t) n(t+s)] = sigma^2 delta(s), in
              N2 m2 s (the measures scale with sigma; ratios do not depend on it).
            $ref: "#/$defs/posnum"
            maximum: 1.0e+6
            default: 1.0
          tau:
            description: >
              Time constant of the first-order low-pass that colours the noise (s);
              0 is white noise.
            type: number
            minimum: 0
            maximum: 10
            default: 0
      output:
        description: >
          The sway signal: theta (ankle angle, rad; on another model its output
          c_y), com (centre of mass l theta, m) or cop (centre of pressure
          l theta - J theta''/(m g), m; band-limited under white noise); com and
          cop only where the model defines them (docs/sway.md).
        enum: [theta, com, cop]
        default: theta
      band:
        description: >
          Analysis band [f_lo, f_hi] in Hz of f50, f95, the centroidal frequency
          and the frequency dispersion (Prieto et al. 1996: 0.15-5 Hz); f_hi also
          limits what diverges over the whole axis.
        type: array
        minItems: 2
        maxItems: 2
        items: {type: number, minimum: 0, maximum: 100}
        default: [0.15, 5.0]
      resolution:
        description: >
          Points per gain axis of each map, over the window of the panel's chart
          (the first-quadrant stable set's bounding box, padded).
        type: integer
        minimum: 5
        maximum: 401
        default: 101
      panels:
        description: >
          The (gains, tau_b, tau_e) of the maps; null is every Fig. 4 and Fig. 5
          panel of the charts section.
        oneOf:
          - type: "null"
          - $ref: "#/$defs/panels"
        default: null
