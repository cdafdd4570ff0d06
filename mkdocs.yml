site_name: walkbasin
site_description: The basin of attraction of passive dynamic walking (simplest walking model), after Obayashi, Aoi, Tsuchiya and Kokubu
docs_dir: docs
exclude_docs: |
  _ext/
theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
nav:
  - Overview: index.md
  - Usage: usage.md
  - Configuration: configuration.md
  - Data contract: data.md
  - Numerics: numerics.md
  - Boundary refinement and early capture: refinement.md
  - Caching and reliability: caching.md
  - Clusters and object stores: clusters.md
  - Metrics over the slopes: metrics.md
  - Figures and the report: figures.md
  - Rough terrain: terrain.md
  - Models: models.md
  - Designing a controller: design.md
  - Robustness: robustness.md
  - Benchmarks: benchmarks.md
  - Developers: developers.md
  - Mutation testing: mutations.md
  - API reference: api.md
  - What moved in the redesign: changes.md
markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.highlight
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [.]
          options:
            extensions:
              - docs/_ext/sphinx_roles.py:SphinxRoles
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            members_order: source
            heading_level: 2
            docstring_style: google
            filters: ["!^_"]
validation:
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
