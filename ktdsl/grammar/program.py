"""A whole program: the prelude, a root task file and its includes, merged in load order."""

from __future__ import annotations

import os
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, replace
from pathlib import Path

from pydantic import ValidationError

from ktdsl.errors import KtSemanticError, SourceLocation
from ktdsl.grammar import model
from ktdsl.grammar.params import Params
from ktdsl.grammar.parser import parse_file, source_line

PRELUDE = Path(__file__).with_name("prelude.kt")


@dataclass(frozen=True)
class Program:
    """Everything the runtime builds its long-term memory from, statements in load order.

    Load order is the prelude, then each include depth-first (an include's own includes before it),
    then the root file. A file included twice is loaded once.
    """

    root: model.TaskFile
    files: tuple[model.TaskFile, ...]
    """Prelude, includes, root."""
    task: model.Term | None
    """The root behaviour (``task ...``) of the root file, if it declares one."""
    scene: Path | None
    """The root file's scene, resolved relative to the root file."""
    robot: str | None
    """The root file's ``robot "NAME".``, if it names one."""
    params: Params
    """Defaults overridden by every valid ``param``, later files winning (invalid ones are left to the checker)."""
    schemas: tuple[model.Schema, ...]
    open_tasks: tuple[model.OpenTask, ...]
    human_tasks: tuple[model.HumanTask, ...]
    primitives: tuple[model.Primitive, ...]
    rules: tuple[model.Rule, ...]

    def with_params(self, values: Mapping[str, float]) -> Program:
        """This program with ``values`` overriding its params (a sweep's point), its files left as they are."""
        return replace(self, params=self.params.overridden(values)) if values else self

    def origin(self, statement: model.Node) -> Path:
        """The file a statement (or any node) was parsed from."""
        return Path(statement.span.path)

    def statements(self) -> tuple[model.Statement, ...]:
        """Every statement of every file, in load order."""
        return tuple(statement for file in self.files for statement in file.statements)


def load_program(path: str | Path) -> Program:
    """Parses ``path``, its includes (recursively, relative to the including file) and the prelude.

    Raises a located :class:`KtSyntaxError` for bad text and a located :class:`KtSemanticError` for
    an include that does not exist or that includes itself in a loop. Other mistakes are reported
    by :func:`ktdsl.grammar.checker.check_program`.
    """
    root = parse_file(path)
    files: list[model.TaskFile] = [parse_file(PRELUDE)]
    _load_includes(root, files, seen={_key(PRELUDE), _key(Path(path))}, stack=[_key(Path(path))])
    files.append(root)
    statements = [statement for file in files for statement in file.statements]
    task = next((s.root for s in root.statements if isinstance(s, model.TaskDecl)), None)
    scene = next((s for s in root.statements if isinstance(s, model.Scene)), None)
    robot = next((s.name for s in root.statements if isinstance(s, model.Robot)), None)
    return Program(
        root=root,
        files=tuple(files),
        task=task,
        scene=resolve(root.path, scene.path) if scene else None,
        robot=robot,
        params=_params(s for s in statements if isinstance(s, model.Param)),
        schemas=tuple(s for s in statements if isinstance(s, model.Schema)),
        open_tasks=tuple(s for s in statements if isinstance(s, model.OpenTask)),
        human_tasks=tuple(s for s in statements if isinstance(s, model.HumanTask)),
        primitives=tuple(s for s in statements if isinstance(s, model.Primitive)),
        rules=tuple(s for s in statements if isinstance(s, model.Rule)),
    )


def resolve(including: str, relative: str) -> Path:
    """A path written in ``including`` (relative to that file's folder), normalised but not made absolute."""
    return Path(os.path.normpath(Path(including).parent / relative))


def _key(path: Path) -> Path:
    return path.resolve()


def _load_includes(file: model.TaskFile, files: list[model.TaskFile], seen: set[Path], stack: list[Path]) -> None:
    for statement in file.statements:
        if not isinstance(statement, model.Include):
            continue
        target = resolve(file.path, statement.path)
        key = _key(target)
        if key in stack:
            chain = " -> ".join([*(str(p.name) for p in stack[stack.index(key) :]), target.name])
            raise _located(f"include loop: {chain}", statement)
        if key in seen:
            continue
        if not target.is_file():
            raise _located(f"included file '{statement.path}' does not exist (looked for {target})", statement)
        included = parse_file(target)
        seen.add(key)
        _load_includes(included, files, seen, [*stack, key])
        files.append(included)


def _located(message: str, node: model.Node) -> KtSemanticError:
    span = node.span
    line = None
    try:
        line = source_line(Path(span.path).read_text(encoding="utf-8"), span.line)
    except OSError:
        pass
    return KtSemanticError(message, SourceLocation(span.path, span.line, span.column), line)


def _params(statements: Iterable[model.Param]) -> Params:
    """Defaults overridden by each param in order; one that does not validate is skipped (the checker reports it)."""
    values: dict[str, object] = {}
    for statement in statements:
        try:
            Params.model_validate({**values, statement.name: statement.value}, strict=True)
        except ValidationError:
            continue
        values[statement.name] = statement.value
    return Params.model_validate(values, strict=True)
