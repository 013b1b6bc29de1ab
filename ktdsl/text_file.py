"""Reading a user's text file (script, recording): UTF-8 with a located error at the first bad byte; its numbers."""

from __future__ import annotations

from pathlib import Path

from ktdsl.errors import KtError, KtSyntaxError, SourceLocation


def read_text(path: str | Path, what: str) -> str:
    """The file's text; a missing or unreadable file raises :class:`KtError`, bad UTF-8 a located one.

    ``what`` names the kind of file in messages ("script", "recording").
    """
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as error:
        raise KtError(f"cannot read the {what} {str(path)!r}: {error.strerror}") from None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as error:
        before = data[: error.start]
        line = before.count(b"\n") + 1
        column = error.start - (before.rfind(b"\n") + 1) + 1
        source = before[before.rfind(b"\n") + 1 :].decode("utf-8", "replace")
        raise KtSyntaxError(
            f"a {what} is UTF-8 text; byte 0x{data[error.start]:02x} here is not ({error.reason})",
            SourceLocation(str(path), line, column),
            source,
        ) from None


def is_number(word: str) -> bool:
    """Whether a word of such a file reads as a number (``float`` accepts it)."""
    try:
        float(word)
    except ValueError:
        return False
    return True
