"""Fingerprints of the bundled scenarios: a hash of every torque and every WM value, step by step.

A refactor that should not change behaviour is checked by recording the fingerprints before it and
comparing after it::

    python -m tests.fingerprint --record /tmp/before.json      # on the old code
    python -m tests.fingerprint --compare /tmp/before.json     # on the new code: exit 1 on any change

Each scenario is one call of the public entry points (``teach_task``, ``run_task``) on a copy of the
bundled files: the pour, the coffee and the drinks library are taught first, then runs (cut short by
``max_time``) use what was learned. Two hashes are kept per scenario:

- ``torques``: at every physics step of the arm (``ModeSwitch.step``, which runs the servo's ``mj_step1``,
  the law and ``mj_step2``; the step leaves them as they were applied), the actuator commands
  (``data.ctrl``), the applied wrenches (the teacher's hand, ``data.xfrc_applied``) and the co-worker's
  mocap hand;
- ``wm``: after every supervisor tick, every per-node array of the working memory (σ, λ, μ, e,
  releasers, posts, status), the supervisor's mode and each resource's winner.

Floating-point results depend on the CPU's vector paths, so fingerprints are compared on one machine,
not stored in the repository.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import shutil
import sys
import tempfile
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path

import mujoco

from ktdsl.robot.control.mode_switch import ModeSwitch
from ktdsl.runtime import wm as wm_module
from ktdsl.runtime.supervisor import Supervisor

ROOT = Path(__file__).resolve().parents[1]


class _Hashes:
    def __init__(self) -> None:
        self.torques = hashlib.sha256()
        self.wm = hashlib.sha256()
        self.steps = 0
        self.ticks = 0

    def step(self, data: mujoco.MjData) -> None:
        self.steps += 1
        self.torques.update(data.ctrl.tobytes())
        self.torques.update(data.xfrc_applied.tobytes())
        self.torques.update(data.mocap_pos.tobytes())

    def tick(self, supervisor: Supervisor) -> None:
        self.ticks += 1
        wm = supervisor.wm
        n = len(wm.nodes)
        for name in wm_module._ARRAYS:
            self.wm.update(getattr(wm, name)[:n].tobytes())
        self.wm.update(supervisor.mode.name.encode())
        for resource, winner in wm.winners.items():
            self.wm.update(f"{resource.name}={winner.text if winner else '-'}".encode())

    def result(self) -> dict[str, object]:
        return {
            "steps": self.steps,
            "ticks": self.ticks,
            "torques": self.torques.hexdigest(),
            "wm": self.wm.hexdigest(),
        }


@contextmanager
def _watching(hashes: _Hashes) -> Iterator[None]:
    """Hash around ``ModeSwitch.step`` and ``Supervisor.tick``, wherever in the package they are called."""
    real_step, real_tick = ModeSwitch.step, Supervisor.tick

    def step(self: ModeSwitch, t: float) -> None:
        real_step(self, t)
        assert self.servo is not None
        hashes.step(self.servo.data)

    def tick(self: Supervisor) -> None:
        real_tick(self)
        hashes.tick(self)

    ModeSwitch.step, Supervisor.tick = step, tick
    try:
        yield
    finally:
        ModeSwitch.step, Supervisor.tick = real_step, real_tick


def _workspace() -> Path:
    """A copy of the bundled tasks, scenes and scenarios, so teaching writes nothing in the checkout."""
    work = Path(tempfile.mkdtemp(prefix="kt-fingerprint-"))
    for folder in ("tasks", "scenes", "scenarios"):
        shutil.copytree(ROOT / folder, work / folder)
    return work


def scenarios(own: Path, shared: Path) -> dict[str, Callable[[], object]]:
    """The bundled scenarios, each a call of a public entry point on a workspace copy.

    In ``own`` the pour and the coffee are taught into their own files; in ``shared`` add(water) is
    taught into the drinks library, which the serve and tea tasks re-use.
    """
    from ktdsl.robot.manager.execution import run_task
    from ktdsl.robot.manager.teaching import teach_task
    from ktdsl.robot.people.speech_input import SpeechSchedule, parse_lines

    tasks, scn, lib = own / "tasks", own / "scenarios", shared / "tasks"

    def speech(text: str) -> SpeechSchedule:
        return SpeechSchedule(parse_lines(text.splitlines())[0])

    return {
        "teach pour": lambda: teach_task(tasks / "pour.kt", demo=tasks / "pour.demo"),
        "teach coffee": lambda: teach_task(tasks / "coffee.kt", demo=tasks / "coffee.demo", seed=1),
        "teach drinks library": lambda: teach_task(
            lib / "pour.kt", demo=lib / "pour.demo", library=lib / "lib" / "drinks.kt", seed=2
        ),
        "run pour seed 3": lambda: run_task(tasks / "pour.kt", seed=3, max_time=20.0),
        "run pour stop/repeat": lambda: run_task(
            tasks / "pour.kt", seed=1, max_time=20.0, speech=speech("@6 stop\n@8 repeat")
        ),
        "run coffee seed 2": lambda: run_task(tasks / "coffee.kt", seed=2, max_time=30.0),
        "run coffee coop_water": lambda: run_task(
            tasks / "coffee.kt", seed=0, max_time=20.0, scenario=scn / "coop_water.scn"
        ),
        "run pour closed_bottle": lambda: run_task(
            tasks / "pour.kt", seed=0, max_time=30.0, scenario=scn / "closed_bottle.scn"
        ),
        "run serve open_water": lambda: run_task(
            lib / "serve.kt", seed=0, max_time=15.0, scenario=scn / "open_water.scn"
        ),
        "run tea reuse": lambda: run_task(lib / "tea.kt", seed=0, max_time=45.0, demo=lib / "tea_reuse.demo"),
    }


def fingerprints() -> dict[str, dict[str, object]]:
    """Every scenario's hashes, in order: the teaching ones write the files that the runs after them use."""
    own, shared = _workspace(), _workspace()
    try:
        results = {}
        for name, call in scenarios(own, shared).items():
            hashes = _Hashes()
            with _watching(hashes):
                call()
            results[name] = hashes.result()
            print(f"{name}: {results[name]}", file=sys.stderr)
        return results
    finally:
        shutil.rmtree(own, ignore_errors=True)
        shutil.rmtree(shared, ignore_errors=True)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    group = parser.add_mutually_exclusive_group(required=True)
    group.add_argument("--record", type=Path, help="write the fingerprints to this JSON file")
    group.add_argument("--compare", type=Path, help="compare with fingerprints recorded earlier")
    args = parser.parse_args(argv)
    results = fingerprints()
    if args.record:
        args.record.write_text(json.dumps(results, indent=2) + "\n")
        return 0
    before = json.loads(args.compare.read_text())
    changed = [name for name, value in results.items() if before.get(name) != value]
    for name in changed:
        print(f"CHANGED {name}: before {before.get(name)}, now {results[name]}")
    print(f"{len(results) - len(changed)} identical, {len(changed)} changed")
    return 1 if changed else 0


if __name__ == "__main__":
    raise SystemExit(main())
