"""The language commands of ``kt``: ``check``, ``fmt`` and ``parse``, thin wrappers over ktdsl.grammar."""

from __future__ import annotations

import json
from enum import StrEnum
from pathlib import Path
from typing import Annotated

import typer

from cli.console import stderr, stdout
from ktdsl.errors import KtError, LocatedError
from ktdsl.grammar.checker import Severity, check_file
from ktdsl.grammar.formatter import format_file, format_statement
from ktdsl.grammar.parser import parse_file
from ktdsl.grammar.program import load_program
from ktdsl.grammar.writeback import atomic_write

Files = Annotated[list[Path], typer.Argument(help="Task files (.kt).", show_default=False)]


class OutputFormat(StrEnum):
    """How ``kt parse`` prints."""

    text = "text"
    json = "json"


def _fail(error: KtError) -> typer.Exit:
    stderr.print(error.render() if isinstance(error, LocatedError) else f"error: {error}")
    return typer.Exit(1)


def check(files: Files) -> None:
    """Check task files: syntax, undefined behaviours, arity, unbound variables, cycles, params, scene.

    Errors exit 1; warnings are printed but exit 0.
    """
    errors = warnings = 0
    for path in files:
        diagnostics = check_file(path)
        for diagnostic in diagnostics:
            stderr.print(diagnostic.render())
        file_errors = sum(d.severity is Severity.ERROR for d in diagnostics)
        errors += file_errors
        warnings += len(diagnostics) - file_errors
        if not file_errors:
            note = f" ({len(diagnostics)} warning{'s' * (len(diagnostics) != 1)})" if diagnostics else ""
            stdout.print(f"{path}: ok{note}")
    if errors:
        stderr.print(f"{errors} error{'s' * (errors != 1)}, {warnings} warning{'s' * (warnings != 1)}")
        raise typer.Exit(1)


def fmt(
    files: Files,
    check: Annotated[bool, typer.Option("--check", help="Exit 1 and list the files that are not formatted.")] = False,
    write: Annotated[bool, typer.Option("--write", help="Rewrite the files in place (atomically).")] = False,
) -> None:
    """Print task files in canonical form (comments kept), or --check or --write them."""
    if check and write:
        raise typer.BadParameter("use either --check or --write, not both")
    unformatted: list[Path] = []
    for path in files:
        try:
            # Parsed first: the parser reports a file that is not UTF-8 with its place.
            formatted = format_file(parse_file(path))
            text = path.read_text(encoding="utf-8")
        except KtError as error:
            raise _fail(error) from None
        except OSError as error:
            raise _fail(KtError(f"cannot read {path}: {error.strerror}")) from None
        if check:
            if formatted != text:
                unformatted.append(path)
        elif write:
            if formatted != text:
                atomic_write(path, formatted)
                stderr.print(f"reformatted {path}")
        else:
            typer.echo(formatted, nl=False)
    if unformatted:
        for path in unformatted:
            stderr.print(f"would reformat {path}")
        raise typer.Exit(1)


def parse(
    file: Annotated[Path, typer.Argument(help="A task file (.kt).", show_default=False)],
    output: Annotated[OutputFormat, typer.Option("--format", help="text: located statements; json: the model.")] = (
        OutputFormat.text
    ),
    program: Annotated[
        bool, typer.Option("--program", help="The whole program: prelude, includes, root, params.")
    ] = False,
) -> None:
    """Print what a task file means: its statements with their positions, or the model as JSON."""
    try:
        loaded = load_program(file) if program else None
        files = loaded.files if loaded else (parse_file(file),)
    except KtError as error:
        raise _fail(error) from None
    if output is OutputFormat.json:
        if loaded is None:
            typer.echo(files[0].model_dump_json(indent=2))
            return
        document = {
            "task": loaded.task.model_dump(mode="json") if loaded.task else None,
            "scene": str(loaded.scene) if loaded.scene else None,
            "params": loaded.params.model_dump(mode="json"),
            "files": [f.model_dump(mode="json") for f in files],
        }
        typer.echo(json.dumps(document, indent=2))
        return
    for task_file in files:
        for statement in task_file.statements:
            span = statement.span
            first_line = format_statement(statement).split("\n")[0]
            stdout.print(f"{span.path}:{span.line}:{span.column}: {statement.kind}: {first_line}")


def register(app: typer.Typer) -> None:
    """Adds the language commands to the ``kt`` app."""
    app.command("check")(check)
    app.command("fmt")(fmt)
    app.command("parse")(parse)
