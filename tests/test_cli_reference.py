"""The site's CLI reference is generated from the parsers, and names every subcommand and
option (``docs/gen_cli.py``; the site builds it with ``mkdocs build --strict``)."""

from __future__ import annotations

import argparse
import importlib.util
from pathlib import Path

from vtb.cli import build_parser

GEN = Path(__file__).resolve().parent.parent / "docs" / "gen_cli.py"


def _render() -> str:
    spec = importlib.util.spec_from_file_location("gen_cli", GEN)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.render()


def _sections(page: str) -> dict[str, str]:
    parts = page.split("\n## vtb ")[1:]
    return {part.split("\n", 1)[0]: part for part in parts}


def test_every_subcommand_and_option_is_in_the_reference() -> None:
    sections = _sections(_render())
    (commands,) = [a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction)]
    assert list(sections) == list(commands.choices)
    missing = []
    for name, sub in commands.choices.items():
        assert not any(isinstance(a, argparse._SubParsersAction) for a in sub._actions), name
        for action in sub._actions:
            words = action.option_strings or [action.metavar or action.dest]
            missing += [f"vtb {name} {w}" for w in words if w not in sections[name]]
    assert missing == []


def test_the_reference_does_not_depend_on_the_terminal(monkeypatch) -> None:
    monkeypatch.setenv("COLUMNS", "40")
    narrow = _render()
    monkeypatch.setenv("COLUMNS", "200")
    assert _render() == narrow
