"""``kt run``: a thin wrapper over :func:`ktdsl.robot.manager.execution.run_task`, with speech on stdin."""

from __future__ import annotations

import json
import sys
from contextlib import nullcontext
from enum import StrEnum
from pathlib import Path
from typing import Annotated

import typer

from cli.console import fail, note, stderr, stdout
from cli.media_options import PlotOption, SnapshotsOption, VideoOption, WMSvgOption, media_probe
from cli.robots.option import RobotOption
from ktdsl.errors import KtError

PosesOption = Annotated[
    str | None,
    typer.Option(help="With --connect: the objects' poses, a .json/.yaml file or a module:function hook "
                      "(default: the scene's placement under --seed, objects not physical)."),
]
"""``--poses`` of ``kt run`` and ``kt teach`` on a connected arm (docs/franka.md)."""
LibraryOption = Annotated[
    Path | None,
    typer.Option(help="An included file to learn into instead of FILE, so other tasks re-use the skills."),
]
"""``--library`` of ``kt teach`` and of ``kt run``, which teaches when the robot asks (``--demo``)."""
ForceOption = Annotated[
    bool, typer.Option("--force", help="Store what is taught even if it fails its expects (with a warning).")
]
"""``--force`` of ``kt teach`` and of ``kt run`` (a teaching round, with ``--demo``)."""


class RunFormat(StrEnum):
    text = "text"
    json = "json"


class LiveMode(StrEnum):
    status = "status"
    tree = "tree"
    off = "off"


def run(
    file: Annotated[Path, typer.Argument(help="The task file (.kt) to run.")],
    seed: Annotated[int, typer.Option(min=0, help="Fixes object placement and the run.")] = 0,
    output: Annotated[RunFormat, typer.Option("--format", help="text, or one JSON object.")] = RunFormat.text,
    speed: Annotated[
        float, typer.Option(min=0.1, max=10.0, help="Speed-up of near-object motions over the demonstration.")
    ] = 1.5,
    max_time: Annotated[float, typer.Option(min=0.01, help="Sim s after which the run is stopped and judged.")] = 600.0,
    scenario: Annotated[
        Path | None, typer.Option(help="What the person does and says meanwhile (scenarios/*.scn).")
    ] = None,
    demo: Annotated[
        Path | None, typer.Option(help="A demonstration the simulated teacher gives when the robot asks for help.")
    ] = None,
    library: LibraryOption = None,
    video: VideoOption = None,
    snapshots: SnapshotsOption = None,
    plot: PlotOption = None,
    wm_svg: WMSvgOption = None,
    live: Annotated[
        LiveMode,
        typer.Option(help="On a terminal: a status view (status), the whole WM tree (tree), or plain lines (off)."),
    ] = LiveMode.status,
    force: ForceOption = False,
    connect: Annotated[
        str | None, typer.Option(help="Run on a real Franka (or franky-sim) at franka://HOST instead of simulating.")
    ] = None,
    poses: PosesOption = None,
    robot: RobotOption = None,
    faults: Annotated[
        str | None,
        typer.Option(help="What goes wrong: a fault file, or fault lines separated by ';' (docs/demo-format.md)."),
    ] = None,
) -> None:
    """Run FILE in simulation. Speech lines on stdin: teach, done, open, close, stop, repeat, an object name.

    A line may start with @<sim seconds> to say it at that time (piped scripts are then deterministic);
    from a terminal, lines apply as they are typed and the simulation runs in real time. The robot answers
    each line it acts on (`robot:` lines); on a terminal a live view shows what it is doing (--live).
    """
    from cli.terminal.live_view import LiveView, robot_line
    from cli.terminal.typed_speech import TypedSpeech
    from ktdsl.robot.manager.execution import TeachingRefused, run_task
    from ktdsl.robot.manager.session import each_step
    from ktdsl.robot.people.fault_script import load_faults
    from ktdsl.robot.people.speech_input import SpeechSchedule, parse_lines

    try:
        injected = load_faults(faults) if faults is not None else ()
    except KtError as error:
        raise fail(error) from None
    if connect is not None:
        simulated_only = {"--scenario": scenario, "--demo": demo, "--library": library, "--video": video,
                          "--snapshots": snapshots, "--plot": plot, "--wm-svg": wm_svg,
                          "--faults": faults}
        given = [flag for flag, value in simulated_only.items() if value is not None]
        if given:
            raise typer.BadParameter(f"{', '.join(given)} need(s) the simulation; a --connect run has no simulated "
                                     "world or person")
        run_on_arm(file, connect, poses, seed, speed, max_time, output)
        return
    if poses is not None:
        raise typer.BadParameter("--poses says where the objects are for a real arm; give it with --connect")
    interactive = sys.stdin is not None and sys.stdin.isatty()
    # The view redraws in place, so only on a terminal; piped output keeps one line per event.
    viewing = live is not LiveMode.off and output is RunFormat.text and stdout.is_terminal
    typed = None
    if interactive:
        schedule = SpeechSchedule()
        if viewing:
            typed = TypedSpeech(sys.stdin, schedule)
        else:
            schedule.follow(sys.stdin)
    else:
        lines, problems = parse_lines(sys.stdin.read().splitlines() if sys.stdin is not None else [])
        schedule = SpeechSchedule(lines)
        schedule.problems.extend(problems)
    view = LiveView(stdout, tree=live is LiveMode.tree, typed=typed) if viewing else None

    def said(announcement) -> None:
        if view is not None:
            view.said(announcement)
        elif output is RunFormat.text:
            stdout.print(robot_line(announcement))

    probe = None
    try:
        with typed or nullcontext(), view or nullcontext(), \
                media_probe(f"{file.name} seed {seed}", False, video, snapshots, plot, wm_svg) as probe:
            report = run_task(file, seed=seed, speech=schedule, speed=speed, realtime=interactive, max_time=max_time,
                              on_announce=said, scenario=scenario, demo=demo, library=library, force=force,
                              on_note=note, robot=robot, faults=injected,
                              on_step=each_step(view.on_step if view is not None else None,
                                                None if probe is None else probe.on_step))
    except TeachingRefused as refused:
        stderr.print(f"error: {refused}")
        raise typer.Exit(3) from None
    except KtError as error:
        raise fail(error) from None
    written = [] if probe is None else probe.written
    for problem in report.speech_problems:
        stderr.print(problem.render())
    for problem in report.diagnostics:
        if problem.kind == "supervisor":
            stderr.print(f"warning: {problem.render()}")
    if report.stalled is not None:
        stderr.print(f"stopped: {report.stalled}")
    for taught in report.rounds:
        if taught.forced:
            failed = "; ".join(f"{v.name}: {v.detail}" for v in taught.verdicts if not v.passed)
            stderr.print(f"warning: the round taught {taught.start:.1f}-{taught.end:.1f} s failed ({failed}) "
                         "and was stored anyway (--force)")
    if output is RunFormat.json:
        document = report.to_json()
        if probe is not None:
            document["media"] = [str(path) for path in written]
        stdout.print(json.dumps(document, indent=2))
    else:
        stdout.print(f"\n{'SUCCESS' if report.success else 'FAILURE'}: {file} seed {seed}, "
                     f"{report.sim_time_s:.1f} s of simulation")
        for verdict, cause in zip(report.verdicts, report.causes, strict=True):
            stdout.print(f"  [{'x' if verdict.passed else ' '}] {verdict.name}: {verdict.detail}")
            if not verdict.passed:
                stdout.print(f"        likely cause: {cause.render() if cause else 'nothing recorded explains it'}")
        stdout.print("  order: " + ", ".join(report.order))
        if report.limits is not None:
            stdout.print(f"  limits: {report.limits.render()}")
        for injected_fault in report.faults:
            stdout.print(f"  fault {injected_fault.time:7.2f} s: {injected_fault.text}")
        if report.teaching_time:
            rounds = report.teaching_rounds
            spans = "" if len(rounds) < 2 else " in " + ", ".join(f"{a:.1f}-{b:.1f} s" for a, b in rounds)
            stdout.print(f"  taught during the run: {report.teaching_time:.1f} s from 'teach' to 'done'{spans}")
        for subtask in report.subtasks:
            if subtask.start is not None and subtask.end is not None:
                stdout.print(f"  {subtask.name:<18} {subtask.start:7.2f} -> {subtask.end:7.2f} s "
                             f"({subtask.end - subtask.start:5.1f} s){'' if subtask.success else '  FAILED'}")
    recorded = [d for d in report.diagnostics if d.kind != "supervisor"]
    if recorded and not report.success and output is RunFormat.text:
        stdout.print("  recorded during the run:")
        for event in recorded:
            stdout.print(f"    {event.render()}")
    if report.diff and output is RunFormat.text:
        stdout.print(report.diff)
    if output is RunFormat.text:
        for path in written:
            stdout.print(f"wrote {path}")
    raise typer.Exit(0 if report.success else 3)


def run_on_arm(file: Path, connect: str, poses: str | None, seed: int, speed: float, max_time: float,
               output: RunFormat) -> None:
    """``kt run --connect``: the taught task on a Franka; speech lines apply as they arrive on stdin."""
    from ktdsl.robot.franka.arm import ConnectionLost
    from ktdsl.robot.manager.connected import Connection, run_connected

    address, schedule = arm_and_speech(connect)

    def said(time: float, text: str) -> None:
        if output is RunFormat.text:
            stdout.print(f"{time:7.2f} s  robot: {text}")

    if output is RunFormat.text:
        stdout.print(f"connecting to {address} to run {file}")
    try:
        report = run_connected(file, Connection(address, poses, seed, schedule), speed=speed, max_time=max_time,
                               on_announce=said)
    except ConnectionLost as lost:
        stderr.print(f"error: {lost}; the run stopped and nothing was written")
        raise typer.Exit(3) from None
    except KtError as error:
        raise fail(error) from None
    except KeyboardInterrupt:
        stderr.print("interrupted: the arm was brought to rest; nothing was written")
        raise typer.Exit(130) from None
    for problem in schedule.problems:
        stderr.print(problem.render())
    for problem in report.diagnostics:
        stderr.print(f"warning: {problem}")
    if output is RunFormat.json:
        stdout.print(json.dumps(report.to_json(), indent=2))
    else:
        stdout.print(f"\n{'ACCOMPLISHED' if report.accomplished else 'NOT ACCOMPLISHED'}: {file} on {address}, "
                     f"{report.time_s:.1f} s (nothing is judged physically on a real arm)")
        stdout.print("  order: " + ", ".join(report.order))
        for done_at, name, error, lag in report.reached:
            stdout.print(f"  {name:<16} done at {done_at:7.2f} s: TCP {error * 1000:5.1f} mm from its goal, "
                         f"{lag * 1000:4.1f} mm from its set-point")
        for stop in report.stops:
            stdout.print(f"  stop at {stop.heard_at:.2f} s ({stop.speed:.2f} m/s): halted in "
                         f"{stop.robot_s * 1000:.0f} ms of robot time ({stop.wall_s * 1000:.0f} ms wall), "
                         f"then held within {stop.drift_m * 1000:.1f} mm")
    raise typer.Exit(0 if report.accomplished else 3)


def arm_and_speech(connect: str):
    """The ``--connect`` address (a bad one is a usage error) and speech that applies as it arrives on stdin."""
    from ktdsl.robot.franka.address import AddressError, parse_address
    from ktdsl.robot.people.speech_input import SpeechSchedule

    try:
        address = parse_address(connect)
    except AddressError as error:
        raise typer.BadParameter(str(error)) from None
    schedule = SpeechSchedule()
    if sys.stdin is not None:
        schedule.follow(sys.stdin)
    return address, schedule
