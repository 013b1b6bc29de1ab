"""Friendly syntax-error messages: what was expected, and the usual mistakes named as such."""

from __future__ import annotations

from collections.abc import Callable

from lark.exceptions import UnexpectedCharacters, UnexpectedInput, UnexpectedToken

KEYWORDS = ("include", "scene", "robot", "param", "task", "schema", "open", "human", "primitive", "on", "expect")
STATEMENT_START = {word.upper() for word in KEYWORDS}

# Readable names of terminals, in the order they are listed in "expected ..." messages.
TERMINAL_NAMES = {
    "DOT": "'.'",
    "COMMA": "','",
    "RPAR": "')'",
    "RSQB": "']'",
    "LPAR": "'('",
    "LSQB": "'['",
    "ARROW": "'->'",
    "GE": "'>='",
    "EQUAL": "'='",
    "COLON": "':'",
    "AMPERSAND": "'&'",
    "VBAR": "'|'",
    "TILDE": "'~'",
    "TRUE": "'true'",
    "FALSE": "'false'",
    "ASSIGN": "'assign'",
    "ATOM": "an atom (a lower-case name)",
    "VAR": "a variable (an upper-case name)",
    "NUMBER": "a number",
    "STRING": 'a string in double quotes',
    **{word.upper(): f"'{word}'" for word in KEYWORDS},
    "$END": "end of file",
}
_ORDER = {name: rank for rank, name in enumerate(TERMINAL_NAMES)}

SCHEMA_SHAPE = "schema(Head, [(Child, Releaser), ...], Post)"

# Known mistakes, matched by parser state with ``UnexpectedInput.match_examples``.
EXAMPLES: dict[str, list[str]] = {
    "missing releaser: a schema child is a (behaviour, releaser) pair; write `true` if it is always enabled": [
        "schema(a, [(b)], true).",
        "schema(a, [(b(c))], true).",
        "schema(a, [(b, true), (c)], true).",
        "schema(a, [(b, true), (c(d))], true).",
        "schema(a, [(b, true), (c, true), (d)], true).",
    ],
    "missing ',' between two schema children": [
        "schema(a, [(b, true) (c, true)], true).",
        "schema(a, [(b, true), (c, true) (d, true)], true).",
    ],
    f"a schema child is a (behaviour, releaser) pair in parentheses: {SCHEMA_SHAPE}"
    " (or is the ']' missing?)": [
        "schema(a, [b], true).",
        "schema(a, [b(c)], true).",
        "schema(a, [(b, true), c], true).",
        "schema(a, [(b, true), C], true).",
        "schema(a, [(b, true), (c, true), d], true).",
    ],
    f"missing post-condition: a schema is {SCHEMA_SHAPE}": [
        "schema(a, [(b, true)]).",
        "schema(a, [(b, true), (c, true)]).",
        "schema(a, [(b, true), (c, true), (d, true)]).",
        "schema(a, []).",
    ],
    f"a schema's children are a list in square brackets: {SCHEMA_SHAPE}": [
        "schema(a, (b, true), true).",
        "schema(a, b, true).",
    ],
    "missing '->' before the post-condition: open head(Target) -> Post.": [
        "open a b.c.",
        "open a(b) b.c.",
        "human a b.c.",
        "human a(b) b.c.",
    ],
    "missing '=' after the primitive's name: primitive seg(target) = kind(key: value, ...).": [
        "primitive a(b) linear().",
        "primitive a linear().",
    ],
    "missing ':' after the world rule's event and guards: on event, guard, ...: effect, ....": [
        "on a b.c.",
        "on a(b) b.c.",
        "on a, b(c) b.c.",
        "on a, b(c), d(e) b.c.",
    ],
}


def describe_syntax_error(
    error: UnexpectedInput, text: str, parse_example: Callable[[str], object]
) -> tuple[str, int, int]:
    """The message, line and column for a Lark error on ``text``."""
    if isinstance(error, UnexpectedCharacters):
        return _bad_character(error, text)
    assert isinstance(error, UnexpectedToken)
    token = error.token
    at_end = token.type == "$END"
    offset = len(text) if at_end else token.start_pos
    line, column = (_code_end(text, offset) if at_end else (token.line, token.column))
    expected = set(error.accepts or error.expected)
    found = "end of file" if at_end else _describe_token(token.type, str(token))

    if not at_end and token.type in ("RPAR", "RSQB") and token.type not in expected:
        message = _unbalanced_closer(text, offset, str(token))
        if message:
            return message, line, column
    if (at_end or token.type in STATEMENT_START or token.type == "DOT") and expected & {"RPAR", "RSQB"}:
        opener = _open_bracket(text, offset)
        if opener:
            char, open_line, open_column = opener
            closer = ")" if char == "(" else "]"
            return (
                f"unbalanced '{char}' opened at {open_line}:{open_column}: expected '{closer}' before {found}",
                line,
                column,
            )
    if "DOT" in expected and (at_end or token.type in STATEMENT_START or token.line > _code_end(text, offset)[0]):
        end_line, end_column = _code_end(text, offset)
        return f"missing '.' at the end of the statement (before {found})", end_line, end_column
    if not at_end and str(token) in ("and", "or", "not"):
        return f"'{token}' is not an operator: write '&' for and, '|' for or, '~' for not", line, column
    if token.type == "VAR" and "ATOM" in expected and "VAR" not in expected:
        return (
            f"'{token}' starts with an upper-case letter, so it is a variable, but an atom is expected here;"
            f" write '{str(token)[0].lower() + str(token)[1:]}'",
            line,
            column,
        )
    if token.type in ("ATOM", "VAR") and expected <= STATEMENT_START | {"$END"}:
        return (
            f"'{token}' does not start a statement; expected one of: {', '.join(KEYWORDS)}",
            line,
            column,
        )
    label = _match_examples(error, parse_example)
    if label:
        return label, line, column
    return f"unexpected {found}; expected {_expected_list(expected)}", line, column


def _match_examples(error: UnexpectedToken, parse_example: Callable[[str], object]) -> str | None:
    """The label of the first example that fails in the same parser state expecting the same tokens.

    This is ``UnexpectedInput.match_examples(..., use_accepts=True)``; lark 1.3.1's own version
    crashes in a debug log line when two states' accepted tokens differ, so it is done here.
    """
    for label, examples in EXAMPLES.items():
        for example in examples:
            try:
                parse_example(example)
            except UnexpectedToken as other:
                if other.state == error.state and other.accepts == error.accepts:
                    return label
            except UnexpectedInput:
                continue
    return None


def _bad_character(error: UnexpectedCharacters, text: str) -> tuple[str, int, int]:
    char = error.char
    if char == '"':
        return "unterminated string: a string ends with '\"' on the same line", error.line, error.column
    if char == "!":
        return "'!' is not an operator: write '~' for not", error.line, error.column
    if char == "'":
        return "strings use double quotes: \"...\"", error.line, error.column
    expected = {name for name in error.allowed or () if name in TERMINAL_NAMES}
    hint = f"; expected {_expected_list(expected)}" if expected else ""
    return f"unexpected character '{char}'{hint}", error.line, error.column


def _describe_token(kind: str, value: str) -> str:
    if kind in ("ATOM", "VAR", "NUMBER", "STRING"):
        return f"{TERMINAL_NAMES[kind].split(' (')[0].removeprefix('an ').removeprefix('a ')} '{value}'"
    return TERMINAL_NAMES.get(kind, f"'{value}'")


def _expected_list(expected: set[str]) -> str:
    names = [TERMINAL_NAMES[name] for name in sorted(expected, key=lambda n: _ORDER.get(n, 99)) if name in _ORDER]
    if not names:
        return "something else"
    return names[0] if len(names) == 1 else "one of: " + ", ".join(names)


def _code_lines(text: str) -> list[str]:
    """Each line with its comment removed (a ``%`` outside a string starts a comment)."""
    lines = []
    for line in text.split("\n"):
        in_string = False
        cut = len(line)
        for i, ch in enumerate(line):
            if ch == '"' and (i == 0 or line[i - 1] != "\\"):
                in_string = not in_string
            elif ch == "%" and not in_string:
                cut = i
                break
        lines.append(line[:cut])
    return lines


def _code_end(text: str, offset: int) -> tuple[int, int]:
    """Line and column just after the last code character before ``offset`` (where a '.' belongs)."""
    lines = _code_lines(text[:offset])
    for index in range(len(lines) - 1, -1, -1):
        code = lines[index].rstrip()
        if code:
            return index + 1, len(code) + 1
    return 1, 1


def _brackets(text: str, offset: int) -> tuple[list[tuple[str, int, int]], tuple[str, int, int] | None]:
    """Brackets still open before ``offset``, and the first closer that matched nothing, if any."""
    stack: list[tuple[str, int, int]] = []
    for number, code in enumerate(_code_lines(text[:offset]), start=1):
        in_string = False
        for i, ch in enumerate(code):
            if ch == '"' and (i == 0 or code[i - 1] != "\\"):
                in_string = not in_string
            elif in_string:
                continue
            elif ch in "([":
                stack.append((ch, number, i + 1))
            elif ch in ")]":
                if not stack or stack[-1][0] != ("(" if ch == ")" else "["):
                    return stack, (ch, number, i + 1)
                stack.pop()
    return stack, None


def _open_bracket(text: str, offset: int) -> tuple[str, int, int] | None:
    stack, _ = _brackets(text, offset)
    return stack[-1] if stack else None


def _unbalanced_closer(text: str, offset: int, closer: str) -> str | None:
    stack, _ = _brackets(text, offset)
    if not stack:
        return f"unbalanced '{closer}': no bracket is open here"
    char, line, column = stack[-1]
    if (char == "(") != (closer == ")"):
        return f"unbalanced '{closer}': the innermost open bracket is '{char}' at {line}:{column}"
    return None
