"""Every class of bad input, with the key or option its message must name.

One table for the config and one for the command line. The tests run every row
(tests/unit/workflow/test_config.py in-process, tests/workflow/test_reliability.py
through ``snakemake -n``, tests/unit/cli/test_bad_input.py through the CLI), and
docs/bad-input.md is generated from them (tests/tools/bad_input_doc.py; a test
keeps it current).
"""

from __future__ import annotations

#: (class of mistake, YAML overlay on config/config.yaml, key path in the message)
BAD_CONFIGS = [
    (
        "negative delay",
        "area_map:\n  tau_b: {start: -0.1, stop: 0.2, num: 3}\n",
        "area_map.tau_b.start",
    ),
    ("zero delay in a list", "area_map:\n  tau_e: [0.05, 0.0]\n", "area_map.tau_e[1]"),
    ("delay typed in ms", "area_map:\n  tau_b: [200]\n", "area_map.tau_b[0]"),
    (
        "delay far too small (44 GiB)",
        "area_map:\n  tau_e: [1.0e-9]\n",
        "area_map.tau_e[0]",
    ),
    (
        "stop below start",
        "area_map:\n  tau_e: {start: 0.1, stop: 0.05, num: 3}\n",
        "area_map.tau_e.stop",
    ),
    (
        "one value but stop != start",
        "area_map:\n  tau_e: {start: 0.1, stop: 0.2, num: 1}\n",
        "area_map.tau_e.num",
    ),
    (
        "no values on an axis",
        "area_map:\n  tau_b: {start: 0.1, stop: 0.2, num: 0}\n",
        "area_map.tau_b.num",
    ),
    (
        "too many values on an axis",
        "area_map:\n  tau_b: {start: 0.1, stop: 0.2, num: 20000}\n",
        "area_map.tau_b.num",
    ),
    ("empty list axis", "area_map:\n  tau_e: []\n", "area_map.tau_e"),
    ("repeated axis values", "area_map:\n  tau_e: [0.05, 0.05]\n", "area_map.tau_e"),
    ("text for a number", "area_map:\n  tau_e: [0.05, abc]\n", "area_map.tau_e[1]"),
    ("NaN", "area_map:\n  tau_e: [0.05, .nan]\n", "area_map.tau_e[1]"),
    ("infinity", "area_map:\n  tau_b: [0.1, .inf]\n", "area_map.tau_b[1]"),
    (
        "huge study (4 GB plan)",
        "area_map:\n  tau_b: {start: 0.1, stop: 0.2, num: 10000}\n  tau_e: {start: 0.06, stop: 0.1, num: 10000}\n",
        "area_map.gains x area_map.tau_b x area_map.tau_e",
    ),
    (
        "delay ratio beyond the limit",
        "area_map:\n  tau_b: [2.0]\n  tau_e: [0.001]\n",
        "area_map.tau_b / area_map.tau_e",
    ),
    (
        "maps that need too much memory",
        "area_map:\n  resolution: 2001\n",
        "area_map.resolution, area_map.chunk_size",
    ),
    (
        "work beyond the CPU limit",
        "limits:\n  max_cpu_hours: 0.001\n",
        "area_map, charts, tau_e_max",
    ),
    ("gain pair of one number", "reflex_gains:\n  P1: [1.8]\n", "reflex_gains.P1"),
    ("NaN gain", "reflex_gains:\n  P1: [1.8, .nan]\n", "reflex_gains.P1[1]"),
    (
        "absurd gains",
        "reflex_gains:\n  P0: [1.0e+300, 1.0e+300]\n",
        "reflex_gains.P0[0]",
    ),
    ("non-ASCII gain-set name", "reflex_gains:\n  Pé: [1.8, 1.0]\n", "reflex_gains.Pé"),
    (
        "gain-set name not defined",
        "area_map:\n  gains: [P0, P9]\n",
        "area_map.gains[1]",
    ),
    ("repeated gain-set name", "area_map:\n  gains: [P0, P0]\n", "area_map.gains"),
    ("no gain sets", "area_map:\n  gains: []\n", "area_map.gains"),
    (
        "no tau_e* gain sets (silently empty)",
        "tau_e_max:\n  gains: []\n",
        "tau_e_max.gains",
    ),
    ("Galerkin order below 2", "galerkin:\n  modes: 1\n", "galerkin.modes"),
    ("Galerkin order not an integer", "galerkin:\n  modes: 14.5\n", "galerkin.modes"),
    ("Galerkin order too large", "galerkin:\n  modes: 65\n", "galerkin.modes"),
    ("unknown key (typo)", "area_map:\n  tau_x: [0.1]\n", "area_map.tau_x"),
    ("unknown section (typo)", "galerkn:\n  modes: 14\n", "galerkn"),
    ("zero inertia", "constants:\n  inertia: 0\n", "constants.inertia"),
    ("absurd mass", "constants:\n  mass: 1.0e+300\n", "constants.mass"),
    (
        "chart window max below min",
        "charts:\n  fig2:\n    Kpb: [10, 5]\n",
        "charts.fig2.Kpb",
    ),
    (
        "absurd chart window",
        "charts:\n  fig2:\n    Kpb: [0, 1.0e+300]\n",
        "charts.fig2.Kpb[1]",
    ),
    ("no panels", "charts:\n  fig4: []\n", "charts.fig4"),
    (
        "27 panels (a chart named fig4{)",
        "charts:\n  fig4:\n" + "    - {gains: P0, tau_b: 0.2, tau_e: 0.1}\n" * 27,
        "charts.fig4",
    ),
    (
        "panel of an undefined gain set",
        "charts:\n  fig5:\n    - {gains: P9, tau_b: 0.2, tau_e: 0.1}\n",
        "charts.fig5[0].gains",
    ),
    (
        "panel without a delay",
        "charts:\n  fig5:\n    - {gains: P1, tau_b: 0.2}\n",
        "charts.fig5[0].tau_e",
    ),
    (
        "point of an undefined gain set",
        "charts:\n  fig3b:\n    points: [P0, Q1]\n",
        "charts.fig3b.points[1]",
    ),
    ("too few scan points", "tau_e_max:\n  scan_points: 3\n", "tau_e_max.scan_points"),
    (
        "too many scan points (hours)",
        "tau_e_max:\n  scan_points: 100000\n",
        "tau_e_max.scan_points",
    ),
    (
        "reflex delay beyond the tau_e scan's reach",
        "tau_e_max:\n  tau_b: [10.0]\n",
        "tau_e_max.tau_b[0]",
    ),
    ("repeated figure format", "figures:\n  formats: [png, png]\n", "figures.formats"),
    ("unknown figure format", "figures:\n  formats: [jpg]\n", "figures.formats[0]"),
    ("dpi too small", "figures:\n  dpi: 10\n", "figures.dpi"),
    ("negative tolerance", "health:\n  max_residual: -1.0e-6\n", "health.max_residual"),
    (
        "integration step far too small",
        "nonlinear:\n  max_step: 1.0e-7\n",
        "nonlinear.max_step",
    ),
    (
        "recovery maps beyond the CPU limit",
        "nonlinear:\n  max_step: 1.0e-5\n  horizon: 600\n  basin:\n    resolution: 30\n",
        "nonlinear.max_step, nonlinear.horizon, nonlinear.basin",
    ),
    (
        "recovery jobs that need too much memory",
        "nonlinear:\n  max_step: 1.0e-5\n  basin:\n    chunk_size: 100000\n    resolution: 101\n",
        "nonlinear.max_step, nonlinear.basin.chunk_size",
    ),
    ("unknown window", "area_map:\n  window: quadrant\n", "area_map.window"),
    ("sway band upside down", "sway_stats:\n  band: [5.0, 0.15]\n", "sway_stats.band"),
    (
        "negative noise intensity",
        "sway_stats:\n  noise: {intensity: -1.0}\n",
        "sway_stats.noise.intensity",
    ),
    ("unknown sway output", "sway_stats:\n  output: hip\n", "sway_stats.output"),
    ("sway map too fine", "sway_stats:\n  resolution: 5000\n", "sway_stats.resolution"),
    (
        "sway panel of an unknown gain set",
        "sway_stats:\n  panels: [{gains: Q9, tau_b: 0.2, tau_e: 0.1}]\n",
        "sway_stats.panels[0].gains",
    ),
    (
        "unknown model parameter",
        "model:\n  name: activation\n  parameters: {tau_x: 0.04}\n"
        "nonlinear: {enabled: false}\n",
        "model.parameters.tau_x",
    ),
    (
        "model parameter out of range",
        "model:\n  name: activation\n  parameters: {tau_a: 4}\n"
        "nonlinear: {enabled: false}\n",
        "model.parameters.tau_a",
    ),
    (
        "model parameter the study sets (tau_b)",
        "model:\n  name: activation\n  parameters: {tau_b: 0.2}\n",
        "model.parameters.tau_b",
    ),
    (
        "model file that does not exist",
        "model:\n  file: config/models/missing.yaml\n",
        "model.file",
    ),
    (
        "model file and model name both given",
        "model:\n  name: activation\n  file: config/models/eq27.yaml\n",
        "model.name",
    ),
    (
        "nonlinear model on another model",
        "model:\n  name: activation\n",
        "nonlinear.enabled",
    ),
    (
        "pair gains for the double pendulum",
        "model:\n  name: double-pendulum\nnonlinear: {enabled: false}\n",
        "area_map.gains[0]",
    ),
    (
        "sway output a model file does not define",
        "model:\n  file: config/models/eq27.yaml\nnonlinear: {enabled: false}\n"
        "area_map: {gains: [eq27]}\ntau_e_max: {gains: [eq27]}\n"
        "charts:\n  fig4: [{gains: eq27, tau_b: 0.2, tau_e: 0.1}]\n"
        "  fig5: [{gains: eq27, tau_b: 0.2, tau_e: 0.067}]\n"
        "sway_stats: {output: cop}\n",
        "sway_stats.output",
    ),
    (
        "matrix gains for the paper's model",
        "reflex_gains:\n  M: {K_P: [[1, 0], [0, 1]], K_D: [[1, 0], [0, 1]]}\n"
        "area_map:\n  gains: [M]\n",
        "area_map.gains[0]",
    ),
    (
        "gain matrix of the wrong shape",
        "reflex_gains:\n  M: {K_P: [[1, 0, 0], [0, 1, 0]], K_D: [[1, 0], [0, 1]]}\n",
        "reflex_gains.M.K_P[0]",
    ),
    (
        "changed body constants on another model",
        "model:\n  name: activation\nconstants: {mass: 70}\n"
        "nonlinear: {enabled: false}\n",
        "constants.mass",
    ),
]

#: Config overlays that look wrong to YAML but are right to a user: accepted.
GOOD_CONFIGS = [
    ("exponent without a dot (YAML reads a string)", "health:\n  max_residual: 1e-8\n"),
]

#: (class of mistake, command line after ``python -m delaystab``, text the one-line
#: message must contain)
BAD_CLI = [
    ("negative delay", "rightmost --tau-b -0.2 --kpb 1 --kdb 1", "--tau-b"),
    ("delay typed in ms", "rightmost --tau-b 200 --kpb 2.13 --kdb 0.69", "--tau-b"),
    ("astronomical delay", "rightmost --tau-b 1e300 --kpb 2.13 --kdb 0.69", "--tau-b"),
    ("vanishing delay", "rightmost --tau-b 1e-12 --kpb 2.13 --kdb 0.69", "--tau-b"),
    ("text for a number", "rightmost --tau-b 0.2 --kpb x --kdb 1", "--kpb"),
    ("NaN", "rightmost --tau-b 0.2 --kpb 1 --kdb nan", "--kdb"),
    (
        "Galerkin order below 2",
        "rightmost --tau-b 0.2 --kpb 1 --kdb 1 --modes 1",
        "--modes",
    ),
    (
        "Galerkin order too large",
        "rightmost --tau-b 0.2 --kpb 1 --kdb 1 --modes 5000",
        "--modes",
    ),
    (
        "negative exoskeleton delay",
        "rightmost --tau-b 0.2 --kpb 1 --kdb 1 --tau-e -1",
        "--tau-e",
    ),
    (
        "exoskeleton gains without a delay",
        "rightmost --tau-b 0.2 --kpb 1 --kdb 1 --kpe 5",
        "--tau-e",
    ),
    (
        "delay far too small (59 GiB)",
        "area --tau-b 0.2 --tau-e 1e-9 --kpb 2.13 --kdb 0.69",
        "--tau-e",
    ),
    (
        "absurd gains (395 TiB)",
        "area --tau-b 0.2 --tau-e 0.1 --kpb 1e12 --kdb 1e12",
        "--kpb",
    ),
    (
        "tolerance beyond reach",
        "area --tau-b 0.2 --tau-e 0.1 --kpb 2 --kdb 1 --rtol 1e-15",
        "--rtol",
    ),
    (
        "unknown window",
        "area --tau-b 0.2 --tau-e 0.1 --kpb 2 --kdb 1 --window quadrant",
        "--window",
    ),
    (
        "delay ratio beyond the limit",
        "area --tau-b 2 --tau-e 0.001 --kpb 2 --kdb 1",
        "times the shorter",
    ),
    ("missing option", "tau-e-max --tau-b 0.2 --kpb 2", "--kdb"),
    (
        "scan range upside down",
        "tau-e-max --tau-b 0.2 --kpb 2 --kdb 1 --tau-min 0.5 --tau-max 0.1",
        "--tau-min",
    ),
    (
        "one scan point",
        "tau-e-max --tau-b 0.2 --kpb 2 --kdb 1 --scan-points 1",
        "--scan-points",
    ),
    (
        "chart axis without NUM",
        "chart --tau-b 0.2 --kpb 1 --kdb 1 --tau-e 0.1 --kpe 0:10 --kde 0:1:3 --out x.nc",
        "--kpe",
    ),
    (
        "chart axis upside down",
        "chart --tau-b 0.2 --kpb 1 --kdb 1 --tau-e 0.1 --kpe 0:10:3 --kde 5:1:3 --out x.nc",
        "--kde",
    ),
    (
        "one point but STOP != START",
        "chart --tau-b 0.2 --kpb 1 --kdb 1 --tau-e 0.1 --kpe 0:1500:1 --kde 0:1:3 --out x.nc",
        "--kpe",
    ),
    (
        "10 000 x 10 000 chart",
        "chart --tau-b 0.2 --kpb 1 --kdb 1 --tau-e 0.1 --kpe 0:1500:10000 --kde 0:300:10000 --out x.nc",
        "--kpe",
    ),
    (
        "output to an empty name",
        "boundary --tau-b 0.2 --kpb 2 --kdb 1 --tau-e 0.1 --out ''",
        "--out",
    ),
    (
        "output to a directory",
        "boundary --tau-b 0.2 --kpb 2 --kdb 1 --tau-e 0.1 --out /tmp",
        "--out",
    ),
    (
        "output on a read-only file system",
        "boundary --tau-b 0.2 --kpb 2 --kdb 1 --tau-e 0.1 --out /proc/b.nc",
        "--out",
    ),
    ("output missing", "boundary --tau-b 0.2 --kpb 2 --kdb 1 --tau-e 0.1", "--out"),
    (
        "scalar reflex gain on a two-segment body",
        "rightmost --model double-pendulum --kpb 1",
        "--kpb",
    ),
    (
        "model parameter out of range",
        "rightmost --model activation --param tau_a=-1",
        "model parameter 'tau_a'",
    ),
    (
        "unknown model parameter",
        "rightmost --model paper --param tau_a=0.1",
        "model parameter 'tau_a'",
    ),
    (
        "model parameter not JSON",
        "rightmost --model double-pendulum --param 'K_P=[[1, 2], [3'",
        "--param",
    ),
    (
        "model parameter without a value",
        "rightmost --model paper --param J_exo",
        "--param",
    ),
    (
        "model file that does not exist",
        "rightmost --model-file /nonexistent/m.yaml",
        "model file",
    ),
    (
        "a built-in model and a model file",
        "rightmost --model paper --model-file m.yaml",
        "--model",
    ),
    (
        "sway-stats: negative noise intensity",
        "sway-stats --tau-b 0.2 --kpb 2.13 --kdb 0.69 --noise-intensity -1",
        "--noise-intensity",
    ),
    (
        "sway-stats: noise time constant beyond 10 s",
        "sway-stats --tau-b 0.2 --kpb 2.13 --kdb 0.69 --noise-tau 50",
        "--noise-tau",
    ),
    (
        "sway-stats: unknown output",
        "sway-stats --tau-b 0.2 --kpb 2.13 --kdb 0.69 --output hip",
        "--output",
    ),
    (
        "sway-stats: band upside down",
        "sway-stats --tau-b 0.2 --kpb 2.13 --kdb 0.69 --band 5 0.15",
        "--band",
    ),
    (
        "sway-stats: band beyond 100 Hz",
        "sway-stats --tau-b 0.2 --kpb 2.13 --kdb 0.69 --band 0.15 500",
        "--band",
    ),
    (
        "sway-stats: simulation of 10 hours",
        "sway-stats --tau-b 0.2 --kpb 2.13 --kdb 0.69 --simulate 36000",
        "--simulate",
    ),
    (
        "sway-stats: simulated COP under white noise",
        "sway-stats --tau-b 0.2 --kpb 2.13 --kdb 0.69 --output cop --simulate 60",
        "--simulate",
    ),
    (
        "sway-stats: exoskeleton gains without a delay",
        "sway-stats --tau-b 0.2 --kpb 2.13 --kdb 0.69 --kpe 50",
        "--tau-e",
    ),
    (
        "integration step far too small (23 GB)",
        "simulate --tau-b 0.2 --kpb 2.13 --kdb 0.69 --max-step 1e-7",
        "--max-step",
    ),
    (
        "simulated time beyond the config range (29.8 GiB)",
        "simulate --tau-b 0.2 --kpb 2.13 --kdb 0.69 --t-end 1e7",
        "--t-end",
    ),
    (
        "push of astronomical speed",
        "simulate --tau-b 0.2 --kpb 2.13 --kdb 0.69 --omega0 1e300",
        "--omega0",
    ),
    (
        "final window longer than the run",
        "simulate --tau-b 0.2 --kpb 2.13 --kdb 0.69 --window 20 --t-end 10",
        "argument --t-end:",
    ),
    (
        "decision margin beyond the fall angle",
        "simulate --tau-b 0.2 --kpb 2.13 --kdb 0.69 --margin 1e300",
        "argument --margin:",
    ),
    (
        "simulation beyond the CPU limit",
        "simulate --tau-b 0.2 --kpb 2.13 --kdb 0.69 --max-step 1e-5 --t-end 600 --max-cpu-hours 1",
        "limits.max_cpu_hours",
    ),
    (
        "output series beyond the memory limit",
        "simulate --tau-b 0.2 --kpb 2.13 --kdb 0.69 --t-end 600 --dt-out 1e-5",
        "limits.max_job_memory_mb",
    ),
    (
        "recovery horizon beyond the config range",
        "recovery --tau-b 0.2 --kpb 2.13 --kdb 0.69 --horizon 1e6",
        "--horizon",
    ),
    (
        "fall angle beyond the config range",
        "recovery --tau-b 0.2 --kpb 2.13 --kdb 0.69 --theta-fall 10",
        "--theta-fall",
    ),
    (
        "bracket wider than the scan step",
        "recovery --tau-b 0.2 --kpb 2.13 --kdb 0.69 --tol 10",
        "argument --tol:",
    ),
    (
        "recovery beyond the CPU limit",
        "recovery --tau-b 0.2 --kpb 2.13 --kdb 0.69 --max-step 1e-5 --horizon 600 --max-cpu-hours 1",
        "limits.max_cpu_hours",
    ),
    (
        "gain factors searched up to 0",
        "margins --tau-b 0.2 --kpb 2 --kdb 1 --tau-e 0.1 --kpe 1 --kde 1 --gain-max 0",
        "argument --gain-max: must be > 0 (",
    ),
    (
        "chart method with no model path (reduced)",
        "chart --model paper --tau-e 0.1 --kpe 0:10:3 --kde 0:10:3 --method reduced "
        "--out /tmp/c.nc",
        "--method reduced",
    ),
    (
        "sway-stats: centre of pressure of the two-segment body",
        "sway-stats --model double-pendulum --output cop",
        "--output",
    ),
    (
        "sway-stats: simulated COP of a vector model",
        "sway-stats --model activation --output cop --noise-tau 0.1 --simulate 60",
        "--simulate",
    ),
    (
        "sway-stats: scalar reflex gain on a two-segment body",
        "sway-stats --model double-pendulum --kdb 1",
        "--kdb",
    ),
    (
        "simulate: a linear model without --linear",
        "simulate --model activation",
        "--model: needs --linear",
    ),
    (
        "simulate: a held state of the wrong length",
        "simulate --model paper --linear --x0 '[0.1, 0, 0]'",
        "--x0",
    ),
    (
        "simulate: a held state and a lean at once",
        "simulate --model paper --linear --x0 '[0.1, 0]' --theta0 0.1",
        "--theta0",
    ),
    (
        "simulate: a held state on the scalar path",
        "simulate --tau-b 0.2 --kpb 2.13 --kdb 0.69 --linear --x0 '[0.1, 0]'",
        "--x0",
    ),
    (
        "simulate: a push on a model file",
        "simulate --model-file config/models/eq27.yaml --linear --omega0 0.1",
        "--omega0",
    ),
    (
        "simulate: a model run beyond the CPU limit",
        "simulate --model double-pendulum --linear --max-step 1e-5 --t-end 600 "
        "--max-cpu-hours 0.01",
        "limits.max_cpu_hours",
    ),
    (
        "design: reflex options missing (no model)",
        "design --tau-e 0.1",
        "--tau-b",
    ),
    (
        "design: a model parameter without a model",
        "design --tau-b 0.2 --kpb 2 --kdb 1 --tau-e 0.1 --param tau_a=0.04",
        "--param",
    ),
    (
        "design: a model without its plane delay",
        "design --model activation",
        "--tau-e",
    ),
    (
        "margins: scalar reflex gain on a two-segment body",
        "margins --model double-pendulum --kpb 1 --tau-e 0.05 --kpe 1 --kde 1",
        "--kpb",
    ),
    (
        "margins: an unstable point of a model",
        "margins --model activation --kpb 1.8 --kdb 1 --tau-e 0.1 --kpe 0 --kde 0",
        "(K_pe, K_de)",
    ),
    (
        "tau-e-max: a model file without a gain plane",
        "tau-e-max --model-file tests/data/no-plane.yaml",
        "has no plane",
    ),
    (
        "tau-e-max: scalar reflex gain on a two-segment body",
        "tau-e-max --model double-pendulum --kpb 2",
        "--kpb",
    ),
    (
        "tau-e-max: reflex options with a model file",
        "tau-e-max --model-file config/models/eq27.yaml --tau-b 0.2",
        "--tau-b",
    ),
    (
        "tau-e-max: model parameter without a model",
        "tau-e-max --tau-b 0.2 --kpb 2 --kdb 1 --param tau_a=0.1",
        "--param",
    ),
]
