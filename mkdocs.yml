# The documentation site: `mkdocs build --strict` (ctest docs_build) or `mkdocs serve`.
site_name: jointsynth
site_description: Joint motion synthesis from a single scan
docs_dir: docs
site_dir: site
use_directory_urls: false
strict: true
theme:
  name: mkdocs
  navigation_depth: 3
markdown_extensions:
  - toc:
      permalink: true
  - tables
  - fenced_code
nav:
  - Home: index.md
  - Method: method.md
  - Scenes: scenes.md
  - Commands: commands.md
  - Outputs: outputs.md
  - Joint coordinates: coordinates.md
  - Python: python.md
  - OpenSim: opensim.md
  - Install: install.md
  - Validation: validation.md
  - Performance: performance.md
  - Development: development.md
