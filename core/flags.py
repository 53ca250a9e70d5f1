"""Which flags the user gave, so a flag that does nothing in a mode is refused, not ignored.

argparse fills every default in, so a command cannot tell ``--seed 0`` from no ``--seed``: the
command line is parsed a second time with every default suppressed, and what comes back is
what was given.
"""

from __future__ import annotations

import argparse
from collections.abc import Iterable, Sequence

from core.errors import ConfigError

GIVEN = "given_flags"
"""The attribute of a parsed namespace holding ``{dest: the option as written}``."""


def _parsers(parser: argparse.ArgumentParser) -> Iterable[argparse.ArgumentParser]:
    yield parser
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for sub in action.choices.values():
                yield from _parsers(sub)


def record_given(
    parser: argparse.ArgumentParser, argv: Sequence[str], args: argparse.Namespace
) -> None:
    """Store in ``args`` the options ``argv`` gives (``parser`` already accepted it)."""
    saved: list[tuple[argparse.Action, object]] = []
    names: dict[str, str] = {}
    for p in _parsers(parser):
        for action in p._actions:
            if action.option_strings:
                saved.append((action, action.default))
                action.default = argparse.SUPPRESS
                names.setdefault(action.dest, max(action.option_strings, key=len))
    saved_defaults = [(p, p._defaults) for p in _parsers(parser)]
    try:
        for p, _ in saved_defaults:
            p._defaults = {}
        bare, _ = parser.parse_known_args(list(argv), argparse.Namespace())
    finally:
        for action, default in saved:
            action.default = default
        for p, defaults in saved_defaults:
            p._defaults = defaults
    setattr(args, GIVEN, {d: names[d] for d in vars(bare) if d in names})


def given(args: argparse.Namespace, dest: str) -> bool:
    """Whether the user gave the option stored in ``dest``."""
    return dest in getattr(args, GIVEN, {})


def refuse_given(args: argparse.Namespace, dests: Iterable[str], why: str) -> None:
    """Refuse the first of ``dests`` the user gave: it does nothing ``why`` (``without
    --device``, ``with a replay of a recording: the recording fixes the task``)."""
    flags = getattr(args, GIVEN, {})
    for dest in dests:
        if dest in flags:
            raise ConfigError(f"{flags[dest]} does nothing {why}; drop it")
