"""``kt teach``: a thin wrapper over :func:`ktdsl.robot.manager.teaching.teach_task`."""

from __future__ import annotations

from contextlib import nullcontext
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from cli.console import fail, note, stderr, stdout
from cli.media_options import SnapshotsOption, VideoOption, WMSvgOption, media_probe
from cli.robots.option import RobotOption
from cli.run_cmd import ForceOption, LibraryOption, PosesOption
from ktdsl.errors import KtError

if TYPE_CHECKING:
    from ktdsl.robot.manager.teaching import TeachReport


def default_demo(file: Path, default: Path, robot: str | None) -> Path:
    """FILE's own demonstration, or its variant for the chosen arm's family (``coffee.franka.demo``)."""
    from ktdsl.grammar.checker import load_valid_program
    from ktdsl.robot.manager.teaching import chosen_robot, demo_for

    try:
        chosen = demo_for(default, chosen_robot(load_valid_program(file), robot))
    except KtError as error:
        raise fail(error) from None
    if chosen != default:
        note(f"teaching from {chosen}, this arm's variant of {default.name}")
    return chosen


def teach(
    file: Annotated[Path, typer.Argument(help="The task file (.kt) to teach; the learned part is written into it.")],
    demo: Annotated[
        Path | None,
        typer.Option(help="Demonstration script for the simulated teacher (default: FILE with .demo, if it exists)."),
    ] = None,
    replay: Annotated[
        Path | None, typer.Option(help="Teach from a recorded demonstration (.csv or .npz; see docs/recording.md).")
    ] = None,
    record: Annotated[
        Path | None,
        typer.Option(help="Save the simulated demonstration as a recording (.csv or .npz) for --replay."),
    ] = None,
    seed: Annotated[int, typer.Option(min=0, help="Fixes object placement and the teacher's variability.")] = 0,
    out: Annotated[
        Path | None,
        typer.Option(
            help="Write the taught file here instead of into FILE (its scene and include paths are kept as "
            "written, so they resolve from the new place)."
        ),
    ] = None,
    library: LibraryOption = None,
    fresh: Annotated[
        bool, typer.Option("--fresh", help="Ignore skills learned in included files: teach everything anew.")
    ] = False,
    quiet: Annotated[bool, typer.Option("--quiet", "-q", help="Print only the summary.")] = False,
    video: VideoOption = None,
    snapshots: SnapshotsOption = None,
    wm_svg: WMSvgOption = None,
    live: Annotated[
        bool, typer.Option("--live/--no-live", help="On a terminal, a live view of what is being recorded.")
    ] = True,
    force: ForceOption = False,
    connect: Annotated[
        str | None, typer.Option(help="Guide a real Franka (or franky-sim) at franka://HOST and teach from that.")
    ] = None,
    poses: PosesOption = None,
    duration: Annotated[
        float | None,
        typer.Option(min=0.01, help="With --connect: stop recording after this many s (else `stop` or Ctrl-C)."),
    ] = None,
    robot: RobotOption = None,
) -> None:
    """Teach FILE from one demonstration, then write what was learned back into it (see `git diff`).

    The demonstration is judged first (the file's expects, nothing knocked over or dropped): if it
    fails, nothing is written and the exit code is 3, unless --force. To guide the arm by hand, use
    `kt studio FILE`.
    """
    from cli.terminal.live_view import LiveView
    from ktdsl.robot.manager.session import each_step
    from ktdsl.robot.manager.teaching import DemonstrationRejected, teach_task

    if not file.is_file():
        raise fail(KtError(f"{file}: no such task file"))
    if connect is not None:
        given = [flag for flag, value in {"--demo": demo, "--replay": replay, "--video": video,
                                          "--snapshots": snapshots, "--wm-svg": wm_svg}.items() if value is not None]
        if given:
            raise typer.BadParameter(f"{', '.join(given)} cannot be combined with --connect: the demonstration is "
                                     "the guided arm's")
        teach_on_arm(file, connect, poses, seed, duration, record, out, library, fresh, force, quiet)
        return
    if poses is not None or duration is not None:
        raise typer.BadParameter("--poses and --duration are for a guided real arm; give them with --connect")
    # A recording is segmented without a simulation: nothing to watch.
    viewing = live and replay is None and stdout.is_terminal
    if demo is None and replay is None:
        default = file.with_suffix(".demo")
        if not default.exists():
            raise fail(KtError(f"no demonstration given and {default} does not exist; use --demo or --replay"))
        demo = default_demo(file, default, robot)

    def progress(line: str) -> None:
        if not quiet and (" segment " in line or " announce " in line or " heard " in line):
            stdout.print(line)

    if replay is not None and any(x is not None for x in (video, snapshots, wm_svg)):
        raise typer.BadParameter("--video, --snapshots and --wm-svg show a simulated demonstration; a recording "
                                 "(--replay) moves no simulated world, so give --demo with them")
    view = LiveView(stdout, teaching=True, echo_heard=False) if viewing else None
    probe = None
    try:
        with view or nullcontext(), \
                media_probe(f"{file.name} teaching", True, video, snapshots, None, wm_svg) as probe:
            report = teach_task(file, demo=demo, replay=replay, seed=seed, out=out, reuse=not fresh, library=library,
                                on_progress=progress, record=record, force=force, on_note=note, robot=robot,
                                on_step=each_step(view.on_step if view is not None else None,
                                                  None if probe is None else probe.on_step))
    except DemonstrationRejected as rejected:
        # A refused demonstration still leaves its pictures: they show what went wrong.
        for path in [] if probe is None else probe.written:
            stderr.print(f"wrote {path}")
        stderr.print(f"error: {rejected}")
        raise typer.Exit(3) from None
    except KtError as error:
        # A refused demonstration still leaves its pictures: they show what went wrong.
        for path in [] if probe is None else probe.written:
            stderr.print(f"wrote {path}")
        raise fail(error) from None
    written = [] if probe is None else probe.written
    print_summary(file, report, record)
    for path in written:
        stdout.print(f"wrote {path}")


def print_summary(file: Path, report: TeachReport, record: Path | None) -> None:
    """What the teaching learned, how the demonstration was judged, and the diff written."""
    stdout.print(f"\nTaught {file} in {report.teaching_time:.1f} s of demonstration: {len(report.segments)} segments")
    for segment in report.segments:
        stdout.print(f"  {segment.name:<16} {segment.kind:<8} -> {segment.subtask:<16} {segment.duration:6.2f} s")
    for remark in report.segmentation_notes:
        stdout.print(f"  note: {remark}")
    stdout.print("Judged the demonstration as the teacher left it:")
    for verdict in report.verdicts:
        stdout.print(f"  [{'x' if verdict.passed else ' '}] {verdict.name}: {verdict.detail}")
    for reason in report.unjudged:
        stdout.print(f"  [?] {reason}")
    if report.forced:
        stderr.print("warning: the demonstration failed (see above) and was stored anyway (--force)")
    for problem in report.diagnostics:
        stderr.print(f"warning: {problem}")
    if record is not None:
        stdout.print(f"Recorded the demonstration in {record}")
    stdout.print(f"\nWorking memory after teaching:\n{report.wm_dump}")
    stdout.print(report.diff if report.diff else f"{report.path}: unchanged (the same demonstration was taught before)")


def teach_on_arm(file: Path, connect: str, poses: str | None, seed: int, duration: float | None,
                 record: Path | None, out: Path | None, library: Path | None, fresh: bool, force: bool,
                 quiet: bool) -> None:
    """``kt teach --connect``: record the guided arm until `stop`, Ctrl-C or --duration, then teach from it."""
    from cli.run_cmd import arm_and_speech
    from ktdsl.robot.franka.arm import ConnectionLost
    from ktdsl.robot.manager.connected import Connection, teach_connected
    from ktdsl.robot.manager.teaching import DemonstrationRejected

    address, schedule = arm_and_speech(connect)

    def progress(line: str) -> None:
        if not quiet and (" segment " in line or " announce " in line or " heard " in line):
            stdout.print(line)

    stdout.print(f"connecting to {address}: guide the arm; type close / open for the gripper, stop to finish")
    try:
        report, recording = teach_connected(
            file, Connection(address, poses, seed, schedule), duration=duration, record=record, out=out,
            library=library, reuse=not fresh, force=force, on_progress=progress, on_note=note,
            on_announce=lambda time, text: stdout.print(f"{time:7.2f} s  robot: {text}"))
    except ConnectionLost as lost:
        stderr.print(f"error: {lost}; nothing was written")
        raise typer.Exit(3) from None
    except DemonstrationRejected as rejected:
        stderr.print(f"error: {rejected}")
        raise typer.Exit(3) from None
    except KtError as error:
        raise fail(error) from None
    stdout.print(f"Recorded {len(recording.t)} samples over {recording.t[-1]:.1f} s of guiding")
    print_summary(file, report, record)
