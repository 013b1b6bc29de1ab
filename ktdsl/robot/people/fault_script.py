"""Fault lines: what goes wrong in the world during a run (a push, an occlusion, a slip), parsed and located.

They appear in scenario scripts (``scenarios/*.scn``) and in ``kt run --faults``; the format is in
``docs/demo-format.md``. Each fault carries its own sim time (``at T``, or ``from T for D``), measured
from the run's start, so a fault line never waits for the co-worker's steps.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from ktdsl.errors import KtError, KtSyntaxError, SourceLocation
from ktdsl.robot.people.demo_script import DemoScript, Vec3, _Line, _tokens, parse_script
from ktdsl.text_file import is_number, read_text


@dataclass(frozen=True)
class Push:
    """``push OBJ by x y z at T``: the object is knocked by a displacement, m, world axes (what it holds comes too)."""

    obj: str
    by: Vec3
    at: float


@dataclass(frozen=True)
class MoveObject:
    """``move OBJ to x y at T``: the person sets the object down at world ``x y``, m, on the table."""

    obj: str
    to: tuple[float, float]
    at: float


@dataclass(frozen=True)
class Occlude:
    """``occlude OBJ from T for D``: perception sees nothing of the object; its last pose stays, flagged stale."""

    obj: str
    start: float
    duration: float


@dataclass(frozen=True)
class Noise:
    """``noise OBJ σ from T for D``: Gaussian noise of σ m on each coordinate of the perceived position."""

    obj: str
    sigma: float
    start: float
    duration: float


@dataclass(frozen=True)
class Slip:
    """``slip at T``: the held object slides out of the fingers and falls (nothing happens if nothing is held)."""

    at: float


@dataclass(frozen=True)
class Shove:
    """``shove F N [along x y z] at T for D``: a force of F newtons on the hand, for D s.

    Without ``along`` it is horizontal, from the robot's base through the TCP (someone bumps the arm outwards).
    """

    force: float
    along: Vec3 | None
    start: float
    duration: float


@dataclass(frozen=True)
class Mishear:
    """``mishear P``: each line the person says is heard as a random word with probability P."""

    probability: float


Fault = Push | MoveObject | Occlude | Noise | Slip | Shove | Mishear

FAULT_VERBS = ("push", "move", "occlude", "noise", "slip", "shove", "mishear")


@dataclass(frozen=True)
class FaultLine:
    """A parsed fault and where it was written."""

    fault: Fault
    location: SourceLocation
    source_line: str

    @property
    def obj(self) -> str | None:
        """The object the fault is about, if any."""
        return getattr(self.fault, "obj", None)


def is_fault_line(tokens: list[str]) -> bool:
    """Whether a script line's words are a fault; ``move`` is one only with an object name, not a duration."""
    if not tokens or tokens[0] not in FAULT_VERBS:
        return False
    if tokens[0] != "move":
        return True
    return len(tokens) > 1 and not is_number(tokens[1])


def _time(c: _Line, what: str) -> float:
    value = c.number(what)
    if value < 0:
        c.i -= 1
        raise c.error(f"{what} must be zero or positive, got {c.tokens[c.i].text}")
    return value


def _window(c: _Line) -> tuple[float, float]:
    """``from T for D`` (``at T for D`` reads as well: the issue writes shoves that way)."""
    c.keyword("from", "at")
    start = _time(c, "a start time in seconds")
    c.keyword("for")
    return start, c.number("a duration in seconds", positive=True)


def _at(c: _Line) -> float:
    c.keyword("at")
    return _time(c, "a time in seconds")


def parse_fault(c: _Line) -> Fault:
    """One fault from a line cursor at its verb; raises a located :class:`KtSyntaxError`."""
    verb = c.keyword(*FAULT_VERBS)
    if verb == "push":
        obj = c.name("an object name")
        c.keyword("by")
        return Push(obj, c.vec3("displacement"), _at(c))
    if verb == "move":
        obj = c.name("an object name")
        c.keyword("to")
        to = (c.number("a world x in metres"), c.number("a world y in metres"))
        return MoveObject(obj, to, _at(c))
    if verb == "occlude":
        obj = c.name("an object name")
        return Occlude(obj, *_window(c))
    if verb == "noise":
        obj = c.name("an object name")
        sigma = c.number("a standard deviation in metres", positive=True)
        return Noise(obj, sigma, *_window(c))
    if verb == "slip":
        return Slip(_at(c))
    if verb == "shove":
        force = c.number("a force in newtons", positive=True)
        c.keyword("N")
        along = c.vec3("direction") if c.accept("along") else None
        if along is not None and not any(along):
            c.i -= 3
            raise c.error("the direction of a shove must not be 0 0 0")
        return Shove(force, along, *_window(c))
    probability = c.number("a probability")
    if not 0.0 <= probability <= 1.0:
        c.i -= 1
        raise c.error(f"a probability must be between 0 and 1, got {c.tokens[c.i].text}")
    return Mishear(probability)


def fault_line(path: str, number: int, source: str) -> FaultLine:
    """Parse one line known to be a fault (see :func:`is_fault_line`)."""
    tokens = _tokens(source)
    c = _Line(path, number, source, tokens)
    fault = parse_fault(c)
    c.end()
    return FaultLine(fault, SourceLocation(path, number, tokens[0].column), source)


def parse_faults(text: str, path: str = "<faults>") -> tuple[FaultLine, ...]:
    """Parse fault lines, one per line (``#`` comments, blank lines skipped); anything else is a located error."""
    faults: list[FaultLine] = []
    for number, source in enumerate(text.splitlines(), start=1):
        tokens = _tokens(source)
        if not tokens:
            continue
        if not is_fault_line([t.text for t in tokens]):
            raise KtSyntaxError(
                f"expected a fault ({', '.join(FAULT_VERBS)}), found {tokens[0].text!r}",
                SourceLocation(path, number, tokens[0].column),
                source,
            )
        faults.append(fault_line(path, number, source))
    return _checked(faults)


def _checked(faults: list[FaultLine]) -> tuple[FaultLine, ...]:
    mishears = [f for f in faults if isinstance(f.fault, Mishear)]
    if len(mishears) > 1:
        extra = mishears[1]
        raise KtSyntaxError("only one 'mishear' line is allowed", extra.location, extra.source_line)
    return tuple(faults)


def parse_scenario(text: str, path: str = "<string>") -> tuple[DemoScript, tuple[FaultLine, ...]]:
    """A scenario script with its fault lines taken out (line numbers kept for the rest), and those faults."""
    faults: list[FaultLine] = []
    rest: list[str] = []
    for number, source in enumerate(text.splitlines(), start=1):
        if is_fault_line([t.text for t in _tokens(source)]):
            faults.append(fault_line(path, number, source))
            rest.append("")
        else:
            rest.append(source)
    script = parse_script("\n".join(rest), path)
    return script, _checked(faults)


def load_scenario(path: str | Path) -> tuple[DemoScript, tuple[FaultLine, ...]]:
    """Read and parse a scenario script and its fault lines."""
    return parse_scenario(read_text(path, "script"), str(path))


INLINE_ORIGIN = "--faults"


def load_faults(spec: str | Path) -> tuple[FaultLine, ...]:
    """``kt run --faults SPEC``: the file SPEC if one exists, else SPEC itself as ``;``-separated fault lines.

    Inline faults are located as ``--faults:N:COL``, N counting the ``;``-separated parts from 1.
    """
    if Path(spec).is_file():
        return parse_faults(read_text(spec, "fault script"), str(spec))
    words = str(spec).split()
    if len(words) == 1 and words[0] not in FAULT_VERBS:
        raise KtError(f"--faults {spec!r}: there is no such file, and it is not a fault line "
                      f"({', '.join(FAULT_VERBS)})")
    return parse_faults("\n".join(str(spec).split(";")), INLINE_ORIGIN)
