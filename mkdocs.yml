# The documentation site: `mkdocs build --strict` (pages under docs/, built into site/).
site_name: pytest-wpgen
site_description: >-
  Finds the waypoint changes that make a maritime autonomous vessel navigate badly (WPgen),
  as a pytest plugin, with compiled ports of three MSS vessels.
docs_dir: docs
site_dir: site
# Links work when the site is opened from disk (file://) as well as when it is served.
use_directory_urls: false

theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - toc.follow
    - toc.integrate
  palette:
    - scheme: default
      toggle:
        icon: material/brightness-7
        name: dark mode
    - scheme: slate
      toggle:
        icon: material/brightness-4
        name: light mode

# docs/campaign/ is 91 MB of committed campaign results (the paper's evaluation page points to
# it); docs/hooks/ holds the build's own code. Neither is part of the site.
exclude_docs: |
  /campaign/
  /hooks/

extra_css:
  - stylesheets/extra.css

hooks:
  - docs/hooks/options_reference.py

markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.inlinehilite
  - pymdownx.superfences
  - pymdownx.snippets:
      # includes are read from the repository root (benchmarks/README.md, README.md's sections)
      base_path: !relative $config_dir
      check_paths: true

validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

nav:
  - Home: index.md
  - Testing with pytest:
      - Writing oracles: oracles.md
      - Failures, replay and recordings: failures.md
      - Self-adaptive navigation: adaptation.md
      - CI gating: ci-gating.md
      - Options reference: options.md
  - Vessels:
      - The MSS vessels: vessels.md
      - Your own vessel: own-vessel.md
      - Fidelity to MSS: fidelity.md
  - The method:
      - Profiles: profiles.md
      - The wpgen command: command.md
      - The paper's evaluation: evaluation.md
  - Performance:
      - Performance: performance.md
      - Benchmark notebook: benchmarks.md
  - Development: development.md
