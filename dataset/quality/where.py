"""``--where EXPR``: a small expression language over an episode's metrics and flags.

    expr   := or
    or     := and ("or" and)*
    and    := not ("and" not)*
    not    := "not" not | cmp
    cmp    := atom (("<" | "<=" | ">" | ">=" | "==" | "!=" | "in") atom)?
    atom   := NUMBER | "STRING" | NAME | "true" | "false" | "(" expr ")"

NAME is a metric (``peak_force``, ``strict``, ...) or ``flags``, the tuple of flagged metrics
(true when any: ``strict and not flags``; ``"duration" in flags``). A metric that is unknown
for an episode (None) makes every comparison with it false. Parsed once into a tree and
evaluated per episode; nothing is passed to Python's ``eval``.
"""

from __future__ import annotations

import operator
import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass

from core.errors import ConfigError
from dataset.quality.metrics import FIELDS

FLAGS = "flags"
NAMES: tuple[str, ...] = (*FIELDS, FLAGS)
"""Every name an expression may use."""

_TOKEN = re.compile(
    r"\s*(?:(?P<num>\d+(?:\.\d*)?(?:[eE][-+]?\d+)?|\.\d+(?:[eE][-+]?\d+)?)"
    r"|(?P<str>\"[^\"]*\"|'[^']*')|(?P<op><=|>=|==|!=|<|>|\(|\))|(?P<name>[A-Za-z_]\w*))"
)
_COMPARE: dict[str, Callable[[object, object], bool]] = {
    "<": operator.lt,
    "<=": operator.le,
    ">": operator.gt,
    ">=": operator.ge,
    "==": operator.eq,
    "!=": operator.ne,
    "in": lambda a, b: a in b,  # type: ignore[operator]
}
_WORDS = frozenset({"and", "or", "not", "in", "true", "false"})


@dataclass(frozen=True)
class Const:
    value: object


@dataclass(frozen=True)
class Name:
    name: str


@dataclass(frozen=True)
class Not:
    operand: Node


@dataclass(frozen=True)
class Bool:
    op: str
    """``and`` or ``or``."""
    left: Node
    right: Node


@dataclass(frozen=True)
class Compare:
    op: str
    left: Node
    right: Node


Node = Const | Name | Not | Bool | Compare


def _tokens(text: str) -> list[str]:
    out, pos = [], 0
    while pos < len(text):
        if text[pos:].strip() == "":
            break
        m = _TOKEN.match(text, pos)
        if m is None or m.end() == pos:
            raise ConfigError(f"--where {text!r}: cannot read {text[pos:].strip()[:12]!r}")
        out.append(m.group(m.lastgroup))
        pos = m.end()
    return out


class _Parser:
    def __init__(self, text: str) -> None:
        self.text = text
        self.tokens = _tokens(text)
        self.pos = 0

    def fail(self, problem: str) -> ConfigError:
        return ConfigError(f"--where {self.text!r}: {problem}")

    def peek(self) -> str | None:
        return self.tokens[self.pos] if self.pos < len(self.tokens) else None

    def take(self) -> str:
        token = self.peek()
        if token is None:
            raise self.fail("ends too early")
        self.pos += 1
        return token

    def parse(self) -> Node:
        if not self.tokens:
            raise self.fail("empty expression")
        node = self.or_()
        if self.peek() is not None:
            raise self.fail(f"unexpected {self.peek()!r}")
        return node

    def or_(self) -> Node:
        node = self.and_()
        while self.peek() == "or":
            self.take()
            node = Bool("or", node, self.and_())
        return node

    def and_(self) -> Node:
        node = self.not_()
        while self.peek() == "and":
            self.take()
            node = Bool("and", node, self.not_())
        return node

    def not_(self) -> Node:
        if self.peek() == "not":
            self.take()
            return Not(self.not_())
        return self.compare()

    def compare(self) -> Node:
        left = self.atom()
        if self.peek() in _COMPARE:
            op = self.take()
            return Compare(op, left, self.atom())
        return left

    def atom(self) -> Node:
        token = self.take()
        if token == "(":
            node = self.or_()
            if self.take() != ")":
                raise self.fail("missing ')'")
            return node
        if token[0] in "\"'":
            return Const(token[1:-1])
        if token[0].isdigit() or token[0] == ".":
            return Const(float(token))
        if token in ("true", "false"):
            return Const(token == "true")
        if token in _WORDS or token in _COMPARE or token == ")":
            raise self.fail(f"unexpected {token!r}")
        if token not in NAMES:
            raise self.fail(f"unknown metric {token!r}; known: {', '.join(NAMES)}")
        return Name(token)


def parse_where(text: str) -> Node:
    """The expression's tree; ConfigError names an unknown metric or a syntax problem."""
    return _Parser(text).parse()


def _value(node: Node, row: Mapping[str, object]) -> object:
    match node:
        case Const(value):
            return value
        case Name(name):
            return row[name]
        case Not(operand):
            return not _truth(_value(operand, row))
        case Bool("and", left, right):
            return _truth(_value(left, row)) and _truth(_value(right, row))
        case Bool(_, left, right):
            return _truth(_value(left, row)) or _truth(_value(right, row))
        case Compare(op, left, right):
            a, b = _value(left, row), _value(right, row)
            if a is None or b is None:
                return False
            try:
                return bool(_COMPARE[op](a, b))
            except TypeError:
                return False
    raise AssertionError(node)


def _truth(value: object) -> bool:
    return bool(value) if value is not None else False


def names_in(node: Node) -> list[str]:
    """The metric names ``node`` reads, in order of appearance, once each."""
    match node:
        case Name(name):
            return [name]
        case Not(operand):
            return names_in(operand)
        case Bool(_, left, right) | Compare(_, left, right):
            return list(dict.fromkeys(names_in(left) + names_in(right)))
    return []


def matches(node: Node, row: Mapping[str, object]) -> bool:
    """Whether the episode ``row`` (every name of :data:`NAMES`) satisfies the expression."""
    return _truth(_value(node, row))
