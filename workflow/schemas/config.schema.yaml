$schema: "https://json-schema.org/draft/2020-12/schema"
description: >
  Configuration of the delaystab workflow. Types and structure only; the checks a
  schema cannot express (ranges between keys, names that must exist) are in
  delaystab.config.check_config, which runs first with clearer messages.
type: object
additionalProperties: false
definitions:
  number: {type: number}
  posnum: {type: number, exclusiveMinimum: 0}
  axis:
    oneOf:
      - type: object
        additionalProperties: false
        required: [start, stop, num]
        properties:
          start: {$ref: "#/definitions/posnum"}
          stop: {$ref: "#/definitions/posnum"}
          num: {type: integer, minimum: 1, maximum: 10000}
      - type: array
        minItems: 1
        maxItems: 10000
        items: {$ref: "#/definitions/posnum"}
  pair:
    type: array
    minItems: 2
    maxItems: 2
    items: {type: number}
  panel:
    type: object
    additionalProperties: false
    required: [gains, tau_b, tau_e]
    properties:
      gains: {type: string}
      tau_b: {$ref: "#/definitions/posnum"}
      tau_e: {$ref: "#/definitions/posnum"}
required: [galerkin, constants, reflex_gains, area_map]
properties:
  galerkin:
    type: object
    additionalProperties: false
    properties:
      modes: {type: integer, minimum: 2, maximum: 64, default: 14}
  constants:
    type: object
    additionalProperties: false
    properties:
      mass: {$ref: "#/definitions/posnum", default: 60}
      length: {$ref: "#/definitions/posnum", default: 1.0}
      inertia: {$ref: "#/definitions/posnum", default: 60}
      gravity: {$ref: "#/definitions/posnum", default: 9.81}
      torque_scale: {$ref: "#/definitions/posnum", default: 313.60}
  reflex_gains:
    type: object
    minProperties: 1
    additionalProperties: {$ref: "#/definitions/pair"}
  area_map:
    type: object
    additionalProperties: false
    required: [gains, tau_b, tau_e]
    properties:
      gains: {type: array, minItems: 1, items: {type: string}}
      tau_b: {$ref: "#/definitions/axis"}
      tau_e: {$ref: "#/definitions/axis"}
      window: {enum: [first-quadrant, plane], default: first-quadrant}
      resolution: {type: integer, minimum: 5, maximum: 2001, default: 101}
      chunk_size: {type: integer, minimum: 1, maximum: 100000, default: 75}
      health_modes_offset: {type: integer, minimum: 1, maximum: 32, default: 4}
  health:
    type: object
    additionalProperties: false
    properties:
      max_residual: {type: number, minimum: 0, default: 1.0e-6}
      max_mode_disagreement: {type: number, minimum: 0, default: 1.0e-6}
      max_unverified_fraction: {type: number, minimum: 0, default: 0.0}
      max_area_disagreement: {type: number, minimum: 0, default: 0.02}
  charts:
    type: object
    additionalProperties: false
    properties:
      resolution: {type: integer, minimum: 5, maximum: 2001, default: 201}
      fig2:
        type: object
        additionalProperties: false
        properties:
          Kab: {type: number, default: 54}
          tau: {$ref: "#/definitions/posnum", default: 0.2}
          Kpb: {$ref: "#/definitions/pair"}
          Kdb: {$ref: "#/definitions/pair"}
      fig3b:
        type: object
        additionalProperties: false
        properties:
          tau_b: {$ref: "#/definitions/posnum", default: 0.2}
          Kpb: {$ref: "#/definitions/pair"}
          Kdb: {$ref: "#/definitions/pair"}
          points: {type: array, items: {type: string}}
      fig4: {type: array, items: {$ref: "#/definitions/panel"}}
      fig5: {type: array, items: {$ref: "#/definitions/panel"}}
  tau_e_max:
    type: object
    additionalProperties: false
    properties:
      gains: {type: array, items: {type: string}}
      tau_b: {$ref: "#/definitions/axis"}
      scan_points: {type: integer, minimum: 10, maximum: 100000, default: 100}
  figures:
    type: object
    additionalProperties: false
    properties:
      formats:
        type: array
        minItems: 1
        items: {enum: [png, pdf, svg]}
        default: [png, pdf]
      dpi: {type: integer, minimum: 50, maximum: 1200, default: 150}
