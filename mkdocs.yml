# Documentation site of selfmotion: `mkdocs build --strict` (offline: no theme,
# plugin or script fetches anything; code is highlighted by Pygments at build time).
site_name: selfmotion
site_description: >-
  Kinetic analysis of redundant robot arms: self-motion curvature, sustaining
  torque and the stability of torque minimization (Maciejewski 1991).
docs_dir: docs
# Sources of the site that are not pages: the build hooks and the script behind
# the "which scheme" page (run by tests/test_docs.py).
exclude_docs: |
  /hooks/
  /scripts/

# Broken links and anchors between pages are warnings, so the strict build fails on them.
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

theme:
  name: readthedocs
  highlightjs: false          # the theme would load highlight.js from a CDN
  navigation_depth: 3
  collapse_navigation: false

extra_css:
  - css/pygments.css
  - css/extra.css

nav:
  - Home: index.md
  - Theory: theory.md
  - Conventions: conventions.md
  - Which scheme should I use?: which-scheme.md
  - Fastest self-motion: fastest.md
  - Why does my elbow drift?: elbow-drift.md
  - Which law is which: controllers.md
  - Choosing null-space gains: nullspace-gains.md
  - Null-space laws compared: nullspace-laws.md
  - Command line: cli.md
  - Panda atlases on a cluster: atlas-cluster.md
  - Guarantees: guarantees.md
  - Benchmarks: benchmarks.md
  - API reference:
      - Overview: api/index.md
      - Robots: api/robots.md
      - Kinetics, tracing, speed law: api/kinetics.md
      - Linear algebra and inverse kinematics: api/linalg.md
      - Redundancy r > 1: api/directions.md
      - Schemes: api/schemes.md
      - Simulation: api/simulation.md
      - Fastest self-motion: api/fastest.md
      - Controllers: api/controllers.md
      - Null-space gains: api/nullspace.md
      - Null-space benchmark: api/bench.md
      - MuJoCo engine: api/engines.md
      - Paper reproduction: api/paper.md
      - Atlas: api/atlas.md
      - Plotting and HTML report: api/plotting.md
      - Robot view and animations: api/robot_view.md
      - Files and errors: api/io.md

markdown_extensions:
  - toc:
      permalink: true
  - admonition
  - tables
  - attr_list
  - pymdownx.highlight:
      use_pygments: true
  - pymdownx.superfences

hooks:
  - docs/hooks/cli_help.py
  - docs/hooks/figures.py   # draws the pages' figures (none is committed)

plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: google
            docstring_options:
              # Every Returns section of the code is one value described in prose.
              returns_multiple_items: false
            extensions:
              - docs/hooks/griffe_sphinx.py:SphinxConventions
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            show_symbol_type_heading: true
            heading_level: 2
            members_order: source
            filters: ["!^_"]
            merge_init_into_class: true
            separate_signature: true
            show_signature_annotations: true
            signature_crossrefs: true
            docstring_section_style: table
