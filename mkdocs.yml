site_name: towcable
site_description: Aerial towed-cable models for control engineers
docs_dir: docs
strict: true
theme:
  name: material
  features: [navigation.sections, content.code.copy]
hooks:
  - docs/hooks/site.py
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: numpy
            show_source: false
            members_order: source
            filters: ["!^_"]
            show_if_no_docstring: false
            heading_level: 3
exclude_docs: |
  hooks/
nav:
  - Home: index.md
  - Usage: usage.md
  - Architecture: architecture.md
  - Equations: equations.md
  - Outputs: outputs.md
  - Validation: validation.md
  - Calibration: calibration.md
  - Fidelity: fidelity.md
  - Control: control.md
  - The tow aircraft: aircraft.md
  - Planning: planning.md
  - Turning flight: spatial.md
  - Orbits: orbits.md
  - Turbulence: turbulence.md
  - Sweeps: sweeps.md
  - Export: export.md
  - Figures: figures.md
  - Benchmarks: benchmarks.md
  - API reference:
      - case: reference/case.md
      - kernels: reference/kernels.md
      - statics: reference/statics.md
      - systems: reference/systems.md
      - simulation: reference/simulation.md
      - matching: reference/matching.md
      - symbolic: reference/symbolic.md
      - control: reference/control.md
      - registry and api: reference/registry.md
      - planning: reference/planning.md
      - analysis: reference/analysis.md
      - studies: reference/studies.md
      - sweeps: reference/sweeps.md
      - output: reference/output.md
      - cli: reference/cli.md
