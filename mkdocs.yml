# The documentation site: `make docs` builds it into site/ (needs no network).
site_name: delaystab
site_description: Stability of delayed-feedback balance models (Sharafi & Uchida 2023)
docs_dir: docs
site_dir: site
strict: true
# plain file links, so that site/index.html can be browsed from disk
use_directory_urls: false
validation:
  links:
    anchors: warn      # a link to a missing heading fails the strict build too
exclude_docs: |
  _hooks/
hooks:
  - docs/_hooks/readme_index.py

theme:
  name: material
  font: false          # no web fonts: the build and the site need no network
  features:
    - navigation.sections
    - content.code.copy

markdown_extensions:
  - admonition
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.snippets:
      base_path: ["."]
      check_paths: true

plugins:
  - search
  - mkdocs-jupyter:
      include: ["tutorial.py"]
      execute: false
      include_source: true
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            members_order: source
            filters: ["!^_"]

nav:
  - Home: index.md
  - Tutorial: tutorial.py
  - Model: model.md
  - Method:
      - Boundaries, areas, τ_e*: boundaries.md
      - The rightmost-root engine: fast-engine.md
      - Exoskeleton design: design.md
      - The nonlinear model: nonlinear.md
      - Sway under noise: sway.md
  - Verification: verification.md
  - Bad input: bad-input.md
  - Architecture: architecture.md
  - API reference:
      - model: api/model.md
      - spectrum: api/spectrum.md
      - geometry: api/geometry.md
      - design: api/design.md
      - timedomain: api/timedomain.md
      - stochastic: api/stochastic.md
      - study: api/study.md
      - store: api/store.md
  - Changelog: changelog.md
