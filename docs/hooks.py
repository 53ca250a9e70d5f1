"""mkdocs hooks: the generated CLI reference, and the committed results inside the site.

- ``cli.md`` is generated from ``vtb``'s parsers at every build (``docs/gen_cli.py``).
- Every file under ``results/`` is added at ``results/...``, so the pages link the study's
  tables, diagnoses and JSON files where they are committed (``results/`` stays the one copy).
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

from mkdocs.structure.files import File, Files

ROOT = Path(__file__).resolve().parent.parent


def _gen_cli():
    spec = importlib.util.spec_from_file_location("gen_cli", Path(__file__).with_name("gen_cli.py"))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def on_files(files: Files, config) -> Files:
    files.append(File.generated(config, "cli.md", content=_gen_cli().render()))
    for path in sorted((ROOT / "results").rglob("*")):
        if path.is_file():
            files.append(
                File(
                    str(path.relative_to(ROOT)),
                    src_dir=str(ROOT),
                    dest_dir=config["site_dir"],
                    use_directory_urls=config["use_directory_urls"],
                )
            )
    return files
