"""``kt run --connect`` and ``kt teach --connect``: a taught task on a real Franka, and a guided demonstration.

The same supervisor runs as in simulation, on the robot's clock: it ticks every ``TICK`` s of it, while
the set-points stream to the arm every ``CONTROL_PERIOD`` of wall time. Teaching records the guided arm
(TCP, the gripper, the pose source's objects) at a fixed rate, then teaches from that recording through
the same code path as ``kt teach --replay``.
"""

from __future__ import annotations

import tempfile
import time
from collections.abc import Callable, Mapping
from contextlib import ExitStack
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from ktdsl.errors import KtError
from ktdsl.grammar.checker import load_valid_program
from ktdsl.grammar.program import Program
from ktdsl.robot.franka.address import FrankaAddress
from ktdsl.robot.franka.arm import FrankaArm
from ktdsl.robot.franka.port import FrankaPort
from ktdsl.robot.franka.poses import PoseSource, fixed_poses, pose_source
from ktdsl.robot.geometry.rotations import matrix_to_quat, pose_to_se3
from ktdsl.robot.learning.primitive_player import STILL_SPEED
from ktdsl.robot.learning.proximity import ProximitySpheres
from ktdsl.robot.learning.recording import Recording, save_recording
from ktdsl.robot.manager.execution import learned_statements_of
from ktdsl.robot.manager.session import TICK, TimingObserver
from ktdsl.robot.manager.teaching import TeachReport, learned_target, teach_task
from ktdsl.robot.people.speech_input import SpeechSchedule
from ktdsl.robot.sim.arm import Arm
from ktdsl.robot.sim.world import build_world
from ktdsl.runtime.ltm import LTM
from ktdsl.runtime.supervisor import Mode, Supervisor
from ktdsl.runtime.terms import term_text

CONTROL_PERIOD = 0.005
"""Wall s between set-points streamed to the arm (200 Hz; franky's own torque loop runs at 1 kHz)."""
RECORD_RATE = 50.0
"""Samples per second of a guided demonstration (the simulated teacher's recordings are at 500 Hz)."""


class NotTaught(KtError):
    """The task reached a subtask that has no learned segments: a real arm is taught with ``kt teach --connect``."""


@dataclass(frozen=True)
class ArmSetting:
    """Where the arm and the objects are in the task's world, and how the task segments and frames goals."""

    base: np.ndarray
    """The arm's base pose (7,) in the world."""
    poses: PoseSource
    spheres: ProximitySpheres
    reach_frames: frozenset[str]


def arm_setting(program: Program, seed: int, poses: str | None) -> ArmSetting:
    """The pose source (``--poses``, else the scene's placement under ``seed``) and the scene's frames.

    Without ``--poses`` the objects are where the seeded kitchen would put them, and not physical: that
    is franky-sim's case, whose world holds only the arm. The arm's base defaults to the scene's robot
    mount, so a task taught in the kitchen reaches the same places.
    """
    params = program.params
    if program.scene is None:
        if poses is None:
            raise KtError(f"{program.root.path}: without a `scene`, say where the objects are with --poses")
        source = pose_source(poses)
        snapshot = source()
        if snapshot.base is None:
            raise KtError(f"{poses}: without a `scene` in the task, the pose source must give the arm's `base`")
        return ArmSetting(snapshot.base, source, ProximitySpheres(params.proximity_radius), frozenset())
    world = build_world(program.scene, seed=seed, particles=False)
    mount = Arm(world.model, world.data).base_pose()
    base = np.concatenate([mount.translation, matrix_to_quat(mount.rotation)])
    if poses is None:
        objects = {name: np.concatenate(world.body_pose(name)) for name in world.objects}
        source = fixed_poses(objects, base, physical=False)
    else:
        source = pose_source(poses)
    snapshot = source()
    missing = sorted(set(world.objects) - set(snapshot.objects))
    if missing:
        raise KtError(f"{poses}: no pose for {', '.join(missing)}; the scene's objects are {', '.join(world.objects)}")
    return ArmSetting(base if snapshot.base is None else snapshot.base, source,
                      ProximitySpheres(params.proximity_radius, world.proximity_radii()), world.reach_frame_objects())


@dataclass(frozen=True)
class StopTiming:
    """How fast ``stop`` halted the arm: from the line being heard to the TCP slower than ``STILL_SPEED``."""

    heard_at: float
    """Robot s since the start."""
    speed: float
    """TCP speed when it was heard, m/s."""
    robot_s: float
    wall_s: float
    drift_m: float = 0.0
    """How far the TCP moved from where it halted while it held (until the next motion or the end), m."""


@dataclass(frozen=True)
class ConnectedRunReport:
    """What ``kt run --connect`` did."""

    accomplished: bool
    time_s: float
    """Robot s from the start to the task's accomplishment (or to the end of the run)."""
    order: tuple[str, ...]
    reached: tuple[tuple[float, str, float, float], ...]
    """``(time, segment, TCP to goal m, TCP to set-point m)`` of each motion segment when it was done."""
    announcements: tuple[tuple[float, str], ...]
    diagnostics: tuple[str, ...]
    stops: tuple[StopTiming, ...]
    trace: tuple[str, ...]
    wm_dump: str

    def to_json(self) -> dict:
        return {
            "accomplished": self.accomplished,
            "time_s": round(self.time_s, 3),
            "order": list(self.order),
            "segments": [{"name": name, "done_at": round(t, 3), "goal_error_m": round(error, 5),
                          "setpoint_error_m": round(lag, 5)} for t, name, error, lag in self.reached],
            "stops": [{"heard_at": round(s.heard_at, 3), "speed_m_s": round(s.speed, 4),
                       "halted_after_robot_s": round(s.robot_s, 4), "halted_after_wall_s": round(s.wall_s, 4),
                       "drift_while_held_m": round(s.drift_m, 5)}
                      for s in self.stops],
            "announcements": [{"time": round(t, 3), "text": text} for t, text in self.announcements],
            "diagnostics": list(self.diagnostics),
        }


@dataclass(frozen=True)
class Connection:
    """The Franka to drive, where the task's objects are, and what the person says to it."""

    address: FrankaAddress
    poses: str | None = None
    """``--poses``: the pose source; ``None``: the objects are where the scene's placement under ``seed`` puts them."""
    seed: int = 0
    speech: SpeechSchedule = field(default_factory=SpeechSchedule)
    """What the person says; ``@t`` lines are robot s since the start."""


def run_connected(
    path: str | Path,
    connection: Connection,
    *,
    speed: float = 1.5,
    max_time: float = 600.0,
    on_announce: Callable[[float, str], None] | None = None,
    params: Mapping[str, float] | None = None,
) -> ConnectedRunReport:
    """Execute the taught task at ``path`` on the connected Franka; nothing is written back.

    The run ends when the task is accomplished, after ``max_time`` s, or with an error: a subtask never
    taught raises :class:`NotTaught`, a lost arm :class:`~ktdsl.robot.franka.arm.ConnectionLost`. The arm
    is brought to rest either way.
    """
    path = Path(path)
    program = load_valid_program(path).with_params(params or {})
    if program.task is None:
        raise KtError(f"{path}: has no `task` to run")
    learned_into = learned_target(program, path, None)
    ltm = LTM.from_statements(
        program.statements(), program.params, program.task, learned=learned_statements_of(program, learned_into)
    )
    setting = arm_setting(program, connection.seed, connection.poses)
    address = connection.address
    arm = FrankaArm(address, pose_to_se3(setting.base))
    stops: list[StopTiming] = []
    try:
        arm.start()
        port = FrankaPort(arm, setting.poses, program.params, spheres=setting.spheres,
                          reach_frames=setting.reach_frames, speed=speed, on_announce=on_announce)
        supervisor = Supervisor(ltm, port, mode=Mode.EXECUTE)
        observer = TimingObserver()
        port.announce(f"connected to {address}: running {term_text(program.task)}")
        next_tick = 0.0
        stopping: tuple[float, float, float] | None = None
        halted_at: np.ndarray | None = None
        for wall in _paced(CONTROL_PERIOD):
            for said in connection.speech.due(port.now()):
                port.hear(said)
                if said.words == ("stop",):
                    stopping = (port.now(), wall, port.tcp_speed())
            port.step()
            if stopping is not None and port.tcp_speed() < STILL_SPEED:
                heard, heard_wall, moving = stopping
                stops.append(StopTiming(heard, moving, port.now() - heard, time.monotonic() - heard_wall))
                stopping, halted_at = None, port.tcp_pose()[:3]
            if halted_at is not None:
                if supervisor.mode is Mode.STOPPED:
                    drift = float(np.linalg.norm(port.tcp_pose()[:3] - halted_at))
                    stops[-1] = replace(stops[-1], drift_m=max(stops[-1].drift_m, drift))
                else:
                    halted_at = None
            if port.now() >= next_tick:
                supervisor.tick()
                observer.after_tick(supervisor, port.now())
                next_tick = port.now() + TICK
                if supervisor.mode is Mode.WAITING_FOR_TEACHING:
                    waiting = next(iter(supervisor.waiting_ids()), None)
                    name = next((n.text for n in supervisor.wm if n.id == waiting), "a subtask")
                    raise NotTaught(f"{path}: {name} has not been taught; teach it first "
                                    f"(kt teach {path} --connect {address}, or in simulation)")
                if supervisor.mode is Mode.DONE or port.now() >= max_time:
                    break
    finally:
        arm.close()
    return ConnectedRunReport(
        accomplished=supervisor.mode is Mode.DONE,
        time_s=port.now(),
        order=tuple(observer.order),
        reached=tuple(port.reached),
        announcements=tuple(port.announcements),
        diagnostics=tuple(f"{d.time:.2f} s: {d.message}" for d in supervisor.diagnostics),
        stops=tuple(stops),
        trace=tuple(supervisor.trace),
        wm_dump=supervisor.dump_text(),
    )


def record_guided(
    program: Program,
    connection: Connection,
    *,
    duration: float | None = None,
    rate: float = RECORD_RATE,
    on_announce: Callable[[float, str], None] | None = None,
) -> Recording:
    """Record a demonstration on the guided arm until ``stop`` is said, Ctrl-C, or ``duration`` s.

    The arm floats on its own gravity compensation. ``close`` and ``open`` move the gripper and are
    recorded as said; so is any other line (a cue, a world-rule phrase). The recording starts with
    ``teach`` and ends with ``done``, as a simulated teacher's does.
    """
    setting = arm_setting(program, connection.seed, connection.poses)
    arm = FrankaArm(connection.address, pose_to_se3(setting.base))
    times: list[float] = []
    tcps: list[np.ndarray] = []
    rows: list[np.ndarray] = []
    said: list[tuple[float, str]] = []
    try:
        arm.start()
        arm.guide()
        port = FrankaPort(arm, setting.poses, program.params, spheres=setting.spheres,
                          reach_frames=setting.reach_frames, on_announce=on_announce)
        names = tuple(port.object_poses())
        port.announce("teaching: guide my arm; say stop (or press Ctrl-C) when the demonstration is over")
        said.append((0.0, "teach"))
        next_sample = 0.0
        try:
            for _ in _paced(CONTROL_PERIOD):
                stop = False
                for line in connection.speech.due(port.now()):
                    if line.words == ("stop",):
                        stop = True
                        continue
                    port.hear(line)
                    said.append((port.now(), line.text))
                port.step()
                if port.now() >= next_sample:
                    objects = port.object_poses()
                    times.append(port.now())
                    tcps.append(port.tcp_pose())
                    rows.append(np.stack([objects[name] for name in names]))
                    # On the rate's grid of robot time; a robot clock that lagged skips what it missed.
                    while next_sample <= port.now():
                        next_sample += 1.0 / rate
                if stop or (duration is not None and port.now() >= duration):
                    break
        except KeyboardInterrupt:
            pass  # Ctrl-C ends the demonstration; what was recorded is taught
        port.announce("demonstration recorded")
    finally:
        arm.close()
    if len(times) < 2:
        raise KtError("the demonstration was too short to record (fewer than 2 samples)")
    said.append((times[-1], "done"))
    return Recording(np.array(times), np.array(tcps), names, np.array(rows), tuple(said))


def teach_connected(
    path: str | Path,
    connection: Connection,
    *,
    duration: float | None = None,
    rate: float = RECORD_RATE,
    record: str | Path | None = None,
    out: str | Path | None = None,
    library: str | Path | None = None,
    reuse: bool = True,
    force: bool = False,
    on_announce: Callable[[float, str], None] | None = None,
    on_progress: Callable[[str], None] | None = None,
    on_note: Callable[[str], None] | None = None,
) -> tuple[TeachReport, Recording]:
    """Record a guided demonstration on the Franka, then teach ``path`` from it as ``kt teach --replay`` does.

    ``record``: keep the recording there (``.csv`` or ``.npz``), e.g. to teach again from it with --replay.
    """
    path = Path(path)
    program = load_valid_program(path)
    if program.task is None:
        raise KtError(f"{path}: has no `task` to teach")
    if record is not None and Path(record).suffix not in (".csv", ".npz"):
        raise KtError(f"the recording '{record}' must end in .csv or .npz")
    recording = record_guided(program, connection, duration=duration, rate=rate, on_announce=on_announce)
    with ExitStack() as stack:
        if record is None:
            record = Path(stack.enter_context(tempfile.TemporaryDirectory(prefix="kt-guided-"))) / "guided.npz"
        save_recording(record, recording)
        report = teach_task(path, replay=record, out=out, library=library, reuse=reuse, force=force,
                            on_progress=on_progress, on_note=on_note)
    return report, recording


def _paced(period: float):
    """Yield the wall time (monotonic s) every ``period`` s, sleeping in between; a late turn is not made up."""
    next_turn = time.monotonic()
    while True:
        now = time.monotonic()
        if next_turn > now:
            time.sleep(next_turn - now)
            now = time.monotonic()
        next_turn = max(next_turn + period, now)
        yield now
