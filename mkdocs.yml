# The API documentation site: `make docs` builds it into docs/_build with `mkdocs build --strict`.
# The pages of docs/pages/ are the API reference; docs/hooks.py adds the README (home page),
# docs/architecture.md and the notebooks from where they live in the repository.
site_name: posemotion
site_description: Find a known object in an RGB-D image (LINEMOD, ICP) and move a robot arm to it with jerk-limited screw motions
docs_dir: docs/pages
site_dir: docs/_build
use_directory_urls: false
strict: true

theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy

hooks:
  - docs/hooks.py

nav:
  - Home: index.md
  - Architecture: docs/architecture.md
  - Notebooks:
      - notebooks/motion_validation.ipynb
      - notebooks/similarity_curves.ipynb
      - notebooks/accuracy_model.ipynb
      - notebooks/icp_basin.ipynb
      - notebooks/registration.ipynb
  - API reference:
      - posemotion: api/posemotion.md
      - posemotion.geometry: api/geometry.md
      - posemotion.motion: api/motion.md
      - posemotion.arm: api/arm.md
      - posemotion.linemod: api/linemod.md
      - posemotion.icp: api/icp.md
      - posemotion.render: api/render.md
      - posemotion.training: api/training.md
      - posemotion.pose: api/pose.md
      - posemotion.calibration: api/calibration.md
      - posemotion.evaluation: api/evaluation.md
      - posemotion.experiments: api/experiments.md
      - posemotion.io: api/io.md
      - posemotion._core: api/core.md

markdown_extensions:
  - admonition
  - tables
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.superfences

plugins:
  - search
  - mkdocs-jupyter:
      include: ["*.ipynb"]
      execute: !ENV [POSEMOTION_DOCS_EXECUTE, true]  # false: render the notebooks without outputs
      allow_errors: false  # a failing cell fails the build
      cache: false  # executed afresh with the installed package on every build
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          # griffe reads the sources and the _core.pyi stub; nothing is imported or compiled
          paths: [python]
          options:
            extensions:
              - docs/griffe_rest.py:RestToMarkdown
            allow_inspection: false
            # free prose with the odd NumPy-style section (rendered as an admonition)
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            heading_level: 1
            show_root_full_path: true
            members_order: source
            filters: ["!^_"]
            show_if_no_docstring: true
            show_signature_annotations: true
            separate_signature: true
            merge_init_into_class: true
