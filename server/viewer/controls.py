"""The viewer's panel: scoreboard, play controls, parameters, view options, plot and event log.

Every control that changes the match sends a ``cmd`` query (through `Steer`); what the panel
shows always comes from the match's ``game`` state, so a change made in another browser or by a
Zenoh client shows in every browser within a frame.

The inputs a browser can change are written on viser's event loop, never from another thread:
viser stores a browser's change and queues its echo to the other browsers in one go on that
loop, and a write from another thread in between would be replaced in viser's message queue by
that echo, which skips the browser that made the change; that page would then show a value
that neither the panel nor the match holds, with nothing left to correct it. For the same
reason, once a browser's change has been sent to the match, its value goes to every browser
again (`_resend`): a slow page may have applied an older value after its own change.
"""

from __future__ import annotations

import asyncio
import threading
import traceback
import warnings
from collections.abc import Callable
from concurrent.futures import Future, ThreadPoolExecutor
from typing import Any, Protocol

import viser

from server.viewer.camera import PRESETS
from server.viewer.plot import HeightPlot

SEEK_STEP = 1.0
"""What the arrow keys seek by [s]."""


class Steer(Protocol):
    """What the panel's controls do."""

    def command(self, op: dict) -> dict: ...
    def toggle_pause(self) -> None: ...
    def seek_by(self, seconds: float) -> None: ...
    def choose_camera(self, client: viser.ClientHandle, preset: str) -> None: ...
    def export(self, client: viser.ClientHandle) -> None: ...
    def pick_match(self, match_id: str) -> None: ...
    def show_overlay(self, *, trail: bool, prediction: bool) -> None: ...


class Controls:
    """The GUI handles and how they follow the match."""

    def __init__(
        self, gui: viser.GuiApi, steer: Steer, match_id: str, loop: asyncio.AbstractEventLoop
    ) -> None:
        self.steer = steer
        self._loop = loop  # viser's event loop: where the inputs are written (module docstring)
        self._inputs_lock = threading.Lock()
        self._inputs_due: dict | None = None  # The latest game state not yet shown in the inputs.
        self._commands = ThreadPoolExecutor(max_workers=1, thread_name_prefix="viewer-commands")
        gui.configure_theme(control_width="medium")
        self.board = gui.add_markdown("**connecting...**")
        with gui.add_folder("Play"):
            self.b_start = gui.add_button("Start")
            self.b_pause = gui.add_button("Pause", hint="space")
            self.b_step = gui.add_button("Step 0.1 s")
            self.b_rewind = gui.add_button("Rewind 5 s")
            self.seed = gui.add_number("Seed", initial_value=0, min=0, step=1)
            self.b_reset = gui.add_button("Reset")
            self.timeline: Any = gui.add_slider("Time [s]", min=0.0, max=1.0, step=0.01,
                                                initial_value=0.0, hint="arrow keys: ±1 s")  # fmt: skip
        with gui.add_folder("Parameters"):
            self.speed: Any = gui.add_slider("Speed (x real time)", min=0.1, max=10.0, step=0.1,
                                             initial_value=1.0)  # fmt: skip
            self.ball_speed = gui.add_slider("Ball speed", min=0.25, max=3.0, step=0.05,
                                             initial_value=1.0)  # fmt: skip
            self.pass_p = gui.add_slider("Pass probability", min=0.0, max=1.0, step=0.05,
                                         initial_value=0.6)  # fmt: skip
            self.gravity = gui.add_checkbox("Gravity", initial_value=True)
        with gui.add_folder("View"):
            self.camera = gui.add_button_group("Camera", PRESETS)
            self.trail = gui.add_checkbox("Ball trail", initial_value=True)
            self.prediction = gui.add_checkbox("Predicted path", initial_value=True,
                                               hint="to the planned contact of the latest attempt")  # fmt: skip
            self.match: Any = gui.add_dropdown("Match", (match_id,), initial_value=match_id)
            self.b_export = gui.add_button("Export last minutes (.viser)")
        with gui.add_folder("Ball height"):
            self.plot = HeightPlot(gui)
        with gui.add_folder("Events"):
            self.events_md = gui.add_markdown("_no events yet_")
        self.stats = gui.add_markdown("")
        self._wire(gui)

    def _wire(self, gui: viser.GuiApi) -> None:
        s = self.steer
        self.b_start.on_click(_call(lambda: s.command({"op": "start"})))
        self.b_pause.on_click(_call(s.toggle_pause))
        self.b_step.on_click(_call(lambda: s.command({"op": "step", "seconds": 0.1})))
        self.b_rewind.on_click(_call(lambda: s.command({"op": "rewind", "seconds": 5.0})))
        self.b_reset.on_click(
            _call(lambda: s.command({"op": "reset", "seed": int(self.seed.value)}))
        )
        user = self._user
        self.timeline.on_update(user(self.timeline, lambda t: s.command({"op": "seek", "t": t})))
        for handle, name in ((self.speed, "realtime_factor"), (self.ball_speed, "ball_speed"),
                             (self.pass_p, "pass_probability"), (self.gravity, "gravity")):  # fmt: skip
            handle.on_update(user(handle, _setter(s, name)))
        self.camera.on_click(_client(lambda c, e: s.choose_camera(c, e.target.value)))
        for box in (self.trail, self.prediction):
            box.on_update(lambda _: s.show_overlay(trail=self.trail.value,
                                                   prediction=self.prediction.value))  # fmt: skip
        self.match.on_update(user(self.match, s.pick_match))
        self.b_export.on_click(_client(lambda c, _: s.export(c)))
        keys = (("Pause / resume", "space", s.toggle_pause),
                ("Seek back 1 s", "arrowleft", lambda: s.seek_by(-SEEK_STEP)),
                ("Seek forward 1 s", "arrowright", lambda: s.seek_by(SEEK_STEP)))  # fmt: skip
        for label, key, action in keys:
            command = gui.add_command(label, hotkey=key)  # type: ignore[arg-type]
            command.on_trigger(_call(action))

    def _user(self, handle: Any, action: Callable[[Any], Any]) -> Callable[[viser.GuiEvent], Any]:
        """An update callback calling `action` with the value a browser gave `handle`.

        A coroutine: viser awaits it on its event loop right after storing the browser's value,
        so the value is read before `sync` can show the match's (older) state in the control;
        viser's thread-pool callbacks read it later and could send that older state back. The
        action (a blocking query) runs on one command thread, in the order of the changes.
        Server-side changes (`sync`) call it too, without a client: those are ignored.
        """

        async def on_update(event: viser.GuiEvent) -> None:
            if event.client is not None:
                done = self._commands.submit(action, handle.value)
                done.add_done_callback(_report)
                done.add_done_callback(lambda _: self._loop.call_soon_threadsafe(_resend, handle))

        return on_update

    def show_matches(self, alive: tuple[str, ...], current: str) -> None:
        """List `alive` matches (and `current`, even while it is away) in the dropdown."""
        self._loop.call_soon_threadsafe(self._show_matches, alive, current)

    def _show_matches(self, alive: tuple[str, ...], current: str) -> None:
        options = tuple(sorted({*alive, current}))
        if tuple(self.match.options) != options:
            self.match.options = options
        if self.match.value != current:
            self.match.value = current

    def sync(self, game: dict, *, away: bool = False) -> None:
        """Show the match's real state in every control (the inputs soon after, on viser's
        event loop: see the module docstring)."""
        red, blue = game["score"]
        state = "running" if game["running"] else "over" if game["finished"] else "paused"
        if away:
            state = "away: waiting for the match to come back"
        board = (
            f"### red {red} - {blue} blue\n"
            f"match **{game['match_id']}** · games {game['games_won'][0]}-{game['games_won'][1]} · "
            f"game {game['game']} · "
            f"**{state}** · t = {game['time']:.1f} s\n\n"
            f"serve: robot {game['server']} → robot {game['receiver']} · "
            f"{game['possession']} has the ball ({game['touches']} touches)"
        )
        if self.board.content != board:
            self.board.content = board
        label = "Pause" if game["running"] else "Resume"
        if self.b_pause.label != label:  # Only changes re-render the button.
            self.b_pause.label = label
        with self._inputs_lock:
            scheduled, self._inputs_due = self._inputs_due is not None, game
        if not scheduled:
            self._loop.call_soon_threadsafe(self._show_inputs)

    def _show_inputs(self) -> None:
        """Show the latest game state in the inputs (on viser's event loop)."""
        with self._inputs_lock:
            game, self._inputs_due = self._inputs_due, None
        if game is None:
            return
        try:
            lo, hi = game["history"]
            if hi > lo and (self.timeline.min, self.timeline.max) != (lo, hi):
                self.timeline.min, self.timeline.max = lo, hi
            t = min(max(game["time"], self.timeline.min), self.timeline.max)
            if self.timeline.value != t:
                self.timeline.value = t
            params = game["params"]
            handles: tuple[tuple[Any, str], ...] = (
                (self.ball_speed, "ball_speed"), (self.pass_p, "pass_probability"),
                (self.gravity, "gravity"),
            )  # fmt: skip
            for handle, name in handles:
                if handle.value != params[name]:
                    handle.value = params[name]
            rtf = min(max(params["realtime_factor"], 0.1), 10.0)
            if params["realtime_factor"] > 0 and self.speed.value != rtf:
                self.speed.value = rtf
        except Exception:  # A bad state never stops viser's loop.
            traceback.print_exc()

    def show_log(self, lines: tuple[str, ...]) -> None:
        self.events_md.content = "\n\n".join(lines) or "_no events yet_"


def _setter(steer: Steer, name: str) -> Callable[[Any], Any]:
    return lambda value: steer.command({"op": "set", "params": {name: value}})


def _resend(handle: Any) -> None:
    """Send `handle`'s value to every browser again, the one that changed it included.

    viser echoes a browser's change to the other browsers only. A page slow enough that an older
    value from the panel crosses its own change on the wire shows that older value after its
    change, while the panel holds the change: no message would correct it. Sent once the change's
    command is answered, on viser's event loop.
    """
    with warnings.catch_warnings():  # After the server stopped, viser warns it is never sent.
        warnings.simplefilter("ignore", UserWarning)
        handle._queue_update("value", handle.value)


def _report(done: Future) -> None:
    if done.exception() is not None:
        traceback.print_exception(done.exception())


def _call(action: Callable[[], Any]) -> Callable[[Any], None]:
    def callback(_) -> None:
        action()

    return callback


def _client(action: Callable[[viser.ClientHandle, Any], Any]) -> Callable[[Any], None]:
    """A click callback given the browser that clicked (none for server-side clicks)."""

    def callback(event: viser.GuiEvent) -> None:
        if event.client is not None:
            action(event.client, event)

    return callback
