"""The viewer of one match at a time: Zenoh in, viser out.

Zenoh callbacks only store the latest messages; one loop applies them to the viser scene at the
stream's rate (poses, trail, prediction, cameras, plot, recording buffer), then flushes, so that
every frame goes to the browsers at once. Switching match, and a match that goes away and comes
back, are handled in that loop too.
"""

from __future__ import annotations

import collections
import sys
import threading
import time
import traceback

import numpy as np
import viser
import zenoh

from server.viewer.camera import INITIAL, Cameras
from server.viewer.controls import Controls
from server.viewer.link import MatchLink, NoMatch
from server.viewer.matches import MatchDirectory
from server.viewer.overlay import NetDisk, Overlay
from server.viewer.recorder import Recorder
from server.viewer.scene import ArenaScene
from server.viewer.stats import StreamStats
from server.wire.words import describe_event


class Viewer:
    """The viser app; `run` applies the stream until stopped."""

    def __init__(self, session: zenoh.Session, match_id: str, server: viser.ViserServer, *,
                 export_seconds: float = 120.0, wait: float = 60.0,
                 stats_every: float = 0.0) -> None:  # fmt: skip
        self.session, self.server = session, server
        self.lock = threading.Lock()
        self.log: collections.deque[str] = collections.deque(maxlen=14)
        self.attempts: list[dict] = []
        self.cameras = Cameras()
        self.recorder = Recorder(seconds=export_seconds)
        self.stats = StreamStats()
        self.away = False
        self.stats_every, self._stats_at = stats_every, time.monotonic()
        self._error_at = -np.inf
        self._pending: str | None = None  # A match to (re)link in the loop.
        self._notes: dict[int, viser.NotificationHandle] = {}
        self.link = MatchLink(session, match_id, self._on_event, wait=wait)
        self.controls = Controls(server.gui, self, match_id, server.get_event_loop())
        self.arena = ArenaScene(server, self.link.scene, self.link.fetch_mesh)
        self.overlay = Overlay(server, _net_disk(self.link.scene))
        self.directory = MatchDirectory(session, self._on_match_change)
        server.scene.set_up_direction("+z")
        server.scene.configure_environment_map("city", environment_intensity=0.6)
        server.initial_camera.position = INITIAL.position
        server.initial_camera.look_at = INITIAL.look_at
        server.on_client_connect(self._on_client)
        server.on_client_disconnect(lambda client: self.cameras.forget(client.client_id))

    @property
    def match_id(self) -> str:
        return self.link.keys.match_id

    # --- what the controls do ------------------------------------------------------------------
    def command(self, op: dict) -> dict:
        """Send `op` to the match's ``cmd``; its reply (a refusal is shown in every page)."""
        reply = self.link.command(op)
        if not reply.get("ok"):
            self.notify_all("Command refused", reply.get("error", "?"), color="red", close=6.0)
        return reply

    def toggle_pause(self) -> None:
        game = self.link.game
        self.command({"op": "pause" if game and game["running"] else "resume"})

    def seek_by(self, seconds: float) -> None:
        """Seek by `seconds` [s] within the history; past its end, step when paused."""
        game = self.link.game
        if game is None:
            return
        lo, hi = game["history"]
        t = game["time"] + seconds
        if t <= hi:
            self.command({"op": "seek", "t": max(lo, t)})
        elif not game["running"]:
            self.command({"op": "step", "seconds": seconds})

    def choose_camera(self, client: viser.ClientHandle, preset: str) -> None:
        self.cameras.choose(client, preset)

    def show_overlay(self, *, trail: bool, prediction: bool) -> None:
        self.overlay.show_trail, self.overlay.show_prediction = trail, prediction
        if not prediction:
            self.overlay.clear_plan()

    def pick_match(self, match_id: str) -> None:
        if match_id != self.match_id:
            self._pending = match_id

    def export(self, client: viser.ClientHandle) -> None:
        """Send the last minutes as a ``.viser`` file to `client`'s browser."""
        note = client.add_notification("Exporting", "the last minutes as .viser", loading=True,
                                       with_close_button=False)  # fmt: skip
        try:
            data = self.recorder.export(self.link.scene, self.link.fetch_mesh)
        except RuntimeError as exc:
            note.remove()
            client.add_notification("Nothing exported", str(exc), color="red",
                                    auto_close_seconds=6.0)  # fmt: skip
            return
        span = self.recorder.span or (0.0, 0.0)
        note.remove()
        name = f"spikeball-{self.match_id}-{span[0]:.0f}s-{span[1]:.0f}s.viser"
        client.send_file_download(name, data, save_immediately=True)

    # --- notifications ---------------------------------------------------------------------------
    def notify_all(self, title: str, body: str, *, color=None, close: float | None = 5.0) -> None:
        for client in self.server.get_clients().values():
            client.add_notification(title, body, auto_close_seconds=close, color=color)

    def _on_client(self, client: viser.ClientHandle) -> None:
        if self.away:
            self._notes[client.client_id] = _away_note(client, self.match_id)

    def _on_match_change(self, match_id: str, alive: bool) -> None:
        if match_id != self.match_id:
            return
        if not alive and not self.away:
            self.away = True
            for client in self.server.get_clients().values():
                self._notes[client.client_id] = _away_note(client, match_id)
        elif alive and self.away:
            self._pending = match_id

    def _on_event(self, event: dict) -> None:
        words = describe_event(event)
        with self.lock:
            if words is not None:
                self.log.appendleft(f"{event['time']:7.2f} s  {words}")
            if event.get("type") == "attempt":
                self.attempts.append(event)

    # --- the loop ------------------------------------------------------------------------------
    def _relink(self, match_id: str) -> None:
        """Show `match_id` (another match, or the same one back): scene, game and streams anew."""
        try:
            link = MatchLink(self.session, match_id, self._on_event, wait=2.0)
        except NoMatch:
            return  # Not answering yet: the next appearance of its token tries again.
        came_back = self.away and match_id == self.match_id
        old, self.link = self.link, link
        old.close()
        if link.scene != old.scene or match_id != old.keys.match_id:
            self.arena.remove()
            self.arena = ArenaScene(self.server, link.scene, link.fetch_mesh)
        self.overlay.clear_plan()
        with self.lock:
            self.log.clear()
            self.attempts.clear()
        self.away = False
        for note in self._notes.values():
            note.remove()
        self._notes.clear()
        if came_back:
            self.notify_all("Match is back", f"'{match_id}' answers again", color="green")

    def run(self, stop: threading.Event, rate: float = 60.0) -> None:
        """Apply each new message as it arrives (and the rest at `rate` [Hz] or more) until `stop`
        is set."""
        shown_state, shown_game, shown_log, shown_matches = None, None, None, None
        while not stop.is_set():
            try:
                if self._pending is not None:
                    match_id, self._pending = self._pending, None
                    self._relink(match_id)
                state, game = self.link.state, self.link.game
                with self.lock:
                    log, attempts, self.attempts = tuple(self.log), self.attempts, []
                if state is not None and state is not shown_state:
                    self._show_state(state)
                    shown_state = state
                if state is not None:
                    for attempt in attempts:
                        team = _team(self.link.scene, attempt["robot"])
                        gravity = bool(game and game["params"]["gravity"])
                        self.overlay.update_plan(attempt, team, state.ball_pos, state.ball_vel,
                                                 state.time, gravity)  # fmt: skip
                if game is not None and (game is not shown_game or self.away):
                    self.controls.sync(game, away=self.away)
                    shown_game = game
                if log != shown_log:
                    self.controls.show_log(log)
                    shown_log = log
                matches = self.directory.alive
                if matches != shown_matches:
                    self.controls.show_matches(matches, self.match_id)
                    shown_matches = matches
                browsers = len(self.server.get_clients())
                self.stats.show(self.controls.stats, browsers)
                if self.stats_every > 0 and time.monotonic() - self._stats_at >= self.stats_every:
                    self._stats_at = time.monotonic()
                    print(f"viewer: {self.stats.describe(browsers)}", file=sys.stderr, flush=True)
            except Exception as exc:  # A bad message or a client's hiccup never stops the viewer.
                if time.monotonic() - self._error_at > 5.0:
                    self._error_at = time.monotonic()
                    where = traceback.extract_tb(exc.__traceback__)[-1]
                    print(f"spikeball view: {type(exc).__name__}: {exc} (in {where.name}, "
                          f"{where.filename}:{where.lineno}; going on)", file=sys.stderr,
                          flush=True)  # fmt: skip
            self.link.fresh.wait(timeout=1.0 / rate)  # Until a message arrives.
            self.link.fresh.clear()

    def _show_state(self, state) -> None:
        ball = np.asarray(state.ball_pos, dtype=float)
        with self.server.atomic():
            self.arena.update(state.poses)
            self.overlay.update_trail(state.time, ball)
            self.overlay.end_plan_after(state.time)
            self.cameras.update(self.server, ball)
        self.server.flush()
        self.stats.add(state.sent, time.time())
        self.controls.plot.update(state.time, float(ball[2]), time.monotonic())
        self.recorder.add(state.time, state.poses)

    def close(self) -> None:
        self.directory.close()
        self.link.close()


def _net_disk(scene: dict) -> NetDisk:
    for body in scene["bodies"]:
        for geom in body["geoms"]:
            if geom["name"] == "net/surface":
                x, y, z = geom["pos"]
                return NetDisk(centre=(x, y, z + geom["size"][1]), radius=geom["size"][0])
    return NetDisk()


def _team(scene: dict, robot: int) -> str:
    for team, robots in scene.get("teams", {}).items():
        if robot in robots:
            return team
    return ""


def _away_note(client: viser.ClientHandle, match_id: str) -> viser.NotificationHandle:
    return client.add_notification(
        "Match went away", f"'{match_id}' stopped answering; waiting for it to come back",
        loading=True, with_close_button=False, color="yellow",
    )  # fmt: skip
