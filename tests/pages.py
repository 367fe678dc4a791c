"""Helpers of the browser tests: the system's Chromium (skip or fail when missing), processes on
loopback ports, a Zenoh client of the match, and what a page shows."""

from __future__ import annotations

import io
import json
import os
import signal
import subprocess
import sys
import tempfile
import time

import numpy as np
import pytest

from server.bench.viewer import CHROMIUM_ARGS, find_chromium
from server.wire import MatchKeys, ZenohConfig, open_session
from server.wire.session import free_port  # noqa: F401  (re-exported for the browser tests)

CHROMIUM = find_chromium()


def require_chromium() -> str:
    """The Chromium to drive; skips the module without one, except under CI where it fails."""
    if CHROMIUM is None:
        if os.environ.get("CI"):
            raise RuntimeError("CI is set but no Chromium is installed (apt-get install chromium)")
        pytest.skip(
            "no Chromium on this machine (apt-get install chromium)", allow_module_level=True
        )
    pytest.importorskip("playwright.sync_api")
    return CHROMIUM


def launch(p):
    """Headless Chromium from the system (a browser download never happens)."""
    return p.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)


def start(*args: str) -> subprocess.Popen:
    """``python -m server ARGS`` with its stdout readable; its stderr goes to a temporary file
    that `stop` prints (pytest shows it when the test fails)."""
    err = tempfile.TemporaryFile(mode="w+")
    proc = subprocess.Popen([sys.executable, "-m", "server", *args], stdout=subprocess.PIPE,
                            stderr=err, text=True)  # fmt: skip
    proc.stderr_file = err  # type: ignore[attr-defined]
    return proc


def wait_for_url(proc: subprocess.Popen, seconds: float = 90.0) -> str:
    """The URL a viewer (or serve) prints once it serves."""
    assert proc.stdout is not None
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        line = proc.stdout.readline()
        if line.startswith("open http"):
            return line.strip().removeprefix("open ")
        if proc.poll() is not None:
            break
    raise AssertionError("the viewer never printed its URL")


def stop(*procs: subprocess.Popen | None) -> None:
    for proc in procs:
        if proc is not None and proc.poll() is None:
            proc.send_signal(signal.SIGINT)
    for proc in procs:
        if proc is not None:
            try:
                proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                proc.kill()
            err = getattr(proc, "stderr_file", None)
            if err is not None and not err.closed:
                err.seek(0)
                tail = err.read()[-4000:]
                err.close()
                print(
                    f"--- stderr of {' '.join(map(str, proc.args[2:]))} (exit {proc.returncode}):"
                )
                print(tail)


class GameClient:
    """A Zenoh client asking a match for its ``game`` state."""

    def __init__(self, endpoint: str, match_id: str) -> None:
        self.session = open_session(ZenohConfig(connect=(endpoint,)))
        self.keys = MatchKeys(match_id)

    def __call__(self) -> dict:
        for reply in self.session.get(self.keys.game, timeout=5):
            return json.loads(reply.ok.payload.to_bytes())
        raise AssertionError("no game state")

    def wait(self, predicate, seconds: float = 30.0) -> dict:
        """The first game state for which `predicate` holds (asserts within `seconds` [s])."""
        deadline = time.monotonic() + seconds
        game = self()
        while not predicate(game) and time.monotonic() < deadline:
            time.sleep(0.1)
            game = self()
        assert predicate(game), game
        return game

    def close(self) -> None:
        self.session.close()


def _first_state(game: GameClient, predicate, seconds: float) -> dict | None:
    """The first game state within `seconds` [s] for which `predicate` holds, or ``None``."""
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        state = game()
        if predicate(state):
            return state
        time.sleep(0.1)
    return None


def press(page, key: str, game: GameClient, predicate, seconds: float = 20.0) -> dict:
    """Press `key` until the game state shows its effect (a press can be lost while the page
    loads its first frames); the first state for which `predicate` holds."""
    for _ in range(3):
        page.keyboard.press(key)
        if (state := _first_state(game, predicate, seconds)) is not None:
            return state
    raise AssertionError(f"pressing {key} never had its effect: {game()}")


def toggle(checkbox, game: GameClient, predicate, seconds: float = 30.0) -> dict:
    """Click `checkbox` until the game state shows its effect; the first state for which
    `predicate` holds.

    A click can be lost on its way under load, before the page: the box is as it was, so it is
    clicked again. A page that shows the box changed while the match never changed is the
    panel's fault (the viewer corrects every page to the match's state), and fails.
    """
    before = checkbox.is_checked()
    for _ in range(3):
        if checkbox.is_checked() != before:
            raise AssertionError(f"the page shows the box changed, the match never did: {game()}")
        click(checkbox)
        if (state := _first_state(game, predicate, seconds)) is not None:
            return state
    raise AssertionError(f"clicking the box never changed the match: {game()}")


def click(locator) -> None:
    """A click delivered as a DOM event: with software WebGL the page's main thread is busy
    drawing, and Playwright's pointer click can wait on it for longer than its timeout."""
    locator.dispatch_event("click", timeout=120_000)


def screenshot(page, tries: int = 3) -> bytes:
    """A PNG of `page`. Software WebGL can take seconds per frame on a loaded machine, and a
    screenshot waits for a new frame: one that times out is taken again (`tries` in all)."""
    from playwright.sync_api import TimeoutError as PlaywrightTimeout

    for attempt in range(tries):
        try:
            return page.screenshot(timeout=60_000)
        except PlaywrightTimeout:
            if attempt == tries - 1:
                raise
    raise AssertionError("no screenshot")


def pixels(page) -> np.ndarray:
    """The 3D view of the page (left of the control panel) as RGB integers."""
    from PIL import Image

    img = np.asarray(Image.open(io.BytesIO(screenshot(page))).convert("RGB"))
    return img.astype(int)[:, :900]


def team_pixels(img: np.ndarray) -> tuple[int, int]:
    """Pixels of the red team's colour and of the blue team's (shaded by the lighting)."""
    r, g, b = img[..., 0], img[..., 1], img[..., 2]
    red = (r > 140) & (g < 90) & (b < 90)
    blue = (b > 150) & (r < 90) & (g > 60) & (g < 190)
    return int(red.sum()), int(blue.sum())


def team_hues(img: np.ndarray) -> tuple[int, int]:
    """Pixels clearly red and clearly blue, whatever the lighting (viser's offline player draws
    without the viewer's environment map, in paler colours)."""
    r, g, b = img[..., 0], img[..., 1], img[..., 2]
    return int(((r > g + 60) & (r > b + 60)).sum()), int(((b > r + 60) & (b > g + 20)).sum())


def yellow(img: np.ndarray) -> np.ndarray:
    """Where the ball's yellow is, as lit in the page (the net's rim is yellow too, but it never
    moves); the corner with the axes gizmo is left out."""
    r, g, b = img[..., 0], img[..., 1], img[..., 2]
    mask = (r > 150) & (g > 130) & (r - b > 50) & (np.abs(r - g) < 45)
    mask[-80:, :120] = False
    return mask


def wait_until_drawn(page, seconds: float = 120.0, count=team_pixels) -> np.ndarray:
    """A screenshot once both team colours show in more than 40 pixels each, as counted by
    `count` (software WebGL takes a while to load the meshes)."""
    deadline = time.monotonic() + seconds
    img = pixels(page)
    while min(count(img)) <= 40 and time.monotonic() < deadline:
        time.sleep(2.0)
        img = pixels(page)
    return img
