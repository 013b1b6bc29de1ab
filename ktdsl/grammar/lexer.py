"""The tokenizer Lark's LALR parser reads from: one compiled regular expression, keywords by context.

Lark's own contextual lexer spends about half of a large parse building tokens; this one does the
same job (same terminal names as ``grammar.lark``) in one ``re`` scan. A keyword such as ``open``
is a keyword only where the parser state accepts it and not an atom, so ``gripper(open)`` is the
atom ``open`` while ``open take(Obj) -> ...`` starts an open task.
"""

from __future__ import annotations

import re
from collections.abc import Iterator

from lark import Token
from lark.exceptions import UnexpectedCharacters
from lark.lexer import Lexer, LexerState

KEYWORDS = {
    word: word.upper()
    for word in ("include", "scene", "robot", "param", "task", "schema", "open", "human", "primitive", "on", "expect",
                 "assign", "true", "false")
}
PUNCTUATION = {
    "->": "ARROW", ">=": "GE", "(": "LPAR", ")": "RPAR", "[": "LSQB", "]": "RSQB", ",": "COMMA", ".": "DOT",
    "&": "AMPERSAND", "|": "VBAR", "~": "TILDE", ":": "COLON", "=": "EQUAL",
}
_TOKEN = re.compile(
    r"""(?P<WS>[ \t\f\r\n]+)
      | (?P<COMMENT>%[^\n]*)
      | (?P<NAME>[A-Za-z_][A-Za-z0-9_]*)
      | (?P<NUMBER>-?[0-9]+(?:\.[0-9]+)?(?:[eE][-+]?[0-9]+)?)
      | (?P<STRING>"(?:\\.|[^"\\\n])*")
      | (?P<PUNCT>->|>=|[()\[\],.&|~:=])""",
    re.VERBOSE,
)


_ATTRIBUTE = re.compile(r"[a-z][A-Za-z0-9_]*")


class KtLexer(Lexer):
    """A Lark custom lexer (interface 1: it sees the parser state, as a contextual lexer does)."""

    __future_interface__ = 1

    def __init__(self, lexer_conf) -> None:
        self.on_comment = lexer_conf.callbacks.get("COMMENT")

    def lex(self, lexer_state: LexerState, parser_state) -> Iterator[Token]:
        text = lexer_state.text.text if hasattr(lexer_state.text, "text") else lexer_state.text
        states = parser_state.parse_conf.parse_table.states
        line, line_start, position, end = 1, 0, 0, len(text)
        match = _TOKEN.match
        while position < end:
            found = match(text, position)
            if found is None:
                accepts = set(states[parser_state.position])
                raise UnexpectedCharacters(
                    text, position, line, position - line_start + 1, allowed=accepts, state=parser_state
                )
            kind, value, start = found.lastgroup, found.group(), position
            position = found.end()
            if kind == "WS":
                newlines = value.count("\n")
                if newlines:
                    line += newlines
                    line_start = start + value.rfind("\n") + 1
                continue
            column = start - line_start + 1
            if kind == "NAME":
                accepts = states[parser_state.position]
                if value[0].isupper() or value[0] == "_":
                    kind = "VAR"
                else:
                    kind = KEYWORDS.get(value, "ATOM")
                    # A keyword the parser cannot take here, where it can take an atom, is an atom.
                    if kind != "ATOM" and kind not in accepts and "ATOM" in accepts:
                        kind = "ATOM"
                if kind in ("ATOM", "VAR"):
                    # `take(` and `hand.free` are one token each where the parser takes them whole.
                    following = text[position : position + 2]
                    if following[:1] == "(" and kind == "ATOM" and "FUNCTOR" in accepts:
                        kind, value, position = "FUNCTOR", value + "(", position + 1
                    elif following[:1] == "." and following[1:2].islower() and "STATE" in accepts:
                        attribute = _ATTRIBUTE.match(text, position + 1)
                        if attribute is not None:
                            kind, value, position = "STATE", f"{value}.{attribute.group()}", attribute.end()
            elif kind == "PUNCT":
                kind = PUNCTUATION[value]
            token = Token(kind, value, start, line, column, line, column + len(value), position)
            if kind == "COMMENT":
                if self.on_comment is not None:
                    self.on_comment(token)
                continue
            yield token
