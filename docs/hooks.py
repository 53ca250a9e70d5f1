"""mkdocs hooks: the generated CLI reference, the committed results inside the site, and links
written for the repository.

- ``cli.md`` is generated from ``vtb``'s parsers at every build (``docs/gen_cli.py``); the
  committed ``docs/cli.md`` is a placeholder saying so, for a reader of the repository.
- Every file under ``results/`` is added at ``results/...``, so the pages link the study's
  tables, diagnoses and JSON files where they are committed (``results/`` stays the one copy).
- Pages link as the repository lays files out (``docs/study.md`` -> ``../results/...``), so the
  Markdown reads right on a code host; each relative link is rewritten to the site's layout
  (``docs/`` is the site's root, ``results/`` stays ``results/``).
"""

from __future__ import annotations

import importlib.util
import posixpath
import re
from pathlib import Path

from mkdocs.structure.files import File, Files

ROOT = Path(__file__).resolve().parent.parent


def _gen_cli():
    spec = importlib.util.spec_from_file_location("gen_cli", Path(__file__).with_name("gen_cli.py"))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


LINK = re.compile(r"(\]\()([^)\s]+)(\))")
"""A Markdown link or image target: ``](TARGET)``."""
SITE_ROOTS = {"docs": "", "results": "results"}
"""Repository folder -> where its files are in the site."""


def _repo_path(page_src: str) -> str:
    """The repository path of a site page (``study.md`` -> ``docs/study.md``)."""
    return page_src if page_src.startswith("results/") else f"docs/{page_src}"


def site_link(page_src: str, target: str) -> str:
    """``target``, written relative to the page's place in the repository, relative to its
    place in the site; links outside ``docs/`` and ``results/``, absolute ones and anchors
    are left as written."""
    if target.startswith(("#", "/")) or "://" in target or target.startswith("mailto:"):
        return target
    path, hash_, anchor = target.partition("#")
    repo_page = _repo_path(page_src)
    resolved = posixpath.normpath(posixpath.join(posixpath.dirname(repo_page), path))
    top, _, rest = resolved.partition("/")
    if top not in SITE_ROOTS:
        return target
    site_target = posixpath.join(SITE_ROOTS[top], rest) if SITE_ROOTS[top] else rest
    rel = posixpath.relpath(site_target, posixpath.dirname(page_src) or ".")
    return rel + hash_ + anchor


def on_page_markdown(markdown: str, page, config, files) -> str:
    src = page.file.src_uri
    return LINK.sub(lambda m: m.group(1) + site_link(src, m.group(2)) + m.group(3), markdown)


def on_files(files: Files, config) -> Files:
    placeholder = files.get_file_from_path("cli.md")
    if placeholder is not None:
        files.remove(placeholder)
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
