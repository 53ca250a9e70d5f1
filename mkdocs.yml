site_name: VT-Bridge Studio
site_description: Simulated bilateral teleoperation of a Franka Panda, MCAP recording, LeRobot export and the VT-Bridge residual adapter
docs_dir: docs
site_dir: site
exclude_docs: |
  *.py
hooks:
  - docs/hooks.py
theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.highlight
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
validation:
  omitted_files: info
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
nav:
  - Home: index.md
  - Quickstart: quickstart.md
  - Teleoperation and the tasks: teleoperation.md
  - Your own task: your-own-task.md
  - The recording format: recording.md
  - Datasets and residual targets: datasets.md
  - Viewing episodes: viewing.md
  - 'The dataset studio: inspect, gallery, curation': inspect.md
  - The adapter: adapter.md
  - The study:
      - Protocol, tables and reading: study.md
      - Task by task: study-tasks.md
      - Corrections and DAgger: corrections.md
      - Collection recipes: recipes.md
      - 'Backbones: ACT, diffusion, SmolVLA': backbones.md
      - 'Pretrained, then fine-tuned with LoRA': pretraining.md
      - Results files: results/study/README.md
  - A person at the leader: person-at-the-leader.md
  - When things go wrong: troubleshooting.md
  - Ray and scale: scale.md
  - Performance: performance.md
  - What is simulated: simulated.md
  - CLI reference: cli.md
