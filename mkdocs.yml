# The documentation site (`make docs`, into target/site/): the README as the home page, docs/*.md,
# the Python API reference from the docstrings and the stub (mkdocstrings), rustdoc under rust/.
site_name: trajscale
site_description: Tracking-error based on-line trajectory time scaling for robot manipulators
repo_url: https://github.com/trajscale/trajscale  # a placeholder until the project has its public home
edit_uri: ""
docs_dir: docs
site_dir: target/site
strict: true
# A page of docs/ left out of `nav` below is an error (strict): add it there.
validation:
  nav:
    omitted_files: warn
exclude_docs: |
  *.py
hooks:
  - tools/mkdocs_hooks.py
theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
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
      default_handler: python
      handlers:
        python:
          paths: [python]
          options:
            extensions:
              - tools/griffe_native_docstrings.py:NativeDocstrings
            show_source: false
            show_root_heading: true
            members_order: source
            docstring_style: sphinx
            show_if_no_docstring: true
            filters: ["!^_"]
nav:
  - Home: index.md
  - Architecture: architecture.md
  - The algorithm: algorithm.md
  - Smooth scaling: smooth-scaling.md
  - Conventions: conventions.md
  - Robots from URDF: robots.md
  - Poses: poses.md
  - Speed-aware policy: speed-aware.md
  - The positioning tool: positioning-tool.md
  - ROS 2: ros2.md
  - Comparison: comparison.md
  - Tuning: tuning.md
  - The paper, reproduced: paper-reproduction.md
  - Performance: performance.md
  - API reference:
      - Python: api/python.md
      - Rust: api/rust.md
