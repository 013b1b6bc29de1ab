"""bench_sim times the whole stack and the replay of its commands, and the replay is of the same motion."""

import json
import os
import subprocess
import sys
from pathlib import Path

import mujoco
import numpy as np
import pytest

from ktdsl.bench.sim_bench import _replay, bench_sim
from ktdsl.errors import RobotError
from ktdsl.robot.sim.world import build_world

ROOT = Path(__file__).resolve().parents[2]
SCENE = ROOT / "scenes" / "kitchen.xml"


def test_the_stack_and_its_physics_alone_are_timed_over_the_same_steps():
    result = bench_sim(SCENE, seconds=0.1, particles=True)
    assert result.steps == 50 and result.sim_seconds == pytest.approx(0.1)
    assert result.cpu_seconds > 0 and result.physics_cpu_seconds > 0
    # Physics alone is part of what the stack does, so it cannot cost more (a wide margin for timer noise).
    assert 0 < result.ratio < 1.5


def test_rounds_time_the_same_motion_again():
    one = bench_sim(SCENE, seconds=0.05, particles=False)
    three = bench_sim(SCENE, seconds=0.05, particles=False, rounds=3)
    assert three.steps == one.steps == 25
    with pytest.raises(RobotError, match="at least one round"):
        bench_sim(SCENE, seconds=0.05, rounds=0)


def test_a_replay_that_diverges_from_the_run_is_refused():
    world = build_world(SCENE, seed=0, particles=False)
    commands = np.zeros((20, world.model.nu))
    for ctrl in commands:
        world.data.ctrl[:] = ctrl
        mujoco.mj_step(world.model, world.data)
    assert _replay(SCENE, 0, False, commands, world.data) > 0
    commands[5, 0] = 50.0
    with pytest.raises(RobotError, match="did not reproduce"):
        _replay(SCENE, 0, False, commands, world.data)


def test_kt_bench_sim_prints_both_cases_as_json():
    env = {**os.environ, "MUJOCO_GL": "egl"}
    done = subprocess.run([sys.executable, "-m", "cli", "bench", "sim", "--seconds", "0.05", "--rounds", "2",
                           "--format", "json"],
                          cwd=ROOT, env=env, capture_output=True, text=True, timeout=300, check=False)
    assert done.returncode == 0, done.stderr
    report = json.loads(done.stdout)
    assert report["kernels_load_cpu_s"] > 0 and report["rounds"] == 2
    rows = report["cases"]
    assert [row["particles"] for row in rows] == [False, True]
    assert all(row["steps"] == 25 and row["ratio"] > 0 for row in rows)
