"""The panel's controls send what a browser set, even when the panel shows the match's older
state before the command goes out, and show the match's state only where no browser's change can
be half-handled (on a real viser server on loopback)."""

from __future__ import annotations

import asyncio
import inspect
import threading
import time

import pytest
import viser

from server.viewer.controls import Controls
from server.wire.session import free_port
from sim.params import MatchParams


class _HeldSteer:
    """Records commands; the first one waits until `release` (a busy command thread)."""

    def __init__(self) -> None:
        self.sent: list[dict] = []
        self.release = threading.Event()
        self.done = threading.Event()

    def command(self, op: dict) -> dict:
        self.release.wait(10.0)
        self.sent.append(op)
        self.done.set()
        return {"ok": True}

    def toggle_pause(self) -> None: ...
    def seek_by(self, seconds: float) -> None: ...
    def choose_camera(self, client, preset: str) -> None: ...
    def export(self, client) -> None: ...
    def pick_match(self, match_id: str) -> None: ...
    def show_overlay(self, *, trail: bool, prediction: bool) -> None: ...


@pytest.fixture
def server():
    server = viser.ViserServer(host="127.0.0.1", port=free_port("127.0.0.1"), verbose=False)
    yield server
    server.stop()


def _browser_sets(handle, value) -> list:
    """What viser does with a browser's change: store the value, await the coroutine callbacks
    on its event loop, and queue the others for its thread pool (returned: they run later)."""
    handle._impl.value = value
    event = viser.GuiEvent(client=object(), client_id=1, target=handle)  # type: ignore[arg-type]
    later = []
    for cb in handle._impl.update_cb:
        if inspect.iscoroutinefunction(cb):
            asyncio.run(cb(event))
        else:
            later.append(lambda cb=cb: threading.Thread(target=cb, args=(event,)).start())
    return later


@pytest.mark.parametrize(
    ("control", "value", "expected"),
    [
        ("gravity", False, {"op": "set", "params": {"gravity": False}}),
        ("pass_p", 0.25, {"op": "set", "params": {"pass_probability": 0.25}}),
        ("timeline", 0.5, {"op": "seek", "t": 0.5}),
    ],
)
def test_a_browser_change_is_sent_even_if_the_panel_shows_the_old_state_first(
    server, control, value, expected
):
    steer = _HeldSteer()
    controls = Controls(server.gui, steer, "m", server.get_event_loop())
    handle = getattr(controls, control)
    old = handle.value
    later = _browser_sets(handle, value)
    handle.value = old  # `sync` shows the match's state, which has not changed yet.
    for run in later:
        run()
    steer.release.set()
    assert steer.done.wait(10.0)
    assert steer.sent == [expected]


def test_a_change_made_by_the_panel_itself_sends_nothing(server):
    steer = _HeldSteer()
    steer.release.set()
    controls = Controls(server.gui, steer, "m", server.get_event_loop())
    controls.gravity.value = False  # As `sync` does.
    assert not steer.done.wait(0.5)
    assert steer.sent == []


def _game(**params) -> dict:
    """A match's ``game`` state with `params` changed from the defaults."""
    defaults = MatchParams()
    values = {k: getattr(defaults, k) for k in MatchParams.__dataclass_fields__} | params
    return {"score": [0, 0], "running": True, "finished": False, "match_id": "m",
            "games_won": [0, 0], "game": 1, "time": 1.0, "server": 0, "receiver": 2,
            "possession": "red", "touches": 0, "params": values, "history": [0.0, 1.0]}  # fmt: skip


def test_the_matchs_state_reaches_an_input_only_after_viser_has_handled_a_browsers_change(server):
    steer = _HeldSteer()
    steer.release.set()
    loop = server.get_event_loop()
    controls = Controls(server.gui, steer, "m", loop)
    busy, free = threading.Event(), threading.Event()
    loop.call_soon_threadsafe(lambda: (busy.set(), free.wait(10.0)))
    assert busy.wait(10.0)  # viser's loop is in the middle of a browser's change...
    controls.gravity._impl.value = False  # ... stored, its echo to the other browsers not queued.
    controls.sync(_game(gravity=True, pass_probability=0.3))
    # Written now, the match's older state would be replaced in viser's queue by that echo, which
    # skips the browser that made the change: its page would keep showing a value nobody holds.
    assert controls.gravity.value is False and controls.pass_p.value == 0.6
    assert controls.board.content.startswith("### red 0 - 0 blue")  # Not an input: shown now.
    free.set()
    deadline = time.monotonic() + 10.0
    while controls.gravity.value is not True and time.monotonic() < deadline:
        time.sleep(0.01)
    assert controls.gravity.value is True and controls.pass_p.value == 0.3


def test_a_browsers_change_goes_back_to_every_browser_once_the_match_has_it(server):
    # viser echoes a change to the other browsers only; a slow page that applied an older value
    # after its own change would keep showing that older value.
    steer = _HeldSteer()
    controls = Controls(server.gui, steer, "m", server.get_event_loop())
    sent: list[tuple[str, object]] = []
    controls.gravity._queue_update = lambda name, value: sent.append((name, value))  # type: ignore[method-assign]
    for run in _browser_sets(controls.gravity, False):
        run()
    time.sleep(0.3)
    assert sent == []  # The command is still on its way to the match.
    steer.release.set()
    assert steer.done.wait(10.0)
    deadline = time.monotonic() + 10.0
    while not sent and time.monotonic() < deadline:
        time.sleep(0.01)
    assert sent == [("value", False)]
