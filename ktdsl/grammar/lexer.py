"""The tokenizer Lark's LALR parser reads from: compiled regular expressions, keywords by context.

Lark's own contextual lexer spends about half of a large parse building tokens; this one does the
same job (same terminal names as ``grammar.lark``) with one ``re`` match per token
(:func:`tokens`, for Lark's loop) or one ``findall`` per line (:func:`line_tokens`, for the parser's
fast loop). A keyword such as ``open`` is a keyword only where the parser state accepts it and not
an atom, so ``gripper(open)`` is the atom ``open`` while ``open take(Obj) -> ...`` starts an open task.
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
    text: str, states, parser_state, on_comment=None, unread: Mapping[str, Token] | None = None,
    start: tuple[int, int, int, int] | None = None,
) -> Iterator[Token]:
    """The tokens of ``text``. ``states`` maps a parser state to what it accepts, and
    ``parser_state.state_stack[-1]`` is the parser's state whenever the next token is read.

    A punctuation kind in ``unread`` is yielded as the token given there, with no position: for a
    parse that nothing reads these tokens from (Lark's tree builder drops them) and that goes back
    to the positioned tokens when it meets an error. ``start`` is ``(position, end, line, line
    start)`` to tokenize only ``text[position:end]``, which lies on that line.
    """
    state_stack = parser_state.state_stack
    unread = unread or {}
    position, end, line, line_start = start or (0, len(text), 1, 0)
    match, count_newlines, find_newline, new_str = _TOKEN.match, text.count, text.rfind, _new_str
    while position < end:
        found = match(text, position, end)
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


_NAME = "[A-Za-z0-9_]*+"
_CANDIDATE = re.compile(
    r"""([ \t\f\r]*+)
    ( ->|>=|[()\[\],.&|~:=]
    | (?:{keywords})(?![A-Za-z0-9_])
    | [a-z]{name}\(
    | [A-Za-z_]{name}\.[a-z]{name}
    | [A-Za-z_]{name}
    | -?[0-9]+(?:\.[0-9]+)?(?:[eE][-+]?[0-9]+)?
    | "(?:\\.|[^"\\])*"
    | %.*
    | .)""".format(keywords="|".join(KEYWORDS), name=_NAME),
    re.VERBOSE,
)
"""One line's candidate tokens, as ``(space, candidate)``.

The alternatives are ordered so that the parser state decides only a keyword, ``take(`` and
``hand.free``: a keyword is its own candidate, so any other name is never a keyword, never
followed by ``(`` and never by ``.attribute``. Every token lies on one line (a string or a comment
stops at the newline). The last alternative is a character no token starts with."""
_NAME_START = frozenset("ABCDEFGHIJKLMNOPQRSTUVWXYZ_abcdefghijklmnopqrstuvwxyz")
_NUMBER_START = frozenset("-0123456789")


def line_tokens(
    text: str, states, parser_state, on_comment=None, unread: Mapping[str, Token] | None = None, end=None
) -> Iterator[Token]:
    """The tokens :func:`tokens` makes of ``text``, from one ``findall`` per line (half its cost).

    A token has its kind, value, line and column only, which is all the parser's callbacks read.
    Where the parser takes an atom but not ``take(``, ``dmp(`` is ``dmp`` and ``(``; wherever else the
    state must split a candidate or join it with the next (``gripper(open)``, ``true.false``), the
    rest of the line goes through :func:`tokens`, so every case is decided by the same rule. ``end``,
    if given, is the last token (the parser's end of input).
    """
    state_stack = parser_state.state_stack
    unread = unread or {}
    shared = {mark: unread[kind] for mark, kind in PUNCTUATION.items() if kind in unread}
    placed = {mark: kind for mark, kind in PUNCTUATION.items() if kind not in unread}
    new_str, candidates, keyword_kind = _new_str, _CANDIDATE.findall, KEYWORDS.get
    line_start = 0
    for number, line in enumerate(text.split("\n"), 1):
        column = 1
        for space, value in candidates(line):
            if space:
                column += len(space)
            token = shared.get(value)
            if token is not None:
                yield token
                column += len(value)
                continue
            kind = placed.get(value)
            if kind is None:
                first = value[0]
                if first in _NAME_START:
                    if value[-1] == "(":
                        if "FUNCTOR" in states[state_stack[-1]]:
                            kind = "FUNCTOR"
                        else:
                            # `dmp(` where the parser takes an atom and then `(`.
                            token = new_str(Token, value[:-1])
                            token.type, token.value, token.line, token.column = "ATOM", value[:-1], number, column
                            yield token
                            column += len(value) - 1
                            value = "("
                            token = shared.get(value)
                            if token is not None:
                                yield token
                                column += 1
                                continue
                            kind = placed[value]
                    elif "." in value:
                        if "STATE" not in states[state_stack[-1]]:
                            break
                        kind = "STATE"
                    elif value < "a":
                        kind = "VAR"
                    else:
                        kind = keyword_kind(value)
                        if kind is None:
                            kind = "ATOM"
                        else:
                            accepts = states[state_stack[-1]]
                            if kind not in accepts and "ATOM" in accepts:
                                if line[column - 1 + len(value) : column + len(value)] in ("(", "."):
                                    break
                                kind = "ATOM"
                elif first in _NUMBER_START and value != "-":
                    kind = "NUMBER"
                elif first == '"' and len(value) > 1:
                    kind = "STRING"
                elif first == "%":
                    # The comment is the rest of the line.
                    if on_comment is not None:
                        start = line_start + column - 1
                        on_comment(Token("COMMENT", value, start, number, column, number, column + len(value),
                                         start + len(value)))
                    continue
                else:
                    break
            token = new_str(Token, value)
            token.type = kind
            token.value = value
            token.line = number
            token.column = column
            yield token
            column += len(value)
        else:
            line_start += len(line) + 1
            continue
        yield from tokens(text, states, parser_state, on_comment, unread,
                          (line_start + column - 1, line_start + len(line), number, line_start))
        line_start += len(line) + 1
    if end is not None:
        yield end
