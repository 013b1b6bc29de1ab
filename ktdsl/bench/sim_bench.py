"""The simulation's real-time factor: the whole stack (arm, scene, particles, control, perception) and physics alone."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple

import mujoco
import numpy as np

from ktdsl.errors import RobotError
from ktdsl.grammar.model import Atom, Primitive
from ktdsl.grammar.params import Params
from ktdsl.robot.control.cartesian_impedance import DESIGN_PERIOD
from ktdsl.robot.manager.robot_manager import SimRobotManager
from ktdsl.robot.manager.session import TICK
from ktdsl.robot.sim.world import World, build_world
from ktdsl.runtime.interface import ControlMode

SWING = 0.15
"""m the TCP travels to and fro while being timed, so the controller and contacts do real work."""


@dataclass(frozen=True)
class SimBenchResult:
    """One timed case. CPU times are this process's own (one thread), so other processes' load cancels."""

    particles: bool
    sim_seconds: float
    steps: int
    wall_seconds: float
    """Wall s of the whole stack: perception, the primitive player, the control law and ``mj_step``."""
    cpu_seconds: float
    """CPU s of the whole stack."""
    physics_cpu_seconds: float
    """CPU s of the same world stepped with the same recorded actuator commands, ``mj_step`` alone."""

    @property
    def real_time_factor(self) -> float:
        """Sim s per wall s of the whole stack."""
        return self.sim_seconds / self.wall_seconds

    @property
    def step_us(self) -> float:
        """CPU µs per physics step of the whole stack."""
        return 1e6 * self.cpu_seconds / self.steps

    @property
    def physics_step_us(self) -> float:
        """CPU µs per physics step of ``mj_step`` alone."""
        return 1e6 * self.physics_cpu_seconds / self.steps

    @property
    def cpu_real_time_factor(self) -> float:
        """Sim s per CPU s of the whole stack: its real-time factor on one free core."""
        return self.sim_seconds / self.cpu_seconds

    @property
    def physics_real_time_factor(self) -> float:
        """Sim s per CPU s of the physics alone."""
        return self.sim_seconds / self.physics_cpu_seconds

    @property
    def ratio(self) -> float:
        """Whole stack / physics alone, in real-time factors: 1 would mean the Python around the physics is free."""
        return self.physics_cpu_seconds / self.cpu_seconds


def warm_up(scene: str | Path, seed: int = 0) -> float:
    """CPU s to load the compiled kernels (numba's cache, or a compile on a fresh install) with a few steps
    of a scene without particles: once per process, and not what a run's steps cost, so timed apart."""
    start = time.process_time()
    robot = SimRobotManager(build_world(scene, seed=seed, particles=False), Params())
    robot.set_mode(ControlMode.EXECUTE)
    goal = tuple(float(v) for v in robot.tcp_pose() + np.r_[0.0, SWING / 2, 0.0, 0.0, 0.0, 0.0, 0.0])
    robot.dispatch("warm_up", Primitive(head=Atom(name="warm_up"), motion="linear", goal=goal))
    for _ in range(round(2 * DESIGN_PERIOD / robot.dt) + 1):
        robot.step()
    return time.process_time() - start


def bench_sim(
    scene: str | Path, seconds: float = 5.0, particles: bool = True, seed: int = 0, rounds: int = 1
) -> SimBenchResult:
    """Time ``seconds`` of simulation of the whole robot stack moving the TCP back and forth (one thread).

    Call :func:`warm_up` first: otherwise the first case also pays the one-off loading of the compiled kernels.

    Then a fresh copy of the world replays the actuator commands the stack applied at each step with
    ``mj_step`` alone: the physics the stack paid for, without the Python around it. MuJoCo is
    deterministic, so the replay must end in exactly the state the stack did; if not, the two timings
    would not be of the same motion and an error says so.

    ``rounds``: the stack and the replay each run that many times, on fresh worlds (the same motion each time,
    checked), and the least CPU time of each counts, as ``timeit`` takes the best of its repeats: on a shared
    machine a neighbour's load only ever adds time.
    """
    if rounds < 1:
        raise RobotError(f"Expected at least one round, got {rounds}")
    runs: list[_StackRun] = []
    physics = []
    # Each round times the stack and then its replay, so a burst of a neighbour's load that lasts a few
    # seconds falls on both halves of a round, not on all of one kind.
    for _ in range(rounds):
        run = _run_stack(scene, seconds, particles, seed)
        if runs and not np.array_equal(run.commands, runs[0].commands):
            raise RobotError(f"{scene}: the rounds did not repeat the same motion; timings not comparable")
        runs.append(run)
        physics.append(_replay(scene, seed, particles, run.commands, run.world.data))
    wall, cpu = min(run.wall_seconds for run in runs), min(run.cpu_seconds for run in runs)
    return SimBenchResult(particles, runs[0].sim_seconds, len(runs[0].commands), wall, cpu, min(physics))


class _StackRun(NamedTuple):
    """One timed swing of the stack."""

    sim_seconds: float
    wall_seconds: float
    cpu_seconds: float
    commands: np.ndarray
    """The actuator commands it applied, a row a step."""
    world: World


def _run_stack(scene: str | Path, seconds: float, particles: bool, seed: int) -> _StackRun:
    """The stack's swing of ``seconds`` sim s on a fresh world, timed."""
    world = build_world(scene, seed=seed, particles=particles)
    params = Params()
    robot = SimRobotManager(world, params)
    robot.set_mode(ControlMode.EXECUTE)
    home = robot.tcp_pose()
    ends = [home.copy(), home.copy()]
    ends[0][1] += SWING / 2
    ends[1][1] -= SWING / 2
    leg = 0
    commands = np.empty((math.ceil(seconds / robot.dt) + 1, world.model.nu))
    start, cpu_start = time.perf_counter(), time.process_time()
    sim_start = robot.now()
    steps = 0
    # Completion is checked at the supervisor's rate, as in a run, not every physics step.
    check_every = max(1, round(TICK / robot.dt))
    # The bench's own bookkeeping is kept out of the way of what it times: the data's arrays are read
    # through views made once.
    data, name = world.data, "leg0"
    applied = data.ctrl
    while data.time - sim_start < seconds:
        if steps == 0 or (steps % check_every == 0 and robot.segment_done(name)):
            leg += 1
            name, goal = f"leg{leg}", tuple(float(v) for v in ends[leg % 2])
            robot.dispatch(name, Primitive(head=Atom(name=name), motion="linear", goal=goal))
        robot.step()
        # The physics step leaves ctrl as the stack set it, so this is what the step applied.
        commands[steps] = applied
        steps += 1
    wall, cpu = time.perf_counter() - start, time.process_time() - cpu_start
    return _StackRun(float(robot.now() - sim_start), wall, cpu, commands[:steps], world)


def _replay(scene: str | Path, seed: int, particles: bool, commands: np.ndarray, reached: mujoco.MjData) -> float:
    """CPU s to step a fresh world through ``commands`` (one row of ``ctrl`` per step), checked against ``reached``."""
    world = build_world(scene, seed=seed, particles=particles)
    model, data = world.model, world.data
    start = time.process_time()
    for ctrl in commands:
        data.ctrl[:] = ctrl
        mujoco.mj_step(model, data)
    physics = time.process_time() - start
    if not (np.array_equal(data.qpos, reached.qpos) and np.array_equal(data.qvel, reached.qvel)):
        raise RobotError(f"{scene}: replaying the recorded commands did not reproduce the run; timings not comparable")
    return physics
