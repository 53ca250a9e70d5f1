"""The CLI reference (``docs/cli.md`` of the site), generated from ``vtb``'s argparse parsers.

The site's build runs it through ``docs/hooks.py``, so a new subcommand or option appears
without editing a page; ``python docs/gen_cli.py`` prints the page, and
``tests/test_cli_reference.py`` checks that every subcommand and option string is in it.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

WIDTH = "100"
"""Help text is wrapped at this many columns, whatever the terminal, so the page is stable."""


def subcommands(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    """``vtb``'s subcommands by name, in the order they were registered."""
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            return dict(action.choices)
    return {}


def summaries(parser: argparse.ArgumentParser) -> dict[str, str]:
    """Each subcommand's one-line help."""
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            return {a.dest: a.help or "" for a in action._choices_actions}
    return {}


def render() -> str:
    root = Path(__file__).resolve().parent.parent
    if str(root) not in sys.path:
        sys.path.insert(0, str(root))
    from vtb.cli import build_parser

    previous = os.environ.get("COLUMNS")
    os.environ["COLUMNS"] = WIDTH
    try:
        parser = build_parser()
        commands, helps = subcommands(parser), summaries(parser)
        lines = [
            "# CLI reference",
            "",
            "Generated from the argparse parsers of `vtb` (`docs/gen_cli.py`, run by the site's",
            "build); `vtb COMMAND --help` prints the same text.",
            "",
            "| command | what it does |",
            "| --- | --- |",
        ]
        for name in commands:
            cell = helps.get(name, "").replace("|", "\\|")
            lines.append(f"| [`vtb {name}`](#vtb-{name}) | {cell} |")
        for name, sub in commands.items():
            lines += ["", f"## vtb {name}", "", helps.get(name, ""), "", "```text"]
            lines += [sub.format_help().rstrip(), "```"]
        return "\n".join(lines) + "\n"
    finally:
        if previous is None:
            os.environ.pop("COLUMNS", None)
        else:
            os.environ["COLUMNS"] = previous


if __name__ == "__main__":
    sys.stdout.write(render())
