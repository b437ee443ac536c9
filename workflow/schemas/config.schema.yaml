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
  axis:
    description: >
      Values of an axis: {start, stop, num} (inclusive linspace) or a list of
      distinct numbers.
    oneOf:
      - type: object
        additionalProperties: false
        required: [start, stop, num]
        properties:
          start: {$ref: "#/$defs/posnum", description: first value}
          stop: {$ref: "#/$defs/posnum", description: last value (>= start)}
          num: {type: integer, minimum: 1, maximum: 10000, description: number of values}
      - type: array
        minItems: 1
        maxItems: 10000
        items: {$ref: "#/$defs/posnum"}
  pair:
    type: array
    minItems: 2
    maxItems: 2
    items: {type: number}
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
      tau_b: {$ref: "#/$defs/posnum", description: reflex delay (s)}
      tau_e: {$ref: "#/$defs/posnum", description: exoskeleton delay (s)}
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
  constants:
    description: Body of eqs. 19-27.
    type: object
    additionalProperties: false
    default: {}
    properties:
      mass: {$ref: "#/$defs/posnum", description: "m, kg", default: 60}
      length: {$ref: "#/$defs/posnum", description: "l, ankle to centre of mass, m", default: 1.0}
      inertia: {$ref: "#/$defs/posnum", description: "J, kg m2", default: 60}
      gravity: {$ref: "#/$defs/posnum", description: "g, m/s2", default: 9.81}
      torque_scale:
        $ref: "#/$defs/posnum"
        description: T_theta^P(0) - T_theta^D(0), N m per unit activation (eqs. 20, 22).
        default: 313.60
  reflex_gains:
    description: "Gain sets name: [Kpb_bar, Kdb_bar], activation gains of eq. 18."
    type: object
    minProperties: 1
    propertyNames: {$ref: "#/$defs/name"}
    additionalProperties:
      $ref: "#/$defs/pair"
      description: "[Kpb_bar in 1/rad, Kdb_bar in s/rad]"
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
          tau: {$ref: "#/$defs/posnum", description: feedback delay (s), default: 0.2}
          Kpb: {$ref: "#/$defs/pair", description: "[min, max] of K_pb, N m/rad", default: [0, 3600]}
          Kdb: {$ref: "#/$defs/pair", description: "[min, max] of K_db, N m s/rad", default: [0, 700]}
      fig3b:
        description: Unassisted biomechanical model (eq. 23).
        type: object
        additionalProperties: false
        default: {}
        properties:
          tau_b: {$ref: "#/$defs/posnum", description: reflex delay (s), default: 0.2}
          Kpb: {$ref: "#/$defs/pair", description: "[min, max] of Kpb_bar, 1/rad", default: [0, 4]}
          Kdb: {$ref: "#/$defs/pair", description: "[min, max] of Kdb_bar, s/rad", default: [0, 2]}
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
        maximum: 100000
        default: 100
  design:
    description: >
      Exoskeleton design (issue 11): per (gains, tau_b, tau_e) of the area map,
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
        description: Local searches start from this many local minima of the map.
        type: integer
        minimum: 1
        maximum: 20
        default: 1
      rounds:
        description: Largest number of rounds of each local pattern search.
        type: integer
        minimum: 1
        maximum: 1000
        default: 15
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
