"""A tiny, safe expression language for app guards and state updates (no Python eval).

Grammar (lowest precedence first)::

    expr    := or
    or      := and ("or" and)*
    and     := not ("and" not)*
    not     := "not" not | compare
    compare := sum (("==" | "!=" | "<" | "<=" | ">" | ">=") sum)?
    sum     := atom (("+" | "-") atom)*
    atom    := INT | STRING | "true" | "false" | NAME | "len" "(" expr ")" | "-" atom | "(" expr ")"

Values are ints, strings and booleans; ``+`` adds ints or concatenates strings. Names are state
variables (dots allowed: ``form.user``). Type errors raise :class:`ExprError` at evaluation.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import dataclass

Value = int | str | bool

_TOKEN = re.compile(
    r"\s*(?:(?P<int>\d+)|(?P<str>\"[^\"]*\"|'[^']*')|(?P<op>==|!=|<=|>=|[<>+\-()])"
    r"|(?P<name>[A-Za-z_][A-Za-z0-9_.]*))"
)
_KEYWORDS = {"and", "or", "not", "true", "false", "len"}


class ExprError(ValueError):
    """An expression does not parse or does not evaluate; the caller adds where it came from."""


@dataclass(frozen=True, slots=True)
class Node:
    op: str  # "lit", "var", "len", "neg", "not", "and", "or", or a binary operator
    args: tuple[Node, ...] = ()
    value: Value = 0


def _tokenize(text: str) -> list[tuple[str, str]]:
    tokens: list[tuple[str, str]] = []
    pos = 0
    while pos < len(text):
        if text[pos:].strip() == "":
            break
        m = _TOKEN.match(text, pos)
        if m is None or m.end() == pos:
            raise ExprError(f"unexpected character {text[pos:].strip()[:1]!r} at {pos} in {text!r}")
        kind = m.lastgroup or ""
        tokens.append((kind, m.group(kind)))
        pos = m.end()
    return tokens


class _Parser:
    def __init__(self, text: str) -> None:
        self.text = text
        self.tokens = _tokenize(text)
        self.pos = 0

    def peek(self) -> str | None:
        return self.tokens[self.pos][1] if self.pos < len(self.tokens) else None

    def take(self, expected: str | None = None) -> tuple[str, str]:
        if self.pos >= len(self.tokens):
            raise ExprError(
                f"unexpected end of {self.text!r}" + (f", expected {expected!r}" if expected else "")
            )
        tok = self.tokens[self.pos]
        if expected is not None and tok[1] != expected:
            raise ExprError(f"expected {expected!r} but found {tok[1]!r} in {self.text!r}")
        self.pos += 1
        return tok

    def parse(self) -> Node:
        if not self.tokens:
            raise ExprError("empty expression")
        node = self.or_()
        if self.pos != len(self.tokens):
            raise ExprError(f"unexpected {self.tokens[self.pos][1]!r} in {self.text!r}")
        return node

    def or_(self) -> Node:
        node = self.and_()
        while self.peek() == "or":
            self.take()
            node = Node("or", (node, self.and_()))
        return node

    def and_(self) -> Node:
        node = self.not_()
        while self.peek() == "and":
            self.take()
            node = Node("and", (node, self.not_()))
        return node

    def not_(self) -> Node:
        if self.peek() == "not":
            self.take()
            return Node("not", (self.not_(),))
        return self.compare()

    def compare(self) -> Node:
        node = self.sum_()
        if self.peek() in ("==", "!=", "<", "<=", ">", ">="):
            op = self.take()[1]
            node = Node(op, (node, self.sum_()))
        return node

    def sum_(self) -> Node:
        node = self.atom()
        while self.peek() in ("+", "-"):
            op = self.take()[1]
            node = Node(op, (node, self.atom()))
        return node

    def atom(self) -> Node:
        kind, text = self.take()
        if kind == "int":
            return Node("lit", value=int(text))
        if kind == "str":
            return Node("lit", value=text[1:-1])
        if text == "-":
            return Node("neg", (self.atom(),))
        if text == "(":
            node = self.or_()
            self.take(")")
            return node
        if text in ("true", "false"):
            return Node("lit", value=text == "true")
        if text == "len":
            self.take("(")
            node = self.or_()
            self.take(")")
            return Node("len", (node,))
        if kind == "name" and text not in _KEYWORDS:
            return Node("var", value=text)
        raise ExprError(f"unexpected {text!r} in {self.text!r}")


def parse(text: str) -> Node:
    """Parse ``text``; raises :class:`ExprError` with what was wrong."""
    return _Parser(text).parse()


def names(node: Node) -> set[str]:
    """State variables an expression reads."""
    found = {str(node.value)} if node.op == "var" else set()
    for arg in node.args:
        found |= names(arg)
    return found


def _int(v: Value, op: str) -> int:
    if isinstance(v, bool) or not isinstance(v, int):
        raise ExprError(f"operator {op!r} needs integers, got {v!r}")
    return v


def evaluate(node: Node, env: Mapping[str, Value]) -> Value:
    """Value of ``node`` with state ``env``."""
    op = node.op
    if op == "lit":
        return node.value
    if op == "var":
        try:
            return env[str(node.value)]
        except KeyError as err:
            raise ExprError(f"unknown variable {node.value!r}") from err
    if op == "not":
        return not _truth(evaluate(node.args[0], env))
    if op == "and":
        return _truth(evaluate(node.args[0], env)) and _truth(evaluate(node.args[1], env))
    if op == "or":
        return _truth(evaluate(node.args[0], env)) or _truth(evaluate(node.args[1], env))
    if op == "neg":
        return -_int(evaluate(node.args[0], env), "-")
    if op == "len":
        v = evaluate(node.args[0], env)
        if not isinstance(v, str):
            raise ExprError(f"len() needs a string, got {v!r}")
        return len(v)
    a, b = evaluate(node.args[0], env), evaluate(node.args[1], env)
    if op in ("==", "!="):
        return (a == b and type(a) is type(b)) == (op == "==")
    if op == "+" and isinstance(a, str) and isinstance(b, str):
        return a + b
    x, y = _int(a, op), _int(b, op)
    results: dict[str, Value] = {"+": x + y, "-": x - y, "<": x < y, "<=": x <= y, ">": x > y, ">=": x >= y}
    return results[op]


def _truth(v: Value) -> bool:
    if not isinstance(v, bool):
        raise ExprError(f"'and'/'or'/'not' need booleans, got {v!r}")
    return v
