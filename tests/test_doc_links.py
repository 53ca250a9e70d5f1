"""Every relative link of the README, the docs and the results pages resolves where people
read them: in the repository (a code host shows the Markdown as committed) and in the built
site (``docs/hooks.py`` rewrites each link to the site's layout)."""

from __future__ import annotations

import importlib.util
import posixpath
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
LINK = re.compile(r"\]\(([^)\s]+)\)")


def _hooks():
    spec = importlib.util.spec_from_file_location("hooks", ROOT / "docs" / "hooks.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _links(page: Path) -> list[str]:
    text = re.sub(r"```.*?```", "", page.read_text(), flags=re.S)  # code is not linked
    out = []
    for target in LINK.findall(text):
        if "://" in target or target.startswith(("#", "mailto:")):
            continue
        out.append(target.partition("#")[0])
    return [t for t in out if t]


def test_links_resolve_in_the_repository():
    pages = [ROOT / "README.md", *(ROOT / "docs").glob("*.md"), *(ROOT / "results").rglob("*.md")]
    broken = [
        f"{p.relative_to(ROOT)} -> {t}"
        for p in pages
        for t in _links(p)
        if not (p.parent / t).exists()
    ]
    assert broken == []


def test_links_resolve_in_the_site():
    hooks = _hooks()
    site = {p.relative_to(ROOT / "docs").as_posix() for p in (ROOT / "docs").rglob("*")}
    site |= {p.relative_to(ROOT).as_posix() for p in (ROOT / "results").rglob("*")}
    pages = [p.relative_to(ROOT / "docs").as_posix() for p in (ROOT / "docs").glob("*.md")]
    pages += [p.relative_to(ROOT).as_posix() for p in (ROOT / "results").rglob("*.md")]
    broken = []
    for src in pages:
        repo_page = ROOT / hooks._repo_path(src)
        for target in _links(repo_page):
            rel = hooks.site_link(src, target)
            resolved = posixpath.normpath(posixpath.join(posixpath.dirname(src), rel))
            if resolved not in site:
                broken.append(f"{src} -> {target} (site: {resolved})")
    assert broken == []
