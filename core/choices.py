"""A command-line value that must be one of a fixed set of enum members.

argparse's own ``choices`` shows enum members by their repr (``<MethodName.BACKBONE:
'backbone'>``) in its refusal; a user typed the value, so the refusal lists the values.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable, Iterable
from enum import Enum


def choice_of[E: Enum](allowed: Iterable[E], what: str) -> Callable[[str], E]:
    """An argparse ``type`` mapping a member's value to the member; anything else is refused as
    ``argument --FLAG: 'x' is not a WHAT; one of: a, b, c``."""
    by_value = {str(member.value): member for member in allowed}

    def parse(text: str) -> E:
        try:
            return by_value[text]
        except KeyError:
            raise argparse.ArgumentTypeError(
                f"{text!r} is not a {what}; one of: {', '.join(by_value)}"
            ) from None

    parse.__name__ = what  # argparse names the type in some of its messages
    return parse
