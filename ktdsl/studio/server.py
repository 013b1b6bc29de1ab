"""The studio's page: a viser server with the 3D scene, the TCP handle, speech buttons, the WM and emphasis panels.

Every widget callback only queues speech or a job: the simulation thread
(:class:`~ktdsl.studio.live_session.LiveSession`) owns the world and calls back into
:class:`StudioPage` to draw it.
"""

from __future__ import annotations

import socket
import threading
import time
from html import escape
from pathlib import Path

import viser

from ktdsl.robot.manager.session import Session
from ktdsl.robot.people.speech_input import SpeechSchedule
from ktdsl.runtime.supervisor import Mode
from ktdsl.studio.emphasis_plot import EmphasisPlot
from ktdsl.studio.live_session import Job, LiveSession
from ktdsl.studio.scene_mirror import SceneMirror
from ktdsl.studio.tcp_handle import TcpHandle
from ktdsl.studio.wm_panel import wm_html

MODE_LABELS = {
    Mode.TEACH: "teaching",
    Mode.EXECUTE: "executing",
    Mode.WAITING_FOR_TEACHING: "waiting for teaching",
    Mode.STOPPED: "stopped",
    Mode.DONE: "done",
}
"""How the page names the supervisor's mode."""
COMMANDS = ("teach", "close", "open", "done", "stop", "repeat")
"""The speech buttons; one more per object (a cue) is added when the world is known."""
CAMERA_POSITION = (1.75, -0.47, 1.375)
CAMERA_LOOK_AT = (1.0, 0.39, 0.85)
"""m, world: the initial view over the table from the person's side, panned so the arm and the
handle stay left of the control panel, which covers the right of the page."""
MESSAGES_KEPT = 8


def check_address(host: str) -> None:
    """Raise OSError unless ``host`` names an address of this machine that a server can bind.

    viser meets any bind error by trying the next of 1000 ports, and its constructor waits for a server
    that never starts when the address itself is wrong (no such name, another machine's address).
    """
    family, kind, _, _, address = socket.getaddrinfo(host, 0, type=socket.SOCK_STREAM)[0]
    with socket.socket(family, kind) as probe:
        probe.bind(address)


class StudioPage:
    """The page served on ``host:port``; :meth:`serve` runs until interrupted."""

    def __init__(self, path: Path, *, seed: int = 0, host: str = "127.0.0.1", port: int = 8080,
                 scenario: Path | None = None, job: Job = Job.TEACH, robot: str | None = None):
        self.path = path
        check_address(host)
        self.server = viser.ViserServer(host=host, port=port, label=f"kt studio · {path.name}", verbose=False)
        scene = self.server.scene
        scene.set_up_direction("+z")
        # Shadows and an environment map cost a software-rendered browser most of its frame rate.
        scene.configure_default_lights(cast_shadow=False)
        scene.configure_environment_map(None)
        scene.add_light_ambient("/ambient", intensity=1.2)
        self.server.initial_camera.position = CAMERA_POSITION
        self.server.initial_camera.look_at = CAMERA_LOOK_AT
        gui = self.server.gui
        self.mode = gui.add_markdown("**mode:** starting", order=0)
        self.clock = gui.add_markdown("sim 0.00 s", order=1)
        with gui.add_folder("Say", order=2):
            self.say = gui.add_button_group("Say", COMMANDS)
            self.cue_folder = gui.add_folder("Cue an object")
            self.line = gui.add_text("Line", "", hint="Any line the world rules know, e.g. 'i add water'")
            self.say_line = gui.add_button("Say the line")
        with gui.add_folder("Session", order=8):
            self.teach_anew = gui.add_button("Teach anew", hint="Start a teaching session like `kt teach`")
            self.run_task = gui.add_button("Run", hint="Start a run like `kt run`")
        self.messages = gui.add_markdown("", order=4)
        with gui.add_folder("Working memory", order=5):
            self.wm = gui.add_html("", order=0)
        self.plot = EmphasisPlot(self.server, order=6)
        with gui.add_folder("Written back", order=7):
            self.outcome = gui.add_markdown("")
        self._lines: list[str] = []
        self._lock = threading.Lock()
        self._seen_problems = 0
        self._seen_announcements = 0
        self.mirror: SceneMirror | None = None
        self.handle: TcpHandle | None = None
        self._cues: viser.GuiButtonGroupHandle | None = None
        self._rate_mark = (time.monotonic(), 0.0)
        self._real_time = 1.0
        self.live = LiveSession(self, path, seed, scenario, robot)
        self.say.on_click(lambda event: self.hear(event.target.value))
        self.say_line.on_click(lambda _event: self.hear(self.line.value))
        self.teach_anew.on_click(lambda _event: self.live.request(Job.TEACH))
        self.run_task.on_click(lambda _event: self.live.request(Job.RUN))
        self.live.start(job)

    @property
    def port(self) -> int:
        return self.server.get_port()

    def hear(self, text: str) -> None:
        """A button or the text box said ``text``: pass it to the robot, or say on the page why not."""
        problem = self.live.say(text)
        if problem is not None:
            self.message(problem.render("page"))

    def serve(self) -> None:
        try:
            while True:
                time.sleep(1.0)
        finally:
            self.close()

    def close(self) -> None:
        self.live.close()
        self.server.stop()

    # What the simulation thread calls ------------------------------------------------------------------

    def attach(self, session: Session) -> None:
        """A new session began: mirror its world, put the handle on its TCP, add a cue per object."""
        if self.mirror is not None:
            self.mirror.remove()
        if self.handle is not None:
            self.handle.remove()
        world = session.world
        self.mirror = SceneMirror(self.server, world.model, world.data)
        self.handle = TcpHandle(self.server, session)
        self._seen_problems = self._seen_announcements = 0
        self.outcome.content = ""
        self._rate_mark = (time.monotonic(), session.now)
        if self._cues is None:
            with self.cue_folder:
                self._cues = self.server.gui.add_button_group("Cue", sorted(session.robot.perception.poses))
            self._cues.on_click(lambda event: self.hear(event.target.value))

    def hand(self, session: Session) -> None:
        assert self.handle is not None
        self.handle.apply()

    def poses(self, session: Session) -> None:
        assert self.mirror is not None and self.handle is not None
        now_wall, now_sim = time.monotonic(), session.now
        mark_wall, mark_sim = self._rate_mark
        if now_wall - mark_wall >= 1.0:
            self._real_time = (now_sim - mark_sim) / (now_wall - mark_wall)
            self._rate_mark = (now_wall, now_sim)
        with self.server.atomic():
            self.mirror.update()
            if not self.handle.holding:
                self.handle.follow()
            self.clock.content = (f"sim {now_sim:.2f} s · ×{self._real_time:.2f} real time · "
                                  f"frame {self.live.pose_frames}")

    def memory(self, session: Session, speech: SpeechSchedule) -> None:
        supervisor = session.supervisor
        label = MODE_LABELS[supervisor.mode]
        holding = " (drag the handle at the gripper)" if supervisor.mode is Mode.TEACH else ""
        self.mode.content = f"**mode:** {label}{holding}"
        for problem in speech.problems[self._seen_problems:]:
            self.message(problem.render("page"))
        self._seen_problems = len(speech.problems)
        # What the robot cannot act on (unknown speech, ...) it says, so its words cover the diagnostics.
        for announcement in session.robot.announcements[self._seen_announcements:]:
            self.message(f"{announcement.time:.2f} s: robot: {announcement.text}")
        self._seen_announcements = len(session.robot.announcements)
        self.wm.content = wm_html(supervisor)
        self.plot.sample(supervisor, session.now)

    def finished(self, headline: str, detail: str) -> None:
        self.mode.content = f"**mode:** done — {headline}"
        self.outcome.content = f"**{escape(headline)}**\n\n```diff\n{detail}\n```" if detail else headline

    def message(self, text: str) -> None:
        """Show ``text`` among the page's latest messages (speech problems, diagnostics, what the robot says)."""
        with self._lock:
            self._lines = [*self._lines, text][-MESSAGES_KEPT:]
            self.messages.content = "\n".join(f"- `{line}`" for line in self._lines)
