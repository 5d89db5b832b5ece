site_name: asv-gym
site_description: "Gymnasium benchmark: trajectory tracking of a kayak ASV with a vectored thruster under sea waves"
docs_dir: docs
site_dir: site
use_directory_urls: false   # the built site also works opened from disk (file://)
strict: true

theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - toc.follow
    - content.code.copy
  palette:
    primary: indigo

extra_css:
  - stylesheets/extra.css

markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.superfences

plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: google
            show_source: false
            show_root_heading: true
            show_root_full_path: false
            members_order: source
            heading_level: 2
            filters: ["!^_"]

validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - User guide:
      - The env: env.md
      - Tasks: tasks.md
      - Baselines: baselines.md
      - Training: training.md
      - Evaluation: evaluation.md
      - Ecosystem: ecosystem.md
  - Model:
      - The physics model: model.md
      - Validation against BEM: validation.md
      - The BEM lid: lid.md
      - Sources: sources.md
      - The paper: paper.md
  - Results:
      - Results: results.md
      - Speed: speed.md
  - Project:
      - Testing: testing.md
      - Development: development.md
  - API reference:
      - ASVTrackingEnv: api/env.md
      - Vector env: api/vector.md
      - Tasks: api/tasks.md
      - Baselines: api/baselines.md
      - Metrics: api/metrics.md
