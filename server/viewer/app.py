"""``spikeball view``: the browser viewer, a viser app that knows only the Zenoh protocol.

It draws the arena from the match's ``scene`` and its ``state`` stream, shows the ``game`` state
and the ``events`` in words, and turns every control into a ``cmd`` query. Zenoh callbacks only
store the latest messages; one loop applies them to the viser scene at the stream's rate.
"""

from __future__ import annotations

import collections
import json
import signal
import socket
import sys
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import viser
import zenoh

from server.viewer.scene import ArenaScene
from server.wire.codec import StateMessage, decode_state
from server.wire.keys import MatchKeys
from server.wire.session import DEFAULT_ENDPOINT, ZenohConfig, open_session
from server.wire.words import describe_event


@dataclass(frozen=True, kw_only=True)
class View:
    """Watch and steer a match in the browser (prints the URL to open)."""

    match_id: str = "default"
    """The match to show."""
    connect: tuple[str, ...] = (DEFAULT_ENDPOINT,)
    """Zenoh endpoints of the match (or of a router)."""
    mode: str = "peer"
    """Zenoh mode: peer, or client through a router."""
    host: str = "127.0.0.1"
    """Interface the web server binds (0.0.0.0 to serve other machines)."""
    port: int = 8080
    """Web server port."""

    def check(self) -> None:
        """Raise ``ValueError`` naming the first bad field."""
        MatchKeys(self.match_id)
        ZenohConfig(mode=self.mode, connect=self.connect)
        if isinstance(self.port, bool) or not 1 <= self.port <= 65535:
            raise ValueError(f"`port` must be in [1, 65535], got {self.port!r}")


def check_port_free(host: str, port: int) -> None:
    """Raise ``RuntimeError`` if `host`:`port` cannot be bound (viser would move to another)."""
    with socket.socket() as s:
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            s.bind((host, port))
        except OSError as exc:
            raise RuntimeError(f"cannot serve on {host}:{port}: {exc.strerror}") from None


class Viewer:
    """The viser app of one match."""

    def __init__(self, session: zenoh.Session, keys: MatchKeys, server: viser.ViserServer):
        self.session, self.keys, self.server = session, keys, server
        self.lock = threading.Lock()
        self.state: StateMessage | None = None
        self.game: dict | None = None
        self.log: collections.deque[str] = collections.deque(maxlen=14)
        self.frames = 0
        scene = json.loads(self._wait_for(keys.scene, seconds=60.0))
        self.arena = ArenaScene(server, scene, lambda name: self._get(keys.mesh(name)))
        self._build_gui()
        self._subs = [
            session.declare_subscriber(keys.state, self._on_state),
            session.declare_subscriber(keys.game, self._on_game),
            session.declare_subscriber(keys.events, self._on_event),
        ]
        server.scene.set_up_direction("+z")
        server.scene.configure_environment_map("city", environment_intensity=0.6)
        server.scene.configure_fog(20.0, 40.0, enabled=False)
        server.initial_camera.position = (2.6, -2.6, 2.0)
        server.initial_camera.look_at = (0.0, 0.0, 0.3)
        self._on_game_json(self._get(keys.game))

    # --- zenoh ---------------------------------------------------------------------------------
    def _get(self, key: str, payload: str | None = None, timeout: float = 5.0) -> bytes:
        for reply in self.session.get(key, payload=payload, timeout=timeout):
            if reply.ok is not None:
                return reply.ok.payload.to_bytes()
            error = reply.err
            raise RuntimeError(error.payload.to_string() if error is not None else "error")
        raise RuntimeError(f"no match answers on {key}")

    def _wait_for(self, key: str, seconds: float) -> bytes:
        """The reply of `key`, waiting up to `seconds` [s] for a match to answer (it may still be
        starting)."""
        deadline = time.monotonic() + seconds
        while True:
            try:
                return self._get(key, timeout=2.0)
            except RuntimeError:
                if time.monotonic() > deadline:
                    raise
                time.sleep(0.2)

    def command(self, op: dict) -> dict:
        """Send `op` to the match's ``cmd``; its reply (errors are shown in the page)."""
        try:
            reply = json.loads(self._get(self.keys.cmd, json.dumps(op)))
        except RuntimeError as exc:
            reply = {"ok": False, "error": str(exc)}
        if not reply.get("ok"):
            for client in self.server.get_clients().values():
                client.add_notification("Command refused", reply.get("error", "?"),
                                        auto_close_seconds=5.0, color="red")  # fmt: skip
        elif "game" in reply:
            self._set_game(reply["game"])
        return reply

    def _on_state(self, sample) -> None:
        message = decode_state(sample.payload.to_bytes())
        with self.lock:
            self.state = message

    def _on_game(self, sample) -> None:
        self._on_game_json(sample.payload.to_bytes())

    def _on_game_json(self, data: bytes) -> None:
        self._set_game(json.loads(data))

    def _set_game(self, game: dict) -> None:
        with self.lock:
            self.game = game

    def _on_event(self, sample) -> None:
        event = json.loads(sample.payload.to_bytes())
        words = describe_event(event)
        if words is not None:
            with self.lock:
                self.log.appendleft(f"{event['time']:7.2f} s  {words}")

    # --- GUI -----------------------------------------------------------------------------------
    def _build_gui(self) -> None:
        gui = self.server.gui
        gui.configure_theme(control_width="medium")
        self.board = gui.add_markdown("**connecting...**")
        with gui.add_folder("Play"):
            self.b_start = gui.add_button("Start")
            self.b_pause = gui.add_button("Pause")
            self.b_step = gui.add_button("Step 0.1 s")
            self.b_rewind = gui.add_button("Rewind 5 s")
            self.seed = gui.add_number("Seed", initial_value=0, min=0, step=1)
            self.b_reset = gui.add_button("Reset")
            self.timeline: Any = gui.add_slider(
                "Time [s]", min=0.0, max=1.0, step=0.01, initial_value=0.0
            )
        with gui.add_folder("Parameters"):
            self.speed: Any = gui.add_slider("Speed (x real time)", min=0.1, max=10.0, step=0.1,
                                        initial_value=1.0)  # fmt: skip
            self.ball_speed = gui.add_slider("Ball speed", min=0.25, max=3.0, step=0.05,
                                             initial_value=1.0)  # fmt: skip
            self.pass_p = gui.add_slider("Pass probability", min=0.0, max=1.0, step=0.05,
                                         initial_value=0.6)  # fmt: skip
            self.gravity = gui.add_checkbox("Gravity", initial_value=True)
        with gui.add_folder("Events"):
            self.events_md = gui.add_markdown("")
        self.b_start.on_click(self._sender(lambda: {"op": "start"}))
        self.b_pause.on_click(lambda _: self._toggle_pause())
        self.b_step.on_click(self._sender(lambda: {"op": "step", "seconds": 0.1}))
        self.b_rewind.on_click(self._sender(lambda: {"op": "rewind", "seconds": 5.0}))
        self.b_reset.on_click(self._sender(lambda: {"op": "reset", "seed": int(self.seed.value)}))
        self.timeline.on_update(self._user(lambda: {"op": "seek", "t": float(self.timeline.value)}))
        for handle, name in ((self.speed, "realtime_factor"), (self.ball_speed, "ball_speed"),
                             (self.pass_p, "pass_probability"), (self.gravity, "gravity")):  # fmt: skip
            handle.on_update(self._setter(handle, name))

    def _sender(self, build: Callable[[], dict]) -> Callable[[Any], None]:
        def on_click(_) -> None:
            self.command(build())

        return on_click

    def _setter(self, handle, name: str) -> Callable[[Any], None]:
        return self._user(lambda: {"op": "set", "params": {name: handle.value}})

    def _user(self, build: Callable[[], dict]) -> Callable[[Any], None]:
        """An update callback sending `build()` only for a change made in a browser (viser also
        calls it, later and on another thread, when `_sync` shows the match's state)."""

        def on_update(event: viser.GuiEvent) -> None:
            if event.client is not None:
                self.command(build())

        return on_update

    def _toggle_pause(self) -> None:
        running = bool(self.game and self.game["running"])
        self.command({"op": "pause" if running else "resume"})

    def _sync(self, game: dict) -> None:
        """Show the match's real state in every control."""
        red, blue = game["score"]
        state = "running" if game["running"] else "over" if game["finished"] else "paused"
        board = (
            f"### red {red} - {blue} blue\n"
            f"games {game['games_won'][0]}-{game['games_won'][1]} · game {game['game']} · "
            f"**{state}** · t = {game['time']:.1f} s\n\n"
            f"serve: robot {game['server']} → robot {game['receiver']} · "
            f"{game['possession']} has the ball ({game['touches']} touches)"
        )
        if self.board.content != board:
            self.board.content = board
        label = "Pause" if game["running"] else "Resume"
        if self.b_pause.label != label:  # Only changes re-render the button.
            self.b_pause.label = label
        lo, hi = game["history"]
        if hi > lo:
            self.timeline.min, self.timeline.max = lo, hi
        self.timeline.value = min(max(game["time"], self.timeline.min), self.timeline.max)
        params = game["params"]
        handles: tuple[tuple[Any, str], ...] = (
            (self.ball_speed, "ball_speed"), (self.pass_p, "pass_probability"),
            (self.gravity, "gravity"),
        )  # fmt: skip
        for handle, name in handles:
            if handle.value != params[name]:
                handle.value = params[name]
        if params["realtime_factor"] > 0 and self.speed.value != params["realtime_factor"]:
            self.speed.value = min(max(params["realtime_factor"], 0.1), 10.0)

    # --- the loop ------------------------------------------------------------------------------
    def run(self, stop: threading.Event, rate: float = 60.0) -> None:
        """Apply the latest messages at `rate` [Hz] until `stop` is set."""
        shown_state, shown_game, shown_log = None, None, None
        while not stop.is_set():
            with self.lock:
                state, game, log = self.state, self.game, tuple(self.log)
            if state is not None and state is not shown_state:
                self.arena.update(state.poses)
                self.frames += 1
                shown_state = state
            if game is not None and game is not shown_game:
                self._sync(game)
                shown_game = game
            if log != shown_log:
                self.events_md.content = "\n\n".join(log) or "_no events yet_"
                shown_log = log
            time.sleep(1.0 / rate)

    def close(self) -> None:
        for sub in self._subs:
            sub.undeclare()


def run_view(cmd: View) -> int:
    """Serve the viewer until Ctrl-C."""
    try:
        check_port_free(cmd.host, cmd.port)
        session = open_session(ZenohConfig(mode=cmd.mode, connect=cmd.connect))
    except RuntimeError as exc:
        print(f"spikeball view: {exc}", file=sys.stderr)
        return 2
    stop = threading.Event()
    signal.signal(signal.SIGINT, lambda *_: stop.set())
    signal.signal(signal.SIGTERM, lambda *_: stop.set())
    server = viewer = None
    try:
        server = viser.ViserServer(host=cmd.host, port=cmd.port, verbose=False)
        try:
            viewer = Viewer(session, MatchKeys(cmd.match_id), server)
        except RuntimeError as exc:
            print(f"spikeball view: {exc}", file=sys.stderr)
            return 1
        print(f"open http://{cmd.host}:{cmd.port}", flush=True)
        viewer.run(stop)
    finally:
        if viewer is not None:
            viewer.close()
        if server is not None:
            server.stop()
        session.close()
    return 0
