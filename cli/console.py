"""The consoles every ``kt`` command prints through, and how an input error ends a command."""

from __future__ import annotations

import typer
from rich.console import Console

from ktdsl.errors import KtError, LocatedError

# Diagnostics quote the user's own text: brackets ("[x, y, z]") must not read as markup, nor ":x:" (in
# "root:x:0:0") as an emoji code. No wrapping, so carets stay under columns.
stderr = Console(stderr=True, markup=False, emoji=False, highlight=False, soft_wrap=True)
stdout = Console(markup=False, emoji=False, highlight=False, soft_wrap=True)


def fail(error: KtError) -> typer.Exit:
    """Print ``error`` as the user should see it (located errors with their caret) and exit 1."""
    stderr.print(error.render() if isinstance(error, LocatedError) else f"error: {error}")
    return typer.Exit(1)


def note(text: str) -> None:
    """Housekeeping the user should know of (a stale temporary file removed), on stderr."""
    stderr.print(f"note: {text}")
