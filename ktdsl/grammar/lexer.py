"""The tokenizer Lark's LALR parser reads from: one compiled regular expression, keywords by context.

Lark's own contextual lexer spends about half of a large parse building tokens; this one does the
same job (same terminal names as ``grammar.lark``) in one ``re`` scan. A keyword such as ``open``
is a keyword only where the parser state accepts it and not an atom, so ``gripper(open)`` is the
atom ``open`` while ``open take(Obj) -> ...`` starts an open task.
"""

from __future__ import annotations

import re
from collections.abc import Iterator, Mapping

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
    r"""[ \t\f\r\n]*
    (?: (?P<COMMENT>%[^\n]*)
      | (?P<NAME>[A-Za-z_][A-Za-z0-9_]*)
      | (?P<NUMBER>-?[0-9]+(?:\.[0-9]+)?(?:[eE][-+]?[0-9]+)?)
      | (?P<STRING>"(?:\\.|[^"\\\n])*")
      | {punctuation}
      | (?P<END>\Z))""".format(
        punctuation="\n      | ".join(f"(?P<{name}>{re.escape(text)})" for text, name in PUNCTUATION.items())
    ),
    re.VERBOSE,
)
"""One match per token, the whitespace before it included (half the matches of a separate WS class).
A punctuation mark's group is its terminal's name."""

_ATTRIBUTE = re.compile(r"[a-z][A-Za-z0-9_]*")
_new_str = str.__new__


class KtLexer(Lexer):
    """A Lark custom lexer (interface 1: it sees the parser state, as a contextual lexer does)."""

    __future_interface__ = 1

    def __init__(self, lexer_conf) -> None:
        self.on_comment = lexer_conf.callbacks.get("COMMENT")

    def lex(self, lexer_state: LexerState, parser_state) -> Iterator[Token]:
        text = lexer_state.text.text if hasattr(lexer_state.text, "text") else lexer_state.text
        return tokens(text, parser_state.parse_conf.parse_table.states, parser_state, self.on_comment)


def tokens(
    text: str, states, parser_state, on_comment=None, unread: Mapping[str, Token] | None = None
) -> Iterator[Token]:
    """The tokens of ``text``. ``states`` maps a parser state to what it accepts, and
    ``parser_state.state_stack[-1]`` is the parser's state whenever the next token is read.

    A punctuation kind in ``unread`` is yielded as the token given there, with no position: for a
    parse that nothing reads these tokens from (Lark's tree builder drops them) and that goes back
    to the positioned tokens when it meets an error.
    """
    state_stack = parser_state.state_stack
    unread = unread or {}
    line, line_start, position, end = 1, 0, 0, len(text)
    match, count_newlines, find_newline, new_str = _TOKEN.match, text.count, text.rfind, _new_str
    while position < end:
        found = match(text, position)
        if found is None:
            # Only whitespace can precede a character no token starts with.
            stop = end - len(text[position:].lstrip(" \t\f\r\n"))
            newlines = count_newlines("\n", position, stop)
            if newlines:
                line, line_start = line + newlines, find_newline("\n", position, stop) + 1
            accepts = set(states[state_stack[-1]])
            raise UnexpectedCharacters(text, stop, line, stop - line_start + 1, allowed=accepts, state=parser_state)
        kind = found.lastgroup
        start = found.start(kind)
        if start != position:
            newlines = count_newlines("\n", position, start)
            if newlines:
                line, line_start = line + newlines, find_newline("\n", position, start) + 1
        position = found.end()
        if kind in unread:
            yield unread[kind]
            continue
        if kind == "END":
            return
        value = found.group(kind)
        column = start - line_start + 1
        if kind == "NAME":
            accepts = states[state_stack[-1]]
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
        elif kind == "COMMENT" and on_comment is None:
            continue
        # A Lark token on one line, its slots set here (Lark's ``Token(...)`` costs twice as much).
        token = new_str(Token, value)
        token.type = kind
        token.value = value
        token.start_pos = start
        token.line = token.end_line = line
        token.column = column
        token.end_column = column + len(value)
        token.end_pos = position
        if kind == "COMMENT":
            on_comment(token)
            continue
        yield token
